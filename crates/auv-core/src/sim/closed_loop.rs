//! The closed loop of the paper's Fig. 1 on a fully actuated vehicle: the true current acts on
//! the 6-DOF plant (integrated by RK4 at `dt`); at the control rate (default 50 Hz, zero-order
//! hold) the reference generator advances the timing law towards the scheduled speed, the
//! tracking controller computes `tau`, the allocator spreads it over the thrusters within
//! their limits at the present battery voltage, the thrusters draw their current, and the
//! battery and the ledger book the energy. The run stops at the end of the path, at
//! `E_b <= E_e`, or on a fault, and says which.

use super::{Plant, PlantError};
use crate::control::allocation::{Allocator, Forces, N_THRUSTERS};
use crate::control::reference::{reference, SmoothPath, TimingLaw};
use crate::control::thruster::ThrusterModel;
use crate::control::tracking::{Gains, Tracker};
use crate::current::CurrentField;
use crate::energy::{Battery, BatteryParams, Electrical, Ledger, Transient, TransientDetector};
use crate::frames::{rotation_body_to_ned, EulerTrig};
use crate::integrate::{rk4_step, StepError};
use crate::plan::along::split;
use crate::vehicle::{stack, VehicleModel};
use crate::{Vector12, Vector3, Vector6};

/// Everything physical about the vehicle.
#[derive(Clone, Debug)]
pub struct Vehicle6 {
    /// Rigid body and hydrodynamics.
    pub model: VehicleModel,
    /// Thruster layout.
    pub allocator: Allocator,
    /// Thrust to current.
    pub thruster: ThrusterModel,
    /// The battery.
    pub battery: BatteryParams,
}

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
    pub timing_omega_rad_s: f64,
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
            timing_omega_rad_s: 0.2,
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

/// What the sensors tell the outer loop at a control tick (noisy, quantized).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Mission time (s).
    pub t_s: f64,
    /// Control period (s).
    pub dt_s: f64,
    /// Reference arc length (m).
    pub s_ref_m: f64,
    /// Reference acceleration along the path (m/s^2).
    pub ref_accel_mps2: f64,
    /// Reference heading rate (rad/s).
    pub ref_heading_rate_rad_s: f64,
    /// Path tangent at the reference.
    pub tangent: Vector3,
    /// Navigation: pose.
    pub eta: Vector6,
    /// Navigation: body velocity over ground.
    pub nu: Vector6,
    /// Force and moment applied (known to the controller).
    pub tau: Vector6,
    /// Battery voltage sensor (V).
    pub battery_v: f64,
    /// Battery current sensor (A).
    pub battery_a: f64,
    /// DVL water-track velocity, body frame (m/s), when the vehicle has one.
    pub dvl_water_body: Option<Vector3>,
}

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
    /// The current estimate (NED, m/s) and its one-sigma uncertainty, if it keeps one.
    fn estimate(&self) -> Option<(Vector3, f64)> {
        None
    }
    /// How many times it has re-planned.
    fn replans(&self) -> usize {
        0
    }
}

/// Sensor noise for the outer loop's observations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Seed of the noise.
    pub seed: u64,
    /// Battery voltage noise (V, one sigma) and quantum (V).
    pub voltage_sigma_v: f64,
    /// Battery voltage quantization step (V).
    pub voltage_step_v: f64,
    /// Battery current noise (A) and quantum (A).
    pub current_sigma_a: f64,
    /// Battery current quantization step (A).
    pub current_step_a: f64,
    /// Position noise (m).
    pub position_sigma_m: f64,
    /// Attitude noise (rad).
    pub attitude_sigma_rad: f64,
    /// Velocity-over-ground noise (m/s).
    pub velocity_sigma_mps: f64,
    /// DVL water-track noise (m/s); `None`: no DVL.
    pub dvl_sigma_mps: Option<f64>,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            seed: 1,
            voltage_sigma_v: 0.02,
            voltage_step_v: 0.01,
            current_sigma_a: 0.05,
            current_step_a: 0.01,
            position_sigma_m: 0.1,
            attitude_sigma_rad: 0.002,
            velocity_sigma_mps: 0.005,
            dvl_sigma_mps: Some(0.01),
        }
    }
}

/// One water speed throughout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantSpeed(pub f64);

impl SpeedSchedule for ConstantSpeed {
    fn water_speed_mps(&self, _: f64, _: f64) -> f64 {
        self.0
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

/// One output sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t_s: f64,
    /// State `[eta; nu]` (nu over ground).
    pub x: Vector12,
    /// Reference pose.
    pub eta_ref: Vector6,
    /// Reference arc length (m) and speed (m/s).
    pub s_ref_m: f64,
    /// Reference speed over ground along the path (m/s).
    pub speed_ref_mps: f64,
    /// Scheduled water speed (m/s).
    pub water_speed_mps: f64,
    /// Cross-track error (m).
    pub cross_track_m: f64,
    /// Along-track error (m, positive ahead of the reference).
    pub along_track_m: f64,
    /// Whether the reference is on a straight leg.
    pub on_straight: bool,
    /// Force and moment applied.
    pub tau: Vector6,
    /// Whether the thrusters were saturated.
    pub saturated: bool,
    /// Battery electrical state.
    pub electrical: Electrical,
    /// Stored energy (J).
    pub energy_j: f64,
    /// The ledger so far.
    pub ledger: Ledger,
    /// The outer loop's current estimate and its one-sigma uncertainty.
    pub estimate: Option<(Vector3, f64)>,
    /// Re-plans so far.
    pub replans: usize,
}

/// What a run achieved.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Arc length reached by the reference (m).
    pub distance_m: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// `E_0 - E_b` (J).
    pub energy_used_j: f64,
    /// Why it stopped.
    pub stop_reason: LoopStop,
    /// A message for faults.
    pub fault: Option<String>,
    /// Largest cross-track error (m).
    pub max_cross_track_m: f64,
    /// RMS cross-track error (m).
    pub rms_cross_track_m: f64,
    /// Largest cross-track error on straight legs after the first `settle_s` (m).
    pub max_cross_track_straight_m: f64,
    /// Time with saturated thrusters (s).
    pub saturation_s: f64,
    /// Where the energy went.
    pub ledger: Ledger,
    /// Transients (eq. 22).
    pub transients: Vec<Transient>,
    /// Mean total electrical power (W).
    pub mean_power_w: f64,
    /// The outer loop's last estimate and its error against the true current where the
    /// vehicle ended (m/s).
    pub final_estimate: Option<(Vector3, f64)>,
    /// Re-plans.
    pub replans: usize,
}

/// Relative velocity `nu_r` of state `x` in `current` at `t`.
fn relative_velocity<C: CurrentField + ?Sized>(
    x: &Vector12,
    current: &C,
    t: f64,
) -> Result<Vector6, PlantError> {
    let e = EulerTrig::new(x[3], x[4], x[5]);
    let r = rotation_body_to_ned(&e);
    let nu = x.fixed_rows::<6>(6).into_owned();
    let c = current.sample(&Vector3::new(x[0], x[1], x[2]), t, &Vector3::zeros())?;
    Ok(nu - stack(&(r.transpose() * c.velocity_ned_mps), &Vector3::zeros()))
}

/// Runs the closed loop along `path` from its start, at rest, heading along it.
#[allow(clippy::too_many_arguments)]
pub fn run_closed_loop<C: CurrentField + ?Sized, S: SpeedSchedule, F: CurrentField + ?Sized>(
    vehicle: &Vehicle6,
    current: &C,
    forecast: &F,
    path: &SmoothPath,
    schedule: &mut S,
    energy: &EnergySetup,
    cfg: &LoopConfig,
    mut on_sample: impl FnMut(&Sample),
) -> Summary {
    let model = &vehicle.model;
    let tick_s = cfg.dt_s * cfg.steps_per_tick as f64;
    let start = path.at(0.0);
    let mut x = Vector12::zeros();
    let p0 = start.position_m + cfg.initial_offset_m;
    let psi0 = cfg.fixed_heading_rad.unwrap_or(start.heading_rad);
    x[0] = p0.x;
    x[1] = p0.y;
    x[2] = p0.z;
    x[5] = psi0;
    let mut law = TimingLaw::at_rest(cfg.timing_omega_rad_s);
    let mut tracker = Tracker::new(cfg.gains);
    let mut battery = Battery::with_energy(vehicle.battery.clone(), energy.initial_energy_j);
    let full_j = vehicle.battery.full_energy_j();
    let mut ledger = Ledger::default();
    let mut detector = TransientDetector::new();
    let mut transients = Vec::new();
    let (mut ct_max, mut ct_sq, mut ct_n, mut ct_straight) = (0.0f64, 0.0f64, 0usize, 0.0f64);
    let (mut sat_time, mut sat_run) = (0.0, 0.0);
    let mut saturated = false;
    let mut fault = None;
    let settle_s = 120.0;
    let mut tick = 0usize;
    let mut rng = crate::estimate::Rng::new(cfg.sensors.seed);
    let stop = loop {
        let t = tick as f64 * tick_s;
        if t >= cfg.max_duration_s {
            break LoopStop::Timeout;
        }
        if law.s_m >= path.length_m() {
            break LoopStop::EndOfPath;
        }
        if battery.energy_j <= energy.final_energy_j {
            break LoopStop::Battery;
        }
        let (mut r, pt) = reference(path, &law);
        if let Some(h) = cfg.fixed_heading_rad {
            // Told otherwise: hold a heading, whatever the path's direction.
            r.eta[5] = h;
            r.eta_dot[5] = 0.0;
            r.eta_ddot[5] = 0.0;
        }
        // Target ground speed: the scheduled water speed through the current the schedule
        // believes in (zero water speed: hold station).
        let u = schedule.water_speed_mps(t, law.s_m);
        let target = match forecast.sample(&pt.position_m, t, &Vector3::zeros()) {
            Ok(c) => schedule.ground_speed_mps(t, law.s_m, &pt.tangent, &c.velocity_ned_mps),
            Err(e) => {
                fault = Some(e.to_string());
                break LoopStop::CurrentData;
            }
        };
        let Some(target) = target else {
            break LoopStop::NoHeadway;
        };
        let eta = x.fixed_rows::<6>(0).into_owned();
        let nu = x.fixed_rows::<6>(6).into_owned();
        if cfg.feed_forward_estimate {
            if let Some((e, _)) = schedule.estimate() {
                tracker.current_estimate_ned_mps = e;
            }
        }
        let cmd = match tracker.update(model, &eta, &nu, &r, tick_s, !saturated) {
            Ok(c) => c,
            Err(e) => {
                fault = Some(e.to_string());
                break LoopStop::EulerSingularity;
            }
        };
        if let Some(i) = cmd.tau.iter().position(|v| !v.is_finite()) {
            fault = Some(format!(
                "the controller's command tau[{i}] = {} is not a number (gains or vehicle parameters beyond what can be computed)",
                cmd.tau[i]
            ));
            break LoopStop::NonFinite;
        }
        let (fwd, rev) = vehicle.thruster.max_thrust_n(battery.terminal_v);
        let alloc =
            vehicle
                .allocator
                .allocate(&cmd.tau, &Forces::repeat(fwd), &Forces::repeat(rev));
        saturated = alloc.saturated;
        let forces = alloc.forces;
        let th = &vehicle.thruster;
        let el = battery.solve(energy.hotel_w, |v| {
            (0..N_THRUSTERS).map(|i| th.current_a(forces[i], v)).sum()
        });
        // Integrate the plant over the tick, the mechanical power by the trapezoidal rule.
        let plant = Plant {
            model,
            current,
            tau: alloc.tau,
        };
        let mut mech = 0.0;
        let mut p_prev = match relative_velocity(&x, current, t) {
            Ok(nr) => alloc.tau.dot(&nr),
            Err(e) => {
                fault = Some(e.to_string());
                break LoopStop::CurrentData;
            }
        };
        let mut failed = None;
        for k in 0..cfg.steps_per_tick {
            let ts = t + k as f64 * cfg.dt_s;
            if let Err(e) = rk4_step(&plant, ts, &mut x, cfg.dt_s) {
                failed = Some(e);
                break;
            }
            let p_next = relative_velocity(&x, current, ts + cfg.dt_s)
                .map_or(p_prev, |nr| alloc.tau.dot(&nr));
            mech += 0.5 * (p_prev + p_next) * cfg.dt_s;
            p_prev = p_next;
        }
        if let Some(e) = failed {
            fault = Some(e.to_string());
            break match e {
                StepError::NonFinite { .. } => LoopStop::NonFinite,
                StepError::Model {
                    source: PlantError::Euler(_),
                    ..
                } => LoopStop::EulerSingularity,
                StepError::Model {
                    source: PlantError::Current(_),
                    ..
                } => LoopStop::CurrentData,
            };
        }
        battery.drain(
            &el,
            energy.hotel_w,
            energy.leakage_w,
            mech,
            tick_s,
            &mut ledger,
        );
        if let Some(ev) = detector.update(t, el.terminal_v * el.thrusters_a, tick_s) {
            transients.push(ev);
        }
        // The outer loop sees the sensors.
        let obs = observe(
            &mut rng,
            &cfg.sensors,
            &x,
            current,
            t + tick_s,
            tick_s,
            &alloc.tau,
            &el,
            &law,
            &pt,
        );
        schedule.observe(&obs);
        // Tracking errors against the reference point.
        let e_pos = Vector3::new(eta[0], eta[1], eta[2]) - pt.position_m;
        let along = e_pos.dot(&pt.tangent);
        let ct = (e_pos - pt.tangent * along).norm();
        ct_max = ct_max.max(ct);
        ct_sq += ct * ct;
        ct_n += 1;
        if t > settle_s && path.is_straight(law.s_m, 2.0) {
            ct_straight = ct_straight.max(ct);
        }
        if saturated {
            sat_time += tick_s;
            sat_run += tick_s;
        } else {
            sat_run = 0.0;
        }
        if tick % cfg.ticks_per_sample.max(1) == 0 {
            on_sample(&Sample {
                t_s: t,
                x,
                eta_ref: r.eta,
                s_ref_m: law.s_m,
                speed_ref_mps: law.speed_mps,
                water_speed_mps: u,
                cross_track_m: ct,
                along_track_m: along,
                on_straight: pt.on_straight,
                tau: alloc.tau,
                saturated,
                electrical: el,
                energy_j: battery.energy_j,
                ledger,
                estimate: schedule.estimate(),
                replans: schedule.replans(),
            });
        }
        if let Some(why) = unphysical(&x, start.position_m, battery.energy_j, full_j) {
            fault = Some(format!("at t = {:.2} s: {why}", t + tick_s));
            break LoopStop::Diverged;
        }
        if sat_run > cfg.saturation_limit_s {
            fault = Some(format!("thrusters saturated for {sat_run:.1} s"));
            break LoopStop::Saturation;
        }
        if e_pos.norm() > cfg.max_position_error_m {
            fault = Some(format!("position error {:.2} m", e_pos.norm()));
            break LoopStop::TrackingLost;
        }
        law.step(target, tick_s);
        tick += 1;
    };
    let duration = tick as f64 * tick_s;
    let used = energy.initial_energy_j - battery.energy_j;
    let final_estimate = schedule.estimate().map(|(e, _)| {
        let truth = current
            .sample(&Vector3::new(x[0], x[1], x[2]), duration, &Vector3::zeros())
            .map_or(e, |c| c.velocity_ned_mps);
        (e, (e - truth).norm())
    });
    Summary {
        distance_m: law.s_m.min(path.length_m()),
        duration_s: duration,
        energy_used_j: used,
        stop_reason: stop,
        fault,
        max_cross_track_m: ct_max,
        rms_cross_track_m: if ct_n > 0 {
            (ct_sq / ct_n as f64).sqrt()
        } else {
            0.0
        },
        max_cross_track_straight_m: ct_straight,
        saturation_s: sat_time,
        ledger,
        transients,
        mean_power_w: if duration > 0.0 { used / duration } else { 0.0 },
        final_estimate,
        replans: schedule.replans(),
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

/// Rounds `x` to a multiple of `step` (no rounding for a zero step).
#[inline]
fn quantize(x: f64, step: f64) -> f64 {
    if step > 0.0 {
        (x / step).round() * step
    } else {
        x
    }
}

/// The sensors' view of the state after a tick.
#[allow(clippy::too_many_arguments)]
fn observe<C: CurrentField + ?Sized>(
    rng: &mut crate::estimate::Rng,
    n: &SensorNoise,
    x: &Vector12,
    current: &C,
    t: f64,
    dt: f64,
    tau: &Vector6,
    el: &Electrical,
    law: &TimingLaw,
    pt: &crate::control::reference::PathPoint,
) -> Observation {
    let mut eta = x.fixed_rows::<6>(0).into_owned();
    let mut nu = x.fixed_rows::<6>(6).into_owned();
    for i in 0..3 {
        eta[i] += n.position_sigma_m * rng.normal();
        eta[i + 3] += n.attitude_sigma_rad * rng.normal();
        nu[i] += n.velocity_sigma_mps * rng.normal();
        nu[i + 3] += 0.1 * n.attitude_sigma_rad * rng.normal();
    }
    let dvl = n.dvl_sigma_mps.and_then(|sig| {
        relative_velocity(x, current, t).ok().map(|nr| {
            Vector3::new(nr[0], nr[1], nr[2])
                + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sig
        })
    });
    Observation {
        t_s: t,
        dt_s: dt,
        s_ref_m: law.s_m,
        ref_accel_mps2: law.accel_mps2,
        ref_heading_rate_rad_s: pt.heading_rate_rad_per_m * law.speed_mps,
        tangent: pt.tangent,
        eta,
        nu,
        tau: *tau,
        battery_v: quantize(
            el.terminal_v + n.voltage_sigma_v * rng.normal(),
            n.voltage_step_v,
        ),
        battery_a: quantize(
            el.battery_a + n.current_sigma_a * rng.normal(),
            n.current_step_a,
        ),
        dvl_water_body: dvl,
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
