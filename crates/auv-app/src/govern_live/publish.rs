//! Each telemetry sample to the governor, and its reports published: NAMED_VALUE_FLOAT,
//! the periodic STATUSTEXT, the reserve's warning and the return.

use super::*;

/// Ground speeds are commanded once the current's estimate is within this (m/s, one standard
/// deviation; the estimate starts at 0.5).
pub const GROUND_SPEED_SIGMA_MPS: f64 = 0.2;

impl Session {
    pub(super) fn on_sample(&mut self, mut s: auv_core::telemetry::Sample) {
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

    pub(super) fn publish(&mut self, r: &Report) {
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
                    value: mavlink_f32(v),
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
                && self.return_state == Return::NotAsked
                && self.pending.is_none()
            {
                self.return_state = Return::ModeSent;
                self.command(
                    Commanded::Mode,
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
        match self.return_state {
            Return::NotAsked => {
                self.speed_if_moved(
                    r.planned_speed_mps,
                    r.planned_ground_speed_mps,
                    r.current_sigma_mps,
                );
            }
            Return::Returning { targets_sent } => {
                if targets_sent < 3 {
                    self.send_home_target();
                }
                self.speed_if_moved(
                    r.home_speed_mps,
                    r.home_ground_speed_mps,
                    r.current_sigma_mps,
                );
            }
            Return::ModeSent => {}
        }
    }

    /// Commands the planned water speed `water` (over the ground `ground` in the estimated
    /// current) when what the settings send differs by more than 1 % from what was last
    /// accepted: a new plan, or the estimate moving the ground speed.
    fn speed_if_moved(&mut self, water: Option<f64>, ground: Option<f64>, sigma_mps: f64) {
        let Some(u) = water else {
            return;
        };
        let sent = match self.settings.speed_command {
            SpeedCommand::Water => u,
            // Until the current is known, there is no ground speed the plan implies: the
            // vehicle keeps its own (a ground speed computed in a current taken as still water
            // could slow it below what its power says anything at, and the estimate would
            // never come). A plan with no headway here has none either.
            SpeedCommand::Ground if sigma_mps > GROUND_SPEED_SIGMA_MPS => return,
            SpeedCommand::Ground => match ground.filter(|g| g.is_finite() && *g > 0.0) {
                Some(g) => g,
                None => return,
            },
        };
        if self
            .commanded_mps
            .is_none_or(|c| (c - sent).abs() > 0.01 * sent.max(0.1))
        {
            self.command_speed(sent, u);
        }
    }
}
