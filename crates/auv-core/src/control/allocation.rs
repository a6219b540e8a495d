//! Thrust allocation: thruster `i` at `r_i` pushing along the unit direction `d_i` with force
//! `f_i` gives `tau = B f`, `B` the 6 x n matrix with columns `[d_i; r_i x d_i]` (Fossen 2011,
//! ch. 12). The unconstrained least-norm solution is `f = B^+ tau`; when a thruster would
//! exceed its limits it is fixed at the limit and the rest of `tau` is redistributed over the
//! free thrusters (`f_F = B_F^T (B_F B_F^T)^-1 (tau - B_S f_S)`), repeating until every force
//! is within its limits. When the limits leave `tau` out of reach the result is the closest
//! the free thrusters can come, and it is reported as saturated. Fixed sizes, no allocation.

use crate::{Matrix6, Vector3, Vector6};
use nalgebra::{SMatrix, SVector};

/// The BlueROV2 Heavy's eight thrusters.
pub const N_THRUSTERS: usize = 8;

/// Forces of the thrusters (N).
pub type Forces = SVector<f64, N_THRUSTERS>;

/// A thruster's place on the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrusterGeometry {
    /// Position in the body frame (m).
    pub position_m: Vector3,
    /// Unit direction of positive thrust in the body frame.
    pub direction: Vector3,
}

/// Why a thruster layout cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AllocationError {
    /// Not the number of thrusters this allocator handles.
    #[error("expected {N_THRUSTERS} thrusters, got {0}")]
    Count(usize),
    /// A direction is not a unit vector.
    #[error("thruster {0}: direction must be a non-zero vector")]
    Direction(usize),
    /// The thrusters cannot produce every force and moment.
    #[error("the thrusters cannot act in all 6 degrees of freedom (B has rank < 6)")]
    Rank,
}

/// The allocator for one layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Allocator {
    b: SMatrix<f64, 6, N_THRUSTERS>,
    b_pinv: SMatrix<f64, N_THRUSTERS, 6>,
}

/// The result of one allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation {
    /// Thruster forces, within their limits (N).
    pub forces: Forces,
    /// The force and moment they give, `B f`.
    pub tau: Vector6,
    /// Whether some thruster is at its limit and `tau` differs from the request.
    pub saturated: bool,
}

impl Allocator {
    /// The allocator for `thrusters` (directions are normalized).
    pub fn new(thrusters: &[ThrusterGeometry]) -> Result<Self, AllocationError> {
        if thrusters.len() != N_THRUSTERS {
            return Err(AllocationError::Count(thrusters.len()));
        }
        let mut b = SMatrix::<f64, 6, N_THRUSTERS>::zeros();
        for (i, t) in thrusters.iter().enumerate() {
            let n = t.direction.norm();
            if !(n.is_finite() && n > 1e-9) {
                return Err(AllocationError::Direction(i));
            }
            let d = t.direction / n;
            let m = t.position_m.cross(&d);
            b.fixed_view_mut::<3, 1>(0, i).copy_from(&d);
            b.fixed_view_mut::<3, 1>(3, i).copy_from(&m);
        }
        let bbt: Matrix6 = b * b.transpose();
        let inv = bbt.cholesky().ok_or(AllocationError::Rank)?.inverse();
        Ok(Self {
            b,
            b_pinv: b.transpose() * inv,
        })
    }

    /// The configuration matrix `B`.
    pub fn matrix(&self) -> &SMatrix<f64, 6, N_THRUSTERS> {
        &self.b
    }

    /// Forces for `tau` with each `f_i` in `[-reverse_max_i, forward_max_i]`.
    pub fn allocate(
        &self,
        tau: &Vector6,
        forward_max: &Forces,
        reverse_max: &Forces,
    ) -> Allocation {
        let mut f = self.b_pinv * tau;
        let within = |f: &Forces| {
            (0..N_THRUSTERS).all(|i| f[i] <= forward_max[i] && f[i] >= -reverse_max[i])
        };
        if within(&f) {
            return Allocation {
                forces: f,
                tau: *tau,
                saturated: false,
            };
        }
        let mut fixed = [false; N_THRUSTERS];
        for _ in 0..N_THRUSTERS {
            // Fix every thruster beyond its limits at the limit.
            for i in 0..N_THRUSTERS {
                if !fixed[i] && (f[i] > forward_max[i] || f[i] < -reverse_max[i]) {
                    f[i] = f[i].clamp(-reverse_max[i], forward_max[i]);
                    fixed[i] = true;
                }
            }
            // Redistribute what is left over the free thrusters (damped so that a free set
            // that no longer spans 6 DOF still gives the closest forces).
            let mut bw = self.b;
            let mut tau_fixed = Vector6::zeros();
            for i in 0..N_THRUSTERS {
                if fixed[i] {
                    tau_fixed += self.b.column(i) * f[i];
                    bw.column_mut(i).fill(0.0);
                }
            }
            let r = tau - tau_fixed;
            let g: Matrix6 = bw * bw.transpose() + Matrix6::identity() * 1e-9;
            let Some(ch) = g.cholesky() else { break };
            let ff = bw.transpose() * ch.solve(&r);
            for i in 0..N_THRUSTERS {
                if !fixed[i] {
                    f[i] = ff[i];
                }
            }
            if within(&f) {
                break;
            }
        }
        for i in 0..N_THRUSTERS {
            f[i] = f[i].clamp(-reverse_max[i], forward_max[i]);
        }
        let achieved = self.b * f;
        Allocation {
            forces: f,
            tau: achieved,
            saturated: (achieved - tau).norm() > 1e-6 * (1.0 + tau.norm()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The BlueROV2 Heavy layout (docs/vehicle-model.md).
    fn heavy() -> Vec<ThrusterGeometry> {
        crate::sim::presets::bluerov2_heavy_thrusters()
    }

    #[test]
    fn exact_within_limits_and_saturates_beyond() {
        let a = Allocator::new(&heavy()).unwrap();
        let lim = Forces::repeat(50.0);
        let tau = Vector6::new(30.0, -10.0, 5.0, 0.5, -0.3, 1.0);
        let r = a.allocate(&tau, &lim, &lim);
        assert!(!r.saturated);
        assert!((a.matrix() * r.forces - tau).norm() < 1e-12);
        // Beyond what the thrusters can do: within limits, saturated, surge as large as it gets.
        let big = Vector6::new(400.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let r = a.allocate(&big, &lim, &Forces::repeat(40.0));
        assert!(r.saturated);
        assert!(r
            .forces
            .iter()
            .all(|f| *f <= 50.0 + 1e-12 && *f >= -40.0 - 1e-12));
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (r.tau[0] - 2.0 * h * (50.0 + 40.0)).abs() < 1e-6,
            "{}",
            r.tau
        );
        // Asking a little too much of one thruster: redistributed exactly.
        let tau = Vector6::new(60.0, 0.0, 0.0, 0.0, 0.0, 4.0);
        let r = a.allocate(&tau, &Forces::repeat(28.0), &Forces::repeat(28.0));
        assert!(r.forces.iter().all(|f| f.abs() <= 28.0 + 1e-9));
    }

    #[test]
    fn a_layout_that_cannot_roll_is_rejected() {
        let mut t = heavy();
        for x in t.iter_mut() {
            x.position_m.z = 0.0;
            x.position_m.y = 0.0;
        }
        assert_eq!(Allocator::new(&t).unwrap_err(), AllocationError::Rank);
    }
}
