//! Analytic currents that vary in space, for tests and teaching (and route planning, whose
//! checks need them): a linear field and the double gyre.
//!
//! - [`Linear`]: `v(x) = v0 + G x`, `x` the NED position (m), `G[i][j] = d v_i / d x_j` (1/s);
//!   steady, so its rate along a motion `m` is `G m`.
//! - [`DoubleGyre`]: the standard time-periodic double gyre (Shadden, Lekien and Marsden
//!   2005), scaled to a length `L` (m) and a velocity amplitude `A` (m/s). With `X` the east
//!   coordinate and `Y` the north coordinate over `L`, the stream function is
//!   `psi = A L sin(pi f(X, t)) sin(pi Y)`, `f = a(t) X^2 + b(t) X`,
//!   `a = epsilon sin(omega t)`, `b = 1 - 2 epsilon sin(omega t)`; the velocity
//!   `u_east = -pi A sin(pi f) cos(pi Y)`, `u_north = pi A cos(pi f) sin(pi Y) df/dX`
//!   (divergence-free, peak speed about `pi A`). Its two gyres fill `0 <= X <= 2`,
//!   `0 <= Y <= 1` (east 0 to 2L, north 0 to L from the NED origin) and repeat beyond.
//!   The rate along a motion is computed from the analytic derivatives.

use super::{CurrentError, CurrentField, CurrentSample};
use crate::Vector3;
use nalgebra::Matrix3;
use std::f64::consts::PI;

/// A current linear in position: `v = v0 + G x`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linear {
    /// The velocity at the NED origin (m/s).
    pub velocity_ned_mps: Vector3,
    /// `G[i][j] = d v_i / d x_j` over NED position (1/s).
    pub gradient_per_s: Matrix3<f64>,
}

impl CurrentField for Linear {
    fn sample(&self, p: &Vector3, _t: f64, m: &Vector3) -> Result<CurrentSample, CurrentError> {
        Ok(CurrentSample {
            velocity_ned_mps: self.velocity_ned_mps + self.gradient_per_s * p,
            rate_ned_mps2: self.gradient_per_s * m,
        })
    }
}

/// The time-periodic double gyre (see the module's documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoubleGyre {
    /// `A` (m/s): the peak speed is about `pi A`.
    pub amplitude_mps: f64,
    /// `epsilon`: how far the gyres' boundary swings (0: steady).
    pub epsilon: f64,
    /// `omega` (rad/s): the angular frequency of the swing.
    pub omega_rad_s: f64,
    /// `L` (m): each gyre is `L` by `L`.
    pub length_m: f64,
}

impl DoubleGyre {
    /// Velocity (NED) and its derivatives: `(v, dv/dt, dv/dx_north, dv/dx_east)`.
    fn eval(&self, p: &Vector3, t: f64) -> (Vector3, Vector3, Vector3, Vector3) {
        let (a_amp, l) = (self.amplitude_mps, self.length_m);
        let (x, y) = (p.y / l, p.x / l); // X east, Y north
        let (s_wt, c_wt) = (self.omega_rad_s * t).sin_cos();
        let a = self.epsilon * s_wt;
        let b = 1.0 - 2.0 * self.epsilon * s_wt;
        let a_t = self.epsilon * self.omega_rad_s * c_wt;
        let b_t = -2.0 * a_t;
        let f = a * x * x + b * x;
        let f_x = 2.0 * a * x + b;
        let f_xx = 2.0 * a;
        let f_t = a_t * x * x + b_t * x;
        let f_xt = 2.0 * a_t * x + b_t;
        let (s_f, c_f) = (PI * f).sin_cos();
        let (s_y, c_y) = (PI * y).sin_cos();
        let pa = PI * a_amp;
        let ue = -pa * s_f * c_y;
        let un = pa * c_f * s_y * f_x;
        // Derivatives in X, Y (nondimensional) and t.
        let ue_x = -pa * PI * c_f * f_x * c_y;
        let ue_y = pa * PI * s_f * s_y;
        let ue_t = -pa * PI * c_f * f_t * c_y;
        let un_x = pa * s_y * (-PI * s_f * f_x * f_x + c_f * f_xx);
        let un_y = pa * PI * c_f * c_y * f_x;
        let un_t = pa * s_y * (-PI * s_f * f_t * f_x + c_f * f_xt);
        (
            Vector3::new(un, ue, 0.0),
            Vector3::new(un_t, ue_t, 0.0),
            Vector3::new(un_y, ue_y, 0.0) / l,
            Vector3::new(un_x, ue_x, 0.0) / l,
        )
    }
}

impl CurrentField for DoubleGyre {
    fn sample(&self, p: &Vector3, t: f64, m: &Vector3) -> Result<CurrentSample, CurrentError> {
        let (v, dt, dn, de) = self.eval(p, t);
        Ok(CurrentSample {
            velocity_ned_mps: v,
            rate_ned_mps2: dt + dn * m.x + de * m.y,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rate along a motion is the finite difference of the velocity along it.
    fn rate_matches_differences(f: &dyn CurrentField, p: Vector3, t: f64, m: Vector3) {
        let h = 1e-3;
        let at = |k: f64| f.sample(&(p + m * k), t + k, &m).unwrap().velocity_ned_mps;
        let fd = (at(h) - at(-h)) / (2.0 * h);
        let r = f.sample(&p, t, &m).unwrap().rate_ned_mps2;
        assert!((fd - r).norm() <= 1e-7 * (1.0 + r.norm()), "{fd} vs {r}");
    }

    #[test]
    fn linear_is_linear_and_its_rate_is_g_m() {
        let g = Matrix3::new(1e-4, 2e-5, 0.0, -3e-5, 5e-5, 0.0, 0.0, 0.0, 0.0);
        let f = Linear {
            velocity_ned_mps: Vector3::new(0.1, -0.2, 0.0),
            gradient_per_s: g,
        };
        let p = Vector3::new(1000.0, -500.0, 10.0);
        let s = f.sample(&p, 3.0, &Vector3::new(1.0, 0.5, 0.0)).unwrap();
        assert!((s.velocity_ned_mps - Vector3::new(0.19, -0.255, 0.0)).norm() < 1e-12);
        rate_matches_differences(&f, p, 100.0, Vector3::new(1.2, -0.4, 0.0));
    }

    #[test]
    fn the_double_gyre_is_the_standard_one() {
        let f = DoubleGyre {
            amplitude_mps: 0.1,
            epsilon: 0.25,
            omega_rad_s: 2.0 * PI / 36_000.0,
            length_m: 10_000.0,
        };
        // At t = 0 (a = 0, b = 1) the gyres are steady cells: the boundary at X = 1 has no
        // east-west flow, the centre of the west gyre (X = 0.5, Y = 0.5) is still.
        let c = f
            .sample(&Vector3::new(5000.0, 5000.0, 0.0), 0.0, &Vector3::zeros())
            .unwrap();
        assert!(c.velocity_ned_mps.norm() < 1e-12);
        let b = f
            .sample(&Vector3::new(2500.0, 10_000.0, 0.0), 0.0, &Vector3::zeros())
            .unwrap();
        assert!(b.velocity_ned_mps.y.abs() < 1e-12);
        // Along the south edge (Y = 0) the flow is east-west only, pi A at most.
        let s = f
            .sample(&Vector3::new(0.0, 5000.0, 0.0), 0.0, &Vector3::zeros())
            .unwrap();
        assert!(s.velocity_ned_mps.x.abs() < 1e-12);
        assert!((s.velocity_ned_mps.y.abs() - PI * 0.1).abs() < 1e-12);
        // Divergence-free, and the rate is the derivative along the motion, at any time.
        for k in 0..20 {
            let p = Vector3::new(437.0 * k as f64, 911.0 * k as f64, 0.0);
            let t = 1777.0 * k as f64;
            let (_, _, dn, de) = f.eval(&p, t);
            assert!((dn.x + de.y).abs() < 1e-15, "divergence {}", dn.x + de.y);
            rate_matches_differences(&f, p, t, Vector3::new(0.7, -1.1, 0.0));
        }
    }
}
