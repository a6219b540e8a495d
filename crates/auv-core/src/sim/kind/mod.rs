//! The vehicle-kind seam: what differs between kinds of vehicle in the closed loop. A kind
//! ([`VehicleKind`]) says which controller flies it (a [`Controller`]: reference to generalized
//! force, the paper's eq. 5-8 for a fully actuated vehicle), how its actuators turn a
//! generalized force into commands within their limits at the battery's voltage
//! ([`VehicleKind::allocate`]: the force they deliver, whether they saturate), and the
//! electrical current those commands draw ([`VehicleKind::current_a`]). The rigid body and its
//! hydrodynamics ([`crate::vehicle::VehicleModel`]) and the battery are common to all kinds.
//!
//! Kinds: [`thrusters::Thrusters`] (a fully actuated ROV, the BlueROV2 Heavy's eight T200).
//! A new kind is one file here implementing [`VehicleKind`] and one entry in the vehicle
//! files' registry (`auv_io::vehicle_file::KINDS`, the `kind` key of a vehicle file).

pub mod thrusters;

pub use crate::control::actuators::{Commands, Memo, MAX_ACTUATORS};
use crate::control::reference::Reference;
use crate::frames::{EulerSingularity, EulerTrig};
use crate::vehicle::VehicleModel;
use crate::{Vector3, Vector6};

/// What the actuators deliver for a demanded generalized force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation {
    /// The commands, within the actuators' limits.
    pub commands: Commands,
    /// The force and moment they give `[X, Y, Z, K, M, N]`.
    pub tau: Vector6,
    /// Whether some actuator is at its limit and `tau` differs from the demand.
    pub saturated: bool,
}

/// A controller: the generalized force that makes the vehicle follow the reference.
pub trait Controller: Send + std::fmt::Debug {
    /// One control tick at pose `eta` (its attitude's sines and cosines `e`) and velocity
    /// `nu` over ground, toward the reference `r`, over `dt_s`; `integrate` is false while the
    /// actuators saturate (anti-windup). Returns the demanded `tau`.
    #[allow(clippy::too_many_arguments)]
    fn update(
        &mut self,
        model: &VehicleModel,
        e: &EulerTrig,
        eta: &Vector6,
        nu: &Vector6,
        r: &Reference,
        dt_s: f64,
        integrate: bool,
    ) -> Result<Vector6, EulerSingularity>;

    /// The outer loop's estimate of the current (NED, m/s), for feed-forward.
    fn set_current_estimate(&mut self, _ned_mps: Vector3) {}
}

/// A kind of vehicle the closed loop can fly.
pub trait VehicleKind: Send + Sync + std::fmt::Debug {
    /// The name in vehicle files (`kind`).
    fn name(&self) -> &'static str;

    /// The controller for this kind with the scenario's gains.
    fn controller(&self, gains: &crate::control::tracking::Gains) -> Box<dyn Controller>;

    /// The commands for the demanded `tau` within the actuators' limits at supply voltage
    /// `battery_v`, and the force they give.
    fn allocate(&self, tau: &Vector6, battery_v: f64) -> Allocation;

    /// The electrical current (A) the commands of `a` draw at supply voltage `v` (`memo` may
    /// keep values between the calls of one battery solve).
    fn current_a(&self, a: &Allocation, v: f64, memo: &Memo) -> f64;
}
