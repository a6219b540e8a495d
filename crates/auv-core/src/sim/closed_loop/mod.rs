//! The closed loop of the paper's Fig. 1 on a fully actuated vehicle: the true current acts on
//! the 6-DOF plant (integrated by RK4 at `dt`); at the control rate (default 50 Hz, zero-order
//! hold) the reference generator advances the timing law towards the scheduled speed, the
//! tracking controller computes `tau`, the allocator spreads it over the thrusters within
//! their limits at the present battery voltage, the thrusters draw their current, and the
//! battery and the ledger book the energy. The run stops at the end of the path, at
//! `E_b <= E_e`, or on a fault, and says which.

//!
//! Split by concern: [`config`] (settings and energy), [`schedule`] (speed schedules),
//! [`sensors`] (what the outer loop observes), [`metrics`] (samples and the summary); the
//! loop itself, [`Simulation`], is here.

pub mod config;
pub mod metrics;
pub mod schedule;
pub mod sensors;

pub use config::{EnergySetup, LoopConfig};
pub use metrics::{Sample, Summary};
pub use schedule::{ConstantSpeed, PlanSchedule, SpeedSchedule, HOLD_GROUND_SPEED_MPS};
pub use sensors::{Observation, SensorNoise};

use super::kind::{Commands, Controller, Memo, VehicleKind};
use super::{Plant, PlantError};
use crate::control::reference::{reference, SmoothPath, TimingLaw};
use crate::current::CurrentField;
use crate::energy::{Battery, BatteryParams, Ledger, Transient, TransientDetector};
use crate::frames::{rotation_body_to_ned, EulerTrig};
use crate::integrate::{rk4_step, StepError};
use crate::vehicle::{stack, VehicleModel};
use crate::{Vector12, Vector3, Vector6};

/// Everything physical about the vehicle.
#[derive(Clone, Debug)]
pub struct Vehicle6 {
    /// Rigid body and hydrodynamics.
    pub model: VehicleModel,
    /// Its kind: controller, actuators and their electrical current (see [`super::kind`]).
    pub kind: std::sync::Arc<dyn VehicleKind>,
    /// The battery.
    pub battery: BatteryParams,
}

/// Why a closed-loop run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopStop {
    /// The reference reached the end of the path.
    EndOfPath,
    /// The battery reached its reserve.
    Battery,
    /// The current is too strong to make headway at the scheduled speed.
    NoHeadway,
    /// The thrusters stayed saturated too long (a path too sharp, a current too strong).
    Saturation,
    /// The vehicle fell too far from its reference.
    TrackingLost,
    /// Pitch reached +-90 deg.
    EulerSingularity,
    /// The state became non-finite.
    NonFinite,
    /// The state left what is physical (speeds, position or battery energy beyond any
    /// vehicle's, see [`PHYSICAL_LIMITS`]): the integration diverged.
    Diverged,
    /// No current data where the vehicle is.
    CurrentData,
    /// The longest run allowed.
    Timeout,
}

/// Bounds on the simulated state that no vehicle reaches: beyond them the run has diverged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicalLimits {
    /// Linear speed over ground (m/s).
    pub speed_mps: f64,
    /// Angular rate (rad/s).
    pub rate_rad_s: f64,
    /// Distance from the path's start (m).
    pub distance_m: f64,
}

/// The bounds the closed loop checks at every tick.
pub const PHYSICAL_LIMITS: PhysicalLimits = PhysicalLimits {
    speed_mps: 20.0,
    rate_rad_s: 20.0,
    distance_m: 2e7,
};

impl LoopStop {
    /// Whether the run failed numerically (its numbers are not a result): a non-finite or
    /// diverged state, the Euler-angle singularity, or no current data where the vehicle went.
    pub fn is_failure(&self) -> bool {
        matches!(
            self,
            Self::NonFinite | Self::Diverged | Self::EulerSingularity | Self::CurrentData
        )
    }

    /// The name used in `summary.json`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::EndOfPath => "end_of_path",
            Self::Battery => "battery",
            Self::NoHeadway => "no_headway",
            Self::Saturation => "saturation",
            Self::TrackingLost => "tracking_lost",
            Self::EulerSingularity => "euler_singularity",
            Self::NonFinite => "non_finite_state",
            Self::Diverged => "diverged",
            Self::CurrentData => "no_current_data",
            Self::Timeout => "timeout",
        }
    }
}

/// Relative velocity `nu_r` of state `x` in `current` at `t`, the sines and cosines `e` of its
/// attitude known.
#[inline]
pub(crate) fn relative_velocity_with<C: CurrentField + ?Sized>(
    e: &EulerTrig,
    x: &Vector12,
    current: &C,
    t: f64,
) -> Result<Vector6, PlantError> {
    let r = rotation_body_to_ned(e);
    let nu = x.fixed_rows::<6>(6).into_owned();
    let c = current.sample(&Vector3::new(x[0], x[1], x[2]), t, &Vector3::zeros())?;
    Ok(nu - stack(&(r.transpose() * c.velocity_ned_mps), &Vector3::zeros()))
}

/// What a closed-loop run flies: the vehicle, the water it meets, the current its schedule
/// believes in, the path, its energy and the loop's settings.
#[derive(Clone, Copy)]
pub struct Loop<'a, C: ?Sized, F: ?Sized> {
    /// The vehicle.
    pub vehicle: &'a Vehicle6,
    /// The true current.
    pub current: &'a C,
    /// The current given to the schedule as known (the forecast).
    pub forecast: &'a F,
    /// The smoothed path.
    pub path: &'a SmoothPath,
    /// Energy at launch, reserve, hotel load and leakage.
    pub energy: EnergySetup,
    /// Steps, rates, gains, limits, sensors.
    pub config: LoopConfig,
}

/// Receives the loop's output samples (every `ticks_per_sample` ticks); any `FnMut(&Sample)`
/// is one.
pub trait Observer {
    /// A sample.
    fn sample(&mut self, s: &Sample);
}

impl<T: FnMut(&Sample)> Observer for T {
    fn sample(&mut self, s: &Sample) {
        self(s)
    }
}

/// A closed-loop run that can be stepped one control tick at a time ([`Simulation::step`],
/// with the termination checked first, as argmin's solvers do) or run to the end
/// ([`Simulation::run`]). It starts at the path's start, at rest, heading along it.
///
/// ```
/// use auv_core::control::reference::SmoothPath;
/// use auv_core::current::Uniform;
/// use auv_core::sim::closed_loop::{ConstantSpeed, EnergySetup, Loop, LoopConfig, LoopStop, Simulation};
/// use auv_core::sim::presets::bluerov2_heavy;
/// use auv_core::Vector3;
///
/// let vehicle = bluerov2_heavy();
/// let path = SmoothPath::new(&[Vector3::new(0.0, 0.0, 2.0), Vector3::new(30.0, 0.0, 2.0)], 5.0)?;
/// let water = Uniform::new(Vector3::new(0.1, 0.0, 0.0));
/// let energy = EnergySetup { initial_energy_j: 5e5, final_energy_j: 1e5, hotel_w: 20.0, leakage_w: 0.0 };
/// let mut schedule = ConstantSpeed(0.5);
/// let mut sim = Simulation::new(
///     Loop { vehicle: &vehicle, current: &water, forecast: &water, path: &path, energy, config: LoopConfig::default() },
///     &mut schedule,
/// );
/// let mut samples = 0;
/// // Ten seconds, tick by tick: the state can be read between ticks.
/// for _ in 0..500 {
///     assert_eq!(sim.step(&mut |_: &_| samples += 1), None);
/// }
/// assert!(sim.time_s() >= 10.0 - 1e-9 && sim.state()[0] > 0.5);
/// // Then to the end.
/// let summary = sim.run(&mut |_: &_| {});
/// assert_eq!(summary.stop_reason, LoopStop::EndOfPath);
/// assert_eq!(samples, 10);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Simulation<'a, C: ?Sized, F: ?Sized, S> {
    parts: Loop<'a, C, F>,
    schedule: &'a mut S,
    tick_s: f64,
    start_m: Vector3,
    full_j: f64,
    x: Vector12,
    law: TimingLaw,
    controller: Box<dyn Controller>,
    battery: Battery,
    ledger: Ledger,
    detector: TransientDetector,
    transients: Vec<Transient>,
    tracking: metrics::Tracking,
    sat_time_s: f64,
    sat_run_s: f64,
    saturated: bool,
    fault: Option<String>,
    tick: usize,
    rng: crate::estimate::Rng,
    stop: Option<LoopStop>,
    /// The sines and cosines of the last attitude evaluated, for the next use of the same.
    trig: Option<super::KeptTrig>,
    /// The actuators' states, for a kind whose actuators have dynamics (see
    /// [`super::kind::ActuatedBody`]); zero otherwise.
    actuators: Commands,
    /// Distance from a blend before a straight counts as settled (m).
    settling_m: f64,
}

/// Transients (eq. 22) the loop keeps room for at launch.
const TRANSIENTS_RESERVED: usize = 256;

/// Time after launch before the cross-track error on straight legs counts (s).
const SETTLE_S: f64 = 120.0;

impl<'a, C, F, S> Simulation<'a, C, F, S>
where
    C: CurrentField + ?Sized,
    F: CurrentField + ?Sized,
    S: SpeedSchedule,
{
    /// A run of `parts` following `schedule`, at its first tick.
    pub fn new(parts: Loop<'a, C, F>, schedule: &'a mut S) -> Self {
        let cfg = &parts.config;
        let start = parts.path.at(0.0);
        let mut x = Vector12::zeros();
        let p0 = start.position_m + cfg.initial_offset_m;
        let psi0 = cfg.fixed_heading_rad.unwrap_or(start.heading_rad);
        x[0] = p0.x;
        x[1] = p0.y;
        x[2] = p0.z;
        x[5] = psi0;
        let mut law = TimingLaw::at_rest(cfg.timing_bandwidth_rad_s);
        let mut actuators = Commands::zeros();
        // A vehicle that cannot steer from rest is launched underway: at the scheduled water
        // speed along its heading, carried by the water, the reference moving at the ground
        // speed that gives along the path.
        let u0 = schedule.water_speed_mps(0.0, 0.0);
        if let Some(a) = parts.vehicle.kind.launch_actuators(u0) {
            let u = u0.max(parts.vehicle.kind.min_water_speed_mps());
            let c = parts
                .current
                .sample(&p0, 0.0, &Vector3::zeros())
                .map_or(Vector3::zeros(), |c| c.velocity_ned_mps);
            let e = EulerTrig::new(0.0, 0.0, psi0);
            let v = rotation_body_to_ned(&e).transpose() * c + Vector3::new(u, 0.0, 0.0);
            x[6] = v.x;
            x[7] = v.y;
            x[8] = v.z;
            actuators = a;
            let forecast = parts
                .forecast
                .sample(&start.position_m, 0.0, &Vector3::zeros())
                .map_or(Vector3::zeros(), |c| c.velocity_ned_mps);
            law.speed_mps = schedule
                .ground_speed_mps(0.0, 0.0, &start.tangent, &forecast)
                .unwrap_or(0.0)
                .max(0.0);
        }
        Self {
            tick_s: cfg.dt_s * cfg.steps_per_tick as f64,
            start_m: start.position_m,
            full_j: parts.vehicle.battery.full_energy_j(),
            x,
            law,
            controller: parts.vehicle.kind.controller(&cfg.gains),
            battery: Battery::with_energy(
                parts.vehicle.battery.clone(),
                parts.energy.initial_energy_j,
            ),
            ledger: Ledger::default(),
            detector: TransientDetector::new(),
            // Room for the transients of a long mission, so that booking one does not
            // allocate inside a tick (beyond it, the vector grows as vectors do).
            transients: Vec::with_capacity(TRANSIENTS_RESERVED),
            tracking: metrics::Tracking::default(),
            sat_time_s: 0.0,
            sat_run_s: 0.0,
            saturated: false,
            fault: None,
            tick: 0,
            rng: crate::estimate::Rng::new(cfg.sensors.seed),
            stop: None,
            trig: None,
            actuators,
            settling_m: parts.vehicle.kind.settling_m(),
            parts,
            schedule,
        }
    }

    /// The speed schedule, to change between ticks (a speed commanded from outside the loop,
    /// as an autopilot's DO_CHANGE_SPEED: `sim.schedule_mut().0 = 0.8` for a
    /// [`ConstantSpeed`]).
    pub fn schedule_mut(&mut self) -> &mut S {
        self.schedule
    }

    /// The run continued from state `x` (`[eta; nu]`, nu over ground) and actuator states
    /// `actuators` instead of at rest at the path's start: a vehicle that leaves one path for
    /// another (a return home) carries on from where it was; the reference starts at the new
    /// path's start.
    pub fn from_state(mut self, x: Vector12, actuators: Commands) -> Self {
        self.x = x;
        self.actuators = actuators;
        self.trig = None;
        self
    }

    /// Mission time of the next tick (s).
    pub fn time_s(&self) -> f64 {
        self.tick as f64 * self.tick_s
    }

    /// The state `[eta; nu]` (nu over ground).
    pub fn state(&self) -> &Vector12 {
        &self.x
    }

    /// The actuators' states (for a torpedo: rudder and stern-plane angles in rad, propeller
    /// speed in rpm; zero for a kind whose actuators act at once).
    pub fn actuators(&self) -> &Commands {
        &self.actuators
    }

    /// The stored energy (J).
    pub fn energy_j(&self) -> f64 {
        self.battery.energy_j
    }

    /// The reference's arc length (m).
    pub fn reference_m(&self) -> f64 {
        self.law.s_m
    }

    /// Whether the run is over before the next tick, and why: the longest run, the end of
    /// the path, the battery at its reserve, or the stop of an earlier tick.
    pub fn terminated(&self) -> Option<LoopStop> {
        if self.stop.is_some() {
            return self.stop;
        }
        if self.time_s() >= self.parts.config.max_duration_s {
            Some(LoopStop::Timeout)
        } else if self.law.s_m >= self.parts.path.length_m() {
            Some(LoopStop::EndOfPath)
        } else if self.battery.energy_j <= self.parts.energy.final_energy_j {
            Some(LoopStop::Battery)
        } else {
            None
        }
    }

    /// One control tick, unless the run is over: returns `None` while it goes on, and the stop
    /// once it is over (then every further call returns it again).
    pub fn step(&mut self, observer: &mut impl Observer) -> Option<LoopStop> {
        if let Some(stop) = self.terminated() {
            self.stop = Some(stop);
            return self.stop;
        }
        match self.tick_once(observer) {
            Ok(()) => None,
            Err(stop) => {
                self.stop = Some(stop);
                self.stop
            }
        }
    }

    /// Runs to the end and summarizes.
    pub fn run(mut self, observer: &mut impl Observer) -> Summary {
        while self.step(observer).is_none() {}
        self.summary()
    }

    /// What the run achieved so far.
    pub fn summary(&self) -> Summary {
        let duration = self.time_s();
        let used = self.parts.energy.initial_energy_j - self.battery.energy_j;
        let x = &self.x;
        let final_estimate = self.schedule.estimate().map(|(e, _)| {
            let truth = self
                .parts
                .current
                .sample(&Vector3::new(x[0], x[1], x[2]), duration, &Vector3::zeros())
                .map_or(e, |c| c.velocity_ned_mps);
            (e, (e - truth).norm())
        });
        let t = &self.tracking;
        Summary {
            distance_m: self.law.s_m.min(self.parts.path.length_m()),
            duration_s: duration,
            energy_used_j: used,
            stop_reason: self.stop.unwrap_or(LoopStop::Timeout),
            fault: self.fault.clone(),
            max_cross_track_m: t.max_m,
            rms_cross_track_m: t.rms_m(),
            max_cross_track_straight_m: t.max_straight_m,
            saturation_s: self.sat_time_s,
            ledger: self.ledger,
            transients: self.transients.clone(),
            mean_power_w: if duration > 0.0 { used / duration } else { 0.0 },
            final_estimate,
            replans: self.schedule.replans(),
        }
    }

    /// Stops with `stop`, saying why.
    fn fail(&mut self, stop: LoopStop, why: String) -> LoopStop {
        self.fault = Some(why);
        stop
    }

    fn tick_once(&mut self, observer: &mut impl Observer) -> Result<(), LoopStop> {
        let Loop {
            vehicle,
            current,
            forecast,
            path,
            energy,
            config: cfg,
        } = self.parts;
        let model = &vehicle.model;
        let tick_s = self.tick_s;
        let t = self.time_s();
        let (mut r, pt) = reference(path, &self.law);
        if let Some(h) = cfg.fixed_heading_rad {
            // Told otherwise: hold a heading, whatever the path's direction.
            r.eta[5] = h;
            r.eta_dot[5] = 0.0;
            r.eta_ddot[5] = 0.0;
        }
        // Target ground speed: the scheduled water speed through the current the schedule
        // believes in (zero water speed: hold station).
        let s_m = self.law.s_m;
        let u = self.schedule.water_speed_mps(t, s_m);
        let target = match forecast.sample(&pt.position_m, t, &Vector3::zeros()) {
            Ok(c) => self
                .schedule
                .ground_speed_mps(t, s_m, &pt.tangent, &c.velocity_ned_mps),
            Err(e) => return Err(self.fail(LoopStop::CurrentData, e.to_string())),
        };
        let Some(target) = target else {
            return Err(LoopStop::NoHeadway);
        };
        let x = self.x;
        let eta = x.fixed_rows::<6>(0).into_owned();
        let nu = x.fixed_rows::<6>(6).into_owned();
        if cfg.feed_forward_estimate {
            if let Some((e, _)) = self.schedule.estimate() {
                self.controller.set_current_estimate(e);
            }
        }
        let trig = super::trig_of(self.trig, &x);
        self.trig = Some(([x[3], x[4], x[5]], trig));
        let input = crate::control::ControlInput {
            model,
            attitude: &trig,
            eta: &eta,
            nu: &nu,
            reference: &r,
            path_point: &pt,
            dt_s: tick_s,
            integrate: !self.saturated,
        };
        let demand = match self.controller.update(&input) {
            Ok(c) => c,
            Err(e) => return Err(self.fail(LoopStop::EulerSingularity, e.to_string())),
        };
        if let Some(i) = demand.iter().position(|v| !v.is_finite()) {
            let why = format!(
                "the controller's command tau[{i}] = {} is not a number (gains or vehicle parameters beyond what can be computed)",
                demand[i]
            );
            return Err(self.fail(LoopStop::NonFinite, why));
        }
        let mut alloc = vehicle.kind.allocate(&demand, &nu, self.battery.terminal_v);
        self.saturated = alloc.saturated;
        let el = if let Some(body) = vehicle.kind.body() {
            // The kind integrates its own body (actuator lags, flow-dependent forces); the
            // drive draws the shaft power it measured over the tick.
            let water = |p: &Vector3, ts: f64| {
                current
                    .sample(p, ts, &Vector3::zeros())
                    .map(|c| c.velocity_ned_mps)
            };
            let tick = match body.integrate(
                &mut self.x,
                &mut self.actuators,
                &alloc.commands,
                &water,
                t,
                cfg.dt_s,
                cfg.steps_per_tick,
            ) {
                Ok(tick) => tick,
                Err(e) => return Err(self.fail(step_stop(&e), e.to_string())),
            };
            alloc.tau = tick.tau;
            let shaft_w = tick.mechanical_j / tick_s;
            let el = self
                .battery
                .solve(energy.hotel_w, |v| body.drive_current_a(shaft_w, v));
            self.battery.drain(
                &el,
                energy.hotel_w,
                energy.leakage_w,
                tick.mechanical_j,
                tick_s,
                &mut self.ledger,
            );
            self.trig = None;
            el
        } else {
            let memo = Memo::default();
            let el = self
                .battery
                .solve(energy.hotel_w, |v| vehicle.kind.current_a(&alloc, v, &memo));
            // Integrate the plant over the tick, the mechanical power by the trapezoidal rule.
            let plant = Plant::with_trig(model, current, alloc.tau, self.trig);
            let mut mech = 0.0;
            let mut p_prev = match relative_velocity_with(&plant.trig(&self.x), &self.x, current, t)
            {
                Ok(nr) => alloc.tau.dot(&nr),
                Err(e) => return Err(self.fail(LoopStop::CurrentData, e.to_string())),
            };
            for k in 0..cfg.steps_per_tick {
                let ts = t + k as f64 * cfg.dt_s;
                if let Err(e) = rk4_step(&plant, ts, &mut self.x, cfg.dt_s) {
                    return Err(self.fail(step_stop(&e), e.to_string()));
                }
                let p_next =
                    relative_velocity_with(&plant.trig(&self.x), &self.x, current, ts + cfg.dt_s)
                        .map_or(p_prev, |nr| alloc.tau.dot(&nr));
                mech += 0.5 * (p_prev + p_next) * cfg.dt_s;
                p_prev = p_next;
            }
            self.battery.drain(
                &el,
                energy.hotel_w,
                energy.leakage_w,
                mech,
                tick_s,
                &mut self.ledger,
            );
            self.trig = plant.kept_trig();
            el
        };
        if let Some(ev) = self
            .detector
            .update(t, el.terminal_v * el.thrusters_a, tick_s)
        {
            self.transients.push(ev);
        }
        let trig_end = super::trig_of(self.trig, &self.x);
        // The outer loop sees the sensors (when there is one).
        if self.schedule.observes() {
            let obs = sensors::observe(
                &mut self.rng,
                &trig_end,
                &cfg.sensors,
                &self.x,
                current,
                t + tick_s,
                tick_s,
                &alloc.tau,
                &el,
                &self.law,
                &pt,
            );
            self.schedule.observe(&obs);
        }
        // Tracking errors against the reference point.
        let e_pos = Vector3::new(eta[0], eta[1], eta[2]) - pt.position_m;
        let along = e_pos.dot(&pt.tangent);
        let ct = (e_pos - pt.tangent * along).norm();
        self.tracking.add(
            ct,
            t > SETTLE_S && path.is_straight(self.law.s_m, self.settling_m),
        );
        if self.saturated {
            self.sat_time_s += tick_s;
            self.sat_run_s += tick_s;
        } else {
            self.sat_run_s = 0.0;
        }
        if self.tick % cfg.ticks_per_sample.max(1) == 0 {
            observer.sample(&Sample {
                t_s: t,
                x: self.x,
                eta_ref: r.eta,
                s_ref_m: self.law.s_m,
                speed_ref_mps: self.law.speed_mps,
                water_speed_mps: u,
                cross_track_m: ct,
                along_track_m: along,
                on_straight: pt.on_straight,
                tau: alloc.tau,
                saturated: self.saturated,
                electrical: el,
                energy_j: self.battery.energy_j,
                ledger: self.ledger,
                estimate: self.schedule.estimate(),
                replans: self.schedule.replans(),
                actuators: self.actuators,
            });
        }
        if let Some(why) = unphysical(&self.x, self.start_m, self.battery.energy_j, self.full_j) {
            let why = format!("at t = {:.2} s: {why}", t + tick_s);
            return Err(self.fail(LoopStop::Diverged, why));
        }
        if self.sat_run_s > cfg.saturation_limit_s {
            let why = format!("thrusters saturated for {:.1} s", self.sat_run_s);
            return Err(self.fail(LoopStop::Saturation, why));
        }
        if e_pos.norm() > cfg.max_position_error_m {
            let why = format!("position error {:.2} m", e_pos.norm());
            return Err(self.fail(LoopStop::TrackingLost, why));
        }
        self.law.step(target, tick_s);
        self.tick += 1;
        Ok(())
    }
}

/// The stop for a failed integration step.
fn step_stop(e: &StepError<PlantError>) -> LoopStop {
    match e {
        StepError::NonFinite { .. } => LoopStop::NonFinite,
        StepError::Model {
            source: PlantError::Euler(_),
            ..
        } => LoopStop::EulerSingularity,
        StepError::Model {
            source: PlantError::Current(_),
            ..
        } => LoopStop::CurrentData,
    }
}

/// Why the state `x` (and the battery's `energy_j` of a battery holding `full_j`) is not
/// physical, if it is not.
fn unphysical(x: &Vector12, start: Vector3, energy_j: f64, full_j: f64) -> Option<String> {
    let l = PHYSICAL_LIMITS;
    let v = Vector3::new(x[6], x[7], x[8]).norm();
    let w = Vector3::new(x[9], x[10], x[11]).norm();
    let d = (Vector3::new(x[0], x[1], x[2]) - start).norm();
    if v.is_nan() || v > l.speed_mps {
        Some(format!(
            "speed {v:.3e} m/s is beyond {} m/s (the integration diverged: a smaller dt_s?)",
            l.speed_mps
        ))
    } else if w.is_nan() || w > l.rate_rad_s {
        Some(format!(
            "angular rate {w:.3e} rad/s is beyond {} rad/s (the integration diverged: a smaller dt_s?)",
            l.rate_rad_s
        ))
    } else if d.is_nan() || d > l.distance_m {
        Some(format!(
            "{d:.3e} m from the start is beyond {} m",
            l.distance_m
        ))
    } else if !(energy_j <= full_j * (1.0 + 1e-9) && energy_j >= -full_j) {
        Some(format!(
            "battery energy {energy_j:.3e} J is outside 0..{full_j:.3e} J by more than a battery"
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unphysical_state_is_named_and_a_failure() {
        let start = Vector3::zeros();
        let mut x = Vector12::zeros();
        assert!(unphysical(&x, start, 5e5, 9e5).is_none());
        x[6] = 4.2e20;
        assert!(unphysical(&x, start, 5e5, 9e5).unwrap().contains("speed"));
        x[6] = f64::NAN;
        assert!(unphysical(&x, start, 5e5, 9e5).is_some());
        x[6] = 0.0;
        x[11] = 50.0;
        assert!(unphysical(&x, start, 5e5, 9e5)
            .unwrap()
            .contains("angular rate"));
        x[11] = 0.0;
        x[0] = -4.2e20;
        assert!(unphysical(&x, start, 5e5, 9e5)
            .unwrap()
            .contains("from the start"));
        x[0] = 0.0;
        assert!(unphysical(&x, start, -1e7, 9e5)
            .unwrap()
            .contains("battery"));
        assert!(unphysical(&x, start, 2e6, 9e5).unwrap().contains("battery"));
        assert!(LoopStop::Diverged.is_failure() && LoopStop::NonFinite.is_failure());
        assert!(!LoopStop::NoHeadway.is_failure() && !LoopStop::Saturation.is_failure());
    }
}
