//! `govern --connect`: the energy governor ([`auv_core::govern`]) on a live MAVLink vehicle,
//! as a state machine without I/O ([`Session`]): messages in ([`Session::receive`]), the
//! passing of wall-clock time in ([`Session::poll`]); messages to send, events and reports out.
//! [`crate::mavlink_link`] carries the messages; the binary prints.
//!
//! What it does with an ArduSub (or any MAVLink) vehicle:
//! - **Reads** HEARTBEAT (type, mode, armed), SYS_STATUS / BATTERY_STATUS (power, energy
//!   consumed), GLOBAL_POSITION_INT (else LOCAL_POSITION_NED), ATTITUDE, VFR_HUD and
//!   MISSION_CURRENT into [`auv_core::telemetry::Sample`]s ([`auv_io::tlog::Tracker`]), timed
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
use auv_io::tlog::{MissionItem, Tracker, Waypoints};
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

/// How the live governor runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveSettings {
    /// Send speed commands (and the return); without it nothing that changes what the vehicle
    /// does is ever sent.
    pub command: bool,
    /// The action when the reserve is not enough.
    pub reserve_action: ReserveAction,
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

#[derive(Clone, Copy, Debug, PartialEq)]
enum What {
    Speed(f64),
    Mode,
}

#[derive(Clone, Debug)]
struct Pending {
    what: What,
    message: COMMAND_LONG_DATA,
    sent_s: f64,
    tries: u32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Return {
    No,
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
    tracker: Tracker,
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
    retur: Return,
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

fn f32s(x: f64) -> f32 {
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
            tracker: Tracker::default(),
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
            retur: Return::No,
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

    /// Asks for the motor parameters not heard yet, every 5 s, [`PARAM_TRIES`] times; then
    /// decides with what came.
    fn ask_for_params(&mut self, now_s: f64) {
        if self.thrust_builder.is_none() || self.thrust_state.is_some() || self.vehicle.is_none() {
            return;
        }
        if self.params_asked.is_some_and(|(t, _)| now_s - t < 5.0) {
            return;
        }
        let n = self.params_asked.map_or(1, |(_, n)| n + 1);
        if n > PARAM_TRIES {
            self.decide_thrust();
            return;
        }
        self.params_asked = Some((now_s, n));
        let (ts, tc) = self.target();
        for name in self.tracker.missing_motor_params() {
            self.out
                .push(MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                    param_index: -1,
                    target_system: ts,
                    target_component: tc,
                    param_id: name.into(),
                }));
        }
    }

    /// The thrust estimator from the parameters heard: on, or off and why (said once).
    fn decide_thrust(&mut self) {
        let Some(build) = self.thrust_builder.as_ref() else {
            return;
        };
        let state = match self.tracker.motor_params() {
            None => Err("off: the autopilot did not say FRAME_CONFIG and MOT_n_DIRECTION".into()),
            Some(p) => build(&p),
        };
        let text = match state {
            Ok(t) => {
                if let Some(g) = self.governor.as_mut() {
                    g.set_thrust(t.clone());
                }
                self.thrust = Some(t);
                crate::govern_report::THRUST_ON.to_string()
            }
            Err(why) => why,
        };
        self.event("thrust", format!("thrust estimator {text}"));
        self.thrust_state = Some(text);
    }

    /// Positions on `plane` (the scenario's path's, `Scenario::origin_geo`) instead of the
    /// first fix's: the scenario's forecast and fallback path are then where the vehicle is.
    pub fn on_plane(mut self, plane: LocalTangentPlane) -> Self {
        self.tracker = Tracker::on_plane(plane);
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
                    if what == What::Mode {
                        self.retur = Return::No;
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

    /// The vehicle is heard but sends no positions (an autopilot that streams only what a
    /// ground station asks for, as ArduPilot on a port whose SRn_ rates are 0): ask for what
    /// the governor reads. Telemetry rates only: nothing the vehicle does changes.
    fn ask_for_streams(&mut self, now_s: f64) {
        let Some(last) = self.last_position_rx_s else {
            return;
        };
        let wait = self.settings.stream_wait_s;
        // Something comes (its heartbeat at least): a silent link is lost, not quiet.
        let hearing = self
            .last_rx_s
            .is_some_and(|rx| now_s - rx < self.settings.link_timeout_s.min(2.0));
        if !hearing
            || now_s - last < wait
            || self.streams_asked.is_some_and(|(t, _)| now_s - t < wait)
        {
            return;
        }
        let n = self.streams_asked.map_or(1, |(_, n)| n + 1);
        self.streams_asked = Some((now_s, n));
        if n == 1 {
            self.event(
                "streams",
                format!(
                    "no position telemetry for {wait:.0} s: asking the vehicle to stream it at 2 Hz"
                ),
            );
        }
        let (ts, tc) = self.target();
        for id in STREAMED_IDS {
            self.out.push(MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
                target_system: ts,
                target_component: tc,
                command: MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
                confirmation: 0,
                param1: id as f32,
                param2: 500_000.0,
                param3: 0.0,
                param4: 0.0,
                param5: 0.0,
                param6: 0.0,
                param7: 0.0,
            }));
        }
        self.out.push(request_streams(ts, tc));
    }

    fn start_download(&mut self, now_s: f64) {
        let (ts, tc) = self.target();
        self.last_check_s = self.t_s;
        self.last_request_s = now_s;
        self.download = Download::List {
            sent_s: now_s,
            tries: 1,
        };
        self.out.push(request_list(ts, tc));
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

    fn on_count(&mut self, now_s: f64, count: u16) {
        if !matches!(self.download, Download::List { .. }) {
            return;
        }
        let (ts, tc) = self.target();
        if count == 0 {
            self.download = Download::Idle;
            self.mission_read(Vec::new());
            return;
        }
        self.download = Download::Items {
            count,
            items: Vec::with_capacity(count as usize),
            sent_s: now_s,
            tries: 1,
        };
        self.out.push(request_item(ts, tc, 0));
    }

    fn on_item(&mut self, now_s: f64, message: &MavMessage) {
        let Some(it) = MissionItem::from_message(message) else {
            return;
        };
        let (ts, tc) = self.target();
        let Download::Items {
            count,
            items,
            sent_s,
            tries,
        } = &mut self.download
        else {
            return;
        };
        if it.seq as usize != items.len() {
            // Out of order (or a resend's duplicate): ask for the one wanted.
            return;
        }
        items.push(it);
        *sent_s = now_s;
        *tries = 1;
        if items.len() < *count as usize {
            let seq = items.len() as u16;
            self.out.push(request_item(ts, tc, seq));
            return;
        }
        let items = std::mem::take(items);
        self.download = Download::Idle;
        self.out.push(MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: ts,
            target_component: tc,
            mavtype: MavMissionResult::MAV_MISSION_ACCEPTED,
        }));
        self.mission_read(items);
    }

    /// A whole mission read from the vehicle.
    fn mission_read(&mut self, items: Vec<MissionItem>) {
        if self.items.as_ref() == Some(&items) {
            return;
        }
        let first = self.items.is_none();
        let n = items.iter().filter(|i| i.is_waypoint()).count();
        self.items = Some(items);
        self.mission_pending = true;
        self.apply_mission();
        let kind = if first { "mission" } else { "mission_changed" };
        let text = if first {
            format!("mission read: {n} waypoints")
        } else {
            format!("the mission changed on the vehicle: {n} waypoints, planning again")
        };
        self.event(kind, text);
    }

    /// Whether the vehicle's HOME_POSITION is not the launch point governed.
    fn home_moved(&self) -> bool {
        match (
            self.tracker.home_geo(),
            self.tracker.plane(),
            &self.waypoints,
        ) {
            (Some((lat, lon)), Some(p), Some(w)) => {
                let (n, e) = p.to_ned(lat, lon);
                w.home_ned_m != Some([n, e])
            }
            _ => false,
        }
    }

    /// The downloaded mission (or the scenario's path) to the governor, once a fix gives
    /// the plane.
    fn apply_mission(&mut self) {
        let Some(plane) = self.tracker.plane() else {
            return;
        };
        let Some(items) = &self.items else {
            return;
        };
        self.mission_pending = false;
        let mut w = Waypoints::new(items, &plane);
        // The launch point: the vehicle's HOME_POSITION, else its mission's item 0.
        if let Some((lat, lon)) = self.tracker.home_geo() {
            let (n, e) = plane.to_ned(lat, lon);
            w.home_ned_m = Some([n, e]);
        }
        if w.ned_m.len() < 2 {
            match &self.fallback {
                Some(pts) => {
                    w = Waypoints {
                        ned_m: pts.iter().map(|p| [p[0], p[1]]).collect(),
                        target_of_seq: Vec::new(),
                        depth_m: pts.first().map_or(0.0, |p| p[2]),
                        home_ned_m: self.tracker.home_geo().map(|(lat, lon)| {
                            let (n, e) = plane.to_ned(lat, lon);
                            [n, e]
                        }),
                    };
                    self.event(
                        "no_mission",
                        "the vehicle has no mission: governing the scenario's path from the first fix".into(),
                    );
                }
                None => {
                    self.event(
                        "no_mission",
                        "the vehicle has no mission (and the scenario no [path]): waiting for one"
                            .into(),
                    );
                    self.waypoints = None;
                    return;
                }
            }
        }
        match &mut self.governor {
            Some(g) => {
                g.set_waypoints(w.ned_m.clone(), w.depth_m);
                if let Some(h) = w.home_ned_m {
                    g.set_home(h);
                }
            }
            None => {
                let mut g = Governor::new(
                    self.mission.clone(),
                    self.planner.clone(),
                    self.objective,
                    w.ned_m.clone(),
                    w.depth_m,
                    self.settings.governor,
                );
                if let Some(h) = w.home_ned_m {
                    g.set_home(h);
                }
                if let Some(t) = &self.thrust {
                    g.set_thrust(t.clone());
                }
                self.governor = Some(g);
            }
        }
        self.waypoints = Some(w);
    }

    fn on_ack(&mut self, now_s: f64, a: &COMMAND_ACK_DATA) {
        let Some(p) = self.pending.clone() else {
            return;
        };
        if a.command != p.message.command {
            return;
        }
        match a.result {
            MavResult::MAV_RESULT_ACCEPTED => {
                self.pending = None;
                match p.what {
                    What::Speed(u) => {
                        self.commanded_mps = Some(u);
                        self.event(
                            "command",
                            format!("speed {u:.3} m/s through the water accepted"),
                        );
                    }
                    What::Mode => {
                        self.retur = Return::Returning { targets_sent: 0 };
                        self.event(
                            "return",
                            "GUIDED accepted: returning to the launch point".into(),
                        );
                        self.send_home_target();
                    }
                }
            }
            MavResult::MAV_RESULT_IN_PROGRESS | MavResult::MAV_RESULT_TEMPORARILY_REJECTED => {
                // Asked again after the retry time.
                if let Some(p) = self.pending.as_mut() {
                    p.sent_s = now_s;
                }
            }
            r => {
                self.pending = None;
                if p.what == What::Mode {
                    self.retur = Return::No;
                }
                if let What::Speed(u) = p.what {
                    // Not asked again for the same speed.
                    self.commanded_mps = Some(u);
                }
                self.event(
                    "command_failed",
                    format!("the vehicle refused {:?}: {r:?}", p.what),
                );
            }
        }
    }

    fn command(&mut self, what: What, command: MavCmd, params: [f32; 7]) {
        let (ts, tc) = self.target();
        let message = COMMAND_LONG_DATA {
            param1: params[0],
            param2: params[1],
            param3: params[2],
            param4: params[3],
            param5: params[4],
            param6: params[5],
            param7: params[6],
            command,
            target_system: ts,
            target_component: tc,
            confirmation: 0,
        };
        self.out.push(MavMessage::COMMAND_LONG(message.clone()));
        self.pending = Some(Pending {
            what,
            message,
            sent_s: self.last_rx_s.unwrap_or(0.0),
            tries: 1,
        });
    }

    fn command_speed(&mut self, u: f64) {
        self.command(
            What::Speed(u),
            MavCmd::MAV_CMD_DO_CHANGE_SPEED,
            [0.0, f32s(u), -1.0, 0.0, 0.0, 0.0, 0.0],
        );
    }

    fn send_home_target(&mut self) {
        let (Some(plane), Some(w)) = (self.tracker.plane(), &self.waypoints) else {
            return;
        };
        let home = w
            .home_ned_m
            .or(w.ned_m.first().copied())
            .unwrap_or([0.0; 2]);
        let (lat, lon) = plane.to_geo(home[0], home[1]);
        let (ts, tc) = self.target();
        self.out.push(MavMessage::SET_POSITION_TARGET_GLOBAL_INT(
            SET_POSITION_TARGET_GLOBAL_INT_DATA {
                time_boot_ms: self.last_boot_ms.unwrap_or(0),
                lat_int: (lat * 1e7).round() as i32,
                lon_int: (lon * 1e7).round() as i32,
                alt: f32s(-w.depth_m),
                vx: 0.0,
                vy: 0.0,
                vz: 0.0,
                afx: 0.0,
                afy: 0.0,
                afz: 0.0,
                yaw: 0.0,
                yaw_rate: 0.0,
                type_mask: PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VX_IGNORE
                    | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VY_IGNORE
                    | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_VZ_IGNORE
                    | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AX_IGNORE
                    | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AY_IGNORE
                    | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AZ_IGNORE
                    | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE
                    | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE,
                target_system: ts,
                target_component: tc,
                coordinate_frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
            },
        ));
        if let Return::Returning { targets_sent } = &mut self.retur {
            *targets_sent += 1;
        }
    }

    fn on_sample(&mut self, mut s: auv_core::telemetry::Sample) {
        // A HOME_POSITION heard after the mission was applied moves the launch point.
        if self.mission_pending || self.home_moved() {
            self.apply_mission();
        }
        let Some(w) = &self.waypoints else {
            return;
        };
        s.mission_seq = if w.target_of_seq.is_empty() {
            s.mission_seq
        } else {
            w.target(s.mission_seq)
        };
        let Some(g) = self.governor.as_mut() else {
            return;
        };
        self.samples += 1;
        let Some(r) = g.tick(&s) else {
            return;
        };
        self.publish(&r);
        self.reports.push(r);
    }

    fn publish(&mut self, r: &Report) {
        let wh = |j: f64| j / 3600.0;
        let values = [
            ("AE_CUR_N", r.current_ned_mps[0]),
            ("AE_CUR_E", r.current_ned_mps[1]),
            ("AE_SPEED", r.planned_speed_mps.unwrap_or(f64::NAN)),
            ("AE_RANGE", r.planned_range_m),
            ("AE_ENDUR", r.planned_endurance_s),
            ("AE_E_LEFT", wh(r.energy_left_j)),
            ("AE_E_HOME", wh(r.energy_home_j)),
            ("AE_MARGIN", wh(r.reserve_margin_j)),
        ];
        // The learnt power curve, when the governor learns it (W, and a factor).
        let learnt = [("AE_HOTEL", r.power_hotel_w), ("AE_PSCALE", r.power_scale)];
        let learnt = learnt.into_iter().filter_map(|(n, v)| Some((n, v?)));
        let ms = self.last_boot_ms.unwrap_or(0);
        for (name, v) in values.into_iter().chain(learnt) {
            self.out
                .push(MavMessage::NAMED_VALUE_FLOAT(NAMED_VALUE_FLOAT_DATA {
                    time_boot_ms: ms,
                    value: f32s(v),
                    name: name.into(),
                }));
        }
        if r.t_s - self.last_status_s >= self.settings.status_period_s {
            self.last_status_s = r.t_s;
            let speed = r
                .planned_speed_mps
                .map_or("-".into(), |u| format!("{u:.2}"));
            self.statustext(
                MavSeverity::MAV_SEVERITY_INFO,
                &format!(
                    "AE cur {:.2}N {:.2}E spd {speed} rng {:.1}km mrg {:.0}Wh",
                    r.current_ned_mps[0],
                    r.current_ned_mps[1],
                    r.planned_range_m / 1e3,
                    wh(r.reserve_margin_j).max(-1e9),
                ),
            );
        }
        let live = self.lost_since_s.is_none();
        if r.return_needed() {
            if r.t_s - self.last_warn_s >= self.settings.warn_period_s {
                self.last_warn_s = r.t_s;
                let m = if r.reserve_margin_j.is_finite() {
                    format!("{:.1} Wh short", -wh(r.reserve_margin_j))
                } else {
                    "cannot make it back".into()
                };
                self.statustext(
                    MavSeverity::MAV_SEVERITY_WARNING,
                    &format!("AE: RESERVE LOW, return now ({m})"),
                );
                self.event(
                    "return_needed",
                    format!("the reserve asks for the return: {m} to come back with it"),
                );
            }
            if live
                && self.settings.command
                && self.settings.reserve_action == ReserveAction::Return
                && self.retur == Return::No
                && self.pending.is_none()
            {
                self.retur = Return::ModeSent;
                self.command(
                    What::Mode,
                    MavCmd::MAV_CMD_DO_SET_MODE,
                    [
                        MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits() as f32,
                        ARDUSUB_GUIDED as f32,
                        0.0,
                        0.0,
                        0.0,
                        0.0,
                        0.0,
                    ],
                );
                return;
            }
        }
        if !(live && self.settings.command) || self.pending.is_some() {
            return;
        }
        match self.retur {
            Return::No => {
                if let Some(u) = r.planned_speed_mps {
                    if self
                        .commanded_mps
                        .is_none_or(|c| (c - u).abs() > 0.01 * u.max(0.1))
                    {
                        self.command_speed(u);
                    }
                }
            }
            Return::Returning { targets_sent } => {
                if targets_sent < 3 {
                    self.send_home_target();
                }
                if let Some(u) = r.home_speed_mps {
                    if self
                        .commanded_mps
                        .is_none_or(|c| (c - u).abs() > 0.01 * u.max(0.1))
                    {
                        self.command_speed(u);
                    }
                }
            }
            Return::ModeSent => {}
        }
    }

    fn statustext(&mut self, severity: MavSeverity, text: &str) {
        self.out.push(MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity,
            text: text.into(),
        }));
    }
}

fn request_list(ts: u8, tc: u8) -> MavMessage {
    MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
        target_system: ts,
        target_component: tc,
    })
}

/// REQUEST_DATA_STREAM of every stream at 2 Hz: superseded by SET_MESSAGE_INTERVAL, still what
/// ArduPilot's stream groups (SRn_) answer to and what MAVProxy sends.
#[allow(deprecated)]
fn request_streams(ts: u8, tc: u8) -> MavMessage {
    MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
        target_system: ts,
        target_component: tc,
        req_stream_id: MavDataStream::MAV_DATA_STREAM_ALL,
        req_message_rate: 2,
        start_stop: 1,
    })
}

#[allow(deprecated)]
fn request_item_float(ts: u8, tc: u8, seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
        seq,
        target_system: ts,
        target_component: tc,
    })
}

fn request_item(ts: u8, tc: u8, seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: ts,
        target_component: tc,
    })
}

/// The shared test mission (the paper's power curve).
#[cfg(test)]
#[path = "../../../tests/support/missions.rs"]
mod test_missions;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mavlink_vehicle::{SimVehicle, State};
    use auv_core::plan::along::CurrentKind;
    use auv_core::plan::optimal::Optimal;
    use auv_core::{Vector12, Vector3};

    const CURRENT: [f64; 2] = [0.1, -0.05];

    fn session(command: bool, energy_j: f64, reserve_j: f64) -> Session {
        let mission = super::test_missions::cubic_mission(
            CurrentKind::Uniform(Vector3::zeros()),
            energy_j,
            reserve_j,
        );
        Session::new(
            mission,
            Arc::new(Optimal),
            Objective::MinEnergy { deadline_s: None },
            None,
            LiveSettings {
                command,
                reserve_action: ReserveAction::Return,
                ..LiveSettings::default()
            },
        )
    }

    /// A kinematic vehicle at 2 Hz that crabs along its legs at its commanded water speed in
    /// `CURRENT`, speaking through a [`SimVehicle`]; `wall` runs 1:1 with vehicle time unless
    /// the test moves it.
    struct Bench {
        v: SimVehicle,
        s: Session,
        wall_s: f64,
        t_s: f64,
        p: [f64; 2],
        used_j: f64,
        legs: Vec<[f64; 2]>,
        seq: usize,
        /// Drop what the session sends while true (a cut uplink).
        deaf: bool,
        /// Drop what the vehicle sends while true (telemetry lost).
        mute: bool,
        /// COMMAND_ACKs to lose.
        drop_acks: usize,
        /// The session's COMMAND_LONGs: `(confirmation, param2)`.
        commands: Vec<(u8, f32)>,
    }

    impl Bench {
        fn new(s: Session) -> Self {
            let legs = vec![[0.0, 0.0], [400.0, 0.0], [400.0, 300.0]];
            let pts: Vec<Vector3> = legs.iter().map(|p| Vector3::new(p[0], p[1], 5.0)).collect();
            Self {
                v: SimVehicle::new(LocalTangentPlane::new(36.0, -122.0), &pts, 1.0, (0.1, 2.0)),
                s,
                wall_s: 0.0,
                t_s: 0.0,
                p: [0.0; 2],
                used_j: 0.0,
                legs,
                seq: 1,
                deaf: false,
                mute: false,
                drop_acks: 0,
                commands: Vec::new(),
            }
        }

        fn step(&mut self) {
            let dt = 0.5;
            let target = self.legs[self.seq.min(self.legs.len() - 1)];
            let (dn, de) = (target[0] - self.p[0], target[1] - self.p[1]);
            let d = dn.hypot(de).max(1e-9);
            if d < 2.0 && self.seq + 1 < self.legs.len() {
                self.seq += 1;
            }
            let (hn, he) = (dn / d, de / d);
            let u = self.v.speed_mps;
            let cross = -he * CURRENT[0] + hn * CURRENT[1];
            let along = (u * u - cross * cross).max(0.0).sqrt();
            let w = [along * hn + he * cross, along * he - hn * cross];
            let g = [w[0] + CURRENT[0], w[1] + CURRENT[1]];
            let power = 20.0 + 24.0 * u * u * u;
            let mut x = Vector12::zeros();
            x[0] = self.p[0];
            x[1] = self.p[1];
            x[2] = 5.0;
            x[5] = w[1].atan2(w[0]);
            // Body velocity over ground: the ground velocity in the heading's frame.
            let (c, sn) = (x[5].cos(), x[5].sin());
            x[6] = c * g[0] + sn * g[1];
            x[7] = -sn * g[0] + c * g[1];
            self.v.telemetry(&State {
                t_s: self.t_s,
                x,
                voltage_v: 16.0,
                current_a: power / 16.0,
                consumed_j: self.used_j,
                consumed_mah: self.used_j / 16.0 / 3.6,
                seq: self.seq as u16,
                armed: true,
            });
            for m in self.v.take_outgoing() {
                if !self.mute {
                    self.s.receive(self.wall_s, 1, 1, &m);
                }
            }
            self.s.poll(self.wall_s);
            for m in self.s.take_outgoing() {
                if let MavMessage::COMMAND_LONG(c) = &m {
                    self.commands.push((c.confirmation, c.param2));
                }
                if !self.deaf {
                    self.v.receive(&m);
                }
            }
            for m in self.v.take_outgoing() {
                if matches!(m, MavMessage::COMMAND_ACK(_)) && self.drop_acks > 0 {
                    self.drop_acks -= 1;
                    continue;
                }
                if !self.mute {
                    self.s.receive(self.wall_s, 1, 1, &m);
                }
            }
            self.p = [self.p[0] + g[0] * dt, self.p[1] + g[1] * dt];
            self.used_j += power * dt;
            self.t_s += dt;
            self.wall_s += dt;
        }

        fn run(&mut self, seconds: f64) -> (Vec<Event>, Vec<Report>) {
            let (mut ev, mut rep) = (Vec::new(), Vec::new());
            let n = (seconds / 0.5).round() as usize;
            for _ in 0..n {
                self.step();
                ev.extend(self.s.take_events());
                rep.extend(self.s.take_reports());
            }
            (ev, rep)
        }
    }

    fn kinds(ev: &[Event]) -> Vec<&'static str> {
        ev.iter().map(|e| e.kind).collect()
    }

    #[test]
    fn the_mission_is_read_the_current_estimated_and_the_speed_commanded() {
        let mut b = Bench::new(session(true, 2e5, 2e4));
        let (ev, rep) = b.run(300.0);
        assert_eq!(kinds(&ev)[..2], ["vehicle", "mission"], "{ev:?}");
        let w = b.s.waypoints().unwrap();
        assert_eq!(w.ned_m.len(), 3);
        assert!((w.ned_m[1][0] - 400.0).abs() < 0.05 && w.ned_m[1][1].abs() < 0.05);
        assert!((w.depth_m - 5.0).abs() < 1e-6);
        let last = rep.last().unwrap();
        assert!(
            (last.current_ned_mps[0] - CURRENT[0]).abs() < 0.01,
            "{last:?}"
        );
        assert!(
            (last.current_ned_mps[1] - CURRENT[1]).abs() < 0.01,
            "{last:?}"
        );
        // The speed the vehicle flies is the one planned, accepted.
        let u = last.planned_speed_mps.unwrap();
        assert!(
            (b.v.speed_mps - u).abs() <= 0.01 * u,
            "{} {u}",
            b.v.speed_mps
        );
        assert_eq!(
            b.s.commanded_mps().map(|c| (c - u).abs() <= 0.01 * u),
            Some(true)
        );
        assert!(ev.iter().any(|e| e.kind == "command"));
    }

    #[test]
    fn a_dry_run_sends_no_command() {
        let mut b = Bench::new(session(false, 2e5, 2e4));
        let (_, rep) = b.run(200.0);
        assert!(!rep.is_empty());
        assert!(b.v.speeds.is_empty() && (b.v.speed_mps - 1.0).abs() < 1e-12);
        assert_eq!(b.s.commanded_mps(), None);
    }

    #[test]
    fn a_lost_link_is_said_nothing_is_commanded_then_it_resumes() {
        let mut b = Bench::new(session(true, 2e5, 2e4));
        b.run(60.0);
        b.mute = true;
        let (ev, _) = b.run(30.0);
        assert_eq!(kinds(&ev), ["link_lost"], "{ev:?}");
        assert!(b.s.lost_for(b.wall_s).unwrap() > 20.0);
        // Nothing but heartbeats goes out meanwhile.
        b.s.poll(b.wall_s);
        let out = b.s.take_outgoing();
        assert!(
            out.iter().all(|m| matches!(m, MavMessage::HEARTBEAT(_))),
            "{out:?}"
        );
        b.mute = false;
        let before = b.v.speeds.len();
        let (ev, _) = b.run(30.0);
        assert!(kinds(&ev).contains(&"link_back"), "{ev:?}");
        assert!(b.v.speeds.len() > before, "the speed is said again");
    }

    /// A vehicle that sends only its heartbeat until a ground station asks (ArduPilot on a
    /// port whose stream rates are 0) is asked for the telemetry, every 3 s while none comes;
    /// one that streams is never asked.
    #[test]
    fn a_vehicle_that_does_not_stream_is_asked_to() {
        let mut s = session(false, 2e5, 2e4);
        let heartbeat = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 3,
            mavtype: MavType::MAV_TYPE_SUBMARINE,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            base_mode: MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED,
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        });
        let mut asked = Vec::new();
        for k in 0..20 {
            let now = k as f64 * 0.5;
            if k % 2 == 0 {
                s.receive(now, 1, 1, &heartbeat);
            }
            s.poll(now);
            for m in s.take_outgoing() {
                match m {
                    MavMessage::COMMAND_LONG(c)
                        if c.command == MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL =>
                    {
                        asked.push((now, c.param1 as u32, c.param2));
                    }
                    #[allow(deprecated)]
                    MavMessage::REQUEST_DATA_STREAM(r) => {
                        assert_eq!((r.req_message_rate, r.start_stop), (2, 1));
                    }
                    _ => {}
                }
            }
        }
        let ev = s.take_events();
        assert_eq!(
            kinds(&ev).iter().filter(|k| **k == "streams").count(),
            1,
            "{ev:?}"
        );
        // At 3 s, then every 3 s: six messages each time, at 2 Hz.
        let times: Vec<f64> = asked.iter().map(|a| a.0).collect();
        assert_eq!(times.len(), 6 * 3, "{asked:?}");
        assert_eq!((times[0], times[6], times[12]), (3.0, 6.0, 9.0));
        let ids: Vec<u32> = asked[..6].iter().map(|a| a.1).collect();
        assert_eq!(ids, STREAMED_IDS);
        assert!(asked.iter().all(|a| a.2 == 500_000.0));
        // The simulated vehicle streams: nothing asked in 60 s.
        let mut b = Bench::new(session(false, 2e5, 2e4));
        let (ev, _) = b.run(60.0);
        assert!(!kinds(&ev).contains(&"streams"), "{ev:?}");
    }

    #[test]
    fn a_lost_ack_is_sent_again_with_its_confirmation_counted() {
        let mut b = Bench::new(session(true, 2e5, 2e4));
        b.drop_acks = 1;
        b.run(20.0);
        let c = &b.commands;
        assert!(c.len() >= 2, "{c:?}");
        assert_eq!((c[0].0, c[1].0), (0, 1), "{c:?}");
        assert_eq!(c[0].1, c[1].1, "the same speed sent again");
        assert!(b.s.commanded_mps().is_some(), "accepted after the resend");
    }

    #[test]
    fn a_reboot_keeps_time_and_energy_going_and_reads_the_mission_again() {
        let mut b = Bench::new(session(true, 2e5, 2e4));
        let (_, r1) = b.run(100.0);
        let left = r1.last().unwrap().energy_left_j;
        // The autopilot restarts: its clock and its energy count from zero.
        b.t_s = 0.0;
        b.used_j = 0.0;
        b.v.reboot(1.0);
        let (ev, r2) = b.run(60.0);
        assert!(kinds(&ev).contains(&"reboot"), "{ev:?}");
        let t: Vec<f64> = r1.iter().chain(&r2).map(|r| r.t_s).collect();
        assert!(t.windows(2).all(|w| w[1] > w[0]), "{t:?}");
        let after = r2.last().unwrap().energy_left_j;
        assert!(after < left && after > left - 60.0 * 60.0, "{left} {after}");
        // The mission read again, the speed said again.
        assert!(b.v.speeds.last().unwrap().0 < 60.0, "{:?}", b.v.speeds);
    }

    #[test]
    fn on_the_scenarios_plane_the_mission_is_where_the_scenario_has_it() {
        // The scenario's origin 400 m south of the launch point.
        let origin = LocalTangentPlane::new(36.0, -122.0);
        let (lat, lon) = origin.to_geo(-400.0, 0.0);
        let mut b = Bench::new(session(false, 2e5, 2e4).on_plane(LocalTangentPlane::new(lat, lon)));
        b.run(20.0);
        let w = b.s.waypoints().unwrap();
        assert!(
            (w.ned_m[0][0] - 400.0).abs() < 0.1 && w.ned_m[0][1].abs() < 0.1,
            "{w:?}"
        );
        assert!((w.ned_m[1][0] - 800.0).abs() < 0.1, "{w:?}");
    }

    #[test]
    fn a_reordered_position_is_dropped() {
        let mut s = session(false, 2e5, 2e4);
        let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            mavtype: MavType::MAV_TYPE_SUBMARINE,
            ..HEARTBEAT_DATA::DEFAULT
        });
        s.receive(0.0, 1, 1, &hb);
        let pos = |ms: u32| {
            MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
                time_boot_ms: ms,
                lat: 360_000_000,
                lon: -1_220_000_000,
                ..GLOBAL_POSITION_INT_DATA::DEFAULT
            })
        };
        s.receive(0.1, 1, 1, &pos(10_000));
        assert_eq!(s.t_s(), 10.0);
        s.receive(0.2, 1, 1, &pos(9_000));
        assert_eq!(s.t_s(), 10.0, "an older one does not move time back");
        s.receive(0.3, 1, 1, &pos(1_000));
        assert_eq!(s.t_s(), 11.0, "a reboot carries time on");
        assert!(kinds(&s.take_events()).contains(&"reboot"));
    }

    #[test]
    fn the_reserve_warns_and_the_return_is_asked_once() {
        // 40 kJ with a 30 kJ reserve: 10 kJ are soon not enough to come back.
        let mut b = Bench::new(session(true, 4e4, 3e4));
        let (ev, _) = b.run(400.0);
        assert!(kinds(&ev).contains(&"return_needed"), "{ev:?}");
        assert_eq!(
            ev.iter().filter(|e| e.kind == "return").count(),
            1,
            "{ev:?}"
        );
        assert_eq!(b.v.mode, crate::mavlink_vehicle::GUIDED);
        let home = b.v.guided_target_ned_m;
        assert!(home[0].abs() < 0.05 && home[1].abs() < 0.05, "{home:?}");
    }
}
