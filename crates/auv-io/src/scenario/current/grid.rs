//! `kind = "grid"`: a gridded forecast from a file (NetCDF with CF coordinates on a regular or
//! curvilinear grid, ROMS/CROCO native output with its grid in `grid_file` when separate, or
//! an LRAUV CSV; see [`crate::current_file`] and [`crate::curvilinear_file`]), its time 0 at `start_time` (ISO 8601 with a zone),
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
    file: Files,
    start_time: String,
    variables: Option<Vec<String>>,
    /// Use a one-time file (a snapshot) at every time.
    steady: Option<bool>,
    /// How a one-level file extends in depth.
    vertical: Option<Vertical>,
    /// The grid of a ROMS/CROCO file kept in its own file (CROCO's `croco_grd.nc`).
    grid_file: Option<String>,
    /// The ensemble member to read, of a file with a member dimension (0-based).
    member: Option<i64>,
}

/// `file`: one file, a list of files (a forecast delivered one file per day, read as one time
/// axis), or a pattern with `*` and `?` in the file name (matched in its directory, in name
/// order).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Files {
    One(String),
    Many(Vec<String>),
}

/// Whether `name` matches `pattern` (`*` any run of characters, `?` one character).
fn matches(pattern: &[char], name: &[char]) -> bool {
    match (pattern.first(), name.first()) {
        (None, None) => true,
        (Some('*'), _) => {
            matches(&pattern[1..], name) || (!name.is_empty() && matches(pattern, &name[1..]))
        }
        (Some('?'), Some(_)) => matches(&pattern[1..], &name[1..]),
        (Some(p), Some(n)) if p == n => matches(&pattern[1..], &name[1..]),
        _ => false,
    }
}

/// One part of a forecast: a file, or data held in memory under a name.
pub(crate) enum Part<'a> {
    File(std::path::PathBuf),
    Memory(&'a str, &'a [u8]),
}

impl<'a> Part<'a> {
    /// The data `name` stands for: held in memory under that name, else the file it names
    /// (relative to the scenario's directory; no pattern).
    pub(crate) fn named(ctx: &Context<'a>, name: &'a str) -> Self {
        match ctx.memory.get(name) {
            Some(bytes) => Part::Memory(name, bytes),
            None => Part::File(resolve(ctx.dir, name)),
        }
    }

    pub(crate) fn source(&self) -> crate::current_file::Source<'_> {
        match self {
            Self::File(p) => crate::current_file::Source::File(p),
            Self::Memory(name, bytes) => crate::current_file::Source::Memory { name, bytes },
        }
    }

    pub(crate) fn display(&self) -> String {
        self.source().name()
    }
}

/// The parts a `file` key names: data held in memory by that name, or files resolved against
/// the scenario's directory, patterns expanded.
fn expand<'a>(
    src: &str,
    key: &str,
    ctx: &Context<'a>,
    files: &'a Files,
) -> Result<Vec<Part<'a>>, InputError> {
    let names: Vec<&String> = match files {
        Files::One(f) => vec![f],
        Files::Many(list) => list.iter().collect(),
    };
    if names.is_empty() {
        return Err(InputError::key(src, key, "an empty list of files"));
    }
    let mut out = Vec::new();
    for n in names {
        let path = match Part::named(ctx, n) {
            Part::File(path) => path,
            memory => {
                out.push(memory);
                continue;
            }
        };
        let file_name = path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        if !file_name.contains(['*', '?']) {
            out.push(Part::File(path));
            continue;
        }
        let parent = path.parent().unwrap_or(std::path::Path::new("."));
        let pattern: Vec<char> = file_name.chars().collect();
        let mut found: Vec<std::path::PathBuf> = std::fs::read_dir(parent)
            .map_err(|e| {
                InputError::key(src, key, format!("cannot list {}: {e}", parent.display()))
            })?
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| {
                p.file_name().is_some_and(|f| {
                    let f: Vec<char> = f.to_string_lossy().chars().collect();
                    matches(&pattern, &f)
                })
            })
            .collect();
        if found.is_empty() {
            return Err(InputError::key(
                src,
                key,
                format!("no file matches {}", path.display()),
            ));
        }
        found.sort();
        out.extend(found.into_iter().map(Part::File));
    }
    Ok(out)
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
        // (Along geodesic legs, which bow away from the straight line between their ends.)
        let mut trace = ctx.path.geo_trace(32).unwrap_or_else(|| {
            ctx.path
                .points()
                .iter()
                .map(|p| plane.to_geo(p.x, p.y))
                .collect()
        });
        trace.extend(ctx.area.into_iter().flatten().copied());
        let window = crate::current_file::Window::around(trace, (-3600.0, 60.0 * 86400.0));
        let files = expand(src, &ctx.key("file"), ctx, &self.file)?;
        let grid_file = self.grid_file.as_ref().map(|g| resolve(ctx.dir, g));
        let member = match self.member {
            None => None,
            Some(k) => Some(usize::try_from(k).map_err(|_| {
                InputError::key(src, ctx.key("member"), format!("must be >= 0, got {k}"))
            })?),
        };
        if let Some(g) = &grid_file {
            if !g.is_file() {
                return Err(InputError::key(
                    src,
                    ctx.key("grid_file"),
                    format!("no file {}", g.display()),
                ));
            }
        }
        let mut parts = Vec::with_capacity(files.len());
        for f in &files {
            parts.push(
                crate::curvilinear_file::load_field_member(
                    f.source(),
                    &start,
                    self.variables.as_deref(),
                    grid_file.as_deref(),
                    plane,
                    Some(window),
                    member,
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
                })?,
            );
        }
        let path = files[0].display();
        let (g, info) = if parts.len() == 1 {
            parts.pop().expect("one part")
        } else {
            let mut info = parts[0].1.clone();
            let grids: Vec<_> = parts.into_iter().map(|(g, _)| g).collect();
            let g = crate::curvilinear_file::Gridded::join_in_time(grids).map_err(|e| match e {
                auv_core::current::grid::GridError::Mismatch(a, b, why) => InputError::key(
                    src,
                    ctx.key("file"),
                    format!(
                        "{} and {} are not parts of one forecast: {why}",
                        files[b].display(),
                        files[a].display()
                    ),
                ),
                other => InputError::key(src, ctx.key("file"), other.to_string()),
            })?;
            let t = g.time_values();
            info.time = (t[0], t[t.len() - 1], t.len());
            (g, info)
        };
        let num = crate::limits::num;
        let steady = self.steady.unwrap_or(false);
        let (t0, _, nt) = info.time;
        if info.time_in_file && nt == 1 && !steady {
            return Err(InputError::key(
                src,
                ctx.key("steady"),
                format!(
                    "{} holds one time ({} h from the mission's start_time {st}): a snapshot, not a forecast; set steady = true to use it at every time",
                    path,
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
                    path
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
                        path,
                        num(z0),
                        num(deepest)
                    ),
                ));
            }
        }
        Ok(CurrentKind::Field(Arc::new(g)))
    }
}
