//! `auv-energy current-info`: what a current file holds.

use crate::{emit, BadInput};
use anyhow::Result;
use auv_core::current::grid::LocalTangentPlane;
use auv_io::current_file::DateTime;
use std::path::PathBuf;

/// Flags of `current-info`.
#[derive(clap::Args, Debug)]
pub struct CurrentInfoArgs {
    /// A NetCDF (CF) or LRAUV CSV current file.
    file: PathBuf,
    /// Reference time for the time axis (shown as hours from it).
    #[arg(long, value_name = "ISO8601", default_value = "2000-01-01T00:00:00Z")]
    start_time: String,
    /// Variable names to use instead of detection: `EAST,NORTH[,UP]`.
    #[arg(long, value_name = "`EAST,NORTH[,UP]`")]
    variables: Option<String>,
    /// Read the file at the points of this CSV (`lat_deg,lon_deg,depth_m,time_iso`) as the
    /// planner reads it; prints the rows with `east_mps,north_mps,status,reason`.
    #[arg(long, value_name = "POINTS.csv")]
    sample: Option<PathBuf>,
    /// With --sample: one JSON array instead of CSV.
    #[arg(long, requires = "sample")]
    json: bool,
    /// With --sample: a one-time file (a snapshot) holds at every time (`steady = true`).
    #[arg(long, requires = "sample")]
    steady: bool,
    /// With --sample: the ensemble member to read of a file with a member dimension (`member`).
    #[arg(long, requires = "sample")]
    member: Option<usize>,
    /// A ROMS/CROCO file's grid kept in its own file (`grid_file`, CROCO's `croco_grd.nc`).
    #[arg(long, value_name = "GRID.nc")]
    grid_file: Option<PathBuf>,
    /// With --sample: `uniform` uses a one-level file at every depth (`vertical = "uniform"`).
    #[arg(long, value_name = "levels|uniform", requires = "sample", value_parser = ["levels", "uniform"])]
    vertical: Option<String>,
}

/// Runs `current-info`.
pub fn run(a: CurrentInfoArgs) -> Result<()> {
    if let Some(points) = &a.sample {
        let opt = auv_io::current_sample::SampleOptions {
            variables: a
                .variables
                .as_ref()
                .map(|v| v.split(',').map(|s| s.trim().to_string()).collect()),
            steady: a.steady,
            vertical_uniform: a.vertical.as_deref() == Some("uniform"),
            grid_file: a.grid_file.clone(),
            member: a.member,
        };
        let rows = auv_io::current_sample::sample_file(&a.file, points, &opt)?;
        return if a.json {
            emit(&format!("{}\n", serde_json::to_string_pretty(&rows)?))
        } else {
            emit(&auv_io::current_sample::sampled_csv(&rows))
        };
    }
    let start = DateTime::parse(&a.start_time).ok_or_else(|| {
        BadInput(format!(
            "--start-time: `{}` is not a date and time",
            a.start_time
        ))
    })?;
    let vars: Option<Vec<String>> = a
        .variables
        .as_ref()
        .map(|v| v.split(',').map(|s| s.trim().to_string()).collect());
    let members = auv_io::current_file::member_count(a.file.as_path())?;
    let (_, info) = auv_io::curvilinear_file::load_field_member(
        a.file.as_path().into(),
        &start,
        vars.as_deref(),
        a.grid_file.as_deref(),
        LocalTangentPlane::new(0.0, 0.0),
        None,
        members.map(|_| 0),
    )?;
    let res = |(a, b, n): (f64, f64, usize)| {
        if n > 1 {
            format!(
                "{:.6} to {:.6}, {n} values, mean step {:.6}",
                a,
                b,
                (b - a) / (n - 1) as f64
            )
        } else {
            format!("{a:.6} (one value)")
        }
    };
    // Times as ISO 8601 dates in the file's calendar.
    let times = match (
        start.date_after(info.time.0, &info.calendar),
        start.date_after(info.time.1, &info.calendar),
    ) {
        (Some(a), Some(b)) if info.time_in_file => {
            if info.time.2 > 1 {
                format!("{a} to {b}, {} times\n            ", info.time.2)
            } else {
                format!("{a} (one time: a snapshot)\n            ")
            }
        }
        _ => String::new(),
    };
    let grid = if let Some(g) = &info.grid {
        g.as_str()
    } else if auv_core::current::grid::spans_the_globe(&lon_values(&info)) {
        "regular latitude/longitude, global in longitude (closes across the antimeridian)"
    } else if info.format.contains("scattered") {
        "scattered points, gridded for reading"
    } else {
        "regular latitude/longitude"
    };
    let text = format!(
        "file        {}\nformat      {}\ngrid        {grid}\n{}variables   {}\nlatitude    {} deg\nlongitude   {} deg\ndepth       {} m (positive down)\ntime        {times}{} h from {} (units `{}`, calendar {})\nmasked      {:.2} % of the values (land or missing)\n",
        a.file.display(),
        info.format,
        members.map_or(String::new(), |n| format!(
            "members     {n} (an ensemble; the figures below are member 0's)\n"
        )),
        info.variables.join(", "),
        res(info.lat),
        res(info.lon),
        res(info.depth),
        res((info.time.0 / 3600.0, info.time.1 / 3600.0, info.time.2)),
        a.start_time,
        info.time_units,
        info.calendar,
        100.0 * info.masked_fraction
    );
    emit(&text)
}

/// The longitudes of a regular axis from its span (first, last, count).
fn lon_values(info: &auv_io::current_file::GridInfo) -> Vec<f64> {
    let (a, b, n) = info.lon;
    (0..n)
        .map(|i| {
            if n > 1 {
                a + (b - a) * i as f64 / (n - 1) as f64
            } else {
                a
            }
        })
        .collect()
}
