//! `auv-energy govern`: the energy governor (`auv_core::govern`) on a live MAVLink vehicle
//! (`--connect`, `auv_app::govern_live`), or over a recorded telemetry log as if live
//! (`--replay`): what it estimates, advises, commands and warns.

use crate::{args, emit, BadInput};
use anyhow::Result;
use auv_app::govern_live::{Event, Limits, LiveSettings, Progress, ReserveAction, SpeedCommand};
use std::io::Write;
use std::path::PathBuf;

/// What to do when the reserve is not enough to come back.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum ReserveArg {
    /// Warn (STATUSTEXT WARNING, repeated).
    Warn,
    /// Warn and, with `--command`, switch the vehicle to return (ArduSub GUIDED to the launch
    /// point), once.
    Return,
}

/// What speed DO_CHANGE_SPEED carries.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum SpeedArg {
    /// The ground speed the plan implies in the estimated current (speed type 1): what
    /// ArduSub holds, whatever the speed type.
    Ground,
    /// The planned speed through the water (speed type 0), for an autopilot that holds one.
    Water,
}

/// Which power curve the governor uses.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
enum PowerCurveArg {
    /// The scenario's, as it is.
    Scenario,
    /// The scenario's shape with its level (hotel load, propulsion factor) learnt from the
    /// vehicle's telemetry as it runs: power at rest, steady stretches.
    Live,
}

/// Flags of `govern`.
#[derive(clap::Args, Debug)]
pub struct GovernArgs {
    /// The scenario: the power curve, the battery (initial energy and reserve) and the planner;
    /// its `[path]` may be left out with `--connect` (the vehicle's mission is the path).
    #[arg(long)]
    scenario: PathBuf,
    /// The vehicle's MAVLink address, as MAVProxy and pymavlink write it: `tcp:HOST:PORT`,
    /// `tcpin:HOST:PORT`, `udpin:HOST:PORT`, `udpout:HOST:PORT`, or a serial `DEVICE:BAUD`.
    #[arg(long, value_name = "ADDR", required_unless_present = "replay")]
    connect: Option<String>,
    /// The telemetry log (`.tlog`) to run on as if live; its mission (the items a ground
    /// station downloaded) is the path, else the scenario's NED waypoints from the first fix.
    #[arg(long, value_name = "FILE.tlog", conflicts_with = "connect")]
    replay: Option<PathBuf>,
    /// Send the planned speeds (MAV_CMD_DO_CHANGE_SPEED) and, with `--reserve-action return`,
    /// the return; without it nothing that changes what the vehicle does is sent.
    #[arg(long, requires = "connect")]
    command: bool,
    /// When the reserve is not enough to come back: warn, or return (needs `--command`).
    #[arg(long, value_enum, default_value = "warn", requires = "connect")]
    reserve_action: ReserveArg,
    /// What the speed commands carry: the ground speed the plan implies in the estimated
    /// current (ArduSub holds a ground speed), or the water speed.
    #[arg(long, value_enum, default_value = "ground", requires = "connect")]
    speed_command: SpeedArg,
    /// No packet from the vehicle for this long (s, wall clock) is a lost link.
    #[arg(long, value_name = "S", default_value_t = 3.0, requires = "connect",
          value_parser = |s: &str| args::within(s, 0.1, 3600.0, "s"))]
    link_timeout: f64,
    /// Stop after governing this much vehicle time (s), counted from the first telemetry
    /// sample (not from the vehicle's boot); default: run until interrupted.
    #[arg(long, value_name = "S", requires = "connect",
          value_parser = |s: &str| args::within(s, 0.0, 1e9, "s"))]
    duration: Option<f64>,
    /// Stop when the telemetry has been lost for this long (s, wall clock); default: wait.
    #[arg(long, value_name = "S", requires = "connect",
          value_parser = |s: &str| args::within(s, 0.0, 1e9, "s"))]
    give_up_after: Option<f64>,
    /// The power curve: the scenario's, or its level learnt from the vehicle's telemetry as it
    /// runs (`live`: the hotel load at rest, the propulsion from steady stretches).
    #[arg(long, value_enum, default_value = "scenario")]
    power_curve: PowerCurveArg,
    /// Write every report (and, live, every event) as a JSON line.
    #[arg(long, value_name = "FILE.jsonl")]
    log: Option<PathBuf>,
    /// The flight of the log to replay (1-based), where its time goes back (a log joined to
    /// another); default: the one with the most position reports.
    #[arg(long, value_name = "K", requires = "replay")]
    flight: Option<usize>,
    /// Print one JSON object instead of the table (at the end, when live).
    #[arg(long)]
    json: bool,
}

/// The governor's settings from the flags.
fn governor_settings(a: &GovernArgs) -> auv_core::govern::Settings {
    auv_core::govern::Settings {
        power_curve: (a.power_curve == PowerCurveArg::Live)
            .then(auv_core::estimate::power_curve::Settings::default),
        ..auv_core::govern::Settings::default()
    }
}

/// Runs `govern`.
pub fn run(a: GovernArgs) -> Result<()> {
    // Checked first, whatever else is given (clap's `requires` does not see a default value).
    if matches!(a.reserve_action, ReserveArg::Return) && !a.command {
        return Err(BadInput::flag(
            "reserve-action",
            "return needs --command (without it nothing is sent to the vehicle)",
        )
        .into());
    }
    if let Some(addr) = a.connect.clone() {
        return live(&a, &addr);
    }
    let replay = a.replay.as_ref().expect("clap: --connect or --replay");
    let sc = crate::load_scenario(&a.scenario)?;
    let name = replay.display().to_string();
    let bytes = std::fs::read(replay).map_err(|e| BadInput(format!("{name}: cannot read: {e}")))?;
    let r =
        auv_app::govern_report::replay_flight(&sc, &name, &bytes, a.flight, governor_settings(&a))?;
    if let Some(p) = &a.log {
        let mut text = String::new();
        for rep in &r.reports {
            text.push_str(&auv_app::govern_report::report_line_known(
                rep,
                r.energy_measured,
            ));
            text.push('\n');
        }
        auv_io::output::write_atomic(p, text)
            .map_err(|e| BadInput(format!("--log: cannot write {}: {e}", p.display())))?;
    }
    let _ = std::io::stdout().flush();
    if a.json {
        return emit(&format!("{}\n", r.json(&name)));
    }
    emit(&r.table(&name))
}

/// `govern --connect`: the session on a live link until `--duration` of vehicle time from
/// the first sample governed, the link given up, or an interrupt (`auv_app::govern_live::run`).
fn live(a: &GovernArgs, addr: &str) -> Result<()> {
    let sc = auv_app::load(&a.scenario, auv_app::Sections::Govern)?;
    let settings = LiveSettings {
        command: a.command,
        reserve_action: match a.reserve_action {
            ReserveArg::Warn => ReserveAction::Warn,
            ReserveArg::Return => ReserveAction::Return,
        },
        speed_command: match a.speed_command {
            SpeedArg::Ground => SpeedCommand::Ground,
            SpeedArg::Water => SpeedCommand::Water,
        },
        link_timeout_s: a.link_timeout,
        governor: governor_settings(a),
        ..LiveSettings::default()
    };
    let limits = Limits {
        duration_s: a.duration,
        give_up_after_s: a.give_up_after,
        connect_for_s: None,
    };
    let mut log = match &a.log {
        Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p).map_err(
            |e| BadInput(format!("--log: cannot write {}: {e}", p.display())),
        )?)),
        None => None,
    };
    let mode = if a.command {
        "commanding"
    } else {
        "advising only (dry run: no --command)"
    };
    let mut write_log = |line: String| -> std::io::Result<()> {
        if let Some(w) = log.as_mut() {
            writeln!(w, "{line}")?;
            w.flush()?;
        }
        Ok(())
    };
    let failed = |e: std::io::Error| auv_app::Error::Failed(format!("--log: {e}"));
    let run = auv_app::govern_live::run(&sc, ("--connect", addr), settings, limits, |p| {
        match p {
            Progress::Connected => say(&format!("govern: connected to {addr}, {mode}"), a.json),
            Progress::Event(e) => {
                say(&event_line(e), a.json);
                write_log(event_json(e)).map_err(failed)?;
            }
            Progress::Report(r) => {
                if r.replanned {
                    say(
                        &format!("{:>9.1} s  plan     {}", r.t_s, plan_words(r)),
                        a.json,
                    );
                }
                write_log(auv_app::govern_report::report_line(r)).map_err(failed)?;
            }
            Progress::LinkDown(why) => say(
                &format!("govern: link down ({why}): connecting again"),
                a.json,
            ),
            Progress::LinkUp => say("govern: link up again", a.json),
            Progress::GivingUp(since) => say(
                &format!("govern: telemetry lost for {since:.0} s: stopping"),
                a.json,
            ),
        }
        Ok(())
    })?;
    if a.json {
        return emit(&format!("{}\n", run.json(addr)));
    }
    emit(&run.table(addr))
}

/// A progress line to stdout (stderr with `--json`, which keeps stdout for the object).
fn say(text: &str, json: bool) {
    if json {
        eprintln!("{text}");
    } else {
        println!("{text}");
        let _ = std::io::stdout().flush();
    }
}

fn event_line(e: &Event) -> String {
    format!("{:>9.1} s  {:<8} {}", e.t_s, e.kind, e.text)
}

fn event_json(e: &Event) -> String {
    serde_json::json!({"t_s": e.t_s, "event": e.kind, "text": e.text}).to_string()
}

fn plan_words(r: &auv_core::govern::Report) -> String {
    format!(
        "current ({:.3}, {:.3}) m/s, speed {}, range {:.0} m, energy left {:.1} kJ, home {}, margin {}",
        r.current_ned_mps[0],
        r.current_ned_mps[1],
        r.planned_speed_mps
            .map_or("-".into(), |u| format!("{u:.3} m/s")),
        r.planned_range_m,
        r.energy_left_j / 1e3,
        if r.energy_home_j.is_finite() {
            format!("{:.1} kJ", r.energy_home_j / 1e3)
        } else {
            "out of reach".into()
        },
        if r.reserve_margin_j.is_finite() {
            format!("{:.1} kJ", r.reserve_margin_j / 1e3)
        } else {
            "-".into()
        },
    ) + &match (r.power_hotel_w, r.power_scale) {
        (Some(h), Some(k)) => format!(", power learnt: hotel {h:.1} W, propulsion x {k:.3}"),
        _ => String::new(),
    }
}
