//! `auv-energy`: the command-line tool. Thin: parses flags (clap), calls the application
//! layer (`auv-app`), prints, and maps failures to exit codes (0 ok, 2 bad input, 1 anything
//! else).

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
mod progress;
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
        Self(format!("{}: {reason}", flag_name(argument)))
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
            eprintln!("error: {}", message(&e));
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

/// Reads, validates and completes a scenario with a `[path]` (the application layer's
/// [`auv_app::load`]). Every command that plans starts here.
pub fn load_scenario(path: &std::path::Path) -> anyhow::Result<auv_io::Scenario> {
    Ok(auv_app::load(path, auv_app::Sections::Path)?)
}

/// The flag of an argument the library names in snake case: `launch_window` is
/// `--launch-window`.
fn flag_name(argument: &str) -> String {
    format!("--{}", argument.replace('_', "-"))
}

/// The message of an error as the command line shows it: an argument the application layer
/// refused is named as its flag (`--launch-window`).
fn message(e: &anyhow::Error) -> String {
    match e.downcast_ref::<auv_app::Error>() {
        Some(a @ auv_app::Error::Argument { .. }) if e.chain().count() == 1 => {
            a.message_with(flag_name)
        }
        _ => format!("{e:#}"),
    }
}

/// Whether an error comes from the user's input (files, flags) rather than a failure.
fn is_bad_input(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<auv_io::InputError>()
            || c.is::<BadInput>()
            || c.downcast_ref::<auv_app::Error>()
                .is_some_and(auv_app::Error::is_bad_input)
    })
}
