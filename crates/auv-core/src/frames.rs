//! Reference frames and rotations: the North-East-Down (NED) earth frame, the body frame
//! (x forward, y starboard, z down) and the zyx Euler-angle kinematics of Fossen (2011),
//! eq. (2.18) `R_zyx = Rz(psi) Ry(theta) Rx(phi)` and eq. (2.28) `T_zyx`, joined in
//! `J(eta) = blockdiag(R, T)` of eq. (2.40).

use crate::{Matrix3, Vector3};

/// Smallest `|cos(theta)|` accepted by [`euler_rate_matrix`] (about 0.057 deg from +-90 deg).
pub const EULER_SINGULARITY_COS: f64 = 1e-3;

/// Sines and cosines of the three Euler angles, computed once and shared by `R` and `T`.
#[derive(Clone, Copy, Debug)]
pub struct EulerTrig {
    /// sin(phi), cos(phi)
    pub sphi: f64,
    /// cos(phi)
    pub cphi: f64,
    /// sin(theta)
    pub sth: f64,
    /// cos(theta)
    pub cth: f64,
    /// sin(psi)
    pub spsi: f64,
    /// cos(psi)
    pub cpsi: f64,
}

impl EulerTrig {
    /// Trigonometry of the angles `phi, theta, psi` (rad).
    #[inline]
    pub fn new(phi_rad: f64, theta_rad: f64, psi_rad: f64) -> Self {
        Self::from_sin_cos(phi_rad.sin_cos(), theta_rad.sin_cos(), psi_rad.sin_cos())
    }

    /// From the sines and cosines `(sin, cos)` of `phi`, `theta` and `psi`, computed
    /// elsewhere.
    #[inline]
    pub fn from_sin_cos(
        (sphi, cphi): (f64, f64),
        (sth, cth): (f64, f64),
        (spsi, cpsi): (f64, f64),
    ) -> Self {
        Self {
            sphi,
            cphi,
            sth,
            cth,
            spsi,
            cpsi,
        }
    }
}

/// The Euler angles are singular: `|theta|` is too close to 90 deg for `T_zyx` (Fossen eq. 2.28).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub struct EulerSingularity {
    /// The offending pitch angle, in degrees (NaN when the state is no longer a number).
    pub theta_deg: f64,
}

impl std::fmt::Display for EulerSingularity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self.theta_deg;
        if t.is_nan() {
            write!(
                f,
                "the pitch angle is no longer a number: the integration diverged (try a smaller time step)"
            )
        } else if t.abs() >= 90.0 {
            write!(
                f,
                "pitch theta = {t:.4} deg: one step jumped past the Euler-angle singularity at +-90 deg (the integration diverged or the vehicle pitched over; try a smaller time step)"
            )
        } else {
            write!(
                f,
                "pitch theta = {t:.4} deg reached the Euler-angle singularity at +-90 deg (cos theta below {EULER_SINGULARITY_COS}): zyx Euler angles cannot describe the attitude there"
            )
        }
    }
}

/// Rotation matrix body to NED, `R_zyx(phi, theta, psi) = Rz(psi) Ry(theta) Rx(phi)`
/// (Fossen 2011, eq. 2.18).
#[inline]
pub fn rotation_body_to_ned(e: &EulerTrig) -> Matrix3 {
    let EulerTrig {
        sphi,
        cphi,
        sth,
        cth,
        spsi,
        cpsi,
    } = *e;
    Matrix3::new(
        cpsi * cth,
        -spsi * cphi + cpsi * sth * sphi,
        spsi * sphi + cpsi * cphi * sth,
        spsi * cth,
        cpsi * cphi + sphi * sth * spsi,
        -cpsi * sphi + sth * spsi * cphi,
        -sth,
        cth * sphi,
        cth * cphi,
    )
}

/// Euler-angle rate matrix `T_zyx(phi, theta)` mapping body rates `[p, q, r]` to
/// `[phi_dot, theta_dot, psi_dot]` (Fossen 2011, eq. 2.28). Singular at `theta = +-90 deg`:
/// returns an error when `cos(theta) < EULER_SINGULARITY_COS`, never a matrix of infinities.
/// A negative `cos(theta)` counts too: pitch is kept in (-90, 90) deg, so a step that jumps
/// over the singularity is caught as well.
#[inline]
pub fn euler_rate_matrix(e: &EulerTrig) -> Result<Matrix3, EulerSingularity> {
    if e.cth.is_nan() || e.cth < EULER_SINGULARITY_COS {
        return Err(EulerSingularity {
            theta_deg: e.sth.atan2(e.cth).to_degrees(),
        });
    }
    let tth = e.sth / e.cth;
    Ok(Matrix3::new(
        1.0,
        e.sphi * tth,
        e.cphi * tth,
        0.0,
        e.cphi,
        -e.sphi,
        0.0,
        e.sphi / e.cth,
        e.cphi / e.cth,
    ))
}

/// Skew-symmetric matrix `S(a)` with `S(a) b = a x b` (Fossen 2011, eq. 2.10).
#[inline]
pub fn skew(a: &Vector3) -> Matrix3 {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn elementary(phi: f64, theta: f64, psi: f64) -> Matrix3 {
        let rx = Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            phi.cos(),
            -phi.sin(),
            0.0,
            phi.sin(),
            phi.cos(),
        );
        let ry = Matrix3::new(
            theta.cos(),
            0.0,
            theta.sin(),
            0.0,
            1.0,
            0.0,
            -theta.sin(),
            0.0,
            theta.cos(),
        );
        let rz = Matrix3::new(
            psi.cos(),
            -psi.sin(),
            0.0,
            psi.sin(),
            psi.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        );
        rz * ry * rx
    }

    proptest! {
        #[test]
        fn rotation_is_product_of_elementary_rotations_and_orthonormal(
            phi in -3.2f64..3.2, theta in -1.5f64..1.5, psi in -7.0f64..7.0
        ) {
            let r = rotation_body_to_ned(&EulerTrig::new(phi, theta, psi));
            let expected = elementary(phi, theta, psi);
            prop_assert!((r - expected).abs().max() < 1e-14);
            prop_assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
        }

        #[test]
        fn skew_is_cross_product(a in prop::array::uniform3(-10.0f64..10.0), b in prop::array::uniform3(-10.0f64..10.0)) {
            let a = Vector3::from(a);
            let b = Vector3::from(b);
            prop_assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-12);
        }

        #[test]
        fn euler_rates_invert_angular_velocity(
            phi in -3.0f64..3.0, theta in -1.4f64..1.4, p in -1.0f64..1.0, q in -1.0f64..1.0, r in -1.0f64..1.0
        ) {
            // T^-1 = [[1, 0, -s th], [0, c ph, c th s ph], [0, -s ph, c th c ph]] (Fossen eq. 2.29)
            let e = EulerTrig::new(phi, theta, 0.0);
            let t = euler_rate_matrix(&e).unwrap();
            let tinv = Matrix3::new(1.0, 0.0, -e.sth, 0.0, e.cphi, e.cth * e.sphi, 0.0, -e.sphi, e.cth * e.cphi);
            let w = Vector3::new(p, q, r);
            prop_assert!((tinv * (t * w) - w).norm() < 1e-9);
        }
    }

    #[test]
    fn singular_pitch_is_an_error() {
        let e = EulerTrig::new(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        let err = euler_rate_matrix(&e).unwrap_err();
        assert_relative_eq!(err.theta_deg, 90.0, epsilon = 1e-9);
        assert!(euler_rate_matrix(&EulerTrig::new(0.0, 1.5, 0.0)).is_ok());
        // jumped over +90 deg: cos(theta) < 0
        assert!(euler_rate_matrix(&EulerTrig::new(0.0, 1.6, 0.0)).is_err());
        assert!(euler_rate_matrix(&EulerTrig::new(0.0, -1.6, 0.0)).is_err());
    }
}
