//! Speed schedules: the water speed the reference generator is asked to sail at, by time and
//! arc length; an outer loop (the paper's Fig. 4) implements it too and watches the sensors.

use super::sensors::Observation;
use crate::plan::along::split;
use crate::Vector3;

/// The water speed to sail at, by mission time and reference arc length; an outer loop (the
/// paper's energy optimizer, Fig. 4) may watch the sensors and change it.
pub trait SpeedSchedule {
    /// Water speed (m/s) at mission time `t_s` with the reference at `s_m`.
    fn water_speed_mps(&self, t_s: f64, s_m: f64) -> f64;
    /// The ground speed along the path the reference should move at (m/s, `None`: no
    /// headway): the scheduled water speed through `forecast_ned_mps`, the current the loop
    /// was given as known. An outer loop uses its own estimate instead.
    fn ground_speed_mps(
        &self,
        t_s: f64,
        s_m: f64,
        tangent: &Vector3,
        forecast_ned_mps: &Vector3,
    ) -> Option<f64> {
        let u = self.water_speed_mps(t_s, s_m);
        if u == 0.0 || self.holds(t_s, s_m) {
            return Some(0.0);
        }
        split(forecast_ned_mps, tangent)
            .ground_speed(u)
            .filter(|g| *g > 0.0)
    }
    /// Whether the schedule holds station here: the vehicle waits on the path, its water
    /// speed matching the current (a plan may wait out an adverse spell, see
    /// [`crate::plan::optimal`]); the reference stops until the schedule moves on.
    fn holds(&self, _t_s: f64, _s_m: f64) -> bool {
        false
    }
    /// Sees the sensors at every control tick.
    fn observe(&mut self, _obs: &Observation) {}
    /// Whether it looks at the sensors at all (an outer loop does; a fixed schedule does
    /// not, and then the loop does not simulate them: nothing else reads them).
    fn observes(&self) -> bool {
        true
    }
    /// The current estimate (NED, m/s) and its one-sigma uncertainty, if it keeps one.
    fn estimate(&self) -> Option<(Vector3, f64)> {
        None
    }
    /// How many times it has re-planned.
    fn replans(&self) -> usize {
        0
    }
}

/// One water speed throughout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantSpeed(pub f64);

impl SpeedSchedule for ConstantSpeed {
    fn water_speed_mps(&self, _: f64, _: f64) -> f64 {
        self.0
    }
    fn observes(&self) -> bool {
        false
    }
}

/// The water speeds of a plan's segments, by mission time (the first before it starts, the
/// last after it ends).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSchedule {
    /// Start time (s), water speed (m/s), and whether the segment holds station.
    starts: Vec<(f64, f64, bool)>,
}

/// A planned segment whose ground speed is below this holds station (m/s).
pub const HOLD_GROUND_SPEED_MPS: f64 = 1e-6;

impl PlanSchedule {
    /// From `plan` segments; `fallback_mps` if there are none.
    pub fn new(segments: &[crate::plan::Segment], fallback_mps: f64) -> Self {
        let mut starts: Vec<(f64, f64, bool)> = segments
            .iter()
            .filter(|s| s.end_s > s.start_s)
            .map(|s| {
                (
                    s.start_s,
                    s.water_speed_mps,
                    s.ground_speed_mps.abs() <= HOLD_GROUND_SPEED_MPS,
                )
            })
            .collect();
        if starts.is_empty() {
            starts.push((0.0, fallback_mps, false));
        }
        Self { starts }
    }

    fn at(&self, t_s: f64) -> (f64, f64, bool) {
        let i = self.starts.partition_point(|s| s.0 <= t_s);
        self.starts[i.saturating_sub(1)]
    }
}

impl SpeedSchedule for PlanSchedule {
    fn water_speed_mps(&self, t_s: f64, _: f64) -> f64 {
        self.at(t_s).1
    }
    fn holds(&self, t_s: f64, _: f64) -> bool {
        self.at(t_s).2
    }
    fn observes(&self) -> bool {
        false
    }
}
