//! `plan` on an ensemble: the robust schedule, through the binary. Over members that are the
//! same tide shifted in phase (a battery tight enough that some members' own plans fail), the
//! chosen candidate is the best of the set by the statistic asked for, each candidate is
//! flown under every member, the members' own optima bound it (the value of perfect
//! information), and `--robust off` or `robust = "off"` leave the plan as without an ensemble.

mod common;
use common::*;
use serde_json::Value;

fn scenario(n: usize, e0_j: f64, robust: &str) -> String {
    let members: Vec<String> = (0..n)
        .map(|k| {
            format!(
                "{{ kind = \"tidal\", constituents = [{{ period_s = 44714.0, amplitude_ned_mps = [0.35, 0.0, 0.0], phase_deg = {} }}] }}",
                k as f64 * 360.0 / n as f64
            )
        })
        .collect();
    format!(
        "name = \"robust\"\n[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = {e0_j}\n[path]\nstraight_m = 30000.0\n[current]\nkind = \"uniform\"\nvelocity_ned_mps = [0.0, 0.0, 0.0]\n[planner]\nmode = \"optimal\"\n[ensemble]\n{robust}\nmembers = [\n{}\n]\n",
        members.join(",\n")
    )
}

fn plan_json(dir: &std::path::Path, text: &str, flags: &[&str]) -> Value {
    let s = dir.join("s.toml");
    std::fs::write(&s, text).unwrap();
    let mut args = vec!["plan", "--json", s.to_str().unwrap()];
    args.extend_from_slice(flags);
    let r = run(&args);
    assert!(r.status.success(), "{}", stderr(&r));
    serde_json::from_slice(&r.stdout).unwrap()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn the_chosen_schedule_is_the_best_candidate_under_every_member() {
    let dir = temp_dir("robust");
    let n = 8;
    // 1.25 MJ: about what the still-water optimum needs for 30 km (1.2 MJ) with a margin;
    // the members' tides help some and hinder others.
    for (flag, statistic) in [
        ("reach_probability", "reach_probability"),
        ("range_quantile:0.25", "range_quantile"),
    ] {
        let j = plan_json(&dir, &scenario(n, 1.25e6, ""), &["--robust", flag]);
        let r = &j["robust"];
        assert_eq!(r["statistic"], statistic);
        assert_eq!(r["members"], n);
        assert!(r["what"]
            .as_str()
            .unwrap()
            .contains("not a stochastic optimum"));
        let per = r["per_member"].as_array().unwrap();
        assert_eq!(per.len(), n);
        let cands = r["candidates"].as_array().unwrap();
        // Each member's optimum, the mean's optimum and the paper's rule, constant speeds.
        assert!(cands.len() >= n + 2 + 8, "{}", cands.len());
        let key = if statistic == "reach_probability" {
            "p_reach_end"
        } else {
            "range_at_q_m"
        };
        let best = cands.iter().map(|c| f(&c[key])).fold(f64::MIN, f64::max);
        let chosen: Vec<&Value> = cands.iter().filter(|c| c["label"] == r["chosen"]).collect();
        assert_eq!(chosen.len(), 1);
        assert_eq!(f(&chosen[0][key]), best);
        assert_eq!(f(&r["distribution"][key]), best);
        // Ties broken by the least mean energy.
        let tied_min_energy = cands
            .iter()
            .filter(|c| f(&c[key]) == best)
            .map(|c| f(&c["mean_energy_used_j"]))
            .fold(f64::MAX, f64::min);
        assert_eq!(f(&chosen[0]["mean_energy_used_j"]), tied_min_energy);
        // The distribution is that of the per-member outcomes.
        let reached = per.iter().filter(|o| o["reached_end"] == true).count();
        assert_eq!(
            f(&r["distribution"]["p_reach_end"]),
            reached as f64 / n as f64
        );
        // The schedule covers the path.
        let sched = r["schedule"].as_array().unwrap();
        assert_eq!(f(&sched[0]["start_m"]), 0.0);
        assert_eq!(f(&sched[sched.len() - 1]["end_m"]), 30000.0);
        // Perfect information is at least as good, for range.
        let pi = &r["perfect_information"];
        assert!(f(&pi["range_q10_m"]) >= f(&r["distribution"]["range_q10_m"]) - 1e-6);
        if statistic == "range_quantile" {
            assert_eq!(r["range_quantile"], 0.25);
            assert!(f(&r["value_of_perfect_information"]) >= -1e-6);
        }
        // The top of the contract is the plan in [current], as without an ensemble.
        assert_eq!(j["reached_end"], true);
    }
    // A tight battery: not every member's own plan reaches the end, and no candidate does
    // better than perfect information.
    let j = plan_json(&dir, &scenario(n, 1.2e6, ""), &[]);
    let r = &j["robust"];
    assert_eq!(r["statistic"], "reach_probability");
    let p = f(&r["distribution"]["p_reach_end"]);
    let p_pi = f(&r["perfect_information"]["p_reach_end"]);
    assert!(p > 0.0 && p < 1.0 && p <= p_pi, "{p} {p_pi}");
}

#[test]
fn robust_can_be_turned_off_and_bad_values_are_refused() {
    let dir = temp_dir("robust-off");
    let with = plan_json(&dir, &scenario(3, 1.15e6, ""), &[]);
    assert!(with.get("robust").is_some());
    let off = plan_json(&dir, &scenario(3, 1.15e6, "robust = \"off\""), &[]);
    assert!(off.get("robust").is_none());
    let flag_off = plan_json(&dir, &scenario(3, 1.15e6, ""), &["--robust", "off"]);
    assert!(flag_off.get("robust").is_none());
    let mut plain = with.clone();
    plain.as_object_mut().unwrap().remove("robust");
    assert_eq!(plain, off);
    let q = plan_json(
        &dir,
        &scenario(3, 1.15e6, "robust = { range_quantile = 0.1 }"),
        &[],
    );
    assert_eq!(q["robust"]["range_quantile"], 0.1);
    // The readable table lists the candidates and the value of perfect information.
    let s = dir.join("s.toml");
    std::fs::write(&s, scenario(3, 1.15e6, "")).unwrap();
    let r = run(&["plan", s.to_str().unwrap()]);
    let out = String::from_utf8(r.stdout).unwrap();
    assert!(out.contains("robust schedule over 3 members") && out.contains("<- chosen"));
    assert!(out.contains("value of perfect information"));
    for (robust, key) in [
        ("robust = \"most\"", "ensemble.robust"),
        (
            "robust = { range_quantile = 1.5 }",
            "ensemble.robust.range_quantile",
        ),
        ("robust = { q = 0.5 }", "ensemble.robust"),
        ("robust = 3", "ensemble.robust"),
    ] {
        std::fs::write(&s, scenario(3, 1.15e6, robust)).unwrap();
        let r = run(&["plan", s.to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{robust}");
        assert!(
            stderr(&r).contains(&format!("key `{key}`")),
            "{}",
            stderr(&r)
        );
    }
    std::fs::write(&s, scenario(3, 1.15e6, "")).unwrap();
    let r = run(&["plan", s.to_str().unwrap(), "--robust", "range_quantile:1"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("--robust"), "{}", stderr(&r));
}
