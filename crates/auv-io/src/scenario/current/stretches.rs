//! `kind = "stretches"`: piecewise constant along the path, `[[current.stretches]]` with
//! `from_m`, `to_m` (arc length) and `velocity_ned_mps`; no current between stretches.

use super::{Context, CurrentSource};
use crate::scenario::{non_negative, vec3};
use crate::toml_util::finite;
use crate::InputError;
use auv_core::plan::along::{CurrentKind, Stretch};
use serde::Deserialize;

/// The keys of a current by stretches of the path.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stretches {
    stretches: Vec<RawStretch>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStretch {
    from_m: f64,
    to_m: f64,
    velocity_ned_mps: Vec<f64>,
}

impl CurrentSource for Stretches {
    const KIND: &'static str = "stretches";
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError> {
        let src = ctx.src;
        let mut st = Vec::with_capacity(self.stretches.len());
        for (i, r) in self.stretches.iter().enumerate() {
            let k = |f: &str| ctx.key(&format!("stretches[{i}].{f}"));
            let from = non_negative(src, &k("from_m"), r.from_m)?;
            let to = finite(src, &k("to_m"), r.to_m)?;
            if to <= from {
                return Err(InputError::key(
                    src,
                    k("to_m"),
                    format!("must be greater than from_m = {from}, got {to}"),
                ));
            }
            st.push(Stretch {
                from_m: from,
                to_m: to,
                velocity_ned_mps: vec3(src, &k("velocity_ned_mps"), &r.velocity_ned_mps)?,
            });
        }
        st.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
        if let Some(w) = st.windows(2).find(|w| w[1].from_m < w[0].to_m) {
            return Err(InputError::key(
                src,
                ctx.key("stretches"),
                format!(
                    "stretches overlap: [{}, {}) and [{}, {})",
                    w[0].from_m, w[0].to_m, w[1].from_m, w[1].to_m
                ),
            ));
        }
        Ok(CurrentKind::Stretches(st))
    }
}
