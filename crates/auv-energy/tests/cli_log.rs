//! `auv-energy log` on a telemetry log written by pymavlink (`tests/fixtures/make_tlog.py`: a
//! scripted ArduSub vehicle with a known power curve, current and mission): the energy per
//! leg, the hotel load, the current and the power table against the script's truth; the
//! power table used by `plan`; a damaged log still read; what is not a log exits 2.

mod common;
use common::*;
use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn fixture() -> std::path::PathBuf {
    repo("tests/fixtures/scripted_sub.tlog")
}

/// The script's truth: P = 20 + 24 u^3 W, current (0.10, -0.05) m/s, leg 1 450 m north at
/// 1.0 m/s through the water, leg 2 300 m east at 0.6 m/s.
fn power(u: f64) -> f64 {
    20.0 + 24.0 * u.powi(3)
}

#[test]
fn a_scripted_vehicle_s_log_gives_back_its_power_curve_current_and_legs() {
    let dir = temp_dir("log-scripted");
    let table = dir.join("power.csv");
    let r = run(&[
        "log",
        fixture().to_str().unwrap(),
        "--json",
        "--power-table",
        table.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let j: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(j["bad_crc"], 0);
    assert_eq!(j["vehicle"]["submarine"], true);
    assert_eq!(
        j["vehicle"]["origin_geo"],
        serde_json::json!([36.0, -122.0])
    );
    // The hotel load at rest, the current from two headings.
    assert!((f(&j["hotel_w"]) - 20.0).abs() < 0.1, "{}", j["hotel_w"]);
    let c = &j["current_ned_mps"];
    assert!(
        (f(&c[0]) - 0.10).abs() < 0.01 && (f(&c[1]) + 0.05).abs() < 0.01,
        "{c}"
    );
    // The legs: distance, energy per metre as the script drew it.
    let legs = j["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 2);
    for (leg, (seq, length, u, g)) in legs
        .iter()
        .zip([(1, 450.0, 1.0, 0.05_f64), (2, 300.0, 0.6, 0.10_f64)])
    {
        assert_eq!(leg["seq"], seq);
        assert!((f(&leg["distance_m"]) - length).abs() < 2.0, "{leg}");
        // Ground speed along the leg: crabbing against the cross current.
        let along = if seq == 1 { 0.10 } else { -0.05 };
        let ground = along + (u * u - g * g).sqrt();
        let jpm = power(u) / ground;
        assert!(
            (f(&leg["j_per_m"]) - jpm).abs() < 0.01 * jpm,
            "{leg}: {jpm}"
        );
        assert!(f(&leg["mah_per_m"]) > 0.0);
    }
    // The power table: the rest and the two water speeds.
    let rows = j["power_table"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for (row, u) in rows.iter().zip([0.0, 0.6, 1.0]) {
        assert!((f(&row["speed_mps"]) - u).abs() < 0.01, "{row}");
        assert!(
            (f(&row["power_w"]) - power(u)).abs() < 0.01 * power(u),
            "{row}"
        );
    }
    // The energy of the whole log against the autopilot's count (100 J resolution).
    assert!((f(&j["energy_j"]) - f(&j["autopilot_energy_j"])).abs() < 200.0);
    // The table is a power table `plan` can use.
    let s = dir.join("s.toml");
    std::fs::write(
        &s,
        format!(
            "[power]\ntable = \"{}\"\n[battery]\ninitial_energy_j = 1e6\n[path]\nstraight_m = 10000.0\n",
            table.display()
        ),
    )
    .unwrap();
    let p = run(&["plan", s.to_str().unwrap(), "--json"]);
    assert!(p.status.success(), "{}", stderr(&p));
    // The readable table names the current and the legs.
    let t = run(&["log", fixture().to_str().unwrap()]);
    assert!(t.status.success());
    assert!(stdout(&t).contains("0.100 m/s north"), "{}", stdout(&t));
}

#[test]
fn a_damaged_log_is_read_past_the_damage_and_what_is_not_a_log_exits_2() {
    let dir = temp_dir("log-damaged");
    let mut bytes = std::fs::read(fixture()).unwrap();
    // Garble 2 kB in the middle and cut the last packet short.
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid..mid + 2000] {
        *b = b.wrapping_mul(31).wrapping_add(7);
    }
    bytes.truncate(bytes.len() - 20);
    let damaged = dir.join("damaged.tlog");
    std::fs::write(&damaged, &bytes).unwrap();
    let r = run(&["log", damaged.to_str().unwrap(), "--json"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let j: Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(f(&j["skipped_bytes"]) > 0.0);
    let c = &j["current_ned_mps"];
    assert!((f(&c[0]) - 0.10).abs() < 0.01, "{c}");
    // Not a log.
    let junk = dir.join("junk.tlog");
    std::fs::write(&junk, b"this is not a telemetry log at all, just some text").unwrap();
    let r = run(&["log", junk.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("no MAVLink packet"), "{}", stderr(&r));
    let r = run(&["log", dir.join("missing.tlog").to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
}
