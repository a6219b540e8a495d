//! `kind = "thrusters"`: a fully actuated vehicle (the BlueROV2 Heavy's eight T200): the
//! backstepping tracker of the paper's eq. 5-8 ([`crate::control::tracking`]), the
//! least-norm allocation with saturation redistribution ([`crate::control::allocation`]),
//! and the thrusters' measured current against thrust and voltage
//! ([`crate::control::thruster`]).

use super::{Allocation, Commands, Controller, Memo, VehicleKind, MAX_ACTUATORS};
use crate::control::allocation::{Allocator, Forces, N_THRUSTERS};
use crate::control::thruster::ThrusterModel;
use crate::control::tracking::{Gains, Tracker};
use crate::control::ControlInput;
use crate::frames::EulerSingularity;
use crate::{Vector3, Vector6};

/// Thrusters at fixed places, each along a fixed direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Thrusters {
    /// The layout.
    pub allocator: Allocator,
    /// Current against thrust and voltage.
    pub thruster: ThrusterModel,
}

impl VehicleKind for Thrusters {
    fn name(&self) -> &'static str {
        "thrusters"
    }

    fn controller(&self, gains: &Gains) -> Box<dyn Controller> {
        Box::new(Tracker::new(*gains))
    }

    fn allocate(&self, tau: &Vector6, _nu: &Vector6, battery_v: f64) -> Allocation {
        let (fwd, rev) = self.thruster.max_thrust_n(battery_v);
        let a = self
            .allocator
            .allocate(tau, &Forces::repeat(fwd), &Forces::repeat(rev));
        let mut commands = Commands::zeros();
        commands
            .fixed_rows_mut::<N_THRUSTERS>(0)
            .copy_from(&a.forces);
        Allocation {
            commands,
            tau: a.tau,
            saturated: a.saturated,
        }
    }

    fn current_a(&self, a: &Allocation, v: f64, memo: &Memo) -> f64 {
        const { assert!(N_THRUSTERS <= MAX_ACTUATORS) };
        let thrusts: [f64; N_THRUSTERS] = std::array::from_fn(|i| a.commands[i]);
        self.thruster.total_current_kept(&thrusts, v, memo)
    }
}

impl Controller for Tracker {
    fn update(&mut self, input: &ControlInput<'_>) -> Result<Vector6, EulerSingularity> {
        self.update_with(input).map(|c| c.tau)
    }

    fn set_current_estimate(&mut self, ned_mps: Vector3) {
        self.current_estimate_ned_mps = ned_mps;
    }
}
