//! `auv_energy._core`: the Rust side of the Python package `auv_energy` (PyO3). Thin, like the
//! command-line tool: it reads scenarios through `auv-io`, computes with `auv-core`, and hands
//! back what the CLI prints (the same JSON, the same CSV rows), so that the Python API and the
//! CLI cannot disagree. The Python layer (`python/auv_energy`) turns those into objects,
//! numpy arrays and pandas tables.
//!
//! The GIL is released while Rust works (scenario reading and calibration, planning,
//! simulation, sweeps); a simulation looks for signals about 20 times a second, so
//! that Ctrl-C (`KeyboardInterrupt`) stops it. Bad input raises `ValueError` with the message
//! the CLI prints (the file or `<dict>`, the key, the reason); a failure of the program (a plan
//! that fails its audit, a simulation that diverges) raises `RuntimeError`.

#![warn(missing_docs)]

use auv_core::plan::optimal::Settings;
use auv_core::plan::PlanError;
use auv_core::sim::closed_loop::Sample;
use auv_core::sim::mission::SetupError;
use auv_io::plan_report::{ChooseError, ChooseRequest, PlanJson};
use auv_io::scenario::MemoryFiles;
use auv_io::sweep_out::{SweepRequest, COLUMNS};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::collections::HashMap;
use std::sync::Arc;

/// A validated scenario (its power curve calibrated from its vehicle when the file gives
/// none, through the on-disk calibration cache).
#[pyclass(module = "auv_energy._core", name = "Scenario", frozen)]
struct Scenario {
    inner: auv_io::Scenario,
    /// The name errors give (the file, or `<dict>`).
    src: String,
    /// Its TOML text, directory and in-memory data (to read it again with another vehicle).
    text: String,
    dir: String,
    memory: MemoryFiles,
}

/// In-memory current data as the library holds it.
fn memory_files(memory: HashMap<String, Vec<u8>>) -> MemoryFiles {
    memory
        .into_iter()
        .map(|(k, v)| (k, Arc::<[u8]>::from(v)))
        .collect()
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A planning failure: bad input (a current that cannot be evaluated, an impossible speed) is
/// a `ValueError`; a plan that fails its audit is a `RuntimeError` (as the CLI's exit 2 and 1).
fn plan_error(src: &str, e: PlanError) -> PyErr {
    let msg = format!("{src}: {e}");
    match e {
        PlanError::AuditFailed { .. } => PyRuntimeError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// Reads and completes a scenario from TOML text; `src` names it in errors, relative file
/// names resolve against `dir`, and a current's `file` may name a NetCDF image in `memory`.
#[pyfunction]
fn parse_scenario(
    py: Python<'_>,
    src: String,
    text: String,
    dir: String,
    memory: HashMap<String, Vec<u8>>,
) -> PyResult<Scenario> {
    let memory = memory_files(memory);
    let inner = py
        .detach(|| {
            read(
                auv_io::scenario::parse_scenario_with,
                &src,
                &text,
                &dir,
                &memory,
            )
        })
        .map_err(value_error)?;
    Ok(Scenario {
        inner,
        src,
        text,
        dir,
        memory,
    })
}

/// A scenario file's parser (`parse_scenario_with`, or `parse_route_scenario` for a `[route]`).
type Parse = fn(
    &str,
    &str,
    &std::path::Path,
    &MemoryFiles,
) -> Result<auv_io::scenario::ScenarioFile, auv_io::InputError>;

/// The scenario text read by `parse` and completed (its power curve calibrated if need be).
fn read(
    parse: Parse,
    src: &str,
    text: &str,
    dir: &str,
    memory: &MemoryFiles,
) -> Result<auv_io::Scenario, auv_io::InputError> {
    parse(src, text, dir.as_ref(), memory)?.resolve(auv_io::calibration_cache::calibrate_vehicle)
}

/// The route between a scenario's `[route]` ends, as `auv-energy route --json`: the
/// scenario's TOML `text` (named `src`, relative names against `dir`, in-memory currents in
/// `memory`) read and routed with the GIL released.
#[pyfunction]
fn route_json(
    py: Python<'_>,
    src: String,
    text: String,
    dir: String,
    memory: HashMap<String, Vec<u8>>,
) -> PyResult<String> {
    let memory = memory_files(memory);
    let sc = py
        .detach(|| {
            read(
                auv_io::scenario::parse_route_scenario,
                &src,
                &text,
                &dir,
                &memory,
            )
        })
        .map_err(value_error)?;
    let (_, result) = py
        .detach(|| auv_io::route_report::route_scenario(&src, &sc))
        .map_err(value_error)?;
    let r = result.map_err(|e| match e {
        auv_core::plan::route::RouteError::Plan(p) => plan_error(&src, p),
        other => value_error(format!("{src}: {other}")),
    })?;
    serde_json::to_string(&auv_io::route_report::RouteJson::new(&sc.name, &r)).map_err(value_error)
}

/// The scenario once per vehicle of `vehicles` (presets or vehicle files, each in place of
/// its `[vehicle]`), or itself alone.
fn per_vehicle(sc: &Scenario, vehicles: Option<&[String]>) -> PyResult<Vec<auv_io::Scenario>> {
    match vehicles {
        None => Ok(vec![sc.inner.clone()]),
        Some(list) => list
            .iter()
            .map(|v| {
                auv_io::scenario::scenario_with_vehicle(
                    &sc.src,
                    &sc.text,
                    sc.dir.as_ref(),
                    &sc.memory,
                    v,
                )
            })
            .collect::<Result<_, _>>()
            .map_err(value_error),
    }
}

/// A Python value as a TOML value; `key` is its dotted key, for errors.
fn to_toml(src: &str, key: &str, obj: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    let bad = |why: String| {
        PyValueError::new_err(format!(
            "{src}: key `{}`: {why}",
            if key.is_empty() { "(top)" } else { key }
        ))
    };
    if obj.is_none() {
        return Err(bad(
            "None is not a value a scenario can hold (leave the key out)".into(),
        ));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| bad("an integer beyond 64 bits".into()));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| bad(format!("a key that is not a string: {k}")))?;
            let sub = if key.is_empty() {
                k.clone()
            } else {
                format!("{key}.{k}")
            };
            t.insert(k, to_toml(src, &sub, &v)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, v) in obj.try_iter()?.enumerate() {
            a.push(to_toml(src, &format!("{key}[{i}]"), &v?)?);
        }
        return Ok(toml::Value::Array(a));
    }
    // numpy scalars and arrays: their Python values.
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return to_toml(src, key, &plain);
        }
    }
    let type_name = obj.get_type().name()?.to_string();
    Err(bad(format!(
        "a {type_name} is not a value a scenario can hold (numbers, strings, booleans, lists and dicts)"
    )))
}

/// The TOML text of a dict with the scenario file's keys; `src` names it in errors.
#[pyfunction]
fn toml_text(src: &str, d: &Bound<'_, PyAny>) -> PyResult<String> {
    if !d.is_instance_of::<PyDict>() {
        return Err(PyValueError::new_err(format!(
            "{src}: a scenario is a dict of tables ([battery], [path], ...), got a {}",
            d.get_type().name()?
        )));
    }
    let v = to_toml(src, "", d)?;
    toml::to_string(&v).map_err(|e| value_error(format!("{src}: {e}")))
}

#[pymethods]
impl Scenario {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The planner's name (`[planner] mode`).
    #[getter]
    fn mode(&self) -> &'static str {
        self.inner.planner.name()
    }

    /// The path's length (m), `return_to_start` applied.
    #[getter]
    fn path_length_m(&self) -> f64 {
        self.inner.mission.path.length_m()
    }

    /// The energy at launch (J).
    #[getter]
    fn initial_energy_j(&self) -> f64 {
        self.inner.mission.initial_energy_j
    }

    /// The vehicle's name, `None` without a `[vehicle]`.
    #[getter]
    fn vehicle(&self) -> Option<String> {
        self.inner.vehicle.as_ref().map(|v| v.params.name.clone())
    }

    /// The number of `[ensemble]` members (0 without one).
    #[getter]
    fn members(&self) -> usize {
        self.inner.ensemble.len()
    }
}

/// `plan --json` of the scenario, as text; `robust` as `plan --robust` (`None`: the
/// scenario's `[ensemble] robust`).
#[pyfunction]
#[pyo3(signature = (sc, robust=None))]
fn plan_json(py: Python<'_>, sc: &Scenario, robust: Option<&str>) -> PyResult<String> {
    let s = &sc.inner;
    let statistic = robust
        .map(auv_io::plan_report::parse_statistic)
        .transpose()
        .map_err(|e| value_error(format!("robust: {e}")))?;
    let p = py
        .detach(|| auv_io::plan_report::plan_scenario(s, statistic))
        .map_err(|e| plan_error(&sc.src, e))?;
    let j =
        PlanJson::new(&s.name, &s.mission, s.objective, &p.report).with_robust(p.robust.as_ref());
    serde_json::to_string(&j).map_err(value_error)
}

/// The mean time (s) of `n` plans of the scenario in Rust alone (for the benchmark of the
/// Python call's overhead).
#[pyfunction]
fn time_plan(py: Python<'_>, sc: &Scenario, n: usize) -> PyResult<f64> {
    let s = &sc.inner;
    py.detach(|| {
        let t0 = std::time::Instant::now();
        for _ in 0..n.max(1) {
            std::hint::black_box(
                s.planner
                    .plan(&s.mission, s.objective, &Settings::default()),
            )
            .map_err(|e| plan_error(&sc.src, e))?;
        }
        Ok(t0.elapsed().as_secs_f64() / n.max(1) as f64)
    })
}

/// How often a simulation looks at the clock (control ticks), and how often it then looks for
/// Ctrl-C (wall time): about 20 times a second, whatever the steps per tick.
const CLOCK_TICKS: u64 = 64;
const SIGNAL_EVERY: std::time::Duration = std::time::Duration::from_millis(50);

/// A simulation's outcome for Python: `summary.json` as text, the time series' columns, its
/// values (row after row, native-endian f64), the number of rows, and the failure (a
/// numerical stop) when there was one.
type SimulationOut = (String, Vec<String>, Py<PyBytes>, usize, Option<String>);

/// `simulate` of the scenario: the closed loop along the path. `series`: keep the time series
/// (every `output_every_s`); `allow_large`: run beyond the limits on steps and rows.
#[pyfunction]
fn simulate(
    py: Python<'_>,
    sc: &Scenario,
    series: bool,
    allow_large: bool,
) -> PyResult<SimulationOut> {
    let s = &sc.inner;
    let src = sc.src.as_str();
    let Some(vehicle) = &s.vehicle else {
        return Err(PyValueError::new_err(format!(
            "{src}: key `vehicle`: missing: simulate needs a [vehicle] (preset or file)"
        )));
    };
    let (summary, columns, data, rows, failure) = py.detach(|| -> PyResult<_> {
        let mut prepared =
            s.mission_sim()
                .map_err(value_error)?
                .prepare()
                .map_err(|e| match e {
                    SetupError::Plan(p) => plan_error(src, p),
                    e => value_error(format!("{src}: key `{}`: {e}", e.key().unwrap_or("path"))),
                })?;
        if !allow_large {
            auv_io::simulate_out::check_run_size(
                src,
                &prepared,
                &s.simulation,
                series,
                "pass allow_large=True",
            )
            .map_err(value_error)?;
        }
        let actuators = prepared.vehicle().kind.body().is_some();
        let columns: Vec<String> = auv_io::simulate_out::timeseries_header(actuators)
            .split(',')
            .map(str::to_string)
            .collect();
        let mut data: Vec<f64> = Vec::new();
        let mut rows = 0usize;
        let run = {
            let mut sim = prepared.simulation();
            let mut observer = |x: &Sample| {
                if series {
                    auv_io::simulate_out::sample_values(x, actuators, &mut data);
                    rows += 1;
                }
            };
            let (mut ticks, mut last) = (0u64, std::time::Instant::now());
            while sim.step(&mut observer).is_none() {
                ticks += 1;
                if ticks % CLOCK_TICKS == 0 && last.elapsed() >= SIGNAL_EVERY {
                    Python::attach(|py| py.check_signals())?;
                    last = std::time::Instant::now();
                }
            }
            sim.summary()
        };
        let json = auv_io::simulate_out::SummaryJson::new(
            &s.name,
            &vehicle.params.name,
            s.mission.initial_energy_j,
            &run,
            &prepared.launch,
            &prepared.optimizer.replans_s,
            &prepared.optimizer.changes_s,
        );
        let failure = run.stop_reason.is_failure().then(|| {
            format!(
                "{src}: the simulation failed ({}): {}",
                run.stop_reason.as_str(),
                run.fault.as_deref().unwrap_or("no detail")
            )
        });
        let text = serde_json::to_string(&json).map_err(value_error)?;
        let mut bytes = Vec::with_capacity(8 * data.len());
        for v in &data {
            bytes.extend_from_slice(&v.to_ne_bytes());
        }
        Ok((text, columns, bytes, rows, failure))
    })?;
    Ok((
        summary,
        columns,
        PyBytes::new(py, &data).unbind(),
        rows,
        failure,
    ))
}

/// The case study (Section 4.1) as `case_study.json`'s text, reversals every `period_h` h.
#[pyfunction]
fn case_study_json(py: Python<'_>, period_h: f64) -> PyResult<String> {
    let min_h = auv_io::scenario::MIN_CURRENT_PERIOD_S / 3600.0;
    let max_h = 1e9 / 3600.0;
    if !(period_h.is_finite() && (min_h..=max_h).contains(&period_h)) {
        return Err(PyValueError::new_err(format!(
            "period_h: must be a finite number within [{}, {}] (a current does not reverse faster than once a minute), got {period_h}",
            auv_io::limits::num(min_h),
            auv_io::limits::num(max_h)
        )));
    }
    let study = py
        .detach(|| auv_io::case_study_report::run(period_h))
        .map_err(|e| plan_error("case study", e))?;
    Ok(auv_io::case_study_report::json(&study.rows, period_h))
}

/// `choose --json` of the scenario, as text.
#[pyfunction]
#[pyo3(signature = (sc, directions, starts, launch_window))]
fn choose_json(
    py: Python<'_>,
    sc: &Scenario,
    directions: bool,
    starts: bool,
    launch_window: Option<[f64; 3]>,
) -> PyResult<String> {
    let request = ChooseRequest {
        directions,
        starts,
        launch_window,
    };
    let results = py
        .detach(|| request.compare(&sc.inner, &sc.src))
        .map_err(|e| match e {
            ChooseError::Plan(p) => plan_error(&sc.src, p),
            e @ ChooseError::Request(..) => value_error(e),
        })?;
    Ok(auv_io::plan_report::choose_json(&sc.inner, &results))
}

/// The columns of a sweep's rows (`sweep.csv`).
#[pyfunction]
fn sweep_columns() -> &'static str {
    COLUMNS
}

/// A sweep as the Python layer asks for it: launch window, members, hotel loads, both
/// directions, vehicles (the CLI's flags).
type SweepArgs = (
    Option<[f64; 3]>,
    Option<Vec<usize>>,
    Option<Vec<f64>>,
    bool,
    Option<Vec<String>>,
);

/// The scenarios (one per vehicle) and the checked sweep of `args`.
fn sweep_setup(
    py: Python<'_>,
    sc: &Scenario,
    args: SweepArgs,
) -> PyResult<(Vec<auv_io::Scenario>, auv_io::sweep_out::SweepSetup)> {
    let (launch_window, members, hotel_w, directions, vehicles) = args;
    let request = SweepRequest {
        launch_window,
        members,
        hotel_w,
        directions,
    };
    let scenarios = py.detach(|| per_vehicle(sc, vehicles.as_deref()))?;
    let setup = request.setup_vehicles(&scenarios).map_err(value_error)?;
    Ok((scenarios, setup))
}

/// The number of combinations of a sweep (checking the request).
#[pyfunction]
fn sweep_count(py: Python<'_>, sc: &Scenario, args: SweepArgs) -> PyResult<usize> {
    Ok(sweep_setup(py, sc, args)?.1.combinations.len())
}

/// The `sweep.csv` lines (no header) of combinations `start..stop` of a sweep, planned on
/// `jobs` threads (every core when `None`): the same bytes whatever the split or the threads.
#[pyfunction]
#[pyo3(signature = (sc, args, start, stop, jobs))]
fn sweep_rows(
    py: Python<'_>,
    sc: &Scenario,
    args: SweepArgs,
    start: usize,
    stop: usize,
    jobs: Option<usize>,
) -> PyResult<String> {
    let (scenarios, setup) = sweep_setup(py, sc, args)?;
    let n = setup.combinations.len();
    if start > stop || stop > n {
        return Err(PyValueError::new_err(format!(
            "combinations {start}..{stop} of a sweep of {n}"
        )));
    }
    let s = &scenarios[0];
    py.detach(|| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.unwrap_or(0))
            .build()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let rows = pool.install(|| {
            auv_core::plan::sweep::run(
                &setup.members,
                &setup.combinations[start..stop],
                &*s.planner,
                s.objective,
                &Settings::default(),
            )
        });
        Ok(auv_io::sweep_out::rows_csv(&rows, &setup.vehicles))
    })
}

/// `summary.csv` and `summary.json` (as text) of a sweep's rows given back as `sweep.csv`
/// text; `name` is the sweep's name in `summary.json`.
#[pyfunction]
fn sweep_summary(py: Python<'_>, rows_csv: String, name: String) -> PyResult<(String, String)> {
    py.detach(|| auv_io::sweep_out::summaries_of("the sweep's rows", &rows_csv, &name))
        .map_err(value_error)
}

/// The Rust side of `auv_energy`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(parse_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(toml_text, m)?)?;
    m.add_function(wrap_pyfunction!(plan_json, m)?)?;
    m.add_function(wrap_pyfunction!(route_json, m)?)?;
    m.add_function(wrap_pyfunction!(time_plan, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(case_study_json, m)?)?;
    m.add_function(wrap_pyfunction!(choose_json, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_columns, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_count, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_rows, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_summary, m)?)?;
    Ok(())
}
