//! Scenario files (`docs/scenario.md`): one TOML file describing a mission for `plan`, `choose`
//! and `simulate`. Parsed into raw serde structs, then validated into an
//! [`auv_core::plan::Mission`]; every error names the file, the dotted key and the reason.

use crate::current_file::DateTime;
use crate::toml_util::{finite, fixed, parse_toml};
use crate::vehicle_file::VehicleFile;
use crate::InputError;
use auv_core::control::tracking::Gains;
use auv_core::current::grid::LocalTangentPlane;
use auv_core::current::{Alternating, Constituent, Tidal};
use auv_core::plan::along::{CurrentKind, PathCurrent, Stretch};
use auv_core::plan::path::Path;
use auv_core::plan::power::{Cubic, PowerModel, Table};
use auv_core::plan::{Mission, Mode, Objective};
use auv_core::sim::calibrate::{Calibration, CalibrationSettings};
use auv_core::sim::closed_loop::SensorNoise;
use auv_core::sim::optimizer::EstimatorSettings;
use auv_core::{Vector3, Vector6};
use serde::Deserialize;
use std::path::{Path as FsPath, PathBuf};
use std::sync::Arc;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    vehicle: Option<RawVehicleRef>,
    power: Option<RawPower>,
    battery: RawBattery,
    path: RawPath,
    current: Option<RawCurrent>,
    planner: Option<RawPlanner>,
    simulation: Option<RawSimulation>,
    controller: Option<RawController>,
    forecast: Option<RawCurrent>,
    estimator: Option<RawEstimator>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEstimator {
    estimators: Option<Vec<String>>,
    rate_hz: Option<f64>,
    seed: Option<u64>,
    dvl: Option<bool>,
    feed_forward: Option<bool>,
    voltage_sigma_v: Option<f64>,
    current_sigma_a: Option<f64>,
    position_sigma_m: Option<f64>,
    velocity_sigma_mps: Option<f64>,
    dvl_sigma_mps: Option<f64>,
    process_noise_m2ps3: Option<f64>,
    /// In standard deviations of the innovation; `cusum_drift` is the earlier name.
    #[serde(alias = "cusum_drift")]
    cusum_drift_sigma: Option<f64>,
    /// In standard deviations of the innovation; `cusum_threshold` is the earlier name.
    #[serde(alias = "cusum_threshold")]
    cusum_threshold_sigma: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawController {
    kp: Option<Vec<f64>>,
    kv: Option<Vec<f64>>,
    ki: Option<Vec<f64>>,
    timing_bandwidth_rad_s: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    dt_s: Option<f64>,
    control_rate_hz: Option<f64>,
    output_every_s: Option<f64>,
    corner_blend_m: Option<f64>,
    saturation_limit_s: Option<f64>,
    max_duration_s: Option<f64>,
    heading_deg: Option<f64>,
}

/// Settings of a 6-DOF closed-loop simulation (`[simulation]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Dynamics step (s), default 0.01.
    pub dt_s: f64,
    /// Dynamics steps per controller tick (from `control_rate_hz`, default 50 Hz).
    pub steps_per_tick: usize,
    /// Controller ticks per output row (from `output_every_s`, default 1 s).
    pub ticks_per_sample: usize,
    /// Corner blend distance along each leg (m), default 5.
    pub corner_blend_m: f64,
    /// Longest saturation before the run stops (s), default 30.
    pub saturation_limit_s: f64,
    /// Longest run (s), default 7 days.
    pub max_duration_s: f64,
    /// Controller gains (`[controller]` kp, kv, ki; defaults tuned for the BlueROV2 Heavy).
    pub gains: Gains,
    /// Bandwidth of the timing law (rad/s), default 0.2.
    pub timing_bandwidth_rad_s: f64,
    /// `heading_deg`: hold this heading instead of following the path (rad).
    pub fixed_heading_rad: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicleRef {
    preset: Option<String>,
    file: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPower {
    hotel_w: Option<f64>,
    propulsion_coefficient: Option<f64>,
    table: Option<String>,
    max_speed_mps: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBattery {
    initial_energy_j: f64,
    final_energy_j: Option<f64>,
    leakage_w: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPath {
    straight_m: Option<f64>,
    waypoints_ned_m: Option<Vec<Vec<f64>>>,
    waypoints_geo: Option<Vec<Vec<f64>>>,
    origin_geo: Option<Vec<f64>>,
    return_to_start: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStretch {
    from_m: f64,
    to_m: f64,
    velocity_ned_mps: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstituent {
    period_s: f64,
    amplitude_ned_mps: Vec<f64>,
    phase_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCurrent {
    kind: String,
    velocity_ned_mps: Option<Vec<f64>>,
    period_s: Option<f64>,
    velocities_ned_mps: Option<Vec<Vec<f64>>>,
    stretches: Option<Vec<RawStretch>>,
    mean_ned_mps: Option<Vec<f64>>,
    constituents: Option<Vec<RawConstituent>>,
    transient_energy_j: Option<f64>,
    file: Option<String>,
    start_time: Option<String>,
    variables: Option<Vec<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlanner {
    mode: Option<String>,
    speed_mps: Option<f64>,
    ground_speed_mps: Option<f64>,
    objective: Option<String>,
    deadline_s: Option<f64>,
}

/// A validated scenario.
#[derive(Clone)]
pub struct Scenario {
    /// The scenario's name (the file name if it has none).
    pub name: String,
    /// The mission for the planner.
    pub mission: Mission,
    /// The planner mode.
    pub mode: Mode,
    /// What `optimal` optimizes.
    pub objective: Objective,
    /// The 6-DOF vehicle, when the scenario names one.
    pub vehicle: Option<VehicleFile>,
    /// Hotel load for simulation (W): `power.hotel_w`, else the vehicle's `[hotel]`, else 20.
    pub hotel_w: f64,
    /// The calibration behind the power curve, when it came from the vehicle.
    pub calibration: Option<Calibration>,
    /// Closed-loop settings.
    pub simulation: SimulationSettings,
    /// `[forecast]`: the current the planner and the outer loop believe in (the true
    /// `[current]` when absent).
    pub forecast: Option<PathCurrent>,
    /// `[estimator]`: which estimators, their tuning.
    pub estimator: EstimatorSettings,
    /// `[estimator]`: sensor noise and seed.
    pub sensors: SensorNoise,
    /// `[estimator] feed_forward`: the controller uses the estimate.
    pub feed_forward: bool,
    /// `return_to_start` was set: the path is an out-and-back.
    pub out_and_back: bool,
    /// The path as given (before `return_to_start` doubled it).
    pub base_path: Path,
}

/// A power curve capped at a lower maximum speed than its table reaches.
struct Capped<P> {
    inner: P,
    max_speed_mps: f64,
}

impl<P: PowerModel> PowerModel for Capped<P> {
    fn power_w(&self, u: f64) -> f64 {
        self.inner.power_w(u)
    }
    fn max_speed_mps(&self) -> f64 {
        self.max_speed_mps
    }
    fn hotel_w(&self) -> f64 {
        self.inner.hotel_w()
    }
    fn cubic_coefficient(&self) -> Option<f64> {
        self.inner.cubic_coefficient()
    }
}

/// Reads and validates a scenario file.
pub fn load_scenario(path: &FsPath) -> Result<Scenario, InputError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(&name, format!("cannot read: {e}")))?;
    parse_scenario(&name, &text, path.parent().unwrap_or(FsPath::new(".")))
}

fn vec3(src: &str, key: &str, v: &[f64]) -> Result<Vector3, InputError> {
    fixed::<3>(src, key, v).map(Vector3::from)
}

fn positive(src: &str, key: &str, v: f64) -> Result<f64, InputError> {
    let v = finite(src, key, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(InputError::key(src, key, format!("must be > 0, got {v}")))
    }
}

/// The shortest period a current may change with (s): reversals and tidal constituents take
/// hours; a current that turns within a minute is waves or a typo, not a current.
pub const MIN_CURRENT_PERIOD_S: f64 = 60.0;

fn current_period(src: &str, key: &str, v: f64) -> Result<f64, InputError> {
    let v = positive(src, key, v)?;
    if v < MIN_CURRENT_PERIOD_S {
        return Err(InputError::key(
            src,
            key,
            format!(
                "{} s is shorter than {MIN_CURRENT_PERIOD_S} s: a current does not change that fast (waves are not currents)",
                crate::limits::num(v)
            ),
        ));
    }
    Ok(v)
}

fn non_negative(src: &str, key: &str, v: f64) -> Result<f64, InputError> {
    let v = finite(src, key, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(InputError::key(src, key, format!("must be >= 0, got {v}")))
    }
}

/// Parses and validates scenario text; relative file names resolve against `dir`.
///
/// ```
/// let text = r#"
/// [power]
/// hotel_w = 20.0
/// propulsion_coefficient = 24.0
/// max_speed_mps = 2.0
/// [battery]
/// initial_energy_j = 1.728e6
/// [path]
/// straight_m = 50000.0
/// [planner]
/// mode = "optimal"
/// "#;
/// let sc = auv_io::parse_scenario("s.toml", text, std::path::Path::new("."))?;
/// assert_eq!(sc.mission.path.length_m(), 50000.0);
/// // Errors name the file, the key and the reason.
/// let bad = auv_io::parse_scenario("s.toml", &text.replace("20.0", "-20.0"), std::path::Path::new("."));
/// let err = bad.err().expect("a negative hotel load is refused");
/// assert!(err.to_string().contains("s.toml: key `power.hotel_w`"));
/// # Ok::<(), auv_io::InputError>(())
/// ```
pub fn parse_scenario(src: &str, text: &str, dir: &FsPath) -> Result<Scenario, InputError> {
    let raw: RawScenario = parse_toml(src, text)?;
    let vehicle = match &raw.vehicle {
        None => None,
        Some(v) => Some(match (&v.preset, &v.file) {
            (Some(p), None) => crate::load_vehicle_file(p)
                .map_err(|e| InputError::key(src, "vehicle.preset", e.to_string()))?,
            (None, Some(f)) => {
                let p = resolve(dir, f);
                crate::load_vehicle_file(&p.display().to_string())
                    .map_err(|e| InputError::key(src, "vehicle.file", e.to_string()))?
            }
            (Some(_), Some(_)) => {
                return Err(InputError::key(
                    src,
                    "vehicle",
                    "give either preset or file, not both",
                ))
            }
            (None, None) => return Err(InputError::key(src, "vehicle", "needs preset or file")),
        }),
    };
    let hotel_given = match raw.power.as_ref().and_then(|p| p.hotel_w) {
        Some(h) => Some(non_negative(src, "power.hotel_w", h)?),
        None => None,
    };
    let vehicle_hotel = vehicle.as_ref().and_then(|v| v.hotel_w);
    let mut hotel_w = hotel_given.or(vehicle_hotel).unwrap_or(20.0);
    let simulation = parse_simulation(src, raw.simulation.as_ref(), raw.controller.as_ref())?;
    let b = &raw.battery;
    let e0 = positive(src, "battery.initial_energy_j", b.initial_energy_j)?;
    let ee = non_negative(
        src,
        "battery.final_energy_j",
        b.final_energy_j.unwrap_or(0.0),
    )?;
    if ee >= e0 {
        return Err(InputError::key(
            src,
            "battery.final_energy_j",
            format!("the reserve {ee} J must be below the initial energy {e0} J"),
        ));
    }
    let leak = non_negative(src, "battery.leakage_w", b.leakage_w.unwrap_or(0.0))?;
    let base_path = parse_path(src, &raw.path)?;
    let out_and_back = raw.path.return_to_start.unwrap_or(false);
    let path = if out_and_back {
        base_path.out_and_back()
    } else {
        base_path.clone()
    };
    let ctx = GridContext {
        dir,
        plane: parse_plane(src, &raw.path)?,
        path: &path,
    };
    let (kind, transient_j) = match &raw.current {
        None => (CurrentKind::Uniform(Vector3::zeros()), 0.0),
        Some(c) => parse_current(src, c, &ctx)?,
    };
    // Last, once everything else is known good: the power curve, which for a vehicle without
    // one means calibrating it (cached on disk, see `crate::calibration_cache`).
    let (power, calibration) =
        parse_power(src, raw.power.as_ref(), vehicle.as_ref(), hotel_w, dir)?;
    let table_given = raw.power.as_ref().is_some_and(|p| p.table.is_some());
    if table_given {
        // A measured table is total power: at rest it holds the hotel load (and, for a
        // calibrated ROV, the thrusters holding station). `hotel_w` beside it is the
        // non-propulsive part that the simulation draws; it cannot exceed the table's power
        // at rest, and without it the table's power at rest is taken.
        let p0 = power.hotel_w();
        match hotel_given.or(vehicle_hotel) {
            Some(h) if h > p0 * (1.0 + 1e-9) + 1e-9 => {
                return Err(InputError::key(
                    src,
                    if hotel_given.is_some() { "power.hotel_w" } else { "vehicle" },
                    format!(
                        "the hotel load {h} W is more than the table's power at rest {p0} W (the table is total power, hotel included)"
                    ),
                ))
            }
            Some(h) => hotel_w = h,
            None => hotel_w = p0,
        }
    } else if raw
        .power
        .as_ref()
        .is_some_and(|p| p.propulsion_coefficient.is_some())
        && hotel_given.is_none()
    {
        return Err(InputError::key(
            src,
            "power.hotel_w",
            "missing: the hotel load p_ns of P = hotel + c u^3 is needed with propulsion_coefficient",
        ));
    }
    let (mode, objective) = parse_planner(src, raw.planner.as_ref(), power.max_speed_mps())?;
    let forecast = match &raw.forecast {
        None => None,
        Some(c) => Some(PathCurrent::new(
            parse_current(src, c, &ctx)
                .map_err(|e| rename(e, "current.", "forecast."))?
                .0,
        )),
    };
    let (estimator, sensors, feed_forward) = parse_estimator(src, raw.estimator.as_ref())?;
    let name = raw.name.clone().unwrap_or_else(|| {
        FsPath::new(src)
            .file_stem()
            .map_or(src.to_string(), |s| s.to_string_lossy().into_owned())
    });
    Ok(Scenario {
        name,
        mission: Mission {
            path,
            current: PathCurrent::new(kind),
            power,
            leakage_w: leak,
            initial_energy_j: e0,
            final_energy_j: ee,
            transient_j,
        },
        mode,
        objective,
        vehicle,
        hotel_w,
        calibration,
        simulation,
        forecast,
        estimator,
        sensors,
        feed_forward,
        out_and_back,
        base_path,
    })
}

/// The same error for a table parsed under another name.
fn rename(mut e: InputError, from: &str, to: &str) -> InputError {
    if let Some(k) = &e.key {
        if let Some(rest) = k.strip_prefix(from) {
            e.key = Some(format!("{to}{rest}"));
        }
    }
    e
}

fn parse_estimator(
    src: &str,
    raw: Option<&RawEstimator>,
) -> Result<(EstimatorSettings, SensorNoise, bool), InputError> {
    let mut est = EstimatorSettings::default();
    let mut sen = SensorNoise::default();
    let Some(r) = raw else {
        return Ok((est, sen, true));
    };
    if let Some(list) = &r.estimators {
        if list.is_empty() {
            return Err(InputError::key(
                src,
                "estimator.estimators",
                "needs at least one of power, thrust, dvl",
            ));
        }
        est.use_power = false;
        est.use_thrust = false;
        est.use_dvl = false;
        for name in list {
            match name.as_str() {
                "power" => est.use_power = true,
                "thrust" => est.use_thrust = true,
                "dvl" => est.use_dvl = true,
                other => {
                    return Err(InputError::key(
                        src,
                        "estimator.estimators",
                        format!("unknown estimator `{other}`: expected power, thrust or dvl"),
                    ))
                }
            }
        }
    }
    let pos = |v: Option<f64>, key: &str, d: f64| -> Result<f64, InputError> {
        v.map_or(Ok(d), |x| positive(src, &format!("estimator.{key}"), x))
    };
    let nonneg = |v: Option<f64>, key: &str, d: f64| -> Result<f64, InputError> {
        v.map_or(Ok(d), |x| non_negative(src, &format!("estimator.{key}"), x))
    };
    est.rate_hz = pos(r.rate_hz, "rate_hz", est.rate_hz)?;
    est.process_noise = pos(
        r.process_noise_m2ps3,
        "process_noise_m2ps3",
        est.process_noise,
    )?;
    est.cusum_drift_sigma = nonneg(
        r.cusum_drift_sigma,
        "cusum_drift_sigma",
        est.cusum_drift_sigma,
    )?;
    est.cusum_threshold_sigma = pos(
        r.cusum_threshold_sigma,
        "cusum_threshold_sigma",
        est.cusum_threshold_sigma,
    )?;
    sen.seed = r.seed.unwrap_or(sen.seed);
    sen.voltage_sigma_v = nonneg(r.voltage_sigma_v, "voltage_sigma_v", sen.voltage_sigma_v)?;
    sen.current_sigma_a = nonneg(r.current_sigma_a, "current_sigma_a", sen.current_sigma_a)?;
    sen.position_sigma_m = nonneg(r.position_sigma_m, "position_sigma_m", sen.position_sigma_m)?;
    sen.velocity_sigma_mps = nonneg(
        r.velocity_sigma_mps,
        "velocity_sigma_mps",
        sen.velocity_sigma_mps,
    )?;
    let dvl_sigma = nonneg(
        r.dvl_sigma_mps,
        "dvl_sigma_mps",
        sen.dvl_sigma_mps.unwrap_or(0.01),
    )?;
    sen.dvl_sigma_mps = r.dvl.unwrap_or(true).then_some(dvl_sigma);
    if sen.dvl_sigma_mps.is_none() && est.use_dvl && r.estimators.is_some() {
        return Err(InputError::key(
            src,
            "estimator.dvl",
            "the dvl estimator needs dvl = true",
        ));
    }
    est.use_dvl &= sen.dvl_sigma_mps.is_some();
    Ok((est, sen, r.feed_forward.unwrap_or(true)))
}

fn parse_simulation(
    src: &str,
    raw: Option<&RawSimulation>,
    ctrl: Option<&RawController>,
) -> Result<SimulationSettings, InputError> {
    let get = |v: Option<f64>, key: &str, default: f64| -> Result<f64, InputError> {
        match v {
            None => Ok(default),
            Some(x) => positive(src, &format!("simulation.{key}"), x),
        }
    };
    let r = raw.unwrap_or(&RawSimulation {
        dt_s: None,
        control_rate_hz: None,
        output_every_s: None,
        corner_blend_m: None,
        saturation_limit_s: None,
        max_duration_s: None,
        heading_deg: None,
    });
    let dt = get(r.dt_s, "dt_s", 0.01)?;
    let rate = get(r.control_rate_hz, "control_rate_hz", 50.0)?;
    if rate < 1.0 {
        return Err(InputError::key(
            src,
            "simulation.control_rate_hz",
            format!(
                "{} Hz: a control loop slower than 1 Hz cannot track a vehicle",
                crate::limits::num(rate)
            ),
        ));
    }
    let steps = 1.0 / (rate * dt);
    if steps < 0.999 {
        return Err(InputError::key(
            src,
            "simulation.dt_s",
            format!(
                "dt = {} s is longer than the control period 1/{rate} s",
                crate::limits::num(dt)
            ),
        ));
    }
    if (steps - steps.round()).abs() > 1e-6 * steps {
        return Err(InputError::key(
            src,
            "simulation.control_rate_hz",
            format!("the control period 1/{rate} s must be a whole number of dt = {dt} s steps"),
        ));
    }
    let steps = steps.round() as usize;
    let every = get(r.output_every_s, "output_every_s", 1.0)?;
    let tick = dt * steps as f64;
    let ticks = every / tick;
    if ticks < 0.999 {
        return Err(InputError::key(
            src,
            "simulation.output_every_s",
            format!(
                "{} s is shorter than the control period {} s",
                crate::limits::num(every),
                crate::limits::num(tick)
            ),
        ));
    }
    if (ticks - ticks.round()).abs() > 1e-6 * ticks {
        return Err(InputError::key(
            src,
            "simulation.output_every_s",
            format!("must be a whole number of control periods ({tick} s)"),
        ));
    }
    Ok(SimulationSettings {
        dt_s: dt,
        steps_per_tick: steps,
        ticks_per_sample: ticks.round() as usize,
        corner_blend_m: get(r.corner_blend_m, "corner_blend_m", 5.0)?,
        saturation_limit_s: get(r.saturation_limit_s, "saturation_limit_s", 30.0)?,
        max_duration_s: get(r.max_duration_s, "max_duration_s", 7.0 * 86400.0)?,
        gains: parse_gains(src, ctrl)?,
        fixed_heading_rad: match r.heading_deg {
            Some(h) => Some(finite(src, "simulation.heading_deg", h)?.to_radians()),
            None => None,
        },
        timing_bandwidth_rad_s: match ctrl.and_then(|c| c.timing_bandwidth_rad_s) {
            Some(w) => positive(src, "controller.timing_bandwidth_rad_s", w)?,
            None => 0.2,
        },
    })
}

fn parse_gains(src: &str, c: Option<&RawController>) -> Result<Gains, InputError> {
    let d = Gains::default();
    let Some(c) = c else { return Ok(d) };
    let one = |v: &Option<Vec<f64>>,
               key: &str,
               default: Vector6,
               zero_ok: bool|
     -> Result<Vector6, InputError> {
        let Some(v) = v else { return Ok(default) };
        let k = format!("controller.{key}");
        let a = fixed::<6>(src, &k, v)?;
        if let Some(i) = a
            .iter()
            .position(|x| if zero_ok { *x < 0.0 } else { *x <= 0.0 })
        {
            return Err(InputError::key(
                src,
                k,
                format!(
                    "element {i} must be {} 0, got {}",
                    if zero_ok { ">=" } else { ">" },
                    a[i]
                ),
            ));
        }
        Ok(Vector6::from(a))
    };
    Ok(Gains {
        kp: one(&c.kp, "kp", d.kp, false)?,
        kv: one(&c.kv, "kv", d.kv, false)?,
        ki: one(&c.ki, "ki", d.ki, true)?,
    })
}

fn resolve(dir: &FsPath, file: &str) -> PathBuf {
    let p = FsPath::new(file);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}

type PowerCurve = (Arc<dyn PowerModel>, Option<Calibration>);

fn parse_power(
    src: &str,
    raw: Option<&RawPower>,
    vehicle: Option<&VehicleFile>,
    hotel: f64,
    dir: &FsPath,
) -> Result<PowerCurve, InputError> {
    let curve_given = raw.is_some_and(|p| p.propulsion_coefficient.is_some() || p.table.is_some());
    if !curve_given {
        // The power curve comes from calibrating the 6-DOF vehicle.
        let Some(v) = vehicle else {
            return Err(InputError::key(
                src,
                if raw.is_some() { "power.propulsion_coefficient" } else { "power" },
                "missing: give propulsion_coefficient (with max_speed_mps) or table, or a [vehicle] to calibrate",
            ));
        };
        let v6 = v
            .vehicle6()
            .map_err(|e| InputError::key(src, "vehicle", e.to_string()))?;
        let cal = crate::calibration_cache::calibrate_cached(
            v,
            &v6,
            hotel,
            &CalibrationSettings::default(),
        );
        let rows: Vec<(f64, f64)> = cal
            .points
            .iter()
            .map(|p| (p.speed_mps, p.power_w))
            .collect();
        let table = Table::new(&rows)
            .map_err(|e| InputError::key(src, "vehicle", format!("calibration failed: {e}")))?;
        if let Some(m) = raw.and_then(|p| p.max_speed_mps) {
            let m = positive(src, "power.max_speed_mps", m)?;
            if m < table.max_speed_mps() {
                return Ok((
                    Arc::new(Capped {
                        inner: table,
                        max_speed_mps: m,
                    }),
                    Some(cal),
                ));
            }
        }
        return Ok((Arc::new(table), Some(cal)));
    }
    let p = raw.expect("a curve was given");
    let r = parse_given_power(src, p, hotel, dir)?;
    Ok((r, None))
}

fn parse_given_power(
    src: &str,
    p: &RawPower,
    hotel: f64,
    dir: &FsPath,
) -> Result<Arc<dyn PowerModel>, InputError> {
    match (p.propulsion_coefficient, &p.table) {
        (Some(_), Some(_)) => Err(InputError::key(
            src,
            "power.table",
            "give either propulsion_coefficient or table, not both",
        )),
        (Some(c), None) => {
            let c = positive(src, "power.propulsion_coefficient", c)?;
            let Some(max) = p.max_speed_mps else {
                return Err(InputError::key(
                    src,
                    "power.max_speed_mps",
                    "missing: the fastest speed through the water is needed with propulsion_coefficient",
                ));
            };
            let max = positive(src, "power.max_speed_mps", max)?;
            Ok(Arc::new(Cubic {
                hotel_w: hotel,
                coefficient: c,
                max_speed_mps: max,
            }))
        }
        (None, Some(t)) => {
            let file = resolve(dir, t);
            let table = crate::power_table::load_power_table(&file)
                .map_err(|e| InputError::key(src, "power.table", e.to_string()))?;
            match p.max_speed_mps {
                None => Ok(Arc::new(table)),
                Some(m) => {
                    let m = positive(src, "power.max_speed_mps", m)?;
                    if m > table.max_speed_mps() {
                        return Err(InputError::key(
                            src,
                            "power.max_speed_mps",
                            format!(
                                "{m} m/s is beyond the table's last speed {} m/s",
                                table.max_speed_mps()
                            ),
                        ));
                    }
                    Ok(Arc::new(Capped {
                        inner: table,
                        max_speed_mps: m,
                    }))
                }
            }
        }
        (None, None) => unreachable!("checked by the caller"),
    }
}

/// The local tangent plane of the path: `origin_geo`, else the first geographic waypoint.
fn parse_plane(src: &str, p: &RawPath) -> Result<Option<LocalTangentPlane>, InputError> {
    if let Some(o) = &p.origin_geo {
        let [lat, lon] = fixed::<2>(src, "path.origin_geo", o)?;
        if lat.abs() > 89.0 {
            return Err(InputError::key(
                src,
                "path.origin_geo",
                "latitude must be within +-89 deg",
            ));
        }
        return Ok(Some(LocalTangentPlane::new(lat, lon)));
    }
    match &p.waypoints_geo {
        Some(w) if !w.is_empty() => {
            let a = fixed::<3>(src, "path.waypoints_geo[0]", &w[0])?;
            Ok(Some(LocalTangentPlane::new(a[0], a[1])))
        }
        _ => Ok(None),
    }
}

fn parse_path(src: &str, p: &RawPath) -> Result<Path, InputError> {
    if let Some(w) = &p.waypoints_geo {
        if p.straight_m.is_some() || p.waypoints_ned_m.is_some() {
            return Err(InputError::key(
                src,
                "path",
                "give one of straight_m, waypoints_ned_m or waypoints_geo",
            ));
        }
        let plane = parse_plane(src, p)?.ok_or_else(|| {
            InputError::key(src, "path.waypoints_geo", "needs at least 2 waypoints")
        })?;
        let pts = w
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let k = format!("path.waypoints_geo[{i}]");
                let [lat, lon, depth] = fixed::<3>(src, &k, q)?;
                if lat.abs() > 89.0 || lon.abs() > 360.0 {
                    return Err(InputError::key(
                        src,
                        k,
                        "latitude within +-89 deg, longitude within +-360 deg",
                    ));
                }
                let (n, e) = plane.to_ned(lat, lon);
                Ok(Vector3::new(n, e, depth))
            })
            .collect::<Result<Vec<_>, _>>()?;
        return Path::new(pts)
            .map_err(|e| InputError::key(src, "path.waypoints_geo", e.to_string()));
    }
    match (p.straight_m, &p.waypoints_ned_m) {
        (Some(_), Some(_)) => Err(InputError::key(
            src,
            "path",
            "give either straight_m or waypoints_ned_m, not both",
        )),
        (Some(l), None) => {
            let l = positive(src, "path.straight_m", l)?;
            Path::straight(l).map_err(|e| InputError::key(src, "path.straight_m", e.to_string()))
        }
        (None, Some(w)) => {
            let pts = w
                .iter()
                .enumerate()
                .map(|(i, p)| vec3(src, &format!("path.waypoints_ned_m[{i}]"), p))
                .collect::<Result<Vec<_>, _>>()?;
            Path::new(pts).map_err(|e| InputError::key(src, "path.waypoints_ned_m", e.to_string()))
        }
        (None, None) => Err(InputError::key(
            src,
            "path",
            "needs straight_m, waypoints_ned_m or waypoints_geo",
        )),
    }
}

/// What a `grid` current needs from the rest of the scenario.
struct GridContext<'a> {
    dir: &'a FsPath,
    plane: Option<LocalTangentPlane>,
    path: &'a Path,
}

fn parse_current(
    src: &str,
    c: &RawCurrent,
    ctx: &GridContext,
) -> Result<(CurrentKind, f64), InputError> {
    let transient = non_negative(
        src,
        "current.transient_energy_j",
        c.transient_energy_j.unwrap_or(0.0),
    )?;
    let used: &[&str] = match c.kind.as_str() {
        "uniform" => &["velocity_ned_mps"],
        "alternating" => &["period_s", "velocities_ned_mps"],
        "stretches" => &["stretches"],
        "tidal" => &["mean_ned_mps", "constituents"],
        "grid" => &["file", "start_time", "variables"],
        other => {
            return Err(InputError::key(
                src,
                "current.kind",
                format!(
                "unknown kind `{other}`: expected uniform, alternating, stretches, tidal or grid"
            ),
            ))
        }
    };
    let present = [
        ("velocity_ned_mps", c.velocity_ned_mps.is_some()),
        ("period_s", c.period_s.is_some()),
        ("velocities_ned_mps", c.velocities_ned_mps.is_some()),
        ("stretches", c.stretches.is_some()),
        ("mean_ned_mps", c.mean_ned_mps.is_some()),
        ("constituents", c.constituents.is_some()),
        ("file", c.file.is_some()),
        ("start_time", c.start_time.is_some()),
        ("variables", c.variables.is_some()),
    ];
    if let Some((k, _)) = present.iter().find(|(k, p)| *p && !used.contains(k)) {
        return Err(InputError::key(
            src,
            format!("current.{k}"),
            format!("not used by kind = \"{}\"", c.kind),
        ));
    }
    let missing = |k: &str| {
        InputError::key(
            src,
            format!("current.{k}"),
            format!("missing: needed by kind = \"{}\"", c.kind),
        )
    };
    let kind = match c.kind.as_str() {
        "uniform" => CurrentKind::Uniform(vec3(
            src,
            "current.velocity_ned_mps",
            c.velocity_ned_mps
                .as_deref()
                .ok_or_else(|| missing("velocity_ned_mps"))?,
        )?),
        "alternating" => {
            let period = current_period(
                src,
                "current.period_s",
                c.period_s.ok_or_else(|| missing("period_s"))?,
            )?;
            let vs = c
                .velocities_ned_mps
                .as_ref()
                .ok_or_else(|| missing("velocities_ned_mps"))?;
            if vs.is_empty() {
                return Err(InputError::key(
                    src,
                    "current.velocities_ned_mps",
                    "needs at least one velocity",
                ));
            }
            let v = vs
                .iter()
                .enumerate()
                .map(|(i, v)| vec3(src, &format!("current.velocities_ned_mps[{i}]"), v))
                .collect::<Result<Vec<_>, _>>()?;
            CurrentKind::Alternating(Alternating {
                velocities_ned_mps: v,
                period_s: period,
            })
        }
        "stretches" => {
            let raw = c.stretches.as_ref().ok_or_else(|| missing("stretches"))?;
            let mut st = Vec::with_capacity(raw.len());
            for (i, r) in raw.iter().enumerate() {
                let k = |f: &str| format!("current.stretches[{i}].{f}");
                let from = non_negative(src, &k("from_m"), r.from_m)?;
                let to = finite(src, &k("to_m"), r.to_m)?;
                if to <= from {
                    return Err(InputError::key(
                        src,
                        k("to_m"),
                        format!("must be greater than from_m = {from}, got {to}"),
                    ));
                }
                st.push(Stretch {
                    from_m: from,
                    to_m: to,
                    velocity_ned_mps: vec3(src, &k("velocity_ned_mps"), &r.velocity_ned_mps)?,
                });
            }
            st.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
            if let Some(w) = st.windows(2).find(|w| w[1].from_m < w[0].to_m) {
                return Err(InputError::key(
                    src,
                    "current.stretches",
                    format!(
                        "stretches overlap: [{}, {}) and [{}, {})",
                        w[0].from_m, w[0].to_m, w[1].from_m, w[1].to_m
                    ),
                ));
            }
            CurrentKind::Stretches(st)
        }
        "tidal" => {
            let mean = match &c.mean_ned_mps {
                Some(m) => vec3(src, "current.mean_ned_mps", m)?,
                None => Vector3::zeros(),
            };
            let raw = c
                .constituents
                .as_ref()
                .ok_or_else(|| missing("constituents"))?;
            let mut cs = Vec::with_capacity(raw.len());
            for (i, r) in raw.iter().enumerate() {
                let k = |f: &str| format!("current.constituents[{i}].{f}");
                cs.push(Constituent {
                    period_s: current_period(src, &k("period_s"), r.period_s)?,
                    amplitude_ned_mps: vec3(src, &k("amplitude_ned_mps"), &r.amplitude_ned_mps)?,
                    phase_rad: finite(src, &k("phase_deg"), r.phase_deg.unwrap_or(0.0))?
                        .to_radians(),
                });
            }
            CurrentKind::Tidal(Tidal {
                mean_ned_mps: mean,
                constituents: cs,
            })
        }
        "grid" => {
            let file = c.file.as_ref().ok_or_else(|| missing("file"))?;
            let st = c.start_time.as_ref().ok_or_else(|| missing("start_time"))?;
            let start = DateTime::parse_mission(st).map_err(|why| {
                InputError::key(
                    src,
                    "current.start_time",
                    format!("`{st}` is not a date and time like 2026-01-01T00:00:00Z: {why}"),
                )
            })?;
            let plane = ctx.plane.ok_or_else(|| {
                InputError::key(src, "path.origin_geo", "a grid current needs the path's geographic origin (origin_geo, or waypoints_geo)")
            })?;
            // The mission's area with a margin, and 60 days from the start.
            let pts = ctx.path.points();
            let geo: Vec<(f64, f64)> = pts.iter().map(|p| plane.to_geo(p.x, p.y)).collect();
            let (mut la0, mut la1, mut lo0, mut lo1) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for (la, lo) in &geo {
                la0 = la0.min(*la);
                la1 = la1.max(*la);
                lo0 = lo0.min(*lo);
                lo1 = lo1.max(*lo);
            }
            let window = crate::current_file::Window {
                lat: (la0 - 0.05, la1 + 0.05),
                lon: (lo0 - 0.05, lo1 + 0.05),
                time: (-3600.0, 60.0 * 86400.0),
            };
            let path = resolve(ctx.dir, file);
            let (g, _) = crate::current_file::load_grid(
                &path,
                &start,
                c.variables.as_deref(),
                plane,
                Some(window),
            )
            .map_err(|e| {
                InputError::key(
                    src,
                    e.key.map_or("current.file".to_string(), |k| {
                        if k.starts_with("current.") {
                            k
                        } else {
                            format!("current.file: {k}")
                        }
                    }),
                    format!("{}: {}", e.source_name, e.reason),
                )
            })?;
            CurrentKind::Field(Arc::new(g))
        }
        _ => unreachable!("kind checked above"),
    };
    Ok((kind, transient))
}

fn parse_planner(
    src: &str,
    p: Option<&RawPlanner>,
    max_speed_mps: f64,
) -> Result<(Mode, Objective), InputError> {
    let Some(p) = p else {
        return Ok((Mode::Optimal, Objective::MaxRange));
    };
    let mode = match p.mode.as_deref().unwrap_or("optimal") {
        "optimal" => Mode::Optimal,
        "paper" => Mode::Paper,
        "constant" => match (p.speed_mps, p.ground_speed_mps) {
            (Some(_), Some(_)) => {
                return Err(InputError::key(
                    src,
                    "planner.ground_speed_mps",
                    "give either speed_mps (through the water) or ground_speed_mps, not both",
                ))
            }
            (None, Some(g)) => Mode::ConstantGround(positive(src, "planner.ground_speed_mps", g)?),
            (None, None) => {
                return Err(InputError::key(
                    src,
                    "planner.speed_mps",
                    "missing: needed by mode = \"constant\" (or ground_speed_mps)",
                ))
            }
            (Some(u), None) => {
                let u = positive(src, "planner.speed_mps", u)?;
                if u > max_speed_mps {
                    return Err(InputError::key(
                        src,
                        "planner.speed_mps",
                        format!("{u} m/s is above power.max_speed_mps = {max_speed_mps} m/s"),
                    ));
                }
                Mode::Constant(u)
            }
        },
        other => {
            return Err(InputError::key(
                src,
                "planner.mode",
                format!("unknown mode `{other}`: expected optimal, paper or constant"),
            ))
        }
    };
    if (p.speed_mps.is_some() || p.ground_speed_mps.is_some())
        && !matches!(mode, Mode::Constant(_) | Mode::ConstantGround(_))
    {
        return Err(InputError::key(
            src,
            "planner.speed_mps",
            "only used by mode = \"constant\"",
        ));
    }
    let objective = match p.objective.as_deref().unwrap_or("max_range") {
        "max_range" => {
            if p.deadline_s.is_some() {
                return Err(InputError::key(
                    src,
                    "planner.deadline_s",
                    "only used with objective = \"min_energy\"",
                ));
            }
            Objective::MaxRange
        }
        "min_energy" => Objective::MinEnergy {
            deadline_s: match p.deadline_s {
                Some(d) => Some(positive(src, "planner.deadline_s", d)?),
                None => None,
            },
        },
        other => {
            return Err(InputError::key(
                src,
                "planner.objective",
                format!("unknown objective `{other}`: expected max_range or min_energy"),
            ))
        }
    };
    Ok((mode, objective))
}
