//! Simulation loops. The plant is the 6-DOF vehicle of [`crate::vehicle`] in a
//! [`CurrentField`], with state `x = [eta; nu]` (`nu` the body velocity over ground):
//!
//! ```text
//! eta_dot = J(eta) nu                                   (Fossen 2011, eq. 2.40)
//! nu_c = [R^T v_c^n; 0],  nu_r = nu - nu_c
//! nu_c_dot = [-w x (R^T v_c^n) + R^T dv_c^n/dt; 0]      (along the motion)
//! M nu_dot = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(eta) + M_A nu_c_dot
//! ```
//!
//! [`run_open_loop`] integrates it under a constant body force/moment `tau`;
//! [`closed_loop`] runs the paper's inner loop around it (reference, controller, allocation,
//! thrusters, battery).

pub mod calibrate;
pub mod closed_loop;
pub mod kind;
pub mod mission;
pub mod outer_loop;
pub mod presets;
pub mod stability;

use crate::current::{CurrentError, CurrentField};
use crate::frames::{euler_rate_matrix, rotation_body_to_ned, EulerSingularity, EulerTrig};
use crate::integrate::{rk4_step, Dynamics, StepError};
use crate::vehicle::{stack, VehicleModel};
use crate::{Vector12, Vector3, Vector6};
use std::cell::Cell;

/// Why the vehicle's derivative cannot be evaluated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// Pitch at +-90 deg: zyx Euler angles are singular.
    #[error(transparent)]
    Euler(#[from] EulerSingularity),
    /// No current known where the vehicle is.
    #[error(transparent)]
    Current(#[from] CurrentError),
}

/// An attitude `[phi, theta, psi]` and its sines and cosines.
pub type KeptTrig = ([f64; 3], EulerTrig);

/// The sines and cosines of the attitude of `x`: `kept`'s when it holds that same attitude
/// (the same numbers, computed once), else computed.
#[inline]
pub(crate) fn trig_of(kept: Option<KeptTrig>, x: &Vector12) -> EulerTrig {
    let a = [x[3], x[4], x[5]];
    match kept {
        Some((k, e)) if k == a => e,
        _ => EulerTrig::new(a[0], a[1], a[2]),
    }
}

/// The vehicle in a current under body force/moment `tau` (N, N m).
#[derive(Clone, Debug)]
pub struct Plant<'a, C> {
    /// The vehicle.
    pub model: &'a VehicleModel,
    /// The water around it.
    pub current: C,
    /// Body-frame force and moment `[X, Y, Z, K, M, N]`, held over the step.
    pub tau: Vector6,
    /// The sines and cosines of the last attitude evaluated: a step's first stage is the
    /// previous step's end, which the closed loop has evaluated already.
    trig: Cell<Option<KeptTrig>>,
}

impl<'a, C> Plant<'a, C> {
    /// The vehicle `model` in `current` under `tau`.
    pub fn new(model: &'a VehicleModel, current: C, tau: Vector6) -> Self {
        Self::with_trig(model, current, tau, None)
    }

    /// [`Self::new`], knowing already the sines and cosines `kept` of an attitude (from
    /// [`Self::kept_trig`] of the previous tick's plant).
    pub fn with_trig(
        model: &'a VehicleModel,
        current: C,
        tau: Vector6,
        kept: Option<KeptTrig>,
    ) -> Self {
        Self {
            model,
            current,
            tau,
            trig: Cell::new(kept),
        }
    }

    /// The sines and cosines of the last attitude evaluated.
    pub fn kept_trig(&self) -> Option<KeptTrig> {
        self.trig.get()
    }

    /// The sines and cosines of the attitude of `x`, kept for the next call at the same
    /// attitude (the same numbers, computed once).
    #[inline]
    pub fn trig(&self, x: &Vector12) -> EulerTrig {
        let e = trig_of(self.trig.get(), x);
        self.trig.set(Some(([x[3], x[4], x[5]], e)));
        e
    }
}

/// Splits the state `[eta; nu]`.
#[inline]
pub fn split_state(x: &Vector12) -> (Vector6, Vector6) {
    (
        x.fixed_rows::<6>(0).into_owned(),
        x.fixed_rows::<6>(6).into_owned(),
    )
}

impl<C: CurrentField> Dynamics<12> for Plant<'_, C> {
    type Error = PlantError;

    #[inline]
    fn derivative(&self, t_s: f64, x: &Vector12) -> Result<Vector12, PlantError> {
        let e = self.trig(x);
        let r = rotation_body_to_ned(&e);
        let t = euler_rate_matrix(&e)?;
        let (_, nu) = split_state(x);
        let v1 = Vector3::new(nu[0], nu[1], nu[2]);
        let w = Vector3::new(nu[3], nu[4], nu[5]);
        let pos_dot = r * v1;
        let sample = self
            .current
            .sample(&Vector3::new(x[0], x[1], x[2]), t_s, &pos_dot)?;
        let rt = r.transpose();
        let vc_body = rt * sample.velocity_ned_mps;
        let nu_c = stack(&vc_body, &Vector3::zeros());
        let nu_r = nu - nu_c;
        let nu_c_dot = stack(
            &(-w.cross(&vc_body) + rt * sample.rate_ned_mps2),
            &Vector3::zeros(),
        );
        let nu_dot = self
            .model
            .acceleration(&e, &nu, &nu_r, &nu_c_dot, &self.tau);
        let ang_dot = t * w;
        let mut dx = Vector12::zeros();
        dx.fixed_rows_mut::<3>(0).copy_from(&pos_dot);
        dx.fixed_rows_mut::<3>(3).copy_from(&ang_dot);
        dx.fixed_rows_mut::<6>(6).copy_from(&nu_dot);
        Ok(dx)
    }
}

/// Timing of a fixed-step run with decimated output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Integration step (s).
    pub dt_s: f64,
    /// Number of steps between output samples (>= 1).
    pub steps_per_sample: usize,
    /// Number of output samples after the initial one.
    pub samples: usize,
}

/// Why a [`Timing`] cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TimingError {
    /// The step is not a positive finite number.
    #[error("dt must be a positive finite number of seconds, got {0}")]
    Step(f64),
    /// The output interval is not a whole number of steps.
    #[error("the output interval {every_s} s must be a positive whole multiple of dt = {dt_s} s")]
    Every {
        /// Output interval (s).
        every_s: f64,
        /// Step (s).
        dt_s: f64,
    },
    /// The duration is negative or not finite.
    #[error("duration must be a finite number of seconds >= 0, got {0}")]
    Duration(f64),
}

impl Timing {
    /// Steps of `dt_s`, a sample every `every_s` (a whole multiple of `dt_s`, to 1e-9 relative),
    /// samples at `0, every, 2 every, ...` up to `duration_s`.
    pub fn new(dt_s: f64, every_s: f64, duration_s: f64) -> Result<Self, TimingError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(TimingError::Step(dt_s));
        }
        let ratio = every_s / dt_s;
        let steps = ratio.round();
        if !(every_s.is_finite() && every_s > 0.0 && steps >= 1.0)
            || (ratio - steps).abs() > 1e-9 * ratio.max(1.0)
        {
            return Err(TimingError::Every { every_s, dt_s });
        }
        if !(duration_s.is_finite() && duration_s >= 0.0) {
            return Err(TimingError::Duration(duration_s));
        }
        let samples = (duration_s / every_s * (1.0 + 1e-12)).floor() as usize;
        Ok(Self {
            dt_s,
            steps_per_sample: steps as usize,
            samples,
        })
    }

    /// Time of step `k` (computed from the index, so no rounding accumulates).
    #[inline]
    pub fn step_time_s(&self, k: usize) -> f64 {
        k as f64 * self.dt_s
    }
}

/// Why a checked open-loop run ([`run_open_loop_checked`]) stopped before its end.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OpenLoopError<E> {
    /// A step failed (singularity, non-finite state, no current data).
    #[error(transparent)]
    Step(#[from] StepError<E>),
    /// The state left what any vehicle does ([`closed_loop::PHYSICAL_LIMITS`]).
    #[error("at t = {t_s} s the state left what is physical: {what} (the integration diverged: a smaller dt?)")]
    Diverged {
        /// When (s).
        t_s: f64,
        /// What left its bound.
        what: String,
    },
}

/// [`run_open_loop`] with the closed loop's physical bounds checked after every step (the
/// body velocities and rates, elements 6-11 of the state, and the distance from the start,
/// elements 0-2): a run that diverges stops there, its samples before it reported, instead
/// of printing numbers no vehicle reaches. For states of 12 elements or more (6-DOF).
pub fn run_open_loop_checked<D: Dynamics<N>, const N: usize>(
    plant: &D,
    x0: nalgebra::SVector<f64, N>,
    timing: Timing,
    mut on_sample: impl FnMut(f64, &nalgebra::SVector<f64, N>),
) -> Result<nalgebra::SVector<f64, N>, OpenLoopError<D::Error>> {
    let l = closed_loop::PHYSICAL_LIMITS;
    let norm3 = |x: &nalgebra::SVector<f64, N>, i: usize| {
        (x[i] * x[i] + x[i + 1] * x[i + 1] + x[i + 2] * x[i + 2]).sqrt()
    };
    let start = if N >= 12 { norm3(&x0, 0) } else { 0.0 };
    integrate_sampled(plant, x0, timing, &mut on_sample, |x| {
        if N < 12 {
            return None;
        }
        let (v, w, d) = (norm3(x, 6), norm3(x, 9), norm3(x, 0) - start);
        if v > l.speed_mps {
            Some(format!("speed {v:.3e} m/s beyond {} m/s", l.speed_mps))
        } else if w > l.rate_rad_s {
            Some(format!(
                "angular rate {w:.3e} rad/s beyond {} rad/s",
                l.rate_rad_s
            ))
        } else if d > l.distance_m {
            Some(format!(
                "{d:.3e} m from the start, beyond {} m",
                l.distance_m
            ))
        } else {
            None
        }
    })
}

/// RK4 from `x0`, `on_sample` at `t = 0` and every `timing.steps_per_sample` steps, stopping
/// where `unphysical` says why the state after a step is not one.
fn integrate_sampled<D: Dynamics<N>, const N: usize>(
    plant: &D,
    x0: nalgebra::SVector<f64, N>,
    timing: Timing,
    on_sample: &mut impl FnMut(f64, &nalgebra::SVector<f64, N>),
    mut unphysical: impl FnMut(&nalgebra::SVector<f64, N>) -> Option<String>,
) -> Result<nalgebra::SVector<f64, N>, OpenLoopError<D::Error>> {
    let mut x = x0;
    on_sample(0.0, &x);
    let mut k = 0usize;
    for _ in 0..timing.samples {
        for _ in 0..timing.steps_per_sample {
            rk4_step(plant, timing.step_time_s(k), &mut x, timing.dt_s)?;
            k += 1;
            if let Some(what) = unphysical(&x) {
                return Err(OpenLoopError::Diverged {
                    t_s: timing.step_time_s(k),
                    what,
                });
            }
        }
        on_sample(timing.step_time_s(k), &x);
    }
    Ok(x)
}

/// Integrates the vehicle under constant `tau` from state `x0` (velocities over ground) with
/// RK4, calling `on_sample(t, x)` at `t = 0` and every `timing.steps_per_sample` steps. Stops
/// at the first error (singularity, non-finite state, no current data), after reporting every
/// sample before it.
pub fn run_open_loop<D: Dynamics<N>, const N: usize>(
    plant: &D,
    x0: nalgebra::SVector<f64, N>,
    timing: Timing,
    mut on_sample: impl FnMut(f64, &nalgebra::SVector<f64, N>),
) -> Result<nalgebra::SVector<f64, N>, StepError<D::Error>> {
    integrate_sampled(plant, x0, timing, &mut on_sample, |_| None).map_err(|e| match e {
        OpenLoopError::Step(e) => e,
        OpenLoopError::Diverged { .. } => unreachable!("no bound is checked"),
    })
}
