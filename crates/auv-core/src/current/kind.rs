//! The kinds of current a mission can have, as the scenario gives them: uniform, taking turns
//! in time, tidal, piecewise constant along the path, or any [`CurrentField`] (gridded data).
//! The planner sees one along its path (`plan::along::PathCurrent`), the simulation samples it
//! in 3-D (`plan::along::PathCurrent::field`).

use super::{Alternating, CurrentField, Tidal};
use crate::Vector3;
use std::sync::Arc;

/// A constant current over `from_m <= s < to_m` of the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stretch {
    /// Start (m along the path).
    pub from_m: f64,
    /// End (m along the path), > `from_m`.
    pub to_m: f64,
    /// Water velocity (m/s, NED).
    pub velocity_ned_mps: Vector3,
}

/// The kinds of current a mission can have.
#[derive(Clone)]
pub enum CurrentKind {
    /// The same everywhere, always.
    Uniform(Vector3),
    /// Velocities taking turns in time.
    Alternating(Alternating),
    /// Tidal harmonics, uniform in space.
    Tidal(Tidal),
    /// Piecewise constant along the path (sorted, not overlapping).
    Stretches(Vec<Stretch>),
    /// Any field in space and time (e.g. gridded forecast data).
    Field(Arc<dyn CurrentField>),
}

impl std::fmt::Debug for CurrentKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Uniform(v) => write!(f, "Uniform({v:?})"),
            Self::Alternating(a) => write!(f, "{a:?}"),
            Self::Tidal(t) => write!(f, "{t:?}"),
            Self::Stretches(s) => write!(f, "Stretches({s:?})"),
            Self::Field(_) => write!(f, "Field(..)"),
        }
    }
}
