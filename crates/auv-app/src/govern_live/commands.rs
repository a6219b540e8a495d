//! What the session sends and checks: COMMAND_LONG (DO_CHANGE_SPEED, DO_SET_MODE) with its
//! COMMAND_ACK tracked and the command resent when none comes, the GUIDED return's position
//! target, and STATUSTEXT.

use super::*;

impl Session {
    pub(super) fn on_ack(&mut self, now_s: f64, a: &COMMAND_ACK_DATA) {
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
                    Commanded::Speed {
                        sent_mps,
                        water_mps,
                    } => {
                        self.commanded_mps = Some(sent_mps);
                        let text = match self.settings.speed_command {
                            SpeedCommand::Ground => format!(
                                "ground speed {sent_mps:.3} m/s accepted (the plan's \
                                 {water_mps:.3} m/s through the water in the estimated current)"
                            ),
                            SpeedCommand::Water => {
                                format!("speed {sent_mps:.3} m/s through the water accepted")
                            }
                        };
                        self.event("command", text);
                    }
                    Commanded::Mode => {
                        self.return_state = Return::Returning { targets_sent: 0 };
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
                if p.what == Commanded::Mode {
                    self.return_state = Return::NotAsked;
                }
                if let Commanded::Speed { sent_mps, .. } = p.what {
                    // Not asked again for the same speed.
                    self.commanded_mps = Some(sent_mps);
                }
                self.event(
                    "command_failed",
                    format!("the vehicle refused {:?}: {r:?}", p.what),
                );
            }
        }
    }

    pub(super) fn command(&mut self, what: Commanded, command: MavCmd, params: [f32; 7]) {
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

    /// DO_CHANGE_SPEED of `sent_mps` (the ground speed or the water speed `water_mps`, as the
    /// settings say) with its speed type (1 ground, 0 air; throttle -1, unchanged).
    pub(super) fn command_speed(&mut self, sent_mps: f64, water_mps: f64) {
        let kind = match self.settings.speed_command {
            SpeedCommand::Ground => 1.0,
            SpeedCommand::Water => 0.0,
        };
        self.command(
            Commanded::Speed {
                sent_mps,
                water_mps,
            },
            MavCmd::MAV_CMD_DO_CHANGE_SPEED,
            [kind, mavlink_f32(sent_mps), -1.0, 0.0, 0.0, 0.0, 0.0],
        );
    }

    pub(super) fn send_home_target(&mut self) {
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
                alt: mavlink_f32(-w.depth_m),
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
        if let Return::Returning { targets_sent } = &mut self.return_state {
            *targets_sent += 1;
        }
    }

    pub(super) fn statustext(&mut self, severity: MavSeverity, text: &str) {
        self.out.push(MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity,
            text: text.into(),
        }));
    }
}
