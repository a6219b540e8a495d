//! `auv-energy case-study` through the binary.

mod common;
use common::*;
use serde_json::Value;

#[test]
fn nine_cases_with_both_planners() {
    let dir = temp_dir("case-study");
    let out = run(&["case-study", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let table = stdout(&out);
    assert_eq!(
        table
            .lines()
            .filter(|l| l
                .trim_start()
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_digit()))
            .count(),
        9
    );
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("case_study.json")).unwrap())
            .unwrap();
    let cases = j["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 9);
    for (i, c) in cases.iter().enumerate() {
        assert_eq!(c["case"].as_u64().unwrap() as usize, i + 1);
        for k in [
            "label",
            "range_m",
            "endurance_s",
            "optimal_range_m",
            "optimal_endurance_s",
        ] {
            assert!(c.get(k).is_some(), "case {}: {k}", i + 1);
        }
        let (r, o) = (
            c["range_m"].as_f64().unwrap(),
            c["optimal_range_m"].as_f64().unwrap(),
        );
        assert!(o >= r, "case {}: optimal {o} < {r}", i + 1);
    }
    // The anchor without current: 0.7469 m/s, 16 h, 43.02 km.
    assert!((cases[0]["range_m"].as_f64().unwrap() - 43_020.0).abs() < 5.0);
    assert!((cases[0]["endurance_s"].as_f64().unwrap() - 57_600.0).abs() < 0.1);
    // Kept no-current speed: 30 W throughout, so 16 h without transients.
    assert!((cases[3]["endurance_s"].as_f64().unwrap() - 57_600.0).abs() < 0.1);
    // A favourable current takes the vehicle farther, a counter-current less far (paper's rule).
    let r = |i: usize| cases[i]["range_m"].as_f64().unwrap();
    assert!(r(1) > r(0) && r(5) < r(0));
    // Errata 4: the favourable-current optimum is slower than the no-current one, the
    // counter-current optimum faster.
    let u = |i: usize| cases[i]["speeds_mps"][0].as_f64().unwrap();
    assert!(u(1) < u(0) && u(5) > u(0));
    let csv = std::fs::read_to_string(dir.join("case_study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 10);
}

#[test]
fn the_period_is_a_parameter() {
    let a = run(&["case-study"]);
    let b = run(&["case-study", "--period-h", "3"]);
    assert!(a.status.success() && b.status.success());
    let line = |s: &str, case: &str| {
        s.lines()
            .find(|l| l.trim_start().starts_with(case))
            .unwrap()
            .to_string()
    };
    // Uniform cases do not depend on it; reversing ones do.
    assert_eq!(line(&stdout(&a), "1 "), line(&stdout(&b), "1 "));
    assert_ne!(line(&stdout(&a), "3 "), line(&stdout(&b), "3 "));
    let bad = run(&["case-study", "--period-h", "-1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--period-h"));
}
