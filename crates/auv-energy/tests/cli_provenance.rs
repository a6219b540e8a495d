//! Outputs that know what they are, and inputs beyond what is physical refused: sweep shards
//! merged only with shards of the same sweep, no output over an input, nothing left of a
//! failed run; a diverging open-loop run, times beyond the time bound, offsets that are not
//! RFC 3339's and waypoints above the surface refused; messages that say what is wrong.

mod common;
use common::*;

const SCENARIO: &str = "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = BATTERY\n[path]\nstraight_m = 20000.0\n[current]\nkind = \"tidal\"\nconstituents = [{ amplitude_ned_mps = [0.3, 0.0, 0.0], period_s = 44712.0 }]\n[planner]\nmode = \"optimal\"\n[ensemble]\nperturb = { members = 3, std_mps = 0.05, length_m = 5000.0, time_s = 21600.0, seed = 1 }\n";

fn scenario(dir: &std::path::Path, name: &str, battery: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, SCENARIO.replace("BATTERY", battery)).unwrap();
    p.display().to_string()
}

/// `sweep SCENARIO --shard K/N --out DIR EXTRA...`, which must succeed.
fn shard(s: &str, k: usize, n: usize, out: &std::path::Path, extra: &[&str]) {
    let shard = format!("{k}/{n}");
    let mut args = vec![
        "sweep",
        s,
        "--shard",
        &shard,
        "--out",
        out.to_str().unwrap(),
    ];
    if !extra.contains(&"--launch-window") {
        args.extend(["--launch-window", "0,7200,3600"]);
    }
    args.extend_from_slice(extra);
    let r = run(&args);
    assert!(r.status.success(), "{}", stderr(&r));
}

fn merge(shards: &[&std::path::Path], out: &std::path::Path) -> std::process::Output {
    let mut args = vec!["sweep-merge"];
    args.extend(shards.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--out", out.to_str().unwrap()]);
    run(&args)
}

/// Shards of sweeps that differ (the battery, the launch window, the members) are refused by
/// the merge, naming the difference; the same sweep's merge.
#[test]
fn shards_of_different_sweeps_are_not_merged() {
    let dir = temp_dir("provenance");
    let a = scenario(&dir, "a.toml", "1.728e6");
    let b = scenario(&dir, "b.toml", "1.0e6");
    let (a1, a2, b2, w2, m2) = (
        dir.join("a1"),
        dir.join("a2"),
        dir.join("b2"),
        dir.join("w2"),
        dir.join("m2"),
    );
    shard(&a, 1, 2, &a1, &[]);
    shard(&a, 2, 2, &a2, &[]);
    shard(&b, 2, 2, &b2, &[]);
    shard(&a, 2, 2, &w2, &["--launch-window", "0,7200,1800"]);
    shard(&a, 2, 2, &m2, &["--members", "0,2"]);
    let ok = merge(&[&a1, &a2], &dir.join("merged"));
    assert!(ok.status.success(), "{}", stderr(&ok));
    for other in [&b2, &w2, &m2] {
        let out = dir.join("refused");
        let r = merge(&[&a1, other], &out);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(stderr(&r).contains("another sweep"), "{}", stderr(&r));
        assert!(!out.exists(), "a refused merge left {}", out.display());
    }
    // The output may not be an input; the shard is left as it was.
    let before = std::fs::read(a1.join("sweep.csv")).unwrap();
    let r = merge(&[&a1, &a2], &a1);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("--out is the shard"), "{}", stderr(&r));
    assert_eq!(std::fs::read(a1.join("sweep.csv")).unwrap(), before);
    assert!(a1.join("shard.json").exists());
    // A shard record that is not K/N says so.
    let bad = dir.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    for f in ["sweep.csv", "summary.json"] {
        std::fs::copy(a2.join(f), bad.join(f)).unwrap();
    }
    std::fs::write(bad.join("shard.json"), r#"{"k": 5, "n": 2, "total": 6}"#).unwrap();
    let r = merge(&[&bad], &dir.join("m"));
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("1 <= K <= N"), "{}", stderr(&r));
}

/// A shard with a plan whose range is not a number (and no error) is damaged: the merge
/// refuses it and leaves no directory and no `.partial` file behind.
#[test]
fn a_failed_merge_leaves_nothing() {
    let dir = temp_dir("provenance-nan");
    let a = scenario(&dir, "a.toml", "1.728e6");
    let (a1, a2) = (dir.join("a1"), dir.join("a2"));
    shard(&a, 1, 2, &a1, &[]);
    shard(&a, 2, 2, &a2, &[]);
    let csv = std::fs::read_to_string(a2.join("sweep.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
    cells[7] = String::new(); // range_m
    lines[1] = cells.join(",");
    std::fs::write(a2.join("sweep.csv"), lines.join("\n") + "\n").unwrap();
    let out = dir.join("merged");
    let r = merge(&[&a1, &a2], &out);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("not a number"), "{}", stderr(&r));
    assert!(
        !out.exists(),
        "{:?}",
        std::fs::read_dir(&out).map(|d| d.count())
    );
}

/// `--members 0,0` is refused; a whole sweep written where a shard was leaves no `shard.json`.
#[test]
fn members_twice_are_refused_and_a_stale_shard_record_goes() {
    let dir = temp_dir("provenance-members");
    let a = scenario(&dir, "a.toml", "1.728e6");
    let out = dir.join("o");
    let r = run(&[
        "sweep",
        &a,
        "--members",
        "0,0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("member 0 is given twice"),
        "{}",
        stderr(&r)
    );
    shard(&a, 1, 2, &out, &[]);
    assert!(out.join("shard.json").exists());
    let r = run(&["sweep", &a, "--out", out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(!out.join("shard.json").exists());
}

/// `route --write-scenario` over its own input is refused, the file left as it was.
#[test]
fn route_does_not_overwrite_its_scenario() {
    let dir = temp_dir("provenance-route");
    let s = dir.join("r.toml");
    std::fs::copy(repo("examples/route/shear-min-time.toml"), &s).unwrap();
    let before = std::fs::read(&s).unwrap();
    let p = s.to_str().unwrap();
    let r = run(&["route", p, "--write-scenario", p]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("--write-scenario"), "{}", stderr(&r));
    assert_eq!(std::fs::read(&s).unwrap(), before);
}

/// Results that cannot be physical are faults: an open-loop step too long is refused before
/// it runs, a run that diverges stops with an error instead of printing 1e20 m.
#[test]
fn an_open_loop_run_that_cannot_be_physical_is_a_fault() {
    let r = run(&[
        "open-loop",
        "--vehicle",
        "bluerov2-heavy",
        "--duration",
        "10",
        "--dt",
        "5",
        "--every",
        "5",
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("--dt") && stderr(&r).contains("too long"));
    let r = run(&[
        "open-loop",
        "--vehicle",
        "remus100",
        "--duration",
        "10",
        "--dt",
        "2",
        "--every",
        "2",
        "--rpm",
        "1500",
    ]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(stderr(&r).contains("diverged"), "{}", stderr(&r));
    assert!(!stdout(&r).contains("e20"), "{}", stdout(&r));
}

/// Inputs beyond the bounds: launch times beyond 1e9 s (sweep and choose), a start time with
/// a +25:00 offset, waypoints above the surface; and messages that name what is wrong (a
/// table given twice).
#[test]
fn inputs_beyond_the_bounds_are_refused_naming_why() {
    let dir = temp_dir("provenance-bounds");
    let a = scenario(&dir, "a.toml", "1.728e6");
    let out = dir.join("o");
    let r = run(&[
        "sweep",
        &a,
        "--launch-window",
        "0,1e20,1e19",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("1e9 s"), "{}", stderr(&r));
    let ex = repo("examples/tidal-out-and-back.toml");
    let r = run(&[
        "choose",
        ex.to_str().unwrap(),
        "--launch-window",
        "1e19,1e19,1",
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    let grid = repo("tests/fixtures/hycom_like.nc");
    let text = |start: &str, depth: f64| {
        format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\n[battery]\ninitial_energy_j = 1e6\n[path]\nwaypoints_geo = [[35.95, -122.1, {depth}], [36.1, -122.05, {depth}]]\n[current]\nkind = \"grid\"\nfile = \"{}\"\nstart_time = \"{start}\"\n",
            grid.display()
        )
    };
    let s = dir.join("g.toml");
    std::fs::write(&s, text("2026-01-01T00:00:00Z", 5.0)).unwrap();
    let base = run(&["plan", s.to_str().unwrap()]);
    // The fixture's time axis may not hold 2026: only the offset's refusal matters here.
    std::fs::write(&s, text("2026-01-01T00:00:00+25:00", 5.0)).unwrap();
    let r = run(&["plan", s.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("RFC 3339"),
        "{} (base: {})",
        stderr(&r),
        stderr(&base)
    );
    std::fs::write(&s, text("2026-01-01T00:00:00Z", -20.0)).unwrap();
    let r = run(&["plan", s.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("above the surface"), "{}", stderr(&r));
    let ned = dir.join("n.toml");
    std::fs::write(
        &ned,
        "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\n[battery]\ninitial_energy_j = 1e6\n[path]\nwaypoints_ned_m = [[0.0, 0.0, 5.0], [1000.0, 0.0, -50.0]]\n",
    )
    .unwrap();
    let r = run(&["plan", ned.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("path.waypoints_ned_m[1]") && stderr(&r).contains("above the surface"),
        "{}",
        stderr(&r)
    );
    let dup = dir.join("dup.toml");
    std::fs::write(
        &dup,
        "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\n[power]\nhotel_w = 30.0\n[battery]\ninitial_energy_j = 1e6\n[path]\nstraight_m = 1000.0\n",
    )
    .unwrap();
    let r = run(&["plan", dup.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("key `power`") && stderr(&r).contains("given twice"),
        "{}",
        stderr(&r)
    );
}

/// What an error advises works by itself: `[ensemble] members = "all"` sweeps the members of
/// the file's member dimension without `member = k`.
#[test]
fn ensemble_members_all_works_alone() {
    let dir = temp_dir("provenance-members-all");
    let file = repo("tests/fixtures/ensemble_members.nc");
    let s = dir.join("s.toml");
    std::fs::write(
        &s,
        format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\nwaypoints_geo = [[35.95, -122.1, 0.0], [36.1, -122.05, 0.0]]\n[current]\nkind = \"grid\"\nfile = \"{}\"\nstart_time = \"2000-01-01T00:00:00Z\"\n[planner]\nmode = \"optimal\"\n[ensemble]\nmembers = \"all\"\n",
            file.display()
        ),
    )
    .unwrap();
    let out = dir.join("o");
    let r = run(&["sweep", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let rows = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 4);
}

/// Bounds hold for analytic currents over the whole domain a run touches: a linear shear
/// across 19 000 km (950 m/s at the search box's corner) is refused, naming the key.
#[test]
fn an_analytic_current_beyond_the_bound_where_the_route_goes_is_refused() {
    let dir = temp_dir("provenance-shear");
    let text = std::fs::read_to_string(repo("examples/route/shear-min-time.toml")).unwrap();
    let far = text.replace("to_ned_m = [0.0, 10000.0]", "to_ned_m = [0.0, 19000000.0]");
    assert_ne!(far, text);
    let s = dir.join("far.toml");
    std::fs::write(&s, far).unwrap();
    let r = run(&["route", s.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("current.gradient_per_s") && stderr(&r).contains("beyond the bound"),
        "{}",
        stderr(&r)
    );
}

/// A sweep stopped by SIGTERM (as a scheduler stops a job) leaves nothing behind: no
/// `.partial` file, no directory it made.
#[test]
fn an_interrupted_sweep_leaves_nothing() {
    let dir = temp_dir("provenance-sigterm");
    let out = dir.join("o");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_auv-energy"))
        .args([
            "sweep",
            repo("examples/ensemble-tidal.toml").to_str().unwrap(),
            "--launch-window",
            "0,43200,3600",
            "--hotel-w",
            "15,20,30",
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Until it is writing (its partial files exist), then the signal.
    let partial = out.join("sweep.csv.partial");
    for _ in 0..600 {
        if partial.exists() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(partial.exists(), "the sweep never started writing");
    let kill = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    assert!(
        !out.exists(),
        "left {:?}",
        std::fs::read_dir(&out).map(|d| d.count())
    );
}

/// Files whose metadata cannot be read right say what is wrong with them (made by
/// `tests/fixtures/make_fixtures.py --damaged`): a packing scale that is not a number (not
/// "masked"), a grid of one point (not "outside the grid"), a member dimension that is empty
/// (not a member number under a key never set).
#[test]
fn damaged_current_files_say_what_is_wrong() {
    for (file, says) in [
        ("nan_scale_factor.nc", "scale_factor is NaN"),
        ("single_point.nc", "a single latitude"),
        ("empty_members.nc", "member dimension is empty"),
    ] {
        let f = repo(&format!("tests/fixtures/{file}"));
        let r = run(&["current-info", f.to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{file}: {}", stderr(&r));
        assert!(stderr(&r).contains(says), "{file}: {}", stderr(&r));
        assert!(
            !stderr(&r).contains("18446744073709551615") && !stderr(&r).contains("masked"),
            "{file}: {}",
            stderr(&r)
        );
    }
}
