//! Scenario files (`docs/scenario.md`): one TOML file describing a mission for `plan`, `choose`
//! and `simulate`. Read in two steps, so that reading a file never runs a simulation:
//!
//! 1. [`parse_scenario`] / [`load_scenario`] parse and validate every key into a
//!    [`ScenarioFile`] (each section by its own module: [`power`], [`path`], [`current`],
//!    [`planner`], [`simulation`], [`estimator`]); every error names the file, the exact key
//!    (`current.stretches[1].to_m`) and the reason.
//! 2. [`ScenarioFile::resolve`] completes it into a [`Scenario`] (with the planner's
//!    [`auv_core::plan::Mission`]): a scenario whose `[vehicle]` has no power curve gets one from
//!    the calibration it is given, normally the application layer's cached
//!    calibration (`auv_app::calibration_cache`), which the command that needs it calls.
//!
//! ```
//! let text = r#"
//! [vehicle]
//! preset = "bluerov2-heavy"
//! [battery]
//! initial_energy_j = 5.0e5
//! [path]
//! straight_m = 200.0
//! [simulation]
//! dt_s = -1.0
//! "#;
//! // A bad key is reported at once: nothing was calibrated to find it.
//! let err = auv_io::parse_scenario("s.toml", text, std::path::Path::new(".")).err().unwrap();
//! assert!(err.to_string().contains("key `simulation.dt_s`"));
//! let file = auv_io::parse_scenario("s.toml", &text.replace("-1.0", "0.01"), ".".as_ref())?;
//! // The power curve is to come from the vehicle: the file says so, and who calibrates.
//! let (vehicle, hotel_w) = file.needs_calibration().expect("no [power] curve given");
//! assert_eq!((vehicle.params.name.as_str(), hotel_w), ("bluerov2-heavy", 20.0));
//! # Ok::<(), auv_io::InputError>(())
//! ```

pub mod current;
pub mod ensemble;
pub mod estimator;
pub mod path;
pub mod planner;
pub mod power;
pub mod route;
pub mod simulation;

use crate::toml_util::{finite, fixed, parse_toml};
use crate::vehicle_file::VehicleFile;
use crate::InputError;
use auv_core::plan::along::{CurrentKind, PathCurrent};
use auv_core::plan::path::Path;
use auv_core::plan::planner::Planner;
use auv_core::plan::power::PowerModel;
use auv_core::plan::{Mission, Objective};
use auv_core::sim::calibrate::Calibration;
use auv_core::sim::mission::MissionSim;
use auv_core::sim::outer_loop::EstimatorSettings;
use auv_core::Vector3;
use serde::Deserialize;
use std::path::{Path as FsPath, PathBuf};
use std::sync::Arc;

pub use current::MIN_CURRENT_PERIOD_S;
pub use simulation::SimulationSettings;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    vehicle: Option<RawVehicleRef>,
    power: Option<power::RawPower>,
    battery: RawBattery,
    path: Option<path::RawPath>,
    route: Option<route::RawRoute>,
    current: Option<toml::Table>,
    planner: Option<toml::Table>,
    simulation: Option<simulation::RawSimulation>,
    controller: Option<simulation::RawController>,
    forecast: Option<toml::Table>,
    estimator: Option<estimator::RawEstimator>,
    ensemble: Option<toml::Table>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicleRef {
    preset: Option<String>,
    file: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBattery {
    initial_energy_j: f64,
    final_energy_j: Option<f64>,
    leakage_w: Option<f64>,
}

/// A validated scenario, ready to plan and simulate.
#[derive(Clone)]
pub struct Scenario {
    /// The scenario's name (the file name if it has none).
    pub name: String,
    /// The mission for the planner.
    pub mission: Mission,
    /// The planner (`[planner] mode`, from [`auv_core::plan::planner::REGISTRY`]).
    pub planner: Arc<dyn Planner>,
    /// What the planner optimizes.
    pub objective: Objective,
    /// The 6-DOF vehicle, when the scenario names one.
    pub vehicle: Option<VehicleFile>,
    /// Hotel load for simulation (W): `power.hotel_w`, else the vehicle's `[hotel]`, else 20.
    pub hotel_w: f64,
    /// The calibration behind the power curve, when it came from the vehicle.
    pub calibration: Option<Calibration>,
    /// The closed loop's settings (`[simulation]`, `[controller]`, and the sensors and
    /// feed-forward of `[estimator]`).
    pub simulation: SimulationSettings,
    /// `[forecast]`: the current the planner and the outer loop believe in (the true
    /// `[current]` when absent).
    pub forecast: Option<PathCurrent>,
    /// `[estimator]`: which estimators, their tuning.
    pub estimator: EstimatorSettings,
    /// `return_to_start` was set: the path is an out-and-back.
    pub out_and_back: bool,
    /// The path as given (before `return_to_start` doubled it).
    pub base_path: Path,
    /// `[ensemble]`: the members of an uncertain forecast (empty without one).
    pub ensemble: Vec<ensemble::Member>,
    /// `[ensemble] robust`: what `plan` picks a robust schedule by (`None`: no ensemble, or
    /// `"off"`).
    pub robust: Option<auv_core::plan::robust::Statistic>,
    /// `[route]` in place of `[path]` (read only with [`Sections::Route`]): the ends of a
    /// route to plan; the mission's path is then the straight line between them.
    pub route: Option<route::RouteSpec>,
    /// Whether the file has a `[path]` (or a `[route]`): false only for a scenario read by
    /// [`Sections::Govern`] without one, whose mission's path is then a 1 m placeholder
    /// (the vehicle's own mission is the path).
    pub path_given: bool,
    /// The origin `(lat, lon)` (deg) of the plane the path's NED coordinates are on
    /// (`path.origin_geo`, else the first of `waypoints_geo`), when the path is geographic.
    pub origin_geo: Option<(f64, f64)>,
}

impl Scenario {
    /// The mission the planner and the outer loop believe in: the scenario's, with the
    /// `[forecast]` current in place of the true one when there is a forecast.
    pub fn planning_mission(&self) -> Mission {
        Mission {
            current: self
                .forecast
                .clone()
                .unwrap_or_else(|| self.mission.current.clone()),
            ..self.mission.clone()
        }
    }
}

impl Scenario {
    /// Each `[ensemble]` member's planning mission (the scenario's, with the member's
    /// current); empty without an ensemble.
    pub fn member_missions(&self) -> Vec<Mission> {
        let base = self.planning_mission();
        self.ensemble
            .iter()
            .map(|m| Mission {
                current: m.current.clone(),
                ..base.clone()
            })
            .collect()
    }

    /// The simulated mission: the vehicle in the true current, the planner and the outer loop
    /// on the forecast. A scenario without a `[vehicle]` is refused naming the key.
    pub fn mission_sim(&self) -> Result<MissionSim, InputError> {
        let src = &self.name;
        let vf = self.vehicle.as_ref().ok_or_else(|| {
            InputError::key(
                src,
                "vehicle",
                "missing: simulate needs a [vehicle] (preset or file)",
            )
        })?;
        Ok(MissionSim {
            vehicle: vf.vehicle6()?,
            mission: self.mission.clone(),
            planning: self.planning_mission(),
            planner: self.planner.clone(),
            objective: self.objective,
            hotel_w: self.hotel_w,
            estimator: self.estimator,
            config: self.simulation,
        })
    }
}

/// A scenario file read and validated, its power curve still to be completed (see
/// [`ScenarioFile::resolve`]).
pub struct ScenarioFile {
    src: String,
    name: String,
    vehicle: Option<VehicleFile>,
    hotel: power::Hotel,
    power: power::PowerSpec,
    planner: planner::PlannerSpec,
    path: Path,
    current: CurrentKind,
    transient_j: f64,
    leakage_w: f64,
    initial_energy_j: f64,
    final_energy_j: f64,
    simulation: SimulationSettings,
    forecast: Option<PathCurrent>,
    estimator: estimator::EstimatorSpec,
    out_and_back: bool,
    base_path: Path,
    ensemble: Vec<ensemble::Member>,
    robust: Option<auv_core::plan::robust::Statistic>,
    route: Option<route::RouteSpec>,
    path_given: bool,
    origin_geo: Option<(f64, f64)>,
}

impl ScenarioFile {
    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The vehicle and hotel load (W) to calibrate, when the power curve is to come from the
    /// vehicle (a `[vehicle]` without `[power] propulsion_coefficient` or `table`).
    pub fn needs_calibration(&self) -> Option<(&VehicleFile, f64)> {
        match (&self.power, &self.vehicle) {
            (power::PowerSpec::Calibrate { .. }, Some(v)) => Some((v, self.hotel.load_w)),
            _ => None,
        }
    }

    /// Completes the scenario: when [`Self::needs_calibration`], `calibrate(vehicle, hotel_w)`
    /// gives the calibration whose table becomes the power curve (it is not called otherwise);
    /// then the checks that need the power curve (the hotel load against a table's power at
    /// rest, a constant speed against the fastest).
    pub fn resolve(
        self,
        calibrate: impl FnOnce(&VehicleFile, f64) -> Result<Calibration, InputError>,
    ) -> Result<Scenario, InputError> {
        let src = self.src.as_str();
        let (power, calibration): (Arc<dyn PowerModel>, Option<Calibration>) = match self.power {
            power::PowerSpec::Given(p) => (p, None),
            power::PowerSpec::Calibrate {
                max_speed_mps,
                min_speed_mps,
            } => {
                let v = self
                    .vehicle
                    .as_ref()
                    .expect("a calibrated curve needs a vehicle");
                let cal = calibrate(v, self.hotel.load_w)?;
                (
                    power::from_calibration(
                        src,
                        &cal,
                        self.hotel.load_w,
                        max_speed_mps,
                        min_speed_mps,
                    )?,
                    Some(cal),
                )
            }
        };
        let hotel_w = self.hotel.resolve(src, power.as_ref())?;
        let planner = self
            .planner
            .build(src, power.min_speed_mps(), power.max_speed_mps())?;
        let (estimator, sensors, feed_forward) = self.estimator;
        Ok(Scenario {
            name: self.name,
            mission: Mission {
                path: self.path,
                current: PathCurrent::new(self.current),
                power,
                leakage_w: self.leakage_w,
                initial_energy_j: self.initial_energy_j,
                final_energy_j: self.final_energy_j,
                transient_j: self.transient_j,
            },
            planner,
            objective: self.planner.objective,
            vehicle: self.vehicle,
            hotel_w,
            calibration,
            simulation: SimulationSettings {
                sensors,
                feed_forward_estimate: feed_forward,
                ..self.simulation
            },
            forecast: self.forecast,
            estimator,
            out_and_back: self.out_and_back,
            base_path: self.base_path,
            ensemble: self.ensemble,
            robust: self.robust,
            route: self.route,
            path_given: self.path_given,
            origin_geo: self.origin_geo,
        })
    }

    /// Completes a scenario whose power curve is given in the file; one that needs a
    /// calibration is refused (use [`Self::resolve`]).
    pub fn into_scenario(self) -> Result<Scenario, InputError> {
        let src = self.src.clone();
        self.resolve(|_, _| {
            Err(InputError::key(
                &src,
                "power",
                "the power curve is to come from calibrating the vehicle: resolve the scenario with a calibration",
            ))
        })
    }
}

/// Reads and validates a scenario file (no calibration: see [`ScenarioFile::resolve`]).
pub fn load_scenario(path: &FsPath) -> Result<ScenarioFile, InputError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(&name, format!("cannot read: {e}")))?;
    let dir = path.parent().unwrap_or(FsPath::new("."));
    parse_sections(&name, &text, dir, &MemoryFiles::new(), Sections::Path)
}

/// Which of `[path]` and `[route]` a command takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sections {
    /// A `[path]` (plan, simulate, choose, sweep).
    Path,
    /// A `[route]` in place of the `[path]`, for `auv-energy route` (a `[path]` is accepted
    /// too: the route between its ends is then not asked for, and [`Scenario::route`] is
    /// `None`).
    Route,
    /// A `[path]`, or none, for `auv-energy govern`: the vehicle's mission is the path (see
    /// [`Scenario::path_given`]).
    Govern,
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
/// let sc = auv_io::parse_scenario("s.toml", text, std::path::Path::new("."))?.into_scenario()?;
/// assert_eq!(sc.mission.path.length_m(), 50000.0);
/// assert_eq!(sc.planner.name(), "optimal");
/// // Errors name the file, the key and the reason.
/// let bad = auv_io::parse_scenario("s.toml", &text.replace("20.0", "-20.0"), std::path::Path::new("."));
/// let err = bad.err().expect("a negative hotel load is refused");
/// assert!(err.to_string().contains("s.toml: key `power.hotel_w`"));
/// # Ok::<(), auv_io::InputError>(())
/// ```
pub fn parse_scenario(src: &str, text: &str, dir: &FsPath) -> Result<ScenarioFile, InputError> {
    parse_scenario_with(src, text, dir, &MemoryFiles::new())
}

/// The scenario text `text` (named `src`) with its `[vehicle]` replaced by `vehicle`: a
/// preset's name (`remus100`), else a vehicle file (relative to the working directory). For
/// a sweep over vehicles, the power curve must come from each vehicle: a scenario whose
/// `[power]` gives its own curve (`propulsion_coefficient` or `table`) is refused, as every
/// vehicle would fly that one curve.
pub fn with_vehicle(src: &str, text: &str, vehicle: &str) -> Result<String, InputError> {
    let mut t: toml::Table = parse_toml(src, text)?;
    if let Some(toml::Value::Table(p)) = t.get("power") {
        if p.contains_key("propulsion_coefficient") || p.contains_key("table") {
            return Err(InputError::key(
                src,
                "power",
                "a sweep over vehicles takes each vehicle's power curve from its calibration: leave out propulsion_coefficient and table (every vehicle would fly this one curve)",
            ));
        }
    }
    let mut v = toml::Table::new();
    if crate::PRESETS.iter().any(|(name, _)| *name == vehicle) {
        v.insert("preset".into(), toml::Value::String(vehicle.to_string()));
    } else {
        let p = std::path::absolute(vehicle)
            .map_err(|e| InputError::key(src, "vehicle.file", format!("{vehicle}: {e}")))?;
        v.insert("file".into(), toml::Value::String(p.display().to_string()));
    }
    t.insert("vehicle".into(), toml::Value::Table(v));
    toml::to_string(&t).map_err(|e| InputError::file(src, e.to_string()))
}

/// Current data held in memory, by the name a scenario's `file` key gives it (a NetCDF
/// image each: see [`crate::current_file::Source::Memory`]).
pub type MemoryFiles = std::collections::BTreeMap<String, Arc<[u8]>>;

/// [`parse_scenario`], where a current's `file` may also name data held in `memory` (a
/// program's dataset, not a file: the Python package's `GridCurrent.from_xarray`). A name
/// found in `memory` is read from there; any other is a file.
pub fn parse_scenario_with(
    src: &str,
    text: &str,
    dir: &FsPath,
    memory: &MemoryFiles,
) -> Result<ScenarioFile, InputError> {
    parse_sections(src, text, dir, memory, Sections::Path)
}

/// Parses and validates scenario text (named `src`, relative file names against `dir`, a
/// current's `file` found in `memory` first) with the sections `sections` allows: what every
/// reader of scenario text comes to.
pub fn parse_sections(
    src: &str,
    text: &str,
    dir: &FsPath,
    memory: &MemoryFiles,
    sections: Sections,
) -> Result<ScenarioFile, InputError> {
    let raw: RawScenario = parse_toml(src, text)?;
    let allow_route = sections == Sections::Route;
    let route = match (&raw.path, &raw.route) {
        (Some(_), Some(_)) => {
            return Err(InputError::key(
                src,
                "route",
                "give [path] (a fixed path) or [route] (its ends, for `auv-energy route`), not both",
            ))
        }
        (None, None) if sections != Sections::Govern => {
            return Err(InputError::key(
                src,
                "path",
                "missing: the mission's [path] (or, for `auv-energy route`, a [route] with its ends)",
            ))
        }
        (None, None) => None,
        (None, Some(_)) if !allow_route => {
            return Err(InputError::key(
                src,
                "route",
                "this scenario has a [route] and no [path]: plan the route with `auv-energy route FILE --write-scenario OUT.toml`, then use OUT.toml",
            ))
        }
        (None, Some(r)) => Some(route::parse_route(src, r)?),
        (Some(_), None) => None,
    };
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
    let hotel = power::Hotel::parse(src, raw.power.as_ref(), vehicle.as_ref())?;
    let simulation =
        simulation::parse_simulation(src, raw.simulation.as_ref(), raw.controller.as_ref())?;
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
    // Checked here, where the mission is built, so that `plan` refuses what `simulate` would.
    if let Some(v) = &vehicle {
        let full_j = v.full_energy_j();
        if e0 > full_j * (1.0 + 1e-9) {
            return Err(InputError::key(
                src,
                "battery.initial_energy_j",
                auv_core::sim::mission::SetupError::TooMuchEnergy {
                    initial_j: e0,
                    full_j,
                }
                .to_string(),
            ));
        }
    }
    let leak = non_negative(src, "battery.leakage_w", b.leakage_w.unwrap_or(0.0))?;
    let (base_path, out_and_back, plane) = match (&raw.path, &route) {
        (Some(p), _) => (
            path::parse_path(src, p)?,
            p.return_to_start.unwrap_or(false),
            path::parse_plane(src, p)?,
        ),
        (None, Some(r)) => (
            r.straight_path()
                .map_err(|e| InputError::key(src, "route", e.reason))?,
            false,
            r.plane,
        ),
        (None, None) => (Path::straight(1.0).expect("a 1 m path"), false, None),
    };
    let path_given = raw.path.is_some() || route.is_some();
    let area = route.as_ref().and_then(|r| r.area_geo());
    let area_ned = route.as_ref().and_then(|r| r.area_ned());
    let full_path = if out_and_back {
        base_path.out_and_back()
    } else {
        base_path.clone()
    };
    let ctx = |table: &'static str| current::Context {
        src,
        table,
        dir,
        plane,
        path: &full_path,
        area: area.as_deref(),
        area_ned: area_ned.as_deref(),
        memory,
    };
    // `[ensemble] members = "all"` sweeps the members of the [current] grid file: its own
    // current (what a single plan flies) is then member 0 unless `member` names another.
    let all_members = raw
        .ensemble
        .as_ref()
        .is_some_and(|t| t.get("members").and_then(|m| m.as_str()) == Some("all"));
    let (kind, transient_j) = match raw.current.clone() {
        None => (CurrentKind::Uniform(Vector3::zeros()), 0.0),
        Some(mut c) => {
            let grid = c.get("kind").and_then(|k| k.as_str()) == Some("grid");
            if all_members && grid && !c.contains_key("member") {
                c.insert("member".into(), toml::Value::Integer(0));
            }
            current::parse_current(c, &ctx("current"))?
        }
    };
    let power = power::parse_power(src, raw.power.as_ref(), vehicle.as_ref(), hotel.load_w, dir)?;
    let planner = planner::parse_planner(src, raw.planner.clone())?;
    let forecast = match raw.forecast.clone() {
        None => None,
        Some(c) => Some(PathCurrent::new(
            current::parse_current(c, &ctx("forecast"))?.0,
        )),
    };
    let estimator = estimator::parse_estimator(src, raw.estimator.as_ref())?;
    let (ensemble, robust) = match raw.ensemble.clone() {
        None => (Vec::new(), None),
        Some(t) => {
            let robust = ensemble::parse_robust(src, &t)?;
            (
                ensemble::parse_ensemble(
                    t,
                    &ctx("ensemble"),
                    &kind,
                    raw.current.as_ref(),
                    &full_path,
                )?,
                robust,
            )
        }
    };
    let name = raw.name.clone().unwrap_or_else(|| {
        FsPath::new(src)
            .file_stem()
            .map_or(src.to_string(), |s| s.to_string_lossy().into_owned())
    });
    Ok(ScenarioFile {
        src: src.to_string(),
        name,
        vehicle,
        hotel,
        power,
        planner,
        path: full_path,
        current: kind,
        transient_j,
        leakage_w: leak,
        initial_energy_j: e0,
        final_energy_j: ee,
        simulation,
        forecast,
        estimator,
        out_and_back,
        base_path,
        ensemble,
        robust,
        route,
        path_given,
        origin_geo: plane.map(|p| (p.lat0_deg, p.lon0_deg)),
    })
}

/// Three finite numbers within the bounds of `key`.
pub(crate) fn vec3(src: &str, key: &str, v: &[f64]) -> Result<Vector3, InputError> {
    fixed::<3>(src, key, v).map(Vector3::from)
}

/// A finite number within the bounds of `key`, above zero.
pub(crate) fn positive(src: &str, key: &str, v: f64) -> Result<f64, InputError> {
    let v = finite(src, key, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(InputError::key(src, key, format!("must be > 0, got {v}")))
    }
}

/// A finite number within the bounds of `key`, zero or above.
pub(crate) fn non_negative(src: &str, key: &str, v: f64) -> Result<f64, InputError> {
    let v = finite(src, key, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(InputError::key(src, key, format!("must be >= 0, got {v}")))
    }
}

/// A file name relative to the scenario's directory.
pub(crate) fn resolve(dir: &FsPath, file: &str) -> PathBuf {
    let p = FsPath::new(file);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}
