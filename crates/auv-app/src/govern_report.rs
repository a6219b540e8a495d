//! What `govern --replay` prints: the energy governor ([`auv_core::govern`]) run over a
//! recorded telemetry log as if live, its reports as JSON lines, a summary and a table.

use auv_core::current::grid::LocalTangentPlane;
use auv_core::estimate::motors::{MotorParams, MotorThrust};
use auv_core::govern::{Governor, Report, Settings};
use auv_core::vehicle::VehicleModel;
use auv_io::InputError;
use serde::Serialize;

#[derive(Serialize)]
struct ReportJson {
    t_s: f64,
    position_ned_m: Option<[f64; 2]>,
    target: Option<u16>,
    current_ned_mps: [f64; 2],
    current_sigma_mps: f64,
    water_speed_mps: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    thrust_water_speed_mps: Option<f64>,
    energy_left_j: Option<f64>,
    planned_speed_mps: Option<f64>,
    planned_range_m: f64,
    planned_endurance_s: f64,
    planned_reaches_end: bool,
    energy_home_j: Option<f64>,
    home_speed_mps: Option<f64>,
    reserve_margin_j: Option<f64>,
    return_needed: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    power_hotel_w: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    power_scale: Option<f64>,
    change_detected: bool,
    replanned: bool,
}

impl From<&Report> for ReportJson {
    fn from(r: &Report) -> Self {
        Self::new(r, true)
    }
}

impl ReportJson {
    /// The report; with `energy_known` false (no battery telemetry) its energy left, margin
    /// and return are unknown (`null`).
    fn new(r: &Report, energy_known: bool) -> Self {
        let known = |x: f64| (energy_known && x.is_finite()).then_some(x);
        Self {
            t_s: r.t_s,
            position_ned_m: r.position_ned_m,
            target: r.target,
            current_ned_mps: r.current_ned_mps,
            current_sigma_mps: r.current_sigma_mps,
            water_speed_mps: r.water_speed_mps,
            thrust_water_speed_mps: r.thrust_water_speed_mps,
            energy_left_j: known(r.energy_left_j),
            planned_speed_mps: r.planned_speed_mps,
            planned_range_m: r.planned_range_m,
            planned_endurance_s: r.planned_endurance_s,
            planned_reaches_end: r.planned_reaches_end,
            energy_home_j: r.energy_home_j.is_finite().then_some(r.energy_home_j),
            home_speed_mps: r.home_speed_mps,
            reserve_margin_j: known(r.reserve_margin_j),
            return_needed: energy_known.then(|| r.return_needed()),
            power_hotel_w: r.power_hotel_w,
            power_scale: r.power_scale,
            change_detected: r.change_detected,
            replanned: r.replanned,
        }
    }
}

#[derive(Serialize)]
struct SummaryJson {
    file: String,
    waypoints: usize,
    mission_from: &'static str,
    reports: usize,
    replans: usize,
    changes_detected: usize,
    first_return_needed_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    thrust_estimator: Option<String>,
    energy_measured: bool,
    legs_from: &'static str,
    retimed: usize,
    flights: usize,
    flight: usize,
    rejected: std::collections::BTreeMap<&'static str, usize>,
    last: Option<ReportJson>,
    replan_reports: Vec<ReportJson>,
}

/// The governor run over a log.
pub struct Replay {
    /// Samples in the log.
    pub samples: usize,
    /// Waypoints of the mission governed.
    pub waypoints: usize,
    /// Where the mission came from: `log` (its downloaded items) or `scenario`.
    pub mission_from: &'static str,
    /// Every report, in order.
    pub reports: Vec<Report>,
    /// The thrust estimator on the motor outputs: on (what it reads), or why it is off, when
    /// the autopilot's motor parameters were heard.
    pub thrust_estimator: Option<String>,
    /// What the telemetry checks did, one line (empty when they found nothing).
    pub checks: String,
    /// Packets retimed by the autopilot's clock.
    pub retimed: usize,
    /// Flights in the log (where its time goes back), and the one replayed (1-based).
    pub flights: usize,
    /// The flight replayed.
    pub flight: usize,
    /// Samples (or fields) rejected, by check.
    pub rejected: auv_io::tlog::Rejected,
    /// Samples whose velocity the governor left out as an outlier.
    pub outliers: usize,
    /// Whether the legs were inferred from the positions (the log has no MISSION_CURRENT).
    pub inferred_legs: bool,
    /// Whether the log has any battery figure (power or an energy count): without, the energy
    /// left is unknown and the reserve cannot be judged.
    pub energy_measured: bool,
}

/// The thrust estimator for a vehicle of the scenario's `[vehicle]` (eight thrusters) under
/// the autopilot's motor parameters `params`, or why there is none.
pub fn thrust_estimator(
    sc: &auv_io::Scenario,
    params: &MotorParams,
) -> Result<MotorThrust, String> {
    let v = sc
        .vehicle
        .as_ref()
        .ok_or("off: the scenario names no [vehicle] to balance the thrust with")?;
    let thrusters = v
        .thrusters
        .as_ref()
        .ok_or("off: the scenario's vehicle has no [[thrusters]]")?;
    let model = VehicleModel::new(v.params.clone()).map_err(|e| format!("off: {}", e.reason))?;
    MotorThrust::new(model, thrusters, *params).map_err(|e| format!("off: {e}"))
}

/// What the summary says of a thrust estimator that is on.
pub const THRUST_ON: &str = "on: the motor outputs (SERVO_OUTPUT_RAW) of a VECTORED_6DOF frame";

/// Runs the governor of scenario `sc` with `settings` over the telemetry log `bytes` (named
/// `name`): its mission is the one the log holds (MISSION_ITEM_INT), else the scenario path's
/// NED waypoints from the log's first fix.
pub fn replay(
    sc: &auv_io::Scenario,
    name: &str,
    bytes: &[u8],
    settings: Settings,
) -> Result<Replay, InputError> {
    replay_flight(sc, name, bytes, None, settings)
}

/// [`replay`] of one flight of the log (`flight`, 1-based; `None`: the one with the most
/// position reports, see [`auv_io::tlog_time::read_flight`]).
pub fn replay_flight(
    sc: &auv_io::Scenario,
    name: &str,
    bytes: &[u8],
    flight: Option<usize>,
    settings: Settings,
) -> Result<Replay, InputError> {
    let f = auv_io::tlog_time::read_flight(name, bytes, flight)?;
    let checks = f.checks_line();
    let (samples, vehicle, items) = (f.samples, f.vehicle, f.mission);
    let plane = vehicle
        .origin_geo
        .map(|(lat, lon)| LocalTangentPlane::new(lat, lon));
    let from_log = plane
        .map(|pl| auv_io::tlog::Waypoints::new(&items, &pl))
        .filter(|w| w.ned_m.len() >= 2);
    let depth_m = sc.mission.path.points().first().map_or(0.0, |p| p.z);
    let (waypoints, mission_from, depth_m) = match &from_log {
        Some(w) => (w.ned_m.clone(), "log", w.depth_m),
        None => {
            let pts = sc.mission.path.points();
            (
                pts.iter().map(|p| [p.x, p.y]).collect(),
                "scenario",
                depth_m,
            )
        }
    };
    let n = waypoints.len();
    let mut g = Governor::new(
        sc.planning_mission(),
        sc.planner.clone(),
        sc.objective,
        waypoints,
        depth_m,
        settings,
    );
    if let Some(h) = from_log.as_ref().and_then(|w| w.home_ned_m) {
        g.set_home(h);
    }
    let thrust = vehicle
        .motor_params
        .map(|p| match thrust_estimator(sc, &p) {
            Ok(t) => {
                g.set_thrust(t);
                THRUST_ON.to_string()
            }
            Err(why) => why,
        });
    // The log's mission items to the governor's waypoints.
    // A mission item beyond the mission is not one (damaged): the last one is kept. One
    // past the last item is the mission done, as ArduPilot reports it.
    let mut rejected = vehicle.rejected;
    let mut last_target = None;
    let mut samples: Vec<_> = samples
        .into_iter()
        .map(|mut s| {
            if let Some(w) = &from_log {
                match s.mission_seq {
                    Some(seq) if seq as usize > w.target_of_seq.len() => {
                        rejected.mission_seq += 1;
                        s.mission_seq = last_target;
                    }
                    seq => {
                        s.mission_seq = w.target(seq);
                        last_target = s.mission_seq;
                    }
                }
            }
            s
        })
        .collect();
    // No MISSION_CURRENT in the log: the leg from the position along the mission (ArduPilot's
    // item 0, home, is never flown to).
    let mut inferred_legs = false;
    if let Some(w) = from_log
        .as_ref()
        .filter(|_| samples.iter().all(|s| s.mission_seq.is_none()))
    {
        let first = usize::from(w.home_ned_m.is_some());
        let mut legs = auv_core::govern::LegFollower::new(&w.ned_m, first);
        for s in &mut samples {
            s.mission_seq = s.position_ned_m.and_then(|p| legs.target(p));
        }
        inferred_legs = true;
    }
    let reports = samples.iter().filter_map(|s| g.tick(s)).collect();
    Ok(Replay {
        samples: samples.len(),
        waypoints: n,
        mission_from,
        reports,
        thrust_estimator: thrust,
        checks,
        retimed: f.time.retimed,
        flights: f.time.flights.len(),
        flight: f.chosen,
        rejected,
        outliers: g.outliers(),
        inferred_legs,
        energy_measured: samples
            .iter()
            .any(|s| s.power_w.is_some() || s.consumed_j.is_some()),
    })
}

impl Replay {
    /// What a live session (`govern --connect`) governed, its `reports` in order: the same
    /// summary as a replay's, of a link timed by the vehicle's own clock (no log time to check,
    /// one flight).
    pub fn of_session(session: &crate::govern_live::Session, reports: Vec<Report>) -> Self {
        Self {
            samples: session.samples(),
            waypoints: session.waypoints().map_or(0, |w| w.ned_m.len()),
            mission_from: "vehicle",
            reports,
            thrust_estimator: session.thrust_state().map(str::to_string),
            checks: String::new(),
            retimed: 0,
            flights: 1,
            flight: 1,
            rejected: session.rejected(),
            outliers: session.outliers(),
            inferred_legs: false,
            energy_measured: session.energy_measured(),
        }
    }
}

/// One report as a JSON line (no newline).
pub fn report_line(r: &Report) -> String {
    serde_json::to_string(&ReportJson::from(r)).expect("a report serializes")
}

/// [`report_line`], with the energy unknown (`null`) when `energy_known` is false.
pub fn report_line_known(r: &Report, energy_known: bool) -> String {
    serde_json::to_string(&ReportJson::new(r, energy_known)).expect("a report serializes")
}

impl Replay {
    fn summary(&self, name: &str) -> SummaryJson {
        let known = self.energy_measured;
        SummaryJson {
            file: name.to_string(),
            waypoints: self.waypoints,
            mission_from: self.mission_from,
            reports: self.reports.len(),
            replans: self.reports.iter().filter(|r| r.replanned).count(),
            changes_detected: self.reports.iter().filter(|r| r.change_detected).count(),
            first_return_needed_s: self
                .reports
                .iter()
                .find(|r| known && r.return_needed())
                .map(|r| r.t_s),
            thrust_estimator: self.thrust_estimator.clone(),
            energy_measured: known,
            legs_from: if self.inferred_legs {
                "positions"
            } else {
                "MISSION_CURRENT"
            },
            retimed: self.retimed,
            flights: self.flights,
            flight: self.flight,
            rejected: {
                let mut r = self.rejected.nonzero();
                if self.outliers > 0 {
                    r.insert("outlier", self.outliers);
                }
                r
            },
            last: self.reports.last().map(|r| ReportJson::new(r, known)),
            replan_reports: self
                .reports
                .iter()
                .filter(|r| r.replanned)
                .map(|r| ReportJson::new(r, known))
                .collect(),
        }
    }

    /// The `govern --replay --json` object.
    pub fn json(&self, name: &str) -> String {
        serde_json::to_string_pretty(&self.summary(name)).expect("a summary serializes")
    }

    /// The readable table: the re-plans, and when the reserve first asked for the return.
    pub fn table(&self, name: &str) -> String {
        let s = self.summary(name);
        let mut t = format!(
            "{name}: {} samples, {} reports, {} re-plans, {} changes of the current detected; mission of {} waypoints from the {}\n",
            self.samples, s.reports, s.replans, s.changes_detected, s.waypoints, s.mission_from
        );
        t.push_str(
            "     t_s  current_n  current_e  speed_m/s  energy_left_kJ  home_kJ  margin_kJ\n",
        );
        for r in &s.replan_reports {
            t.push_str(&format!(
                "{:>8.1} {:>10.3} {:>10.3} {:>10} {:>15} {:>8} {:>10}\n",
                r.t_s,
                r.current_ned_mps[0],
                r.current_ned_mps[1],
                r.planned_speed_mps
                    .map_or("-".into(), |u| format!("{u:.3}")),
                r.energy_left_j
                    .map_or("-".into(), |e| format!("{:.2}", e / 1e3)),
                r.energy_home_j
                    .map_or("-".into(), |e| format!("{:.2}", e / 1e3)),
                r.reserve_margin_j
                    .map_or("-".into(), |e| format!("{:.2}", e / 1e3)),
            ));
        }
        t.push_str(&match s.first_return_needed_s {
            _ if !self.energy_measured => "no battery telemetry (SYS_STATUS or BATTERY_STATUS voltage and current, or an energy count): the energy left is unknown and the reserve cannot be judged\n".to_string(),
            Some(ts) => format!("the reserve asks for the return from t = {ts:.1} s\n"),
            None => "the reserve never asks for the return\n".to_string(),
        });
        if self.inferred_legs {
            t.push_str("no MISSION_CURRENT in the log: the leg flown is inferred from the position along the mission\n");
        }
        t.push_str(&self.checks);
        if let Some(line) = self.reports.last().and_then(learnt_line) {
            t.push_str(&line);
        }
        if let Some(te) = &self.thrust_estimator {
            t.push_str(&format!("thrust estimator {te}\n"));
        }
        t
    }
}

/// The learnt power curve of a report, as one line, when the governor learns it.
pub fn learnt_line(r: &Report) -> Option<String> {
    Some(format!(
        "power curve learnt: hotel {:.1} W, propulsion x {:.3} the scenario's\n",
        r.power_hotel_w?, r.power_scale?
    ))
}
