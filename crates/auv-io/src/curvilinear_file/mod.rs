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

mod cf;
mod roms;

use cf::{cf_curvilinear, cf_grid};
use roms::roms;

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
