//! The closed loop's configuration: steps and rates, the controller's gains, the limits that
//! stop a run, the sensors; and the energy a run starts with and keeps.

use super::sensors::SensorNoise;
use crate::control::tracking::Gains;
use crate::Vector3;

/// Loads and limits of a run's energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergySetup {
    /// Stored energy at launch `E_0` (J).
    pub initial_energy_j: f64,
    /// Reserve `E_e` (J): the run stops when the battery reaches it.
    pub final_energy_j: f64,
    /// Hotel load `p_ns` (W).
    pub hotel_w: f64,
    /// Leakage `alpha_b` (W).
    pub leakage_w: f64,
}

/// Settings of the loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopConfig {
    /// Dynamics step (s).
    pub dt_s: f64,
    /// Dynamics steps per controller tick (50 Hz at dt = 0.01 s: 2).
    pub steps_per_tick: usize,
    /// Controller gains.
    pub gains: Gains,
    /// Bandwidth of the timing law (rad/s).
    pub timing_bandwidth_rad_s: f64,
    /// Corner blend distance along each leg of the path (m).
    pub corner_blend_m: f64,
    /// Longest the thrusters may stay saturated before the run stops (s).
    pub saturation_limit_s: f64,
    /// Largest position error before the run stops as lost (m).
    pub max_position_error_m: f64,
    /// Longest run (s).
    pub max_duration_s: f64,
    /// Ticks between output samples.
    pub ticks_per_sample: usize,
    /// Where the vehicle starts relative to the path's start (NED, m).
    pub initial_offset_m: Vector3,
    /// Sensor noise of the outer loop's observations.
    pub sensors: SensorNoise,
    /// Give the controller the outer loop's current estimate as feed-forward.
    pub feed_forward_estimate: bool,
    /// Hold this heading (rad) instead of following the path's tangent.
    pub fixed_heading_rad: Option<f64>,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            steps_per_tick: 2,
            gains: Gains::default(),
            timing_bandwidth_rad_s: 0.2,
            corner_blend_m: 5.0,
            saturation_limit_s: 30.0,
            max_position_error_m: 10.0,
            max_duration_s: 7.0 * 86400.0,
            ticks_per_sample: 50,
            initial_offset_m: Vector3::zeros(),
            sensors: SensorNoise::default(),
            feed_forward_estimate: true,
            fixed_heading_rad: None,
        }
    }
}
