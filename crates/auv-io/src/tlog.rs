//! MAVLink telemetry logs (`.tlog`, as QGroundControl, MAVProxy and pymavlink write them):
//! each packet, MAVLink 1 or 2, after its 8-byte big-endian time in microseconds since 1970.
//! Packets are checked by their CRC (with the `ardupilotmega` dialect's CRC_EXTRA, the
//! `mavlink` crate) and decoded; a damaged stretch is skipped to the next packet that checks.
//!
//! [`samples`] turns the vehicle's packets into [`auv_core::telemetry::Sample`]s, one per
//! position report (GLOBAL_POSITION_INT, else LOCAL_POSITION_NED), with the latest of the
//! others: heading (ATTITUDE, else the position's `hdg`), battery voltage and current
//! (SYS_STATUS, else BATTERY_STATUS), the energy consumed (BATTERY_STATUS `energy_consumed`),
//! the mission item (MISSION_CURRENT), arming (HEARTBEAT), and a DVL's
//! velocity over ground (VISION_POSITION_DELTA with a confidence of 50 % or more, its
//! body-frame position change over its time rotated by ATTITUDE; or VISION_SPEED_ESTIMATE,
//! NED as MAVLink defines it), kept while it is younger than 2 s. No speed through the water
//! is read: VFR_HUD `airspeed` is, on ArduSub, an estimate equal to the speed over the ground,
//! not a measurement (the samples' `water_speed_mps` stays empty; the governor estimates it
//! from the power and the thrust).

use crate::InputError;
use auv_core::current::grid::LocalTangentPlane;
use auv_core::estimate::motors::MotorParams;
use auv_core::telemetry::Sample;
use mavlink::dialects::ardupilotmega::{MavMessage, MavModeFlag, MavType};
use mavlink::{MavlinkVersion, Message};

/// One packet of a log.
#[derive(Clone, Debug)]
pub struct Packet {
    /// When it was logged (us since 1970).
    pub time_us: u64,
    /// Sender's system id.
    pub system_id: u8,
    /// Sender's component id.
    pub component_id: u8,
    /// The message.
    pub message: MavMessage,
}

/// A log read.
#[derive(Clone, Debug, Default)]
pub struct Log {
    /// The packets that checked, in order.
    pub packets: Vec<Packet>,
    /// Packets whose CRC did not check.
    pub bad_crc: usize,
    /// Packets of messages the dialect does not know (or that did not decode).
    pub unknown: usize,
    /// Bytes skipped to find the next packet.
    pub skipped_bytes: usize,
}

const V1: u8 = 0xFE;
const V2: u8 = 0xFD;

/// Reads a `.tlog` image; `name` for errors. A file with no packet at all is refused.
pub fn read_tlog(name: &str, bytes: &[u8]) -> Result<Log, InputError> {
    let mut log = Log::default();
    let mut i = 0;
    while i + 8 + 8 <= bytes.len() {
        let time_us = u64::from_be_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
        let f = &bytes[i + 8..];
        // A record: a magic byte and a frame whose CRC checks. Its time is not checked here
        // (no CRC covers it): `tlog_time` checks it against the autopilot's own clock.
        let parsed = match f[0] {
            V1 => frame_v1(f),
            V2 => frame_v2(f),
            _ => None,
        };
        let Some((version, len, head, msgid, system_id, component_id)) = parsed else {
            i += 1;
            log.skipped_bytes += 1;
            continue;
        };
        let frame_len = head + len + 2;
        if f.len() < frame_len {
            // A packet cut off at the end of the file.
            log.skipped_bytes += bytes.len() - i;
            break;
        }
        let frame = &f[..frame_len];
        let crc = u16::from_le_bytes([frame[head + len], frame[head + len + 1]]);
        let extra = MavMessage::extra_crc(msgid);
        if mavlink::calculate_crc(&frame[1..head + len], extra) != crc {
            log.bad_crc += 1;
            i += 1;
            log.skipped_bytes += 1;
            continue;
        }
        match MavMessage::parse(version, msgid, &frame[head..head + len]) {
            Ok(message) => log.packets.push(Packet {
                time_us,
                system_id,
                component_id,
                message,
            }),
            Err(_) => log.unknown += 1,
        }
        let signed = version == MavlinkVersion::V2 && frame[2] & 0x01 != 0;
        i += 8 + frame_len + if signed { 13 } else { 0 };
    }
    if log.packets.is_empty() {
        return Err(InputError::file(
            name,
            "no MAVLink packet in it: a telemetry log (.tlog) is packets each after an 8-byte time",
        ));
    }
    Ok(log)
}

/// `(version, payload length, header length, message id, system, component)` of a v1 frame.
fn frame_v1(f: &[u8]) -> Option<(MavlinkVersion, usize, usize, u32, u8, u8)> {
    (f.len() >= 6).then(|| {
        (
            MavlinkVersion::V1,
            f[1] as usize,
            6,
            f[5] as u32,
            f[3],
            f[4],
        )
    })
}

/// The same of a v2 frame (the signature, if any, follows the CRC).
fn frame_v2(f: &[u8]) -> Option<(MavlinkVersion, usize, usize, u32, u8, u8)> {
    if f.len() < 10 || f[2] & !0x01 != 0 {
        return None;
    }
    let id = f[7] as u32 | (f[8] as u32) << 8 | (f[9] as u32) << 16;
    Some((MavlinkVersion::V2, f[1] as usize, 10, id, f[5], f[6]))
}

/// What [`samples`] found about the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vehicle {
    /// Its system id.
    pub system_id: u8,
    /// Whether its heartbeat says it is a submarine (ArduSub).
    pub submarine: bool,
    /// The first position fix `(lat, lon)` (deg): the plane's origin; `None` for local
    /// positions only.
    pub origin_geo: Option<(f64, f64)>,
    /// Its motor configuration, when the log holds its parameters (PARAM_VALUE).
    pub motor_params: Option<MotorParams>,
    /// What its samples had rejected, by check.
    pub rejected: Rejected,
}

/// Builds [`Sample`]s from one vehicle's messages as they come (a log's, or a live link's):
/// one sample per position report, with the latest of the others.
#[derive(Clone, Debug, Default)]
pub struct SampleAssembler {
    cur: Sample,
    plane: Option<LocalTangentPlane>,
    /// A GLOBAL_POSITION_INT with a fix was seen: LOCAL_POSITION_NED is then left out.
    global: bool,
    /// A LOCAL_POSITION_NED was used: GLOBAL_POSITION_INT without a fix then makes no sample.
    local: bool,
    /// An ATTITUDE was seen: the position's `hdg` is then left out.
    attitude: bool,
    submarine: bool,
    battery_from_sys_status: bool,
    /// The autopilot's count of energy consumed when it last went down (a reboot restarts it
    /// at zero), added to what it counts after.
    consumed_offset_j: f64,
    last_consumed_j: Option<f64>,
    /// The last count: `(in energy, not charge; its value)`.
    last_count: Option<(bool, f64)>,
    voltage_v: Option<f64>,
    home_geo: Option<(f64, f64)>,
    /// Roll and pitch (rad) from ATTITUDE, for a DVL's body-frame velocity.
    roll_pitch_rad: (f64, f64),
    /// When the DVL last gave a velocity (s).
    dvl_t_s: Option<f64>,
    /// When the servo outputs last came (s).
    servo_t_s: Option<f64>,
    /// The motor configuration parameters heard (PARAM_VALUE).
    motor_params: MotorParamsHeard,
    /// The last accepted position fix `(t_s, north, east)`.
    last_fix: Option<(f64, [f64; 2])>,
    /// Fixes that jumped from the last accepted one but agree with each other: the last of
    /// them and how many.
    pending_fix: Option<(f64, [f64; 2], usize)>,
    /// When the energy count was last accepted (s).
    last_count_t_s: Option<f64>,
    /// A count that fell below the last: a restart once the next count confirms it.
    pending_restart: Option<f64>,
    rejected: Rejected,
}

use crate::limits::{
    TELEMETRY_JUMP_CONFIRM, TELEMETRY_JUMP_SLACK_M, TELEMETRY_MAX_POWER_W, TELEMETRY_MAX_SPEED_MPS,
    TELEMETRY_VOLTAGE_V,
};
pub use crate::tlog_checks::Rejected;
use crate::tlog_checks::{battery_reading, speed_ok, within};

/// The parameters the thrust estimator reads, by name, in the order the tracker
/// keeps them: `FRAME_CONFIG`, `MOT_1_DIRECTION` .. `MOT_8_DIRECTION`, `SERVO1_FUNCTION` ..
/// `SERVO8_FUNCTION`, `SERVO1_REVERSED` .. `SERVO8_REVERSED`.
pub const MOTOR_PARAM_NAMES: [&str; 25] = [
    "FRAME_CONFIG",
    "MOT_1_DIRECTION",
    "MOT_2_DIRECTION",
    "MOT_3_DIRECTION",
    "MOT_4_DIRECTION",
    "MOT_5_DIRECTION",
    "MOT_6_DIRECTION",
    "MOT_7_DIRECTION",
    "MOT_8_DIRECTION",
    "SERVO1_FUNCTION",
    "SERVO2_FUNCTION",
    "SERVO3_FUNCTION",
    "SERVO4_FUNCTION",
    "SERVO5_FUNCTION",
    "SERVO6_FUNCTION",
    "SERVO7_FUNCTION",
    "SERVO8_FUNCTION",
    "SERVO1_REVERSED",
    "SERVO2_REVERSED",
    "SERVO3_REVERSED",
    "SERVO4_REVERSED",
    "SERVO5_REVERSED",
    "SERVO6_REVERSED",
    "SERVO7_REVERSED",
    "SERVO8_REVERSED",
];

/// The values of [`MOTOR_PARAM_NAMES`] heard so far (PARAM_VALUE), in its order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct MotorParamsHeard([Option<f32>; 25]);

impl MotorParamsHeard {
    fn hear(&mut self, name: &str, value: f32) {
        if let Some(i) = MOTOR_PARAM_NAMES.iter().position(|n| *n == name) {
            self.0[i] = Some(value);
        }
    }

    /// The configuration, once the frame and every motor's direction are known (servo
    /// functions default to ArduSub's: output k drives motor k; not reversed).
    fn params(&self) -> Option<MotorParams> {
        let h = &self.0;
        let frame = h[0]?;
        let mut direction = [1.0; 8];
        for (d, v) in direction.iter_mut().zip(&h[1..9]) {
            *d = if (*v)? < 0.0 { -1.0 } else { 1.0 };
        }
        Some(MotorParams {
            frame: frame as u8,
            direction,
            servo_function: std::array::from_fn(|k| h[9 + k].map_or(33 + k as u16, |f| f as u16)),
            servo_reversed: std::array::from_fn(|k| h[17 + k].is_some_and(|r| r != 0.0)),
        })
    }

    fn missing(&self) -> Vec<&'static str> {
        MOTOR_PARAM_NAMES
            .iter()
            .zip(&self.0)
            .filter_map(|(n, v)| v.is_none().then_some(*n))
            .collect()
    }
}

/// Servo outputs older than this (s) at a position report are left out.
const SERVO_STALE_S: f64 = 2.0;

/// At a position report at `t_s`: a DVL velocity or servo outputs too old left out (last
/// heard at `dvl_t_s`, `servo_t_s`), the battery voltage in.
fn freshen(
    cur: &mut Sample,
    dvl_t_s: Option<f64>,
    servo_t_s: Option<f64>,
    voltage_v: Option<f64>,
    t_s: f64,
) {
    if dvl_t_s.is_none_or(|d| t_s - d > DVL_STALE_S) {
        cur.dvl_velocity_ned_mps = None;
    }
    if servo_t_s.is_none_or(|d| t_s - d > SERVO_STALE_S) {
        cur.servo_pwm_us = None;
    }
    cur.voltage_v = voltage_v;
}

/// A DVL velocity older than this (s) at a position report is left out.
const DVL_STALE_S: f64 = 2.0;
/// A VISION_POSITION_DELTA below this confidence (percent) is not a bottom lock.
const DVL_MIN_CONFIDENCE: f32 = 50.0;

impl SampleAssembler {
    /// A tracker that already knows whether the vehicle sends GLOBAL_POSITION_INT and
    /// ATTITUDE (a whole log read ahead); a live link learns them as they come.
    pub fn new(global: bool, attitude: bool) -> Self {
        Self {
            global,
            attitude,
            ..Self::default()
        }
    }

    /// A tracker whose positions are on `plane` (the scenario's, so that its forecast and
    /// path are where the vehicle is) rather than on the first fix's.
    pub fn on_plane(plane: LocalTangentPlane) -> Self {
        Self {
            plane: Some(plane),
            ..Self::default()
        }
    }

    /// Whether a heartbeat said the vehicle is a submarine.
    pub fn submarine(&self) -> bool {
        self.submarine
    }

    /// The plane's origin `(lat, lon)` (deg): the first position fix.
    pub fn origin_geo(&self) -> Option<(f64, f64)> {
        self.plane.map(|p| (p.lat0_deg, p.lon0_deg))
    }

    /// The launch point `(lat, lon)` (deg) when the vehicle sent HOME_POSITION.
    pub fn home_geo(&self) -> Option<(f64, f64)> {
        self.home_geo
    }

    /// The plane the positions are on (at the first fix, or at the vehicle's
    /// GPS_GLOBAL_ORIGIN when that came first: a vehicle with local positions only).
    pub fn plane(&self) -> Option<LocalTangentPlane> {
        self.plane
    }

    /// The autopilot's motor configuration, once its parameters (PARAM_VALUE) said it.
    pub fn motor_params(&self) -> Option<MotorParams> {
        self.motor_params.params()
    }

    /// The motor parameters not heard yet (names), for a live link to ask for.
    pub fn missing_motor_params(&self) -> Vec<&'static str> {
        self.motor_params.missing()
    }

    /// The latest sample's fields (those not yet in a sample too).
    pub fn latest(&self) -> &Sample {
        &self.cur
    }

    /// What was rejected so far, by check.
    pub fn rejected(&self) -> Rejected {
        self.rejected
    }

    /// Whether a fix at `p` (m) at `t_s` is where the vehicle can be: within the speed bound
    /// of the last accepted fix, or the last of [`TELEMETRY_JUMP_CONFIRM`] in a row that agree
    /// with each other (a navigation reset); counted when not.
    fn accept_fix(&mut self, t_s: f64, p: [f64; 2]) -> bool {
        let reach = |t0: f64, p0: [f64; 2]| {
            (p[0] - p0[0]).hypot(p[1] - p0[1])
                <= TELEMETRY_MAX_SPEED_MPS * (t_s - t0).abs() + TELEMETRY_JUMP_SLACK_M
        };
        let accepted = match (self.last_fix, self.pending_fix) {
            (None, _) => true,
            (Some((t0, p0)), _) if reach(t0, p0) => true,
            (_, Some((t1, p1, k))) if reach(t1, p1) && k + 1 >= TELEMETRY_JUMP_CONFIRM => true,
            (_, pending) => {
                let k = pending
                    .filter(|(t1, p1, _)| reach(*t1, *p1))
                    .map_or(0, |x| x.2);
                self.pending_fix = Some((t_s, p, k + 1));
                self.rejected.position_jump += 1;
                false
            }
        };
        if accepted {
            self.last_fix = Some((t_s, p));
            self.pending_fix = None;
        }
        accepted
    }

    /// A velocity over ground within the speed bound, else none (counted).
    fn checked_velocity(&mut self, v: [f64; 2]) -> Option<[f64; 2]> {
        let ok = speed_ok(v);
        if !ok {
            self.rejected.velocity += 1;
        }
        ok.then_some(v)
    }

    /// One message at time `t_s`; the sample when it is a position report.
    pub fn update(&mut self, t_s: f64, message: &MavMessage) -> Option<Sample> {
        let cur = &mut self.cur;
        match message {
            MavMessage::HEARTBEAT(h) => {
                if h.mavtype == MavType::MAV_TYPE_SUBMARINE {
                    self.submarine = true;
                }
                cur.armed = Some(
                    h.base_mode
                        .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
                );
            }
            MavMessage::SYS_STATUS(s) => {
                if let Some((v, a)) =
                    battery_reading(s.voltage_battery, s.current_battery, &mut self.rejected)
                {
                    self.battery_from_sys_status = true;
                    self.voltage_v = Some(v);
                    cur.current_a = Some(a);
                    cur.power_w = Some(v * a);
                }
            }
            MavMessage::BATTERY_STATUS(b) => {
                let reading = if self.battery_from_sys_status {
                    None
                } else {
                    battery_reading(b.voltages[0], b.current_battery, &mut self.rejected)
                };
                let voltage_ok = b.voltages[0] != u16::MAX
                    && within(b.voltages[0] as f64 * 1e-3, TELEMETRY_VOLTAGE_V);
                if voltage_ok && !self.battery_from_sys_status {
                    self.voltage_v = Some(b.voltages[0] as f64 * 1e-3);
                }
                // The energy the autopilot counts (hJ), else its charge (mAh) times the
                // voltage; a count that goes back (by more than its last digit's two steps)
                // restarted: the vehicle rebooted, and what it had counted carries on.
                let raw = if b.energy_consumed >= 0 {
                    Some((true, b.energy_consumed as f64, 100.0))
                } else if b.current_consumed >= 0 {
                    self.voltage_v
                        .map(|v| (false, b.current_consumed as f64, 3.6 * v))
                } else {
                    None
                };
                if b.energy_consumed < -1 || b.energy_consumed == -1 && b.current_consumed < -1 {
                    self.rejected.energy_count += 1;
                } else if let Some((energy, count, j_per)) = raw {
                    let last = self.last_count.filter(|(e, _)| *e == energy);
                    // Faster than the power bound since the last count (two counts' slack).
                    let too_fast = last.zip(self.last_count_t_s).is_some_and(|((_, l), t0)| {
                        (count - l - 2.0) * j_per > TELEMETRY_MAX_POWER_W * (t_s - t0).max(0.0)
                    });
                    let falls = last.is_some_and(|(_, l)| count < l - 2.0);
                    // A count that fell is a restart when the next one carries on from it.
                    let confirmed = falls
                        && self
                            .pending_restart
                            .is_some_and(|p| count >= p - 2.0 && count - p <= 1e9);
                    if too_fast || falls && !confirmed {
                        self.rejected.energy_count += 1;
                        self.pending_restart = falls.then_some(count);
                    } else {
                        if confirmed {
                            self.consumed_offset_j += self.last_consumed_j.unwrap_or(0.0);
                        }
                        self.pending_restart = None;
                        self.last_count = Some((energy, count));
                        self.last_count_t_s = Some(t_s);
                        let c = count * j_per;
                        self.last_consumed_j = Some(c);
                        cur.consumed_j = Some(self.consumed_offset_j + c);
                    }
                }
                // Only when SYS_STATUS gives no battery figures.
                if let Some((v, a)) = reading {
                    cur.current_a = Some(a);
                    cur.power_w = Some(v * a);
                }
            }
            MavMessage::ATTITUDE(a)
                if ![a.roll, a.pitch, a.yaw]
                    .iter()
                    .all(|x| x.is_finite() && x.abs() <= std::f32::consts::TAU) =>
            {
                self.attitude = true;
                self.rejected.attitude += 1;
            }
            MavMessage::ATTITUDE(a) => {
                self.attitude = true;
                cur.heading_rad = Some(a.yaw as f64);
                self.roll_pitch_rad = (a.roll as f64, a.pitch as f64);
            }
            // A DVL's bottom track, as the BlueOS DVL extensions send it to ArduSub: the
            // position change over `time_delta_usec` in the body frame (forward, right, down).
            MavMessage::VISION_POSITION_DELTA(d)
                if d.time_delta_usec > 0 && d.confidence >= DVL_MIN_CONFIDENCE =>
            {
                let dt = d.time_delta_usec as f64 * 1e-6;
                let [x, y, z] = d.position_delta.map(|x| x as f64 / dt);
                let (roll, pitch) = self.roll_pitch_rad;
                let yaw = cur.heading_rad.unwrap_or(0.0);
                let r = auv_core::frames::rotation_body_to_ned(&auv_core::frames::EulerTrig::new(
                    roll, pitch, yaw,
                ));
                let v = r * auv_core::Vector3::new(x, y, z);
                if speed_ok([v.x, v.y]) {
                    cur.dvl_velocity_ned_mps = Some([v.x, v.y]);
                    self.dvl_t_s = Some(t_s);
                } else {
                    self.rejected.dvl += 1;
                }
            }
            // A velocity over ground in NED, as MAVLink defines VISION_SPEED_ESTIMATE.
            MavMessage::VISION_SPEED_ESTIMATE(v) => {
                if speed_ok([v.x as f64, v.y as f64]) {
                    cur.dvl_velocity_ned_mps = Some([v.x as f64, v.y as f64]);
                    self.dvl_t_s = Some(t_s);
                } else {
                    self.rejected.dvl += 1;
                }
            }
            // VFR_HUD `airspeed` is not read as a speed through the water: ArduSub reports its
            // AHRS's airspeed estimate there, which with no wind estimate is the speed over
            // the ground (0.96-1.00 m/s at 1 m/s over ground in SITL); taking it as a water
            // speed would pull the current's estimate toward zero. The water speed comes from
            // the power and thrust (`auv_core::govern`), or a DVL's velocity gives the ground
            // speed directly.
            MavMessage::MISSION_CURRENT(m) => cur.mission_seq = Some(m.seq),
            MavMessage::SERVO_OUTPUT_RAW(o) if o.port == 0 => {
                cur.servo_pwm_us = Some([
                    o.servo1_raw,
                    o.servo2_raw,
                    o.servo3_raw,
                    o.servo4_raw,
                    o.servo5_raw,
                    o.servo6_raw,
                    o.servo7_raw,
                    o.servo8_raw,
                ]);
                self.servo_t_s = Some(t_s);
            }
            MavMessage::PARAM_VALUE(p) => {
                if let Ok(name) = p.param_id.to_str() {
                    self.motor_params.hear(name, p.param_value);
                }
            }
            MavMessage::HOME_POSITION(h) => {
                self.home_geo = Some((h.latitude as f64 * 1e-7, h.longitude as f64 * 1e-7));
            }
            MavMessage::GPS_GLOBAL_ORIGIN(o) if self.plane.is_none() => {
                self.plane = Some(LocalTangentPlane::new(
                    o.latitude as f64 * 1e-7,
                    o.longitude as f64 * 1e-7,
                ));
            }
            // No fix: ArduSub without a position source reports (0, 0). A sample without a
            // position (the energy still counts), unless local positions drive the samples.
            MavMessage::GLOBAL_POSITION_INT(g) if g.lat == 0 && g.lon == 0 => {
                if self.local && !self.global {
                    return None;
                }
                cur.t_s = t_s;
                freshen(cur, self.dvl_t_s, self.servo_t_s, self.voltage_v, t_s);
                cur.position_ned_m = None;
                cur.velocity_ned_mps = None;
                return Some(*cur);
            }
            MavMessage::GLOBAL_POSITION_INT(g) => {
                self.global = true;
                let (lat, lon) = (g.lat as f64 * 1e-7, g.lon as f64 * 1e-7);
                if lat.abs() > 90.0 || lon.abs() > 180.0 {
                    self.rejected.position += 1;
                    return None;
                }
                let pl = *self
                    .plane
                    .get_or_insert_with(|| LocalTangentPlane::new(lat, lon));
                let (n, e) = pl.to_ned(lat, lon);
                if !self.accept_fix(t_s, [n, e]) {
                    return None;
                }
                let velocity = self.checked_velocity([g.vx as f64 * 1e-2, g.vy as f64 * 1e-2]);
                let cur = &mut self.cur;
                cur.t_s = t_s;
                freshen(cur, self.dvl_t_s, self.servo_t_s, self.voltage_v, t_s);
                cur.position_ned_m = Some([n, e]);
                cur.velocity_ned_mps = velocity;
                if g.hdg != u16::MAX && g.hdg < 36000 && !self.attitude {
                    cur.heading_rad = Some((g.hdg as f64 * 1e-2).to_radians());
                }
                return Some(*cur);
            }
            MavMessage::LOCAL_POSITION_NED(l) if !self.global => {
                self.local = true;
                let p = [l.x as f64, l.y as f64];
                if !p.iter().all(|x| x.is_finite() && x.abs() <= 2e7) {
                    self.rejected.position += 1;
                    return None;
                }
                if !self.accept_fix(t_s, p) {
                    return None;
                }
                let velocity = self.checked_velocity([l.vx as f64, l.vy as f64]);
                let cur = &mut self.cur;
                cur.t_s = t_s;
                freshen(cur, self.dvl_t_s, self.servo_t_s, self.voltage_v, t_s);
                cur.position_ned_m = Some(p);
                cur.velocity_ned_mps = velocity;
                return Some(*cur);
            }
            _ => {}
        }
        None
    }
}

/// Whether a message is a position report (GLOBAL_POSITION_INT, LOCAL_POSITION_NED): what
/// makes a sample.
pub fn is_position(m: &MavMessage) -> bool {
    matches!(
        m,
        MavMessage::GLOBAL_POSITION_INT(_) | MavMessage::LOCAL_POSITION_NED(_)
    )
}

/// The vehicle's samples: the system that sends position reports (the first such, a
/// ground station's own packets left out), one sample per position report, timed by the log.
pub fn samples(log: &Log) -> Option<(Vec<Sample>, Vehicle)> {
    let system_id = log
        .packets
        .iter()
        .find(|p| is_position(&p.message))?
        .system_id;
    let sent = |f: fn(&MavMessage) -> bool| {
        log.packets
            .iter()
            .any(|p| p.system_id == system_id && f(&p.message))
    };
    let mut tracker = SampleAssembler::new(
        sent(|m| matches!(m, MavMessage::GLOBAL_POSITION_INT(g) if g.lat != 0 || g.lon != 0)),
        sent(|m| matches!(m, MavMessage::ATTITUDE(_))),
    );
    tracker.local = !tracker.global && sent(|m| matches!(m, MavMessage::LOCAL_POSITION_NED(_)));
    let t0 = log.packets[0].time_us;
    let out = log
        .packets
        .iter()
        .filter(|p| p.system_id == system_id)
        .filter_map(|p| {
            let t_s = (p.time_us.saturating_sub(t0)) as f64 * 1e-6;
            tracker.update(t_s, &p.message)
        })
        .collect();
    Some((
        out,
        Vehicle {
            system_id,
            submarine: tracker.submarine(),
            origin_geo: tracker.origin_geo(),
            motor_params: tracker.motor_params(),
            rejected: tracker.rejected(),
        },
    ))
}

pub use crate::tlog_mission::{mission, MissionItem, Waypoints};

#[cfg(test)]
mod tests;
