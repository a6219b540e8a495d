//! `kind = "alternating"`: uniform velocities taking turns in time, each for `period_s` (the
//! paper's reversing current, Section 4.1).

use super::{current_period, Context, CurrentSource};
use crate::scenario::vec3;
use crate::InputError;
use auv_core::plan::along::CurrentKind;
use serde::Deserialize;

/// The keys of an alternating current.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Alternating {
    period_s: f64,
    velocities_ned_mps: Vec<Vec<f64>>,
}

impl CurrentSource for Alternating {
    const KIND: &'static str = "alternating";
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError> {
        let period = current_period(ctx.src, &ctx.key("period_s"), self.period_s)?;
        if self.velocities_ned_mps.is_empty() {
            return Err(InputError::key(
                ctx.src,
                ctx.key("velocities_ned_mps"),
                "needs at least one velocity",
            ));
        }
        let v = self
            .velocities_ned_mps
            .iter()
            .enumerate()
            .map(|(i, v)| vec3(ctx.src, &ctx.key(&format!("velocities_ned_mps[{i}]")), v))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CurrentKind::Alternating(auv_core::current::Alternating {
            velocities_ned_mps: v,
            period_s: period,
        }))
    }
}
