//! `auv-energy route` through the binary: the JSON contract, the written scenario planned by
//! `plan` to the same numbers, geographic routes around land and avoided areas in a gridded
//! forecast, figures and the report, the same bytes on every run, and every bad input exit 2
//! naming its key.

mod common;
use common::*;
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let r = run(args);
    assert!(r.status.success(), "{}", stderr(&r));
    serde_json::from_slice(&r.stdout).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

const BASE: &str = "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 2.0e7\n";

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn the_shear_example_beats_the_straight_line_and_its_scenario_plans_the_same() {
    let dir = temp_dir("route-shear");
    let ex = repo("examples/route/shear-min-time.toml");
    let out = dir.join("routed.toml");
    let j = json(&[
        "route",
        ex.to_str().unwrap(),
        "--json",
        "--write-scenario",
        out.to_str().unwrap(),
    ]);
    assert_eq!(j["objective"], "min_time");
    assert_eq!(f(&j["water_speed_mps"]), 1.0);
    assert_eq!(j["reached_end"], true);
    assert_eq!(j["straight_line_chosen"], false);
    let wp = j["waypoints_ned_m"].as_array().unwrap();
    assert!(wp.len() > 2);
    assert_eq!(wp[0], serde_json::json!([0.0, 0.0, 5.0]));
    assert_eq!(wp[wp.len() - 1], serde_json::json!([0.0, 10000.0, 5.0]));
    assert!(j.get("waypoints_geo").is_none());
    // It rides the current to the north.
    assert!(wp.iter().any(|p| f(&p[0]) > 500.0));
    let straight = &j["straight_line"];
    assert!(f(&j["endurance_s"]) < f(&straight["endurance_s"]));
    assert!(f(&j["gain"]["time_fraction"]) > 0.02);
    assert!(!j["segments"].as_array().unwrap().is_empty());
    let m = &j["method"];
    assert!(f(&m["relative_error"]) < 1e-3);
    assert_eq!(m["converged"], true);
    assert_eq!(m["cost_unit"], "s");
    assert!(m["refinement"].as_array().unwrap().len() >= 2);
    // The written scenario: the route as its path, the planner at the route's speed.
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("\n[path]") && !text.contains("\n[route]"),
        "{text}"
    );
    let p = json(&["plan", "--json", out.to_str().unwrap()]);
    assert_eq!(p["mode"], "constant");
    for k in ["endurance_s", "energy_used_j", "range_m", "path_length_m"] {
        let (a, b) = (f(&p[k]), f(&j[k]));
        assert!((a - b).abs() <= 1e-9 * a.abs(), "{k}: plan {a}, route {b}");
    }
}

#[test]
fn a_geographic_route_in_a_gridded_forecast_avoids_land_and_the_closed_area() {
    let dir = temp_dir("route-grid");
    let ex = repo("examples/route/monterey-grid.toml");
    let out = dir.join("sub/monterey.toml");
    let plots = dir.join("plots");
    let report = dir.join("report.html");
    let j = json(&[
        "route",
        ex.to_str().unwrap(),
        "--json",
        "--write-scenario",
        out.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(j.get("waypoints_ned_m").is_none());
    let wp = j["waypoints_geo"].as_array().unwrap();
    assert_eq!(wp[0], serde_json::json!([35.93, -122.17, 5.0]));
    let last = &wp[wp.len() - 1];
    assert!((f(&last[0]) - 36.15).abs() < 1e-9 && (f(&last[1]) + 121.9).abs() < 1e-9);
    // The straight line crosses the avoided box: not a candidate.
    assert!(j["straight_line"].is_null());
    assert!(j["straight_line_error"]
        .as_str()
        .unwrap()
        .contains("avoided"));
    // No leg enters the box [36.04, 36.08] x [-122.03, -121.99] (checked on fine samples of
    // each leg, straight in latitude and longitude at these distances).
    for w in wp.windows(2) {
        for k in 0..=50 {
            let s = k as f64 / 50.0;
            let lat = f(&w[0][0]) + s * (f(&w[1][0]) - f(&w[0][0]));
            let lon = f(&w[0][1]) + s * (f(&w[1][1]) - f(&w[0][1]));
            assert!(
                !(lat > 36.0405 && lat < 36.0795 && lon > -122.0295 && lon < -121.9905),
                "leg through the closed area at {lat}, {lon}"
            );
        }
    }
    // Time-varying forecast: three maps; the plan's figures; the report.
    for name in [
        "route_map",
        "route_map_mid",
        "route_map_end",
        "energy_distance",
    ] {
        assert!(plots.join(format!("{name}.png")).is_file(), "{name}");
        assert!(plots.join(format!("{name}.svg")).is_file(), "{name}");
    }
    let html = std::fs::read_to_string(&report).unwrap();
    assert!(html.contains("<svg") && html.contains("Route over the current"));
    // The scenario written elsewhere finds its forecast, and plans the same.
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("waypoints_geo") && text.contains("origin_geo"));
    let p = json(&["plan", "--json", out.to_str().unwrap()]);
    for k in ["endurance_s", "energy_used_j", "path_length_m"] {
        let (a, b) = (f(&p[k]), f(&j[k]));
        assert!((a - b).abs() <= 1e-9 * a.abs(), "{k}: plan {a}, route {b}");
    }
}

#[test]
fn the_same_bytes_on_every_run_and_with_any_number_of_threads() {
    let ex = repo("examples/route/double-gyre-min-energy.toml");
    let go = |threads: &str| {
        let r = std::process::Command::new(env!("CARGO_BIN_EXE_auv-energy"))
            .args(["route", ex.to_str().unwrap(), "--json"])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", stderr(&r));
        r.stdout
    };
    let one = go("1");
    assert_eq!(one, go("2"));
    let j: Value = serde_json::from_slice(&one).unwrap();
    assert_eq!(j["objective"], "min_energy");
    assert!(f(&j["gain"]["energy_fraction"]) > 0.1);
    assert_eq!(j["method"]["cost_unit"], "J");
}

#[test]
fn in_a_uniform_current_the_route_is_the_straight_line() {
    let dir = temp_dir("route-uniform");
    let s = write(
        &dir,
        "u.toml",
        &format!("{BASE}[route]\nfrom_ned_m = [0.0, 0.0]\nto_ned_m = [8000.0, 6000.0]\n[current]\nkind = \"uniform\"\nvelocity_ned_mps = [0.3, -0.2, 0.0]\n"),
    );
    let j = json(&["route", &s, "--json"]);
    assert_eq!(j["straight_line_chosen"], true);
    assert_eq!(j["waypoints_ned_m"].as_array().unwrap().len(), 2);
    let (a, b) = (
        f(&j["energy_used_j"]),
        f(&j["straight_line"]["energy_used_j"]),
    );
    assert!((a - b).abs() <= 1e-3 * b);
    // The same mission as a fixed path, planned by `plan`.
    let p = write(
        &dir,
        "p.toml",
        &format!("{BASE}[path]\nwaypoints_ned_m = [[0.0, 0.0, 0.0], [8000.0, 6000.0, 0.0]]\n[current]\nkind = \"uniform\"\nvelocity_ned_mps = [0.3, -0.2, 0.0]\n[planner]\nmode = \"optimal\"\nobjective = \"min_energy\"\n"),
    );
    let pj = json(&["plan", &p, "--json"]);
    let c = f(&pj["energy_used_j"]);
    assert!((a - c).abs() <= 1e-3 * c, "route {a}, plan {c}");
    // The table.
    let r = run(&["route", &s]);
    assert!(r.status.success());
    assert!(stdout(&r).contains("the straight line (no better route found)"));
}

/// Runs `route` on `text` written to `dir/name`: exit 2, stderr naming `needle`.
fn refused(dir: &std::path::Path, name: &str, text: &str, needle: &str) {
    let s = write(dir, name, text);
    let r = run(&["route", &s]);
    assert_eq!(r.status.code(), Some(2), "{text}: {}", stderr(&r));
    assert!(stderr(&r).contains(needle), "{text}: {}", stderr(&r));
}

#[test]
fn commands_and_keys_are_checked() {
    let dir = temp_dir("route-bad");
    let ok = "[route]\nfrom_ned_m = [0.0, 0.0]\nto_ned_m = [0.0, 10000.0]\n";
    let s = write(&dir, "r.toml", &format!("{BASE}{ok}"));
    // `plan` refuses a route scenario, telling what to do.
    let r = run(&["plan", &s]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("auv-energy route"), "{}", stderr(&r));
    // `route` refuses a scenario with only a path.
    refused(
        &dir,
        "p.toml",
        &format!("{BASE}[path]\nstraight_m = 1000.0\n"),
        "[route]",
    );
    for (bad, key) in [
        ("[route]\nfrom_ned_m = [0.0, 0.0]\nto_ned_m = [0.0, 0.5]\n", "route.to_ned_m"),
        ("[route]\nfrom_geo = [95.0, 0.0]\nto_geo = [36.0, -122.0]\n", "route.from_geo"),
        ("[route]\nfrom_ned_m = [0.0, 0.0]\n", "route.to_ned_m"),
        ("[route]\nfrom_ned_m = [0.0, 0.0]\nto_ned_m = [0.0, 1e4]\nfrom_geo = [36.0, -122.0]\n", "route"),
        (&format!("{ok}water_speed_mps = 1.0\n"), "route.water_speed_mps"),
        (&format!("{ok}objective = \"min_time\"\ndeadline_s = 100.0\n"), "route.deadline_s"),
        (&format!("{ok}objective = \"fastest\"\n"), "route.objective"),
        (&format!("{ok}search_cells = 4\n"), "route.search_cells"),
        (&format!("{ok}margin = -1.0\n"), "route.margin"),
        (&format!("{ok}depth_m = -3.0\n"), "route.depth_m"),
        (&format!("{ok}region_ned_m = [[100.0, -5000.0], [-100.0, 15000.0]]\n"), "route.region_ned_m"),
        (&format!("{ok}avoid_ned_m = [[[0.0, 1.0], [1.0, 1.0]]]\n"), "route.avoid_ned_m[0]"),
        (&format!("{ok}avoid_ned_m = [[[-10.0, -10.0], [-10.0, 10.0], [10.0, 10.0], [10.0, -10.0]]]\n"), "route.avoid"),
        (&format!("{ok}region_geo = [[35.0, -123.0], [37.0, -121.0]]\n"), "route.region_geo[0]"),
        (&format!("{ok}unknown = 1\n"), "route.unknown"),
        // (512 + 2 x 2048 + 1) x 4097 nodes, above the million the search takes.
        (&format!("{ok}search_cells = 512\nmargin = 4.0\n"), "route.search_cells"),
    ] {
        refused(&dir, "bad.toml", &format!("{BASE}{bad}"), key);
    }
    // A min_time speed beyond the vehicle's; [path] and [route] together; a current along a
    // path, which cannot be routed through.
    refused(
        &dir,
        "fast.toml",
        &format!("{BASE}{ok}objective = \"min_time\"\nwater_speed_mps = 3.0\n"),
        "fastest",
    );
    refused(
        &dir,
        "both.toml",
        &format!("{BASE}{ok}[path]\nstraight_m = 1000.0\n"),
        "not both",
    );
    refused(
        &dir,
        "stretch.toml",
        &format!("{BASE}{ok}[current]\nkind = \"stretches\"\nstretches = [{{ from_m = 0.0, to_m = 100.0, velocity_ned_mps = [0.1, 0.0, 0.0] }}]\n"),
        "stretches",
    );
}
