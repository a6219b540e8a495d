//! A live session run on a link: connected (with retries while the vehicle or its router comes
//! up), messages pumped between the link and the [`Session`] until the duration has been
//! governed, the telemetry has been lost for too long, the link closes, or the caller stops it.
//! What happens on the way is handed to the caller as [`Progress`]: the command-line tool
//! prints it, a web page would stream it.

use super::{Event, LiveSettings, Session};
use crate::govern_report::Replay;
use crate::mavlink_link::{Incoming, Link};
use crate::Error;
use auv_core::govern::Report;
use auv_io::Scenario;
use std::time::{Duration, Instant};

/// When a live run stops (besides the link closing and the caller's interruption).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Limits {
    /// Stop after this much vehicle time governed (s), counted from the first telemetry
    /// sample; `None`: run until stopped.
    pub duration_s: Option<f64>,
    /// Stop when the telemetry has been lost for this long (s, wall clock); `None`: wait.
    pub give_up_after_s: Option<f64>,
    /// How long to keep trying to connect (s); `None`: 10 s, or `give_up_after_s`.
    pub connect_for_s: Option<f64>,
}

/// What happened during a live run, as it happens.
#[derive(Debug)]
pub enum Progress<'a> {
    /// Connected to the link.
    Connected,
    /// The session said something (mission read, command acknowledged, reserve warning, ...).
    Event(&'a Event),
    /// The governor reported (each telemetry sample's report).
    Report(&'a Report),
    /// The link dropped; the link reconnects by itself.
    LinkDown(&'a str),
    /// The link is back.
    LinkUp,
    /// The telemetry has been lost this long (s) and the run stops.
    GivingUp(f64),
}

/// Runs the governor of `sc` on the vehicle at `address` (as MAVProxy and pymavlink write it;
/// `flag` names it in errors) with `settings`, until `limits` or the link end it, or
/// `on` returns an error (an interruption, a log that cannot be written), which is returned.
/// Its summary is what `govern --connect` prints; a run in which no vehicle was heard, or no
/// telemetry sample governed, is a failure.
pub fn run(
    sc: &Scenario,
    (flag, address): (&str, &str),
    settings: LiveSettings,
    limits: Limits,
    mut on: impl FnMut(Progress<'_>) -> Result<(), Error>,
) -> Result<Replay, Error> {
    let parsed = crate::mavlink_link::parse_address(flag, address)?;
    let fallback = sc.path_given.then(|| {
        sc.mission
            .path
            .points()
            .iter()
            .map(|p| [p.x, p.y, p.z])
            .collect()
    });
    // The vehicle (or its router) may not be up yet: tried each second.
    let wait_s = limits
        .connect_for_s
        .or(limits.give_up_after_s)
        .unwrap_or(10.0);
    let tried = Instant::now();
    let link = loop {
        match Link::connect(&parsed, settings.system_id, settings.component_id) {
            Ok(l) => break l,
            Err(e) if tried.elapsed().as_secs_f64() >= wait_s => {
                return Err(Error::Failed(format!(
                    "{flag} {address}: cannot connect: {e} (tried for {wait_s:.0} s)"
                )))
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
            crate::govern_report::thrust_estimator(&scn, p)
        }));
    }
    // On the scenario's plane when its path is geographic: its forecast and path are then
    // where the vehicle is (else on the first fix's).
    if let Some((lat, lon)) = sc.origin_geo {
        session = session.on_plane(auv_core::current::grid::LocalTangentPlane::new(lat, lon));
    }
    on(Progress::Connected)?;
    let start = Instant::now();
    let mut reports = Vec::new();
    // The vehicle time of the first sample governed: `duration_s` counts from it, not from
    // the vehicle's boot.
    let mut first_t_s: Option<f64> = None;
    'run: loop {
        let now = start.elapsed().as_secs_f64();
        session.poll(now);
        for m in session.take_outgoing() {
            link.send(&m);
        }
        for e in session.take_events() {
            on(Progress::Event(&e))?;
        }
        for r in session.take_reports() {
            on(Progress::Report(&r))?;
            reports.push(r);
        }
        if session.samples() > 0 {
            let t = session.t_s();
            let first = *first_t_s.get_or_insert(t);
            if limits.duration_s.is_some_and(|d| t - first >= d) {
                break;
            }
        }
        if let (Some(g), Some(since)) = (limits.give_up_after_s, session.lost_for(now)) {
            if since >= g {
                on(Progress::GivingUp(since))?;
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
                Ok(Incoming::Down(why)) => on(Progress::LinkDown(&why))?,
                Ok(Incoming::Up) => on(Progress::LinkUp)?,
                Err(false) => break,
                Err(true) => break 'run,
            }
        }
    }
    if session.vehicle().is_none() {
        return Err(Error::Failed(format!(
            "{flag} {address}: no vehicle heard (no autopilot HEARTBEAT)"
        )));
    }
    if session.samples() == 0 {
        return Err(Error::Failed(format!(
            "{flag} {address}: the vehicle was heard but no telemetry sample was governed (no position, attitude or battery reports: is the vehicle streaming?)"
        )));
    }
    Ok(Replay::of_session(&session, reports))
}
