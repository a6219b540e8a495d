//! The paper's tracking controller (eq. 3-8, after the paper's reference 7): a backstepping law.
//! With `eta~ = eta - eta_ref` (heading error wrapped), the virtual velocity
//! `v_r = J^-1(eta) (eta_ref_dot - K_p eta~ - K_i xi)`, `xi_dot = eta~` (integral action, which
//! removes the steady error an unknown current leaves), and `nu~ = nu - v_r` (eq. 5),
//!
//! ```text
//! tau = M v_r_dot + C_RB(v_r) v_r + C_A(w_r) w_r + D(w_r) w_r + g(eta) - M_A nu^_c_dot
//!       - K_v nu~ - J^T eta~                                              (eq. 6)
//! ```
//!
//! with `w_r = v_r - nu^_c` the virtual velocity through the water, `nu^_c` the controller's
//! current estimate (zero when unknown; the estimation issue supplies one). The paper's eq. (6)
//! evaluates the model terms at the measured `nu`; here they are evaluated at the virtual
//! velocity (feed-forward), because with an unknown current `D(nu) nu` overestimates the drag
//! and its slope feeds back as negative damping (it makes the BlueROV2 oscillate in a 0.25 m/s
//! current). With a correct model the closed loop is `eta~_dot = J nu~ - K_p eta~`,
//! `M nu~_dot = -K_v nu~ - J^T eta~ - (N(nu) - N(v_r))` (eq. 7-8 plus the difference of the
//! Coriolis and damping terms, which damping makes dissipative); the Lyapunov function
//! `1/2 eta~^T eta~ + 1/2 nu~^T M nu~` decreases. `v_r_dot` is exact, from `d(J^-1)/dt`.

use super::reference::{PathPoint, Reference};
use super::ControlInput;
use crate::frames::{euler_rate_matrix, rotation_body_to_ned, skew, EulerSingularity, EulerTrig};
use crate::vehicle::{stack, VehicleModel};
use crate::{Matrix3, Vector3, Vector6};
use std::f64::consts::PI;

/// Controller gains (diagonal), per degree of freedom `x, y, z, phi, theta, psi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// Position gain `K_p` (1/s).
    pub kp: Vector6,
    /// Velocity gain `K_v` (N s/m, N m s/rad).
    pub kv: Vector6,
    /// Integral gain `K_i` (1/s^2).
    pub ki: Vector6,
}

impl Default for Gains {
    /// Gains that track the BlueROV2 Heavy well (bandwidth about 0.5 rad/s in position).
    fn default() -> Self {
        Self {
            kp: Vector6::new(0.5, 0.5, 0.5, 1.0, 1.0, 1.0),
            kv: Vector6::new(40.0, 40.0, 60.0, 2.0, 2.0, 2.0),
            ki: Vector6::new(0.05, 0.05, 0.05, 0.1, 0.1, 0.1),
        }
    }
}

/// Wraps an angle to `(-pi, pi]`.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let r = (a + PI).rem_euclid(2.0 * PI) - PI;
    if r <= -PI {
        r + 2.0 * PI
    } else {
        r
    }
}

/// `T^-1(phi, theta)`, mapping Euler rates to body rates (Fossen 2011, eq. 2.29); never
/// singular.
#[inline]
fn t_inv(e: &EulerTrig) -> Matrix3 {
    Matrix3::new(
        1.0,
        0.0,
        -e.sth,
        0.0,
        e.cphi,
        e.cth * e.sphi,
        0.0,
        -e.sphi,
        e.cth * e.cphi,
    )
}

/// `d/dt T^-1` for Euler rates `phi_dot, theta_dot`.
#[inline]
fn t_inv_dot(e: &EulerTrig, phi_dot: f64, theta_dot: f64) -> Matrix3 {
    Matrix3::new(
        0.0,
        0.0,
        -e.cth * theta_dot,
        0.0,
        -e.sphi * phi_dot,
        -e.sth * theta_dot * e.sphi + e.cth * e.cphi * phi_dot,
        0.0,
        -e.cphi * phi_dot,
        -e.sth * theta_dot * e.cphi - e.cth * e.sphi * phi_dot,
    )
}

/// The controller's state: gains, integral of the error and the current estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct Tracker {
    /// Gains.
    pub gains: Gains,
    /// `xi`, the integral of `eta~`.
    pub integral: Vector6,
    /// The current the controller assumes (NED, m/s); zero when unknown.
    pub current_estimate_ned_mps: Vector3,
    /// Largest `|xi|` per axis (anti-windup), m s or rad s.
    pub integral_limit: Vector6,
}

/// What one controller tick computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Commanded force and moment.
    pub tau: Vector6,
    /// Tracking error `eta~` (heading wrapped).
    pub eta_error: Vector6,
}

impl Tracker {
    /// A controller with zero integral and no current estimate.
    pub fn new(gains: Gains) -> Self {
        Self {
            gains,
            integral: Vector6::zeros(),
            current_estimate_ned_mps: Vector3::zeros(),
            integral_limit: Vector6::new(20.0, 20.0, 20.0, 2.0, 2.0, 2.0),
        }
    }

    /// One tick: the thrust for state `(eta, nu)` and reference `r`; the integral advances by
    /// `dt_s`. `integrate` is false while the thrusters saturate (anti-windup).
    pub fn update(
        &mut self,
        model: &VehicleModel,
        eta: &Vector6,
        nu: &Vector6,
        r: &Reference,
        dt_s: f64,
        integrate: bool,
    ) -> Result<Command, EulerSingularity> {
        let e = EulerTrig::new(eta[3], eta[4], eta[5]);
        // The tracker follows the whole reference pose; a path point at it, for the input.
        let path_point = PathPoint {
            position_m: Vector3::new(r.eta[0], r.eta[1], r.eta[2]),
            tangent: Vector3::new(r.eta[5].cos(), r.eta[5].sin(), 0.0),
            curvature: Vector3::zeros(),
            heading_rad: r.eta[5],
            heading_rate_rad_per_m: 0.0,
            heading_accel_rad_per_m2: 0.0,
            on_straight: true,
        };
        self.update_with(&ControlInput {
            model,
            attitude: &e,
            eta,
            nu,
            reference: r,
            path_point: &path_point,
            dt_s,
            integrate,
        })
    }

    /// [`Self::update`] with the sines and cosines of the attitude already known (the tracker
    /// does not use the input's path point: its reference is the whole pose).
    pub fn update_with(&mut self, input: &ControlInput<'_>) -> Result<Command, EulerSingularity> {
        let ControlInput {
            model,
            attitude,
            eta,
            nu,
            reference: r,
            dt_s,
            integrate,
            ..
        } = *input;
        let e = *attitude;
        let g = &self.gains;
        let rot = rotation_body_to_ned(&e);
        let t = euler_rate_matrix(&e)?;
        let ti = t_inv(&e);
        let rt = rot.transpose();
        let mut err = eta - r.eta;
        for i in 3..6 {
            err[i] = wrap_angle(err[i]);
        }
        let v1 = Vector3::new(nu[0], nu[1], nu[2]);
        let w = Vector3::new(nu[3], nu[4], nu[5]);
        // eta_dot = J nu and the error's rate.
        let eta_dot = stack(&(rot * v1), &(t * w));
        let err_dot = eta_dot - r.eta_dot;
        // a = eta_ref_dot - K_p eta~ - K_i xi and its rate.
        let a = r.eta_dot - g.kp.component_mul(&err) - g.ki.component_mul(&self.integral);
        let a_dot = r.eta_ddot - g.kp.component_mul(&err_dot) - g.ki.component_mul(&err);
        let jinv = |x: &Vector6| {
            stack(
                &(rt * Vector3::new(x[0], x[1], x[2])),
                &(ti * Vector3::new(x[3], x[4], x[5])),
            )
        };
        let v_r = jinv(&a);
        // d(J^-1)/dt a: d(R^T)/dt = -S(w) R^T; d(T^-1)/dt from the Euler rates.
        let a_lin = Vector3::new(a[0], a[1], a[2]);
        let a_ang = Vector3::new(a[3], a[4], a[5]);
        let jinv_dot_a = stack(
            &(-skew(&w) * (rt * a_lin)),
            &(t_inv_dot(&e, eta_dot[3], eta_dot[4]) * a_ang),
        );
        let v_r_dot = jinv_dot_a + jinv(&a_dot);
        let nu_err = nu - v_r;
        let vc_body = rt * self.current_estimate_ned_mps;
        let w_r = v_r - stack(&vc_body, &Vector3::zeros());
        let nu_c_dot = stack(&(-w.cross(&vc_body)), &Vector3::zeros());
        let j_t_err = stack(
            &(rot.transpose() * Vector3::new(err[0], err[1], err[2])),
            &(t.transpose() * Vector3::new(err[3], err[4], err[5])),
        );
        let tau = model.mass_matrix() * v_r_dot
            + model.coriolis_rigid_body(&v_r)
            + model.coriolis_added_mass(&w_r)
            + model.damping(&w_r)
            + model.restoring(&e)
            - nu_c_dot.component_mul(&model.params().added_mass)
            - g.kv.component_mul(&nu_err)
            - j_t_err;
        if integrate {
            self.integral += err * dt_s;
            for i in 0..6 {
                let l = self.integral_limit[i];
                self.integral[i] = self.integral[i].clamp(-l, l);
            }
        }
        Ok(Command {
            tau,
            eta_error: err,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.1 - 2.0 * PI) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn t_inv_inverts_t() {
        let e = EulerTrig::new(0.3, -0.4, 1.0);
        let t = euler_rate_matrix(&e).unwrap();
        assert!((t_inv(&e) * t - Matrix3::identity()).norm() < 1e-12);
        // d/dt T^-1 by finite differences along phi_dot = 0.2, theta_dot = -0.1.
        let h = 1e-6;
        let a = t_inv(&EulerTrig::new(0.3 + 0.2 * h, -0.4 - 0.1 * h, 1.0));
        let b = t_inv(&EulerTrig::new(0.3 - 0.2 * h, -0.4 + 0.1 * h, 1.0));
        let fd = (a - b) / (2.0 * h);
        assert!((t_inv_dot(&e, 0.2, -0.1) - fd).norm() < 1e-8);
    }
}
