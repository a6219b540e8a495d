//! The governor end to end over MAVLink, without a vehicle: `simulate --mavlink` (the
//! BlueROV2 Heavy's 6-DOF closed loop as an ArduSub vehicle, 25 times faster than real time)
//! and `govern --connect --command` in a current that reverses every 5 min, the link cut for
//! 30 s of the vehicle's time. Holding the water speeds it is sent, the governed run must go at
//! least 98 % as far as the in-process outer loop (`simulate` with the same planner),
//! re-planning at the reversals; during the cut the governor says it lost the telemetry and
//! commands nothing, then commands again. Holding them over the ground, as ArduSub does, it goes
//! farther sent the ground speeds the plans imply than sent their water speeds. And the flags'
//! errors.

mod common;
use common::*;
use serde_json::Value;
use std::process::{Command, Stdio};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn governed_over_mavlink_it_goes_as_far_as_the_outer_loop_in_process() {
    let scenario = repo("examples/mavlink/bluerov2-reversing.toml");
    let s = scenario.to_str().unwrap();
    let dir = temp_dir("mavlink-e2e");
    let lines = dir.join("governor.jsonl");
    let sim = governed(
        &[
            "--speedup",
            "25",
            "--link-outage",
            "450,30",
            "--holds",
            "water",
        ],
        &[
            "--speed-command",
            "water",
            "--log",
            lines.to_str().unwrap(),
            "--json",
        ],
    );
    let inproc = run(&["simulate", s]);
    assert!(inproc.status.success(), "{}", stderr(&inproc));
    let inproc: Value = serde_json::from_slice(&inproc.stdout).unwrap();
    let (far, near) = (
        sim["distance_m"].as_f64().unwrap(),
        inproc["distance_m"].as_f64().unwrap(),
    );
    assert_eq!(sim["stop_reason"], "battery");
    assert!(far >= 0.98 * near, "{far} m governed, {near} m in-process");
    let rows: Vec<Value> = std::fs::read_to_string(&lines)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let events = |kind: &str| -> Vec<f64> {
        rows.iter()
            .filter(|r| r["event"] == kind)
            .map(|r| r["t_s"].as_f64().unwrap())
            .collect()
    };
    // A change detected within 30 s of each reversal the vehicle lived through, and a re-plan
    // after it.
    let changes: Vec<f64> = rows
        .iter()
        .filter(|r| r["change_detected"] == true)
        .map(|r| r["t_s"].as_f64().unwrap())
        .collect();
    let replans: Vec<f64> = rows
        .iter()
        .filter(|r| r["replanned"] == true)
        .map(|r| r["t_s"].as_f64().unwrap())
        .collect();
    let end = sim["duration_s"].as_f64().unwrap();
    for k in 1..((end - 30.0) / 300.0) as usize + 1 {
        let at = 300.0 * k as f64;
        if (at - 450.0).abs() < 60.0 {
            continue;
        }
        assert!(
            changes.iter().any(|t| *t >= at && *t < at + 30.0),
            "no change detected after {at} s: {changes:?}"
        );
        assert!(
            replans.iter().any(|t| *t >= at && *t < at + 45.0),
            "no re-plan after {at} s: {replans:?}"
        );
    }
    // The cut: said, nothing commanded, then commanding again.
    let lost = events("link_lost");
    assert!(lost.iter().any(|t| (445.0..=480.0).contains(t)), "{lost:?}");
    let back = events("link_back");
    assert!(back.iter().any(|t| (470.0..=500.0).contains(t)), "{back:?}");
    let speeds = sim["speeds"].as_array().unwrap();
    assert!(speeds
        .iter()
        .all(|v| !(451.0..479.0).contains(&v["t_s"].as_f64().unwrap())));
    assert!(
        speeds.iter().any(|v| v["t_s"].as_f64().unwrap() >= 480.0),
        "commanding again after the cut: {speeds:?}"
    );
}

/// `simulate --mavlink` of the reversing-current example with `vehicle` flags, governed by
/// `govern --connect --command` with `governor` flags (the link given up 2 s after the
/// vehicle's end); the vehicle's summary.
fn governed(vehicle: &[&str], governor: &[&str]) -> Value {
    let s = repo("examples/mavlink/bluerov2-reversing.toml");
    let port = free_port();
    let bin = env!("CARGO_BIN_EXE_auv-energy");
    let sim = Command::new(bin)
        .args(["simulate", s.to_str().unwrap(), "--mavlink"])
        .arg(format!("tcpin:127.0.0.1:{port}"))
        .args(vehicle)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let gov = Command::new(bin)
        .args(["govern", "--connect", &format!("tcp:127.0.0.1:{port}")])
        .args(["--scenario", s.to_str().unwrap(), "--command"])
        .args(["--link-timeout", "0.5", "--give-up-after", "2"])
        .args(governor)
        .output()
        .unwrap();
    let sim = sim.wait_with_output().unwrap();
    assert!(gov.status.success(), "{}", stderr(&gov));
    assert!(sim.status.success(), "{}", stderr(&sim));
    serde_json::from_slice(&sim.stdout).unwrap()
}

/// The distance the simulated vehicle holding its speeds as `holds` goes, governed with
/// `--speed-command sent`, and the speeds it was sent.
fn governed_distance(holds: &str, sent: &str) -> (f64, Vec<Value>) {
    let sim = governed(
        &["--speedup", "50", "--holds", holds],
        &["--speed-command", sent],
    );
    assert_eq!(sim["stop_reason"], "battery");
    let speeds = sim["speeds"].as_array().unwrap().clone();
    (sim["distance_m"].as_f64().unwrap(), speeds)
}

/// ArduSub holds DO_CHANGE_SPEED over the ground: sent the plans' water speeds (what the
/// governor did before), in this current of 0.08 m/s against speeds of 0.1 to 0.3 m/s, it
/// flies them as ground speeds and goes about 186 m; sent the ground speeds the plans imply in
/// the estimated current, about 249 m (the in-process outer loop, holding water speeds, 280 m:
/// at each reversal the vehicle holds the old ground speed in the new current until the
/// estimate moves; sent water speeds it went 186 to 220 m over runs, as the commands fall
/// against the reversals). The test asks for 5 % farther.
#[test]
fn holding_ground_speed_it_goes_farther_sent_ground_speeds() {
    let (water, _) = governed_distance("ground", "water");
    let (ground, speeds) = governed_distance("ground", "ground");
    assert!(
        ground >= 1.05 * water,
        "{ground} m sent ground speeds, {water} m sent water speeds"
    );
    assert!(speeds.len() >= 3, "{speeds:?}");
}

#[test]
fn bad_flags_are_bad_input() {
    let s = repo("examples/mavlink/bluerov2-reversing.toml");
    let s = s.to_str().unwrap();
    let cases: &[&[&str]] = &[
        &["govern", "--scenario", s, "--connect", "tcp:nowhere"],
        &[
            "govern",
            "--scenario",
            s,
            "--connect",
            "tcp:127.0.0.1:1",
            "--reserve-action",
            "return",
        ],
        &[
            "govern",
            "--scenario",
            s,
            "--connect",
            "tcp:127.0.0.1:1",
            "--link-timeout",
            "0",
        ],
        &[
            "govern",
            "--scenario",
            s,
            "--connect",
            "tcp:127.0.0.1:1",
            "--duration",
            "nan",
        ],
        &[
            "govern",
            "--scenario",
            s,
            "--connect",
            "tcp:127.0.0.1:1",
            "--give-up-after",
            "-1",
        ],
        &["govern", "--scenario", s, "--command"],
        &[
            "simulate",
            s,
            "--mavlink",
            "tcpin:127.0.0.1:1",
            "--speedup",
            "0",
        ],
        &[
            "simulate",
            s,
            "--mavlink",
            "tcpin:127.0.0.1:1",
            "--link-outage",
            "10",
        ],
        &["simulate", s, "--speedup", "5"],
    ];
    for args in cases {
        let r = run(args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(!stderr(&r).is_empty());
    }
    // Nobody at the address: a failure to connect (exit 1), said, after the retries.
    let r = run(&[
        "govern",
        "--scenario",
        s,
        "--connect",
        &format!("tcp:127.0.0.1:{}", free_port()),
        "--give-up-after",
        "0",
    ]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("cannot connect"), "{}", stderr(&r));
}
