//! The vehicle-kind seam: what differs between kinds of vehicle in the closed loop. A kind
//! ([`VehicleKind`]) says which controller flies it (a [`Controller`]: reference to generalized
//! force, the paper's eq. 5-8 for a fully actuated vehicle), how its actuators turn a
//! generalized force into commands within their limits at the battery's voltage
//! ([`VehicleKind::allocate`]: the force they deliver, whether they saturate), and the
//! electrical current those commands draw ([`VehicleKind::current_a`]). The rigid body and its
//! hydrodynamics ([`crate::vehicle::VehicleModel`]) and the battery are common to all kinds.
//!
//! Kinds: [`thrusters::Thrusters`] (a fully actuated ROV, the BlueROV2 Heavy's eight T200)
//! and [`torpedo::Torpedo`] (one propeller, a rudder and stern planes: the REMUS 100). A kind
//! whose actuator forces depend on the flow and on the actuators' own lags (a fin's lift, a
//! propeller's advance speed) integrates its own body over a tick ([`VehicleKind::body`],
//! an [`ActuatedBody`]); the others share the common plant under a force held over the tick.
//! A new kind is one file here implementing [`VehicleKind`] and one entry in the vehicle
//! files' registry (`auv_io::vehicle_file::KINDS`, the `kind` key of a vehicle file).

pub mod thrusters;
pub mod torpedo;

use super::stability::StabilityError;
use super::PlantError;
pub use crate::control::actuators::{Commands, Memo, MAX_ACTUATORS};
use crate::control::tracking::Gains;
use crate::control::ControlInput;
use crate::current::CurrentError;
use crate::frames::EulerSingularity;
use crate::integrate::StepError;
use crate::vehicle::VehicleModel;
use crate::{Vector12, Vector3, Vector6};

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
    /// One control tick toward the input's reference: the demanded `tau`.
    fn update(&mut self, input: &ControlInput<'_>) -> Result<Vector6, EulerSingularity>;

    /// The outer loop's estimate of the current (NED, m/s), for feed-forward.
    fn set_current_estimate(&mut self, _ned_mps: Vector3) {}
}

/// A kind of vehicle the closed loop can fly.
pub trait VehicleKind: Send + Sync + std::fmt::Debug {
    /// The name in vehicle files (`kind`).
    fn name(&self) -> &'static str;

    /// The controller for this kind with the scenario's gains.
    fn controller(&self, gains: &Gains) -> Box<dyn Controller>;

    /// The commands for the demanded `tau` within the actuators' limits at supply voltage
    /// `battery_v` and body velocity over ground `nu` (a fin's force grows with the speed),
    /// and the force they give.
    fn allocate(&self, tau: &Vector6, nu: &Vector6, battery_v: f64) -> Allocation;

    /// The electrical current (A) the commands of `a` draw at supply voltage `v` (`memo` may
    /// keep values between the calls of one battery solve).
    fn current_a(&self, a: &Allocation, v: f64, memo: &Memo) -> f64;

    /// The kind's own body, when its actuators' forces depend on the flow and on their own
    /// states (the closed loop then integrates it in place of the common plant).
    fn body(&self) -> Option<&dyn ActuatedBody> {
        None
    }

    /// The slowest water speed the vehicle can be flown at (m/s): zero for a vehicle that can
    /// hold station; below it a torpedo's fins lose their authority.
    fn min_water_speed_mps(&self) -> f64 {
        0.0
    }

    /// Whether the vehicle can hold any heading while it moves along the path (a fully
    /// actuated vehicle can; a torpedo flies along its path, crabbing only as the current
    /// needs).
    fn holds_any_heading(&self) -> bool {
        true
    }

    /// Distance from a corner blend after which the vehicle counts as settled on a straight
    /// leg (m): the summary's cross-track error on straights counts from there.
    fn settling_m(&self) -> f64 {
        2.0
    }

    /// The actuators' states in steady, straight flight at water speed `speed_mps`, for a
    /// vehicle launched underway (a torpedo cannot steer from rest); `None`: it starts at
    /// rest.
    fn launch_actuators(&self, _speed_mps: f64) -> Option<Commands> {
        None
    }

    /// The radius of the tightest steady turn at water speed `speed_mps` (m), for a vehicle
    /// that cannot turn on the spot (`None`: it can). The closed loop widens the path's corner
    /// blends until they are no tighter than 1.5 times it.
    fn turn_radius_m(&self, _speed_mps: f64) -> Option<f64> {
        None
    }

    /// Checks the integration step `dt_s` and the control period `period_s` against the
    /// vehicle's fastest dynamics (default: [`super::stability::check`] on `model`).
    fn check_steps(
        &self,
        model: &VehicleModel,
        gains: &Gains,
        dt_s: f64,
        period_s: f64,
    ) -> Result<(), StabilityError> {
        super::stability::check(model, gains, dt_s, period_s)
    }
}

/// What a body gives for one tick: the mechanical energy its actuators delivered (J) and their
/// force and moment at the tick's end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyTick {
    /// Mechanical energy at the actuators over the tick (J; a propeller's shaft energy).
    pub mechanical_j: f64,
    /// The actuators' force and moment at the end of the tick `[X, Y, Z, K, M, N]`.
    pub tau: Vector6,
}

/// The current (NED, m/s) at a position (NED, m) and a time (s), as the body samples it.
pub type Water<'a> = dyn Fn(&Vector3, f64) -> Result<Vector3, CurrentError> + 'a;

/// A kind's own body: rigid body, hydrodynamics and actuators with their states, integrated
/// together (RK4) with the commands held over a tick.
pub trait ActuatedBody: Send + Sync + std::fmt::Debug {
    /// Integrates `x = [eta; nu]` (nu over ground) and the actuators' states `actuators` over
    /// `steps` RK4 steps of `dt_s` from `t_s`, the commands `commands` held, in `water`.
    #[allow(clippy::too_many_arguments)]
    fn integrate(
        &self,
        x: &mut Vector12,
        actuators: &mut Commands,
        commands: &Commands,
        water: &Water<'_>,
        t_s: f64,
        dt_s: f64,
        steps: usize,
    ) -> Result<BodyTick, StepError<PlantError>>;

    /// The battery current (A) the drive draws at supply voltage `v` to give the shaft power
    /// `shaft_w` (W).
    fn drive_current_a(&self, shaft_w: f64, v: f64) -> f64;
}
