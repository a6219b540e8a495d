//! `kind = "linear"`: a current linear in position, `v = velocity_ned_mps + G x` with `x` the
//! NED position on the path's frame (m) and `gradient_per_s = [[..], [..], [..]]`, row `i`
//! holding `d v_i / d x_j` (1/s; each at most 0.01 in magnitude: 1 m/s per 100 m), its speed
//! within the water velocity bound (10 m/s) over the path and a route's search box.
//! See `auv_core::current::analytic::Linear`.

use super::{Context, CurrentSource};
use crate::scenario::vec3;
use crate::toml_util::finite;
use crate::InputError;
use auv_core::current::analytic;
use auv_core::plan::along::CurrentKind;
use serde::Deserialize;
use std::sync::Arc;

/// The largest velocity gradient accepted (1/s).
pub const MAX_GRADIENT_PER_S: f64 = 0.01;

/// The keys of a linear current.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Linear {
    velocity_ned_mps: Vec<f64>,
    gradient_per_s: Vec<Vec<f64>>,
}

impl CurrentSource for Linear {
    const KIND: &'static str = "linear";
    fn build(self, ctx: &Context) -> Result<CurrentKind, InputError> {
        let src = ctx.src;
        let v0 = vec3(src, &ctx.key("velocity_ned_mps"), &self.velocity_ned_mps)?;
        let key = ctx.key("gradient_per_s");
        if self.gradient_per_s.len() != 3 || self.gradient_per_s.iter().any(|r| r.len() != 3) {
            return Err(InputError::key(
                src,
                &key,
                "expected 3 rows of 3 numbers: [[dvn/dn, dvn/de, dvn/dd], [dve/dn, ...], [dvd/dn, ...]]",
            ));
        }
        let mut g = nalgebra::Matrix3::zeros();
        for (i, row) in self.gradient_per_s.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let k = format!("{key}[{i}][{j}]");
                let v = finite(src, &k, *v)?;
                if v.abs() > MAX_GRADIENT_PER_S {
                    return Err(InputError::key(
                        src,
                        &k,
                        format!(
                            "{v} 1/s: a current does not change faster than {MAX_GRADIENT_PER_S} 1/s (1 m/s per 100 m)"
                        ),
                    ));
                }
                g[(i, j)] = v;
            }
        }
        // The water velocity bound over the whole domain the run touches: `|v0 + G x|` is
        // convex in `x`, so its largest on the path and on a route's search box is at their
        // corners.
        let bound = crate::limits::limit_for("velocity_ned_mps").max_abs;
        let depth = ctx.path.points().first().map_or(0.0, |p| p.z);
        let corners = ctx.path.points().iter().copied().chain(
            ctx.area_ned
                .unwrap_or(&[])
                .iter()
                .map(|c| nalgebra::Vector3::new(c[0], c[1], depth)),
        );
        for x in corners {
            let v = v0 + g * x;
            let speed = v.norm();
            if speed.is_nan() || speed > bound {
                return Err(InputError::key(
                    src,
                    &key,
                    format!(
                        "the current reaches {speed:.3} m/s at ({:.0}, {:.0}, {:.0}) m, {}: beyond the bound of {bound} m/s on water velocities",
                        x.x,
                        x.y,
                        x.z,
                        if ctx.area_ned.is_some() {
                            "where the route may go"
                        } else {
                            "on the path"
                        }
                    ),
                ));
            }
        }
        Ok(CurrentKind::Field(Arc::new(analytic::Linear {
            velocity_ned_mps: v0,
            gradient_per_s: g,
        })))
    }
}
