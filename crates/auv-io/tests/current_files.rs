//! Gridded current files written by the reference NetCDF C library (`tests/fixtures/`, made by
//! `make_fixtures.py`) read back exactly; malformed files are errors, never panics.

use auv_core::current::grid::LocalTangentPlane;
use auv_core::current::CurrentField;
use auv_core::Vector3;
use auv_io::current_file::{load_grid, DateTime};
use proptest::prelude::*;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures")
        .join(name)
}

/// The fixtures' analytic field (make_fixtures.py), t in hours.
fn field(t_h: f64, z: f64, lat: f64, lon: f64) -> (f64, f64) {
    (
        0.10 + 0.02 * t_h + 0.001 * z + 0.5 * (lat - 36.0) - 0.3 * (lon + 122.0),
        -0.05 - 0.01 * t_h + 0.002 * z + 0.2 * (lat - 36.0) + 0.4 * (lon + 122.0),
    )
}

fn check(file: &str, start: &str, tol: f64) {
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let start = DateTime::parse(start).unwrap();
    let (g, _) = load_grid(&fixture(file), &start, None, plane, None).unwrap();
    for &(n, e, z, t_s) in &[
        (0.0, 0.0, 5.0, 3600.0),
        (9000.0, -12000.0, 22.0, 40000.0),
        (-8000.0, 15000.0, 1.0, 80000.0),
        (15000.0, 0.0, 29.0, 100.0),
    ] {
        let s = g
            .sample(&Vector3::new(n, e, z), t_s, &Vector3::zeros())
            .unwrap();
        let (lat, lon) = plane.to_geo(n, e);
        let (u, v) = field(t_s / 3600.0, z, lat, lon);
        assert!(
            (s.velocity_ned_mps.y - u).abs() < tol && (s.velocity_ned_mps.x - v).abs() < tol,
            "{file} at {n},{e},{z},{t_s}: {:?} vs ({v}, {u})",
            s.velocity_ned_mps
        );
    }
}

#[test]
fn hycom_style_netcdf4_with_packing_fill_and_0_360_longitudes() {
    // int16 with scale_factor 0.001: half a quantum of error.
    check("hycom_like.nc", "2000-01-01T00:00:00Z", 6e-4);
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let (g, info) = load_grid(
        &fixture("hycom_like.nc"),
        &DateTime::parse("2000-01-01").unwrap(),
        None,
        plane,
        None,
    )
    .unwrap();
    assert_eq!(info.variables, vec!["water_u", "water_v"]);
    assert!(info.masked_fraction > 0.0);
    // The north-east corner is land: an error that says so and where.
    let (n, e) = plane.to_ned(36.19, -121.81);
    let err = g
        .sample(&Vector3::new(n, e, 5.0), 3600.0, &Vector3::zeros())
        .unwrap_err();
    assert!(err.to_string().contains("masked"), "{err}");
    // Before the file's first time: an error naming time.
    let (g2, _) = load_grid(
        &fixture("hycom_like.nc"),
        &DateTime::parse("1999-12-31T23:00:00Z").unwrap(),
        None,
        plane,
        None,
    )
    .unwrap();
    assert!(g2
        .sample(&Vector3::zeros(), 0.0, &Vector3::zeros())
        .unwrap_err()
        .to_string()
        .contains("time"));
}

#[test]
fn copernicus_style_classic_netcdf_noleap_calendar_descending_latitude() {
    check("cmems_like.nc", "2000-01-01T00:00:00Z", 2e-5);
    let (_, info) = load_grid(
        &fixture("cmems_like.nc"),
        &DateTime::parse("2000-01-01").unwrap(),
        None,
        LocalTangentPlane::new(36.0, -122.0),
        None,
    )
    .unwrap();
    assert_eq!(info.variables, vec!["uo", "vo"]);
    assert_eq!(info.calendar, "noleap");
}

#[test]
fn lrauv_csv_grid() {
    check("lrauv_grid.csv", "2000-01-01T00:00:00Z", 1e-6);
}

/// Scattered LRAUV points are gridded by moving least squares, which reproduces the
/// fixture's linear field (to the rounding of the file: depths to 1 cm, 2e-5 m/s).
#[test]
fn lrauv_csv_scattered() {
    check("lrauv_scattered.csv", "2000-01-01T00:00:00Z", 2e-5);
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let (_, info) = load_grid(
        &fixture("lrauv_scattered.csv"),
        &DateTime::parse("2000-01-01").unwrap(),
        None,
        plane,
        None,
    )
    .unwrap();
    assert!(info.format.contains("scattered"), "{info:?}");
}

#[test]
fn uniform_file_and_subset_window() {
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let (g, info) = load_grid(
        &fixture("uniform_2d.nc"),
        &DateTime::parse("2026-01-01").unwrap(),
        None,
        plane,
        None,
    )
    .unwrap();
    assert_eq!(info.time.2, 1);
    let s = g
        .sample(&Vector3::new(5000.0, -3000.0, 50.0), 1e6, &Vector3::zeros())
        .unwrap();
    assert!((s.velocity_ned_mps - Vector3::new(-0.1, 0.15, 0.0)).norm() < 1e-12);
    // Reading only a window of the file gives the same values inside it.
    let w = auv_io::current_file::Window {
        lat: (35.98, 36.05),
        lon: (-122.05, -121.95),
        time: (0.0, 20000.0),
    };
    let start = DateTime::parse("2000-01-01").unwrap();
    let (full, _) = load_grid(&fixture("hycom_like.nc"), &start, None, plane, None).unwrap();
    let (part, pinfo) = load_grid(&fixture("hycom_like.nc"), &start, None, plane, Some(w)).unwrap();
    assert!(pinfo.lat.2 < 7 && pinfo.lon.2 < 9, "{pinfo:?}");
    let p = Vector3::new(1000.0, 2000.0, 12.0);
    let (a, b) = (
        full.sample(&p, 9000.0, &Vector3::zeros()).unwrap(),
        part.sample(&p, 9000.0, &Vector3::zeros()).unwrap(),
    );
    assert!((a.velocity_ned_mps - b.velocity_ned_mps).norm() < 1e-9);
}

#[test]
fn malformed_files_are_errors() {
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let start = DateTime::parse("2000-01-01").unwrap();
    let e = load_grid(&fixture("no_time_units.nc"), &start, None, plane, None).unwrap_err();
    assert!(e.reason.contains("no units"), "{e}");
    let e = load_grid(&fixture("no_velocity.nc"), &start, None, plane, None).unwrap_err();
    assert!(e.reason.contains("eastward"), "{e}");
    let e = load_grid(
        &fixture("hycom_like.nc"),
        &start,
        Some(&["water_u".into(), "salinity".into()]),
        plane,
        None,
    )
    .unwrap_err();
    assert_eq!(e.key.as_deref(), Some("current.variables"));
    let e = load_grid(&fixture("bad_dims.nc"), &start, None, plane, None).unwrap_err();
    assert!(e.reason.contains("member"), "{e}");
    let e = load_grid(&fixture("does_not_exist.nc"), &start, None, plane, None).unwrap_err();
    assert!(e.reason.contains("cannot read"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"))),
        ..ProptestConfig::default()
    })]

    /// Random bytes, and real files with random bytes overwritten, are errors, never panics.
    #[test]
    fn readers_do_not_panic_on_garbage(bytes in prop::collection::vec(any::<u8>(), 0..4096), at in 0usize..14000, junk in prop::collection::vec(any::<u8>(), 1..64), csv in any::<bool>()) {
        let dir = std::env::temp_dir().join(format!("auv-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let plane = LocalTangentPlane::new(36.0, -122.0);
        let start = DateTime::parse("2000-01-01").unwrap();
        let f = dir.join(if csv { "g.csv" } else { "g.nc" });
        std::fs::write(&f, &bytes).unwrap();
        let r = std::panic::catch_unwind(|| load_grid(&f, &start, None, plane, None).is_err());
        prop_assert!(r.is_ok(), "panicked on random bytes");
        let mut real = std::fs::read(fixture("hycom_like.nc")).unwrap();
        let a = at.min(real.len().saturating_sub(junk.len()));
        real[a..a + junk.len()].copy_from_slice(&junk);
        let g = dir.join("h.nc");
        std::fs::write(&g, &real).unwrap();
        let r = std::panic::catch_unwind(|| { let _ = load_grid(&g, &start, None, plane, None); });
        prop_assert!(r.is_ok(), "panicked on a damaged file");
    }
}

/// Global grids, in both longitude conventions, close across the antimeridian: points between
/// the last longitude and the first (179.4586 deg in a -179.5..179.5 file, the defect that was
/// refused as outside the data) are interpolated across the seam, with or without a window.
#[test]
fn global_grids_wrap_across_the_antimeridian() {
    let start = DateTime::parse("2020-11-17T00:00:00Z").unwrap();
    for file in ["global_seam_180.nc", "global_seam_360.nc"] {
        for (lat0, lon0) in [(0.5, 179.8), (-1.2, -179.9), (0.0, 179.4586), (1.0, 180.0)] {
            let plane = LocalTangentPlane::new(lat0, lon0);
            for window in [
                None,
                Some(auv_io::current_file::Window {
                    lat: (lat0 - 0.05, lat0 + 0.05),
                    lon: (lon0 - 0.05, lon0 + 0.05),
                    time: (-3600.0, 86400.0),
                }),
            ] {
                let (g, _) = load_grid(&fixture(file), &start, None, plane, window)
                    .unwrap_or_else(|e| panic!("{file} at {lon0}: {e}"));
                let s = g
                    .sample(&Vector3::new(0.0, 0.0, 0.2), 0.0, &Vector3::zeros())
                    .unwrap_or_else(|e| panic!("{file} at {lat0}, {lon0}: {e}"));
                let (u, v) = (
                    0.2 * lon0.to_radians().cos(),
                    0.1 * lon0.to_radians().sin() + 0.01 * lat0,
                );
                // Linear interpolation of a cosine over 1 deg cells: within 1e-5.
                assert!(
                    (s.velocity_ned_mps.y - u).abs() < 1e-5
                        && (s.velocity_ned_mps.x - v).abs() < 1e-5,
                    "{file} at {lat0}, {lon0}: {:?} vs ({v}, {u})",
                    s.velocity_ned_mps
                );
            }
        }
    }
}

/// Scattered LRAUV rows with NaN velocities (no data: here land north of 36.1 N) mask the
/// nodes nearest them and are left out of the fits: the masked fraction says so, the water in
/// the south still reads the field, and the land is masked.
#[test]
fn scattered_rows_without_data_are_a_mask_not_a_poison() {
    let text = std::fs::read_to_string(fixture("lrauv_scattered.csv")).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    let (mut land, mut all) = (0usize, 0usize);
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        all += 1;
        if f[1].parse::<f64>().unwrap() > 36.1 {
            land += 1;
            out.push_str(&format!("{},NaN,NaN\n", f[..4].join(",")));
        } else {
            out.push_str(&format!("{l}\n"));
        }
    }
    let dir = std::env::temp_dir().join(format!("auv-io-scattered-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("land.csv");
    std::fs::write(&file, out).unwrap();
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let (g, info) = load_grid(
        &file,
        &DateTime::parse("2000-01-01").unwrap(),
        None,
        plane,
        None,
    )
    .unwrap();
    let share = land as f64 / all as f64;
    assert!(
        (info.masked_fraction - share).abs() < 0.15 && info.masked_fraction > 0.05,
        "masked {} for {share} of the rows",
        info.masked_fraction
    );
    let (n, e) = plane.to_ned(35.95, -122.0);
    let s = g
        .sample(&Vector3::new(n, e, 5.0), 3600.0, &Vector3::zeros())
        .unwrap();
    let (u, v) = field(1.0, 5.0, 35.95, -122.0);
    assert!(
        (s.velocity_ned_mps.y - u).abs() < 1e-3 && (s.velocity_ned_mps.x - v).abs() < 1e-3,
        "{s:?}"
    );
    let (n, e) = plane.to_ned(36.19, -122.0);
    let masked = g.sample(&Vector3::new(n, e, 5.0), 3600.0, &Vector3::zeros());
    assert!(masked.unwrap_err().to_string().contains("masked"));
}
