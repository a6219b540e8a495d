//! Telemetry that cannot be believed as it comes: `log` and `govern --replay` on damaged
//! copies of the scripted ArduSub log (`tests/fixtures/scripted_sub.tlog`), made here from it:
//! every packet is valid MAVLink (edited messages are encoded again with their CRC), so only
//! the checks of the telemetry itself stand between the damage and a wrong answer. Each case
//! either answers within 5 % of the undamaged log (the return time, the energy, the distance),
//! saying what it skipped, or exits non-zero naming why.

mod common;
use auv_io::tlog::Packet;
use common::*;
use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::{MavHeader, MavlinkVersion};
use serde_json::Value;

/// The fixture's packets, decoded.
fn fixture() -> Vec<Packet> {
    let bytes = std::fs::read(repo("tests/fixtures/scripted_sub.tlog")).unwrap();
    auv_io::tlog::read_tlog("fixture", &bytes).unwrap().packets
}

/// Packets as a `.tlog`: each after its 8-byte time, encoded again (MAVLink 2, CRC computed).
fn tlog(packets: &[Packet]) -> Vec<u8> {
    let mut out = Vec::new();
    for (k, p) in packets.iter().enumerate() {
        out.extend_from_slice(&p.time_us.to_be_bytes());
        let header = MavHeader {
            system_id: p.system_id.into(),
            component_id: p.component_id,
            sequence: k as u8,
        };
        mavlink::write_versioned_msg(&mut out, MavlinkVersion::V2, header, &p.message).unwrap();
    }
    out
}

/// A small deterministic generator (xorshift), so the damage is the same on every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

const SCENARIO: &str = "examples/mavlink/scripted-sub.toml";

/// `(log --json, govern --replay --json)` of `packets` written as `name`, or the outputs
/// when either fails.
fn analyse(name: &str, packets: &[Packet]) -> Result<(Value, Value), (String, String)> {
    let dir = temp_dir("damaged");
    let path = dir.join(format!("{name}.tlog"));
    std::fs::write(&path, tlog(packets)).unwrap();
    let p = path.to_str().unwrap();
    let l = run(&["log", p, "--json"]);
    let scenario = repo(SCENARIO);
    let g = run(&[
        "govern",
        "--scenario",
        scenario.to_str().unwrap(),
        "--replay",
        p,
        "--json",
    ]);
    if !l.status.success() || !g.status.success() {
        return Err((
            format!("{:?} {}", l.status.code(), stderr(&l)),
            format!("{:?} {}", g.status.code(), stderr(&g)),
        ));
    }
    Ok((
        serde_json::from_slice(&l.stdout).unwrap(),
        serde_json::from_slice(&g.stdout).unwrap(),
    ))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Within 5 % (of the larger magnitude) of the undamaged log's answer.
fn close(case: &str, what: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 0.05 * want.abs().max(got.abs()),
        "{case}: {what} {got}, undamaged {want}"
    );
}

/// Every damage case against the undamaged answer: the return time, the log's duration,
/// energy and distance, and the current, each within 5 %; what was checked is reported.
#[test]
fn damaged_logs_answer_as_the_undamaged_one_or_refuse() {
    let clean = fixture();
    let (l0, g0) = analyse("clean", &clean).expect("the clean log");
    let ret0 = f(&g0["first_return_needed_s"]);
    let is_pos = |m: &MavMessage| matches!(m, MavMessage::GLOBAL_POSITION_INT(_));
    let mut cases: Vec<(&str, Vec<Packet>)> = Vec::new();
    // 1 % of the timestamps' bytes damaged (no CRC covers them).
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut p = clean.clone();
    for _ in 0..(p.len() * 8 / 100) {
        let i = (rng.next() % p.len() as u64) as usize;
        let byte = rng.next() % 8;
        p[i].time_us ^= (1 + rng.next() % 255) << (8 * byte);
    }
    cases.push(("timestamps damaged", p));
    // Time going back or jumping: the log twice, all zero, all at the maximum, an hour back
    // halfway, a gap of an hour halfway.
    let mut p = clean.clone();
    p.extend(clean.iter().cloned());
    cases.push(("the log twice", p));
    let mut p = clean.clone();
    p.iter_mut().for_each(|x| x.time_us = 0);
    cases.push(("timestamps zero", p));
    let mut p = clean.clone();
    p.iter_mut().for_each(|x| x.time_us = u64::MAX);
    cases.push(("timestamps at the maximum", p));
    let half = clean.len() / 2;
    let mut p = clean.clone();
    p[half..]
        .iter_mut()
        .for_each(|x| x.time_us -= 3_600_000_000);
    cases.push(("an hour back", p));
    let mut p = clean.clone();
    p[half..]
        .iter_mut()
        .for_each(|x| x.time_us += 3_600_000_000);
    cases.push(("a gap of an hour", p));
    // Values no vehicle reaches.
    let mut p = clean.clone();
    for (k, x) in p.iter_mut().filter(|x| is_pos(&x.message)).enumerate() {
        if let MavMessage::GLOBAL_POSITION_INT(g) = &mut x.message {
            if k % 20 == 7 {
                (g.vx, g.vy) = (i16::MAX, i16::MIN);
            }
        }
    }
    cases.push(("velocities at the int16 extremes", p));
    let mut p = clean.clone();
    for (k, x) in p.iter_mut().filter(|x| is_pos(&x.message)).enumerate() {
        if let MavMessage::GLOBAL_POSITION_INT(g) = &mut x.message {
            if k % 50 == 11 {
                g.lat = 2_147_000_000; // 214.7 deg
            }
            if k % 50 == 37 {
                g.lat += 90_000_000; // 9 deg: 1000 km
            }
        }
    }
    cases.push(("latitudes out of range and 1000 km jumps", p));
    let mut p = clean.clone();
    for (k, x) in p.iter_mut().enumerate() {
        match &mut x.message {
            MavMessage::SYS_STATUS(s) if k % 7 == 0 => s.voltage_battery = 0,
            MavMessage::BATTERY_STATUS(b) if k % 11 == 0 => b.energy_consumed = 2_000_000_000,
            MavMessage::BATTERY_STATUS(b) if k % 13 == 0 => b.energy_consumed = 0,
            _ => {}
        }
    }
    cases.push(("voltages of zero and energy counts off", p));
    let mut p = clean.clone();
    let a = p
        .iter()
        .position(|x| matches!(x.message, MavMessage::ATTITUDE(_)))
        .unwrap()
        + 4000;
    let a = a + p[a..]
        .iter()
        .position(|x| matches!(x.message, MavMessage::ATTITUDE(_)))
        .unwrap();
    if let MavMessage::ATTITUDE(att) = &mut p[a].message {
        (att.roll, att.pitch, att.yaw) = (f32::NAN, f32::NAN, f32::NAN);
    }
    cases.push(("one attitude not a number", p));
    // Values within the generic bounds but not this vehicle's, or saturated sensors: a
    // current at the int16 limit, a water speed of 15 m/s (the vehicle's fastest is 2), a
    // velocity of 5 m/s now and then, a mission item beyond the mission, a heading of 400 deg.
    let mut p = clean.clone();
    for (k, x) in p.iter_mut().enumerate() {
        match &mut x.message {
            MavMessage::SYS_STATUS(s) if k % 9 == 0 => s.current_battery = i16::MAX,
            MavMessage::VFR_HUD(v) if k % 17 == 0 => v.airspeed = 15.0,
            MavMessage::GLOBAL_POSITION_INT(g) if k % 31 == 0 => {
                (g.vx, g.vy, g.hdg) = (500, -400, 40_000)
            }
            MavMessage::MISSION_CURRENT(m) if k % 41 == 0 => m.seq = 200,
            _ => {}
        }
    }
    cases.push(("saturated and implausible values", p));
    let p: Vec<Packet> = clean
        .iter()
        .filter(|x| !matches!(x.message, MavMessage::MISSION_CURRENT(_)))
        .cloned()
        .collect();
    cases.push(("no MISSION_CURRENT", p));

    for (case, packets) in &cases {
        let (l, g) = analyse(case, packets).unwrap_or_else(|e| panic!("{case}: {e:?}"));
        close(case, "return time", f(&g["first_return_needed_s"]), ret0);
        for key in ["duration_s", "distance_m", "energy_j", "hotel_w"] {
            close(case, key, f(&l[key]), f(&l0[key]));
        }
        for i in 0..2 {
            let c = f(&g["last"]["current_ned_mps"][i]);
            let c0 = f(&g0["last"]["current_ned_mps"][i]);
            assert!((c - c0).abs() < 0.01, "{case}: current {c} against {c0}");
        }
        let said = f(&l["retimed"]) > 0.0
            || f(&l["flights"]) > 1.0
            || !l["rejected"].as_object().unwrap().is_empty()
            || g["legs_from"] == "positions";
        assert!(said, "{case}: nothing said of the damage: {l}");
    }
}

/// A log written backwards is not flights: both commands refuse it (exit 2), saying why.
#[test]
fn a_log_out_of_order_is_refused() {
    let mut p = fixture();
    p.reverse();
    let (l, g) = analyse("reversed", &p).expect_err("out of order");
    for e in [l, g] {
        assert!(
            e.starts_with("Some(2)") && e.contains("out of order"),
            "{e}"
        );
    }
}

/// Without battery telemetry the energy is unknown: `null` in JSON, said in the tables, and
/// never a reserve that looks safe.
#[test]
fn without_battery_telemetry_the_energy_is_unknown() {
    let p: Vec<Packet> = fixture()
        .into_iter()
        .filter(|x| {
            !matches!(
                x.message,
                MavMessage::SYS_STATUS(_) | MavMessage::BATTERY_STATUS(_)
            )
        })
        .collect();
    let (l, g) = analyse("no-battery", &p).unwrap();
    assert_eq!(l["energy_j"], Value::Null);
    assert_eq!(l["energy_measured"], false);
    assert_eq!(l["legs"][0]["energy_j"], Value::Null);
    assert_eq!(g["energy_measured"], false);
    assert_eq!(g["first_return_needed_s"], Value::Null);
    assert_eq!(g["last"]["energy_left_j"], Value::Null);
    assert_eq!(g["last"]["return_needed"], Value::Null);
    let dir = temp_dir("no-battery-table");
    let path = dir.join("n.tlog");
    std::fs::write(&path, tlog(&p)).unwrap();
    let scenario = repo(SCENARIO);
    let t = run(&[
        "govern",
        "--scenario",
        scenario.to_str().unwrap(),
        "--replay",
        path.to_str().unwrap(),
    ]);
    let text = stdout(&t);
    assert!(text.contains("the reserve cannot be judged"), "{text}");
    assert!(!text.contains("never asks"), "{text}");
    let t = run(&["log", path.to_str().unwrap()]);
    assert!(stdout(&t).contains("energy unknown"), "{}", stdout(&t));
}

/// `--reserve-action return` does nothing without `--command`: refused, with a replay too.
#[test]
fn return_without_command_is_refused() {
    let scenario = repo(SCENARIO);
    let tl = repo("tests/fixtures/scripted_sub.tlog");
    let r = run(&[
        "govern",
        "--scenario",
        scenario.to_str().unwrap(),
        "--replay",
        tl.to_str().unwrap(),
        "--reserve-action",
        "return",
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("--reserve-action") && stderr(&r).contains("--command"));
}

/// `--flight K` beyond the log's flights is bad input naming the flag and how many there are;
/// the log twice has two, and each reads as the undamaged log.
#[test]
fn a_flight_beyond_the_log_is_refused() {
    let tl = repo("tests/fixtures/scripted_sub.tlog");
    let r = run(&["log", tl.to_str().unwrap(), "--flight", "2"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("--flight 2") && stderr(&r).contains("1 flight"),
        "{}",
        stderr(&r)
    );
    let mut twice = fixture();
    twice.extend(fixture());
    let dir = temp_dir("flights");
    let p = dir.join("twice.tlog");
    std::fs::write(&p, tlog(&twice)).unwrap();
    let j = |k: &str| -> Value {
        let o = run(&["log", p.to_str().unwrap(), "--json", "--flight", k]);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (a, b) = (j("1"), j("2"));
    assert_eq!(
        (a["flights"].as_u64(), a["flight"].as_u64()),
        (Some(2), Some(1))
    );
    assert_eq!(b["flight"].as_u64(), Some(2));
    assert_eq!(a["distance_m"], b["distance_m"]);
}
