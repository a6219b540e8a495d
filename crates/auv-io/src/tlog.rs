//! MAVLink telemetry logs (`.tlog`, as QGroundControl, MAVProxy and pymavlink write them):
//! each packet, MAVLink 1 or 2, after its 8-byte big-endian time in microseconds since 1970.
//! Packets are checked by their CRC (with the `ardupilotmega` dialect's CRC_EXTRA, the
//! `mavlink` crate) and decoded; a damaged stretch is skipped to the next packet that checks.
//!
//! [`samples`] turns the vehicle's packets into [`auv_core::telemetry::Sample`]s, one per
//! position report (GLOBAL_POSITION_INT, else LOCAL_POSITION_NED), with the latest of the
//! others: heading (ATTITUDE, else the position's `hdg`), battery voltage and current
//! (SYS_STATUS, else BATTERY_STATUS), the energy consumed (BATTERY_STATUS `energy_consumed`),
//! the mission item (MISSION_CURRENT), arming (HEARTBEAT), and a water speed (VFR_HUD
//! `airspeed`, when the vehicle reports one above zero; ArduSub reports 0).

use crate::InputError;
use auv_core::current::grid::LocalTangentPlane;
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
    let mut last_time: Option<u64> = None;
    while i + 8 + 8 <= bytes.len() {
        let time_us = u64::from_be_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
        let f = &bytes[i + 8..];
        // A plausible record: a magic byte, and a time within a day of the last one.
        let plausible_time = last_time.is_none_or(|t| time_us.abs_diff(t) < 86_400_000_000);
        let parsed = if plausible_time {
            match f[0] {
                V1 => frame_v1(f),
                V2 => frame_v2(f),
                _ => None,
            }
        } else {
            None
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
        last_time = Some(time_us);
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
}

/// The vehicle's samples: the system that sends position reports (the first such, a
/// ground station's own packets left out), one sample per position report.
pub fn samples(log: &Log) -> Option<(Vec<Sample>, Vehicle)> {
    let is_position = |m: &MavMessage| {
        matches!(
            m,
            MavMessage::GLOBAL_POSITION_INT(_) | MavMessage::LOCAL_POSITION_NED(_)
        )
    };
    let system_id = log
        .packets
        .iter()
        .find(|p| is_position(&p.message))?
        .system_id;
    let global = log.packets.iter().any(|p| {
        p.system_id == system_id && matches!(p.message, MavMessage::GLOBAL_POSITION_INT(_))
    });
    let attitude = log
        .packets
        .iter()
        .any(|p| p.system_id == system_id && matches!(p.message, MavMessage::ATTITUDE(_)));
    let t0 = log.packets[0].time_us;
    let mut cur = Sample::default();
    let mut plane: Option<LocalTangentPlane> = None;
    let mut submarine = false;
    let mut voltage_v: Option<f64> = None;
    let mut out = Vec::new();
    for p in log.packets.iter().filter(|p| p.system_id == system_id) {
        let t_s = (p.time_us.saturating_sub(t0)) as f64 * 1e-6;
        match &p.message {
            MavMessage::HEARTBEAT(h) => {
                if h.mavtype == MavType::MAV_TYPE_SUBMARINE {
                    submarine = true;
                }
                cur.armed = Some(
                    h.base_mode
                        .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
                );
            }
            MavMessage::SYS_STATUS(s)
                if s.voltage_battery != u16::MAX && s.current_battery >= 0 =>
            {
                let v = s.voltage_battery as f64 * 1e-3;
                let a = s.current_battery as f64 * 1e-2;
                voltage_v = Some(v);
                cur.current_a = Some(a);
                cur.power_w = Some(v * a);
            }
            MavMessage::BATTERY_STATUS(b) => {
                if b.energy_consumed >= 0 {
                    cur.consumed_j = Some(b.energy_consumed as f64 * 100.0);
                }
                // Only when SYS_STATUS gives no battery figures.
                if voltage_v.is_none() && b.voltages[0] != u16::MAX && b.current_battery >= 0 {
                    let v = b.voltages[0] as f64 * 1e-3;
                    let a = b.current_battery as f64 * 1e-2;
                    cur.current_a = Some(a);
                    cur.power_w = Some(v * a);
                }
            }
            MavMessage::ATTITUDE(a) => cur.heading_rad = Some(a.yaw as f64),
            MavMessage::VFR_HUD(v) => {
                cur.water_speed_mps = (v.airspeed > 0.0).then_some(v.airspeed as f64);
            }
            MavMessage::MISSION_CURRENT(m) => cur.mission_seq = Some(m.seq),
            MavMessage::GLOBAL_POSITION_INT(g) => {
                let (lat, lon) = (g.lat as f64 * 1e-7, g.lon as f64 * 1e-7);
                let pl = *plane.get_or_insert_with(|| LocalTangentPlane::new(lat, lon));
                let (n, e) = pl.to_ned(lat, lon);
                cur.t_s = t_s;
                cur.position_ned_m = Some([n, e]);
                cur.velocity_ned_mps = Some([g.vx as f64 * 1e-2, g.vy as f64 * 1e-2]);
                if g.hdg != u16::MAX && !attitude {
                    cur.heading_rad = Some((g.hdg as f64 * 1e-2).to_radians());
                }
                out.push(cur);
            }
            MavMessage::LOCAL_POSITION_NED(l) if !global => {
                cur.t_s = t_s;
                cur.position_ned_m = Some([l.x as f64, l.y as f64]);
                cur.velocity_ned_mps = Some([l.vx as f64, l.vy as f64]);
                out.push(cur);
            }
            _ => {}
        }
    }
    Some((
        out,
        Vehicle {
            system_id,
            submarine,
            origin_geo: plane.map(|p| (p.lat0_deg, p.lon0_deg)),
        },
    ))
}

/// The vehicle's mission as the log holds it (MISSION_ITEM_INT, or MISSION_ITEM, sent by the
/// vehicle when a ground station downloaded it): each item's `(north, east)` on the plane at
/// `origin` (deg), indexed by its `seq` (item 0 is ArduPilot's home); the last download wins.
/// Empty when the log holds no mission.
pub fn mission(log: &Log, system_id: u8, origin: (f64, f64)) -> Vec<[f64; 2]> {
    let plane = LocalTangentPlane::new(origin.0, origin.1);
    let mut items: std::collections::BTreeMap<u16, [f64; 2]> = Default::default();
    for p in log.packets.iter().filter(|p| p.system_id == system_id) {
        let (seq, lat, lon) = match &p.message {
            MavMessage::MISSION_COUNT(_) => {
                items.clear();
                continue;
            }
            MavMessage::MISSION_ITEM_INT(m) => (m.seq, m.x as f64 * 1e-7, m.y as f64 * 1e-7),
            // The float form, deprecated since 2020 but still sent by older autopilots.
            #[allow(deprecated)]
            MavMessage::MISSION_ITEM(m) => (m.seq, m.x as f64, m.y as f64),
            _ => continue,
        };
        let (n, e) = plane.to_ned(lat, lon);
        items.insert(seq, [n, e]);
    }
    // Only a mission whose items run 0, 1, 2, ... without a gap.
    if items.keys().enumerate().any(|(i, k)| *k as usize != i) {
        return Vec::new();
    }
    items.into_values().collect()
}
