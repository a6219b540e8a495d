//! `current-info FILE --sample POINTS.csv`: a current file read at given points exactly as the
//! planner reads it (the same reader, the same interpolation, the same rules for snapshots and
//! single levels), so that a user can compare it with an independent reading.
//!
//! Points in: a CSV with header `lat_deg,lon_deg,depth_m,time_iso` (ISO 8601 times). Out: the
//! same rows with `east_mps,north_mps,status,reason`: `status` is `ok`, `masked` (land or
//! missing data) or `outside` (beyond the file in space or time, or below a single level), the
//! reason saying which.

use crate::current_file::{DateTime, Window};
use crate::InputError;
use auv_core::current::grid::LocalTangentPlane;
use auv_core::current::{CurrentError, CurrentField};
use auv_core::Vector3;
use std::path::Path;

/// How the file is to be read, as a scenario's `[current]` says it.
#[derive(Clone, Debug, Default)]
pub struct SampleOptions {
    /// `variables`: the east, north (and up) variable names.
    pub variables: Option<Vec<String>>,
    /// `steady = true`: a one-time file holds at every time.
    pub steady: bool,
    /// `vertical = "uniform"`: a one-level file holds at every depth.
    pub vertical_uniform: bool,
    /// `grid_file`: a ROMS/CROCO file's grid, when kept in its own file.
    pub grid_file: Option<std::path::PathBuf>,
    /// `member`: the ensemble member of a file with a member dimension.
    pub member: Option<usize>,
}

/// One point read.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SampledPoint {
    /// Latitude (deg).
    pub lat_deg: f64,
    /// Longitude (deg).
    pub lon_deg: f64,
    /// Depth (m, positive down).
    pub depth_m: f64,
    /// The time as given.
    pub time_iso: String,
    /// Eastward velocity (m/s), when `status` is `ok`.
    pub east_mps: Option<f64>,
    /// Northward velocity (m/s), when `status` is `ok`.
    pub north_mps: Option<f64>,
    /// `ok`, `masked` or `outside`.
    pub status: &'static str,
    /// Why, when not `ok`.
    pub reason: String,
}

#[derive(serde::Deserialize)]
struct Row {
    lat_deg: f64,
    lon_deg: f64,
    depth_m: f64,
    time_iso: String,
}

/// Reads the points of `points_csv` (its name `src` for errors).
fn read_points(src: &str, text: &str) -> Result<Vec<(Row, DateTime)>, InputError> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut out = Vec::new();
    for (i, rec) in r.deserialize::<Row>().enumerate() {
        let row = rec.map_err(|e| {
            InputError::file(
                src,
                format!(
                    "row {}: {e} (header lat_deg,lon_deg,depth_m,time_iso expected)",
                    i + 1
                ),
            )
        })?;
        let key = |k: &str| format!("row {}: {k}", i + 1);
        if !(row.lat_deg.abs() <= 90.0 && row.lon_deg.abs() <= 360.0) {
            return Err(InputError::key(
                src,
                key("lat_deg"),
                "latitude within +-90 deg, longitude within +-360 deg",
            ));
        }
        if !(row.depth_m.is_finite() && row.depth_m.abs() <= 11_000.0) {
            return Err(InputError::key(
                src,
                key("depth_m"),
                format!("{} m is not a depth in an ocean", row.depth_m),
            ));
        }
        let t = DateTime::parse_mission(&row.time_iso).map_err(|why| {
            InputError::key(
                src,
                key("time_iso"),
                format!("`{}` is not an ISO 8601 date and time: {why}", row.time_iso),
            )
        })?;
        out.push((row, t));
    }
    if out.is_empty() {
        return Err(InputError::file(src, "no points"));
    }
    Ok(out)
}

/// Reads `file` at the points of `points_csv`.
pub fn sample_file(
    file: &Path,
    points_csv: &Path,
    opt: &SampleOptions,
) -> Result<Vec<SampledPoint>, InputError> {
    let src = points_csv.display().to_string();
    let text = std::fs::read_to_string(points_csv)
        .map_err(|e| InputError::file(&src, format!("cannot read: {e}")))?;
    let points = read_points(&src, &text)?;
    // Mission time 0 at the first point's time; the frame at the first point.
    let start = points[0].1;
    let plane = LocalTangentPlane::new(points[0].0.lat_deg, points[0].0.lon_deg);
    let times: Vec<f64> = points
        .iter()
        .map(|(_, t)| t.seconds_since(&start, "standard").unwrap_or(0.0))
        .collect();
    let (t0, t1) = times
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, t| {
            (a.0.min(*t), a.1.max(*t))
        });
    let window = Window::around(
        points.iter().map(|(r, _)| (r.lat_deg, r.lon_deg)),
        (t0 - 3600.0, t1 + 3600.0),
    );
    let (g, info) = crate::curvilinear_file::load_field_member(
        crate::current_file::Source::File(file),
        &start,
        opt.variables.as_deref(),
        opt.grid_file.as_deref(),
        plane,
        Some(window),
        opt.member,
    )?;
    let name = file.display().to_string();
    if info.time_in_file && info.time.2 == 1 && !opt.steady {
        return Err(InputError::key(
            &name,
            "--steady",
            "the file holds one time: a snapshot, not a forecast; pass --steady to read it at every time (as steady = true does in a scenario)",
        ));
    }
    let single_level = info.depth_in_file && info.depth.2 == 1 && !opt.vertical_uniform;
    Ok(points
        .into_iter()
        .zip(times)
        .map(|((row, _), t_s)| {
            let (n, e) = plane.to_ned(row.lat_deg, row.lon_deg);
            let (east, north, status, reason) = if single_level && row.depth_m > info.depth.0 + 1e-6 {
                (
                    None,
                    None,
                    "outside",
                    format!(
                        "below the file's one depth level ({} m); pass --vertical uniform to use it at every depth",
                        crate::limits::num(info.depth.0)
                    ),
                )
            } else {
                match g.sample(&Vector3::new(n, e, row.depth_m), t_s, &Vector3::zeros()) {
                    Ok(s) => (
                        Some(s.velocity_ned_mps.y),
                        Some(s.velocity_ned_mps.x),
                        "ok",
                        String::new(),
                    ),
                    Err(CurrentError::NoData { reason, .. }) => (
                        None,
                        None,
                        if reason.contains("masked") { "masked" } else { "outside" },
                        reason,
                    ),
                }
            };
            SampledPoint {
                lat_deg: row.lat_deg,
                lon_deg: row.lon_deg,
                depth_m: row.depth_m,
                time_iso: row.time_iso,
                east_mps: east,
                north_mps: north,
                status,
                reason,
            }
        })
        .collect())
}

/// The points as CSV: `lat_deg,lon_deg,depth_m,time_iso,east_mps,north_mps,status,reason`.
pub fn sampled_csv(points: &[SampledPoint]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for p in points {
        w.serialize(p).expect("writing to memory");
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8")
}
