//! `auv-energy simulate` and `calibrate` through the binary.

mod common;
use common::*;
use serde_json::Value;

fn scenario(extra: &str) -> String {
    format!(
        r#"
name = "sim test"
[vehicle]
preset = "bluerov2-heavy"
[power]
hotel_w = 20.0
propulsion_coefficient = 2000.0
max_speed_mps = 0.8
[battery]
initial_energy_j = 5.0e5
final_energy_j = 1.0e5
[path]
waypoints_ned_m = [[0, 0, 2], [60, 0, 2], [60, 40, 5]]
[current]
kind = "uniform"
velocity_ned_mps = [0.1, 0.05, 0.0]
[planner]
mode = "constant"
speed_mps = 0.4
{extra}
"#
    )
}

#[test]
fn writes_timeseries_and_summary() {
    let dir = temp_dir("sim-out");
    let f = dir.join("s.toml");
    std::fs::write(&f, scenario("")).unwrap();
    let out_dir = dir.join("out");
    let out = run(&[
        "simulate",
        f.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    for k in [
        "distance_m",
        "duration_s",
        "energy_used_j",
        "stop_reason",
        "max_cross_track_m",
        "rms_cross_track_m",
        "saturation_s",
        "ledger",
        "transients",
    ] {
        assert!(s.get(k).is_some(), "summary lacks {k}");
    }
    for k in [
        "propulsion_mechanical_j",
        "thruster_losses_j",
        "hotel_j",
        "leakage_j",
        "battery_losses_j",
    ] {
        assert!(s["ledger"][k].as_f64().unwrap() >= 0.0, "{k}");
    }
    assert_eq!(s["stop_reason"], "end_of_path");
    let parts: f64 = [
        "propulsion_mechanical_j",
        "thruster_losses_j",
        "hotel_j",
        "leakage_j",
        "battery_losses_j",
    ]
    .iter()
    .map(|k| s["ledger"][k].as_f64().unwrap())
    .sum();
    let used = s["energy_used_j"].as_f64().unwrap();
    assert!((parts - used).abs() <= 1e-9 * used);
    let ts = std::fs::read_to_string(out_dir.join("timeseries.csv")).unwrap();
    let header = ts.lines().next().unwrap();
    for col in [
        "t_s",
        "x_m",
        "cross_track_m",
        "battery_v",
        "energy_j",
        "hotel_j",
        "tau_x_n",
    ] {
        assert!(header.split(',').any(|c| c == col), "{col}");
    }
    let rows = ts.lines().count() - 1;
    assert!(
        rows as f64 >= s["duration_s"].as_f64().unwrap() - 2.0,
        "one row a second: {rows}"
    );
    assert!(!ts.to_lowercase().contains("nan"));
    // Same input, same bytes.
    let out2 = dir.join("out2");
    assert!(run(&[
        "simulate",
        f.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap()
    ])
    .status
    .success());
    assert_eq!(
        std::fs::read(out_dir.join("timeseries.csv")).unwrap(),
        std::fs::read(out2.join("timeseries.csv")).unwrap()
    );
    // Without --out the summary goes to standard output.
    let out = run(&["simulate", f.to_str().unwrap()]);
    let j: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(j["distance_m"], s["distance_m"]);
}

#[test]
fn bad_simulation_input_exits_2() {
    let dir = temp_dir("sim-bad");
    let cases: Vec<(String, &str)> = vec![
        (
            scenario("").replace("[vehicle]\npreset = \"bluerov2-heavy\"\n", ""),
            "vehicle",
        ),
        (
            scenario("").replace("initial_energy_j = 5.0e5", "initial_energy_j = 5.0e7"),
            "battery.initial_energy_j",
        ),
        (
            scenario("[simulation]\ncontrol_rate_hz = 33.0"),
            "simulation.control_rate_hz",
        ),
        (scenario("[simulation]\ndt_s = -0.01"), "simulation.dt_s"),
        (scenario("[simulation]\nturbo = true"), "turbo"),
        (
            scenario("[controller]\nkp = [1, 1, 1, 1, 1]"),
            "controller.kp",
        ),
        (
            scenario("[controller]\nkv = [1, 1, 1, 1, 1, -1]"),
            "controller.kv",
        ),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let f = dir.join(format!("s{i}.toml"));
        std::fs::write(&f, text).unwrap();
        let out = run(&["simulate", f.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{key}: {}", stderr(&out));
        assert!(stderr(&out).contains(key), "{key}: {}", stderr(&out));
    }
}

#[test]
fn calibrate_writes_a_monotone_power_table_and_the_fit() {
    let dir = temp_dir("calibrate");
    let csv = dir.join("power.csv");
    let out = run(&[
        "calibrate",
        "--vehicle",
        "bluerov2-heavy",
        "--hotel-w",
        "25",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("hotel =") && text.contains("c =") && text.contains("RMS error"),
        "{text}"
    );
    let rows: Vec<(f64, f64)> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    assert!(rows.len() >= 10);
    assert!(rows.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1));
    assert!(rows[0].1 > 25.0);
    // The table plans: a scenario can use it as its power curve.
    let sc = format!(
        "[power]\nhotel_w = {}\ntable = \"power.csv\"\n[battery]\ninitial_energy_j = 5e5\n[path]\nstraight_m = 1e6\n",
        rows[0].1
    );
    let f = dir.join("p.toml");
    std::fs::write(&f, sc).unwrap();
    let out = run(&["plan", f.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // As written: the table alone is a power curve, and the hotel load the calibration was
    // asked for (below the table's power at rest, which holds station too) may stand beside it.
    for hotel in ["", "hotel_w = 25\n"] {
        let sc = format!(
            "[power]\n{hotel}table = \"power.csv\"\n[battery]\ninitial_energy_j = 5e5\n[path]\nstraight_m = 1e6\n"
        );
        std::fs::write(&f, sc).unwrap();
        let out = run(&["plan", f.to_str().unwrap(), "--json"]);
        assert!(out.status.success(), "{hotel}: {}", stderr(&out));
    }
    let out = run(&["calibrate", "--vehicle", "no-such"]);
    assert_eq!(out.status.code(), Some(2));
}

/// The outer loop in the scenario file: a forecast that differs from the truth, estimators,
/// sensor noise and seed; the summary reports re-plans and the estimate's error.
#[test]
fn forecast_and_estimator_tables() {
    let dir = temp_dir("sim-est");
    let text = scenario(
        r#"[forecast]
kind = "uniform"
velocity_ned_mps = [0.0, 0.0, 0.0]
[estimator]
estimators = ["thrust", "dvl"]
seed = 7
dvl_sigma_mps = 0.02
"#,
    )
    .replace("mode = \"constant\"\nspeed_mps = 0.4", "mode = \"paper\"");
    let f = dir.join("e.toml");
    std::fs::write(&f, &text).unwrap();
    let out_dir = dir.join("out");
    let out = run(&[
        "simulate",
        f.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert!(s["replans"].as_u64().unwrap() >= 1);
    assert!(s["planned_range_m"].as_f64().unwrap() > 0.0);
    assert!(
        s["final_estimate_error_mps"].as_f64().unwrap() < 0.03,
        "{}",
        s["final_estimate_error_mps"]
    );
    let ts = std::fs::read_to_string(out_dir.join("timeseries.csv")).unwrap();
    assert!(ts
        .lines()
        .next()
        .unwrap()
        .contains("est_current_n_mps,est_current_e_mps,est_current_d_mps,est_sigma_mps,replans"));
    // Bad estimator keys.
    for (bad, key) in [
        ("estimators = [\"sonar\"]", "estimator.estimators"),
        ("rate_hz = 0.0", "estimator.rate_hz"),
        ("dvl = false\nestimators = [\"dvl\"]", "estimator.dvl"),
    ] {
        let t = scenario(&format!("[estimator]\n{bad}\n"));
        let g = dir.join("bad.toml");
        std::fs::write(&g, t).unwrap();
        let out = run(&["simulate", g.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{key}: {}", stderr(&out));
        assert!(stderr(&out).contains(key), "{key}: {}", stderr(&out));
    }
    let t = scenario("[forecast]\nkind = \"uniform\"\nvelocity_ned_mps = [0.0, 0.0]\n");
    let g = dir.join("badf.toml");
    std::fs::write(&g, t).unwrap();
    let out = run(&["simulate", g.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("forecast.velocity_ned_mps"),
        "{}",
        stderr(&out)
    );
}

/// A ground-speed schedule: the reference moves at that speed over ground whatever the current.
#[test]
fn constant_ground_speed_in_the_closed_loop() {
    let dir = temp_dir("sim-ground");
    let text = scenario("").replace("speed_mps = 0.4", "ground_speed_mps = 0.45");
    let f = dir.join("g.toml");
    std::fs::write(&f, text).unwrap();
    let out = run(&["simulate", f.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let j: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(j["stop_reason"], "end_of_path");
    // About distance / 0.45 plus the start-up ramp of the timing law (10 s at 0.2 rad/s).
    let (d, t) = (
        j["distance_m"].as_f64().unwrap(),
        j["duration_s"].as_f64().unwrap(),
    );
    assert!(t > d / 0.45 && t < d / 0.45 + 15.0, "{d} m in {t} s");
}

const HOLD: &str = r#"
name = "BlueROV2 Heavy holds station through adverse spells"
[vehicle]
preset = "bluerov2-heavy"
[power]
hotel_w = 20.0
[battery]
initial_energy_j = 1.5e5
final_energy_j = 0.0
[path]
straight_m = 50000.0
[current]
kind = "alternating"
period_s = 1800.0
velocities_ned_mps = [[0.15, 0.0, 0.0], [-0.15, 0.0, 0.0]]
[planner]
MODE
"#;

fn simulate_summary(dir: &std::path::Path, name: &str, mode: &str) -> Value {
    let f = dir.join(name);
    std::fs::write(&f, HOLD.replace("MODE", mode)).unwrap();
    let out = run(&["simulate", f.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    serde_json::from_str(&stdout(&out)).unwrap()
}

/// A plan that waits out an adverse spell (water speed equal to the current, no ground speed)
/// is flown: the reference stops and the vehicle keeps station until the schedule moves on,
/// and it goes farther than the paper's rule, as the planner predicts.
#[test]
fn the_closed_loop_flies_a_plan_that_holds_station() {
    let dir = temp_dir("sim-hold");
    let optimal = simulate_summary(&dir, "optimal.toml", r#"mode = "optimal""#);
    let paper = simulate_summary(&dir, "paper.toml", r#"mode = "paper""#);
    let planned = optimal["planned"]["range_m"].as_f64().unwrap();
    assert!(planned > paper["planned"]["range_m"].as_f64().unwrap());
    let (d_opt, d_paper) = (
        optimal["distance_m"].as_f64().unwrap(),
        paper["distance_m"].as_f64().unwrap(),
    );
    assert_eq!(optimal["stop_reason"], "battery", "{optimal}");
    assert!(d_opt >= d_paper, "optimal {d_opt} m, paper {d_paper} m");
    assert!(
        (d_opt - planned).abs() <= 0.05 * planned,
        "{d_opt} vs {planned}"
    );
}

/// A ground speed the vehicle cannot reach ends the simulation as the plan says: no headway
/// at the start, not a flight that dies with `tracking_lost`.
#[test]
fn an_unreachable_ground_speed_ends_as_the_plan_says() {
    let dir = temp_dir("sim-unreachable");
    let s = simulate_summary(
        &dir,
        "fast.toml",
        "mode = \"constant\"\nground_speed_mps = 1.2",
    );
    assert_eq!(s["stop_reason"], "no_headway", "{s}");
    assert_eq!(s["planned"]["stop_reason"], "no_headway");
    assert_eq!(s["distance_m"].as_f64().unwrap(), 0.0);
}

/// A vehicle scenario's calibration is kept on disk: the second plan reads it back and prints
/// the same bytes; a bad key elsewhere in the file is reported before any calibration runs.
#[test]
fn calibrations_are_cached_and_come_after_validation() {
    let dir = temp_dir("cal-cache");
    let cache = dir.join("cache");
    let plan = |file: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_auv-energy"))
            .args(["plan", file.to_str().unwrap(), "--json"])
            .env("AUV_ENERGY_CACHE_DIR", &cache)
            .output()
            .unwrap()
    };
    let example = repo("examples/bluerov2-closed-loop.toml");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(&example)
            .unwrap()
            .replace("dt_s = 0.01", "dt_s = -0.01"),
    )
    .unwrap();
    let out = plan(&bad);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("simulation.dt_s"));
    assert!(!cache.exists(), "calibrated before validating");
    let first = plan(&example);
    assert!(first.status.success(), "{}", stderr(&first));
    let stored: Vec<_> = std::fs::read_dir(&cache).unwrap().collect();
    assert_eq!(stored.len(), 1);
    let second = plan(&example);
    assert_eq!(first.stdout, second.stdout);
}

/// `calibrate` runs its closed loops on every core and writes the same bytes on one.
#[test]
fn calibration_is_the_same_on_one_core_and_on_all() {
    let dir = temp_dir("cal-threads");
    let run_with = |threads: &str, name: &str| {
        let f = dir.join(name);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_auv-energy"))
            .args([
                "calibrate",
                "--vehicle",
                "bluerov2-heavy",
                "--out",
                f.to_str().unwrap(),
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        (stdout(&out), std::fs::read(f).unwrap())
    };
    assert_eq!(run_with("1", "one.csv"), run_with("4", "four.csv"));
}
