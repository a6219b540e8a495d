//! `kind = "double_gyre"`: the standard time-periodic double gyre
//! (`auv_core::current::analytic::DoubleGyre`): `amplitude_mps` (`A`, the peak speed is about
//! `pi A`, so at most 10 / pi m/s), `epsilon` (0 to below 1: how far the gyres' boundary
//! swings; 0 is steady), `omega_rad_s` (0, or a period of at least a minute) and `length_m`
//! (`L`: the gyres fill east 0 to 2L and north 0 to L from the path's NED origin).

use super::{Context, CurrentSource};
use crate::scenario::positive;
use crate::toml_util::finite;
use crate::InputError;
use auv_core::current::analytic;
use auv_core::plan::along::CurrentKind;
use serde::Deserialize;
use std::f64::consts::PI;
use std::sync::Arc;

/// The keys of a double gyre.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoubleGyre {
    amplitude_mps: f64,
    epsilon: Option<f64>,
    omega_rad_s: Option<f64>,
    length_m: f64,
}

impl CurrentSource for DoubleGyre {
    const KIND: &'static str = "double_gyre";
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError> {
        let src = ctx.src;
        let key = ctx.key("amplitude_mps");
        let a = positive(src, &key, self.amplitude_mps)?;
        if PI * a > 10.0 {
            return Err(InputError::key(
                src,
                &key,
                format!("{a} m/s: the gyre's peak speed pi A would pass 10 m/s"),
            ));
        }
        let key = ctx.key("epsilon");
        let eps = finite(src, &key, self.epsilon.unwrap_or(0.0))?;
        if !(0.0..1.0).contains(&eps) {
            return Err(InputError::key(
                src,
                &key,
                format!("must be within [0, 1), got {eps}"),
            ));
        }
        let key = ctx.key("omega_rad_s");
        let omega = finite(src, &key, self.omega_rad_s.unwrap_or(0.0))?;
        if omega < 0.0 {
            return Err(InputError::key(
                src,
                &key,
                format!("must be >= 0, got {omega}"),
            ));
        }
        let min_period_s = super::MIN_CURRENT_PERIOD_S;
        if omega > 2.0 * PI / min_period_s {
            return Err(InputError::key(
                src,
                &key,
                format!(
                    "{omega} rad/s is a period of {:.1} s, shorter than {min_period_s} s: a current does not change that fast",
                    2.0 * PI / omega
                ),
            ));
        }
        Ok(CurrentKind::Field(Arc::new(analytic::DoubleGyre {
            amplitude_mps: a,
            epsilon: eps,
            omega_rad_s: omega,
            length_m: positive(src, &ctx.key("length_m"), self.length_m)?,
        })))
    }
}
