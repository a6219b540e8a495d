//! `auv-energy govern --replay` on the pymavlink-written log of a scripted ArduSub vehicle
//! (`tests/fixtures/make_tlog.py`: current 0.10 m/s north, -0.05 m/s east; P = 20 + 24 u^3 W):
//! the governor reads the mission from the log, estimates the current within 0.05 m/s, advises
//! the speed the planner computes for that current (within 2 %), and asks for the return when
//! the reserve is not enough to come back.

mod common;
use common::*;
use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

const POWER: &str = "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n";

fn scenario(dir: &std::path::Path, name: &str, battery: &str) -> String {
    let p = dir.join(name);
    std::fs::write(
        &p,
        format!("{POWER}[battery]\n{battery}\n[path]\nstraight_m = 100.0\n[planner]\nmode = \"optimal\"\nobjective = \"min_energy\"\n"),
    )
    .unwrap();
    p.display().to_string()
}

/// `govern --scenario S --replay (the fixture) EXTRA...`, which must succeed.
fn govern(s: &str, extra: &[&str]) -> std::process::Output {
    let r = replay(s, extra);
    assert!(r.status.success(), "{}", stderr(&r));
    r
}

/// `govern --scenario S --replay` of the fixture with `extra` arguments, whatever its exit.
fn replay(s: &str, extra: &[&str]) -> std::process::Output {
    let tlog = repo("tests/fixtures/scripted_sub.tlog");
    let mut args = vec![
        "govern",
        "--scenario",
        s,
        "--replay",
        tlog.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn the_governor_estimates_advises_and_asks_for_the_return() {
    let dir = temp_dir("govern-replay");
    let s = scenario(
        &dir,
        "g.toml",
        "initial_energy_j = 60000.0\nfinal_energy_j = 20000.0",
    );
    let lines = dir.join("reports.jsonl");
    let r = govern(&s, &["--json", "--log", lines.to_str().unwrap()]);
    let j: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["mission_from"], "log");
    assert_eq!(j["waypoints"], 3);
    // Every report as a JSON line.
    let text = std::fs::read_to_string(&lines).unwrap();
    assert_eq!(text.lines().count() as u64, j["reports"].as_u64().unwrap());
    // The current within 0.05 m/s once the vehicle has flown a while.
    let c = &j["last"]["current_ned_mps"];
    assert!(
        (f(&c[0]) - 0.10).abs() < 0.05 && (f(&c[1]) + 0.05).abs() < 0.05,
        "{c}"
    );
    // The advice against the planner in the true current, from where the vehicle was.
    let replans = j["replan_reports"].as_array().unwrap();
    let on_leg: Vec<&Value> = replans
        .iter()
        .filter(|r| f(&r["t_s"]) > 100.0 && r["planned_speed_mps"].is_number())
        .collect();
    assert!(!on_leg.is_empty(), "{j}");
    for rep in on_leg {
        let p = &rep["position_ned_m"];
        let target = rep["target"].as_u64().unwrap() as usize;
        let ends = [[0.0, 0.0], [450.0, 0.0], [450.0, 300.0]];
        let mut pts = vec![format!("[{}, {}, 0.0]", f(&p[0]), f(&p[1]))];
        // (a waypoint the vehicle is already at, within 0.5 m, is behind it)
        for e in ends[target..]
            .iter()
            .filter(|e| (e[0] - f(&p[0])).hypot(e[1] - f(&p[1])) > 0.5)
        {
            pts.push(format!("[{:.1}, {:.1}, 0.0]", e[0], e[1]));
        }
        let check = dir.join("check.toml");
        std::fs::write(
            &check,
            format!(
                "{POWER}[battery]\ninitial_energy_j = {}\nfinal_energy_j = 20000.0\n[path]\nwaypoints_ned_m = [{}]\n[current]\nkind = \"uniform\"\nvelocity_ned_mps = [0.1, -0.05, 0.0]\n[planner]\nmode = \"optimal\"\nobjective = \"min_energy\"\n",
                f(&rep["energy_left_j"]).max(20001.0),
                pts.join(", ")
            ),
        )
        .unwrap();
        let pr = run(&["plan", check.to_str().unwrap(), "--json"]);
        assert!(pr.status.success(), "{}", stderr(&pr));
        let pj: Value = serde_json::from_slice(&pr.stdout).unwrap();
        let want = f(&pj["segments"][0]["water_speed_mps"]);
        let got = f(&rep["planned_speed_mps"]);
        assert!(
            (got - want).abs() <= 0.02 * want,
            "t = {}: advised {got}, planner {want}",
            rep["t_s"]
        );
    }
    // 60 kJ with a 20 kJ reserve: the return is asked for before the end of the mission.
    let t = f(&j["first_return_needed_s"]);
    assert!(t > 100.0 && t < 1000.0, "{t}");
    assert!(f(&replans[0]["reserve_margin_j"]) > 0.0);
    // With a battery ten times larger it never is.
    let big = scenario(
        &dir,
        "big.toml",
        "initial_energy_j = 600000.0\nfinal_energy_j = 20000.0",
    );
    let r = govern(&big, &["--json"]);
    let j: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(
        j["first_return_needed_s"].is_null(),
        "{}",
        j["first_return_needed_s"]
    );
    // The table.
    let r = govern(&s, &[]);
    assert!(
        stdout(&r).contains("the reserve asks for the return from t ="),
        "{}",
        stdout(&r)
    );
}

/// With a scenario whose power curve is wrong (30 + 36 u^3 W, the vehicle draws 20 + 24 u^3),
/// `--power-curve live` learns the vehicle's from the log (its 30 s at rest and its two legs
/// on two headings at two speeds): the hotel load within 1 W, the propulsion factor within
/// 3 % of 24/36, and the current within 0.02 m/s; without the flag the reports carry no learnt
/// curve.
#[test]
fn the_power_curve_is_learnt_from_the_log() {
    let dir = temp_dir("govern-replay-learn");
    let p = dir.join("wrong.toml");
    std::fs::write(
        &p,
        "[power]\nhotel_w = 30.0\npropulsion_coefficient = 36.0\nmax_speed_mps = 2.0\n\
         [battery]\ninitial_energy_j = 200000.0\nfinal_energy_j = 20000.0\n\
         [path]\nstraight_m = 100.0\n[planner]\nmode = \"optimal\"\nobjective = \"min_energy\"\n",
    )
    .unwrap();
    let s = p.display().to_string();
    let r = govern(&s, &["--json", "--power-curve", "live"]);
    let j: Value = serde_json::from_slice(&r.stdout).unwrap();
    let last = &j["last"];
    assert!((f(&last["power_hotel_w"]) - 20.0).abs() < 1.0, "{last}");
    assert!(
        (f(&last["power_scale"]) - 24.0 / 36.0).abs() < 0.03 * 24.0 / 36.0,
        "{last}"
    );
    let c = &last["current_ned_mps"];
    assert!(
        (f(&c[0]) - 0.10).abs() < 0.02 && (f(&c[1]) + 0.05).abs() < 0.02,
        "{last}"
    );
    let table = govern(&s, &["--power-curve", "live"]);
    assert!(stdout(&table).contains("power curve learnt: hotel"));
    // The scenario's curve as it is: nothing learnt in the reports.
    let r = govern(&s, &["--json"]);
    let j: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(j["last"].get("power_hotel_w").is_none());
    assert!(!stdout(&govern(&s, &[])).contains("power curve learnt"));
}

/// A `--power-curve` that is neither `scenario` nor `live` is bad input (exit 2), naming the
/// flag and the values it takes.
#[test]
fn an_unknown_power_curve_is_bad_input() {
    let s = repo("examples/mavlink/bluerov2-reversing.toml");
    let r = replay(s.to_str().unwrap(), &["--power-curve", "fitted"]);
    assert_eq!(r.status.code(), Some(2));
    let e = stderr(&r);
    assert!(
        e.contains("--power-curve") && e.contains("scenario, live"),
        "{e}"
    );
}
