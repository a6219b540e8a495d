//! A campaign of malformed inputs across every file kind and flag: each must exit with the
//! right status (2 for bad input) and a message that names the file (or flag), the key and the
//! reason; none may panic, hang or print NaN.

mod common;
use common::*;

/// A scenario in which every numeric key of the contract appears once, on its own line.
const SCENARIO: &str = r#"name = "malformed inputs"
[power]
hotel_w = 20.0
propulsion_coefficient = 24.0
max_speed_mps = 2.0
[battery]
initial_energy_j = 1.728e6
final_energy_j = 1.0e5
leakage_w = 0.5
[path]
waypoints_ned_m = [[0.0, 0.0, 5.0], [12000.0, 0.0, 5.0], [12000.0, 3000.0, 5.0]]
[current]
kind = "tidal"
mean_ned_mps = [0.02, 0.0, 0.0]
constituents = [{ period_s = 44714.0, amplitude_ned_mps = [0.3, 0.05, 0.0], phase_deg = 10.0 }]
transient_energy_j = 5000.0
[planner]
mode = "optimal"
objective = "min_energy"
deadline_s = 90000.0
"#;

/// A BlueROV2 scenario for `simulate`, with the simulation and controller keys.
const SIM: &str = r#"name = "malformed simulation"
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
waypoints_ned_m = [[0, 0, 2], [60, 0, 2]]
[current]
kind = "uniform"
velocity_ned_mps = [0.1, 0.05, 0.0]
[planner]
mode = "constant"
speed_mps = 0.4
[simulation]
dt_s = 0.01
control_rate_hz = 50.0
output_every_s = 1.0
corner_blend_m = 5.0
saturation_limit_s = 30.0
max_duration_s = 3600.0
[controller]
kp = [0.5, 0.5, 0.5, 1.0, 1.0, 1.0]
kv = [40.0, 40.0, 60.0, 2.0, 2.0, 2.0]
ki = [0.05, 0.05, 0.05, 0.1, 0.1, 0.1]
timing_bandwidth_rad_s = 0.2
"#;

/// One case: the command, the files it needs, and what the error must say.
struct Case {
    what: String,
    args: Vec<String>,
    files: Vec<(String, String)>,
    status: i32,
    /// Every one of these must appear in standard error.
    says: Vec<String>,
}

/// Replaces the line of `text` that starts with `key =` (the first) by `key = value`.
fn with(text: &str, key: &str, value: &str) -> String {
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.starts_with(&format!("{key} =")) {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no line for {key}");
    out.join("\n") + "\n"
}

fn scenario_case(cmd: &str, base: &str, table: &str, key: &str, value: &str, status: i32) -> Case {
    Case {
        what: format!("{cmd}: {table}.{key} = {value}"),
        args: vec![cmd.into(), "{dir}/s.toml".into()],
        files: vec![("s.toml".into(), with(base, key, value))],
        status,
        // A key inside an array is named with its index: `path.waypoints_ned_m[1]`.
        says: vec!["s.toml".into(), format!("`{table}.{key}")],
    }
}

fn flag_case(args: &[&str], flag: &str) -> Case {
    Case {
        what: args.join(" "),
        args: args.iter().map(|s| s.to_string()).collect(),
        files: vec![],
        status: 2,
        says: vec![flag.into()],
    }
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    // Every numeric scenario key, with values no mission has.
    let keys: &[(&str, &str, &[&str])] = &[
        ("power", "hotel_w", &["-1.0", "nan", "inf", "1e308", "1e6"]),
        (
            "power",
            "propulsion_coefficient",
            &["0.0", "-24.0", "nan", "1e300"],
        ),
        (
            "power",
            "max_speed_mps",
            &["0.0", "-2.0", "nan", "1e300", "25.0"],
        ),
        (
            "battery",
            "initial_energy_j",
            &["0.0", "-1.0", "nan", "inf", "1e308", "1e11"],
        ),
        (
            "battery",
            "final_energy_j",
            &["-1.0", "nan", "2e6", "1e300"],
        ),
        ("battery", "leakage_w", &["-0.5", "nan", "1e300"]),
        ("planner", "deadline_s", &["0.0", "-5.0", "nan", "1e300"]),
        ("current", "transient_energy_j", &["-1.0", "nan", "1e300"]),
    ];
    for (table, key, values) in keys {
        for value in *values {
            v.push(scenario_case("plan", SCENARIO, table, key, value, 2));
        }
    }
    // Vectors and tables inside arrays.
    let vectors: &[(&str, &str, &str)] = &[
        (
            "path",
            "waypoints_ned_m",
            "[[0.0, 0.0, 5.0], [1e200, 0.0, 5.0]]",
        ),
        (
            "path",
            "waypoints_ned_m",
            "[[0.0, 0.0, 5.0], [nan, 0.0, 5.0]]",
        ),
        ("path", "waypoints_ned_m", "[[0.0, 0.0, 5.0], [1.0, 0.0]]"),
        ("path", "waypoints_ned_m", "[[0.0, 0.0, 5.0]]"),
        ("current", "mean_ned_mps", "[1e30, 0.0, 0.0]"),
        ("current", "mean_ned_mps", "[0.1, nan, 0.0]"),
        ("current", "mean_ned_mps", "[0.1, 0.0]"),
    ];
    for (table, key, value) in vectors {
        v.push(scenario_case("plan", SCENARIO, table, key, value, 2));
    }
    for (c, key) in [
        (
            "{ period_s = 1e-9, amplitude_ned_mps = [0.3, 0.0, 0.0] }",
            "period_s",
        ),
        (
            "{ period_s = 30.0, amplitude_ned_mps = [0.3, 0.0, 0.0] }",
            "period_s",
        ),
        (
            "{ period_s = nan, amplitude_ned_mps = [0.3, 0.0, 0.0] }",
            "period_s",
        ),
        (
            "{ period_s = 44714.0, amplitude_ned_mps = [1e30, 0.0, 0.0] }",
            "amplitude_ned_mps",
        ),
        (
            "{ period_s = 44714.0, amplitude_ned_mps = [0.3, 0.0, 0.0], phase_deg = 1e300 }",
            "phase_deg",
        ),
    ] {
        let text = with(SCENARIO, "constituents", &format!("[{c}]"));
        v.push(Case {
            what: format!("constituent {c}"),
            args: vec!["plan".into(), "{dir}/s.toml".into()],
            files: vec![("s.toml".into(), text)],
            status: 2,
            says: vec!["s.toml".into(), format!("current.constituents[0].{key}")],
        });
    }
    // Other current kinds.
    let uniform = SCENARIO.replace(
        "kind = \"tidal\"\nmean_ned_mps = [0.02, 0.0, 0.0]\nconstituents = [{ period_s = 44714.0, amplitude_ned_mps = [0.3, 0.05, 0.0], phase_deg = 10.0 }]",
        "kind = \"alternating\"\nperiod_s = 3600.0\nvelocities_ned_mps = [[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0]]",
    );
    for value in ["0.0", "-1.0", "1e-9", "59.0", "nan", "1e300"] {
        v.push(scenario_case(
            "plan", &uniform, "current", "period_s", value, 2,
        ));
    }
    for value in ["[[1e30, 0.0, 0.0]]", "[[0.2, nan, 0.0]]", "[]", "[[0.2]]"] {
        v.push(scenario_case(
            "plan",
            &uniform,
            "current",
            "velocities_ned_mps",
            value,
            2,
        ));
    }
    // Straight paths.
    let straight = SCENARIO.replace(
        "waypoints_ned_m = [[0.0, 0.0, 5.0], [12000.0, 0.0, 5.0], [12000.0, 3000.0, 5.0]]",
        "straight_m = 24000.0",
    );
    for value in ["0.0", "-1.0", "nan", "inf", "1e300", "3e7"] {
        v.push(scenario_case(
            "plan",
            &straight,
            "path",
            "straight_m",
            value,
            2,
        ));
    }
    // Wrong types, unknown keys and names.
    for (key, value, table) in [
        ("hotel_w", "\"twenty\"", "power"),
        ("mode", "\"fastest\"", "planner"),
        ("objective", "\"max_fun\"", "planner"),
        ("kind", "\"whirlpool\"", "current"),
    ] {
        v.push(scenario_case("plan", SCENARIO, table, key, value, 2));
    }
    // The same scenario errors reach `choose` too.
    for value in ["nan", "1e308"] {
        v.push(scenario_case(
            "choose", SCENARIO, "power", "hotel_w", value, 2,
        ));
    }
    // Simulation keys, through `simulate`.
    let sim_keys: &[(&str, &str, &[&str])] = &[
        (
            "simulation",
            "dt_s",
            &["0.0", "-0.01", "nan", "1e6", "0.2", "0.03", "1e-12"],
        ),
        (
            "simulation",
            "control_rate_hz",
            &["0.0", "nan", "1e300", "1e-6", "33.0"],
        ),
        (
            "simulation",
            "output_every_s",
            &["0.0", "nan", "0.015", "1e300"],
        ),
        ("simulation", "corner_blend_m", &["-1.0", "nan", "1e300"]),
        ("simulation", "saturation_limit_s", &["0.0", "nan", "1e300"]),
        ("simulation", "max_duration_s", &["0.0", "nan", "1e300"]),
        (
            "controller",
            "kp",
            &[
                "[1e300, 0.5, 0.5, 1.0, 1.0, 1.0]",
                "[0.5, 0.5]",
                "[nan, 0.5, 0.5, 1.0, 1.0, 1.0]",
                "[0.0, 0.5, 0.5, 1.0, 1.0, 1.0]",
            ],
        ),
        ("controller", "kv", &["[1e300, 40.0, 60.0, 2.0, 2.0, 2.0]"]),
        ("controller", "ki", &["[-1.0, 0.05, 0.05, 0.1, 0.1, 0.1]"]),
        (
            "controller",
            "timing_bandwidth_rad_s",
            &["0.0", "nan", "1e300"],
        ),
        ("battery", "initial_energy_j", &["1e6", "1e308"]),
    ];
    for (table, key, values) in sim_keys {
        for value in *values {
            v.push(scenario_case("simulate", SIM, table, key, value, 2));
        }
    }
    // The change detector's levels, under their names with units and their earlier names.
    for (line, key) in [
        ("cusum_drift_sigma = -1.0", "estimator.cusum_drift_sigma"),
        (
            "cusum_threshold_sigma = 0.0",
            "estimator.cusum_threshold_sigma",
        ),
        ("cusum_drift = nan", "estimator.cusum_drift_sigma"),
        ("cusum_threshold = 1e300", "estimator.cusum_threshold_sigma"),
    ] {
        v.push(Case {
            what: format!("estimator {line}"),
            args: vec!["simulate".into(), "{dir}/s.toml".into()],
            files: vec![("s.toml".into(), format!("{SIM}[estimator]\n{line}\n"))],
            status: 2,
            says: vec!["s.toml".into(), format!("`{key}`")],
        });
    }
    // Gains too high for the control rate: the remedy is a faster control rate.
    let hot = with(SIM, "kv", "[1e5, 40.0, 60.0, 2.0, 2.0, 2.0]");
    v.push(Case {
        what: "gains beyond the control rate".into(),
        args: vec!["simulate".into(), "{dir}/s.toml".into()],
        files: vec![("s.toml".into(), hot)],
        status: 2,
        says: vec!["`simulation.control_rate_hz`".into(), "gains".into()],
    });
    // Vehicle files.
    let preset =
        std::fs::read_to_string(repo("crates/auv-io/presets/bluerov2-heavy.toml")).unwrap();
    for (key, value) in [
        ("mass_kg", "1e300"),
        ("mass_kg", "-13.5"),
        ("mass_kg", "nan"),
        ("displaced_volume_m3", "0.0"),
        ("inertia_kgm2", "[0.26, nan, 0.37]"),
        ("inertia_kgm2", "[0.26, -0.23, 0.37]"),
        ("added_mass", "[6.36, 7.12, 18.68, 0.189, 0.135]"),
        ("linear_damping", "[13.7, -1.0, 33.0, 0.0, 0.8, 0.0]"),
        (
            "quadratic_damping",
            "[1e300, 217.0, 190.0, 1.19, 0.47, 1.5]",
        ),
        ("capacity_ah", "-18.0"),
        ("capacity_ah", "1e300"),
    ] {
        let vehicle = with(&preset, key, value);
        let sim = SIM.replace("preset = \"bluerov2-heavy\"", "file = \"v.toml\"");
        for cmd in ["simulate", "calibrate", "open-loop"] {
            if key == "capacity_ah" && cmd == "open-loop" {
                continue; // open-loop has no battery
            }
            let args: Vec<String> = match cmd {
                "simulate" => vec!["simulate".into(), "{dir}/s.toml".into()],
                "calibrate" => vec![
                    "calibrate".into(),
                    "--vehicle".into(),
                    "{dir}/v.toml".into(),
                ],
                _ => vec![
                    "open-loop".into(),
                    "--vehicle".into(),
                    "{dir}/v.toml".into(),
                    "--duration".into(),
                    "1".into(),
                ],
            };
            let key_name = if key == "capacity_ah" {
                "battery.capacity_ah"
            } else {
                key
            };
            v.push(Case {
                what: format!("{cmd}: vehicle {key} = {value}"),
                args,
                files: vec![
                    ("v.toml".into(), vehicle.clone()),
                    ("s.toml".into(), sim.clone()),
                ],
                status: 2,
                says: vec!["v.toml".into(), format!("`{key_name}`")],
            });
        }
    }
    // Power tables.
    let table_scenario = SCENARIO.replace(
        "hotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0",
        "table = \"p.csv\"",
    );
    for (csv, says) in [
        ("speed_mps,power_w\n", "at least 2 rows"),
        ("speed_mps,power_w\n0,20\n0,25\n", "p.csv"),
        ("speed_mps,power_w\n0,20\n1e300,50\n", "speed_mps"),
        ("speed_mps,power_w\n0,20\n1,nan\n", "power_w"),
        ("speed_mps,power_w\n0,20\n1,1e300\n", "power_w"),
        ("speed,power\n0,20\n1,40\n", "speed_mps"),
        ("speed_mps,power_w\n0,20\n1,x\n", "not a number"),
    ] {
        v.push(Case {
            what: format!("power table {csv:?}"),
            args: vec!["plan".into(), "{dir}/s.toml".into()],
            files: vec![
                ("s.toml".into(), table_scenario.clone()),
                ("p.csv".into(), csv.into()),
            ],
            status: 2,
            says: vec!["power.table".into(), says.into()],
        });
    }
    let with_hotel =
        table_scenario.replace("table = \"p.csv\"", "table = \"p.csv\"\nhotel_w = 30.0");
    v.push(Case {
        what: "hotel load above the table's power at rest".into(),
        args: vec!["plan".into(), "{dir}/s.toml".into()],
        files: vec![
            ("s.toml".into(), with_hotel),
            ("p.csv".into(), "speed_mps,power_w\n0,20\n1,40\n".into()),
        ],
        status: 2,
        says: vec!["`power.hotel_w`".into(), "power at rest".into()],
    });
    // Gridded currents: dates and files.
    let grid = |start: &str, file: &str| {
        format!(
            "name = \"grid\"\n[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\nwaypoints_geo = [[36.80, -122.00, 10.0], [36.85, -121.95, 10.0]]\n[current]\nkind = \"grid\"\nfile = \"{file}\"\nstart_time = \"{start}\"\n[planner]\nmode = \"paper\"\n"
        )
    };
    let fixture = repo("tests/fixtures/lrauv_grid.csv");
    let lrauv = std::fs::read_to_string(&fixture).unwrap();
    for start in [
        "2000-02-30T00:00:00Z",
        "2026-01-01T25:61:00Z",
        "2026-01-01Tnan:00:00Z",
        "yesterday",
        "2026-13-01",
    ] {
        v.push(Case {
            what: format!("start_time {start}"),
            args: vec!["plan".into(), "{dir}/s.toml".into()],
            files: vec![
                ("s.toml".into(), grid(start, "c.csv")),
                ("c.csv".into(), lrauv.clone()),
            ],
            status: 2,
            says: vec!["s.toml".into(), "`current.start_time`".into()],
        });
    }
    let truncated = lrauv[..lrauv.len() - 7].to_string();
    let mut lines: Vec<&str> = lrauv.lines().collect();
    let header = lines.remove(0);
    let poisoned = |value: &str, col: usize| {
        let mut out = vec![header.to_string()];
        for (i, l) in lines.iter().enumerate() {
            let mut f: Vec<String> = l.split(',').map(|s| s.to_string()).collect();
            if i == 3 {
                f[col] = value.into();
            }
            out.push(f.join(","));
        }
        out.join("\n") + "\n"
    };
    for (text, says) in [
        (truncated, "truncated".to_string()),
        (
            poisoned("1e30", 4),
            "eastward_sea_water_velocity_meter_per_sec".into(),
        ),
        (
            poisoned("inf", 5),
            "northward_sea_water_velocity_meter_per_sec".into(),
        ),
        (poisoned("nan", 1), "latitude_degree".into()),
        (poisoned("x", 2), "longitude_degree".into()),
    ] {
        v.push(Case {
            what: format!("LRAUV CSV: {says}"),
            args: vec!["plan".into(), "{dir}/s.toml".into()],
            files: vec![
                ("s.toml".into(), grid("2026-01-01T00:00:00Z", "c.csv")),
                ("c.csv".into(), text),
            ],
            status: 2,
            says: vec!["c.csv".into(), says],
        });
    }
    // Flags of `open-loop` (after `--vehicle bluerov2-heavy`), each with the flag at fault.
    let open_loop: &[(&str, &str)] = &[
        ("--duration 1e12", "--duration"),
        ("--duration nan", "--duration"),
        ("--duration -1", "--duration"),
        ("--duration 10 --dt 1e-12", "--dt"),
        ("--duration 10 --dt 0", "--dt"),
        ("--duration 10 --dt nan", "--dt"),
        ("--duration 10 --dt 100", "--dt"),
        ("--duration 1e8", "--allow-large"),
        ("--duration 100 --dt 1e-8", "--allow-large"),
        ("--duration 1 --every 0.015", "--every"),
        ("--duration 1 --current 1e30,0,0", "--current"),
        ("--duration 1 --tau nan,0,0,0,0,0", "--tau"),
        ("--duration 1 --tau 1e300,0,0,0,0,0", "--tau"),
        ("--duration 1 --nu0 1e3,0,0,0,0,0", "--nu0"),
        ("--duration 1 --eta0 0,0,0,0,1.5708,0", "--eta0"),
    ];
    for (rest, flag) in open_loop {
        let mut args = vec!["open-loop", "--vehicle", "bluerov2-heavy"];
        args.extend(rest.split(' '));
        v.push(flag_case(&args, flag));
    }
    v.push(flag_case(
        &[
            "open-loop",
            "--vehicle",
            "no-such-vehicle",
            "--duration",
            "1",
        ],
        "--vehicle",
    ));
    for p in ["1e-9", "0", "-6", "nan", "1e12"] {
        v.push(flag_case(&["case-study", "--period-h", p], "--period-h"));
    }
    for h in ["1e308", "-1", "nan"] {
        v.push(flag_case(
            &["calibrate", "--vehicle", "bluerov2-heavy", "--hotel-w", h],
            "--hotel-w",
        ));
    }
    v
}

#[test]
fn a_hundred_malformed_inputs_are_refused_by_name() {
    let dir = temp_dir("malformed");
    let all = cases();
    assert!(all.len() >= 100, "only {} cases", all.len());
    let mut failures = Vec::new();
    for (i, c) in all.iter().enumerate() {
        let d = dir.join(format!("case{i}"));
        std::fs::create_dir_all(&d).unwrap();
        for (name, text) in &c.files {
            std::fs::write(d.join(name), text).unwrap();
        }
        let args: Vec<String> = c
            .args
            .iter()
            .map(|a| a.replace("{dir}", d.to_str().unwrap()))
            .collect();
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = run(&refs);
        let err = stderr(&out);
        let ok_status = out.status.code() == Some(c.status);
        let missing: Vec<&String> = c
            .says
            .iter()
            .filter(|s| !err.contains(s.as_str()))
            .collect();
        let nan = stdout(&out).to_lowercase().contains("nan");
        let panicked = err.contains("panicked");
        if !ok_status || !missing.is_empty() || nan || panicked {
            failures.push(format!(
                "{}: status {:?} (want {}), missing {missing:?}: {}",
                c.what,
                out.status.code(),
                c.status,
                err.trim()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        all.len(),
        failures.join("\n")
    );
}

/// More energy at launch than the vehicle's battery holds is refused where the mission is
/// built: `plan` refuses it as `simulate` does, with the same message (before, only the
/// simulation checked it and `plan` planned a battery the vehicle cannot carry).
#[test]
fn plan_and_simulate_refuse_more_energy_than_the_battery_holds() {
    let dir = temp_dir("too-much-energy");
    let f = dir.join("s.toml");
    std::fs::write(&f, with(SIM, "initial_energy_j", "5.0e7")).unwrap();
    let path = f.to_str().unwrap();
    let plan = run(&["plan", path]);
    let sim = run(&["simulate", path]);
    for o in [&plan, &sim] {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
        let e = stderr(o);
        assert!(
            e.contains("key `battery.initial_energy_j`")
                && e.contains("more than the vehicle's battery holds when full"),
            "{e}"
        );
    }
    assert_eq!(stderr(&plan), stderr(&sim));
    // Within the battery, both run.
    std::fs::write(&f, SIM).unwrap();
    assert!(run(&["plan", path]).status.success());
}
