//! The thrust estimator of a BlueROV2 Heavy on ArduSub's VECTORED_6DOF frame, its motor
//! directions as the two public Heavy logs have them, servo output k driving motor k; and the
//! pulses of a forward demand (each horizontal motor's output times its direction, 1620 us).

use auv_core::estimate::motors::{MotorParams, MotorThrust, FRAME_VECTORED_6DOF};
use auv_core::sim::presets;
use auv_core::vehicle::VehicleModel;

/// The estimator.
pub fn heavy_thrust() -> MotorThrust {
    let model = VehicleModel::new(presets::params("bluerov2-heavy").unwrap()).unwrap();
    let params = MotorParams {
        frame: FRAME_VECTORED_6DOF,
        direction: [-1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0, -1.0],
        servo_function: std::array::from_fn(|k| 33 + k as u16),
        servo_reversed: [false; 8],
    };
    MotorThrust::new(model, &presets::bluerov2_heavy_thrusters(), params).unwrap()
}

/// Servo outputs 1-8 for a forward demand.
pub const FORWARD_PULSES: [u16; 8] = [1620, 1620, 1620, 1620, 1500, 1500, 1500, 1500];
