//! `kind = "grid"`: a gridded forecast from a file (NetCDF with CF coordinates, or an LRAUV
//! CSV; see [`crate::current_file`]), its time 0 at `start_time` (ISO 8601 with a zone),
//! `variables` naming the eastward and northward velocities when the file's names are not
//! recognized. The path must be geographic (`origin_geo` or `waypoints_geo`). Only the
//! mission's area (with a margin of 0.05 deg) and 60 days from the start are read.
//!
//! A file's axes are read for what they are:
//! - one time step is a snapshot: it is used at every time only with `steady = true` (a file
//!   with no time axis at all holds a steady field and needs nothing);
//! - one depth level holds that level's current, valid from the surface down to it: a path
//!   deeper than the level is refused unless `vertical = "uniform"` says to use it at every
//!   depth (a file with no depth axis is used at every depth).

use super::{Context, CurrentSource};
use crate::current_file::DateTime;
use crate::scenario::resolve;
use crate::InputError;
use auv_core::plan::along::CurrentKind;
use serde::Deserialize;
use std::sync::Arc;

/// The keys of a gridded current.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    file: String,
    start_time: String,
    variables: Option<Vec<String>>,
    /// Use a one-time file (a snapshot) at every time.
    steady: Option<bool>,
    /// How a one-level file extends in depth.
    vertical: Option<Vertical>,
}

/// `vertical`: how a file with one depth level extends in depth.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum Vertical {
    /// As written: a level holds down to itself (the default).
    Levels,
    /// The same current at every depth.
    Uniform,
}

impl CurrentSource for Grid {
    const KIND: &'static str = "grid";
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError> {
        let src = ctx.src;
        let st = &self.start_time;
        let start = DateTime::parse_mission(st).map_err(|why| {
            InputError::key(
                src,
                ctx.key("start_time"),
                format!("`{st}` is not a date and time like 2026-01-01T00:00:00Z: {why}"),
            )
        })?;
        let plane = ctx.plane.ok_or_else(|| {
            InputError::key(
                src,
                "path.origin_geo",
                "a grid current needs the path's geographic origin (origin_geo, or waypoints_geo)",
            )
        })?;
        // The mission's area with a margin, and 60 days from the start.
        let (mut la0, mut la1, mut lo0, mut lo1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in ctx.path.points() {
            let (la, lo) = plane.to_geo(p.x, p.y);
            la0 = la0.min(la);
            la1 = la1.max(la);
            lo0 = lo0.min(lo);
            lo1 = lo1.max(lo);
        }
        let window = crate::current_file::Window {
            lat: (la0 - 0.05, la1 + 0.05),
            lon: (lo0 - 0.05, lo1 + 0.05),
            time: (-3600.0, 60.0 * 86400.0),
        };
        let path = resolve(ctx.dir, &self.file);
        let (g, info) = crate::current_file::load_grid(
            &path,
            &start,
            self.variables.as_deref(),
            plane,
            Some(window),
        )
        .map_err(|e| {
            let file_key = ctx.key("file");
            InputError::key(
                src,
                e.key
                    .map_or(file_key.clone(), |k| match k.strip_prefix("current.") {
                        Some(rest) => ctx.key(rest),
                        None => format!("{file_key}: {k}"),
                    }),
                format!("{}: {}", e.source_name, e.reason),
            )
        })?;
        let num = crate::limits::num;
        let steady = self.steady.unwrap_or(false);
        let (t0, _, nt) = info.time;
        if info.time_in_file && nt == 1 && !steady {
            return Err(InputError::key(
                src,
                ctx.key("steady"),
                format!(
                    "{} holds one time ({} h from the mission's start_time {st}): a snapshot, not a forecast; set steady = true to use it at every time",
                    path.display(),
                    num((t0 / 360.0).round() / 10.0)
                ),
            ));
        }
        if steady && nt > 1 {
            return Err(InputError::key(
                src,
                ctx.key("steady"),
                format!(
                    "steady = true is for a file with one time; {} holds {nt}",
                    path.display()
                ),
            ));
        }
        let (z0, _, nz) = info.depth;
        if info.depth_in_file && nz == 1 && self.vertical != Some(Vertical::Uniform) {
            let deepest = ctx
                .path
                .points()
                .iter()
                .map(|p| p.z)
                .fold(f64::MIN, f64::max);
            if deepest > z0 + 1e-6 {
                return Err(InputError::key(
                    src,
                    ctx.key("vertical"),
                    format!(
                        "{} has one depth level, {} m, valid from the surface down to it; the path goes to {} m: set vertical = \"uniform\" to use that level's current at every depth",
                        path.display(),
                        num(z0),
                        num(deepest)
                    ),
                ));
            }
        }
        Ok(CurrentKind::Field(Arc::new(g)))
    }
}
