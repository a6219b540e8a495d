//! The energy governor: the paper's outer loop (Fig. 4) run on a real vehicle's telemetry
//! ([`crate::telemetry::Sample`]s, live or from a log), with a reserve-aware return.
//!
//! Each sample updates a Kalman filter on the horizontal current ([`CurrentFilter`]) with two
//! scalar measurements: across the heading `n`, `n . v_ground = n . v_c` (kinematics, exact
//! whatever the water speed); along it, `h . v_ground - u = h . v_c`, the water speed `u` from
//! the measured battery power through the power curve (the paper's power estimator, eq. 18-21,
//! inverted on the planner's curve `P(u)`: hotel included) or from a water speed sensor. A
//! CUSUM on the normalized innovations detects a change of the current (the filter reopens).
//! The rest of the mission (from the vehicle to its target waypoint and the ones after) is
//! planned again in the estimated current on each detected change and every
//! `replan_period_s`, and what the governor knows is published every `publish_period_s`:
//! the current, the planned speed, range and endurance, the energy left, the energy to go back
//! to the launch point in the estimated current (the optimal planner's least energy), and the
//! reserve margin, `E_left - E_home - E_reserve`; a negative margin asks for the return.

use crate::estimate::{CurrentFilter, Cusum};
use crate::plan::along::{CurrentKind, PathCurrent};
use crate::plan::optimal::{Optimal, Settings as PlanSettings};
use crate::plan::path::Path;
use crate::plan::planner::Planner;
use crate::plan::power::PowerModel;
use crate::plan::{Mission, Objective};
use crate::telemetry::Sample;
use crate::Vector3;
use std::sync::Arc;

/// How the governor runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Re-plan at least this often (s).
    pub replan_period_s: f64,
    /// Publish this often (s).
    pub publish_period_s: f64,
    /// Noise of the cross-heading measurement (m/s, one sigma).
    pub sigma_cross_mps: f64,
    /// Noise of the along-heading measurement through the power curve (m/s).
    pub sigma_along_mps: f64,
    /// Random walk of the current (m^2/s^3).
    pub process_noise: f64,
    /// CUSUM allowance and alarm level (see [`Cusum`]).
    pub cusum: (f64, f64),
    /// Slowest water speed at which a sample says something about the current (m/s): below
    /// it the vehicle is holding station or drifting.
    pub min_speed_mps: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            replan_period_s: 300.0,
            publish_period_s: 5.0,
            sigma_cross_mps: 0.03,
            sigma_along_mps: 0.08,
            process_noise: 1e-7,
            cusum: (2.0, 40.0),
            min_speed_mps: 0.1,
        }
    }
}

/// What the governor publishes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    /// Sample time (s).
    pub t_s: f64,
    /// The vehicle's position `(north, east)` on the plane (m).
    pub position_ned_m: Option<[f64; 2]>,
    /// The mission item it flies to.
    pub target: Option<u16>,
    /// The current estimate `(north, east)` (m/s).
    pub current_ned_mps: [f64; 2],
    /// Its one-sigma uncertainty (m/s).
    pub current_sigma_mps: f64,
    /// The water speed the power says (m/s), when moving.
    pub water_speed_mps: Option<f64>,
    /// Battery energy left (J).
    pub energy_left_j: f64,
    /// The planned water speed for now (m/s).
    pub planned_speed_mps: Option<f64>,
    /// The planned range over what is left of the mission (m).
    pub planned_range_m: f64,
    /// The planned endurance (s).
    pub planned_endurance_s: f64,
    /// Whether the plan reaches the end of the mission.
    pub planned_reaches_end: bool,
    /// The least energy back to the launch point in the estimated current (J); infinite
    /// when the current does not let the vehicle back.
    pub energy_home_j: f64,
    /// `E_left - E_home - E_reserve` (J).
    pub reserve_margin_j: f64,
    /// A change of the current was detected at this sample.
    pub change_detected: bool,
    /// The rest of the mission was planned again at this sample.
    pub replanned: bool,
}

impl Report {
    /// Whether the reserve asks for the return.
    pub fn return_needed(&self) -> bool {
        self.reserve_margin_j < 0.0
    }
}

/// The governor of one mission.
pub struct Governor {
    /// The mission as planned (power curve, battery, the planner's current).
    mission: Mission,
    planner: Arc<dyn Planner>,
    objective: Objective,
    waypoints: Vec<[f64; 2]>,
    depth_m: f64,
    settings: Settings,
    filter: CurrentFilter,
    cusum: Cusum,
    last_t_s: Option<f64>,
    start_consumed_j: Option<f64>,
    integrated_j: f64,
    last_power: Option<(f64, f64)>,
    last_replan_s: f64,
    last_publish_s: f64,
    plan: Option<(f64, f64, f64, bool)>,
    home: Option<[f64; 2]>,
}

/// The planner's settings in flight: no constant-speed baselines (as the outer loop's
/// re-plans).
fn in_flight() -> PlanSettings {
    PlanSettings {
        baselines: false,
        ..PlanSettings::default()
    }
}

/// The water speed (m/s) whose power on `power` (hotel included) is `power_w`, by bisection on
/// the monotone curve; 0 below the power at rest, the fastest above its power.
pub fn water_speed_for_power(power: &dyn PowerModel, power_w: f64) -> f64 {
    let u_max = power.max_speed_mps();
    if power_w <= power.power_w(0.0) {
        return 0.0;
    }
    if power_w >= power.power_w(u_max) {
        return u_max;
    }
    crate::numeric::bisect((0.0, u_max), 60, |u| power.power_w(u) < power_w)
}

impl Governor {
    /// A governor for `mission` (its path is replaced by what is left of `waypoints`, the
    /// mission's waypoints `(north, east)` on the plane at `depth_m`), planning with
    /// `planner` for `objective`.
    pub fn new(
        mission: Mission,
        planner: Arc<dyn Planner>,
        objective: Objective,
        waypoints: Vec<[f64; 2]>,
        depth_m: f64,
        settings: Settings,
    ) -> Self {
        Self {
            mission,
            planner,
            objective,
            waypoints,
            depth_m,
            filter: CurrentFilter::new(Vector3::zeros(), 0.25, settings.process_noise),
            cusum: Cusum::new(settings.cusum.0, settings.cusum.1),
            settings,
            last_t_s: None,
            start_consumed_j: None,
            integrated_j: 0.0,
            last_power: None,
            last_replan_s: f64::NEG_INFINITY,
            last_publish_s: f64::NEG_INFINITY,
            plan: None,
            home: None,
        }
    }

    /// The current estimate `(north, east)` (m/s).
    pub fn current_ned_mps(&self) -> [f64; 2] {
        [self.filter.estimate.x, self.filter.estimate.y]
    }

    /// Energy used since the first sample (J): the autopilot's count when it gives one, else
    /// the integral of the battery power.
    fn used_j(&self, s: &Sample) -> f64 {
        match (self.start_consumed_j, s.consumed_j) {
            (Some(a), Some(b)) => b - a,
            _ => self.integrated_j,
        }
    }

    /// One sample; a report at publish times and on re-plans.
    pub fn tick(&mut self, s: &Sample) -> Option<Report> {
        let first = self.last_t_s.is_none();
        if first {
            self.start_consumed_j = s.consumed_j;
            self.home = s.position_ned_m;
        }
        if let (Some((t0, p0)), Some(p1)) = (self.last_power, s.power_w) {
            self.integrated_j += 0.5 * (p0 + p1) * (s.t_s - t0).max(0.0);
        }
        if let Some(p) = s.power_w {
            self.last_power = Some((s.t_s, p));
        }
        let dt = self.last_t_s.map_or(0.0, |t| (s.t_s - t).max(0.0));
        self.last_t_s = Some(s.t_s);
        self.filter.predict(dt);
        // The two scalar measurements, when moving with a heading and a velocity.
        let power = self.mission.power.as_ref();
        let u = s.water_speed_mps.or_else(|| {
            s.power_w
                .map(|p| water_speed_for_power(power, p - self.mission.leakage_w))
        });
        let mut change = false;
        if let (Some(h), Some(v), Some(u)) = (s.heading_rad, s.velocity_ned_mps, u) {
            if u >= self.settings.min_speed_mps && s.armed.unwrap_or(true) {
                let (hn, he) = (h.cos(), h.sin());
                let along = Vector3::new(hn, he, 0.0);
                let cross = Vector3::new(-he, hn, 0.0);
                let sc = self.settings.sigma_cross_mps.powi(2);
                let sa = self.settings.sigma_along_mps.powi(2);
                let nis_c = self
                    .filter
                    .update_scalar(cross.x * v[0] + cross.y * v[1], &cross, sc);
                let nis_a =
                    self.filter
                        .update_scalar(along.x * v[0] + along.y * v[1] - u, &along, sa);
                if self.cusum.update(nis_c + nis_a, 2.0) {
                    change = true;
                    self.filter.reopen();
                }
            }
        }
        // Keep the filter from wandering vertically: the route is horizontal.
        self.filter.estimate.z = 0.0;
        self.filter.covariance[(2, 2)] = self.filter.initial_variance;
        let energy_left_j = self.mission.initial_energy_j - self.used_j(s);
        let due = s.t_s - self.last_replan_s >= self.settings.replan_period_s;
        let mut replanned = false;
        if let Some(p) = s.position_ned_m {
            if change || due || self.plan.is_none() {
                self.plan = self.replan(p, s.mission_seq, energy_left_j);
                self.last_replan_s = s.t_s;
                replanned = true;
            }
        }
        let publish = s.t_s - self.last_publish_s >= self.settings.publish_period_s;
        if !(publish || replanned) {
            return None;
        }
        self.last_publish_s = s.t_s;
        let energy_home_j = match (s.position_ned_m, self.home) {
            (Some(p), Some(h)) => self.energy_home(p, h, energy_left_j),
            _ => 0.0,
        };
        let (speed, range, endurance, reaches) = self.plan.unwrap_or((f64::NAN, 0.0, 0.0, false));
        Some(Report {
            t_s: s.t_s,
            position_ned_m: s.position_ned_m,
            target: s.mission_seq,
            current_ned_mps: self.current_ned_mps(),
            current_sigma_mps: self.filter.sigma_mps(),
            water_speed_mps: u.filter(|x| *x >= self.settings.min_speed_mps),
            energy_left_j,
            planned_speed_mps: speed.is_finite().then_some(speed),
            planned_range_m: range,
            planned_endurance_s: endurance,
            planned_reaches_end: reaches,
            energy_home_j,
            reserve_margin_j: energy_left_j - energy_home_j - self.mission.final_energy_j,
            change_detected: change,
            replanned,
        })
    }

    /// The mission from `p` through the waypoints from `target` on, in the estimated current,
    /// with `energy_j` left.
    fn mission_from(&self, points: Vec<[f64; 2]>, energy_j: f64) -> Option<Mission> {
        let pts: Vec<Vector3> = points
            .iter()
            .map(|q| Vector3::new(q[0], q[1], self.depth_m))
            .collect();
        let mut dedup: Vec<Vector3> = Vec::with_capacity(pts.len());
        for q in pts {
            if dedup.last().is_none_or(|l| (l - q).norm() > 0.5) {
                dedup.push(q);
            }
        }
        let path = Path::new(dedup).ok()?;
        let c = self.current_ned_mps();
        Some(Mission {
            path,
            current: PathCurrent::new(CurrentKind::Uniform(Vector3::new(c[0], c[1], 0.0))),
            initial_energy_j: energy_j.max(self.mission.final_energy_j + 1e-6),
            ..self.mission.clone()
        })
    }

    fn replan(
        &self,
        p: [f64; 2],
        target: Option<u16>,
        energy_j: f64,
    ) -> Option<(f64, f64, f64, bool)> {
        let from = target.map_or(0, |t| t as usize).min(self.waypoints.len());
        let mut pts = vec![p];
        pts.extend_from_slice(&self.waypoints[from..]);
        let m = self.mission_from(pts, energy_j)?;
        let r = self.planner.plan(&m, self.objective, &in_flight()).ok()?;
        let o = &r.outcome;
        Some((
            o.segments.first().map_or(f64::NAN, |s| s.water_speed_mps),
            o.range_m,
            o.endurance_s,
            o.reached_end,
        ))
    }

    /// The least energy from `p` back to `home` in the estimated current (J); infinite when
    /// the vehicle cannot make it.
    fn energy_home(&self, p: [f64; 2], home: [f64; 2], energy_j: f64) -> f64 {
        if (p[0] - home[0]).hypot(p[1] - home[1]) < 1.0 {
            return 0.0;
        }
        let Some(m) = self.mission_from(vec![p, home], energy_j.max(1e3) * 10.0) else {
            return f64::INFINITY;
        };
        match Optimal.plan(&m, Objective::MinEnergy { deadline_s: None }, &in_flight()) {
            Ok(r) if r.outcome.reached_end => r.outcome.energy_used_j,
            _ => f64::INFINITY,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::power::Cubic;

    fn governor() -> Governor {
        let mission = Mission {
            path: Path::straight(1.0).unwrap(),
            current: PathCurrent::new(CurrentKind::Uniform(Vector3::zeros())),
            power: Arc::new(Cubic {
                hotel_w: 20.0,
                coefficient: 24.0,
                max_speed_mps: 2.0,
            }),
            leakage_w: 0.0,
            initial_energy_j: 2e6,
            final_energy_j: 1e5,
            transient_j: 0.0,
        };
        Governor::new(
            mission,
            Arc::new(Optimal),
            Objective::MaxRange,
            vec![[0.0, 0.0], [5000.0, 5000.0], [10_000.0, 0.0]],
            0.0,
            Settings::default(),
        )
    }

    #[test]
    fn the_power_gives_back_the_water_speed() {
        let p = Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        };
        for u in [0.3, 1.0, 1.7] {
            let w = p.power_w(u);
            assert!((water_speed_for_power(&p, w) - u).abs() < 1e-9);
        }
        assert_eq!(water_speed_for_power(&p, 5.0), 0.0);
        assert_eq!(water_speed_for_power(&p, 1e6), 2.0);
    }

    /// Flying north-east then south-east at 1 m/s through the water in a current that
    /// reverses half-way: the estimate converges on each, the reversal is detected.
    #[test]
    fn the_estimate_follows_the_current_and_a_reversal_is_detected() {
        let mut g = governor();
        let mut p = [0.0, 0.0];
        let mut changes = Vec::new();
        let mut last = None;
        for k in 0..4000 {
            let t = k as f64 * 0.5;
            let c = if t < 1000.0 { [0.2, 0.1] } else { [-0.2, -0.1] };
            let yaw: f64 = if t < 1400.0 { 0.785 } else { 2.356 };
            let (u, h) = (1.0, [yaw.cos(), yaw.sin()]);
            let v = [u * h[0] + c[0], u * h[1] + c[1]];
            let s = Sample {
                t_s: t,
                position_ned_m: Some(p),
                velocity_ned_mps: Some(v),
                heading_rad: Some(yaw),
                power_w: Some(20.0 + 24.0 * u * u * u),
                mission_seq: Some(if t < 1400.0 { 1 } else { 2 }),
                armed: Some(true),
                ..Sample::default()
            };
            p = [p[0] + 0.5 * v[0], p[1] + 0.5 * v[1]];
            if let Some(r) = g.tick(&s) {
                if r.change_detected {
                    changes.push(t);
                }
                if (t - 990.0).abs() < 1e-9 {
                    let e = r.current_ned_mps;
                    assert!(
                        (e[0] - 0.2).abs() < 0.01 && (e[1] - 0.1).abs() < 0.01,
                        "{e:?}"
                    );
                    assert!(r.planned_speed_mps.is_some() && r.energy_home_j.is_finite());
                }
                last = Some(r);
            }
        }
        assert!(
            changes.iter().any(|t| *t >= 1000.0 && *t < 1030.0),
            "{changes:?}"
        );
        let e = last.unwrap().current_ned_mps;
        assert!(
            (e[0] + 0.2).abs() < 0.01 && (e[1] + 0.1).abs() < 0.01,
            "{e:?}"
        );
    }
}
