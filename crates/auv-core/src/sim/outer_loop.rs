//! The paper's outer loop (Fig. 4, Section 4 steps 1-8) running inside the closed loop as it
//! would on board: it sees only the sensors, estimates the current (see
//! [`crate::estimate`]), tests for a change, and re-plans the rest of the path with the chosen
//! mode: `paper` (the range-optimal speed for the estimated current of the moment), `optimal`
//! (the optimal planner on the forecast corrected by the estimate) or `constant`. The new
//! schedule goes to the reference generator, whose timing law keeps the acceleration
//! continuous; the loop stops the vehicle at `E_b <= E_e` (step 8).

use super::closed_loop::{Observation, PlanSchedule, SpeedSchedule, Vehicle6};
use crate::estimate::{power_along_speed, thrust_relative_velocity, CurrentFilter, Cusum};
use crate::frames::{rotation_body_to_ned, EulerTrig};
use crate::plan::along::split;
use crate::plan::optimal::Settings;
use crate::plan::planner::{InFlight, Planner};
use crate::plan::{Mission, Objective};
use crate::{Matrix3, Vector3, Vector6};
use std::sync::Arc;

/// Which estimators feed the filter, and how it is tuned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorSettings {
    /// The paper's power-based estimator (along-track component).
    pub use_power: bool,
    /// The thrust-based estimator (full vector).
    pub use_thrust: bool,
    /// The DVL water track (full vector), when the vehicle has one.
    pub use_dvl: bool,
    /// Rate of the outer loop (Hz).
    pub rate_hz: f64,
    /// Random-walk intensity of the current (m^2/s^3).
    pub process_noise: f64,
    /// Prior uncertainty (m/s).
    pub initial_sigma_mps: f64,
    /// Measurement noise of the thrust estimator (m/s).
    pub thrust_sigma_mps: f64,
    /// Measurement noise of the power estimator (m/s).
    pub power_sigma_mps: f64,
    /// Measurement noise of the DVL estimator (m/s).
    pub dvl_sigma_mps: f64,
    /// CUSUM allowance per sample, in standard deviations of the innovation.
    pub cusum_drift_sigma: f64,
    /// CUSUM alarm level, in standard deviations of the innovation.
    pub cusum_threshold_sigma: f64,
    /// Time the reference must be steady (no acceleration, no turn) before estimates count (s).
    pub quiet_s: f64,
    /// Delay from a detected change to the re-plan, for the estimate to settle (s).
    pub replan_delay_s: f64,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        Self {
            use_power: true,
            use_thrust: true,
            use_dvl: true,
            rate_hz: 1.0,
            process_noise: 1e-6,
            initial_sigma_mps: 0.3,
            thrust_sigma_mps: 0.02,
            power_sigma_mps: 0.02,
            dvl_sigma_mps: 0.015,
            cusum_drift_sigma: 2.0,
            cusum_threshold_sigma: 40.0,
            quiet_s: 10.0,
            replan_delay_s: 10.0,
        }
    }
}

/// Sums over one outer-loop period.
#[derive(Clone, Copy, Debug, Default)]
struct Window {
    n: usize,
    eta: Vector6,
    nu: Vector6,
    tau: Vector6,
    power_w: f64,
    volts: f64,
    dvl: Vector3,
    dvl_n: usize,
    tangent: Vector3,
}

/// The outer loop.
pub struct OuterLoop {
    vehicle: Vehicle6,
    mission: Mission,
    planner: Arc<dyn Planner>,
    flight: InFlight,
    objective: Objective,
    settings: EstimatorSettings,
    plan_settings: Settings,
    hotel_w: f64,
    /// The filter.
    pub filter: CurrentFilter,
    cusum: Cusum,
    window: Window,
    last_update_s: f64,
    quiet_since_s: f64,
    energy_j: f64,
    schedule: PlanSchedule,
    schedule_t0_s: f64,
    rule_speed_mps: f64,
    replans: usize,
    pending_replan_s: Option<f64>,
    /// Times of detected changes (s).
    pub changes_s: Vec<f64>,
    /// Times of re-plans (s), the launch plan first.
    pub replans_s: Vec<f64>,
    /// Range the launch plan predicted (m).
    pub planned_range_m: f64,
    /// Energy the launch plan predicted it would use (J).
    pub planned_energy_j: f64,
    last_tangent: Vector3,
}

impl OuterLoop {
    /// An outer loop for `mission` (its current is the forecast) in `mode`, with the vehicle's
    /// model for the estimators. Plans at launch.
    pub fn new(
        vehicle: Vehicle6,
        mission: Mission,
        planner: Arc<dyn Planner>,
        objective: Objective,
        hotel_w: f64,
        settings: EstimatorSettings,
    ) -> Self {
        let prior = mission
            .current
            .field(&mission.path)
            .sample(&mission.path.position(0.0), 0.0, &Vector3::zeros())
            .map_or(Vector3::zeros(), |c| c.velocity_ned_mps);
        let s0 = settings.initial_sigma_mps;
        let launch = planner.plan(&mission, objective, &Settings::default());
        let (schedule, range, energy) = match &launch {
            Ok(r) => (
                PlanSchedule::new(&r.outcome.segments, 0.0),
                r.outcome.range_m,
                r.outcome.energy_used_j,
            ),
            Err(_) => (PlanSchedule::new(&[], 0.0), 0.0, 0.0),
        };
        let first_speed = schedule.water_speed_mps(0.0, 0.0);
        Self {
            filter: CurrentFilter::new(prior, s0 * s0, settings.process_noise),
            cusum: Cusum::new(settings.cusum_drift_sigma, settings.cusum_threshold_sigma),
            window: Window::default(),
            last_update_s: 0.0,
            quiet_since_s: 0.0,
            energy_j: mission.initial_energy_j,
            schedule,
            schedule_t0_s: 0.0,
            rule_speed_mps: first_speed,
            replans: 1,
            pending_replan_s: None,
            changes_s: Vec::new(),
            replans_s: vec![0.0],
            planned_range_m: range,
            planned_energy_j: energy,
            last_tangent: mission.path.tangent(0),
            // Real-time re-plans: a lighter search (no constant-speed baselines, coarser
            // steps; the launch plan had the full one).
            plan_settings: Settings {
                scan_points: 16,
                refine_maxima: 2,
                refine_iterations: 24,
                baselines: false,
                edges: 0,
                max_halvings: 0,
                options: crate::plan::propagate::Options {
                    record: true,
                    step_m: 1000.0,
                    max_step_s: 1800.0,
                },
                ..Settings::default()
            },
            vehicle,
            mission,
            flight: planner.in_flight(),
            planner,
            objective,
            settings,
            hotel_w,
        }
    }

    /// The energy the outer loop believes is left (J), from the battery sensors.
    pub fn energy_estimate_j(&self) -> f64 {
        self.energy_j
    }

    /// Re-plans the rest of the path from `s` at `t` with the present estimate (the loop does
    /// this itself after a detected change; public for benchmarks and tools).
    pub fn replan(&mut self, s: f64, t: f64) {
        self.replans += 1;
        self.replans_s.push(t);
        let Some(path) = self.mission.path.suffix(s) else {
            return;
        };
        let here = self.mission.path.position(s);
        let forecast_now = self
            .mission
            .current
            .field(&self.mission.path)
            .sample(&here, t, &Vector3::zeros())
            .map_or(Vector3::zeros(), |c| c.velocity_ned_mps);
        let bias = self.filter.estimate - forecast_now;
        let rest = Mission {
            path,
            current: self.mission.current.for_suffix(s, t).with_bias(bias),
            initial_energy_j: self.energy_j.max(self.mission.final_energy_j + 1.0),
            ..self.mission.clone()
        };
        if let Ok(r) = self
            .planner
            .plan(&rest, self.objective, &self.plan_settings)
        {
            self.schedule = PlanSchedule::new(
                &r.outcome.segments,
                self.schedule.water_speed_mps(t - self.schedule_t0_s, 0.0),
            );
            self.schedule_t0_s = t;
        }
    }

    /// One outer-loop update from the window's means.
    fn update(&mut self, t: f64, s: f64) {
        let w = self.window;
        let n = w.n as f64;
        let (eta, nu, tau) = (w.eta / n, w.nu / n, w.tau / n);
        let e = EulerTrig::new(eta[3], eta[4], eta[5]);
        let rot = rotation_body_to_ned(&e);
        let ground = rot * Vector3::new(nu[0], nu[1], nu[2]);
        let tangent = w.tangent.normalize();
        let st = self.settings;
        self.filter.predict(t - self.last_update_s);
        let mut nis = 0.0;
        let mut dof = 0.0;
        if st.use_thrust {
            let vr = thrust_relative_velocity(&self.vehicle.model, &tau, &eta);
            let z = ground - rot * vr;
            nis += self
                .filter
                .update(&z, &(Matrix3::identity() * st.thrust_sigma_mps.powi(2)));
            dof += 3.0;
        }
        if st.use_dvl && w.dvl_n > 0 {
            let z = ground - rot * (w.dvl / w.dvl_n as f64);
            nis += self
                .filter
                .update(&z, &(Matrix3::identity() * st.dvl_sigma_mps.powi(2)));
            dof += 3.0;
        }
        if st.use_power {
            let v = w.volts / n;
            let p_thr = (w.power_w / n - self.hotel_w).max(0.0);
            let u_max = self.mission.power.max_speed_mps() * 1.5;
            let u_r = power_along_speed(
                &self.vehicle.model,
                &*self.vehicle.kind,
                &eta,
                p_thr,
                v,
                u_max,
            );
            let heading = rot * Vector3::x();
            // Speed through the water along the heading; the current's component along it.
            let z = ground.dot(&heading) - u_r;
            nis += self
                .filter
                .update_scalar(z, &heading, st.power_sigma_mps.powi(2));
            dof += 1.0;
        }
        if dof > 0.0 && self.cusum.update(nis, dof) {
            self.changes_s.push(t);
            self.filter.reopen();
            self.pending_replan_s = Some(t + st.replan_delay_s);
        }
        if let InFlight::Rule(rule) = self.flight {
            let c = split(&self.filter.estimate, &tangent);
            if let Some(u) = rule(&self.mission, c) {
                self.rule_speed_mps = u;
            }
        }
        if self.pending_replan_s.is_some_and(|at| t >= at) {
            self.pending_replan_s = None;
            match self.flight {
                InFlight::Replan => self.replan(s, t),
                InFlight::Rule(_) => {
                    self.replans += 1;
                    self.replans_s.push(t);
                }
                InFlight::WaterSpeed(_) | InFlight::GroundSpeed(_) => {}
            }
        }
    }
}

impl SpeedSchedule for OuterLoop {
    fn water_speed_mps(&self, t_s: f64, s_m: f64) -> f64 {
        match self.flight {
            InFlight::WaterSpeed(u) => u,
            // The water speed that gives `g` through the estimated current (what the time
            // series reports; the reference moves at `g` itself).
            InFlight::GroundSpeed(g) => {
                split(&self.filter.estimate, &self.last_tangent).water_speed_for(g)
            }
            InFlight::Rule(_) => self.rule_speed_mps,
            InFlight::Replan => self.schedule.water_speed_mps(t_s - self.schedule_t0_s, s_m),
        }
    }

    fn ground_speed_mps(
        &self,
        t_s: f64,
        s_m: f64,
        tangent: &Vector3,
        _forecast: &Vector3,
    ) -> Option<f64> {
        if self.holds(t_s, s_m) {
            return Some(0.0);
        }
        let u = self.water_speed_mps(t_s, s_m);
        if u > self.mission.power.max_speed_mps() * (1.0 + 1e-9) {
            // A ground speed the vehicle cannot reach through the current (constant ground
            // speed mode): no headway, as the plan says.
            return None;
        }
        let c = split(&self.filter.estimate, tangent);
        match c.ground_speed(u).filter(|g| *g > 0.0) {
            Some(g) => Some(g),
            // The estimate says the scheduled speed makes no headway, but the vehicle could:
            // a re-planning mode waits on the path for the estimate and the re-plan to catch up
            // (a change of the current just met), rather than give up.
            None if matches!(self.flight, InFlight::Replan | InFlight::Rule(_))
                && c.ground_speed(self.mission.power.max_speed_mps())
                    .is_some_and(|g| g > 0.0) =>
            {
                Some(0.0)
            }
            None => None,
        }
    }

    fn holds(&self, t_s: f64, s_m: f64) -> bool {
        matches!(self.flight, InFlight::Replan)
            && self.schedule.holds(t_s - self.schedule_t0_s, s_m)
    }

    fn observe(&mut self, o: &Observation) {
        // Stored energy from the battery sensors (the loop's own estimate, step 3).
        let r = self.vehicle.battery.internal_resistance_ohm;
        self.energy_j -=
            (o.battery_v * o.battery_a + o.battery_a * o.battery_a * r + self.mission.leakage_w)
                * o.dt_s;
        self.last_tangent = o.tangent;
        let steady = o.ref_accel_mps2.abs() < 2e-3 && o.ref_heading_rate_rad_s.abs() < 1e-3;
        if !steady {
            self.quiet_since_s = o.t_s;
            self.window = Window::default();
        } else if o.t_s - self.quiet_since_s >= self.settings.quiet_s {
            let w = &mut self.window;
            w.n += 1;
            w.eta += o.eta;
            w.nu += o.nu;
            w.tau += o.tau;
            w.power_w += o.battery_v * o.battery_a;
            w.volts += o.battery_v;
            w.tangent += o.tangent;
            if let Some(d) = o.dvl_water_body {
                w.dvl += d;
                w.dvl_n += 1;
            }
        }
        if o.t_s - self.last_update_s >= 1.0 / self.settings.rate_hz {
            if self.window.n > 0 {
                self.update(o.t_s, o.s_ref_m);
            }
            self.last_update_s = o.t_s;
            self.window = Window::default();
        }
    }

    fn estimate(&self) -> Option<(Vector3, f64)> {
        Some((self.filter.estimate, self.filter.sigma_mps()))
    }

    fn replans(&self) -> usize {
        self.replans
    }
}
