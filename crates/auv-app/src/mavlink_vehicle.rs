//! `simulate --mavlink`: the simulated vehicle's side of a MAVLink link, as ArduSub has it,
//! without I/O ([`SimVehicle`]): what the simulation's state becomes on the wire, and what
//! the vehicle does with what it is sent.
//!
//! - **Telemetry** ([`SimVehicle::telemetry`]): HEARTBEAT at 1 Hz (MAV_TYPE_SUBMARINE,
//!   MAV_AUTOPILOT_ARDUPILOTMEGA, armed while it flies, custom mode AUTO = 3 or GUIDED = 4),
//!   and at [`TELEMETRY_HZ`] SYS_STATUS and BATTERY_STATUS (the battery's terminal voltage and
//!   current, the energy and charge used), GLOBAL_POSITION_INT (position on the scenario's
//!   plane, depth, velocity over ground, heading), ATTITUDE, VFR_HUD (airspeed 0, as ArduSub
//!   reports it) and MISSION_CURRENT, timed by the simulation's clock (`time_boot_ms`).
//! - **Mission protocol**: MISSION_REQUEST_LIST is answered by MISSION_COUNT, each
//!   MISSION_REQUEST_INT (or MISSION_REQUEST) by its MISSION_ITEM_INT: item 0 is home (the
//!   path's start, as ArduPilot stores it), then the path's waypoints, NAV_WAYPOINT in
//!   MAV_FRAME_GLOBAL_RELATIVE_ALT with the depth as a negative altitude.
//! - **Commands** (COMMAND_LONG, each answered by COMMAND_ACK): `MAV_CMD_DO_CHANGE_SPEED`
//!   sets the water speed (param2, m/s, within the vehicle's limits; -1 or 0 keeps it);
//!   `MAV_CMD_DO_SET_MODE` to GUIDED (4) asks for the return, flown to the position target
//!   of the next SET_POSITION_TARGET_GLOBAL_INT (the launch point when none comes), AUTO (3)
//!   is accepted while flying the mission; other commands are UNSUPPORTED.

use auv_core::current::grid::LocalTangentPlane;
use auv_core::frames::{rotation_body_to_ned, EulerTrig};
use auv_core::{Vector12, Vector3};
use auv_io::tlog::MissionItem;
use mavlink::dialects::ardupilotmega::*;

/// Rate of the telemetry other than the heartbeat (Hz, vehicle time).
pub const TELEMETRY_HZ: f64 = 2.0;

/// ArduSub's custom mode numbers.
pub const AUTO: u32 = 3;
/// GUIDED: the return.
pub const GUIDED: u32 = 4;

/// The simulation's state for the telemetry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Vehicle time (s).
    pub t_s: f64,
    /// `[eta; nu]`, nu over ground (body frame).
    pub x: Vector12,
    /// Battery terminal voltage (V).
    pub voltage_v: f64,
    /// Battery current (A).
    pub current_a: f64,
    /// Energy drawn so far (J).
    pub consumed_j: f64,
    /// Charge drawn so far (mAh).
    pub consumed_mah: f64,
    /// The mission item being flown to.
    pub seq: u16,
    /// Whether it is armed (flying).
    pub armed: bool,
}

/// The simulated vehicle on the link (see the module's documentation).
pub struct SimVehicle {
    plane: LocalTangentPlane,
    items: Vec<MissionItem>,
    /// The speed over the ground it holds (m/s): as ArduSub, whose waypoint controller holds
    /// a horizontal ground speed that DO_CHANGE_SPEED sets whatever its speed type ("airspeed
    /// is treated as ground speed"); the water speed is whatever holds it in the current
    /// ([`Self::water_speed_for`]).
    pub speed_mps: f64,
    /// Whether [`Self::speed_mps`] is held over the ground (ArduSub, the default) or, for an
    /// autopilot that reads a water speed (a DVL's water track), through the water.
    pub holds_ground_speed: bool,
    speed_limits_mps: (f64, f64),
    /// ArduSub's custom mode (AUTO or GUIDED).
    pub mode: u32,
    /// Where GUIDED goes `(north, east)` (m): the launch point unless a position target moved
    /// it.
    pub guided_target_ned_m: [f64; 2],
    /// Speeds accepted: `(vehicle time s, m/s)`.
    pub speeds: Vec<(f64, f64)>,
    last_heartbeat_s: f64,
    last_telemetry_s: f64,
    t_s: f64,
    out: Vec<MavMessage>,
}

impl SimVehicle {
    /// A vehicle on `plane` whose mission is `waypoints` (NED, m; the first is home),
    /// starting at `speed_mps` and accepting speeds within `limits_mps`.
    pub fn new(
        plane: LocalTangentPlane,
        waypoints: &[Vector3],
        speed_mps: f64,
        limits_mps: (f64, f64),
    ) -> Self {
        let items = waypoints
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let (lat, lon) = plane.to_geo(p.x, p.y);
                MissionItem {
                    seq: k as u16,
                    command: MavCmd::MAV_CMD_NAV_WAYPOINT,
                    frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
                    lat_deg: lat,
                    lon_deg: lon,
                    alt_m: -p.z,
                }
            })
            .collect();
        let home = waypoints.first().map_or([0.0; 2], |p| [p.x, p.y]);
        Self {
            plane,
            items,
            speed_mps,
            holds_ground_speed: true,
            speed_limits_mps: limits_mps,
            mode: AUTO,
            guided_target_ned_m: home,
            speeds: Vec::new(),
            last_heartbeat_s: f64::NEG_INFINITY,
            last_telemetry_s: f64::NEG_INFINITY,
            t_s: 0.0,
            out: Vec::new(),
        }
    }

    /// The water speed that holds [`Self::speed_mps`] over the ground along the horizontal
    /// unit direction `direction_ned` in the water velocity `current_ned_mps`: `|g d - w|`
    /// (the vehicle crabs to stay on its line); [`Self::speed_mps`] itself when it holds a
    /// water speed.
    pub fn water_speed_for(&self, direction_ned: [f64; 2], current_ned_mps: [f64; 2]) -> f64 {
        if !self.holds_ground_speed {
            return self.speed_mps;
        }
        auv_core::plan::along::split(
            &Vector3::new(current_ned_mps[0], current_ned_mps[1], 0.0),
            &Vector3::new(direction_ned[0], direction_ned[1], 0.0),
        )
        .water_speed_for(self.speed_mps)
    }

    /// The autopilot restarts: its clock starts again at zero (the next [`Self::telemetry`]
    /// may go back in time) and the commanded speed is forgotten (back to `speed_mps`).
    pub fn reboot(&mut self, speed_mps: f64) {
        self.last_heartbeat_s = f64::NEG_INFINITY;
        self.last_telemetry_s = f64::NEG_INFINITY;
        self.speed_mps = speed_mps;
        self.mode = AUTO;
    }

    /// Messages to send.
    pub fn take_outgoing(&mut self) -> Vec<MavMessage> {
        std::mem::take(&mut self.out)
    }

    fn item(&self, seq: u16) -> Option<MavMessage> {
        let it = self.items.get(seq as usize)?;
        Some(MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            param1: 0.0,
            param2: 0.0,
            param3: 0.0,
            param4: 0.0,
            x: (it.lat_deg * 1e7).round() as i32,
            y: (it.lon_deg * 1e7).round() as i32,
            z: it.alt_m as f32,
            seq,
            command: it.command,
            target_system: 255,
            target_component: 0,
            frame: it.frame,
            current: 0,
            autocontinue: 1,
        }))
    }

    fn ack(&mut self, command: MavCmd, result: MavResult) {
        self.out.push(MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command,
            result,
        }));
    }

    /// A message from the link.
    pub fn receive(&mut self, message: &MavMessage) {
        match message {
            MavMessage::MISSION_REQUEST_LIST(_) => {
                self.out.push(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                    count: self.items.len() as u16,
                    target_system: 255,
                    target_component: 0,
                }));
            }
            MavMessage::MISSION_REQUEST_INT(r) => {
                if let Some(m) = self.item(r.seq) {
                    self.out.push(m);
                }
            }
            #[allow(deprecated)]
            MavMessage::MISSION_REQUEST(r) => {
                if let Some(m) = self.item(r.seq) {
                    self.out.push(m);
                }
            }
            MavMessage::COMMAND_LONG(c) => match c.command {
                MavCmd::MAV_CMD_DO_CHANGE_SPEED => {
                    let u = c.param2 as f64;
                    if u.is_finite() && u > 0.0 {
                        let (lo, hi) = self.speed_limits_mps;
                        self.speed_mps = u.clamp(lo, hi);
                        self.speeds.push((self.t_s, self.speed_mps));
                    }
                    self.ack(c.command, MavResult::MAV_RESULT_ACCEPTED);
                }
                MavCmd::MAV_CMD_DO_SET_MODE => {
                    let mode = c.param2 as u32;
                    let ok = mode == GUIDED || mode == AUTO && self.mode == AUTO;
                    if ok {
                        self.mode = mode;
                    }
                    let r = if ok {
                        MavResult::MAV_RESULT_ACCEPTED
                    } else {
                        MavResult::MAV_RESULT_DENIED
                    };
                    self.ack(c.command, r);
                }
                cmd => self.ack(cmd, MavResult::MAV_RESULT_UNSUPPORTED),
            },
            MavMessage::SET_POSITION_TARGET_GLOBAL_INT(p) if self.mode == GUIDED => {
                let (n, e) = self
                    .plane
                    .to_ned(p.lat_int as f64 * 1e-7, p.lon_int as f64 * 1e-7);
                self.guided_target_ned_m = [n, e];
            }
            _ => {}
        }
    }

    /// The telemetry due at `s.t_s`.
    pub fn telemetry(&mut self, s: &State) {
        self.t_s = s.t_s;
        let ms = (s.t_s * 1000.0).round() as u32;
        if s.t_s - self.last_heartbeat_s >= 1.0 - 1e-9 {
            self.last_heartbeat_s = s.t_s;
            let mut base = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
            if s.armed {
                base |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
            }
            self.out.push(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: self.mode,
                mavtype: MavType::MAV_TYPE_SUBMARINE,
                autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                base_mode: base,
                system_status: MavState::MAV_STATE_ACTIVE,
                mavlink_version: 3,
            }));
        }
        if s.t_s - self.last_telemetry_s < 1.0 / TELEMETRY_HZ - 1e-9 {
            return;
        }
        self.last_telemetry_s = s.t_s;
        let x = &s.x;
        let e = EulerTrig::new(x[3], x[4], x[5]);
        let v = rotation_body_to_ned(&e) * Vector3::new(x[6], x[7], x[8]);
        let (lat, lon) = self.plane.to_geo(x[0], x[1]);
        let mv = (s.voltage_v * 1e3).round().clamp(0.0, 65534.0) as u16;
        let ca = (s.current_a * 1e2).round().clamp(0.0, 32767.0) as i16;
        self.out.push(MavMessage::SYS_STATUS(SYS_STATUS_DATA {
            voltage_battery: mv,
            current_battery: ca,
            battery_remaining: -1,
            ..SYS_STATUS_DATA::DEFAULT
        }));
        let mut voltages = [u16::MAX; 10];
        voltages[0] = mv;
        self.out
            .push(MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
                current_consumed: s.consumed_mah.round() as i32,
                energy_consumed: (s.consumed_j / 100.0).round() as i32,
                temperature: i16::MAX,
                voltages,
                current_battery: ca,
                id: 0,
                battery_function: MavBatteryFunction::MAV_BATTERY_FUNCTION_ALL,
                mavtype: MavBatteryType::MAV_BATTERY_TYPE_LION,
                battery_remaining: -1,
            }));
        let hdg = x[5].to_degrees().rem_euclid(360.0);
        self.out
            .push(MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
                time_boot_ms: ms,
                lat: (lat * 1e7).round() as i32,
                lon: (lon * 1e7).round() as i32,
                alt: (-x[2] * 1e3).round() as i32,
                relative_alt: (-x[2] * 1e3).round() as i32,
                vx: (v.x * 1e2).round() as i16,
                vy: (v.y * 1e2).round() as i16,
                vz: (v.z * 1e2).round() as i16,
                hdg: (hdg * 1e2).round() as u16 % 36000,
            }));
        self.out.push(MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: ms,
            roll: x[3] as f32,
            pitch: x[4] as f32,
            yaw: x[5] as f32,
            rollspeed: x[9] as f32,
            pitchspeed: x[10] as f32,
            yawspeed: x[11] as f32,
        }));
        self.out.push(MavMessage::VFR_HUD(VFR_HUD_DATA {
            airspeed: 0.0,
            groundspeed: v.x.hypot(v.y) as f32,
            alt: -x[2] as f32,
            climb: -v.z as f32,
            heading: hdg.round() as i16 % 360,
            throttle: 0,
        }));
        self.out
            .push(MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
                seq: s.seq,
            }));
    }
}
