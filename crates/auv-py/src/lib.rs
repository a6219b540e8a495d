//! `auv_energy._core`: the Rust side of the Python package `auv_energy` (PyO3). Thin, like the
//! command-line tool: it calls the application layer (`auv-app`) and hands back what the CLI
//! prints (the same JSON, the same CSV rows), so that the Python API and the
//! CLI cannot disagree. The Python layer (`python/auv_energy`) turns those into objects,
//! numpy arrays and pandas tables.
//!
//! The GIL is released while Rust works (scenario reading and calibration, planning,
//! simulation, sweeps); a simulation looks for signals about 20 times a second, so
//! that Ctrl-C (`KeyboardInterrupt`) stops it. Bad input raises `ValueError` with the message
//! the CLI prints (the file or `<dict>`, the key, the reason); a failure of the program (a plan
//! that fails its audit, a simulation that diverges) raises `RuntimeError`.

#![warn(missing_docs)]

use auv_app::choose::ChooseRequest;
use auv_app::sweep::SweepRequest;
use auv_app::{Sections, Source};
use auv_core::plan::optimal::Settings;
use auv_core::sim::closed_loop::Sample;
use auv_io::scenario::MemoryFiles;
use auv_io::sweep_out::COLUMNS;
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
    /// What it was read from (its name in errors, `<dict>` or the file; its text, directory
    /// and in-memory data, to read it again with another vehicle).
    source: Source,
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

/// The application layer's error as Python raises it: bad input (a file's key, an argument,
/// a current that cannot be evaluated) is a `ValueError`; a failure of the program (a plan
/// that fails its audit, a simulation that diverges) a `RuntimeError`, as the CLI's exit 2
/// and 1.
fn py_err(e: auv_app::Error) -> PyErr {
    if e.is_bad_input() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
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
    let source = Source::text(&src, &text, dir).with_memory(memory_files(memory));
    let inner = py.detach(|| source.read(Sections::Path)).map_err(py_err)?;
    Ok(Scenario { inner, source })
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
    let source = Source::text(&src, &text, dir).with_memory(memory_files(memory));
    py.detach(|| {
        let sc = source.read(Sections::Route)?;
        let (_, r) = auv_app::route_report::route(&src, &sc)?;
        Ok(auv_app::route_report::RouteJson::new(&sc.name, &r))
    })
    .map_err(py_err)
    .and_then(|j| serde_json::to_string(&j).map_err(value_error))
}

/// The scenario once per vehicle of `vehicles` (presets or vehicle files, each in place of
/// its `[vehicle]`), or itself alone.
fn per_vehicle(sc: &Scenario, vehicles: Option<&[String]>) -> PyResult<Vec<auv_io::Scenario>> {
    match vehicles {
        None => Ok(vec![sc.inner.clone()]),
        Some(list) => sc.source.per_vehicle(list).map_err(py_err),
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
    let p = py
        .detach(|| auv_app::plan::plan(s, &sc.source.src, robust))
        .map_err(py_err)?;
    serde_json::to_string(&auv_app::plan::json(s, &p)).map_err(value_error)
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
            .map_err(|e| py_err(auv_app::Error::plan(&sc.source.src, e)))?;
        }
        Ok(t0.elapsed().as_secs_f64() / n.max(1) as f64)
    })
}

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
    let (summary, columns, data, rows, failure) = py.detach(|| -> PyResult<_> {
        let mut run = auv_app::simulate::prepare(&sc.inner, &sc.source.src).map_err(py_err)?;
        if !allow_large {
            run.check_size(series, "pass allow_large=True")
                .map_err(py_err)?;
        }
        let actuators = run.with_actuators();
        let columns: Vec<String> = auv_app::simulate_out::timeseries_header(actuators)
            .split(',')
            .map(str::to_string)
            .collect();
        let mut data: Vec<f64> = Vec::new();
        let mut rows = 0usize;
        let mut observer = |x: &Sample| {
            if series {
                auv_app::simulate_out::sample_values(x, actuators, &mut data);
                rows += 1;
            }
        };
        // Ctrl-C (KeyboardInterrupt) stops the run: looked for about 20 times a second.
        let summary = run.fly(&mut observer, || Python::attach(|py| py.check_signals()))?;
        let failure = run.failure(&summary).map(|e| e.to_string());
        let text = serde_json::to_string(&run.summary_json(&summary)).map_err(value_error)?;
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
    let study = py
        .detach(|| auv_app::case_study::run(period_h))
        .map_err(py_err)?;
    Ok(auv_app::case_study::json(&study.rows, period_h))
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
        .detach(|| request.compare(&sc.inner, &sc.source.src))
        .map_err(py_err)?;
    Ok(auv_app::choose::choose_json(&sc.inner, &results))
}

/// The columns of a sweep's rows (`sweep.csv`).
#[pyfunction]
fn sweep_columns() -> &'static str {
    COLUMNS
}

/// A sweep as the Python layer asks for it, a dict with the CLI's flags by name
/// (`launch_window`, `members`, `hotel_w`, `directions`, `vehicles`): plain Python values, so
/// that it pickles to Dask's workers.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct SweepArgs {
    launch_window: Option<[f64; 3]>,
    members: Option<Vec<usize>>,
    hotel_w: Option<Vec<f64>>,
    directions: bool,
    vehicles: Option<Vec<String>>,
}

/// The scenarios (one per vehicle) and the checked sweep of `args`.
fn sweep_setup(
    py: Python<'_>,
    sc: &Scenario,
    args: SweepArgs,
) -> PyResult<(Vec<auv_io::Scenario>, auv_app::sweep::SweepSetup)> {
    let request = SweepRequest {
        launch_window: args.launch_window,
        members: args.members,
        hotel_w: args.hotel_w,
        directions: args.directions,
    };
    let scenarios = py.detach(|| per_vehicle(sc, args.vehicles.as_deref()))?;
    let setup = request.setup_vehicles(&scenarios).map_err(py_err)?;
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
        let pool = auv_app::sweep::pool(jobs).map_err(py_err)?;
        let rows = setup.rows(s, &setup.combinations[start..stop], &pool);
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
