//! The energy governor: the paper's outer loop (Fig. 4) run on a real vehicle's telemetry
//! ([`crate::telemetry::Sample`]s, live or from a log), with a reserve-aware return.
//!
//! Each sample updates a Kalman filter on the horizontal current ([`CurrentFilter`]) with two
//! scalar measurements: across the heading `n`, `n . v_ground = n . v_c` (kinematics, exact
//! whatever the water speed; `v_ground` from a DVL's bottom track when the vehicle has one,
//! else its navigation estimate); along it, `h . v_ground - u = h . v_c`, the water speed `u` from
//! the measured battery power through the power curve (the paper's power estimator, eq. 18-21,
//! inverted on the planner's curve `P(u)`: hotel included) or from a water speed sensor. A
//! CUSUM on each measurement's normalized innovations detects a change of the current (the
//! filter reopens).
//! The rest of the mission (from the vehicle to its target waypoint and the ones after) is
//! planned again in the estimated current on each detected change, at each new target waypoint
//! (the stretch it starts may have a speed of its own), when the estimate has moved by
//! `replan_shift_mps` since the last plan, and every `replan_period_s`; what the governor
//! knows is published every `publish_period_s` (the way home planned again every
//! `home_period_s` and at re-plans): the current, the planned speed, range and endurance, the energy left, the energy to go back
//! to the launch point in the estimated current (the optimal planner's least energy), and the
//! reserve margin, `E_left - E_home - E_reserve`; a negative margin asks for the return.
//!
//! With [`Governor::set_thrust`], the motor outputs a sample carries (an ArduSub vehicle's
//! SERVO_OUTPUT_RAW) add a third measurement along the heading: the surge through the water
//! their thrust balances ([`crate::estimate::motors`], the paper's thrust estimator).
//!
//! With [`Settings::power_curve`], the power curve is the scenario's with its level learnt
//! from the telemetry as it runs ([`crate::estimate::power_curve`]: the hotel load at rest,
//! the propulsion from steady stretches): the power estimator and every plan use it, and a
//! learnt curve that moves the power at the planned speed by more than 2 % plans again.

use crate::current::CurrentKind;
use crate::estimate::motors::MotorThrust;
use crate::estimate::power_curve::{self, PowerCalibrator};
use crate::estimate::{CurrentFilter, Cusum};
use crate::plan::along::PathCurrent;
use crate::plan::optimal::{Optimal, Settings as PlanSettings};
use crate::plan::path::Path;
use crate::plan::planner::Planner;
use crate::plan::power::{PowerModel, Rescaled};
use crate::plan::{Mission, Objective};
use crate::telemetry::Sample;
use crate::Vector3;
use std::sync::Arc;

pub use crate::mission_legs::LegFollower;

/// Battery power is not integrated across a gap between samples longer than this (s): what
/// the vehicle drew then is not known (the autopilot's own energy count, when it sends one,
/// still covers it).
pub const MAX_GAP_S: f64 = 10.0;

/// How the governor runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Re-plan at least this often (s).
    pub replan_period_s: f64,
    /// Re-plan when the estimate has moved this far from the one the last plan used (m/s),
    /// at most every `replan_min_interval_s`: a current that changes slowly, or faster than
    /// the change detector sees, is followed too.
    pub replan_shift_mps: f64,
    /// The shortest time between two re-plans for a moved estimate (s).
    pub replan_min_interval_s: f64,
    /// The wait between a detected change and its re-plan (s).
    pub replan_delay_s: f64,
    /// Publish this often (s).
    pub publish_period_s: f64,
    /// Plan the way home again this often (s), and at each re-plan; reports in between
    /// carry the last one.
    pub home_period_s: f64,
    /// Noise of the cross-heading measurement (m/s, one sigma).
    pub sigma_cross_mps: f64,
    /// Noise of the along-heading measurement through the power curve (m/s).
    pub sigma_along_mps: f64,
    /// Noise of the along-heading measurement through the motors' thrust (m/s).
    pub sigma_thrust_mps: f64,
    /// Random walk of the current (m^2/s^3).
    pub process_noise: f64,
    /// CUSUM allowance and alarm level (see [`Cusum`]).
    pub cusum: (f64, f64),
    /// Slowest water speed at which a sample says something about the current (m/s): below
    /// it the vehicle is holding station or drifting.
    pub min_speed_mps: f64,
    /// Learn the power curve's level from the telemetry (hotel load and propulsion factor on
    /// the scenario's curve) with these settings; `None`: the scenario's curve as it is.
    pub power_curve: Option<power_curve::Settings>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            replan_period_s: 300.0,
            replan_shift_mps: 0.02,
            replan_min_interval_s: 10.0,
            replan_delay_s: 10.0,
            publish_period_s: 5.0,
            home_period_s: 30.0,
            sigma_cross_mps: 0.03,
            sigma_along_mps: 0.08,
            sigma_thrust_mps: 0.08,
            process_noise: 1e-7,
            cusum: (0.5, 20.0),
            min_speed_mps: 0.1,
            power_curve: None,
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
    /// The water speed (surge) the motors' thrust says (m/s), when the governor reads the
    /// motor outputs.
    pub thrust_water_speed_mps: Option<f64>,
    /// Battery energy left (J).
    pub energy_left_j: f64,
    /// The planned water speed for now (m/s).
    pub planned_speed_mps: Option<f64>,
    /// The speed over the ground toward the target waypoint that the planned water speed gives
    /// in the current estimated now (m/s; the plan's own when there is no position): what an
    /// autopilot that holds a ground speed (ArduSub) is to be sent, moving with the estimate.
    pub planned_ground_speed_mps: Option<f64>,
    /// The planned range over what is left of the mission (m).
    pub planned_range_m: f64,
    /// The planned endurance (s).
    pub planned_endurance_s: f64,
    /// Whether the plan reaches the end of the mission.
    pub planned_reaches_end: bool,
    /// The least energy back to the launch point in the estimated current (J); infinite
    /// when the current does not let the vehicle back.
    pub energy_home_j: f64,
    /// The water speed of the least-energy return's first stretch (m/s), when there is one.
    pub home_speed_mps: Option<f64>,
    /// Its speed over the ground toward the launch point in the current estimated now (m/s).
    pub home_ground_speed_mps: Option<f64>,
    /// `E_left - E_home - E_reserve` (J).
    pub reserve_margin_j: f64,
    /// The hotel load learnt from the telemetry (W), when the curve is learnt.
    pub power_hotel_w: Option<f64>,
    /// The factor on the scenario's propulsion power learnt, when the curve is learnt.
    pub power_scale: Option<f64>,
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

/// The way home as last planned: when (s), its energy (J), and its first water and ground
/// speeds (m/s).
type HomePlan = (f64, f64, Option<(f64, f64)>);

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
    /// One CUSUM for each measurement: a change along the heading (the current reversing on
    /// a leg) leaves the cross-heading innovations small, and would be diluted by them in one.
    cusum_cross: Cusum,
    cusum_along: Cusum,
    last_t_s: Option<f64>,
    start_consumed_j: Option<f64>,
    integrated_j: f64,
    last_power: Option<(f64, f64)>,
    last_replan_s: f64,
    last_publish_s: f64,
    /// The last plan: water speed now, range, endurance, whether it reaches the end, and the
    /// ground speed now.
    plan: Option<(f64, f64, f64, bool, f64)>,
    home: Option<[f64; 2]>,
    last_target: Option<u16>,
    plan_estimate: [f64; 2],
    /// The first sample's time: the forecast's time 0.
    t0_s: Option<f64>,
    /// The latest sample's time (s).
    now_s: f64,
    /// When the way home was last planned, its energy, and its first water and ground speeds.
    home_plan: Option<HomePlan>,
    /// When the re-plan after a detected change is due (s).
    replan_at_s: Option<f64>,
    /// The power curve's level learnt, when it is.
    calibrator: Option<PowerCalibrator>,
    /// The power at the planned speed on the curve of the last plan (W).
    plan_power_w: Option<f64>,
    /// The thrust estimator on the motor outputs, when the autopilot's configuration is known.
    thrust: Option<MotorThrust>,
    /// Whether the last sample's measurements were left out as an outlier.
    last_outlier: bool,
    /// Samples left out as outliers.
    outliers: usize,
}

/// A cross-heading innovation this many variances from the estimate (its normalized square:
/// 20 sigma) is an outlier when the sample before was not one: left out. Two in a row are a
/// change of the current, taken (and the change detector sees them).
pub const OUTLIER_NIS: f64 = 400.0;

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
            planner,
            objective,
            waypoints,
            depth_m,
            filter: CurrentFilter::new(Vector3::zeros(), 0.25, settings.process_noise),
            cusum_cross: Cusum::new(settings.cusum.0, settings.cusum.1),
            cusum_along: Cusum::new(settings.cusum.0, settings.cusum.1),
            settings,
            last_t_s: None,
            start_consumed_j: None,
            integrated_j: 0.0,
            last_power: None,
            last_replan_s: f64::NEG_INFINITY,
            last_publish_s: f64::NEG_INFINITY,
            plan: None,
            home: None,
            last_target: None,
            plan_estimate: [0.0; 2],
            t0_s: None,
            now_s: 0.0,
            home_plan: None,
            replan_at_s: None,
            calibrator: settings
                .power_curve
                .map(|c| PowerCalibrator::new(mission.power.as_ref(), c)),
            plan_power_w: None,
            thrust: None,
            last_outlier: false,
            outliers: 0,
            mission,
        }
    }

    /// Reads the motor outputs too: the thrust estimator ([`MotorThrust`]) adds a measurement
    /// of the water speed along the heading to each moving sample that carries them.
    pub fn set_thrust(&mut self, thrust: MotorThrust) {
        self.thrust = Some(thrust);
    }

    /// The power curve learnt from the telemetry so far, when the governor learns it.
    pub fn power_fit(&self) -> Option<power_curve::Fit> {
        self.calibrator.as_ref().map(|c| c.fit())
    }

    /// The learnt curve (the scenario's with its level from the telemetry), when learning.
    fn learnt_curve(&self) -> Option<Rescaled<Arc<dyn PowerModel>>> {
        self.power_fit().map(|f| Rescaled {
            inner: self.mission.power.clone(),
            hotel_w: f.hotel_w,
            scale: f.scale,
        })
    }

    /// `f` of the power curve in use: the learnt one when learning, else the scenario's.
    fn with_curve<R>(&self, f: impl FnOnce(&dyn PowerModel) -> R) -> R {
        match self.learnt_curve() {
            Some(c) => f(&c),
            None => f(self.mission.power.as_ref()),
        }
    }

    /// Total power at water speed `u` on the curve in use (W).
    fn power_at(&self, u: f64) -> f64 {
        self.with_curve(|c| c.power_w(u))
    }

    /// Replaces the mission's waypoints (a mission changed on the vehicle, or read again after
    /// it rebooted): the rest of it is planned again at the next sample.
    pub fn set_waypoints(&mut self, waypoints: Vec<[f64; 2]>, depth_m: f64) {
        self.waypoints = waypoints;
        self.depth_m = depth_m;
        self.plan = None;
    }

    /// The launch point to return to `(north, east)` (m); without it, the first sample's
    /// position.
    pub fn set_home(&mut self, home: [f64; 2]) {
        self.home = Some(home);
    }

    /// The mission's waypoints `(north, east)` (m).
    pub fn waypoints(&self) -> &[[f64; 2]] {
        &self.waypoints
    }

    /// The one-sigma uncertainty of the horizontal estimate (m/s), the root of the mean of
    /// its two variances.
    pub fn horizontal_sigma_mps(&self) -> f64 {
        let p = &self.filter.covariance;
        (0.5 * (p[(0, 0)] + p[(1, 1)])).max(0.0).sqrt()
    }

    /// Samples whose measurements were left out as outliers ([`OUTLIER_NIS`]).
    pub fn outliers(&self) -> usize {
        self.outliers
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

    /// One sample; a report at publish times, on detected changes and on re-plans.
    pub fn tick(&mut self, s: &Sample) -> Option<Report> {
        let first = self.last_t_s.is_none();
        self.now_s = s.t_s;
        if first {
            self.t0_s = Some(s.t_s);
            self.start_consumed_j = s.consumed_j;
            if self.home.is_none() {
                self.home = s.position_ned_m;
            }
        }
        if let (Some((t0, p0)), Some(p1)) = (self.last_power, s.power_w) {
            let dt = (s.t_s - t0).max(0.0);
            if dt <= MAX_GAP_S && (p0 + p1).is_finite() {
                self.integrated_j += 0.5 * (p0 + p1) * dt;
            }
        }
        if let Some(p) = s.power_w {
            self.last_power = Some((s.t_s, p));
        }
        let dt = self.last_t_s.map_or(0.0, |t| (s.t_s - t).max(0.0));
        self.last_t_s = Some(s.t_s);
        self.filter.predict(dt);
        let learnt = match self.calibrator.as_mut() {
            Some(c) => c.update(s, self.mission.leakage_w, self.mission.power.as_ref()),
            None => false,
        };
        // The two scalar measurements, when moving with a heading and a velocity.
        // A water speed sensor's reading beyond half again the curve's fastest is not one.
        let u_max = 1.5 * self.mission.power.max_speed_mps();
        let u = s.water_speed_mps.filter(|u| *u <= u_max).or_else(|| {
            s.power_w
                .map(|p| self.with_curve(|c| water_speed_for_power(c, p - self.mission.leakage_w)))
        });
        // The motors' thrust balanced by the damping: the surge through the water.
        let u_thrust = match (&self.thrust, s.servo_pwm_us, s.voltage_v) {
            (Some(t), Some(pwm), Some(v)) if s.armed.unwrap_or(true) => {
                t.water_velocity(&pwm, v).map(|w| w.x)
            }
            _ => None,
        };
        let mut change = false;
        // Nothing that is not a number reaches the filter.
        let u = u.filter(|x| x.is_finite());
        let u_thrust = u_thrust.filter(|x| x.is_finite());
        let finite_velocity = |v: &[f64; 2]| v.iter().all(|x| x.is_finite());
        if let (Some(h), Some(v)) = (
            s.heading_rad.filter(|h| h.is_finite()),
            s.ground_velocity_ned_mps().filter(finite_velocity),
        ) {
            let min = self.settings.min_speed_mps;
            let (hn, he) = (h.cos(), h.sin());
            let along = Vector3::new(hn, he, 0.0);
            let v_along = along.x * v[0] + along.y * v[1];
            // A velocity far off the estimate, once, is an outlier (a damaged sample).
            let cross = Vector3::new(-he, hn, 0.0);
            let sc = self.settings.sigma_cross_mps.powi(2);
            let outlier = !self.last_outlier
                && self.filter.nis(cross.x * v[0] + cross.y * v[1], &cross, sc) > OUTLIER_NIS;
            self.last_outlier = outlier;
            if outlier {
                self.outliers += 1;
            }
            if let Some(u_t) = u_thrust.filter(|u| *u >= min && !outlier) {
                let st = self.settings.sigma_thrust_mps.powi(2);
                self.filter.update_scalar(v_along - u_t, &along, st);
            }
            if let Some(u) = u.filter(|u| *u >= min && s.armed.unwrap_or(true) && !outlier) {
                let sa = self.settings.sigma_along_mps.powi(2);
                let nis_c = self
                    .filter
                    .update_scalar(cross.x * v[0] + cross.y * v[1], &cross, sc);
                let nis_a = self.filter.update_scalar(v_along - u, &along, sa);
                let alarm_c = self.cusum_cross.update(nis_c, 1.0);
                let alarm_a = self.cusum_along.update(nis_a, 1.0);
                if alarm_c || alarm_a {
                    change = true;
                    self.filter.reopen();
                }
            }
        }
        // Keep the filter from wandering vertically: the route is horizontal.
        self.filter.estimate.z = 0.0;
        self.filter.covariance[(2, 2)] = self.filter.initial_variance;
        let energy_left_j = self.mission.initial_energy_j - self.used_j(s);
        let since = s.t_s - self.last_replan_s;
        let est = self.current_ned_mps();
        let moved = (est[0] - self.plan_estimate[0]).hypot(est[1] - self.plan_estimate[1]);
        // A learnt curve that moved the power at the planned speed by more than 2 %.
        let relearnt = learnt
            && match (self.plan_power_w, self.plan) {
                (Some(p0), Some((u, ..))) if u.is_finite() => {
                    (self.power_at(u) - p0).abs() > 0.02 * p0.abs()
                }
                _ => false,
            };
        let due = since >= self.settings.replan_period_s
            || moved > self.settings.replan_shift_mps
                && since >= self.settings.replan_min_interval_s;
        let mut replanned = false;
        // A new target waypoint starts a stretch whose speed the last plan may not have
        // given first: plan again.
        let new_target = s.mission_seq.is_some() && s.mission_seq != self.last_target;
        // After a detected change the reopened filter needs a few samples: the re-plan waits
        // `replan_delay_s` (as the simulated outer loop's does), and nothing else re-plans
        // meanwhile on an estimate still moving.
        // A learnt curve that moved is like a change: what the filter learnt along the
        // heading came through the old curve; it reopens, and the re-plan waits for it.
        if relearnt {
            self.filter.reopen();
        }
        if change || relearnt {
            self.replan_at_s = Some(s.t_s + self.settings.replan_delay_s);
        }
        let settling = self.replan_at_s.is_some_and(|t| s.t_s < t);
        let after_change = self.replan_at_s.is_some_and(|t| s.t_s >= t);
        if let Some(p) = s.position_ned_m {
            if after_change || !settling && (due || new_target) || self.plan.is_none() {
                self.replan_at_s = None;
                self.last_target = s.mission_seq.or(self.last_target);
                self.plan = self.replan(p, s.mission_seq, energy_left_j);
                self.plan_power_w = self
                    .plan
                    .map(|(u, ..)| u)
                    .filter(|u| u.is_finite())
                    .map(|u| self.power_at(u));
                self.plan_estimate = est;
                self.last_replan_s = s.t_s;
                replanned = true;
            }
        }
        let publish = s.t_s - self.last_publish_s >= self.settings.publish_period_s;
        if !(publish || replanned || change) {
            return None;
        }
        self.last_publish_s = s.t_s;
        let stale = self
            .home_plan
            .is_none_or(|(t, _, _)| replanned || s.t_s - t >= self.settings.home_period_s);
        if stale {
            let (e, u) = match (s.position_ned_m, self.home) {
                (Some(p), Some(h)) => self.energy_home(p, h, energy_left_j),
                _ => (0.0, None),
            };
            self.home_plan = Some((s.t_s, e, u));
        }
        let (_, energy_home_j, home) = self.home_plan.unwrap_or((0.0, 0.0, None));
        let (speed, range, endurance, reaches, ground) =
            self.plan.unwrap_or((f64::NAN, 0.0, 0.0, false, f64::NAN));
        let fit = self.power_fit();
        Some(Report {
            t_s: s.t_s,
            position_ned_m: s.position_ned_m,
            target: s.mission_seq,
            current_ned_mps: self.current_ned_mps(),
            current_sigma_mps: self.horizontal_sigma_mps(),
            water_speed_mps: u.filter(|x| *x >= self.settings.min_speed_mps),
            thrust_water_speed_mps: u_thrust,
            energy_left_j,
            planned_speed_mps: speed.is_finite().then_some(speed),
            planned_ground_speed_mps: speed
                .is_finite()
                .then(|| {
                    let next = s.mission_seq.map_or(0, |t| t as usize);
                    self.ground_speed_toward(s.position_ned_m, self.waypoints.get(next), speed)
                        .or(ground.is_finite().then_some(ground))
                })
                .flatten(),
            planned_range_m: range,
            planned_endurance_s: endurance,
            planned_reaches_end: reaches,
            energy_home_j,
            home_speed_mps: home.map(|h| h.0),
            home_ground_speed_mps: home.map(|(u, g)| {
                self.ground_speed_toward(s.position_ned_m, self.home.as_ref(), u)
                    .unwrap_or(g)
            }),
            reserve_margin_j: energy_left_j - energy_home_j - self.mission.final_energy_j,
            power_hotel_w: fit.map(|f| f.hotel_w),
            power_scale: fit.map(|f| f.scale),
            change_detected: change,
            replanned,
        })
    }

    /// The mission through `points` (the vehicle's position first, `s_m` along the mission's
    /// waypoints from their start), with `energy_j` left, in the mission's current (the
    /// scenario's forecast, its clock started at the first sample) corrected by the estimate:
    /// the forecast plus the difference between the estimate and the forecast here and now,
    /// as the simulated outer loop corrects it; the estimate alone where the forecast has no
    /// value here (outside its data), or when it has none.
    fn mission_from(&self, points: Vec<[f64; 2]>, s_m: f64, energy_j: f64) -> Option<Mission> {
        let pts: Vec<Vector3> = points
            .iter()
            .map(|q| Vector3::new(q[0], q[1], self.depth_m))
            .collect();
        let here = *pts.first()?;
        let mut dedup: Vec<Vector3> = Vec::with_capacity(pts.len());
        for q in pts {
            if dedup.last().is_none_or(|l| (l - q).norm() > 0.5) {
                dedup.push(q);
            }
        }
        let path = Path::new(dedup).ok()?;
        let c = self.current_ned_mps();
        let estimate = Vector3::new(c[0], c[1], 0.0);
        let t_s = self.now_s - self.t0_s.unwrap_or(self.now_s);
        let forecast = &self.mission.current;
        let current = match forecast.field(&self.mission.path).sample(
            &here,
            forecast.launch_time_s + t_s,
            &Vector3::zeros(),
        ) {
            Ok(f) => {
                let mut bias = estimate - f.velocity_ned_mps;
                bias.z = 0.0;
                forecast.for_suffix(s_m, t_s).with_bias(bias)
            }
            Err(_) => PathCurrent::new(CurrentKind::Uniform(estimate)),
        };
        let power: Arc<dyn PowerModel> = match self.learnt_curve() {
            Some(c) => Arc::new(c),
            None => self.mission.power.clone(),
        };
        Some(Mission {
            path,
            current,
            power,
            initial_energy_j: energy_j.max(self.mission.final_energy_j + 1e-6),
            ..self.mission.clone()
        })
    }

    /// How far along the mission's waypoints (m) a vehicle at `p` flying to waypoint `target`
    /// is.
    fn along_m(&self, p: [f64; 2], target: usize) -> f64 {
        let w = &self.waypoints;
        let leg = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
        if target == 0 || target > w.len() || w.is_empty() {
            return 0.0;
        }
        let before: f64 = w[..target].windows(2).map(|x| leg(x[0], x[1])).sum();
        before
            + leg(w[target - 1], p).min(
                w.get(target)
                    .map_or(f64::INFINITY, |b| leg(w[target - 1], *b)),
            )
    }

    fn replan(
        &self,
        p: [f64; 2],
        target: Option<u16>,
        energy_j: f64,
    ) -> Option<(f64, f64, f64, bool, f64)> {
        let from = target.map_or(0, |t| t as usize).min(self.waypoints.len());
        let mut pts = vec![p];
        pts.extend_from_slice(&self.waypoints[from..]);
        let m = self.mission_from(pts, self.along_m(p, from), energy_j)?;
        let r = self.planner.plan(&m, self.objective, &in_flight()).ok()?;
        let o = &r.outcome;
        let first = o.segments.first();
        Some((
            first.map_or(f64::NAN, |s| s.water_speed_mps),
            o.range_m,
            o.endurance_s,
            o.reached_end,
            first.map_or(f64::NAN, |s| s.ground_speed_mps),
        ))
    }

    /// The speed over the ground from `p` toward `to` at water speed `u_mps` in the current
    /// estimated now, the vehicle crabbing to hold its line: `w_along + sqrt(u^2 -
    /// w_cross^2)`; `None` without a position, within 1 m of `to`, or without headway.
    fn ground_speed_toward(
        &self,
        p: Option<[f64; 2]>,
        to: Option<&[f64; 2]>,
        u_mps: f64,
    ) -> Option<f64> {
        let (p, to) = (p?, to?);
        let (dn, de) = (to[0] - p[0], to[1] - p[1]);
        let d = dn.hypot(de);
        if d < 1.0 {
            return None;
        }
        let w = self.current_ned_mps();
        crate::plan::along::split(
            &Vector3::new(w[0], w[1], 0.0),
            &Vector3::new(dn / d, de / d, 0.0),
        )
        .ground_speed(u_mps)
        .filter(|g| *g > 0.0)
    }

    /// The least energy from `p` back to `home` in the estimated current (J), and the water
    /// and ground speeds it starts at; infinite when the vehicle cannot make it.
    fn energy_home(&self, p: [f64; 2], home: [f64; 2], energy_j: f64) -> (f64, Option<(f64, f64)>) {
        if (p[0] - home[0]).hypot(p[1] - home[1]) < 1.0 {
            return (0.0, None);
        }
        // The way home is not along the mission: stretches of the forecast (by arc length)
        // are read from its start.
        let Some(m) = self.mission_from(vec![p, home], 0.0, energy_j.max(1e3) * 10.0) else {
            return (f64::INFINITY, None);
        };
        match Optimal.plan(&m, Objective::MinEnergy { deadline_s: None }, &in_flight()) {
            Ok(r) if r.outcome.reached_end => (
                r.outcome.energy_used_j,
                r.outcome
                    .segments
                    .first()
                    .map(|s| (s.water_speed_mps, s.ground_speed_mps)),
            ),
            _ => (f64::INFINITY, None),
        }
    }
}

#[cfg(test)]
mod tests;
