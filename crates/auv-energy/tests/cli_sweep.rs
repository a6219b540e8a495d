//! `sweep` and `sweep-merge` through the binary: over an ensemble of the same tide shifted in
//! phase, the probability of reaching the end is exactly the fraction of members whose own plan
//! reaches it; sharded runs merged, and runs on one or two threads, write the same bytes.

mod common;
use common::*;
use serde_json::Value;

/// The tidal out-and-back example with a tight battery and an ensemble of `n` members, the
/// tide's phase shifted by `360 / n` degrees from one to the next.
fn scenario(n: usize) -> String {
    let member = |k: usize| {
        format!(
            "{{ kind = \"tidal\", mean_ned_mps = [0.02, 0.0, 0.0], constituents = [{{ period_s = 44714.0, amplitude_ned_mps = [0.3, 0.05, 0.0], phase_deg = {} }}] }}",
            k as f64 * 360.0 / n as f64
        )
    };
    let members: Vec<String> = (0..n).map(member).collect();
    format!(
        "name = \"phase ensemble\"\n[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 0.95e6\nfinal_energy_j = 1.0e5\nleakage_w = 0.5\n[path]\nwaypoints_ned_m = [[0.0, 0.0, 5.0], [12000.0, 0.0, 5.0]]\nreturn_to_start = true\n[current]\n{}\ntransient_energy_j = 5000.0\n[planner]\nmode = \"optimal\"\nobjective = \"min_energy\"\n[ensemble]\nmembers = [\n{}\n]\n",
        member(0).trim_start_matches("{ ").trim_end_matches(" }").replace(", constituents", "\nconstituents").replace("kind = \"tidal\", ", "kind = \"tidal\"\n"),
        members.join(",\n")
    )
}

fn read(dir: &std::path::Path, f: &str) -> String {
    std::fs::read_to_string(dir.join(f)).unwrap()
}

fn bytes(dir: &std::path::Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap()
}

#[test]
fn the_probability_is_the_fraction_of_members_whose_own_plan_reaches_the_end() {
    let dir = temp_dir("sweep-probability");
    let n = 12;
    let s = dir.join("s.toml");
    std::fs::write(&s, scenario(n)).unwrap();
    let out = dir.join("out");
    let plots = dir.join("plots");
    let r = run(&[
        "sweep",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--plot",
        plots.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    for f in ["sweep_probability", "sweep_range", "sweep_probability_map"] {
        for ext in ["png", "svg"] {
            let p = plots.join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{}",
                p.display()
            );
        }
    }
    let summary = read(&out, "summary.csv");
    let p: f64 = summary
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(5)
        .unwrap()
        .parse()
        .unwrap();
    let rows: Vec<Vec<String>> = read(&out, "sweep.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), n);
    // Each member planned alone, as its own scenario's [current].
    let mut reached = 0;
    for (k, row) in rows.iter().enumerate() {
        let text = scenario(n);
        let (head, _) = text.split_once("[current]").unwrap();
        let (_, tail) = text.split_once("transient_energy_j").unwrap();
        let one = format!(
            "{head}[current]\nkind = \"tidal\"\nmean_ned_mps = [0.02, 0.0, 0.0]\nconstituents = [{{ period_s = 44714.0, amplitude_ned_mps = [0.3, 0.05, 0.0], phase_deg = {} }}]\ntransient_energy_j{}",
            k as f64 * 360.0 / n as f64,
            tail.split_once("[ensemble]").unwrap().0
        );
        let f = dir.join(format!("m{k}.toml"));
        std::fs::write(&f, one).unwrap();
        let o = run(&["plan", "--json", f.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let j: Value = serde_json::from_slice(&o.stdout).unwrap();
        let own = j["reached_end"].as_bool().unwrap();
        assert_eq!(row[11], own.to_string(), "member {k}");
        let e: f64 = row[9].parse().unwrap();
        assert_eq!(e, j["energy_used_j"].as_f64().unwrap(), "member {k}");
        reached += usize::from(own);
    }
    assert!(
        reached > 0 && reached < n,
        "a test where some members fail: {reached}"
    );
    assert_eq!(p, reached as f64 / n as f64);
}

#[test]
fn shards_merged_and_any_number_of_threads_give_the_same_bytes() {
    let dir = temp_dir("sweep-shards");
    let s = dir.join("s.toml");
    std::fs::write(&s, scenario(6)).unwrap();
    let sweep = |out: &str, extra: &[&str]| {
        let o = dir.join(out);
        let mut a = vec![
            "sweep",
            s.to_str().unwrap(),
            "--launch-window",
            "0,7200,3600",
            "--hotel-w",
            "15,25",
            "--directions",
            "--out",
            o.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        let r = run(&a);
        assert!(r.status.success(), "{}", stderr(&r));
        o
    };
    let two = sweep("two", &["--jobs", "2"]);
    let one = sweep("one", &["--jobs", "1"]);
    let shards: Vec<_> = (1..=3)
        .map(|k| {
            sweep(
                &format!("shard{k}"),
                &["--jobs", "1", "--shard", &format!("{k}/3")],
            )
        })
        .collect();
    let merged = dir.join("merged");
    let mut a = vec!["sweep-merge"];
    let names: Vec<String> = shards
        .iter()
        .rev()
        .map(|p| p.to_str().unwrap().to_string())
        .collect();
    a.extend(names.iter().map(|s| s.as_str()));
    a.extend(["--out", merged.to_str().unwrap()]);
    let r = run(&a);
    assert!(r.status.success(), "{}", stderr(&r));
    for f in ["sweep.csv", "sweep.parquet", "summary.csv", "summary.json"] {
        assert!(bytes(&one, f) == bytes(&two, f), "{f}: 1 and 2 threads");
        assert!(bytes(&one, f) == bytes(&merged, f), "{f}: merged shards");
    }
    assert_eq!(read(&one, "sweep.csv").lines().count(), 1 + 3 * 6 * 2 * 2);
    assert!(!merged.join("shard.json").exists());
    // A shard missing, or given twice: refused.
    let r = run(&[
        "sweep-merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("missing [3]"), "{}", stderr(&r));
    let r = run(&[
        "sweep-merge",
        shards[0].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    // Bad flags: exit 2 naming them.
    for (flag, value) in [("--shard", "4/3"), ("--members", "6"), ("--hotel-w", "-3")] {
        let r = run(&[
            "sweep",
            s.to_str().unwrap(),
            "--out",
            dir.join("y").to_str().unwrap(),
            flag,
            value,
        ]);
        assert_eq!(r.status.code(), Some(2), "{flag} {value}");
        assert!(stderr(&r).contains(flag), "{}", stderr(&r));
    }
}

/// An ensemble in one NetCDF file (a member dimension, `standard_name = "realization"`):
/// `plan` needs `member = k`; `[ensemble] members = "all"` sweeps every member, each row the
/// plan of that member alone.
#[test]
fn a_member_dimension_is_an_ensemble() {
    let dir = temp_dir("sweep-members");
    let file = repo("tests/fixtures/ensemble_members.nc");
    let text = |member: &str, ensemble: &str| {
        format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\nwaypoints_geo = [[35.95, -122.1, 0.0], [36.1, -122.05, 0.0]]\n[current]\nkind = \"grid\"\nfile = \"{}\"\nstart_time = \"2000-01-01T00:00:00Z\"\n{member}\n[planner]\nmode = \"optimal\"\n{ensemble}",
            file.display()
        )
    };
    let s = dir.join("s.toml");
    std::fs::write(&s, text("", "")).unwrap();
    let r = run(&["plan", s.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("current.member") && stderr(&r).contains("4 ensemble members"),
        "{}",
        stderr(&r)
    );
    std::fs::write(&s, text("member = 0", "[ensemble]\nmembers = \"all\"\n")).unwrap();
    let out = dir.join("out");
    let r = run(&["sweep", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let rows: Vec<Vec<String>> = read(&out, "sweep.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    for (k, row) in rows.iter().enumerate() {
        std::fs::write(&s, text(&format!("member = {k}"), "")).unwrap();
        let o = run(&["plan", "--json", s.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let j: Value = serde_json::from_slice(&o.stdout).unwrap();
        let e: f64 = row[9].parse().unwrap();
        assert_eq!(e, j["energy_used_j"].as_f64().unwrap(), "member {k}");
    }
    // The members differ (0.05 m/s more eastward current each).
    assert_ne!(rows[0][9], rows[3][9]);
    std::fs::write(&s, text("member = 4", "")).unwrap();
    let r = run(&["plan", s.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("member 4"), "{}", stderr(&r));
}

/// Every `[ensemble]` mistake, a missing `grid_file` and a bad launch window exit 2 naming
/// the key or flag.
#[test]
fn ensemble_and_sweep_input_errors_name_the_key() {
    let dir = temp_dir("sweep-errors");
    let base = scenario(2);
    let (head, _) = base.split_once("[ensemble]").unwrap();
    let f = dir.join("s.toml");
    for (ensemble, key) in [
        ("[ensemble]\n", "ensemble"),
        ("[ensemble]\nmembers = []\n", "ensemble.members"),
        ("[ensemble]\nmembers = [1]\n", "ensemble.members[0]"),
        ("[ensemble]\nmembers = [{ kind = \"tide\" }]\n", "ensemble.members[0].kind"),
        ("[ensemble]\nmembers = \"all\"\n", "ensemble.members"),
        ("[ensemble]\nweights = 1\n", "ensemble.weights"),
        (
            "[ensemble]\nmembers = [{ kind = \"uniform\", velocity_ned_mps = [0.1, 0, 0] }]\nperturb = { members = 2, std_mps = 0.1, length_m = 1e3, time_s = 3600.0 }\n",
            "ensemble",
        ),
        ("[ensemble]\nperturb = { members = 0, std_mps = 0.1, length_m = 1e3, time_s = 3600.0 }\n", "ensemble.perturb.members"),
        ("[ensemble]\nperturb = { members = 3, std_mps = 3.0, length_m = 1e3, time_s = 3600.0 }\n", "ensemble.perturb.std_mps"),
        ("[ensemble]\nperturb = { members = 3, std_mps = 0.1, length_m = -1.0, time_s = 3600.0 }\n", "ensemble.perturb.length_m"),
        ("[ensemble]\nperturb = { members = 3, std_mps = 0.1, length_m = 1e3, time_s = 3600.0, seed = -2 }\n", "ensemble.perturb.seed"),
    ] {
        std::fs::write(&f, format!("{head}{ensemble}")).unwrap();
        let r = run(&["sweep", f.to_str().unwrap(), "--out", dir.join("o").to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{ensemble}: {}", stderr(&r));
        assert!(stderr(&r).contains(key), "{ensemble}: {}", stderr(&r));
    }
    std::fs::write(&f, base).unwrap();
    let r = run(&[
        "sweep",
        f.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
        "--launch-window",
        "10,0,5",
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("--launch-window"), "{}", stderr(&r));
    // A grid_file that is not there.
    let roms = repo("tests/fixtures/croco_his.nc");
    std::fs::write(
        &f,
        format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\nwaypoints_geo = [[35.99, -122.01, 10.0], [36.01, -121.99, 10.0]]\n[current]\nkind = \"grid\"\nfile = \"{}\"\ngrid_file = \"no_such_grid.nc\"\nstart_time = \"2020-01-01T00:00:00Z\"\n",
            roms.display()
        ),
    )
    .unwrap();
    let r = run(&["plan", f.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        stderr(&r).contains("current.grid_file") && stderr(&r).contains("no_such_grid.nc"),
        "{}",
        stderr(&r)
    );
}

/// `--vehicles`: the same scenario flown by each vehicle (its power curve calibrated), the
/// vehicle the outermost axis; the `vehicle` column names it, the summary is per vehicle, and
/// shards merged are again one process's bytes. A scenario that gives its own power curve is
/// refused (every vehicle would fly it), and so is an unknown vehicle.
#[test]
fn vehicles_are_an_axis() {
    let dir = temp_dir("sweep-vehicles");
    let s = dir.join("s.toml");
    let text = "name = \"two vehicles\"\n[power]\nhotel_w = 20.0\n[battery]\ninitial_energy_j = 5.0e5\n[path]\nwaypoints_ned_m = [[0.0, 0.0, 5.0], [2000.0, 0.0, 5.0]]\n[current]\nkind = \"uniform\"\nvelocity_ned_mps = [-0.2, 0.0, 0.0]\n[planner]\nmode = \"optimal\"\n";
    std::fs::write(&s, text).unwrap();
    let sweep = |out: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "sweep",
            s.to_str().unwrap(),
            "--vehicles",
            "bluerov2-heavy,remus100",
            "--hotel-w",
            "10,30",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let r = run(&args);
        assert!(r.status.success(), "{}", stderr(&r));
    };
    let one = dir.join("one");
    sweep(&one, &[]);
    let rows: Vec<Vec<String>> = read(&one, "sweep.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    let vehicles: Vec<&str> = rows.iter().map(|r| r[5].as_str()).collect();
    assert_eq!(vehicles[0], vehicles[1]);
    assert_eq!(vehicles[2], vehicles[3]);
    assert_ne!(vehicles[0], vehicles[2]);
    assert!(vehicles[2].to_lowercase().contains("remus"), "{vehicles:?}");
    // Different vehicles, different energies for the same 2 km.
    assert_ne!(rows[0][9], rows[2][9]);
    let summary = read(&one, "summary.csv");
    assert!(summary.lines().next().unwrap().ends_with(",vehicle"));
    assert_eq!(summary.lines().count(), 5);
    let j: Value = serde_json::from_str(&read(&one, "summary.json")).unwrap();
    assert_eq!(j["best_launches"].as_array().unwrap().len(), 4);
    // Sharded and merged: the same bytes.
    let (a, b, merged) = (dir.join("a"), dir.join("b"), dir.join("merged"));
    sweep(&a, &["--shard", "1/3"]);
    sweep(&b, &["--shard", "2/3"]);
    let c = dir.join("c");
    sweep(&c, &["--shard", "3/3"]);
    let r = run(&[
        "sweep-merge",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        c.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    for f in ["sweep.csv", "sweep.parquet", "summary.csv", "summary.json"] {
        assert!(bytes(&one, f) == bytes(&merged, f), "{f}");
    }
    // A given power curve: refused naming [power].
    std::fs::write(
        &s,
        text.replace(
            "hotel_w = 20.0",
            "hotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0",
        ),
    )
    .unwrap();
    let r = run(&[
        "sweep",
        s.to_str().unwrap(),
        "--vehicles",
        "remus100",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("key `power`"), "{}", stderr(&r));
    std::fs::write(&s, text).unwrap();
    let r = run(&[
        "sweep",
        s.to_str().unwrap(),
        "--vehicles",
        "no-such-auv",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("no-such-auv"), "{}", stderr(&r));
}

/// The perturbed-ensemble example with `n` members.
fn perturbed(n: usize) -> String {
    std::fs::read_to_string(repo("examples/ensemble-tidal.toml"))
        .unwrap()
        .replace("members = 20", &format!("members = {n}"))
}

fn run_with_progress(mode: &str, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_auv-energy"))
        .args(args)
        .env("AUV_ENERGY_PROGRESS", mode)
        .output()
        .unwrap()
}

/// Perturbed members (tabulated for the planner) give the same bytes on one thread or two;
/// with `AUV_ENERGY_PROGRESS=lines` a line on stderr at each tenth of the plans, with
/// `auto` (not a terminal) none for a run this short, with `off` none.
#[test]
fn perturbed_members_sweep_the_same_on_any_threads_with_progress_by_tenths() {
    let dir = temp_dir("sweep-perturbed");
    let s = dir.join("s.toml");
    std::fs::write(&s, perturbed(5)).unwrap();
    let sweep = |tag: &str, mode: &str, jobs: &str| {
        let out = dir.join(tag);
        let r = run_with_progress(
            mode,
            &[
                "sweep",
                s.to_str().unwrap(),
                "--launch-window",
                "0,7200,3600",
                "--out",
                out.to_str().unwrap(),
                "--jobs",
                jobs,
            ],
        );
        assert!(r.status.success(), "{}", stderr(&r));
        (out, stderr(&r))
    };
    let (two, lines) = sweep("two", "lines", "2");
    let (one, quiet) = sweep("one", "off", "1");
    for f in ["sweep.csv", "summary.csv", "summary.json"] {
        assert_eq!(bytes(&two, f), bytes(&one, f), "{f}");
    }
    let progress: Vec<&str> = lines.lines().filter(|l| l.starts_with("sweep: ")).collect();
    assert_eq!(progress.len(), 10, "{lines}");
    for (k, l) in progress.iter().enumerate() {
        assert!(
            l.starts_with(&format!("sweep: {} % (", 10 * (k + 1))),
            "{l}"
        );
    }
    assert!(progress[9].contains("(15 of 15)"), "{}", progress[9]);
    assert!(!quiet.contains("sweep: "), "{quiet}");
    let (_, auto) = sweep("auto", "auto", "2");
    assert!(!auto.contains("sweep: "), "{auto}");
}

/// `plan` of a perturbed ensemble reports the robust planner's progress by tenths.
#[test]
fn a_robust_plan_reports_its_progress() {
    let dir = temp_dir("plan-progress");
    let s = dir.join("s.toml");
    std::fs::write(&s, perturbed(4)).unwrap();
    let r = run_with_progress("lines", &["plan", "--json", s.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let err = stderr(&r);
    assert!(err.contains("robust plan: 100 % ("), "{err}");
    let v: Value = serde_json::from_str(&stdout(&r)).unwrap();
    assert_eq!(v["robust"]["per_member"].as_array().unwrap().len(), 4);
}
