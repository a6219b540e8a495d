//! `kind = "uniform"`: the same current everywhere, always (`velocity_ned_mps`, NED, m/s).

use super::{Context, CurrentSource};
use crate::scenario::vec3;
use crate::InputError;
use auv_core::plan::along::CurrentKind;
use serde::Deserialize;

/// The keys of a uniform current.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uniform {
    velocity_ned_mps: Vec<f64>,
}

impl CurrentSource for Uniform {
    const KIND: &'static str = "uniform";
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError> {
        Ok(CurrentKind::Uniform(vec3(
            ctx.src,
            &ctx.key("velocity_ned_mps"),
            &self.velocity_ned_mps,
        )?))
    }
}
