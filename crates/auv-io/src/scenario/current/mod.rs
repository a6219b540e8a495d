//! `[current]` and `[forecast]`: the current along the path, one kind per file of this module,
//! selected by `kind` through [`REGISTRY`]. Each kind is a serde struct of its own keys
//! (unknown keys refused) implementing [`CurrentSource`]; the keys common to all kinds
//! (`kind`, `transient_energy_j`) are read here.
//!
//! A new current source is one file here (its keys and how they become a
//! [`CurrentKind`], usually a [`CurrentKind::Field`] over an `auv_core::current::CurrentField`)
//! and one line in [`REGISTRY`].
//!
//! The dispatch on `kind` is done by the registry rather than by a serde internally tagged
//! enum: serde buffers such an enum's content, and the exact key of an error inside it
//! (`current.stretches[1].to_m`) would be lost.

pub mod alternating;
pub mod double_gyre;
pub mod grid;
pub mod linear;
pub mod stretches;
pub mod tidal;
pub mod uniform;

use super::positive;
use crate::toml_util::parse_table;
use crate::InputError;
use auv_core::current::grid::LocalTangentPlane;
use auv_core::plan::along::CurrentKind;
use auv_core::plan::path::Path;
use serde::de::DeserializeOwned;
use std::path::Path as FsPath;

/// What a current source may need from the rest of the scenario.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    /// The scenario file's name, for errors.
    pub src: &'a str,
    /// The table being read: `current`, `forecast`, or an ensemble member
    /// (`ensemble.members[2]`).
    pub table: &'a str,
    /// The scenario file's directory (relative file names resolve against it).
    pub dir: &'a FsPath,
    /// The path's local tangent plane, when it is geographic.
    pub plane: Option<LocalTangentPlane>,
    /// The path (with `return_to_start` applied).
    pub path: &'a Path,
    /// More of the world than the path the current must cover: a route's search box
    /// (latitude, longitude of its corners).
    pub area: Option<&'a [(f64, f64)]>,
    /// The same box's corners `(north, east)` (m) on the path's frame, for a route.
    pub area_ned: Option<&'a [[f64; 2]]>,
    /// Current data held in memory, by name (see [`crate::scenario::parse_scenario_with`]).
    pub memory: &'a crate::scenario::MemoryFiles,
}

impl Context<'_> {
    /// The dotted key of `field` in the table being read (`current.period_s`).
    pub fn key(&self, field: &str) -> String {
        format!("{}.{field}", self.table)
    }
}

/// One kind of current in a scenario file: its keys, and how they become the current along the
/// path.
pub trait CurrentSource: DeserializeOwned {
    /// The `kind` that selects it.
    const KIND: &'static str;
    /// Validates the keys into the current.
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError>;
}

/// A current source's entry in [`REGISTRY`].
#[derive(Clone, Copy)]
pub struct Registration {
    /// The `kind` that selects it.
    pub kind: &'static str,
    parse: fn(toml::Table, &Context) -> Result<CurrentKind, InputError>,
}

/// The entry of the current source `T`.
pub const fn register<T: CurrentSource>() -> Registration {
    Registration {
        kind: T::KIND,
        parse: parse_as::<T>,
    }
}

fn parse_as<T: CurrentSource>(t: toml::Table, ctx: &Context) -> Result<CurrentKind, InputError> {
    parse_table::<T>(ctx.src, ctx.table, t)?.build(ctx)
}

/// The current sources a scenario can name.
pub const REGISTRY: &[Registration] = &[
    register::<uniform::Uniform>(),
    register::<alternating::Alternating>(),
    register::<stretches::Stretches>(),
    register::<tidal::Tidal>(),
    register::<grid::Grid>(),
    register::<linear::Linear>(),
    register::<double_gyre::DoubleGyre>(),
];

/// The shortest period a current may change with (s): reversals and tidal constituents take
/// hours; a current that turns within a minute is waves or a typo, not a current.
pub const MIN_CURRENT_PERIOD_S: f64 = 60.0;

/// A period of the current (s): positive, and at least [`MIN_CURRENT_PERIOD_S`].
pub fn current_period(src: &str, key: &str, v: f64) -> Result<f64, InputError> {
    let v = positive(src, key, v)?;
    if v < MIN_CURRENT_PERIOD_S {
        return Err(InputError::key(
            src,
            key,
            format!(
                "{} s is shorter than {MIN_CURRENT_PERIOD_S} s: a current does not change that fast (waves are not currents)",
                crate::limits::num(v)
            ),
        ));
    }
    Ok(v)
}

/// Reads a `[current]` (or `[forecast]`) table: its kind, its keys, and the transient energy
/// (J) paid at each abrupt change.
pub(crate) fn parse_current(
    mut t: toml::Table,
    ctx: &Context,
) -> Result<(CurrentKind, f64), InputError> {
    let src = ctx.src;
    let names = || {
        let n: Vec<&str> = REGISTRY.iter().map(|r| r.kind).collect();
        let (last, rest) = n.split_last().expect("registered kinds");
        format!("{} or {last}", rest.join(", "))
    };
    let kind = match t.remove("kind") {
        None => {
            return Err(InputError::key(
                src,
                ctx.key("kind"),
                format!("missing: one of {}", names()),
            ))
        }
        Some(toml::Value::String(k)) => k,
        Some(v) => {
            return Err(InputError::key(
                src,
                ctx.key("kind"),
                format!("expected a string, got {}", v.type_str()),
            ))
        }
    };
    let transient = match t.remove("transient_energy_j") {
        None => 0.0,
        Some(v) => {
            let key = ctx.key("transient_energy_j");
            super::non_negative(src, &key, crate::toml_util::number(src, &key, v)?)?
        }
    };
    let Some(r) = REGISTRY.iter().find(|r| r.kind == kind) else {
        return Err(InputError::key(
            src,
            ctx.key("kind"),
            format!("unknown kind `{kind}`: expected {}", names()),
        ));
    };
    Ok(((r.parse)(t, ctx)?, transient))
}
