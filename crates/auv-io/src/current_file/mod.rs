//! Gridded current files: NetCDF (NetCDF-4/HDF5 and classic, read by the pure-Rust
//! `netcdf-reader`) following the CF conventions, and the CSV layout of MBARI's LRAUV
//! simulator. The velocity is found by `standard_name` (`eastward_sea_water_velocity`, ...)
//! or by the common names (HYCOM `water_u`/`water_v`, Copernicus Marine `uo`/`vo`, `u`/`v`);
//! `scale_factor`/`add_offset` are applied and `_FillValue`/`missing_value` become the land
//! mask; CF time units (`hours since 2000-01-01 00:00:00`) on the standard, proleptic
//! Gregorian, Julian, 365-day, 366-day and 360-day calendars; longitudes 0..360 or -180..180;
//! depth positive down or altitude positive up; axes in any order and either direction. Only
//! the part of the file the mission needs (its area and time window) is read.

use crate::InputError;
use auv_core::current::grid::{Axis, GridCurrent, LocalTangentPlane};
use netcdf_reader::{NcFile, NcSliceInfo, NcSliceInfoElem};
use std::path::Path;

/// Where a current file's bytes are: a file on disk, or a NetCDF image in memory (a dataset
/// handed over by a program without writing a file, as the Python package's
/// `GridCurrent.from_xarray` does). Both are read by the same code.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// A file (NetCDF, or an LRAUV CSV by its `.csv` extension).
    File(&'a Path),
    /// A NetCDF file's bytes, and the name errors call it by.
    Memory {
        /// What errors call it (for example `<xarray dataset 1>`).
        name: &'a str,
        /// The bytes of a NetCDF file (classic or NetCDF-4).
        bytes: &'a [u8],
    },
}

impl<'a> From<&'a Path> for Source<'a> {
    fn from(p: &'a Path) -> Self {
        Self::File(p)
    }
}

impl Source<'_> {
    /// The name errors give.
    pub fn name(&self) -> String {
        match self {
            Self::File(p) => p.display().to_string(),
            Self::Memory { name, .. } => name.to_string(),
        }
    }

    /// An LRAUV CSV file (by its extension).
    pub fn is_csv(&self) -> bool {
        match self {
            Self::File(p) => p.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")),
            Self::Memory { .. } => false,
        }
    }

    /// Opens it as NetCDF.
    pub fn open(&self) -> Result<NcFile, InputError> {
        match self {
            Self::File(p) => NcFile::open(p),
            Self::Memory { bytes, .. } => NcFile::from_bytes(bytes),
        }
        .map_err(|e| err(&self.name(), format!("cannot read as NetCDF: {e}")))
    }
}

/// What a current file holds, for `current-info` and error messages.
#[derive(Clone, Debug, PartialEq)]
pub struct GridInfo {
    /// `NetCDF-4`, `NetCDF classic` or `LRAUV CSV`.
    pub format: String,
    /// The velocity variables used (east, north, optional up).
    pub variables: Vec<String>,
    /// Latitude range (deg) and number of points.
    pub lat: (f64, f64, usize),
    /// Longitude range (deg) and number of points.
    pub lon: (f64, f64, usize),
    /// Depth range (m, positive down) and number of levels.
    pub depth: (f64, f64, usize),
    /// Time range (s relative to the reference time) and number of times.
    pub time: (f64, f64, usize),
    /// The time units as written (or `none`).
    pub time_units: String,
    /// The calendar.
    pub calendar: String,
    /// Fraction of masked values.
    pub masked_fraction: f64,
    /// Whether the file has a time axis (a file without one holds a steady field).
    pub time_in_file: bool,
    /// Whether the file has a depth axis (a file without one holds a depth-independent field).
    pub depth_in_file: bool,
    /// What kind of grid, when it is not a regular latitude/longitude one (curvilinear, ROMS).
    pub grid: Option<String>,
    /// Ensemble members in the file (1 without a member dimension).
    pub members: usize,
}

/// The part of a file a mission needs: an area (deg) and a time window (s after the mission
/// start), each with some margin added by the reader.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Latitude range (deg).
    pub lat: (f64, f64),
    /// Longitude range (deg, -180..180).
    pub lon: (f64, f64),
    /// Mission time range (s).
    pub time: (f64, f64),
}

impl Window {
    /// Margin around the points (deg).
    pub const MARGIN_DEG: f64 = 0.05;

    /// The area around the geographic points `geo` (latitude, longitude in deg), with a margin
    /// of [`Self::MARGIN_DEG`], over the mission times `time` (s).
    pub fn around(geo: impl IntoIterator<Item = (f64, f64)>, time: (f64, f64)) -> Self {
        let (mut la0, mut la1, mut lo0, mut lo1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (la, lo) in geo {
            la0 = la0.min(la);
            la1 = la1.max(la);
            lo0 = lo0.min(lo);
            lo1 = lo1.max(lo);
        }
        let m = Self::MARGIN_DEG;
        Self {
            lat: (la0 - m, la1 + m),
            lon: (lo0 - m, lo1 + m),
            time,
        }
    }
}

pub(crate) fn err(file: &str, reason: impl Into<String>) -> InputError {
    InputError::file(file, reason)
}

mod attributes;
mod cf_time;
mod lrauv;

pub(crate) use attributes::{attr_str, packing_is_finite};

pub use cf_time::{parse_time_units, Calendar, DateTime};
use lrauv::load_lrauv_csv;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Time,
    Depth,
    Lat,
    Lon,
    /// An ensemble's member (CF `standard_name = "realization"`).
    Member,
}

fn role(name: &str, coord: Option<&netcdf_reader::NcVariable>) -> Option<Role> {
    let get = |k: &str| {
        coord
            .and_then(|c| attr_str(c, k))
            .unwrap_or_default()
            .to_ascii_lowercase()
    };
    let (std, units, axis, n) = (
        get("standard_name"),
        get("units"),
        get("axis"),
        name.to_ascii_lowercase(),
    );
    // A projected coordinate (x/y in metres or kilometres on a map projection) is never a
    // latitude or a longitude, whatever its `axis` says.
    let projected = std.starts_with("projection_")
        || std.starts_with("grid_")
        || [
            "m",
            "km",
            "meter",
            "meters",
            "metre",
            "metres",
            "kilometer",
            "kilometers",
        ]
        .contains(&units.as_str());
    if std == "realization" || ["member", "realization", "ensemble", "number"].contains(&n.as_str())
    {
        Some(Role::Member)
    } else if std == "time" || axis == "t" || units.contains(" since ") || n == "time" || n == "t" {
        Some(Role::Time)
    } else if projected && (axis == "x" || axis == "y" || std.starts_with("projection_")) {
        None
    } else if std == "latitude"
        || axis == "y"
        || units.starts_with("degrees_n")
        || units == "degree_north"
        || n == "lat"
        || n == "latitude"
    {
        Some(Role::Lat)
    } else if std == "longitude"
        || axis == "x"
        || units.starts_with("degrees_e")
        || units == "degree_east"
        || n == "lon"
        || n == "longitude"
    {
        Some(Role::Lon)
    } else if std == "depth"
        || std == "altitude"
        || axis == "z"
        || ["depth", "lev", "level", "z", "altitude", "deptht"].contains(&n.as_str())
    {
        Some(Role::Depth)
    } else {
        None
    }
}

/// The depth (m, positive down) of a scalar depth coordinate of velocity `ue`: a 0-D variable
/// named in its `coordinates` attribute, or any 0-D variable that is a depth (by
/// `standard_name` `depth`/`altitude`, `axis = "Z"`, or the name `depth`).
fn scalar_depth(nc: &NcFile, vars: &[netcdf_reader::NcVariable], ue: &str) -> Option<f64> {
    let listed: Vec<String> = vars
        .iter()
        .find(|v| v.name == ue)
        .and_then(|v| attr_str(v, "coordinates"))
        .map(|c| c.split_whitespace().map(String::from).collect())
        .unwrap_or_default();
    let v = vars.iter().find(|v| {
        let std = attr_str(v, "standard_name").unwrap_or_default();
        let axis = attr_str(v, "axis").unwrap_or_default();
        v.dimensions.is_empty()
            && (listed.is_empty() || listed.contains(&v.name))
            && (std == "depth"
                || std == "altitude"
                || axis.eq_ignore_ascii_case("z")
                || v.name.eq_ignore_ascii_case("depth"))
    })?;
    let d = *nc.read_variable_as_f64(&v.name).ok()?.iter().next()?;
    let up = attr_str(v, "positive").is_some_and(|p| p.eq_ignore_ascii_case("up"))
        || attr_str(v, "standard_name").as_deref() == Some("altitude");
    d.is_finite().then_some(if up { -d } else { d })
}

/// The selection of the index ranges `[a, b)`, one per dimension.
pub(crate) fn slice_of(ranges: &[(usize, usize)]) -> NcSliceInfo {
    NcSliceInfo {
        selections: ranges
            .iter()
            .map(|&(a, b)| NcSliceInfoElem::Slice {
                start: a as u64,
                end: b as u64,
                step: 1,
            })
            .collect(),
    }
}

/// Index range `[a, b)` of sorted-or-reversed `values` that covers `[lo, hi]` plus one cell.
pub(crate) fn cover(values: &[f64], lo: f64, hi: f64) -> (usize, usize) {
    let n = values.len();
    if n <= 2 {
        return (0, n);
    }
    let inside = |v: f64| v >= lo && v <= hi;
    let idx: Vec<usize> = (0..n).filter(|&i| inside(values[i])).collect();
    let (mut a, mut b) = match (idx.first(), idx.last()) {
        (Some(&a), Some(&b)) => (a, b + 1),
        _ => {
            // The window falls between two values: take the pair around it.
            let mid = 0.5 * (lo + hi);
            let i = (0..n - 1)
                .find(|&i| (values[i] - mid) * (values[i + 1] - mid) <= 0.0)
                .unwrap_or(0);
            (i, i + 2)
        }
    };
    a = a.saturating_sub(1);
    b = (b + 1).min(n);
    (a, b)
}

/// Reads a NetCDF or LRAUV CSV current file into a grid in the mission's NED frame. `start`
/// is the mission start in the file's time axis, `variables` overrides the detection,
/// `window` (when known) limits what is read.
pub fn load_grid(
    path: &Path,
    start: &DateTime,
    variables: Option<&[String]>,
    plane: LocalTangentPlane,
    window: Option<Window>,
) -> Result<(GridCurrent, GridInfo), InputError> {
    load_grid_member(Source::File(path), start, variables, plane, window, None)
}

/// The number of ensemble members of a current file: the size of its member dimension (CF
/// `standard_name = "realization"`, or named `member`, `realization`, `ensemble`, `number`);
/// `None` for a file without one (or a CSV).
pub fn member_count<'a>(source: impl Into<Source<'a>>) -> Result<Option<usize>, InputError> {
    let source = source.into();
    let name = source.name();
    if source.is_csv() {
        return Ok(None);
    }
    let nc = source.open()?;
    let dims = nc
        .dimensions()
        .map_err(|e| err(&name, format!("cannot list dimensions: {e}")))?;
    let vars = nc
        .variables()
        .map_err(|e| err(&name, format!("cannot list variables: {e}")))?;
    Ok(dims
        .iter()
        .find(|d| role(&d.name, vars.iter().find(|v| v.name == d.name)) == Some(Role::Member))
        .map(|d| d.size as usize))
}

/// [`load_grid`] of ensemble member `member` (0-based, along the file's member dimension); a
/// file with several members needs one named, a file without a member dimension none.
pub fn load_grid_member(
    source: Source<'_>,
    start: &DateTime,
    variables: Option<&[String]>,
    plane: LocalTangentPlane,
    window: Option<Window>,
    member: Option<usize>,
) -> Result<(GridCurrent, GridInfo), InputError> {
    let name = source.name();
    if let Source::File(path) = source {
        if source.is_csv() {
            return load_lrauv_csv(path, plane);
        }
    }
    let nc = source.open()?;
    let vars = nc
        .variables()
        .map_err(|e| err(&name, format!("cannot list variables: {e}")))?;
    let by_std = |s: &str| {
        vars.iter()
            .find(|v| attr_str(v, "standard_name").as_deref() == Some(s))
            .map(|v| v.name.clone())
    };
    let by_name = |ns: &[&str]| {
        ns.iter()
            .find_map(|n| vars.iter().find(|v| v.name == *n).map(|v| v.name.clone()))
    };
    // ROMS and CROCO native files (C-grid, terrain-following s-coordinates) are recognized and
    // refused plainly.
    if vars
        .iter()
        .any(|v| ["lat_rho", "mask_rho", "s_rho", "Cs_r"].contains(&v.name.as_str()))
    {
        return Err(err(
            &name,
            "a ROMS/CROCO native file (C-grid with s-coordinates: lat_rho, mask_rho, s_rho): read it with curvilinear_file::load_field (as scenarios and current-info do); load_grid reads regular latitude/longitude grids",
        ));
    }
    let (ue, vn, wu) = match variables {
        Some(list) => {
            if !(2..=3).contains(&list.len()) {
                return Err(InputError::key(
                    &name,
                    "current.variables",
                    "give 2 (east, north) or 3 (east, north, up) variable names",
                ));
            }
            for v in list {
                if !vars.iter().any(|x| &x.name == v) {
                    return Err(InputError::key(
                        &name,
                        "current.variables",
                        format!("no variable `{v}` in the file"),
                    ));
                }
            }
            (list[0].clone(), list[1].clone(), list.get(2).cloned())
        }
        None => {
            let e =
                by_std("eastward_sea_water_velocity").or_else(|| by_name(&["water_u", "uo", "u"]));
            let n =
                by_std("northward_sea_water_velocity").or_else(|| by_name(&["water_v", "vo", "v"]));
            let u =
                by_std("upward_sea_water_velocity").or_else(|| by_name(&["water_w", "wo", "w"]));
            match (e, n) {
                (Some(e), Some(n)) => (e, n, u),
                _ => {
                    return Err(err(
                        &name,
                        "no eastward/northward sea water velocity found (standard_name eastward_sea_water_velocity, or water_u/water_v, uo/vo, u/v); name them with current.variables",
                    ))
                }
            }
        }
    };
    // Velocities relative to a grid's axes are not eastward and northward.
    for v in [&ue, &vn] {
        let std = vars
            .iter()
            .find(|x| &x.name == v)
            .and_then(|x| attr_str(x, "standard_name"))
            .unwrap_or_default();
        if std.contains("x_sea_water_velocity")
            || std.contains("y_sea_water_velocity")
            || std.starts_with("sea_water_x_velocity")
            || std.starts_with("sea_water_y_velocity")
        {
            return Err(err(
                &name,
                format!(
                    "`{v}` is `{std}`: velocity along the grid's axes, not eastward/northward, and this file gives no grid to rotate it by (2-D latitude/longitude or a grid mapping)"
                ),
            ));
        }
    }
    let uvar = nc.variable(&ue).map_err(|e| err(&name, e.to_string()))?;
    let dims: Vec<String> = uvar.dimensions.iter().map(|d| d.name.clone()).collect();
    for other in std::iter::once(&vn).chain(wu.iter()) {
        let o = nc.variable(other).map_err(|e| err(&name, e.to_string()))?;
        let od: Vec<&str> = o.dimensions.iter().map(|d| d.name.as_str()).collect();
        if od != dims.iter().map(|s| s.as_str()).collect::<Vec<_>>() {
            return Err(err(
                &name,
                format!("`{other}` has dimensions {od:?}, `{ue}` has {dims:?}"),
            ));
        }
    }
    // Each dimension's role and coordinate values.
    let mut roles = Vec::with_capacity(dims.len());
    let mut coords: Vec<Vec<f64>> = Vec::with_capacity(dims.len());
    let (mut time_units, mut calendar) = ("none".to_string(), "standard".to_string());
    let mut time_scale_ref: Option<(f64, DateTime)> = None;
    let mut depth_sign = 1.0;
    for d in &dims {
        let coord = vars.iter().find(|v| &v.name == d);
        let r = role(d, coord).ok_or_else(|| {
            let std = coord.and_then(|c| attr_str(c, "standard_name")).unwrap_or_default();
            let units = coord.and_then(|c| attr_str(c, "units")).unwrap_or_default();
            if std.starts_with("projection_") || ["m", "km"].contains(&units.as_str()) {
                err(
                    &name,
                    format!(
                        "dimension `{d}` of `{ue}` is a projected coordinate ({}{units}), not latitude or longitude, and the file gives neither 2-D latitude/longitude variables nor a grid mapping (CF `grid_mapping`) to place it by",
                        if std.is_empty() { String::new() } else { format!("{std}, ") }
                    ),
                )
            } else {
                err(
                    &name,
                    format!("dimension `{d}` of `{ue}` is not time, depth, latitude or longitude"),
                )
            }
        })?;
        if roles.contains(&r) {
            return Err(err(&name, format!("two dimensions of `{ue}` are {r:?}")));
        }
        let values: Vec<f64> = match coord {
            Some(_) => nc
                .read_variable_as_f64(d)
                .map_err(|e| err(&name, format!("cannot read `{d}`: {e}")))?
                .iter()
                .copied()
                .collect(),
            None => {
                return Err(err(
                    &name,
                    format!("dimension `{d}` has no coordinate variable"),
                ))
            }
        };
        if r == Role::Time {
            let c = coord.unwrap();
            time_units = attr_str(c, "units")
                .ok_or_else(|| err(&name, format!("time coordinate `{d}` has no units")))?;
            calendar = attr_str(c, "calendar")
                .unwrap_or_else(|| "standard".into())
                .to_ascii_lowercase();
            let parsed = parse_time_units(&time_units).ok_or_else(|| {
                err(
                    &name,
                    format!("time units `{time_units}` are not `<unit> since <date>`"),
                )
            })?;
            if DateTime::parse("2000-01-01")
                .and_then(|x| x.days(&calendar))
                .is_none()
            {
                return Err(err(&name, format!("unknown calendar `{calendar}`")));
            }
            time_scale_ref = Some(parsed);
        }
        if r == Role::Depth {
            let c = coord.unwrap();
            let up = attr_str(c, "positive").is_some_and(|p| p.eq_ignore_ascii_case("up"))
                || attr_str(c, "standard_name").as_deref() == Some("altitude");
            depth_sign = if up { -1.0 } else { 1.0 };
        }
        roles.push(r);
        coords.push(values);
    }
    let members = roles
        .iter()
        .position(|r| *r == Role::Member)
        .map(|k| coords[k].len());
    match (members, member) {
        (Some(0), _) => {
            return Err(err(
                &name,
                "its member dimension is empty: the file holds no ensemble member",
            ))
        }
        (Some(n), None) if n > 1 => {
            return Err(InputError::key(
                &name,
                "current.member",
                format!("the file holds {n} ensemble members: set member = k (0 to {}) to plan one, or [ensemble] members = \"all\" to sweep them", n - 1),
            ))
        }
        (Some(n), Some(k)) if k >= n => {
            return Err(InputError::key(
                &name,
                "current.member",
                format!("member {k}: the file holds {n} (0 to {})", n - 1),
            ))
        }
        (None, Some(k)) if k > 0 => {
            return Err(InputError::key(
                &name,
                "current.member",
                "the file has no member dimension",
            ))
        }
        _ => {}
    }
    if !roles.contains(&Role::Lat) || !roles.contains(&Role::Lon) {
        return Err(err(
            &name,
            format!("`{ue}` needs latitude and longitude dimensions, has {dims:?}"),
        ));
    }
    // Mission-relative times.
    for (k, r) in roles.iter().enumerate() {
        if *r == Role::Time {
            let (scale, reference) = time_scale_ref.unwrap();
            let offset = reference.seconds_since(start, &calendar).ok_or_else(|| {
                err(
                    &name,
                    format!(
                        "the mission start {:04}-{:02}-{:02} or the time units' reference date does not exist in the file's calendar `{calendar}`",
                        start.year, start.month, start.day
                    ),
                )
            })?;
            coords[k] = coords[k].iter().map(|v| v * scale + offset).collect();
        }
        if *r == Role::Depth {
            coords[k] = coords[k].iter().map(|v| v * depth_sign).collect();
        }
    }
    // The part needed.
    let lon_360 = roles
        .iter()
        .zip(&coords)
        .any(|(r, c)| *r == Role::Lon && c.iter().any(|v| *v > 180.0));
    let ranges: Vec<(usize, usize)> = roles
        .iter()
        .zip(&coords)
        .map(|(r, c)| match (window, r) {
            (Some(w), Role::Lat) => cover(c, w.lat.0, w.lat.1),
            // A global longitude axis is read whole: the cell that closes it across the
            // antimeridian needs both of its ends.
            (Some(_), Role::Lon) if auv_core::current::grid::spans_the_globe(c) => (0, c.len()),
            (Some(w), Role::Lon) => {
                let (a, b) = if lon_360 {
                    (w.lon.0.rem_euclid(360.0), w.lon.1.rem_euclid(360.0))
                } else {
                    w.lon
                };
                if a <= b {
                    cover(c, a, b)
                } else {
                    (0, c.len())
                }
            }
            (Some(w), Role::Time) => cover(c, w.time.0, w.time.1),
            (_, Role::Member) => {
                let k = member.unwrap_or(0);
                (k, k + 1)
            }
            _ => (0, c.len()),
        })
        .collect();
    let sel = slice_of(&ranges);
    // Packing that is not a number would unpack every value to NaN, which reads as land.
    for v in [Some(&ue), Some(&vn), wu.as_ref()].into_iter().flatten() {
        if let Some(var) = vars.iter().find(|x| &x.name == v) {
            packing_is_finite(&name, var)?;
        }
    }
    let read = |v: &str| {
        nc.read_variable_slice_unpacked_masked(v, &sel)
            .map_err(|e| err(&name, format!("cannot read `{v}`: {e}")))
    };
    // Fill values are the mask (NaN); any other value must be a velocity an ocean has.
    let check = |v: &str, a: &ndarray::ArrayD<f64>| -> Result<(), InputError> {
        let bound = crate::limits::limit_for("velocity_mps").max_abs;
        match a
            .indexed_iter()
            .find(|(_, x)| !x.is_nan() && x.abs() > bound)
        {
            Some((ix, x)) => {
                let at: Vec<usize> = ndarray::Dimension::slice(&ix)
                    .iter()
                    .zip(&ranges)
                    .map(|(i, r)| i + r.0)
                    .collect();
                Err(err(
                    &name,
                    format!(
                        "variable `{v}` at index {at:?} is {} m/s: not a velocity any ocean has (bound {bound} m/s); fill values are a mask, but this value is not the variable's fill value",
                        crate::limits::num(*x)
                    ),
                ))
            }
            None => Ok(()),
        }
    };
    let (du, dv) = (read(&ue)?, read(&vn)?);
    check(&ue, &du)?;
    check(&vn, &dv)?;
    let dw = match &wu {
        Some(w) => {
            let a = read(w)?;
            check(w, &a)?;
            Some(a)
        }
        None => None,
    };
    // No depth dimension: a scalar depth coordinate (CF: a 0-D variable such as Copernicus
    // Marine's surface `depth = 0.494`) makes the file one level at that depth.
    let scalar_depth = if roles.contains(&Role::Depth) {
        None
    } else {
        scalar_depth(&nc, vars, &ue)
    };
    // A file one point wide in latitude or longitude has no extent to interpolate over.
    for (r, what) in [(Role::Lat, "latitude"), (Role::Lon, "longitude")] {
        if let Some(k) = roles.iter().position(|x| *x == r) {
            if coords[k].len() < 2 {
                return Err(err(
                    &name,
                    format!(
                        "its grid has a single {what} ({}): a current file needs two or more latitudes and longitudes around the mission to interpolate between",
                        coords[k].first().map_or("none".into(), |x| crate::limits::num(*x))
                    ),
                ));
            }
        }
    }
    // Axes in our order (time, depth, lat, lon), increasing.
    let order = [Role::Time, Role::Depth, Role::Lat, Role::Lon];
    let mut axes: Vec<Vec<f64>> = Vec::new();
    let mut src_axis: Vec<Option<usize>> = Vec::new();
    let mut reversed: Vec<bool> = Vec::new();
    for r in order {
        match roles.iter().position(|x| *x == r) {
            Some(k) => {
                let (a, b) = ranges[k];
                let mut v = coords[k][a..b].to_vec();
                let rev = v.len() > 1 && v[0] > v[v.len() - 1];
                if rev {
                    v.reverse();
                }
                axes.push(v);
                src_axis.push(Some(k));
                reversed.push(rev);
            }
            None => {
                axes.push(vec![match (r, scalar_depth) {
                    (Role::Depth, Some(d)) => d,
                    _ => 0.0,
                }]);
                src_axis.push(None);
                reversed.push(false);
            }
        }
    }
    let shape: Vec<usize> = axes.iter().map(|a| a.len()).collect();
    let flatten = |a: &ndarray::ArrayD<f64>| -> Vec<f64> {
        let mut out = Vec::with_capacity(shape.iter().product());
        let mut idx = vec![0usize; roles.len()];
        for it in 0..shape[0] {
            for iz in 0..shape[1] {
                for iy in 0..shape[2] {
                    for ix in 0..shape[3] {
                        for (o, &i) in [it, iz, iy, ix].iter().enumerate() {
                            if let Some(k) = src_axis[o] {
                                idx[k] = if reversed[o] { shape[o] - 1 - i } else { i };
                            }
                        }
                        out.push(a[idx.as_slice()]);
                    }
                }
            }
        }
        out
    };
    let (e, n, w) = (flatten(&du), flatten(&dv), dw.as_ref().map(flatten));
    let ax =
        |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|e| err(&name, e.to_string()));
    let [t, z, la, lo]: [Vec<f64>; 4] = axes.try_into().expect("four axes");
    let info_axes = (t.clone(), z.clone(), la.clone(), lo.clone());
    let g = GridCurrent::new(
        ax("time", t)?,
        ax("depth", z)?,
        ax("latitude", la)?,
        ax("longitude", lo)?,
        e,
        n,
        w,
        plane,
    )
    .map_err(|e| err(&name, e.to_string()))?;
    // The whole file's extent per axis (ours: time, depth, lat, lon), for messages.
    let full = |r: Role| {
        if let (Role::Depth, Some(d)) = (r, scalar_depth) {
            return (d, d);
        }
        roles.iter().position(|x| *x == r).map_or((0.0, 0.0), |k| {
            let c = &coords[k];
            let (a, b) = (c[0], c[c.len() - 1]);
            (a.min(b), a.max(b))
        })
    };
    let mut g = g.with_file_extent([
        full(Role::Time),
        full(Role::Depth),
        full(Role::Lat),
        full(Role::Lon),
    ]);
    if ["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
        if let Some(s0) = start.unix_seconds() {
            g = g.with_mission_start_unix(s0);
        }
    }
    let span = |v: &[f64]| (v[0], v[v.len() - 1], v.len());
    let info = GridInfo {
        format: match format!("{:?}", nc.format()).as_str() {
            "Nc4" => "NetCDF-4 (HDF5)".to_string(),
            "Nc4Classic" => "NetCDF-4 classic model (HDF5)".to_string(),
            "Classic" => "NetCDF-3 classic".to_string(),
            "Offset64" => "NetCDF-3 64-bit offset".to_string(),
            other => format!("NetCDF ({other})"),
        },
        variables: std::iter::once(ue)
            .chain(std::iter::once(vn))
            .chain(wu)
            .collect(),
        time: span(&info_axes.0),
        depth: span(&info_axes.1),
        lat: span(&info_axes.2),
        lon: span(&info_axes.3),
        time_units,
        calendar,
        masked_fraction: g.masked_fraction(),
        time_in_file: roles.contains(&Role::Time),
        depth_in_file: roles.contains(&Role::Depth) || scalar_depth.is_some(),
        grid: None,
        members: members.unwrap_or(1),
    };
    Ok((g, info))
}
