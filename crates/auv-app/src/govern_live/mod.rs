//! `govern --connect`: the energy governor ([`auv_core::govern`]) on a live MAVLink vehicle,
//! as a state machine without I/O ([`Session`]): messages in ([`Session::receive`]), the
//! passing of wall-clock time in ([`Session::poll`]); messages to send, events and reports out.
//! [`crate::mavlink_link`] carries the messages; [`run`] pumps them between a link and the
//! session and hands what happens to the front end, which prints it.
//!
//! What it does with an ArduSub (or any MAVLink) vehicle:
//! - **Reads** HEARTBEAT (type, mode, armed), SYS_STATUS / BATTERY_STATUS (power, energy
//!   consumed), GLOBAL_POSITION_INT (else LOCAL_POSITION_NED), ATTITUDE, VFR_HUD and
//!   MISSION_CURRENT into [`auv_core::telemetry::Sample`]s ([`auv_io::tlog::SampleAssembler`]), timed
//!   by the vehicle's `time_boot_ms`, never by the wall clock (a simulator may run faster
//!   than real time).
//! - **Downloads the mission** (MISSION_REQUEST_LIST, MISSION_COUNT, MISSION_REQUEST_INT /
//!   MISSION_ITEM_INT, MISSION_ACK; each request resent after [`LiveSettings::retry_s`] of
//!   silence, up to [`LiveSettings::retries`] times; items that come out of order are asked
//!   for again), then again every [`LiveSettings::mission_check_s`] of vehicle time, after a
//!   reboot and when the link comes back: a changed mission replaces the governor's waypoints.
//! - **Governs**: each sample goes to the [`Governor`]; its reports are published as
//!   NAMED_VALUE_FLOAT (`AE_CUR_N`, `AE_CUR_E`, `AE_SPEED`, `AE_RANGE`, `AE_ENDUR`, `AE_E_LEFT`,
//!   `AE_E_HOME`, `AE_MARGIN`: m/s, m, s, Wh) and every [`LiveSettings::status_period_s`] as
//!   a STATUSTEXT (severity INFO).
//! - **Commands** (only with [`LiveSettings::command`]): the planned speed through the water
//!   of the stretch being flown, by COMMAND_LONG `MAV_CMD_DO_CHANGE_SPEED` (param1 = 0, speed
//!   type "airspeed", which is speed through the water for a vehicle in water; param2 = the
//!   speed; param3 = -1, throttle unchanged), when it differs from the last accepted one by
//!   more than 1 %; the COMMAND_ACK is checked, the command resent (its `confirmation`
//!   counted up) when none comes.
//! - **Reserve**: when the energy back to the launch point in the estimated current plus the
//!   reserve exceeds what is left, a STATUSTEXT WARNING every [`LiveSettings::warn_period_s`];
//!   with [`ReserveAction::Return`] and commands on, once: ArduSub has no RTL mode, so the
//!   return is its GUIDED mode (custom mode 4, by `MAV_CMD_DO_SET_MODE`) with a position target
//!   at the launch point (SET_POSITION_TARGET_GLOBAL_INT, at the mission's depth) and the
//!   least-energy return's speed (DO_CHANGE_SPEED).
//! - **Survives the link**: no packet from the vehicle for [`LiveSettings::link_timeout_s`]
//!   (wall clock) is "telemetry lost": said, and nothing is commanded until it is back (the
//!   vehicle holds its last speed); a `time_boot_ms` that goes back by more than 5 s is a reboot
//!   (vehicle time and the energy count carry on, the mission is read again, the speed sent
//!   again); a position older than the last (reordered) is dropped.

use auv_core::current::grid::LocalTangentPlane;
use auv_core::estimate::motors::{MotorParams, MotorThrust};
use auv_core::govern::{Governor, Report, Settings};
use auv_core::plan::planner::Planner;
use auv_core::plan::{Mission, Objective};
use auv_io::tlog::{MissionItem, SampleAssembler, Waypoints};
use mavlink::dialects::ardupilotmega::*;
use std::sync::Arc;

/// What to do when the reserve is not enough to come back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReserveAction {
    /// Warn (STATUSTEXT WARNING, repeated).
    Warn,
    /// Warn, and (with commands on) switch the vehicle to return, once.
    Return,
}

/// What speed MAV_CMD_DO_CHANGE_SPEED carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SpeedCommand {
    /// The speed over the ground the plan implies in the estimated current (speed type 1,
    /// ground speed), sent again as the estimate moves it: what ArduSub holds whatever the
    /// speed type (its waypoint controller's horizontal speed; "airspeed is treated as ground
    /// speed for GCS compatibility"). The default.
    #[default]
    Ground,
    /// The planned speed through the water (speed type 0, airspeed), for an autopilot that
    /// holds a speed through the water (one that reads a DVL's water track or a paddle wheel).
    Water,
}

/// How the live governor runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveSettings {
    /// Send speed commands (and the return); without it nothing that changes what the vehicle
    /// does is ever sent.
    pub command: bool,
    /// The action when the reserve is not enough.
    pub reserve_action: ReserveAction,
    /// What speed the speed commands carry.
    pub speed_command: SpeedCommand,
    /// No packet from the vehicle for this long (s, wall clock) is a lost link.
    pub link_timeout_s: f64,
    /// A request or command unanswered for this long (s, wall clock) is sent again.
    pub retry_s: f64,
    /// Sends of one request or command before giving up on it.
    pub retries: u32,
    /// A STATUSTEXT summary this often (s, vehicle time).
    pub status_period_s: f64,
    /// The reserve warning repeated this often (s, vehicle time).
    pub warn_period_s: f64,
    /// The mission read again this often (s, vehicle time).
    pub mission_check_s: f64,
    /// Our system and component ids.
    pub system_id: u8,
    /// Our component id (MAV_COMP_ID_ONBOARD_COMPUTER by default).
    pub component_id: u8,
    /// No position report for this long (s, wall clock) once the vehicle is heard: the
    /// telemetry it needs is asked for (SET_MESSAGE_INTERVAL and REQUEST_DATA_STREAM at 2 Hz, as
    /// a ground station asks at connection), again every `stream_wait_s` while none comes.
    pub stream_wait_s: f64,
    /// The governor's own settings.
    pub governor: Settings,
}

/// The messages the governor reads, asked for at 2 Hz when the vehicle does not stream them:
/// SYS_STATUS, ATTITUDE, GLOBAL_POSITION_INT, MISSION_CURRENT, VFR_HUD, BATTERY_STATUS.
pub const STREAMED_IDS: [u32; 6] = [1, 30, 33, 42, 74, 147];

impl Default for LiveSettings {
    fn default() -> Self {
        Self {
            command: false,
            reserve_action: ReserveAction::Warn,
            speed_command: SpeedCommand::Ground,
            link_timeout_s: 3.0,
            retry_s: 1.0,
            retries: 5,
            status_period_s: 30.0,
            warn_period_s: 10.0,
            mission_check_s: 60.0,
            system_id: 255,
            component_id: 191,
            stream_wait_s: 3.0,
            governor: Settings::default(),
        }
    }
}

/// Something the governor did or saw, for the operator.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Vehicle time (s since the first message, carried across reboots).
    pub t_s: f64,
    /// What kind: `vehicle`, `mission`, `mission_changed`, `no_mission`, `command`,
    /// `command_failed`, `link_lost`, `link_back`, `reboot`, `return_needed`, `return`.
    pub kind: &'static str,
    /// Said in words.
    pub text: String,
}

/// ArduSub's GUIDED mode (its custom mode number), the return's mode.
pub const ARDUSUB_GUIDED: u32 = 4;

#[derive(Clone, Debug)]
enum Download {
    Idle,
    List {
        sent_s: f64,
        tries: u32,
    },
    Items {
        count: u16,
        items: Vec<MissionItem>,
        sent_s: f64,
        tries: u32,
    },
}

/// What a command in flight asks of the vehicle (to check its acknowledgement against).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Commanded {
    /// A speed: the one sent (m/s, of the settings' [`SpeedCommand`]) and the water speed
    /// planned (m/s).
    Speed {
        sent_mps: f64,
        water_mps: f64,
    },
    Mode,
}

#[derive(Clone, Debug)]
struct Pending {
    what: Commanded,
    message: COMMAND_LONG_DATA,
    sent_s: f64,
    tries: u32,
}

/// Where the reserve-aware return stands: not asked for, GUIDED asked for, or under way
/// (its position targets sent so far).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Return {
    NotAsked,
    ModeSent,
    Returning { targets_sent: u32 },
}

/// The governor of one live vehicle (see the module's documentation).
pub struct Session {
    mission: Mission,
    planner: Arc<dyn Planner>,
    objective: Objective,
    /// The scenario's waypoints `(north, east, depth)` when it has a `[path]`: the mission
    /// when the vehicle has none (on the scenario's plane with [`Session::on_plane`], else from
    /// the first fix).
    fallback: Option<Vec<[f64; 3]>>,
    settings: LiveSettings,
    vehicle: Option<(u8, u8)>,
    tracker: SampleAssembler,
    governor: Option<Governor>,
    waypoints: Option<Waypoints>,
    items: Option<Vec<MissionItem>>,
    download: Download,
    mission_pending: bool,
    last_request_s: f64,
    last_boot_ms: Option<u32>,
    time_offset_s: f64,
    t_s: f64,
    last_check_s: f64,
    last_rx_s: Option<f64>,
    last_heartbeat_s: f64,
    lost_since_s: Option<f64>,
    /// The link came back (when it was lost, wall clock; the vehicle time then).
    back: Option<(f64, f64)>,
    pending: Option<Pending>,
    commanded_mps: Option<f64>,
    return_state: Return,
    last_warn_s: f64,
    last_status_s: f64,
    vehicle_mode: Option<u32>,
    out: Vec<MavMessage>,
    events: Vec<Event>,
    reports: Vec<Report>,
    samples: usize,
    /// When a position report last came, or the vehicle was first heard (wall clock).
    last_position_rx_s: Option<f64>,
    /// When the telemetry was last asked for (wall clock), and how often.
    streams_asked: Option<(f64, u32)>,
    /// Builds the thrust estimator from the autopilot's motor parameters (the scenario's
    /// vehicle), when the session reads the motor outputs.
    thrust_builder: Option<ThrustBuilder>,
    /// The thrust estimator, once built (given to the governor when there is one).
    thrust: Option<MotorThrust>,
    /// On (what it reads) or why it is off, once decided.
    thrust_state: Option<String>,
    /// When the motor parameters were last asked for (wall clock), and how often.
    params_asked: Option<(f64, u32)>,
}

/// Builds a thrust estimator from the autopilot's motor parameters, or says why not.
pub type ThrustBuilder = Box<dyn Fn(&MotorParams) -> Result<MotorThrust, String> + Send>;

/// Motor parameters asked for this many times (every 5 s) before the thrust estimator is off.
const PARAM_TRIES: u32 = 3;

/// A value for a MAVLink field of type `float` (single precision, as the protocol sends it).
fn mavlink_f32(x: f64) -> f32 {
    x as f32
}

impl Session {
    /// A session for the scenario's `mission` (power curve, battery), planner and objective;
    /// `fallback` is the scenario's path (NED from the first fix) if it has one.
    pub fn new(
        mission: Mission,
        planner: Arc<dyn Planner>,
        objective: Objective,
        fallback: Option<Vec<[f64; 3]>>,
        settings: LiveSettings,
    ) -> Self {
        Self {
            mission,
            planner,
            objective,
            fallback,
            settings,
            vehicle: None,
            tracker: SampleAssembler::default(),
            governor: None,
            waypoints: None,
            items: None,
            download: Download::Idle,
            mission_pending: false,
            last_request_s: f64::NEG_INFINITY,
            last_boot_ms: None,
            time_offset_s: 0.0,
            t_s: 0.0,
            last_check_s: f64::NEG_INFINITY,
            last_rx_s: None,
            last_heartbeat_s: f64::NEG_INFINITY,
            lost_since_s: None,
            back: None,
            pending: None,
            commanded_mps: None,
            return_state: Return::NotAsked,
            last_warn_s: f64::NEG_INFINITY,
            last_status_s: f64::NEG_INFINITY,
            vehicle_mode: None,
            out: Vec::new(),
            events: Vec::new(),
            reports: Vec::new(),
            samples: 0,
            last_position_rx_s: None,
            streams_asked: None,
            thrust_builder: None,
            thrust: None,
            thrust_state: None,
            params_asked: None,
        }
    }

    /// Reads the motor outputs too: asks the autopilot for its motor parameters
    /// (PARAM_REQUEST_READ of [`auv_io::tlog::MOTOR_PARAM_NAMES`], read-only) and, when they
    /// come, gives the governor the thrust estimator `builder` makes of them.
    pub fn with_thrust(mut self, builder: ThrustBuilder) -> Self {
        self.thrust_builder = Some(builder);
        self
    }

    /// The thrust estimator: on (what it reads), or why it is off, once decided.
    pub fn thrust_state(&self) -> Option<&str> {
        self.thrust_state.as_deref()
    }

    /// Positions on `plane` (the scenario's path's, `Scenario::origin_geo`) instead of the
    /// first fix's: the scenario's forecast and fallback path are then where the vehicle is.
    pub fn on_plane(mut self, plane: LocalTangentPlane) -> Self {
        self.tracker = SampleAssembler::on_plane(plane);
        self
    }

    /// The vehicle governed `(system, component)`, once its heartbeat was heard.
    pub fn vehicle(&self) -> Option<(u8, u8)> {
        self.vehicle
    }

    /// Vehicle time of the latest message (s).
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The mission's waypoints as governed, once known.
    pub fn waypoints(&self) -> Option<&Waypoints> {
        self.waypoints.as_ref()
    }

    /// The last speed the vehicle accepted (m/s).
    pub fn commanded_mps(&self) -> Option<f64> {
        self.commanded_mps
    }

    /// How long (s, wall clock) the link has been lost at `now_s`, when it is.
    pub fn lost_for(&self, now_s: f64) -> Option<f64> {
        self.lost_since_s.map(|t| now_s - t)
    }

    /// Samples (position reports) governed so far.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Samples (or their fields) rejected so far by the telemetry checks.
    pub fn rejected(&self) -> auv_io::tlog::Rejected {
        self.tracker.rejected()
    }

    /// Samples whose measurements the governor left out as outliers.
    pub fn outliers(&self) -> usize {
        self.governor.as_ref().map_or(0, Governor::outliers)
    }

    /// Whether any battery figure (power, an energy count) has come.
    pub fn energy_measured(&self) -> bool {
        let l = self.tracker.latest();
        l.power_w.is_some() || l.consumed_j.is_some()
    }

    /// Messages to send, oldest first.
    pub fn take_outgoing(&mut self) -> Vec<MavMessage> {
        std::mem::take(&mut self.out)
    }

    /// Events since the last call.
    pub fn take_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    /// Reports since the last call.
    pub fn take_reports(&mut self) -> Vec<Report> {
        std::mem::take(&mut self.reports)
    }

    fn event(&mut self, kind: &'static str, text: String) {
        self.events.push(Event {
            t_s: self.t_s,
            kind,
            text,
        });
    }

    fn target(&self) -> (u8, u8) {
        self.vehicle.unwrap_or((1, 1))
    }

    /// The passing of (wall-clock) time `now_s`: our heartbeat, resends, a lost link.
    pub fn poll(&mut self, now_s: f64) {
        if now_s - self.last_heartbeat_s >= 1.0 {
            self.last_heartbeat_s = now_s;
            self.out.push(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: 0,
                mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
                autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
                base_mode: MavModeFlag::empty(),
                system_status: MavState::MAV_STATE_ACTIVE,
                mavlink_version: 3,
            }));
        }
        if let Some(rx) = self.last_rx_s {
            if self.lost_since_s.is_none() && now_s - rx > self.settings.link_timeout_s {
                self.lost_since_s = Some(rx);
                self.pending = None;
                self.download = Download::Idle;
                let held = self
                    .commanded_mps
                    .map_or("its own speed".into(), |u| format!("{u:.2} m/s"));
                self.event(
                    "link_lost",
                    format!(
                        "telemetry lost (nothing for {:.0} s): the vehicle holds {held}; nothing is commanded until it is back",
                        now_s - rx
                    ),
                );
            }
        }
        if self.lost_since_s.is_some() {
            return;
        }
        self.ask_for_streams(now_s);
        self.ask_for_params(now_s);
        // Resends.
        let (retry, retries) = (self.settings.retry_s, self.settings.retries);
        if let Some(p) = self.pending.as_mut() {
            if now_s - p.sent_s >= retry {
                if p.tries >= retries {
                    let what = p.what;
                    self.pending = None;
                    self.event(
                        "command_failed",
                        format!("no COMMAND_ACK after {retries} sends of {what:?}: not set"),
                    );
                    if what == Commanded::Mode {
                        self.return_state = Return::NotAsked;
                    }
                } else {
                    p.tries += 1;
                    p.sent_s = now_s;
                    p.message.confirmation = p.message.confirmation.saturating_add(1);
                    self.out.push(MavMessage::COMMAND_LONG(p.message.clone()));
                }
            }
        }
        let (ts, tc) = self.target();
        match &mut self.download {
            Download::List { sent_s, tries } if now_s - *sent_s >= retry => {
                if *tries >= retries {
                    self.download = Download::Idle;
                    self.event(
                        "no_mission",
                        format!("no MISSION_COUNT after {retries} requests"),
                    );
                } else {
                    *tries += 1;
                    *sent_s = now_s;
                    self.out.push(request_list(ts, tc));
                }
            }
            Download::Items {
                items,
                sent_s,
                tries,
                ..
            } if now_s - *sent_s >= retry => {
                if *tries >= retries {
                    let n = items.len();
                    self.download = Download::Idle;
                    self.event(
                        "no_mission",
                        format!("mission item {n} not sent after {retries} requests"),
                    );
                } else {
                    *tries += 1;
                    *sent_s = now_s;
                    let seq = items.len() as u16;
                    // Every other resend in the older form, for autopilots without the INT
                    // request.
                    self.out.push(if *tries % 2 == 0 {
                        request_item_float(ts, tc, seq)
                    } else {
                        request_item(ts, tc, seq)
                    });
                }
            }
            _ => {}
        }
        // The mission read again now and then.
        if matches!(self.download, Download::Idle)
            && self.vehicle.is_some()
            && (self.items.is_none() && now_s - self.last_request_s >= 5.0
                || self.t_s - self.last_check_s >= self.settings.mission_check_s)
        {
            self.start_download(now_s);
        }
    }

    /// A message from system `sys`, component `comp`, received at wall-clock time `now_s`.
    pub fn receive(&mut self, now_s: f64, sys: u8, comp: u8, message: &MavMessage) {
        // The vehicle: the first autopilot heard.
        if self.vehicle.is_none() {
            if let MavMessage::HEARTBEAT(h) = message {
                if h.autopilot != MavAutopilot::MAV_AUTOPILOT_INVALID {
                    self.vehicle = Some((sys, comp));
                    self.last_position_rx_s = Some(now_s);
                    self.event(
                        "vehicle",
                        format!("vehicle {sys}/{comp}: {:?}, {:?}", h.mavtype, h.autopilot),
                    );
                    self.start_download(now_s);
                }
            }
        }
        if self.vehicle.is_none_or(|(s, _)| s != sys) {
            return;
        }
        self.last_rx_s = Some(now_s);
        if let Some(since) = self.lost_since_s.take() {
            self.back = Some((since, self.t_s));
            self.start_download(now_s);
            // Said again, in case the vehicle forgot it.
            self.commanded_mps = None;
        }
        // Vehicle time from `time_boot_ms`; reboots and stale packets.
        let boot_ms = match message {
            MavMessage::GLOBAL_POSITION_INT(g) => Some(g.time_boot_ms),
            MavMessage::LOCAL_POSITION_NED(l) => Some(l.time_boot_ms),
            MavMessage::ATTITUDE(a) => Some(a.time_boot_ms),
            _ => None,
        };
        let mut stale = false;
        if let Some(ms) = boot_ms {
            match self.last_boot_ms {
                Some(last) if ms + 5000 < last => {
                    self.time_offset_s += last as f64 * 1e-3;
                    self.last_boot_ms = Some(ms);
                    self.t_s = self.time_offset_s + ms as f64 * 1e-3;
                    self.event(
                        "reboot",
                        "the vehicle rebooted (its boot time went back): reading the mission again"
                            .into(),
                    );
                    self.start_download(now_s);
                    self.commanded_mps = None;
                }
                // Older than the last: reordered on the way; dropped.
                Some(last) if ms < last => stale = true,
                _ => {
                    self.last_boot_ms = Some(ms);
                    self.t_s = self.time_offset_s + ms as f64 * 1e-3;
                }
            }
        }
        // Said with the vehicle's time once a timed message gives it.
        if let (Some((since, t_lost)), Some(_)) = (self.back, boot_ms) {
            self.back = None;
            self.event(
                "link_back",
                format!(
                    "telemetry back after {:.1} s ({:.1} s of wall clock): commanding again",
                    self.t_s - t_lost,
                    now_s - since
                ),
            );
        }
        if stale {
            return;
        }
        if matches!(
            message,
            MavMessage::GLOBAL_POSITION_INT(_) | MavMessage::LOCAL_POSITION_NED(_)
        ) {
            self.last_position_rx_s = Some(now_s);
        }
        match message {
            MavMessage::HEARTBEAT(h) => self.vehicle_mode = Some(h.custom_mode),
            MavMessage::MISSION_COUNT(c) => self.on_count(now_s, c.count),
            MavMessage::MISSION_ITEM_INT(_) => self.on_item(now_s, message),
            #[allow(deprecated)]
            MavMessage::MISSION_ITEM(_) => self.on_item(now_s, message),
            MavMessage::COMMAND_ACK(a) => self.on_ack(now_s, a),
            _ => {}
        }
        let t = self.t_s;
        let sample = self.tracker.update(t, message);
        if matches!(message, MavMessage::PARAM_VALUE(_))
            && self.thrust_builder.is_some()
            && self.thrust_state.is_none()
            && self.tracker.missing_motor_params().is_empty()
        {
            self.decide_thrust();
        }
        if let Some(s) = sample {
            self.on_sample(s);
        }
    }
}

mod commands;
mod download;
mod link;
mod publish;
mod run;

pub use run::{run, Limits, Progress};

use download::{request_item, request_item_float, request_list};

/// The shared test mission (the paper's power curve).
#[cfg(test)]
#[path = "../../../../tests/support/missions.rs"]
mod test_missions;

#[cfg(test)]
mod tests;
