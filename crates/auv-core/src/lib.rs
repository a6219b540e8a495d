//! Pure computation for `auv-energy`: the 6-DOF vehicle model of Fossen (2011/2021) in ocean
//! currents, a fixed-step integrator, and the energy planner of the paper *A Real-Time Approach
//! to Achieve Maximal Autonomy of AUVs in the Presence of Perturbing Flow Field*.
//!
//! Everything here is in SI units (f64), the unit in the name (`speed_mps`, `energy_j`). Nothing
//! in this crate reads files or prints: that is `auv-io` and the binary.

#![warn(missing_docs)]

pub use nalgebra;

pub mod control;
pub mod current;
#[cfg(feature = "elementary")]
mod elementary;
pub mod energy;
pub mod estimate;
pub mod frames;
pub mod geodesy;
pub mod govern;
pub mod integrate;
mod math;
pub mod mission_legs;
mod numeric;
pub mod plan;
pub mod remus100;
pub mod sim;
pub mod telemetry;
pub mod vehicle;

/// Fixed-size vectors and matrices used throughout.
pub type Vector3 = nalgebra::Vector3<f64>;
/// Generalized 6-DOF vector: `[x, y, z, phi, theta, psi]`, `[u, v, w, p, q, r]` or `[X, Y, Z, K, M, N]`.
pub type Vector6 = nalgebra::SVector<f64, 6>;
/// The 12-element state `[eta; nu]`.
pub type Vector12 = nalgebra::SVector<f64, 12>;
/// 3 x 3 matrix.
pub type Matrix3 = nalgebra::Matrix3<f64>;
/// 6 x 6 matrix.
pub type Matrix6 = nalgebra::SMatrix<f64, 6, 6>;
