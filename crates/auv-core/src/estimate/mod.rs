//! Estimating the unknown current from what the vehicle's sensors give (the paper's Section
//! 3.1, eq. 18-21, and errata 6 of `docs/paper-notes.md`), fusing the estimates, and telling a real change
//! of current from noise.
//!
//! - [`power_along_speed`] (the paper's estimator): the electrical power of the thrusters is a
//!   scalar, so at one heading it gives one equation: the speed through the water along the
//!   body's x axis whose steady thrust (`tau = D(nu_r) nu_r + g`, eq. 21 with the errors at
//!   zero) costs that power through the allocation and the thrusters' curves. The current
//!   component along the motion is the ground speed minus it. Course changes observe the
//!   other components.
//! - [`thrust_relative_velocity`]: the controller's own thrust in steady state gives the full
//!   relative velocity by inverting the damping axis by axis; current = velocity over ground
//!   minus relative velocity (rotated to NED).
//! - A direct measurement: DVL water track (relative velocity) and bottom track (ground
//!   velocity), or an ADCP, with noise.
//!
//! [`CurrentFilter`] is a Kalman filter on the NED current (a random walk), taking either
//! full 3-vector or scalar along-track measurements, with its covariance; a CUSUM test on the
//! normalized innovations ([`Cusum`]) flags a change of current, after which the filter's
//! covariance is reopened so the estimate follows the new current quickly.

pub mod motors;
pub mod power_curve;

use crate::frames::EulerTrig;
use crate::sim::kind::{Memo, VehicleKind};
use crate::vehicle::VehicleModel;
use crate::{Matrix3, Vector3, Vector6};

/// A small deterministic random number generator (SplitMix64) with Gaussian samples, so a seed
/// makes a noisy run reproducible.
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    state: u64,
    spare: Option<f64>,
}

impl Rng {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed ^ 0x9E37_79B9_7F4A_7C15,
            spare: None,
        }
    }
    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// Inverts `y = (Dl + Dq |x|) x` for `x`.
#[inline]
fn invert_damping(y: f64, dl: f64, dq: f64) -> f64 {
    if dq > 0.0 {
        y.signum() * (-dl + (dl * dl + 4.0 * dq * y.abs()).sqrt()) / (2.0 * dq)
    } else if dl > 0.0 {
        y / dl
    } else {
        0.0
    }
}

/// Relative linear velocity (body frame) that the thrust `tau` balances in steady, straight
/// motion: `tau_i - g_i = (Dl_i + Dq_i |v_i|) v_i` for surge, sway and heave.
pub fn thrust_relative_velocity(model: &VehicleModel, tau: &Vector6, eta: &Vector6) -> Vector3 {
    let p = model.params();
    let g = model.restoring(&EulerTrig::new(eta[3], eta[4], eta[5]));
    Vector3::from_fn(|i, _| {
        invert_damping(tau[i] - g[i], p.linear_damping[i], p.quadratic_damping[i])
    })
}

/// Electrical power of the thrusters (W) for steady surge at relative speed `u_r` (body x),
/// at supply voltage `v`: thrust `D(nu_r) nu_r + g`, allocated, through the thrusters' curves.
pub fn steady_surge_power_w(
    model: &VehicleModel,
    kind: &dyn VehicleKind,
    eta: &Vector6,
    u_r: f64,
    v: f64,
) -> f64 {
    let mut nu_r = Vector6::zeros();
    nu_r[0] = u_r;
    let tau = model.damping(&nu_r) + model.restoring(&EulerTrig::new(eta[3], eta[4], eta[5]));
    let a = kind.allocate(&tau, &nu_r, v);
    kind.current_a(&a, v, &Memo::default()) * v
}

/// The paper's estimator (eq. 18-21): the forward speed through the water (m/s, >= 0) whose
/// steady thrust costs the measured thruster power `power_w` at voltage `v`, by bisection on
/// the monotone curve of [`steady_surge_power_w`] up to `u_max`.
pub fn power_along_speed(
    model: &VehicleModel,
    kind: &dyn VehicleKind,
    eta: &Vector6,
    power_w: f64,
    v: f64,
    u_max: f64,
) -> f64 {
    if steady_surge_power_w(model, kind, eta, u_max, v) <= power_w {
        return u_max;
    }
    crate::numeric::bisect((0.0, u_max), 40, |u| {
        steady_surge_power_w(model, kind, eta, u, v) < power_w
    })
}

/// A Kalman filter on the NED current, modelled as a random walk.
#[derive(Clone, Debug, PartialEq)]
pub struct CurrentFilter {
    /// Estimate (m/s, NED).
    pub estimate: Vector3,
    /// Covariance (m^2/s^2).
    pub covariance: Matrix3,
    /// Random-walk intensity (m^2/s^3).
    pub process_noise: f64,
    /// Variance the filter starts from and reopens to after a change (m^2/s^2).
    pub initial_variance: f64,
}

impl CurrentFilter {
    /// A filter starting at `prior` with variance `initial_variance` per axis.
    pub fn new(prior: Vector3, initial_variance: f64, process_noise: f64) -> Self {
        Self {
            estimate: prior,
            covariance: Matrix3::identity() * initial_variance,
            process_noise,
            initial_variance,
        }
    }

    /// Time update over `dt_s`.
    pub fn predict(&mut self, dt_s: f64) {
        self.covariance += Matrix3::identity() * (self.process_noise * dt_s);
    }

    /// Update with a full measurement `z` of covariance `r`; returns the normalized innovation
    /// squared (chi-square with 3 degrees of freedom when the model holds).
    pub fn update(&mut self, z: &Vector3, r: &Matrix3) -> f64 {
        let y = z - self.estimate;
        let s = self.covariance + r;
        let Some(s_inv) = s.try_inverse() else {
            return 0.0;
        };
        let k = self.covariance * s_inv;
        self.estimate += k * y;
        self.covariance = (Matrix3::identity() - k) * self.covariance;
        self.covariance = 0.5 * (self.covariance + self.covariance.transpose());
        y.dot(&(s_inv * y))
    }

    /// The normalized squared innovation `y^2 / s` that [`Self::update_scalar`] would see for
    /// `z`, without updating.
    pub fn nis(&self, z: f64, h: &Vector3, r: f64) -> f64 {
        let y = z - h.dot(&self.estimate);
        let s = h.dot(&(self.covariance * h)) + r;
        if s > 0.0 {
            y * y / s
        } else {
            0.0
        }
    }

    /// Update with a scalar measurement `z = h . v_c + noise(r)`; returns the normalized
    /// innovation squared (1 degree of freedom).
    pub fn update_scalar(&mut self, z: f64, h: &Vector3, r: f64) -> f64 {
        let y = z - h.dot(&self.estimate);
        let ph = self.covariance * h;
        let s = h.dot(&ph) + r;
        if s <= 0.0 {
            return 0.0;
        }
        let k = ph / s;
        self.estimate += k * y;
        self.covariance -= k * ph.transpose();
        self.covariance = 0.5 * (self.covariance + self.covariance.transpose());
        y * y / s
    }

    /// One-sigma uncertainty, the root of the trace over 3 (m/s).
    pub fn sigma_mps(&self) -> f64 {
        (self.covariance.trace() / 3.0).max(0.0).sqrt()
    }

    /// Forgets what it knew (after a detected change).
    pub fn reopen(&mut self) {
        self.covariance = Matrix3::identity() * self.initial_variance;
    }
}

/// A one-sided CUSUM on normalized innovations: `g <- max(0, g + nis / dof - 1 - drift)`,
/// alarm when `g > threshold`, then reset. With `drift` 2 and `threshold` 40 a steady current
/// under the default sensor noise raises no alarm over hours, while a reversal of 0.4 m/s
/// raises one within seconds of the estimators seeing it.
#[derive(Clone, Debug, PartialEq)]
pub struct Cusum {
    /// Statistic.
    pub g: f64,
    /// Allowance per sample above the expected value.
    pub drift: f64,
    /// Alarm level.
    pub threshold: f64,
}

impl Cusum {
    /// A test with `drift` and `threshold`.
    pub fn new(drift: f64, threshold: f64) -> Self {
        Self {
            g: 0.0,
            drift,
            threshold,
        }
    }
    /// Feeds a normalized innovation squared with `dof` degrees of freedom; true on alarm.
    pub fn update(&mut self, nis: f64, dof: f64) -> bool {
        self.g = (self.g + nis / dof - 1.0 - self.drift).max(0.0);
        if self.g > self.threshold {
            self.g = 0.0;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_reproducible_and_normal() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let xs: Vec<f64> = (0..20000).map(|_| a.normal()).collect();
        assert!(xs
            .iter()
            .zip((0..20000).map(|_| b.normal()))
            .all(|(x, y)| *x == y));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    #[test]
    fn damping_inverts() {
        for y in [-50.0, -1.0, 0.0, 3.0, 80.0] {
            let x = invert_damping(y, 13.7, 141.0);
            assert!(((13.7 + 141.0 * x.abs()) * x - y).abs() < 1e-9);
        }
    }

    #[test]
    fn filter_converges_and_cusum_flags_a_step() {
        let mut rng = Rng::new(1);
        let mut f = CurrentFilter::new(Vector3::zeros(), 0.25, 1e-6);
        let mut c = Cusum::new(2.0, 40.0);
        let r = Matrix3::identity() * 0.01;
        let truth = Vector3::new(0.2, -0.1, 0.0);
        for _ in 0..200 {
            f.predict(1.0);
            let z = truth + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.1;
            let nis = f.update(&z, &r);
            assert!(!c.update(nis, 3.0));
        }
        assert!((f.estimate - truth).norm() < 0.03);
        let flipped = -truth;
        let mut alarmed = None;
        for k in 0..60 {
            f.predict(1.0);
            let z = flipped + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.1;
            if c.update(f.update(&z, &r), 3.0) {
                alarmed = Some(k);
                break;
            }
        }
        assert!(alarmed.is_some_and(|k| k < 20), "{alarmed:?}");
    }
}
