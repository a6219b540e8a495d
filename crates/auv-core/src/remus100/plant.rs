//! The REMUS 100 as a plant for the integrators: the model, its actuator commands and the
//! current it flies in, as one [`Dynamics`] of 15 states.

use super::*;

/// The REMUS 100's full state `[eta; nu; rudder, stern, rpm]` under constant commands: what
/// `open-loop` integrates.
#[derive(Clone, Copy, Debug)]
pub struct Remus100Plant<'a> {
    model: &'a Remus100,
    command: Actuators,
    /// The current's north and east components (m/s).
    current_north_east_mps: (f64, f64),
}

impl<'a> Remus100Plant<'a> {
    /// The vehicle `model` under constant `command` in `current`.
    pub fn new(model: &'a Remus100, command: Actuators, current: HorizontalCurrent) -> Self {
        Self::in_current_north_east(model, command, current.north_east_mps())
    }

    /// The vehicle `model` under constant `command` in the current of north and east
    /// components `current_ne_mps` (m/s): [`Self::new`] without its speed and direction.
    pub fn in_current_north_east(
        model: &'a Remus100,
        command: Actuators,
        current_ne_mps: (f64, f64),
    ) -> Self {
        Self {
            model,
            command,
            current_north_east_mps: current_ne_mps,
        }
    }
}

/// The 15-element state of a torpedo AUV.
pub type Vector15 = SVector<f64, 15>;

impl Dynamics<15> for Remus100Plant<'_> {
    type Error = EulerSingularity;

    fn derivative(&self, _t_s: f64, x: &Vector15) -> Result<Vector15, EulerSingularity> {
        self.model
            .state_derivative(x, &self.command, self.current_north_east_mps)
    }
}
