//! Gridded currents through the binary: `plan` on NetCDF forecasts with geographic
//! waypoints, `current-info`, and the errors of bad files and missions outside the data.

mod common;
use common::*;
use serde_json::Value;

fn scenario(current: &str, path: &str) -> String {
    format!(
        r#"
[power]
hotel_w = 20.0
propulsion_coefficient = 24.0
max_speed_mps = 2.0
[battery]
initial_energy_j = 1.728e6
[path]
{path}
[current]
{current}
[planner]
mode = "optimal"
"#
    )
}

fn plan(dir: &std::path::Path, name: &str, text: &str) -> std::process::Output {
    let f = dir.join(name);
    std::fs::write(&f, text).unwrap();
    run(&["plan", f.to_str().unwrap(), "--json"])
}

const GEO: &str = "origin_geo = [36.0, -122.0]\nwaypoints_geo = [[35.95, -122.1, 5.0], [36.1, -122.05, 5.0], [36.12, -121.9, 5.0]]";

#[test]
fn a_uniform_field_in_a_file_plans_as_kind_uniform() {
    let dir = temp_dir("grid-uniform");
    let file = fixture_path("uniform_2d.nc");
    let a = plan(
        &dir,
        "a.toml",
        &scenario(
            &format!("kind = \"grid\"\nfile = \"{file}\"\nstart_time = \"2026-01-01T00:00:00Z\""),
            GEO,
        ),
    );
    let b = plan(
        &dir,
        "b.toml",
        &scenario(
            "kind = \"uniform\"\nvelocity_ned_mps = [-0.1, 0.15, 0.0]",
            GEO,
        ),
    );
    assert!(a.status.success(), "{}", stderr(&a));
    assert!(b.status.success(), "{}", stderr(&b));
    let (ja, jb): (Value, Value) = (
        serde_json::from_str(&stdout(&a)).unwrap(),
        serde_json::from_str(&stdout(&b)).unwrap(),
    );
    for k in ["range_m", "energy_used_j", "endurance_s"] {
        let (x, y) = (ja[k].as_f64().unwrap(), jb[k].as_f64().unwrap());
        assert!(
            (x - y).abs() <= 1e-6 * y.abs().max(1.0),
            "{k}: grid {x} vs uniform {y}"
        );
    }
}

fn fixture_path(name: &str) -> String {
    repo(&format!("tests/fixtures/{name}"))
        .canonicalize()
        .unwrap()
        .to_str()
        .unwrap()
        .to_string()
}

#[test]
fn forecast_files_plan_and_bad_ones_exit_2() {
    let dir = temp_dir("grid-bad");
    let hycom = fixture_path("hycom_like.nc");
    let grid =
        |start: &str| format!("kind = \"grid\"\nfile = \"{hycom}\"\nstart_time = \"{start}\"");
    let ok = plan(
        &dir,
        "ok.toml",
        &scenario(&grid("2000-01-01T00:00:00Z"), GEO),
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    let j: Value = serde_json::from_str(&stdout(&ok)).unwrap();
    assert_eq!(j["reached_end"], true);
    // A path over land (the file's north-east corner).
    let land =
        "origin_geo = [36.0, -122.0]\nwaypoints_geo = [[36.0, -122.0, 5.0], [36.19, -121.82, 5.0]]";
    let out = plan(
        &dir,
        "land.toml",
        &scenario(&grid("2000-01-01T00:00:00Z"), land),
    );
    assert_eq!(out.status.code(), Some(2), "{}", stdout(&out));
    assert!(stderr(&out).contains("masked"), "{}", stderr(&out));
    // A mission after the forecast ends.
    let out = plan(
        &dir,
        "late.toml",
        &scenario(&grid("2000-01-05T00:00:00Z"), GEO),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("time"), "{}", stderr(&out));
    // As dates, with the file's span.
    assert!(
        stderr(&out).contains("time 2000-01-05T00:00:00Z outside")
            && stderr(&out).contains("2000-01-02T00:00:00Z"),
        "{}",
        stderr(&out)
    );
    let cases: Vec<(String, &str)> = vec![
        (scenario("kind = \"grid\"\nstart_time = \"2000-01-01T00:00:00Z\"", GEO), "current.file"),
        (scenario(&format!("kind = \"grid\"\nfile = \"{hycom}\"\nstart_time = \"yesterday\""), GEO), "current.start_time"),
        (scenario(&grid("2000-01-01T00:00:00Z"), "straight_m = 5000.0"), "path.origin_geo"),
        (scenario(&format!("kind = \"grid\"\nfile = \"{}\"\nstart_time = \"2000-01-01\"", fixture_path("no_time_units.nc")), GEO), "no units"),
        (scenario(&format!("kind = \"grid\"\nfile = \"{}\"\nstart_time = \"2000-01-01\"", fixture_path("no_velocity.nc")), GEO), "eastward"),
        (scenario(&format!("kind = \"grid\"\nfile = \"{hycom}\"\nstart_time = \"2000-01-01\"\nvariables = [\"water_u\", \"nope\"]"), GEO), "current.variables"),
        (scenario("kind = \"uniform\"\nvelocity_ned_mps = [0.1, 0.0, 0.0]", "waypoints_geo = [[95.0, 0.0, 0.0], [36.0, -122.0, 0.0]]"), "path.waypoints_geo"),
        // Projected coordinates are never read as degrees, grid-relative velocities never as
        // eastward, and ROMS/CROCO files are named for what they are.
        (scenario(&format!("kind = \"grid\"\nfile = \"{}\"\nstart_time = \"2000-01-01T00:00:00Z\"", fixture_path("projected_km.nc")), GEO), "projected coordinate"),
        (scenario(&format!("kind = \"grid\"\nfile = \"{}\"\nstart_time = \"2000-01-01T00:00:00Z\"", fixture_path("grid_relative.nc")), GEO), "along the grid's axes"),
        (scenario(&format!("kind = \"grid\"\nfile = \"{}\"\nstart_time = \"2000-01-01T00:00:00Z\"", fixture_path("roms_like.nc")), GEO), "ROMS/CROCO"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let out = plan(&dir, &format!("bad{i}.toml"), text);
        assert_eq!(out.status.code(), Some(2), "{needle}: {}", stderr(&out));
        assert!(stderr(&out).contains(needle), "{needle}: {}", stderr(&out));
    }
}

#[test]
fn current_info_reports_what_the_file_holds() {
    let out = run(&["current-info", &fixture_path("hycom_like.nc")]);
    assert!(out.status.success(), "{}", stderr(&out));
    let t = stdout(&out);
    for needle in [
        "water_u, water_v",
        "NetCDF-4",
        "latitude",
        "35.9",
        "hours since 2000-01-01",
        "masked",
        // Times in ISO 8601 on a Gregorian calendar.
        "2000-01-01T00:00:00Z to 2000-01-02T00:00:00Z, 5 times",
    ] {
        assert!(t.contains(needle), "{needle}: {t}");
    }
    let snapshot = stdout(&run(&["current-info", &fixture_path("global_seam_180.nc")]));
    assert!(
        snapshot.contains("2020-11-17T00:00:00Z (one time: a snapshot)")
            && snapshot.contains("global in longitude"),
        "{snapshot}"
    );
    assert!(
        t.contains("grid        regular latitude/longitude\n"),
        "{t}"
    );
    let out = run(&["current-info", &fixture_path("cmems_like.nc")]);
    assert!(stdout(&out).contains("noleap") && stdout(&out).contains("uo, vo"));
    let out = run(&["current-info", &fixture_path("lrauv_grid.csv")]);
    assert!(out.status.success() && stdout(&out).contains("LRAUV"));
    let out = run(&["current-info", &fixture_path("no_velocity.nc")]);
    assert_eq!(out.status.code(), Some(2));
    // A CSV whose velocities are all missing is all mask, and says so.
    let dir = temp_dir("all-nan");
    let text = std::fs::read_to_string(fixture_path("lrauv_grid.csv")).unwrap();
    let mut lines = text.lines();
    let mut out_text = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        out_text.push_str(&format!("{},NaN,NaN\n", f[..4].join(",")));
    }
    let f = dir.join("nan.csv");
    std::fs::write(&f, out_text).unwrap();
    let out = run(&["current-info", f.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("100.00 %"), "{}", stdout(&out));
}

/// `simulate` runs the 6-DOF closed loop in a gridded current.
#[test]
fn simulate_in_a_gridded_current() {
    let dir = temp_dir("grid-sim");
    let file = fixture_path("hycom_like.nc");
    let text = format!(
        r#"
[vehicle]
preset = "bluerov2-heavy"
[power]
hotel_w = 20.0
propulsion_coefficient = 2900.0
max_speed_mps = 0.8
[battery]
initial_energy_j = 3.0e5
[path]
origin_geo = [36.0, -122.0]
waypoints_geo = [[36.0, -122.0, 3.0], [36.001, -122.0, 3.0], [36.001, -121.999, 3.0]]
[current]
kind = "grid"
file = "{file}"
start_time = "2000-01-01T00:00:00Z"
[planner]
mode = "constant"
speed_mps = 0.4
"#
    );
    let f = dir.join("s.toml");
    std::fs::write(&f, text).unwrap();
    let out = run(&["simulate", f.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let j: Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(j["stop_reason"], "end_of_path", "{j}");
    assert!(
        j["final_estimate_error_mps"].as_f64().unwrap() < 0.05,
        "{j}"
    );
}

/// A one-time, one-level global file: refused as a snapshot without `steady = true` (naming
/// the key), refused below its level without `vertical = "uniform"`, planned across the
/// antimeridian gap (179.4586 deg) with both.
#[test]
fn snapshots_and_single_levels_are_read_for_what_they_are() {
    let dir = temp_dir("axes");
    let file = fixture_path("global_seam_180.nc");
    let text = |extra: &str, depth: f64| {
        format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\nwaypoints_geo = [[0.5, 179.2, {depth}], [0.5, 179.49, {depth}]]\n[current]\nkind = \"grid\"\nfile = \"{file}\"\nstart_time = \"2023-03-01T00:00:00Z\"\n{extra}\n"
        )
    };
    for (extra, depth, code, says) in [
        ("", 0.3, 2, "current.steady"),
        ("steady = true", 10.0, 2, "current.vertical"),
        ("steady = true", 0.3, 0, ""),
        ("steady = true\nvertical = \"uniform\"", 10.0, 0, ""),
    ] {
        let p = dir.join("s.toml");
        std::fs::write(&p, text(extra, depth)).unwrap();
        let out = run(&["plan", "--json", p.to_str().unwrap()]);
        assert_eq!(
            out.status.code(),
            Some(code),
            "{extra} at {depth} m: {}",
            stderr(&out)
        );
        assert!(stderr(&out).contains(says), "{}", stderr(&out));
        if code == 0 {
            let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(j["reached_end"], true, "{j}");
        }
    }
}

/// `current-info --sample` reads a file at given points as the planner does: the analytic
/// field of the fixture where there is water, `masked` on land, `outside` beyond the file's
/// time or area, with the reason; JSON on request; a snapshot needs --steady.
#[test]
fn current_info_samples_points_as_the_planner_reads_them() {
    let dir = temp_dir("sample");
    let pts = dir.join("pts.csv");
    std::fs::write(
        &pts,
        "lat_deg,lon_deg,depth_m,time_iso\n36.0,-122.0,5.0,2000-01-01T01:00:00Z\n36.05,-122.1,22.0,2000-01-01T11:06:40Z\n36.19,-121.81,5.0,2000-01-01T02:00:00Z\n36.0,-122.0,5.0,2000-01-03T00:00:00Z\n40.0,-122.0,5.0,2000-01-01T01:00:00Z\n",
    )
    .unwrap();
    let hycom = fixture_path("hycom_like.nc");
    let out = run(&[
        "current-info",
        &hycom,
        "--sample",
        pts.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let rows: Value = serde_json::from_slice(&out.stdout).unwrap();
    let field = |t_h: f64, z: f64, lat: f64, lon: f64| {
        (
            0.10 + 0.02 * t_h + 0.001 * z + 0.5 * (lat - 36.0) - 0.3 * (lon + 122.0),
            -0.05 - 0.01 * t_h + 0.002 * z + 0.2 * (lat - 36.0) + 0.4 * (lon + 122.0),
        )
    };
    for (i, (t_h, z, lat, lon)) in [
        (1.0, 5.0, 36.0, -122.0),
        (11.0 + 1.0 / 9.0, 22.0, 36.05, -122.1),
    ]
    .into_iter()
    .enumerate()
    {
        let (u, v) = field(t_h, z, lat, lon);
        assert_eq!(rows[i]["status"], "ok", "{}", rows[i]);
        // int16 packing with scale 0.001.
        assert!(
            (rows[i]["east_mps"].as_f64().unwrap() - u).abs() < 6e-4,
            "{}",
            rows[i]
        );
        assert!(
            (rows[i]["north_mps"].as_f64().unwrap() - v).abs() < 6e-4,
            "{}",
            rows[i]
        );
    }
    assert_eq!(rows[2]["status"], "masked");
    assert_eq!(rows[3]["status"], "outside");
    assert!(rows[3]["reason"].as_str().unwrap().contains("time"));
    assert_eq!(rows[4]["status"], "outside");
    assert!(rows[4]["reason"].as_str().unwrap().contains("latitude"));
    let csv = run(&["current-info", &hycom, "--sample", pts.to_str().unwrap()]);
    assert!(stdout(&csv)
        .starts_with("lat_deg,lon_deg,depth_m,time_iso,east_mps,north_mps,status,reason\n"));
    assert_eq!(stdout(&csv).lines().count(), 6);
    let seam = fixture_path("global_seam_180.nc");
    let snapshot = run(&["current-info", &seam, "--sample", pts.to_str().unwrap()]);
    assert_eq!(snapshot.status.code(), Some(2));
    assert!(
        stderr(&snapshot).contains("--steady"),
        "{}",
        stderr(&snapshot)
    );
    std::fs::write(
        &pts,
        "lat_deg,lon_deg,depth_m,time_iso\n0.0,nope,1.0,2023-01-01\n",
    )
    .unwrap();
    let bad = run(&[
        "current-info",
        &seam,
        "--sample",
        pts.to_str().unwrap(),
        "--steady",
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("row 1"), "{}", stderr(&bad));
}

/// A forecast delivered one file per day plans as one time axis, named as a list or as a
/// pattern; a file on another grid is refused naming both files.
#[test]
fn a_daily_file_series_is_one_forecast() {
    let dir = temp_dir("series");
    let fx = |n: &str| fixture_path(n);
    let text = |file: &str| {
        format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\nwaypoints_geo = [[36.0, -122.15, 5.0], [36.15, -121.9, 5.0]]\n[current]\nkind = \"grid\"\nfile = {file}\nstart_time = \"2000-01-01T20:00:00Z\"\n[planner]\nmode = \"constant\"\nspeed_mps = 1.5\n"
        )
    };
    let list = format!(
        "[\"{}\", \"{}\"]",
        fx("series_day1.nc"),
        fx("series_day2.nc")
    );
    let pattern = format!(
        "\"{}\"",
        fx("series_day1.nc").replace("series_day1.nc", "series_day?.nc")
    );
    let mut ends = Vec::new();
    for file in [&list, &pattern] {
        let out = plan(&dir, "s.toml", &text(file));
        assert!(out.status.success(), "{file}: {}", stderr(&out));
        let j: Value = serde_json::from_slice(&out.stdout).unwrap();
        // 28 km at 1.5 m/s from 20:00: past midnight, into the second file.
        assert!(j["endurance_s"].as_f64().unwrap() > 14400.0, "{j}");
        ends.push(j["range_m"].as_f64().unwrap());
    }
    assert_eq!(
        ends[0], ends[1],
        "the list and the pattern are the same forecast"
    );
    let one = plan(
        &dir,
        "one.toml",
        &text(&format!("\"{}\"", fx("series_day1.nc"))),
    );
    assert_eq!(
        one.status.code(),
        Some(2),
        "one day of data does not cover the mission"
    );
    // An empty list, a pattern that matches nothing, a vertical that is not one: exit 2
    // naming the key.
    let none = fx("series_day1.nc").replace("series_day1.nc", "nothing_*.nc");
    for (file, extra, key) in [
        ("[]".to_string(), "", "current.file"),
        (format!("\"{none}\""), "", "current.file"),
        (
            list.clone(),
            "vertical = \"sideways\"\n",
            "current.vertical",
        ),
    ] {
        let t = text(&file).replace("[planner]", &format!("{extra}[planner]"));
        let out = plan(&dir, "e.toml", &t);
        assert_eq!(out.status.code(), Some(2), "{file}: {}", stderr(&out));
        assert!(stderr(&out).contains(key), "{file}: {}", stderr(&out));
    }
    let bad = format!(
        "[\"{}\", \"{}\"]",
        fx("series_day2.nc"),
        fx("series_other_grid.nc")
    );
    let out = plan(&dir, "bad.toml", &text(&bad));
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("current.file")
            && e.contains("series_day2.nc")
            && e.contains("series_other_grid.nc")
            && e.contains("latitudes"),
        "{e}"
    );
}

/// ROMS and CROCO through the binary: `plan` on a path over the rotated ROMS grid, and over
/// CROCO's with `grid_file`; `current-info --sample --grid-file` reads the analytic field; a
/// CROCO file without its grid, or a path onto the land corner, exits 2 saying why.
#[test]
fn roms_and_croco_files_plan_and_sample() {
    let dir = temp_dir("roms");
    let scen = |file: &str, extra: &str, path: &str| {
        format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\n{path}\n[current]\nkind = \"grid\"\nfile = \"{}\"\nstart_time = \"2020-01-01T00:00:00Z\"\n{extra}\n[planner]\nmode = \"optimal\"\n",
            fixture_path(file)
        )
    };
    let inside = "waypoints_geo = [[35.985, -122.02, 10.0], [36.02, -121.985, 15.0]]";
    for (file, extra) in [
        ("roms_v1.nc", String::new()),
        ("roms_v2.nc", String::new()),
        (
            "croco_his.nc",
            format!("grid_file = \"{}\"", fixture_path("croco_grd.nc")),
        ),
    ] {
        let out = plan(&dir, "r.toml", &scen(file, &extra, inside));
        assert!(out.status.success(), "{file}: {}", stderr(&out));
        let j: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(j["reached_end"], true, "{file}: {j}");
    }
    let out = plan(&dir, "r.toml", &scen("croco_his.nc", "", inside));
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("grid_file"), "{}", stderr(&out));
    // Into the land corner (the grid's north-east, about 36.06 N, 121.95 W for roms_v1).
    let land = "waypoints_geo = [[36.0, -122.0, 10.0], [36.065, -121.93, 10.0]]";
    let out = plan(&dir, "r.toml", &scen("roms_v1.nc", "", land));
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("masked"), "{}", stderr(&out));
    // Sampling CROCO at a point: the analytic field of make_fixtures.py.
    let pts = dir.join("p.csv");
    std::fs::write(
        &pts,
        "lat_deg,lon_deg,depth_m,time_iso\n36.0,-122.0,12.0,2020-01-01T04:30:00Z\n",
    )
    .unwrap();
    let out = run(&[
        "current-info",
        &fixture_path("croco_his.nc"),
        "--grid-file",
        &fixture_path("croco_grd.nc"),
        "--sample",
        pts.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let rows: Value = serde_json::from_slice(&out.stdout).unwrap();
    let (u, v) = (
        0.10 + 0.02 * 4.5 + 0.001 * 12.0,
        -0.05 - 0.01 * 4.5 + 0.002 * 12.0,
    );
    assert_eq!(rows[0]["status"], "ok", "{}", rows[0]);
    assert!(
        (rows[0]["east_mps"].as_f64().unwrap() - u).abs() < 1e-6,
        "{}",
        rows[0]
    );
    assert!(
        (rows[0]["north_mps"].as_f64().unwrap() - v).abs() < 1e-6,
        "{}",
        rows[0]
    );
}

/// A scalar depth coordinate (no depth dimension) is one level at that depth, read as a
/// single-level file: valid down to it, deeper only with `vertical = "uniform"`.
#[test]
fn a_scalar_depth_is_one_level() {
    let dir = temp_dir("scalar-depth");
    let file = fixture_path("scalar_depth.nc");
    for (extra, depth, code) in [
        ("", 0.3, 0),
        ("", 10.0, 2),
        ("vertical = \"uniform\"", 10.0, 0),
    ] {
        let text = scenario(
            &format!("kind = \"grid\"\nfile = \"{file}\"\nstart_time = \"2000-01-01T00:00:00Z\"\n{extra}"),
            &format!("waypoints_geo = [[35.95, -122.1, {depth}], [36.0, -122.08, {depth}]]"),
        );
        let out = plan(&dir, "s.toml", &text);
        assert_eq!(
            out.status.code(),
            Some(code),
            "{extra} {depth}: {}",
            stderr(&out)
        );
        if code == 2 {
            assert!(
                stderr(&out).contains("current.vertical") && stderr(&out).contains("0.494"),
                "{}",
                stderr(&out)
            );
        }
    }
}
