//! The sensors the outer loop sees: navigation (pose, velocity over ground), the battery's
//! voltage and current (noisy, quantized), the applied force, and a DVL's water track, each
//! with Gaussian noise from a seeded generator.

use super::relative_velocity_with;
use crate::control::reference::{PathPoint, TimingLaw};
use crate::current::CurrentField;
use crate::energy::Electrical;
use crate::frames::EulerTrig;
use crate::{Vector12, Vector3, Vector6};

/// What the sensors tell the outer loop at a control tick (noisy, quantized).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Mission time (s).
    pub t_s: f64,
    /// Control period (s).
    pub dt_s: f64,
    /// Reference arc length (m).
    pub s_ref_m: f64,
    /// Reference acceleration along the path (m/s^2).
    pub ref_accel_mps2: f64,
    /// Reference heading rate (rad/s).
    pub ref_heading_rate_rad_s: f64,
    /// Path tangent at the reference.
    pub tangent: Vector3,
    /// Navigation: pose.
    pub eta: Vector6,
    /// Navigation: body velocity over ground.
    pub nu: Vector6,
    /// Force and moment applied (known to the controller).
    pub tau: Vector6,
    /// Battery voltage sensor (V).
    pub battery_v: f64,
    /// Battery current sensor (A).
    pub battery_a: f64,
    /// DVL water-track velocity, body frame (m/s), when the vehicle has one.
    pub dvl_water_body: Option<Vector3>,
}

/// Sensor noise for the outer loop's observations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Seed of the noise.
    pub seed: u64,
    /// Battery voltage noise (V, one sigma) and quantum (V).
    pub voltage_sigma_v: f64,
    /// Battery voltage quantization step (V).
    pub voltage_step_v: f64,
    /// Battery current noise (A) and quantum (A).
    pub current_sigma_a: f64,
    /// Battery current quantization step (A).
    pub current_step_a: f64,
    /// Position noise (m).
    pub position_sigma_m: f64,
    /// Attitude noise (rad).
    pub attitude_sigma_rad: f64,
    /// Velocity-over-ground noise (m/s).
    pub velocity_sigma_mps: f64,
    /// DVL water-track noise (m/s); `None`: no DVL.
    pub dvl_sigma_mps: Option<f64>,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            seed: 1,
            voltage_sigma_v: 0.02,
            voltage_step_v: 0.01,
            current_sigma_a: 0.05,
            current_step_a: 0.01,
            position_sigma_m: 0.1,
            attitude_sigma_rad: 0.002,
            velocity_sigma_mps: 0.005,
            dvl_sigma_mps: Some(0.01),
        }
    }
}

/// Rounds `x` to a multiple of `step` (no rounding for a zero step).
#[inline]
fn quantize(x: f64, step: f64) -> f64 {
    if step > 0.0 {
        (x / step).round() * step
    } else {
        x
    }
}

/// The sensors' view of the state after a tick.
#[allow(clippy::too_many_arguments)]
pub(crate) fn observe<C: CurrentField + ?Sized>(
    rng: &mut crate::estimate::Rng,
    trig: &EulerTrig,
    n: &SensorNoise,
    x: &Vector12,
    current: &C,
    t: f64,
    dt: f64,
    tau: &Vector6,
    el: &Electrical,
    law: &TimingLaw,
    pt: &PathPoint,
) -> Observation {
    let mut eta = x.fixed_rows::<6>(0).into_owned();
    let mut nu = x.fixed_rows::<6>(6).into_owned();
    for i in 0..3 {
        eta[i] += n.position_sigma_m * rng.normal();
        eta[i + 3] += n.attitude_sigma_rad * rng.normal();
        nu[i] += n.velocity_sigma_mps * rng.normal();
        nu[i + 3] += 0.1 * n.attitude_sigma_rad * rng.normal();
    }
    let dvl = n.dvl_sigma_mps.and_then(|sig| {
        relative_velocity_with(trig, x, current, t).ok().map(|nr| {
            Vector3::new(nr[0], nr[1], nr[2])
                + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sig
        })
    });
    Observation {
        t_s: t,
        dt_s: dt,
        s_ref_m: law.s_m,
        ref_accel_mps2: law.accel_mps2,
        ref_heading_rate_rad_s: pt.heading_rate_rad_per_m * law.speed_mps,
        tangent: pt.tangent,
        eta,
        nu,
        tau: *tau,
        battery_v: quantize(
            el.terminal_v + n.voltage_sigma_v * rng.normal(),
            n.voltage_step_v,
        ),
        battery_a: quantize(
            el.battery_a + n.current_sigma_a * rng.normal(),
            n.current_step_a,
        ),
        dvl_water_body: dvl,
    }
}
