//! `auv-energy simulate`: the 6-DOF closed loop along the scenario's path, following the
//! planner's speed schedule, in the scenario's current.

use crate::{emit, BadInput};
use anyhow::{Context, Result};
use auv_app::simulate_out::{timeseries_header, write_sample};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

/// Flags of `simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// The scenario file (TOML), with a `[vehicle]`.
    scenario: PathBuf,
    /// Write timeseries.csv and summary.json into this directory (otherwise print the
    /// summary).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run even beyond the limits on integration steps and output rows.
    #[arg(long)]
    allow_large: bool,
    /// Be a MAVLink vehicle (ArduSub) at this address for `govern --connect`: `tcpin:HOST:PORT`
    /// (the governor connects with `tcp:HOST:PORT`), `udpout:HOST:PORT`, ...
    #[arg(long, value_name = "ADDR", conflicts_with = "out")]
    mavlink: Option<String>,
    /// With `--mavlink`: run this many times faster than real time.
    #[arg(long, value_name = "X", default_value_t = 1.0, requires = "mavlink",
          value_parser = |s: &str| crate::args::within(s, 0.1, 1e4, "times real time"))]
    speedup: f64,
    /// With `--mavlink`: cut the link from vehicle time START for DURATION seconds (nothing
    /// sent, nothing read; the vehicle holds its speed), to test a governor's loss handling.
    #[arg(long, value_name = "START_S,DURATION_S", requires = "mavlink",
          value_parser = crate::simulate_mavlink::parse_outage)]
    link_outage: Option<(f64, f64)>,
    /// With `--mavlink`: what the vehicle holds the speed it is sent (DO_CHANGE_SPEED) as:
    /// over the ground, as ArduSub does, or through the water (an autopilot that reads a DVL's
    /// water track).
    #[arg(long, value_enum, default_value = "ground", requires = "mavlink")]
    holds: Holds,
    #[command(flatten)]
    outputs: crate::report::Outputs,
}

/// What a simulated MAVLink vehicle holds its commanded speed as.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum Holds {
    /// Over the ground (ArduSub).
    Ground,
    /// Through the water.
    Water,
}

/// Runs `simulate`.
pub fn run(a: SimulateArgs) -> Result<()> {
    let src = a.scenario.display().to_string();
    let sc = crate::load_scenario(&a.scenario)?;
    let mut run = auv_app::simulate::prepare(&sc, &src)?;
    if let Some(addr) = &a.mavlink {
        let summary = auv_app::simulate_mavlink::run(
            &sc,
            &run.prepared,
            ("--mavlink", addr),
            (a.speedup, a.link_outage),
            matches!(a.holds, Holds::Ground),
            || eprintln!("simulate: the vehicle at {addr} (waiting for a ground station on tcpin)"),
        )?;
        return emit(&format!("{}\n", serde_json::to_string_pretty(&summary)?));
    }
    if !a.allow_large {
        run.check_size(a.out.is_some(), "pass --allow-large")?;
    }
    // A torpedo's fins and propeller have states: three more columns.
    let with_actuators = run.with_actuators();
    let mut series = match &a.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .map_err(|e| BadInput(format!("--out: cannot create {}: {e}", dir.display())))?;
            let mut w = auv_io::output::AtomicFile::create(&dir.join("timeseries.csv"))
                .context("creating timeseries.csv")?;
            writeln!(w, "{}", timeseries_header(with_actuators))?;
            Some(w)
        }
        None => None,
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(run.prepared.path().length_m().ceil() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} m  {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut io_err = None;
    let mut store = auv_io::figures::SampleStore::new(4000);
    let keep = a.outputs.any();
    let mut observer = |s: &auv_core::sim::closed_loop::Sample| {
        if keep {
            store.push(s);
        }
        if let Some(w) = series.as_mut() {
            if io_err.is_none() {
                io_err = write_sample(w, s, with_actuators).err();
            }
        }
        if let Some(b) = &bar {
            b.set_position(s.s_ref_m as u64);
            b.set_message(format!(
                "{:.1} h, {:.0} kJ",
                s.t_s / 3600.0,
                s.energy_j / 1e3
            ));
        }
    };
    // Ctrl-C is the process's handler's (main.rs): nothing to poll.
    let summary = run
        .fly(&mut observer, || Ok::<(), std::convert::Infallible>(()))
        .unwrap_or_else(|never| match never {});
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(e) = io_err {
        return Err(e).context("writing timeseries.csv");
    }
    let m = &sc.mission;
    let json = run.summary_json(&summary);
    let text = serde_json::to_string_pretty(&json)? + "\n";
    if keep {
        let rows = vec![
            ("vehicle".to_string(), run.vehicle.clone()),
            (
                "distance".to_string(),
                format!("{:.1} m", summary.distance_m),
            ),
            (
                "duration".to_string(),
                format!("{:.1} s", summary.duration_s),
            ),
            (
                "energy used".to_string(),
                format!("{:.0} J", summary.energy_used_j),
            ),
            ("stop".to_string(), summary.stop_reason.as_str().to_string()),
            (
                "cross-track, max / RMS".to_string(),
                format!(
                    "{:.3} m / {:.3} m",
                    summary.max_cross_track_m, summary.rms_cross_track_m
                ),
            ),
            ("re-plans".to_string(), summary.replans.to_string()),
        ];
        let charts = auv_io::figures::simulate_figures(m.path.points(), &store);
        a.outputs.emit(&sc.name, &rows, Some(&text), &charts)?;
    }
    match &a.out {
        Some(dir) => {
            if let Some(w) = series {
                w.commit().context("writing timeseries.csv")?;
            }
            auv_io::output::write_atomic(&dir.join("summary.json"), &text)
                .context("writing summary.json")?;
            emit(&format!(
                "{}: {:.1} m in {:.1} s, {:.0} J used, stop: {}; wrote {}\n",
                sc.name,
                summary.distance_m,
                summary.duration_s,
                summary.energy_used_j,
                summary.stop_reason.as_str(),
                dir.display()
            ))
        }
        None => emit(&text),
    }?;
    // A numerical failure is not a result: the outputs say what happened, the exit status
    // says it failed.
    match run.failure(&summary) {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}
