//! `auv-energy govern`: the energy governor (`auv_core::govern`) on a live MAVLink vehicle
//! (`--connect`, `auv_app::govern_live`), or over a recorded telemetry log as if live
//! (`--replay`): what it estimates, advises, commands and warns.

use crate::{args, emit, BadInput};
use anyhow::Result;
use auv_app::govern_live::{Event, LiveSettings, ReserveAction, Session};
use auv_app::mavlink_link::{Incoming, Link};
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// What to do when the reserve is not enough to come back.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum ReserveArg {
    /// Warn (STATUSTEXT WARNING, repeated).
    Warn,
    /// Warn and, with `--command`, switch the vehicle to return (ArduSub GUIDED to the launch
    /// point), once.
    Return,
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
    /// No packet from the vehicle for this long (s, wall clock) is a lost link.
    #[arg(long, value_name = "S", default_value_t = 3.0, requires = "connect",
          value_parser = |s: &str| args::within(s, 0.1, 3600.0, "s"))]
    link_timeout: f64,
    /// Stop after this much vehicle time (s); default: run until interrupted.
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

/// `govern --connect`: the session on a live link until `--duration` of vehicle time, the
/// link given up, or an interrupt.
fn live(a: &GovernArgs, addr: &str) -> Result<()> {
    let address = auv_app::mavlink_link::parse_address("--connect", addr)?;
    let sc = auv_app::load(&a.scenario, auv_app::Sections::Govern)?;
    let settings = LiveSettings {
        command: a.command,
        reserve_action: match a.reserve_action {
            ReserveArg::Warn => ReserveAction::Warn,
            ReserveArg::Return => ReserveAction::Return,
        },
        link_timeout_s: a.link_timeout,
        governor: governor_settings(a),
        ..LiveSettings::default()
    };
    let (duration, give_up) = (a.duration, a.give_up_after);
    let fallback = sc.path_given.then(|| {
        sc.mission
            .path
            .points()
            .iter()
            .map(|p| [p.x, p.y, p.z])
            .collect()
    });
    let mut log = match &a.log {
        Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p).map_err(
            |e| BadInput(format!("--log: cannot write {}: {e}", p.display())),
        )?)),
        None => None,
    };
    // The vehicle (or its router) may not be up yet: tried each second for 10 s, or for
    // --give-up-after.
    let wait_s = give_up.unwrap_or(10.0);
    let t0 = Instant::now();
    let link = loop {
        match Link::connect(&address, settings.system_id, settings.component_id) {
            Ok(l) => break l,
            Err(e) if t0.elapsed().as_secs_f64() >= wait_s => {
                anyhow::bail!("--connect {addr}: cannot connect: {e} (tried for {wait_s:.0} s)")
            }
            Err(_) => std::thread::sleep(Duration::from_secs(1)),
        }
    };
    let mut session = Session::new(
        sc.planning_mission(),
        sc.planner.clone(),
        sc.objective,
        fallback,
        settings,
    );
    // The thrust estimator on the motor outputs, when the scenario's vehicle has thrusters to
    // match the autopilot's motors to.
    if sc.vehicle.as_ref().is_some_and(|v| v.thrusters.is_some()) {
        let scn = sc.clone();
        session = session.with_thrust(Box::new(move |p| {
            auv_app::govern_report::thrust_estimator(&scn, p)
        }));
    }
    // On the scenario's plane when its path is geographic: its forecast and path are then
    // where the vehicle is (else on the first fix's).
    if let Some((lat, lon)) = sc.origin_geo {
        session = session.on_plane(auv_core::current::grid::LocalTangentPlane::new(lat, lon));
    }
    let mode = if a.command {
        "commanding"
    } else {
        "advising only (dry run: no --command)"
    };
    say(&format!("govern: connected to {addr}, {mode}"), a.json);
    let start = Instant::now();
    let mut reports = Vec::new();
    let mut closed = false;
    loop {
        let now = start.elapsed().as_secs_f64();
        session.poll(now);
        for m in session.take_outgoing() {
            link.send(&m);
        }
        for e in session.take_events() {
            say(&event_line(&e), a.json);
            if let Some(w) = log.as_mut() {
                writeln!(w, "{}", event_json(&e))?;
                w.flush()?;
            }
        }
        for r in session.take_reports() {
            if r.replanned {
                say(
                    &format!("{:>9.1} s  plan     {}", r.t_s, plan_words(&r)),
                    a.json,
                );
            }
            if let Some(w) = log.as_mut() {
                writeln!(w, "{}", auv_app::govern_report::report_line(&r))?;
                w.flush()?;
            }
            reports.push(r);
        }
        if duration.is_some_and(|d| session.t_s() >= d) {
            break;
        }
        if let (Some(g), Some(since)) = (give_up, session.lost_for(now)) {
            if since >= g {
                say(
                    &format!("govern: telemetry lost for {since:.0} s: stopping"),
                    a.json,
                );
                break;
            }
        }
        // Everything that came in (waiting a little when nothing did).
        let mut first = true;
        loop {
            let got = if first {
                link.incoming()
                    .recv_timeout(Duration::from_millis(20))
                    .map_err(|e| matches!(e, std::sync::mpsc::RecvTimeoutError::Disconnected))
            } else {
                link.incoming()
                    .try_recv()
                    .map_err(|e| matches!(e, std::sync::mpsc::TryRecvError::Disconnected))
            };
            first = false;
            match got {
                Ok(Incoming::Message(h, m)) => {
                    let now = start.elapsed().as_secs_f64();
                    session.receive(now, h.system_id as u8, h.component_id, &m);
                }
                Ok(Incoming::Down(why)) => say(
                    &format!("govern: link down ({why}): connecting again"),
                    a.json,
                ),
                Ok(Incoming::Up) => say("govern: link up again", a.json),
                Err(false) => break,
                Err(true) => {
                    closed = true;
                    break;
                }
            }
        }
        if closed {
            break;
        }
    }
    if session.vehicle().is_none() {
        anyhow::bail!("--connect {addr}: no vehicle heard (no autopilot HEARTBEAT)");
    }
    let run = auv_app::govern_report::Replay::of_session(&session, reports);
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
