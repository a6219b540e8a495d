//! `kind = "tidal"`: tidal harmonics uniform in space, `mean_ned_mps` plus
//! `[[current.constituents]]` of `period_s`, `amplitude_ned_mps` and `phase_deg`:
//! `v(t) = mean + sum_k a_k cos(2 pi t / T_k + phi_k)`.

use super::{current_period, Context, CurrentSource};
use crate::scenario::vec3;
use crate::toml_util::finite;
use crate::InputError;
use auv_core::current::Constituent;
use auv_core::plan::along::CurrentKind;
use auv_core::Vector3;
use serde::Deserialize;

/// The keys of a tidal current.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tidal {
    mean_ned_mps: Option<Vec<f64>>,
    constituents: Vec<RawConstituent>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstituent {
    period_s: f64,
    amplitude_ned_mps: Vec<f64>,
    phase_deg: Option<f64>,
}

impl CurrentSource for Tidal {
    const KIND: &'static str = "tidal";
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError> {
        let src = ctx.src;
        let mean = match &self.mean_ned_mps {
            Some(m) => vec3(src, &ctx.key("mean_ned_mps"), m)?,
            None => Vector3::zeros(),
        };
        let mut cs = Vec::with_capacity(self.constituents.len());
        for (i, r) in self.constituents.iter().enumerate() {
            let k = |f: &str| ctx.key(&format!("constituents[{i}].{f}"));
            cs.push(Constituent {
                period_s: current_period(src, &k("period_s"), r.period_s)?,
                amplitude_ned_mps: vec3(src, &k("amplitude_ned_mps"), &r.amplitude_ned_mps)?,
                phase_rad: finite(src, &k("phase_deg"), r.phase_deg.unwrap_or(0.0))?.to_radians(),
            });
        }
        Ok(CurrentKind::Tidal(auv_core::current::Tidal {
            mean_ned_mps: mean,
            constituents: cs,
        }))
    }
}
