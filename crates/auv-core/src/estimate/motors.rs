//! The paper's thrust estimator on an ArduSub vehicle's own telemetry: the force of each
//! thruster from the pulse width its autopilot sends it (SERVO_OUTPUT_RAW), through the T200's
//! published curve at the battery voltage ([`PwmCurve`]), summed over the thrusters' geometry
//! into the generalized force `tau`, whose steady balance with the damping gives the velocity
//! through the water ([`super::thrust_relative_velocity`]: `tau - g = (D_l + D_q |nu_r|) nu_r`,
//! the paper's eq. 21 with the errors at zero).
//!
//! Which output drives which thruster, and which way, is the autopilot's configuration, read
//! from its parameters ([`MotorParams`]): the frame (`FRAME_CONFIG`; ArduSub's
//! `VECTORED_6DOF`, the BlueROV2 Heavy's, is the one known here), each motor's
//! `MOT_n_DIRECTION`, and each servo output's `SERVOk_FUNCTION` (33 + n - 1 is motor n) and
//! `SERVOk_REVERSED`. ArduSub's mixer gives motor `n` the output `o_n` (in -1..1, the frame's
//! factors times the pilot's or the autopilot's demands) and sends the pulse
//! `1500 + MOT_n_DIRECTION 400 o_n`; a vehicle assembled as its frame expects pushes along the
//! motor's factor direction (forward, lateral, climb) for `o_n > 0`, on the propeller's
//! forward branch. So the force along that direction is the T200's at the pulse
//! `1500 + 400 o_n`. The motors are matched to the vehicle file's thrusters by their factors:
//! the thruster whose direction (either way) is the factor direction and whose moment about
//! the origin has the signs of the roll, pitch and yaw factors.

use super::thrust_relative_velocity;
use crate::control::allocation::ThrusterGeometry;
use crate::control::thruster::PwmCurve;
use crate::vehicle::VehicleModel;
use crate::{Vector3, Vector6};

/// ArduSub's `VECTORED_6DOF` frame (`FRAME_CONFIG` = 2, the BlueROV2 Heavy): each motor's
/// factors (roll, pitch, yaw, climb, forward, lateral), as ArduSub's frame table gives them.
pub const VECTORED_6DOF: [[f64; 6]; 8] = [
    [0.0, 0.0, 1.0, 0.0, -1.0, 1.0],
    [0.0, 0.0, -1.0, 0.0, -1.0, -1.0],
    [0.0, 0.0, -1.0, 0.0, 1.0, 1.0],
    [0.0, 0.0, 1.0, 0.0, 1.0, -1.0],
    [1.0, -1.0, 0.0, -1.0, 0.0, 0.0],
    [-1.0, -1.0, 0.0, -1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, -1.0, 0.0, 0.0],
    [-1.0, 1.0, 0.0, -1.0, 0.0, 0.0],
];

/// `FRAME_CONFIG` of [`VECTORED_6DOF`].
pub const FRAME_VECTORED_6DOF: u8 = 2;

/// The autopilot's motor configuration, from its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorParams {
    /// `FRAME_CONFIG`.
    pub frame: u8,
    /// `MOT_1_DIRECTION` .. `MOT_8_DIRECTION` (1 or -1).
    pub direction: [f64; 8],
    /// `SERVO1_FUNCTION` .. `SERVO8_FUNCTION` (33 + n - 1 drives motor n).
    pub servo_function: [u16; 8],
    /// `SERVO1_REVERSED` .. `SERVO8_REVERSED`.
    pub servo_reversed: [bool; 8],
}

/// Why the thrust cannot be read from the motor outputs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MotorError {
    /// A frame other than `VECTORED_6DOF`.
    #[error("FRAME_CONFIG {0}: only ArduSub's VECTORED_6DOF (2, the BlueROV2 Heavy) is known")]
    Frame(u8),
    /// The vehicle file's thrusters do not have the frame's layout.
    #[error("motor {0}: no thruster of the vehicle file has its factors' direction and moments")]
    NoThruster(usize),
    /// A motor on no servo output 1-8.
    #[error("motor {0} is on no servo output 1-8 (SERVOk_FUNCTION)")]
    NoOutput(usize),
}

/// The thrust estimator of one vehicle: its motors' geometry, its model, the T200's curve.
#[derive(Clone, Debug)]
pub struct MotorThrust {
    /// Per motor: the servo output (0-based) that drives it, the unit force for a positive
    /// output, its moment about the origin.
    motors: [(usize, Vector3, Vector3); 8],
    params: MotorParams,
    model: VehicleModel,
    curve: PwmCurve,
}

impl MotorThrust {
    /// The estimator of a vehicle of `model` and `thrusters` under the autopilot's `params`.
    pub fn new(
        model: VehicleModel,
        thrusters: &[ThrusterGeometry],
        params: MotorParams,
    ) -> Result<Self, MotorError> {
        if params.frame != FRAME_VECTORED_6DOF {
            return Err(MotorError::Frame(params.frame));
        }
        let mut used = vec![false; thrusters.len()];
        let mut motors = [(0, Vector3::zeros(), Vector3::zeros()); 8];
        for (n, f) in VECTORED_6DOF.iter().enumerate() {
            let d = Vector3::new(f[4], f[5], -f[3]).normalize();
            let found = thrusters.iter().enumerate().find_map(|(j, t)| {
                let dot = d.dot(&t.direction.normalize());
                if used[j] || dot.abs() < 0.9 {
                    return None;
                }
                let force = t.direction.normalize() * dot.signum();
                let moment = t.position_m.cross(&force);
                let agrees = (0..3).all(|k| {
                    let want = f[k];
                    want == 0.0 || moment[k] * want > 1e-6
                });
                agrees.then_some((j, force, moment))
            });
            let (j, force, moment) = found.ok_or(MotorError::NoThruster(n + 1))?;
            used[j] = true;
            let output = params
                .servo_function
                .iter()
                .position(|f| *f as usize == 33 + n)
                .ok_or(MotorError::NoOutput(n + 1))?;
            motors[n] = (output, force, moment);
        }
        Ok(Self {
            motors,
            params,
            model,
            curve: PwmCurve::t200(),
        })
    }

    /// The generalized force (N, N m) of the servo outputs `pwm_us` (outputs 1-8) at the
    /// battery voltage `voltage_v`.
    pub fn tau(&self, pwm_us: &[u16; 8], voltage_v: f64) -> Vector6 {
        let mut tau = Vector6::zeros();
        for (n, (k, force, moment)) in self.motors.iter().enumerate() {
            let mut pwm = pwm_us[*k] as f64;
            if self.params.servo_reversed[*k] {
                pwm = 3000.0 - pwm;
            }
            // The mixer's output, and the pulse it would be with the direction undone.
            let o = self.params.direction[n] * (pwm - 1500.0);
            let f = self.curve.thrust_n(1500.0 + o, voltage_v);
            for i in 0..3 {
                tau[i] += f * force[i];
                tau[3 + i] += f * moment[i];
            }
        }
        tau
    }

    /// The velocity through the water (m/s, body frame) that the outputs' thrust balances in
    /// steady, level flight; `None` when a pulse is out of the ESC's range (0: no output).
    pub fn water_velocity(&self, pwm_us: &[u16; 8], voltage_v: f64) -> Option<Vector3> {
        let in_range = self
            .motors
            .iter()
            .all(|(k, ..)| (1000..=2000).contains(&pwm_us[*k]));
        (in_range && voltage_v.is_finite() && voltage_v > 0.0).then(|| {
            thrust_relative_velocity(&self.model, &self.tau(pwm_us, voltage_v), &Vector6::zeros())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    fn heavy(direction: [f64; 8]) -> MotorThrust {
        let model = VehicleModel::new(presets::params("bluerov2-heavy").unwrap()).unwrap();
        MotorThrust::new(
            model,
            &presets::bluerov2_heavy_thrusters(),
            MotorParams {
                frame: FRAME_VECTORED_6DOF,
                direction,
                servo_function: std::array::from_fn(|k| 33 + k as u16),
                servo_reversed: [false; 8],
            },
        )
        .unwrap()
    }

    /// The mixer's outputs for a forward demand `c` (its forward factors times `c`), as pulses
    /// with the directions applied.
    fn forward_pulses(c: f64, direction: [f64; 8]) -> [u16; 8] {
        std::array::from_fn(|n| {
            (1500.0 + direction[n] * 400.0 * VECTORED_6DOF[n][4] * c).round() as u16
        })
    }

    /// Every motor of the BlueROV2 Heavy's frame finds its thruster; a forward demand pushes
    /// forward (whatever the motors' directions, which the pulses carry), with no sway, heave,
    /// roll or yaw, and the speed it balances grows with it.
    #[test]
    fn a_forward_demand_is_a_forward_force() {
        let dirs = [-1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0, -1.0];
        for direction in [[1.0; 8], dirs] {
            let m = heavy(direction);
            let tau = m.tau(&forward_pulses(0.3, direction), 16.0);
            assert!(tau[0] > 10.0, "{tau:?}");
            // Left and right alike: no sway, heave or yaw; the horizontal thrusters sit
            // 0.085 m below the origin, so surge pitches the vehicle by z X.
            for i in [1, 2, 3, 5] {
                assert!(tau[i].abs() < 1e-9, "{tau:?}");
            }
            assert!((tau[4] - 0.085 * tau[0]).abs() < 1e-9, "{tau:?}");
            let slow = m
                .water_velocity(&forward_pulses(0.2, direction), 16.0)
                .unwrap();
            let fast = m
                .water_velocity(&forward_pulses(0.4, direction), 16.0)
                .unwrap();
            assert!(fast.x > slow.x && slow.x > 0.1, "{slow:?} {fast:?}");
        }
        // Stopped: no force; no output: no estimate.
        let m = heavy(dirs);
        assert_eq!(m.tau(&[1500; 8], 16.0), Vector6::zeros());
        assert_eq!(m.water_velocity(&[0; 8], 16.0), None);
    }

    /// A climb demand (climb factors) pushes up (-z), a yaw demand turns right (+N).
    #[test]
    fn climb_and_yaw_demands_push_the_right_way() {
        let dirs = [-1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0, -1.0];
        let m = heavy(dirs);
        let pulses = |axis: usize| -> [u16; 8] {
            std::array::from_fn(|n| {
                (1500.0 + dirs[n] * 400.0 * VECTORED_6DOF[n][axis] * 0.3).round() as u16
            })
        };
        let climb = m.tau(&pulses(3), 16.0);
        assert!(climb[2] < -10.0 && climb[0].abs() < 1e-9, "{climb:?}");
        let yaw = m.tau(&pulses(2), 16.0);
        assert!(yaw[5] > 1.0, "{yaw:?}");
    }

    #[test]
    fn other_frames_and_layouts_are_refused() {
        let model = VehicleModel::new(presets::params("bluerov2-heavy").unwrap()).unwrap();
        let p = MotorParams {
            frame: 1,
            direction: [1.0; 8],
            servo_function: std::array::from_fn(|k| 33 + k as u16),
            servo_reversed: [false; 8],
        };
        let t = presets::bluerov2_heavy_thrusters();
        assert_eq!(
            MotorThrust::new(model.clone(), &t, p).unwrap_err(),
            MotorError::Frame(1)
        );
        let p = MotorParams {
            frame: FRAME_VECTORED_6DOF,
            ..p
        };
        assert_eq!(
            MotorThrust::new(model.clone(), &t[..6], p).unwrap_err(),
            MotorError::NoThruster(7)
        );
        let p = MotorParams {
            servo_function: [0; 8],
            ..p
        };
        assert_eq!(
            MotorThrust::new(model, &t, p).unwrap_err(),
            MotorError::NoOutput(1)
        );
    }
}
