//! A vehicle's mission as the mission protocol carries it (MISSION_ITEM_INT) and as the
//! governor flies it: its waypoints on a local plane, and for each item the waypoint it leads to.

use crate::tlog::Log;
use auv_core::current::grid::LocalTangentPlane;
use mavlink::dialects::ardupilotmega::{MavCmd, MavFrame, MavMessage};

/// One item of a vehicle's mission, as the mission protocol carries it (MISSION_ITEM_INT).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissionItem {
    /// Its place in the mission (0 is ArduPilot's home).
    pub seq: u16,
    /// The command (`MAV_CMD`).
    pub command: MavCmd,
    /// The frame of its coordinates.
    pub frame: MavFrame,
    /// Latitude and longitude (deg) for global frames.
    pub lat_deg: f64,
    /// Longitude (deg).
    pub lon_deg: f64,
    /// Altitude (m, up; negative below the surface for a submarine).
    pub alt_m: f64,
}

impl MissionItem {
    /// The item of a MISSION_ITEM_INT (or the deprecated float MISSION_ITEM).
    pub fn from_message(m: &MavMessage) -> Option<Self> {
        match m {
            MavMessage::MISSION_ITEM_INT(m) => Some(Self {
                seq: m.seq,
                command: m.command,
                frame: m.frame,
                lat_deg: m.x as f64 * 1e-7,
                lon_deg: m.y as f64 * 1e-7,
                alt_m: m.z as f64,
            }),
            // Deprecated since 2020 but still sent by older autopilots.
            #[allow(deprecated)]
            MavMessage::MISSION_ITEM(m) => Some(Self {
                seq: m.seq,
                command: m.command,
                frame: m.frame,
                lat_deg: m.x as f64,
                lon_deg: m.y as f64,
                alt_m: m.z as f64,
            }),
            _ => None,
        }
    }

    /// Whether it is a place to go: a navigation command in a global frame, not at (0, 0)
    /// (ArduPilot's "here"). The `_INT` frames are deprecated synonyms that autopilots still
    /// send.
    #[allow(deprecated)]
    pub fn is_waypoint(&self) -> bool {
        use MavCmd::*;
        let nav = matches!(
            self.command,
            MAV_CMD_NAV_WAYPOINT
                | MAV_CMD_NAV_SPLINE_WAYPOINT
                | MAV_CMD_NAV_LOITER_UNLIM
                | MAV_CMD_NAV_LOITER_TURNS
                | MAV_CMD_NAV_LOITER_TIME
                | MAV_CMD_NAV_LOITER_TO_ALT
        );
        let global = matches!(
            self.frame,
            MavFrame::MAV_FRAME_GLOBAL
                | MavFrame::MAV_FRAME_GLOBAL_INT
                | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT
                | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
                | MavFrame::MAV_FRAME_GLOBAL_TERRAIN_ALT
                | MavFrame::MAV_FRAME_GLOBAL_TERRAIN_ALT_INT
        );
        nav && global
            && (self.lat_deg != 0.0 || self.lon_deg != 0.0)
            && self.lat_deg.abs() <= 90.0
            && self.lon_deg.abs() <= 180.0
    }
}

/// A mission as the governor flies it: its waypoints on a plane, and for each item the
/// waypoint it leads to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Waypoints {
    /// The places to go `(north, east)` (m), in order (home first when item 0 is one).
    pub ned_m: Vec<[f64; 2]>,
    /// For item `seq`, the index in `ned_m` of the first waypoint at or after it (`None` past
    /// the last): what a vehicle flying item `seq` (MISSION_CURRENT) flies to.
    pub target_of_seq: Vec<Option<u16>>,
    /// The mean depth of the waypoints after home (m, down), when their altitudes are
    /// relative (a submarine's negative altitude); 0 otherwise.
    pub depth_m: f64,
    /// Home (item 0) `(north, east)` (m), when it is a place.
    pub home_ned_m: Option<[f64; 2]>,
}

impl Waypoints {
    /// The waypoints of `items` (in `seq` order, 0, 1, 2, ...) on `plane`.
    #[allow(deprecated)]
    pub fn new(items: &[MissionItem], plane: &LocalTangentPlane) -> Self {
        let mut w = Self::default();
        let mut depths = Vec::new();
        let mut index_of = Vec::with_capacity(items.len());
        for it in items {
            if it.is_waypoint() {
                let (n, e) = plane.to_ned(it.lat_deg, it.lon_deg);
                if it.seq == 0 {
                    w.home_ned_m = Some([n, e]);
                } else if matches!(
                    it.frame,
                    MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT
                        | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
                ) {
                    depths.push((-it.alt_m).max(0.0));
                }
                index_of.push(Some(w.ned_m.len()));
                w.ned_m.push([n, e]);
            } else {
                index_of.push(None);
            }
        }
        // Each item's target: its own waypoint, else the next one after it.
        let mut next: Option<u16> = None;
        w.target_of_seq = vec![None; items.len()];
        for (k, ix) in index_of.iter().enumerate().rev() {
            if let Some(i) = ix {
                next = Some(*i as u16);
            }
            w.target_of_seq[k] = next;
        }
        if !depths.is_empty() {
            w.depth_m = depths.iter().sum::<f64>() / depths.len() as f64;
        }
        w
    }

    /// The waypoint a vehicle flying item `seq` flies to.
    pub fn target(&self, seq: Option<u16>) -> Option<u16> {
        seq.and_then(|s| self.target_of_seq.get(s as usize).copied().flatten())
    }
}

/// The vehicle's mission as the log holds it (MISSION_ITEM_INT, or MISSION_ITEM, sent by the
/// vehicle when a ground station downloaded it), in `seq` order; the last download wins.
/// Empty when the log holds no whole mission (items 0, 1, 2, ... without a gap).
pub fn mission(log: &Log, system_id: u8) -> Vec<MissionItem> {
    let mut items: std::collections::BTreeMap<u16, MissionItem> = Default::default();
    for p in log.packets.iter().filter(|p| p.system_id == system_id) {
        if let MavMessage::MISSION_COUNT(_) = &p.message {
            items.clear();
        } else if let Some(it) = MissionItem::from_message(&p.message) {
            items.insert(it.seq, it);
        }
    }
    if items.keys().enumerate().any(|(i, k)| *k as usize != i) {
        return Vec::new();
    }
    items.into_values().collect()
}
