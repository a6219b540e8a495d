//! Pure computation for `auv-energy`: the 6-DOF vehicle model of Fossen (2011/2021) in ocean
//! currents, a fixed-step integrator, and the energy planner of the paper *A Real-Time Approach
//! to Achieve Maximal Autonomy of AUVs in the Presence of Perturbing Flow Field*.
//!
//! Everything here is in SI units (f64), the unit in the name (`speed_mps`, `energy_j`). Nothing
//! in this crate reads files or prints: that is `auv-io` (the formats), `auv-app` (the
//! commands) and the front ends.
//!
//! A mission built in code and planned: 10 km against a 0.2 m/s head current, the paper's
//! cubic power curve, the optimal planner (its schedule has passed its audit).
//!
//! ```
//! use auv_core::current::CurrentKind;
//! use auv_core::plan::along::PathCurrent;
//! use auv_core::plan::optimal::{plan, Settings};
//! use auv_core::plan::path::Path;
//! use auv_core::plan::power::Cubic;
//! use auv_core::plan::{Mission, Mode, Objective};
//! use auv_core::Vector3;
//! use std::sync::Arc;
//!
//! let mission = Mission {
//!     path: Path::straight(10_000.0)?,
//!     current: PathCurrent::new(CurrentKind::Uniform(Vector3::new(-0.2, 0.0, 0.0))),
//!     power: Arc::new(Cubic { hotel_w: 20.0, coefficient: 24.0, max_speed_mps: 2.0 }),
//!     leakage_w: 0.0,
//!     initial_energy_j: 1.0e6,
//!     final_energy_j: 0.0,
//!     transient_j: 0.0,
//! };
//! let r = plan(&mission, Mode::Optimal, Objective::MaxRange, &Settings::default())?;
//! assert!(r.outcome.reached_end);
//! // Against the current it pays to go faster than in still water, (20 / 48)^(1/3) m/s.
//! let u = r.outcome.segments[0].water_speed_mps;
//! assert!(u > (20.0f64 / 48.0).cbrt());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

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
