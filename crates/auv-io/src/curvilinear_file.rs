//! Current files on curvilinear grids: ROMS and CROCO native output (C-grid, terrain-following
//! s-coordinates), and CF files whose latitude and longitude are 2-D variables (a model grid
//! on a map projection, such as polar stereographic, or a rotated grid). [`load_field`] reads
//! any current file the scenario accepts: these, or a regular grid through
//! [`crate::current_file::load_grid`].
//!
//! ROMS/CROCO: `u` on the u-points and `v` on the v-points are averaged to the rho points
//! (`u_rho(i) = (u(i - 1/2) + u(i + 1/2)) / 2`, the edge columns and rows copied from their
//! neighbour, as ROMS's own `u2rho`/`v2rho` do, and beside land whose velocity points hold
//! fill values the one with a value), rotated from the grid's axes to east and north
//! by `angle` (`east = u cos(angle) - v sin(angle)`, `north = u sin(angle) + v cos(angle)`),
//! masked by `mask_rho`; the depth of each rho level from ROMS's vertical transformation with
//! the free surface `zeta` at each time (Vtransform 1: `z0 = hc s + (h - hc) C(s)`,
//! `z = z0 + zeta (1 + z0 / h)`; Vtransform 2: `z0 = (hc s + h C(s)) / (hc + h)`,
//! `z = zeta + (zeta + h) z0`), with `s_rho`, `Cs_r`, `hc` from variables or global attributes
//! (CROCO: `sc_r`, `Cs_r`, `hc`; `VertCoordType = "NEW"` is Vtransform 2) and `h` the sea
//! floor. The grid (`lat_rho`, `lon_rho`, `mask_rho`, `angle`, `h`) may be in a separate file
//! (`grid_file`, as CROCO keeps `croco_grd.nc` beside `croco_his.nc`). Time is `ocean_time`
//! (ROMS), or `time`/`scrum_time` (CROCO).
//!
//! CF curvilinear: the velocity's last two dimensions are the grid's; its latitude and
//! longitude are the 2-D variables its `coordinates` attribute names (or the 2-D variables
//! whose `standard_name` is `latitude`/`longitude`); time and depth as in a regular file.
//! Velocities along the grid's axes (`x_sea_water_velocity`, `y_sea_water_velocity`) are
//! rotated to east and north by the angle of the grid's `x` direction, measured from the 2-D
//! coordinates (centred differences, one-sided at the edges). A projected grid without 2-D
//! latitude and longitude is refused: its coordinates are never read as degrees.

use crate::current_file::{
    attr_str, cover, err, parse_time_units, DateTime, GridInfo, Source, Window,
};
use crate::InputError;
use auv_core::current::curvilinear::{CurvilinearGrid, Levels};
use auv_core::current::grid::{Axis, GridCurrent, GridError, LocalTangentPlane};
use auv_core::current::{CurrentError, CurrentField, CurrentSample};
use auv_core::Vector3;
use netcdf_reader::{NcFile, NcVariable};
use std::path::Path;

/// A current read from a file: on a regular latitude/longitude grid or a curvilinear one.
#[derive(Clone, Debug, PartialEq)]
pub enum Gridded {
    /// Rectilinear in time, depth, latitude and longitude.
    Regular(GridCurrent),
    /// Curvilinear (2-D latitude and longitude), fixed or terrain-following levels.
    Curvilinear(CurvilinearGrid),
}

impl CurrentField for Gridded {
    fn sample(&self, p: &Vector3, t: f64, m: &Vector3) -> Result<CurrentSample, CurrentError> {
        match self {
            Self::Regular(g) => g.sample(p, t, m),
            Self::Curvilinear(g) => g.sample(p, t, m),
        }
    }
}

impl Gridded {
    /// The times (s, mission time).
    pub fn time_values(&self) -> &[f64] {
        match self {
            Self::Regular(g) => g.time.values(),
            Self::Curvilinear(g) => g.time.values(),
        }
    }

    /// Parts of one forecast (one file per day) joined along time.
    pub fn join_in_time(parts: Vec<Gridded>) -> Result<Gridded, GridError> {
        let (mut regular, mut curvilinear) = (Vec::new(), Vec::new());
        for p in parts {
            match p {
                Self::Regular(g) => regular.push(g),
                Self::Curvilinear(g) => curvilinear.push(g),
            }
        }
        match (regular.is_empty(), curvilinear.is_empty()) {
            (_, true) => GridCurrent::join_in_time(regular).map(Self::Regular),
            (true, false) => CurvilinearGrid::join_in_time(curvilinear).map(Self::Curvilinear),
            (false, false) => Err(GridError::Mismatch(
                1,
                0,
                "one is a regular grid, the other curvilinear".into(),
            )),
        }
    }
}

/// Reads a current file of any kind the scenario accepts: ROMS/CROCO native output (its grid
/// in `grid_file` when given), a CF file on a curvilinear grid, or a regular grid (NetCDF or
/// LRAUV CSV, [`crate::current_file::load_grid`]).
pub fn load_field(
    path: &Path,
    start: &DateTime,
    variables: Option<&[String]>,
    grid_file: Option<&Path>,
    plane: LocalTangentPlane,
    window: Option<Window>,
) -> Result<(Gridded, GridInfo), InputError> {
    load_field_member(
        Source::File(path),
        start,
        variables,
        grid_file,
        plane,
        window,
        None,
    )
}

/// [`load_field`] of ensemble member `member` of a regular grid with a member dimension
/// ([`crate::current_file::load_grid_member`]).
pub fn load_field_member(
    source: Source<'_>,
    start: &DateTime,
    variables: Option<&[String]>,
    grid_file: Option<&Path>,
    plane: LocalTangentPlane,
    window: Option<Window>,
    member: Option<usize>,
) -> Result<(Gridded, GridInfo), InputError> {
    let name = source.name();
    if !source.is_csv() {
        let nc = source.open()?;
        let vars = nc
            .variables()
            .map_err(|e| err(&name, format!("cannot list variables: {e}")))?;
        let has = |n: &str| vars.iter().any(|v| v.name == n);
        let c_grid = vars.iter().any(|v| {
            v.dimensions
                .iter()
                .any(|d| ["xi_u", "eta_v", "xi_rho", "eta_rho"].contains(&d.name.as_str()))
        });
        if grid_file.is_some()
            || c_grid
            || has("lat_rho")
            || has("s_rho")
            || has("Cs_r")
            || has("mask_rho")
        {
            return roms(&nc, &name, start, grid_file, plane, window);
        }
        if let Some(cf) = cf_curvilinear(vars, variables) {
            return cf_grid(&nc, &name, start, cf, plane, window);
        }
    }
    if grid_file.is_some() {
        return Err(InputError::key(
            &name,
            "current.grid_file",
            "grid_file is for ROMS/CROCO output",
        ));
    }
    crate::current_file::load_grid_member(source, start, variables, plane, window, member)
        .map(|(g, i)| (Gridded::Regular(g), i))
}

/// A variable's values, unpacked, fill values as NaN.
fn read_all(nc: &NcFile, file: &str, v: &str) -> Result<Vec<f64>, InputError> {
    nc.read_variable_unpacked_masked(v)
        .map(|a| a.iter().copied().collect())
        .map_err(|e| err(file, format!("cannot read `{v}`: {e}")))
}

/// A variable's values over the index ranges `ranges` (one per dimension), unpacked, fill
/// values as NaN, in C order.
fn read_slice(
    nc: &NcFile,
    file: &str,
    v: &str,
    ranges: &[(usize, usize)],
) -> Result<Vec<f64>, InputError> {
    nc.read_variable_slice_unpacked_masked(v, &crate::current_file::slice_of(ranges))
        .map(|a| a.iter().copied().collect())
        .map_err(|e| err(file, format!("cannot read `{v}`: {e}")))
}

fn dims(v: &NcVariable) -> Vec<(String, usize)> {
    v.dimensions
        .iter()
        .map(|d| (d.name.clone(), d.size as usize))
        .collect()
}

/// A scalar or vector parameter: a variable, else a global attribute.
fn parameter(nc: &NcFile, names: &[&str]) -> Option<Vec<f64>> {
    for n in names {
        if nc.variable(n).is_ok() {
            if let Ok(a) = nc.read_variable_as_f64(n) {
                return Some(a.iter().copied().collect());
            }
        }
    }
    for n in names {
        if let Ok(a) = nc.global_attribute(n) {
            if let Some(v) = a.value.as_f64_vec() {
                return Some(v);
            }
        }
    }
    None
}

/// The mission-relative times of the time variable `tv` (CF units) and its units and calendar.
fn times(
    file: &str,
    tv: &NcVariable,
    raw: &[f64],
    start: &DateTime,
) -> Result<(Vec<f64>, String, String), InputError> {
    let units = attr_str(tv, "units")
        .ok_or_else(|| err(file, format!("time variable `{}` has no units", tv.name)))?;
    let calendar = attr_str(tv, "calendar")
        .unwrap_or_else(|| "standard".into())
        .to_ascii_lowercase();
    let (scale, reference) = parse_time_units(&units).ok_or_else(|| {
        err(
            file,
            format!("time units `{units}` are not `<unit> since <date>`"),
        )
    })?;
    let offset = reference.seconds_since(start, &calendar).ok_or_else(|| {
        err(
            file,
            format!("the mission start or the time units' reference date does not exist in the calendar `{calendar}`"),
        )
    })?;
    Ok((
        raw.iter().map(|v| v * scale + offset).collect(),
        units,
        calendar,
    ))
}

/// The index box `[j0, j1) x [i0, i1)` of the nodes inside the window (with two nodes of
/// margin), or the whole grid without a window.
fn crop(
    file: &str,
    lat: &[f64],
    lon: &[f64],
    ny: usize,
    nx: usize,
    window: Option<Window>,
) -> Result<(usize, usize, usize, usize), InputError> {
    let Some(w) = window else {
        return Ok((0, ny, 0, nx));
    };
    let (mut j0, mut j1, mut i0, mut i1) = (usize::MAX, 0, usize::MAX, 0);
    let lon_in = |l: f64| {
        let c = 0.5 * (w.lon.0 + w.lon.1);
        let l = c + ((l - c + 180.0).rem_euclid(360.0) - 180.0);
        l >= w.lon.0 && l <= w.lon.1
    };
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            if lat[k] >= w.lat.0 && lat[k] <= w.lat.1 && lon_in(lon[k]) {
                j0 = j0.min(j);
                j1 = j1.max(j + 1);
                i0 = i0.min(i);
                i1 = i1.max(i + 1);
            }
        }
    }
    if j0 == usize::MAX {
        // The window may lie inside one cell: the nearest node then.
        let c = (0.5 * (w.lat.0 + w.lat.1), 0.5 * (w.lon.0 + w.lon.1));
        let (mut best, mut at) = (f64::INFINITY, 0);
        for k in 0..ny * nx {
            let d =
                (lat[k] - c.0).powi(2) + ((lon[k] - c.1 + 180.0).rem_euclid(360.0) - 180.0).powi(2);
            if d < best {
                best = d;
                at = k;
            }
        }
        if best > 1.0 {
            return Err(err(
                file,
                format!(
                    "the mission's area ({:.4} to {:.4} N, {:.4} to {:.4} E) is outside the grid",
                    w.lat.0, w.lat.1, w.lon.0, w.lon.1
                ),
            ));
        }
        (j0, j1, i0, i1) = (at / nx, at / nx + 1, at % nx, at % nx + 1);
    }
    Ok((
        j0.saturating_sub(2),
        (j1 + 2).min(ny),
        i0.saturating_sub(2),
        (i1 + 2).min(nx),
    ))
}

/// Crops a `[j][i]` array of `nx` columns to the box.
fn cropped(a: &[f64], nx: usize, (j0, j1, i0, i1): (usize, usize, usize, usize)) -> Vec<f64> {
    let mut out = Vec::with_capacity((j1 - j0) * (i1 - i0));
    for j in j0..j1 {
        out.extend_from_slice(&a[j * nx + i0..j * nx + i1]);
    }
    out
}

fn format_name(nc: &NcFile) -> String {
    match format!("{:?}", nc.format()).as_str() {
        "Nc4" => "NetCDF-4 (HDF5)".to_string(),
        "Nc4Classic" => "NetCDF-4 classic model (HDF5)".to_string(),
        "Classic" => "NetCDF-3 classic".to_string(),
        "Offset64" => "NetCDF-3 64-bit offset".to_string(),
        other => format!("NetCDF ({other})"),
    }
}

fn span(v: &[f64]) -> (f64, f64, usize) {
    let (a, b) = v
        .iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    (a, b, v.len())
}

/// The mean of a rho point's two velocity points, or the one that has a value (at an edge of
/// the grid, or beside land whose velocity points hold fill values).
fn mean_of(a: Option<f64>, b: Option<f64>) -> f64 {
    match (a.filter(|x| !x.is_nan()), b.filter(|x| !x.is_nan())) {
        (Some(a), Some(b)) => 0.5 * (a + b),
        (Some(x), None) | (None, Some(x)) => x,
        (None, None) => f64::NAN,
    }
}

/// A range with the number of rows (or columns) of the grid as its count.
fn with_count((a, b, _): (f64, f64, usize), n: usize) -> (f64, f64, usize) {
    (a, b, n)
}

/// ROMS and CROCO native output.
fn roms(
    nc: &NcFile,
    name: &str,
    start: &DateTime,
    grid_file: Option<&Path>,
    plane: LocalTangentPlane,
    window: Option<Window>,
) -> Result<(Gridded, GridInfo), InputError> {
    let what = "ROMS/CROCO file";
    let grid_nc;
    let (g, gname) = match grid_file {
        Some(p) => {
            grid_nc = NcFile::open(p).map_err(|e| {
                InputError::key(
                    name,
                    "current.grid_file",
                    format!("cannot read {} as NetCDF: {e}", p.display()),
                )
            })?;
            (&grid_nc, p.display().to_string())
        }
        None => (nc, name.to_string()),
    };
    let hint = if grid_file.is_none() {
        " (CROCO keeps the grid in its own file: name it with grid_file)"
    } else {
        ""
    };
    let missing = |v: &str, why: &str| err(&gname, format!("{what}: no `{v}` ({why}){hint}"));
    let need = |v: &str, why: &str| -> Result<Vec<f64>, InputError> {
        if g.variable(v).is_err() {
            return Err(missing(v, why));
        }
        read_all(g, &gname, v)
    };
    let lat_why = "the rho points' latitude";
    let lat_v = g
        .variable("lat_rho")
        .map_err(|_| missing("lat_rho", lat_why))?;
    let gd = dims(lat_v);
    if gd.len() != 2 {
        return Err(err(&gname, format!("{what}: `lat_rho` is not 2-D")));
    }
    let (ny, nx) = (gd[0].1, gd[1].1);
    if ny < 2 || nx < 2 {
        return Err(err(
            &gname,
            format!("{what}: a grid of {ny} x {nx} rho points is too small to interpolate"),
        ));
    }
    let lat = need("lat_rho", lat_why)?;
    let lon = need("lon_rho", "the rho points' longitude")?;
    let h = need("h", "the bathymetry, for the s-levels' depths")?;
    let angle = if g.variable("angle").is_ok() {
        read_all(g, &gname, "angle")?
    } else {
        vec![0.0; ny * nx]
    };
    let mask = if g.variable("mask_rho").is_ok() {
        read_all(g, &gname, "mask_rho")?
    } else {
        vec![1.0; ny * nx]
    };
    for (v, a) in [
        ("lon_rho", &lon),
        ("h", &h),
        ("angle", &angle),
        ("mask_rho", &mask),
    ] {
        if a.len() != ny * nx {
            return Err(err(
                &gname,
                format!("{what}: `{v}` is not on the rho points ({ny} x {nx})"),
            ));
        }
    }
    if lat.iter().chain(&lon).any(|x| !x.is_finite()) || lat.iter().any(|x| x.abs() > 90.0) {
        return Err(err(
            &gname,
            format!("{what}: `lat_rho`/`lon_rho` hold values that are not positions"),
        ));
    }
    // Velocities.
    let (uv, vv) = match (nc.variable("u"), nc.variable("v")) {
        (Ok(u), Ok(v)) => (u, v),
        _ => {
            return Err(err(
                name,
                format!("{what}: no `u` and `v` (3-D velocities on the u- and v-points)"),
            ))
        }
    };
    let (ud, vd) = (dims(uv), dims(vv));
    if ud.len() != 4 || vd.len() != 4 {
        return Err(err(
            name,
            format!(
                "{what}: `u` and `v` must be (time, s_rho, eta, xi); `u` has {:?}",
                ud.iter().map(|d| &d.0).collect::<Vec<_>>()
            ),
        ));
    }
    let n = ud[1].1;
    if ud[2].1 != ny || ud[3].1 != nx - 1 || vd[2].1 != ny - 1 || vd[3].1 != nx {
        return Err(err(
            name,
            format!(
                "{what}: `u` is {} x {} and `v` {} x {}, not on the u- and v-points of a {ny} x {nx} rho grid ({ny} x {}, {} x {nx})",
                ud[2].1, ud[3].1, vd[2].1, vd[3].1, nx - 1, ny - 1
            ),
        ));
    }
    // s-coordinates.
    let s = parameter(nc, &["s_rho", "sc_r"])
        .ok_or_else(|| err(name, format!("{what}: no `s_rho` (or CROCO's `sc_r`)")))?;
    let cs = parameter(nc, &["Cs_r"])
        .ok_or_else(|| err(name, format!("{what}: no `Cs_r` (the stretching curve)")))?;
    let hc = parameter(nc, &["hc"])
        .and_then(|v| v.first().copied())
        .ok_or_else(|| err(name, format!("{what}: no `hc` (the critical depth)")))?;
    let vt = match parameter(nc, &["Vtransform"]).and_then(|v| v.first().copied()) {
        Some(v) => v,
        None => match nc
            .global_attribute("VertCoordType")
            .ok()
            .and_then(|a| a.value.as_string())
        {
            Some(t) if t.trim().eq_ignore_ascii_case("NEW") => 2.0,
            _ => 1.0,
        },
    };
    if vt != 1.0 && vt != 2.0 {
        return Err(err(
            name,
            format!("{what}: Vtransform {vt} (1 and 2 are read)"),
        ));
    }
    if s.len() != n || cs.len() != n {
        return Err(err(
            name,
            format!(
                "{what}: `s_rho`/`Cs_r` have {}/{} values for {n} levels",
                s.len(),
                cs.len()
            ),
        ));
    }
    if s.iter().chain(&cs).any(|x| !(-1.0..=0.0).contains(x)) || hc.is_nan() || hc < 0.0 {
        return Err(err(
            name,
            format!("{what}: s_rho and Cs_r must lie in [-1, 0] and hc be at least 0"),
        ));
    }
    // Time.
    let tname = ud[0].0.clone();
    let tvar = ["ocean_time", "time", "scrum_time", tname.as_str()]
        .iter()
        .filter_map(|t| nc.variable(t).ok())
        .find(|v| v.dimensions.len() == 1 && v.dimensions[0].name == tname)
        .ok_or_else(|| {
            err(
                name,
                format!("{what}: no time variable on dimension `{tname}` (ocean_time, time)"),
            )
        })?;
    let raw_t = read_all(nc, name, &tvar.name)?;
    let (t_all, time_units, calendar) = times(name, tvar, &raw_t, start)?;
    let (t0, t1) = match window {
        Some(w) if t_all.len() > 1 => cover(&t_all, w.time.0, w.time.1),
        _ => (0, t_all.len()),
    };
    let tsel = t_all[t0..t1].to_vec();
    let nt = tsel.len();
    // The part of the grid needed.
    let bx = crop(name, &lat, &lon, ny, nx, window)?;
    let (j0, j1, i0, i1) = bx;
    let (cy, cx) = (j1 - j0, i1 - i0);
    let (ui0, ui1) = (i0.saturating_sub(1), i1.min(nx - 1));
    let (vj0, vj1) = (j0.saturating_sub(1), j1.min(ny - 1));
    let u = read_slice(nc, name, "u", &[(t0, t1), (0, n), (j0, j1), (ui0, ui1)])?;
    let v = read_slice(nc, name, "v", &[(t0, t1), (0, n), (vj0, vj1), (i0, i1)])?;
    let zeta = if nc.variable("zeta").is_ok() {
        read_slice(nc, name, "zeta", &[(t0, t1), (j0, j1), (i0, i1)])?
    } else {
        vec![0.0; nt * cy * cx]
    };
    let (latc, lonc, hcrop, angc, maskc) = (
        cropped(&lat, nx, bx),
        cropped(&lon, nx, bx),
        cropped(&h, nx, bx),
        cropped(&angle, nx, bx),
        cropped(&mask, nx, bx),
    );
    let bound = crate::limits::limit_for("velocity_mps").max_abs;
    let nodes = cy * cx;
    let (uw, vw) = (ui1 - ui0, i1 - i0);
    let mut east = vec![f64::NAN; nt * n * nodes];
    let mut north = vec![f64::NAN; nt * n * nodes];
    let mut depth = vec![0.0; nt * n * nodes];
    for it in 0..nt {
        for k in 0..n {
            // Stored top level first (depth increasing).
            let kk = n - 1 - k;
            for j in 0..cy {
                for i in 0..cx {
                    let q = j * cx + i;
                    let (gj, gi) = (j0 + j, i0 + i);
                    let hh = hcrop[q];
                    let z_eta = zeta[(it * cy + j) * cx + i];
                    let z_eta = if z_eta.is_finite() { z_eta } else { 0.0 };
                    let z = if vt == 1.0 {
                        let z0 = hc * s[k] + (hh - hc) * cs[k];
                        z0 + z_eta * (1.0 + z0 / hh)
                    } else {
                        let z0 = (hc * s[k] + hh * cs[k]) / (hc + hh);
                        z_eta + (z_eta + hh) * z0
                    };
                    let out = (it * n + kk) * nodes + q;
                    depth[out] = if hh > 0.0 { -z } else { 0.0 };
                    if maskc[q] == 0.0 || hh.is_nan() || hh <= 0.0 {
                        continue;
                    }
                    // u at xi_u = gi - 1 and gi (the rho point between them), copied at the edges.
                    let ul = if gi >= 1 { Some(gi - 1) } else { None };
                    let ur = if gi < nx - 1 { Some(gi) } else { None };
                    let uat = |x: usize| u[((it * n + k) * cy + j) * uw + (x - ui0)];
                    let uu = mean_of(ul.map(uat), ur.map(uat));
                    let vl = if gj >= 1 { Some(gj - 1) } else { None };
                    let vr = if gj < ny - 1 { Some(gj) } else { None };
                    let vat = |y: usize| v[((it * n + k) * (vj1 - vj0) + (y - vj0)) * vw + i];
                    let vv_ = mean_of(vl.map(vat), vr.map(vat));
                    if uu.abs() > bound || vv_.abs() > bound {
                        return Err(err(
                            name,
                            format!("{what}: a velocity of {} m/s at rho point ({gj}, {gi}): not one any ocean has (bound {bound} m/s)", crate::limits::num(uu.abs().max(vv_.abs()))),
                        ));
                    }
                    let (sa, ca) = angc[q].sin_cos();
                    east[out] = uu * ca - vv_ * sa;
                    north[out] = uu * sa + vv_ * ca;
                }
            }
        }
    }
    let ax = |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|e| err(name, e.to_string()));
    let masked_fraction =
        east.iter().filter(|x| x.is_nan()).count() as f64 / east.len().max(1) as f64;
    let levels = Levels::Columns {
        levels: n,
        depth_m: depth.clone(),
        floor_m: hcrop.clone(),
    };
    let mut grid = CurvilinearGrid::new(
        cy,
        cx,
        latc.clone(),
        lonc.clone(),
        ax("time", tsel.clone())?,
        levels,
        east,
        north,
        plane,
    )
    .map_err(|e| err(name, format!("{what}: {e}")))?;
    if ["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
        if let Some(s0) = start.unix_seconds() {
            grid = grid.with_mission_start_unix(s0);
        }
    }
    let shallowest = depth
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(f64::INFINITY, f64::min);
    let deepest = h
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let info = GridInfo {
        format: format_name(nc),
        variables: vec!["u".into(), "v".into()],
        lat: with_count(span(&lat), ny),
        lon: with_count(span(&lon), nx),
        depth: (shallowest, deepest, n),
        time: (t_all[0], t_all[t_all.len() - 1], t_all.len()),
        time_units,
        calendar,
        masked_fraction,
        time_in_file: true,
        depth_in_file: n > 1,
        members: 1,
        grid: Some(format!(
            "ROMS/CROCO C-grid, {ny} x {nx} rho points, {n} s-levels (Vtransform {vt}, hc {hc} m), u and v averaged to the rho points and rotated by `angle`{}",
            if grid_file.is_some() { ", the grid from grid_file" } else { "" }
        )),
    };
    Ok((Gridded::Curvilinear(grid), info))
}

/// What a CF file on a curvilinear grid holds: the velocity variables and their 2-D
/// coordinates.
struct CfCurvilinear {
    east: String,
    north: String,
    grid_relative: bool,
    coords: Coords,
}

/// Where a CF curvilinear grid's positions come from.
enum Coords {
    /// 2-D latitude and longitude variables.
    TwoD { lat: String, lon: String },
    /// 1-D projected `x`, `y` coordinates and the `grid_mapping` variable that says how.
    Projected {
        y: String,
        x: String,
        mapping: String,
    },
}

/// The velocity and 2-D coordinates of a CF curvilinear file, if it is one.
fn cf_curvilinear(vars: &[NcVariable], names: Option<&[String]>) -> Option<CfCurvilinear> {
    let std_of = |v: &NcVariable| attr_str(v, "standard_name").unwrap_or_default();
    let by_std = |s: &str| vars.iter().find(|v| std_of(v) == s).map(|v| v.name.clone());
    let by_name = |ns: &[&str]| {
        ns.iter()
            .find_map(|n| vars.iter().find(|v| v.name == *n).map(|v| v.name.clone()))
    };
    let (e, n) = match names {
        Some(l) if l.len() >= 2 => (l[0].clone(), l[1].clone()),
        _ => (
            by_std("eastward_sea_water_velocity")
                .or_else(|| by_std("x_sea_water_velocity"))
                .or_else(|| by_std("sea_water_x_velocity"))
                .or_else(|| by_name(&["water_u", "uo", "u"]))?,
            by_std("northward_sea_water_velocity")
                .or_else(|| by_std("y_sea_water_velocity"))
                .or_else(|| by_std("sea_water_y_velocity"))
                .or_else(|| by_name(&["water_v", "vo", "v"]))?,
        ),
    };
    let ev = vars.iter().find(|v| v.name == e)?;
    let d = dims(ev);
    if d.len() < 2 {
        return None;
    }
    let grid_dims = [d[d.len() - 2].0.clone(), d[d.len() - 1].0.clone()];
    let two_d = |v: &NcVariable| {
        v.dimensions.len() == 2
            && v.dimensions[0].name == grid_dims[0]
            && v.dimensions[1].name == grid_dims[1]
    };
    let find = |std: &str, unit: &str| {
        let listed: Vec<String> = attr_str(ev, "coordinates")
            .map(|c| c.split_whitespace().map(String::from).collect())
            .unwrap_or_default();
        vars.iter()
            .filter(|v| two_d(v))
            .find(|v| {
                let u = attr_str(v, "units")
                    .unwrap_or_default()
                    .to_ascii_lowercase();
                (listed.contains(&v.name) || listed.is_empty())
                    && (std_of(v) == std || u.starts_with(unit))
            })
            .map(|v| v.name.clone())
    };
    let coords = match (
        find("latitude", "degrees_n"),
        find("longitude", "degrees_e"),
    ) {
        (Some(lat), Some(lon)) => Coords::TwoD { lat, lon },
        _ => {
            // Projected x/y with a grid mapping (and no 2-D coordinates).
            let mapping = attr_str(ev, "grid_mapping")?;
            let projected = |dim: &str, std: &str| {
                vars.iter()
                    .find(|v| v.name == dim && v.dimensions.len() == 1 && std_of(v) == std)
            };
            let y = projected(&grid_dims[0], "projection_y_coordinate")?;
            let x = projected(&grid_dims[1], "projection_x_coordinate")?;
            Coords::Projected {
                y: y.name.clone(),
                x: x.name.clone(),
                mapping,
            }
        }
    };
    let rel = |name: &str| {
        let s = vars
            .iter()
            .find(|v| v.name == name)
            .map(std_of)
            .unwrap_or_default();
        s.contains("x_sea_water_velocity")
            || s.contains("y_sea_water_velocity")
            || s.starts_with("sea_water_x_velocity")
            || s.starts_with("sea_water_y_velocity")
    };
    Some(CfCurvilinear {
        grid_relative: rel(&e) || rel(&n),
        east: e,
        north: n,
        coords,
    })
}

/// The PROJ string of a CF `grid_mapping` variable: the projections of CF Appendix F that
/// ocean models use, on the ellipsoid the variable gives (WGS-84 by default).
fn proj_string(file: &str, g: &NcVariable) -> Result<String, InputError> {
    let num = |k: &str| -> Option<Vec<f64>> {
        g.attributes
            .iter()
            .find(|a| a.name == k)
            .and_then(|a| a.value.as_f64_vec())
    };
    let one = |k: &str| num(k).and_then(|v| v.first().copied());
    let kind = attr_str(g, "grid_mapping_name").unwrap_or_default();
    // Where the scale is true: a standard parallel, or a scale factor at the origin.
    let true_scale = || match (
        one("standard_parallel"),
        one("scale_factor_at_projection_origin"),
    ) {
        (Some(ts), _) => format!(" +lat_ts={ts}"),
        (None, Some(k)) => format!(" +k_0={k}"),
        _ => String::new(),
    };
    let mut p = match kind.as_str() {
        "polar_stereographic" => {
            let lat0 = one("latitude_of_projection_origin").unwrap_or(90.0);
            let lon0 = one("straight_vertical_longitude_from_pole")
                .or_else(|| one("longitude_of_projection_origin"))
                .unwrap_or(0.0);
            format!("+proj=stere +lat_0={lat0} +lon_0={lon0}{}", true_scale())
        }
        "stereographic" => format!(
            "+proj=stere +lat_0={} +lon_0={} +k_0={}",
            one("latitude_of_projection_origin").unwrap_or(0.0),
            one("longitude_of_projection_origin").unwrap_or(0.0),
            one("scale_factor_at_projection_origin").unwrap_or(1.0)
        ),
        "lambert_conformal_conic" | "albers_conical_equal_area" => {
            let sp = num("standard_parallel").unwrap_or_default();
            let (l1, l2) = match sp.as_slice() {
                [a] => (*a, *a),
                [a, b, ..] => (*a, *b),
                [] => return Err(err(file, format!("grid mapping `{}`: no standard_parallel", g.name))),
            };
            format!(
                "+proj={} +lat_1={l1} +lat_2={l2} +lat_0={} +lon_0={}",
                if kind.starts_with("lambert") { "lcc" } else { "aea" },
                one("latitude_of_projection_origin").unwrap_or(l1),
                one("longitude_of_central_meridian").unwrap_or(0.0)
            )
        }
        "transverse_mercator" => format!(
            "+proj=tmerc +lat_0={} +lon_0={} +k_0={}",
            one("latitude_of_projection_origin").unwrap_or(0.0),
            one("longitude_of_central_meridian").unwrap_or(0.0),
            one("scale_factor_at_central_meridian").unwrap_or(1.0)
        ),
        "mercator" => format!(
            "+proj=merc +lon_0={}{}",
            one("longitude_of_projection_origin").unwrap_or(0.0),
            true_scale()
        ),
        "lambert_azimuthal_equal_area" => format!(
            "+proj=laea +lat_0={} +lon_0={}",
            one("latitude_of_projection_origin").unwrap_or(0.0),
            one("longitude_of_projection_origin").unwrap_or(0.0)
        ),
        other => {
            return Err(err(
                file,
                format!(
                    "grid mapping `{}` is `{other}`: without 2-D latitude/longitude in the file, the projections read are polar_stereographic, stereographic, lambert_conformal_conic, albers_conical_equal_area, transverse_mercator, mercator and lambert_azimuthal_equal_area",
                    g.name
                ),
            ))
        }
    };
    p += &format!(
        " +x_0={} +y_0={}",
        one("false_easting").unwrap_or(0.0),
        one("false_northing").unwrap_or(0.0)
    );
    match (
        one("earth_radius"),
        one("semi_major_axis"),
        one("inverse_flattening"),
        one("semi_minor_axis"),
    ) {
        (Some(r), ..) => p += &format!(" +R={r}"),
        (None, Some(a), Some(rf), _) if rf > 0.0 => p += &format!(" +a={a} +rf={rf}"),
        (None, Some(a), _, Some(b)) => p += &format!(" +a={a} +b={b}"),
        (None, Some(a), None, None) => p += &format!(" +R={a}"),
        _ => p += " +ellps=WGS84",
    }
    Ok(p + " +units=m +no_defs")
}

/// Latitude and longitude (deg) of every node of a projected grid, by the inverse of its
/// CF grid mapping (`proj4rs`), and the PROJ string used.
fn unproject(
    nc: &NcFile,
    file: &str,
    y: &str,
    x: &str,
    mapping: &str,
) -> Result<(Vec<f64>, Vec<f64>, String), InputError> {
    let g = nc.variable(mapping).map_err(|_| {
        err(
            file,
            format!("the grid mapping variable `{mapping}` is not in the file"),
        )
    })?;
    let p = proj_string(file, g)?;
    let from = proj4rs::proj::Proj::from_proj_string(&p)
        .map_err(|e| err(file, format!("grid mapping `{mapping}` ({p}): {e}")))?;
    let to = proj4rs::proj::Proj::from_proj_string("+proj=longlat +ellps=WGS84 +no_defs")
        .map_err(|e| err(file, format!("the geographic frame: {e}")))?;
    let scale = |v: &str| -> Result<f64, InputError> {
        let u = nc
            .variable(v)
            .ok()
            .and_then(|c| attr_str(c, "units"))
            .unwrap_or_else(|| "m".into())
            .to_ascii_lowercase();
        match u.as_str() {
            "m" | "meter" | "meters" | "metre" | "metres" => Ok(1.0),
            "km" | "kilometer" | "kilometers" | "kilometre" | "kilometres" => Ok(1000.0),
            other => Err(err(
                file,
                format!("projected coordinate `{v}` in `{other}` (m or km are read)"),
            )),
        }
    };
    let (sy, sx) = (scale(y)?, scale(x)?);
    let (ys, xs) = (read_all(nc, file, y)?, read_all(nc, file, x)?);
    let (mut lat, mut lon) = (
        Vec::with_capacity(ys.len() * xs.len()),
        Vec::with_capacity(ys.len() * xs.len()),
    );
    for yv in &ys {
        for xv in &xs {
            let mut pt = (xv * sx, yv * sy, 0.0);
            proj4rs::transform::transform(&from, &to, &mut pt).map_err(|e| {
                err(file, format!("grid mapping `{mapping}`: the point x = {xv}, y = {yv} has no latitude/longitude ({e})"))
            })?;
            lon.push(pt.0.to_degrees());
            lat.push(pt.1.to_degrees());
        }
    }
    Ok((lat, lon, p))
}

/// A CF file on a curvilinear grid: `(time, depth, y, x)` (time and depth optional).
fn cf_grid(
    nc: &NcFile,
    name: &str,
    start: &DateTime,
    cf: CfCurvilinear,
    plane: LocalTangentPlane,
    window: Option<Window>,
) -> Result<(Gridded, GridInfo), InputError> {
    let ev = nc
        .variable(&cf.east)
        .map_err(|e| err(name, e.to_string()))?;
    let nv = nc
        .variable(&cf.north)
        .map_err(|e| err(name, e.to_string()))?;
    let d = dims(ev);
    if dims(nv) != d {
        return Err(err(
            name,
            format!("`{}` and `{}` have different dimensions", cf.east, cf.north),
        ));
    }
    let (ny, nx) = (d[d.len() - 2].1, d[d.len() - 1].1);
    if ny < 2 || nx < 2 {
        return Err(err(
            name,
            format!("a curvilinear grid of {ny} x {nx} nodes is too small to interpolate"),
        ));
    }
    let (lat, lon, coord_names, proj) = match &cf.coords {
        Coords::TwoD { lat, lon } => (
            read_all(nc, name, lat)?,
            read_all(nc, name, lon)?,
            format!("`{lat}`, `{lon}`"),
            None,
        ),
        Coords::Projected { y, x, mapping } => {
            let (la, lo, how) = unproject(nc, name, y, x, mapping)?;
            (la, lo, format!("from `{x}`, `{y}` by {how}"), Some(how))
        }
    };
    if lat.len() != ny * nx || lon.len() != ny * nx {
        return Err(err(
            name,
            format!("the coordinates are not on the velocity's {ny} x {nx} grid"),
        ));
    }
    if lat.iter().chain(&lon).any(|x| !x.is_finite()) || lat.iter().any(|x| x.abs() > 90.0) {
        return Err(err(
            name,
            format!("the coordinates ({coord_names}) hold values that are not positions"),
        ));
    }
    // The leading dimensions: time and depth, in that order.
    let lead = &d[..d.len() - 2];
    let mut t_dim: Option<usize> = None;
    let mut z_dim: Option<usize> = None;
    for (k, (dn, _)) in lead.iter().enumerate() {
        let c = nc.variable(dn).ok();
        let units = c
            .and_then(|c| attr_str(c, "units"))
            .unwrap_or_default()
            .to_ascii_lowercase();
        let std = c
            .and_then(|c| attr_str(c, "standard_name"))
            .unwrap_or_default();
        let axis = c
            .and_then(|c| attr_str(c, "axis"))
            .unwrap_or_default()
            .to_ascii_lowercase();
        if units.contains(" since ") || std == "time" || axis == "t" {
            t_dim = Some(k);
        } else if std == "depth"
            || std == "altitude"
            || axis == "z"
            || ["depth", "lev", "level", "z", "deptht"].contains(&dn.to_ascii_lowercase().as_str())
        {
            z_dim = Some(k);
        } else {
            return Err(err(
                name,
                format!("dimension `{dn}` of `{}` is not time or depth", cf.east),
            ));
        }
    }
    if matches!((t_dim, z_dim), (Some(a), Some(b)) if a > b) {
        return Err(err(
            name,
            format!(
                "`{}` has depth before time: (time, depth, y, x) is read",
                cf.east
            ),
        ));
    }
    let (t_all, time_units, calendar) = match t_dim {
        Some(k) => {
            let tv = nc.variable(&lead[k].0).map_err(|_| {
                err(
                    name,
                    format!("dimension `{}` has no coordinate variable", lead[k].0),
                )
            })?;
            let raw = read_all(nc, name, &lead[k].0)?;
            times(name, tv, &raw, start)?
        }
        None => (vec![0.0], "none".into(), "standard".into()),
    };
    let depths = match z_dim {
        Some(k) => {
            let zv = nc.variable(&lead[k].0).map_err(|_| {
                err(
                    name,
                    format!("dimension `{}` has no coordinate variable", lead[k].0),
                )
            })?;
            let up = attr_str(zv, "positive").is_some_and(|p| p.eq_ignore_ascii_case("up"))
                || attr_str(zv, "standard_name").as_deref() == Some("altitude");
            let raw = read_all(nc, name, &lead[k].0)?;
            raw.iter()
                .map(|z| if up { -z } else { *z })
                .collect::<Vec<f64>>()
        }
        None => vec![0.0],
    };
    let reversed = depths.len() > 1 && depths[0] > depths[depths.len() - 1];
    let (t0, t1) = match window {
        Some(w) if t_all.len() > 1 => cover(&t_all, w.time.0, w.time.1),
        _ => (0, t_all.len()),
    };
    let bx = crop(name, &lat, &lon, ny, nx, window)?;
    let (j0, j1, i0, i1) = bx;
    let (cy, cx) = (j1 - j0, i1 - i0);
    let mut ranges = Vec::new();
    if t_dim.is_some() {
        ranges.push((t0, t1));
    }
    if z_dim.is_some() {
        ranges.push((0, depths.len()));
    }
    ranges.push((j0, j1));
    ranges.push((i0, i1));
    let ue = read_slice(nc, name, &cf.east, &ranges)?;
    let vn = read_slice(nc, name, &cf.north, &ranges)?;
    let (latc, lonc) = (cropped(&lat, nx, bx), cropped(&lon, nx, bx));
    // The angle of the grid's x direction from east, from the coordinates.
    let angle: Vec<f64> = if cf.grid_relative {
        (0..cy * cx)
            .map(|q| {
                let i = q % cx;
                let (a, b) = (
                    if i > 0 { q - 1 } else { q },
                    if i + 1 < cx { q + 1 } else { q },
                );
                let dlat = latc[b] - latc[a];
                let dlon = (lonc[b] - lonc[a] + 180.0).rem_euclid(360.0) - 180.0;
                // Metres per degree on WGS-84 at the node.
                let (m_lat, m_lon) = LocalTangentPlane::new(latc[q], lonc[q]).metres_per_degree();
                (dlat * m_lat).atan2(dlon * m_lon)
            })
            .collect()
    } else {
        vec![0.0; cy * cx]
    };
    let nt = t1 - t0;
    let nk = depths.len();
    let nodes = cy * cx;
    let bound = crate::limits::limit_for("velocity_mps").max_abs;
    let mut east = vec![f64::NAN; nt * nk * nodes];
    let mut north = vec![f64::NAN; nt * nk * nodes];
    for it in 0..nt {
        for k in 0..nk {
            let kk = if reversed { nk - 1 - k } else { k };
            for (q, ang) in angle.iter().enumerate() {
                let src = (it * nk + k) * nodes + q;
                let (u, v) = (ue[src], vn[src]);
                if u.abs() > bound || v.abs() > bound {
                    return Err(err(
                        name,
                        format!(
                            "a velocity of {} m/s: not one any ocean has (bound {bound} m/s)",
                            crate::limits::num(u.abs().max(v.abs()))
                        ),
                    ));
                }
                let (sa, ca) = ang.sin_cos();
                let out = (it * nk + kk) * nodes + q;
                east[out] = u * ca - v * sa;
                north[out] = u * sa + v * ca;
            }
        }
    }
    let mut zs = depths.clone();
    if reversed {
        zs.reverse();
    }
    let ax = |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|e| err(name, e.to_string()));
    let masked_fraction =
        east.iter().filter(|x| x.is_nan()).count() as f64 / east.len().max(1) as f64;
    let mut grid = CurvilinearGrid::new(
        cy,
        cx,
        latc,
        lonc,
        ax("time", t_all[t0..t1].to_vec())?,
        Levels::Fixed(ax("depth", zs.clone())?),
        east,
        north,
        plane,
    )
    .map_err(|e| err(name, e.to_string()))?;
    if ["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
        if let Some(s0) = start.unix_seconds() {
            grid = grid.with_mission_start_unix(s0);
        }
    }
    let mapping = attr_str(ev, "grid_mapping")
        .and_then(|m| {
            nc.variable(&m)
                .ok()
                .and_then(|v| attr_str(v, "grid_mapping_name"))
        })
        .map(|m| format!(" on a {m} projection"))
        .unwrap_or_default();
    let info = GridInfo {
        format: format_name(nc),
        variables: vec![cf.east, cf.north],
        lat: with_count(span(&lat), ny),
        lon: with_count(span(&lon), nx),
        depth: (zs[0], zs[zs.len() - 1], zs.len()),
        time: (t_all[0], t_all[t_all.len() - 1], t_all.len()),
        time_units,
        calendar,
        masked_fraction,
        time_in_file: t_dim.is_some(),
        depth_in_file: z_dim.is_some(),
        members: 1,
        grid: Some(format!(
            "curvilinear{mapping}, {ny} x {nx} nodes, {} ({coord_names}){}",
            if proj.is_some() {
                "latitude/longitude computed"
            } else {
                "2-D latitude/longitude"
            },
            if cf.grid_relative {
                "; velocities along the grid's axes rotated to east/north"
            } else {
                ""
            }
        )),
    };
    Ok((Gridded::Curvilinear(grid), info))
}
