//! Geographic paths through the binary: legs are geodesics on WGS-84, so `plan` reports the
//! length GeographicLib gives (`tests/fixtures/geodesics.csv`), the same run backwards and
//! whatever `origin_geo` is; a path across the antimeridian plans in a global file in either
//! longitude convention with the same result.

mod common;
use common::*;
use serde_json::Value;

fn scenario(path: &str, current: &str) -> String {
    format!(
        "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 2.0e7\n[path]\n{path}\n[current]\n{current}\n[planner]\nmode = \"optimal\"\n"
    )
}

fn plan_json(dir: &std::path::Path, text: &str) -> Value {
    let f = dir.join("s.toml");
    std::fs::write(&f, text).unwrap();
    let out = run(&["plan", "--json", f.to_str().unwrap()]);
    assert!(out.status.success(), "{}\n{text}", stderr(&out));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// GeographicLib's distance for the fixture's pair of points starting at `(lat1, lon1)`.
fn reference_m(lat1: f64, lon1: f64) -> (f64, f64, f64) {
    let text = std::fs::read_to_string(repo("tests/fixtures/geodesics.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap())
                .collect::<Vec<f64>>()
        })
        .find(|v| v[0] == lat1 && v[1] == lon1)
        .map(|v| (v[2], v[3], v[4]))
        .expect("a fixture row")
}

#[test]
fn a_long_leg_is_its_geodesic_both_ways_and_from_any_origin() {
    let dir = temp_dir("geodesic-length");
    let (lat2, lon2, s12) = reference_m(34.0, -120.0);
    let still = "kind = \"uniform\"\nvelocity_ned_mps = [0.1, -0.05, 0.0]";
    let mut lengths = Vec::new();
    for path in [
        format!("waypoints_geo = [[34.0, -120.0, 10.0], [{lat2}, {lon2}, 10.0]]"),
        format!("waypoints_geo = [[{lat2}, {lon2}, 10.0], [34.0, -120.0, 10.0]]"),
        format!(
            "origin_geo = [20.0, -150.0]\nwaypoints_geo = [[34.0, -120.0, 10.0], [{lat2}, {lon2}, 10.0]]"
        ),
    ] {
        let j = plan_json(&dir, &scenario(&path, still));
        let l = j["path_length_m"].as_f64().unwrap();
        assert!((l - s12).abs() <= 1e-8 * s12, "{path}: {l} vs {s12}");
        assert_eq!(j["reached_end"], true);
        lengths.push(l);
    }
    // Out and back is twice the leg.
    let j = plan_json(
        &dir,
        &scenario(
            &format!(
                "waypoints_geo = [[34.0, -120.0, 10.0], [{lat2}, {lon2}, 10.0]]\nreturn_to_start = true"
            ),
            still,
        ),
    );
    let l = j["path_length_m"].as_f64().unwrap();
    assert!((l - 2.0 * s12).abs() <= 2e-8 * s12, "{l}");
}

#[test]
fn across_the_antimeridian_in_either_longitude_convention() {
    let dir = temp_dir("geodesic-seam");
    let mut plans = Vec::new();
    for file in ["global_seam_180.nc", "global_seam_360.nc"] {
        let f = repo(&format!("tests/fixtures/{file}"));
        let current = format!(
            "kind = \"grid\"\nfile = \"{}\"\nstart_time = \"2023-03-01T00:00:00Z\"\nsteady = true",
            f.display()
        );
        // From 179.7 E to 179.6 W, the plane's origin on either side.
        for origin in ["", "origin_geo = [0.8, -179.6]\n"] {
            let path =
                format!("{origin}waypoints_geo = [[0.5, 179.7, 0.3], [0.7, -179.8, 0.3], [0.9, -179.6, 0.3]]");
            let j = plan_json(&dir, &scenario(&path, &current));
            assert_eq!(j["reached_end"], true, "{file} {origin}: {j}");
            plans.push(j);
        }
    }
    // The same plan: the path's length to rounding, the optimum to its search's tolerance.
    for j in &plans[1..] {
        for (k, tol) in [
            ("path_length_m", 1e-12),
            ("energy_used_j", 1e-6),
            ("endurance_s", 1e-6),
        ] {
            let (a, b) = (plans[0][k].as_f64().unwrap(), j[k].as_f64().unwrap());
            assert!((a - b).abs() <= tol * a.abs(), "{k}: {a} vs {b}");
        }
    }
}
