//! `auv-energy open-loop` through the binary: the reference trajectory, bad flags and bad
//! vehicle files.

mod common;
use common::*;

/// Parses a trajectory CSV (skipping `#` lines) into its header and rows.
fn parse_csv(text: &str) -> (String, Vec<Vec<f64>>) {
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|f| f.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Reads the `# key: value` lines of a reference file.
fn ref_inputs(text: &str) -> std::collections::HashMap<String, String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("# "))
        .filter_map(|l| l.split_once(": "))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect()
}

/// The reference trajectory (independent implementation, adaptive 8th order at rtol 1e-12)
/// is reproduced at dt = 0.01 to 1e-6 m, 1e-7 rad and 1e-6 m/s (rad/s) at every row.
#[test]
fn reproduces_the_reference_trajectory() {
    let text = std::fs::read_to_string(data("bluerov2-heavy_surge-turn.csv")).unwrap();
    let inp = ref_inputs(&text);
    let out = run(&[
        "open-loop",
        "--vehicle",
        &inp["vehicle"],
        "--tau",
        &inp["tau"],
        "--current",
        &inp["current_ned"],
        "--eta0",
        &inp["eta0"],
        "--nu0",
        &inp["nu0"],
        "--duration",
        &inp["duration_s"],
        "--dt",
        "0.01",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (h_ref, rows_ref) = parse_csv(&text);
    let (h_got, rows_got) = parse_csv(&stdout(&out));
    assert_eq!(h_ref, h_got);
    assert_eq!(rows_ref.len(), rows_got.len());
    let tol = [
        1e-9, 1e-6, 1e-6, 1e-6, 1e-7, 1e-7, 1e-7, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6,
    ];
    for (r, g) in rows_ref.iter().zip(&rows_got) {
        for i in 0..13 {
            assert!(
                (r[i] - g[i]).abs() <= tol[i],
                "t = {}, column {i}: reference {} vs {}",
                r[0],
                r[i],
                g[i]
            );
        }
    }
}

#[test]
fn same_input_same_bytes_and_file_output() {
    let dir = temp_dir("ol-bytes");
    let f = dir.join("out.csv");
    let args = [
        "open-loop",
        "--vehicle",
        "bluerov2-heavy-wu2018",
        "--tau",
        "10,0,0,0,0,0.1",
        "--duration",
        "5",
        "--every",
        "0.5",
    ];
    let a = run(&args);
    let mut with_file: Vec<&str> = args.to_vec();
    let fs = f.to_str().unwrap();
    with_file.extend(["--output", fs]);
    let b = run(&with_file);
    assert!(a.status.success() && b.status.success());
    assert_eq!(a.stdout, std::fs::read(&f).unwrap());
    assert_eq!(stdout(&a).lines().count(), 1 + 11);
    assert!(!stdout(&a).to_lowercase().contains("nan"));
}

#[test]
fn bad_flags_exit_2_naming_the_flag() {
    let cases: &[(&[&str], &str)] = &[
        (&["--tau", "1,2,3"], "--tau"),
        (&["--current", "0,x,0"], "--current"),
        (&["--dt", "-1"], "--dt"),
        (&["--every", "0.015"], "--every"),
        (&["--duration", "nan"], "--duration"),
        (&["--eta0", "0,0,0,0,1.5707963267948966,0"], "--eta0"),
        (&["--vehicle", "no-such-vehicle"], "no-such-vehicle"),
    ];
    for (extra, flag) in cases {
        let mut args = vec!["open-loop", "--duration", "1"];
        if !extra.contains(&"--vehicle") {
            args.extend(["--vehicle", "bluerov2-heavy"]);
        }
        args.extend_from_slice(extra);
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(flag), "{extra:?}: {}", stderr(&out));
    }
}

#[test]
fn bad_vehicle_files_exit_2_naming_the_key() {
    let good = std::fs::read_to_string(repo("crates/auv-io/presets/bluerov2-heavy.toml")).unwrap();
    let dir = temp_dir("ol-vehicles");
    let cases: Vec<(String, &str)> = vec![
        (good.replace("mass_kg = 13.5", "mass_kg = -13.5"), "mass_kg"),
        (good.replace("gravity_mps2 = 9.81\n", ""), "gravity_mps2"),
        (
            good.replace("r_b_m = [0.0, 0.0, -0.01]", "r_b_m = [0.0, -0.01]"),
            "r_b_m",
        ),
        (
            good.replace("linear_damping = [13.7", "linear_damping = [nan"),
            "linear_damping",
        ),
        (format!("{good}\nthrust_scale = 2.0\n"), "thrust_scale"),
        (
            good.replace(
                "inertia_kgm2 = [0.26, 0.23, 0.37]",
                "inertia_kgm2 = [0.26, -0.23, 0.37]",
            ),
            "inertia_kgm2",
        ),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let f = dir.join(format!("v{i}.toml"));
        std::fs::write(&f, text).unwrap();
        let out = run(&[
            "open-loop",
            "--vehicle",
            f.to_str().unwrap(),
            "--duration",
            "1",
        ]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{key}: {err}");
        assert!(err.contains(key), "{key}: {err}");
        assert!(err.contains(&format!("v{i}.toml")), "{key}: {err}");
    }
}

#[test]
fn singularity_and_divergence_are_errors_not_nan() {
    // Pitching over: exit 1, a message, and no NaN in what was written.
    let out = run(&[
        "open-loop",
        "--vehicle",
        "bluerov2-heavy",
        "--nu0",
        "0,0,0,0,3,0",
        "--tau",
        "0,0,0,0,20,0",
        "--duration",
        "10",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(err.contains("singularity"), "{err}");
    // Said once, with the numbers, and never "within reach" of what it passed.
    assert_eq!(err.matches("singularity").count(), 1, "{err}");
    assert!(
        err.contains("deg") && !err.contains("within reach"),
        "{err}"
    );
    assert!(!stdout(&out).to_lowercase().contains("nan"));
    // A step far too large for the vehicle: refused before it runs (exit 2), as `simulate`
    // refuses it, naming the longest stable step; nothing printed as a result.
    let out = run(&[
        "open-loop",
        "--vehicle",
        "bluerov2-heavy",
        "--tau",
        "100,0,0,0,0,0",
        "--dt",
        "5",
        "--every",
        "5",
        "--duration",
        "5000",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("RK4 needs dt"), "{}", stderr(&out));
    assert!(!stdout(&out).to_lowercase().contains("nan"));
    assert!(!stdout(&out).to_lowercase().contains("inf"));
}

/// The torpedo (remus100) under constant actuator commands through the binary reproduces the
/// reference trajectory of Fossen's model (tests/data/remus100_turn-climb.csv) to 1e-6, with
/// the actuators' states as the last three columns.
#[test]
fn the_torpedo_reproduces_fossens_reference() {
    let text = std::fs::read_to_string(data("remus100_turn-climb.csv")).unwrap();
    let (_, reference) = parse_csv(&text);
    let out = run(&[
        "open-loop",
        "--vehicle",
        "remus100",
        "--rudder-deg",
        "5",
        "--stern-deg",
        "-3",
        "--rpm",
        "1200",
        "--actuators0",
        "0,0,1200",
        "--eta0",
        "0,0,10,0,0,0",
        "--nu0",
        "1.5,0,0,0,0,0",
        "--duration",
        "60",
        "--dt",
        "0.01",
        "--every",
        "0.1",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let (header, rows) = parse_csv(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(
        header,
        "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,delta_r,delta_s,n_rpm"
    );
    assert_eq!(rows.len(), reference.len());
    for (r, e) in rows.iter().zip(&reference) {
        for i in 0..16 {
            let scale = if i == 15 { 1200.0 } else { 1.0 };
            assert!(
                (r[i] - e[i]).abs() / scale < 1e-6,
                "t = {}, column {i}: {} vs {}",
                r[0],
                r[i],
                e[i]
            );
        }
    }
}

/// Torpedo flags go with a torpedo, `--tau` with a thruster vehicle, and a torpedo takes a
/// horizontal current: each mistake exits 2 naming the flag.
#[test]
fn torpedo_flags_are_checked() {
    for (args, flag) in [
        (
            vec!["--vehicle", "remus100", "--tau", "1,0,0,0,0,0"],
            "--tau",
        ),
        (vec!["--vehicle", "bluerov2-heavy", "--rpm", "900"], "--rpm"),
        (
            vec!["--vehicle", "bluerov2-heavy", "--actuators0", "0,0,0"],
            "--actuators0",
        ),
        (
            vec!["--vehicle", "remus100", "--current", "0.1,0,0.05"],
            "--current",
        ),
        (
            vec!["--vehicle", "remus100", "--rudder-deg", "200"],
            "--rudder-deg",
        ),
        (vec!["--vehicle", "remus100", "--rpm", "nan"], "--rpm"),
    ] {
        let mut a = vec!["open-loop", "--duration", "1"];
        a.extend(args.iter().copied());
        let out = run(&a);
        assert_eq!(out.status.code(), Some(2), "{a:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(flag), "{a:?}: {}", stderr(&out));
    }
}
