//! `[simulation]` and `[controller]`: the closed loop's settings (steps, rates, limits) and the
//! tracking controller's gains, read straight into [`auv_core::sim::closed_loop::LoopConfig`]
//! (the sensors and feed-forward come from `[estimator]`).

use super::positive;
use crate::toml_util::{finite, fixed};
use crate::InputError;
use auv_core::control::tracking::Gains;
use auv_core::sim::closed_loop::LoopConfig;
use auv_core::Vector6;
use serde::Deserialize;

/// The closed loop's settings from a scenario: the loop's own configuration.
pub type SimulationSettings = LoopConfig;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawController {
    kp: Option<Vec<f64>>,
    kv: Option<Vec<f64>>,
    ki: Option<Vec<f64>>,
    timing_bandwidth_rad_s: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSimulation {
    dt_s: Option<f64>,
    control_rate_hz: Option<f64>,
    output_every_s: Option<f64>,
    corner_blend_m: Option<f64>,
    saturation_limit_s: Option<f64>,
    max_duration_s: Option<f64>,
    heading_deg: Option<f64>,
}

pub(crate) fn parse_simulation(
    src: &str,
    raw: Option<&RawSimulation>,
    ctrl: Option<&RawController>,
) -> Result<LoopConfig, InputError> {
    let get = |v: Option<f64>, key: &str, default: f64| -> Result<f64, InputError> {
        match v {
            None => Ok(default),
            Some(x) => positive(src, &format!("simulation.{key}"), x),
        }
    };
    let none = RawSimulation::default();
    let r = raw.unwrap_or(&none);
    let dt = get(r.dt_s, "dt_s", 0.01)?;
    let rate = get(r.control_rate_hz, "control_rate_hz", 50.0)?;
    if rate < 1.0 {
        return Err(InputError::key(
            src,
            "simulation.control_rate_hz",
            format!(
                "{} Hz: a control loop slower than 1 Hz cannot track a vehicle",
                crate::limits::num(rate)
            ),
        ));
    }
    let steps = 1.0 / (rate * dt);
    if steps < 0.999 {
        return Err(InputError::key(
            src,
            "simulation.dt_s",
            format!(
                "dt = {} s is longer than the control period 1/{rate} s",
                crate::limits::num(dt)
            ),
        ));
    }
    if (steps - steps.round()).abs() > 1e-6 * steps {
        return Err(InputError::key(
            src,
            "simulation.control_rate_hz",
            format!("the control period 1/{rate} s must be a whole number of dt = {dt} s steps"),
        ));
    }
    let steps = steps.round() as usize;
    let every = get(r.output_every_s, "output_every_s", 1.0)?;
    let tick = dt * steps as f64;
    let ticks = every / tick;
    if ticks < 0.999 {
        return Err(InputError::key(
            src,
            "simulation.output_every_s",
            format!(
                "{} s is shorter than the control period {} s",
                crate::limits::num(every),
                crate::limits::num(tick)
            ),
        ));
    }
    if (ticks - ticks.round()).abs() > 1e-6 * ticks {
        return Err(InputError::key(
            src,
            "simulation.output_every_s",
            format!("must be a whole number of control periods ({tick} s)"),
        ));
    }
    Ok(LoopConfig {
        dt_s: dt,
        steps_per_tick: steps,
        ticks_per_sample: ticks.round() as usize,
        corner_blend_m: get(r.corner_blend_m, "corner_blend_m", 5.0)?,
        saturation_limit_s: get(r.saturation_limit_s, "saturation_limit_s", 30.0)?,
        max_duration_s: get(r.max_duration_s, "max_duration_s", 7.0 * 86400.0)?,
        gains: parse_gains(src, ctrl)?,
        fixed_heading_rad: match r.heading_deg {
            Some(h) => Some(finite(src, "simulation.heading_deg", h)?.to_radians()),
            None => None,
        },
        timing_bandwidth_rad_s: match ctrl.and_then(|c| c.timing_bandwidth_rad_s) {
            Some(w) => positive(src, "controller.timing_bandwidth_rad_s", w)?,
            None => 0.2,
        },
        ..LoopConfig::default()
    })
}

fn parse_gains(src: &str, c: Option<&RawController>) -> Result<Gains, InputError> {
    let d = Gains::default();
    let Some(c) = c else { return Ok(d) };
    let one = |v: &Option<Vec<f64>>,
               key: &str,
               default: Vector6,
               zero_ok: bool|
     -> Result<Vector6, InputError> {
        let Some(v) = v else { return Ok(default) };
        let k = format!("controller.{key}");
        let a = fixed::<6>(src, &k, v)?;
        if let Some(i) = a
            .iter()
            .position(|x| if zero_ok { *x < 0.0 } else { *x <= 0.0 })
        {
            return Err(InputError::key(
                src,
                k,
                format!(
                    "element {i} must be {} 0, got {}",
                    if zero_ok { ">=" } else { ">" },
                    a[i]
                ),
            ));
        }
        Ok(Vector6::from(a))
    };
    Ok(Gains {
        kp: one(&c.kp, "kp", d.kp, false)?,
        kv: one(&c.kv, "kv", d.kv, false)?,
        ki: one(&c.ki, "ki", d.ki, true)?,
    })
}
