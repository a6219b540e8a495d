//! The mission's download: MISSION_REQUEST_LIST, MISSION_COUNT, the items one by one (each
//! request resent after silence, items out of order asked for again), and the mission read
//! made the governor's waypoints.

use super::*;

impl Session {
    pub(super) fn start_download(&mut self, now_s: f64) {
        let (ts, tc) = self.target();
        self.last_check_s = self.t_s;
        self.last_request_s = now_s;
        self.download = Download::List {
            sent_s: now_s,
            tries: 1,
        };
        self.out.push(request_list(ts, tc));
    }

    pub(super) fn on_count(&mut self, now_s: f64, count: u16) {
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

    pub(super) fn on_item(&mut self, now_s: f64, message: &MavMessage) {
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
    pub(super) fn mission_read(&mut self, items: Vec<MissionItem>) {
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
    pub(super) fn home_moved(&self) -> bool {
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
    pub(super) fn apply_mission(&mut self) {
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
}

pub(super) fn request_list(ts: u8, tc: u8) -> MavMessage {
    MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
        target_system: ts,
        target_component: tc,
    })
}

#[allow(deprecated)]
pub(super) fn request_item_float(ts: u8, tc: u8, seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
        seq,
        target_system: ts,
        target_component: tc,
    })
}

pub(super) fn request_item(ts: u8, tc: u8, seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: ts,
        target_component: tc,
    })
}
