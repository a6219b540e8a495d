//! `auv-energy`: the command-line tool. Thin: parses flags (clap), reads files through
//! `auv-io`, computes with `auv-core`, and maps failures to exit codes
//! (0 ok, 2 bad input, 1 anything else).

#![warn(missing_docs)]

mod args;
mod calibrate;
mod case_study;
mod choose;
mod current_info;
mod govern;
mod log;
mod open_loop;
mod plan;
mod report;
mod route;
mod simulate;
mod simulate_mavlink;
mod sweep;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Range-optimal speed planning and 6-DOF simulation of underwater vehicles in ocean currents.
#[derive(Parser, Debug)]
#[command(name = "auv-energy", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate the 6-DOF vehicle under a constant body-frame force and moment; CSV out.
    OpenLoop(Box<open_loop::OpenLoopArgs>),
    /// Plan the speed schedule of a scenario (constant, the paper's rule, or optimal).
    Plan(plan::PlanArgs),
    /// Plan the route and speed between two points (a scenario's [route]): least energy, least time or farthest.
    Route(route::RouteArgs),
    /// Compare mission choices: direction, start point, launch time.
    Choose(choose::ChooseArgs),
    /// The paper's case study (Section 4.1): nine cases, its rule against the optimal planner.
    CaseStudy(case_study::CaseStudyArgs),
    /// Simulate the 6-DOF closed loop (controller, thrusters, battery) along a scenario.
    Simulate(simulate::SimulateArgs),
    /// Calibrate a vehicle's power against speed from the closed loop; fit P = hotel + c u^3.
    Calibrate(calibrate::CalibrateArgs),
    /// The energy governor on a recorded telemetry log, as if live (current, speed advice, reserve-aware return).
    Govern(govern::GovernArgs),
    /// Energy by mission leg, hotel load, current and power against speed from a telemetry log (MAVLink .tlog).
    Log(log::LogArgs),
    /// Show what a current file (NetCDF or LRAUV CSV) holds.
    CurrentInfo(current_info::CurrentInfoArgs),
    /// Plan every combination of launch time, ensemble member, direction and hotel load.
    Sweep(sweep::SweepArgs),
    /// Join the shards of a sweep into what one process would have written.
    SweepMerge(sweep::SweepMergeArgs),
}

/// Bad input from the user (a flag's value): exit code 2. File errors are
/// [`auv_io::InputError`], which count the same.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

impl BadInput {
    /// A request the library refused, naming its argument as the library does
    /// (`launch_window`): here the flag (`--launch-window`).
    pub fn flag(argument: &str, reason: impl std::fmt::Display) -> Self {
        Self(format!("--{}: {reason}", argument.replace('_', "-")))
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Interrupted (Ctrl-C, SIGTERM from a scheduler): nothing unfinished stays behind.
    let _ = ctrlc::set_handler(|| {
        auv_io::output::remove_unfinished();
        eprintln!("error: interrupted: the unfinished output files were removed");
        std::process::exit(1);
    });
    let result = match cli.command {
        Command::OpenLoop(a) => open_loop::run(*a),
        Command::Plan(a) => plan::run(a),
        Command::Route(a) => route::run(a),
        Command::Choose(a) => choose::run(a),
        Command::CaseStudy(a) => case_study::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::CurrentInfo(a) => current_info::run(a),
        Command::Log(a) => log::run(a),
        Command::Govern(a) => govern::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::SweepMerge(a) => sweep::run_merge(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if is_bad_input(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

/// Writes `text` to standard output; a closed pipe (`| head`) is not an error.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// Reads, validates and completes a scenario: its power curve calibrated from its vehicle
/// (cached on disk) when the file gives none. Every command that plans starts here.
pub fn load_scenario(path: &std::path::Path) -> anyhow::Result<auv_io::Scenario> {
    Ok(auv_io::load_scenario(path)?.resolve(auv_io::calibration_cache::calibrate_vehicle)?)
}

/// A planning failure for the scenario `file`: a current that cannot be evaluated on the way
/// (outside the data, on land) or an impossible speed is bad input (exit 2); a plan that does
/// not pass its audit is a failure of the program (exit 1), never printed as a plan.
pub fn plan_error(file: &std::path::Path, e: auv_core::plan::PlanError) -> anyhow::Error {
    let msg = format!("{}: {e}", file.display());
    match e {
        auv_core::plan::PlanError::AuditFailed { .. } => anyhow::anyhow!(msg),
        _ => BadInput(msg).into(),
    }
}

/// Whether an error comes from the user's input (files, flags) rather than a failure.
fn is_bad_input(e: &anyhow::Error) -> bool {
    e.chain()
        .any(|c| c.is::<auv_io::InputError>() || c.is::<BadInput>())
}
