//! The link's health and what the vehicle is asked to stream: the telemetry streams asked for
//! when positions stop coming, and the motor parameters that decide the thrust estimator.

use super::*;

impl Session {
    /// Asks for the motor parameters not heard yet, every 5 s, [`PARAM_TRIES`] times; then
    /// decides with what came.
    pub(super) fn ask_for_params(&mut self, now_s: f64) {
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
    pub(super) fn decide_thrust(&mut self) {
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

    /// The vehicle is heard but sends no positions (an autopilot that streams only what a
    /// ground station asks for, as ArduPilot on a port whose SRn_ rates are 0): ask for what
    /// the governor reads. Telemetry rates only: nothing the vehicle does changes.
    pub(super) fn ask_for_streams(&mut self, now_s: f64) {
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
}

/// REQUEST_DATA_STREAM of every stream at 2 Hz: superseded by SET_MESSAGE_INTERVAL, still what
/// ArduPilot's stream groups (SRn_) answer to and what MAVProxy sends.
#[allow(deprecated)]
pub(super) fn request_streams(ts: u8, tc: u8) -> MavMessage {
    MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
        target_system: ts,
        target_component: tc,
        req_stream_id: MavDataStream::MAV_DATA_STREAM_ALL,
        req_message_rate: 2,
        start_stop: 1,
    })
}
