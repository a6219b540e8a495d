//! The session against the simulated ArduSub, message by message.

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

/// A kinematic vehicle at 2 Hz that crabs along its legs at its commanded ground speed in
/// `CURRENT` (as ArduSub holds it), speaking through a [`SimVehicle`]; `wall` runs 1:1 with vehicle time unless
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
        // As ArduSub: the commanded speed held over the ground along the leg, the water
        // velocity whatever holds it in the current.
        let u = self.v.water_speed_for([hn, he], CURRENT);
        let g = [self.v.speed_mps * hn, self.v.speed_mps * he];
        let w = [g[0] - CURRENT[0], g[1] - CURRENT[1]];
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
    // The vehicle holds the ground speed the plan implies in the estimated current, so it
    // flies the planned speed through the water.
    let (u, g) = (
        last.planned_speed_mps.unwrap(),
        last.planned_ground_speed_mps.unwrap(),
    );
    assert!(
        (b.v.speed_mps - g).abs() <= 0.01 * g,
        "{} {g}",
        b.v.speed_mps
    );
    assert_eq!(
        b.s.commanded_mps().map(|c| (c - g).abs() <= 0.01 * g),
        Some(true)
    );
    let (a, z) = (b.legs[b.seq - 1], b.legs[b.seq]);
    let len = (z[0] - a[0]).hypot(z[1] - a[1]);
    let flown =
        b.v.water_speed_for([(z[0] - a[0]) / len, (z[1] - a[1]) / len], CURRENT);
    assert!(
        (flown - u).abs() <= 0.02 * u,
        "through the water {flown}, planned {u}"
    );
    // In this current (0.1 m/s north, 0.05 m/s west) the two differ.
    assert!((g - u).abs() > 0.01, "{g} {u}");
    assert!(b
        .commands
        .iter()
        .any(|(_, v)| (*v as f64 - g).abs() <= 0.01 * g));
    assert!(ev
        .iter()
        .any(|e| e.kind == "command" && e.text.contains("ground speed")));
}

/// With `SpeedCommand::Water` the command carries the water speed (speed type 0).
#[test]
fn an_autopilot_that_holds_water_speed_is_sent_the_water_speed() {
    let mut s = session(true, 2e5, 2e4);
    s.settings.speed_command = SpeedCommand::Water;
    let mut b = Bench::new(s);
    let (ev, rep) = b.run(300.0);
    let u = rep.last().unwrap().planned_speed_mps.unwrap();
    assert_eq!(
        b.s.commanded_mps().map(|c| (c - u).abs() <= 0.01 * u),
        Some(true)
    );
    assert!(ev
        .iter()
        .any(|e| e.kind == "command" && e.text.contains("through the water accepted")));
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
