//! The analytic currents `linear` and `double_gyre` through the binary: a linear current with
//! no gradient plans as the uniform one (to 1e-6); a shear changes the plan; the double gyre is usable
//! by `plan`, `choose`, `sweep` and `simulate`; every bad key exits 2 naming it.

mod common;
use common::*;
use serde_json::Value;

fn scenario(current: &str, path: &str) -> String {
    format!(
        "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\n{path}\n[current]\n{current}\n[planner]\nmode = \"optimal\"\n"
    )
}

fn plan(dir: &std::path::Path, text: &str) -> Value {
    let s = dir.join("s.toml");
    std::fs::write(&s, text).unwrap();
    let r = run(&["plan", "--json", s.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    serde_json::from_slice(&r.stdout).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn a_linear_current_without_gradient_is_the_uniform_one_and_a_shear_is_not() {
    let dir = temp_dir("analytic-linear");
    let path = "waypoints_ned_m = [[0.0, 0.0, 5.0], [20000.0, 5000.0, 5.0]]";
    let uniform = plan(
        &dir,
        &scenario(
            "kind = \"uniform\"\nvelocity_ned_mps = [0.2, -0.1, 0.0]",
            path,
        ),
    );
    let flat = plan(
        &dir,
        &scenario(
            "kind = \"linear\"\nvelocity_ned_mps = [0.2, -0.1, 0.0]\ngradient_per_s = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]",
            path,
        ),
    );
    for k in ["range_m", "energy_used_j", "endurance_s"] {
        let (a, b) = (f(&uniform[k]), f(&flat[k]));
        // (exact propagation for the uniform kind, time-marched for a field)
        assert!((a - b).abs() <= 1e-6 * a.abs(), "{k}: {a} vs {b}");
    }
    // A shear: the current turns against the vehicle further north.
    let shear = plan(
        &dir,
        &scenario(
            "kind = \"linear\"\nvelocity_ned_mps = [0.2, -0.1, 0.0]\ngradient_per_s = [[-2e-5, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]",
            path,
        ),
    );
    assert_eq!(shear["reached_end"], true);
    assert!(f(&shear["energy_used_j"]) > f(&uniform["energy_used_j"]) * 1.01);
}

#[test]
fn the_double_gyre_serves_every_command() {
    let dir = temp_dir("analytic-gyre");
    let gyre = "kind = \"double_gyre\"\namplitude_mps = 0.1\nepsilon = 0.25\nomega_rad_s = 1.745e-4\nlength_m = 20000.0";
    let path = "waypoints_ned_m = [[2000.0, 2000.0, 5.0], [18000.0, 30000.0, 5.0]]";
    let j = plan(&dir, &scenario(gyre, path));
    assert_eq!(j["reached_end"], true);
    assert!(j["segments"].as_array().unwrap().len() > 3);
    let s = dir.join("s.toml");
    let r = run(&["choose", "--json", s.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let out = dir.join("sweep");
    let r = run(&[
        "sweep",
        s.to_str().unwrap(),
        "--launch-window",
        "0,36000,18000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    // The closed loop in it: a BlueROV2 on a short leg.
    let sim = "[vehicle]\npreset = \"bluerov2-heavy\"\n[power]\nhotel_w = 20.0\n[battery]\ninitial_energy_j = 9.0e5\n[path]\nwaypoints_ned_m = [[1000.0, 1000.0, 3.0], [1000.0, 1300.0, 3.0]]\n[current]\nkind = \"double_gyre\"\namplitude_mps = 0.05\nlength_m = 2000.0\n[planner]\nmode = \"constant\"\nspeed_mps = 0.5\n";
    std::fs::write(&s, sim).unwrap();
    let r = run(&["simulate", s.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let j: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["stop_reason"], "end_of_path");
}

#[test]
fn bad_analytic_currents_exit_2_naming_the_key() {
    let dir = temp_dir("analytic-bad");
    let path = "straight_m = 1000.0";
    let s = dir.join("s.toml");
    for (current, key) in [
        ("kind = \"linear\"\nvelocity_ned_mps = [0.1, 0.0, 0.0]\ngradient_per_s = [[0.0, 0.0], [0.0, 0.0]]", "current.gradient_per_s"),
        ("kind = \"linear\"\nvelocity_ned_mps = [0.1, 0.0, 0.0]\ngradient_per_s = [[0.0, 0.5, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]", "current.gradient_per_s[0][1]"),
        ("kind = \"linear\"\nvelocity_ned_mps = [0.1, 0.0]\ngradient_per_s = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]", "current.velocity_ned_mps"),
        ("kind = \"linear\"\nvelocity_ned_mps = [0.1, 0.0, 0.0]", "current.gradient_per_s"),
        ("kind = \"double_gyre\"\namplitude_mps = 5.0\nlength_m = 1000.0", "current.amplitude_mps"),
        ("kind = \"double_gyre\"\namplitude_mps = 0.1\nepsilon = 1.5\nlength_m = 1000.0", "current.epsilon"),
        ("kind = \"double_gyre\"\namplitude_mps = 0.1\nomega_rad_s = -1.0\nlength_m = 1000.0", "current.omega_rad_s"),
        ("kind = \"double_gyre\"\namplitude_mps = 0.1\nomega_rad_s = 1.0\nlength_m = 1000.0", "current.omega_rad_s"),
        ("kind = \"double_gyre\"\namplitude_mps = 0.1\nlength_m = -1.0", "current.length_m"),
    ] {
        std::fs::write(&s, scenario(current, path)).unwrap();
        let r = run(&["plan", s.to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{current}");
        assert!(stderr(&r).contains(&format!("key `{key}`")), "{current}: {}", stderr(&r));
    }
}
