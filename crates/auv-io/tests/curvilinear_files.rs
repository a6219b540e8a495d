//! Curvilinear grids written by the reference NetCDF C library (`tests/fixtures/`, made by
//! `make_fixtures.py`): ROMS with Vtransform 1 and 2 on rotated grids (angle 25 and -40 deg)
//! with a free surface that rises in time and a land corner, CROCO with its grid in a separate
//! file and its s-coordinate parameters as global attributes, and a polar-stereographic grid
//! with 2-D latitude/longitude and velocities along the grid's axes. Each holds an analytic
//! field; the values read at points between the nodes, levels and times are compared with it.

use auv_core::current::grid::LocalTangentPlane;
use auv_core::current::CurrentField;
use auv_core::Vector3;
use auv_io::current_file::{DateTime, Window};
use auv_io::curvilinear_file::load_field;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures")
        .join(name)
}

/// The ROMS fixtures' field (make_fixtures.py `fields`), t in hours, z depth (m).
fn field(t_h: f64, z: f64, lat: f64, lon: f64) -> (f64, f64) {
    (
        0.10 + 0.02 * t_h + 0.001 * z + 0.5 * (lat - 36.0) - 0.3 * (lon + 122.0),
        -0.05 - 0.01 * t_h + 0.002 * z + 0.2 * (lat - 36.0) + 0.4 * (lon + 122.0),
    )
}

/// Points within 3 km of the grids' centre, between levels (3 to 30 m) and times.
fn points() -> Vec<(f64, f64, f64, f64)> {
    let mut out = Vec::new();
    for k in 0..40 {
        let f = |j: usize| ((k * 37 + j * 101) % 199) as f64 / 198.0;
        out.push((
            -3000.0 + 6000.0 * f(1) + 250.0,
            -3000.0 + 6000.0 * f(2),
            3.0 + 27.0 * f(3),
            3600.0 * (0.2 + 8.7 * f(4)),
        ));
    }
    out
}

/// Worst difference (m/s) from the analytic field over the points.
fn worst(file: &str, grid_file: Option<&str>, window: bool) -> f64 {
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let start = DateTime::parse("2020-01-01T00:00:00Z").unwrap();
    let w =
        window.then(|| Window::around([(35.97, -122.04), (36.03, -121.96)], (0.0, 9.0 * 3600.0)));
    let gf = grid_file.map(fixture);
    let (g, info) = load_field(&fixture(file), &start, None, gf.as_deref(), plane, w).unwrap();
    assert!(
        info.grid.as_deref().unwrap().contains("ROMS/CROCO"),
        "{info:?}"
    );
    let mut worst = 0.0f64;
    for (n, e, z, t) in points() {
        let s = g
            .sample(&Vector3::new(n, e, z), t, &Vector3::zeros())
            .unwrap_or_else(|err| panic!("{file} at {n} {e} {z} {t}: {err}"));
        let (lat, lon) = plane.to_geo(n, e);
        let (u, v) = field(t / 3600.0, z, lat, lon);
        worst = worst
            .max((s.velocity_ned_mps.y - u).abs())
            .max((s.velocity_ned_mps.x - v).abs());
    }
    worst
}

/// ROMS's own convention, u and v averaged from the u- and v-points to the rho points whose
/// s-levels lie at slightly different depths, is second order: the field is reproduced to
/// 2e-6 m/s (measured 4e-8 and 7e-7; the independent readings agree to 1e-4), whole
/// or windowed.
#[test]
fn roms_both_vtransforms_on_rotated_grids_read_the_analytic_field() {
    for file in ["roms_v1.nc", "roms_v2.nc"] {
        for window in [false, true] {
            let w = worst(file, None, window);
            assert!(w < 2e-6, "{file} (window {window}): {w} m/s");
        }
    }
}

#[test]
fn croco_with_a_separate_grid_file_reads_the_analytic_field() {
    let w = worst("croco_his.nc", Some("croco_grd.nc"), true);
    assert!(w < 2e-6, "{w} m/s");
    // Without its grid file: an error saying so.
    let start = DateTime::parse("2020-01-01T00:00:00Z").unwrap();
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let e = load_field(&fixture("croco_his.nc"), &start, None, None, plane, None).unwrap_err();
    assert!(e.reason.contains("grid_file"), "{e}");
}

/// Land (mask_rho = 0) is masked; below a column's sea floor, outside the grid and after the
/// last time are refused, each saying why, with the position in latitude and longitude.
#[test]
fn roms_land_floor_edges_and_times_are_refused() {
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let start = DateTime::parse("2020-01-01T00:00:00Z").unwrap();
    let (g, _) = load_field(&fixture("roms_v1.nc"), &start, None, None, plane, None).unwrap();
    let at = |n: f64, e: f64, z: f64, t: f64| {
        g.sample(&Vector3::new(n, e, z), t, &Vector3::zeros())
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    // The land corner: the grid's last two rows and columns (x >= 5 km, y >= 2.5 km in the
    // grid's frame, rotated by 25 deg).
    let th = 25f64.to_radians();
    let (x, y) = (8000.0, 5000.0);
    let (e, n) = (x * th.cos() - y * th.sin(), x * th.sin() + y * th.cos());
    assert!(at(n, e, 10.0, 3600.0).contains("masked"));
    assert!(at(250.0, 0.0, 500.0, 3600.0).contains("below the sea floor"));
    assert!(at(40000.0, 0.0, 10.0, 3600.0).contains("outside the grid"));
    let late = at(250.0, 0.0, 10.0, 12.0 * 3600.0);
    assert!(
        late.contains("time outside") && late.contains("2020-01-01T09:00:00Z"),
        "{late}"
    );
    assert!(late.contains(" N,") && late.contains(" E,"), "{late}");
}

/// A polar-stereographic grid near 80 N: 2-D latitude/longitude, velocities along the grid's
/// x and y rotated by the grid's angle measured from its coordinates. The field is linear in
/// latitude and longitude, which a projected grid does not map affinely: bilinear
/// interpolation in index space and the grid's angle from centred differences are then
/// second order in the cell size, within 5e-5 m/s here (5 km cells; the independent
/// readings agree to 1e-4).
#[test]
fn polar_stereographic_grid_relative_velocities_read_the_analytic_field() {
    let start = DateTime::parse("2021-06-01T00:00:00Z").unwrap();
    let plane = LocalTangentPlane::new(80.5, -93.7);
    let (g, info) =
        load_field(&fixture("polar_stereo.nc"), &start, None, None, plane, None).unwrap();
    assert!(
        info.grid
            .as_deref()
            .unwrap()
            .contains("polar_stereographic"),
        "{info:?}"
    );
    let field = |t: f64, z: f64, la: f64, lo: f64| {
        (
            0.1 + 0.01 * t + 0.001 * z + 0.3 * (la - 75.0) - 0.02 * (lo + 30.0),
            -0.05 + 0.002 * z + 0.2 * (la - 75.0) + 0.01 * (lo + 30.0),
        )
    };
    let mut worst = 0.0f64;
    for k in 0..30 {
        let f = |j: usize| ((k * 37 + j * 101) % 199) as f64 / 198.0;
        let (n, e, z, t) = (
            -8000.0 + 16000.0 * f(1),
            -8000.0 + 16000.0 * f(2),
            50.0 * f(3),
            6.0 * 3600.0 * f(4),
        );
        let s = g
            .sample(&Vector3::new(n, e, z), t, &Vector3::zeros())
            .unwrap();
        let (la, lo) = plane.to_geo(n, e);
        let (u, v) = field(t / 3600.0, z, la, lo);
        worst = worst
            .max((s.velocity_ned_mps.y - u).abs())
            .max((s.velocity_ned_mps.x - v).abs());
    }
    assert!(worst < 5e-5, "{worst} m/s");
}

/// A projected grid without 2-D latitude and longitude is still refused, never read as degrees.
#[test]
fn a_projected_grid_without_coordinates_is_refused() {
    let start = DateTime::parse("2000-01-01T00:00:00Z").unwrap();
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let e = load_field(&fixture("projected_km.nc"), &start, None, None, plane, None).unwrap_err();
    assert!(e.reason.contains("projected coordinate"), "{e}");
}

/// The same polar-stereographic grid without its 2-D coordinates: the reader inverts the CF
/// grid mapping itself (`proj4rs`); its positions, hence every value read, are those of the
/// file whose coordinates the fixture script computed (an independent implementation of the
/// projection), to 1e-9 m/s.
#[test]
fn a_grid_mapping_places_a_projected_grid_as_its_2d_coordinates_do() {
    let start = DateTime::parse("2021-06-01T00:00:00Z").unwrap();
    let plane = LocalTangentPlane::new(80.5, -93.7);
    let (a, _) = load_field(&fixture("polar_stereo.nc"), &start, None, None, plane, None).unwrap();
    let (b, info) = load_field(
        &fixture("polar_stereo_xy.nc"),
        &start,
        None,
        None,
        plane,
        None,
    )
    .unwrap();
    let grid = info.grid.unwrap();
    assert!(
        grid.contains("+proj=stere") && grid.contains("computed"),
        "{grid}"
    );
    for k in 0..30 {
        let f = |j: usize| ((k * 37 + j * 101) % 199) as f64 / 198.0;
        let p = Vector3::new(
            -8000.0 + 16000.0 * f(1),
            -8000.0 + 16000.0 * f(2),
            50.0 * f(3),
        );
        let t = 6.0 * 3600.0 * f(4);
        let (sa, sb) = (
            a.sample(&p, t, &Vector3::zeros()).unwrap(),
            b.sample(&p, t, &Vector3::zeros()).unwrap(),
        );
        assert!(
            (sa.velocity_ned_mps - sb.velocity_ned_mps).norm() < 1e-9,
            "{p:?}: {} vs {}",
            sa.velocity_ned_mps,
            sb.velocity_ned_mps
        );
    }
}

/// A file's bytes held in memory (`Source::Memory`, as the Python package hands a dataset
/// over) read exactly as the file: regular, ROMS and polar-stereographic grids, and a member.
#[test]
fn bytes_in_memory_read_as_the_file() {
    use auv_io::current_file::Source;
    use auv_io::curvilinear_file::load_field_member;
    let start = DateTime::parse("2020-01-01T00:00:00Z").unwrap();
    let plane = LocalTangentPlane::new(36.0, -122.0);
    for (file, member) in [
        ("hycom_like.nc", None),
        ("roms_v2.nc", None),
        ("polar_stereo.nc", None),
        ("ensemble_members.nc", Some(2)),
    ] {
        let path = fixture(file);
        let bytes = std::fs::read(&path).unwrap();
        let from_file =
            load_field_member(Source::File(&path), &start, None, None, plane, None, member)
                .unwrap();
        let memory = Source::Memory {
            name: "<memory>",
            bytes: &bytes,
        };
        let from_memory =
            load_field_member(memory, &start, None, None, plane, None, member).unwrap();
        // (Debug text: land is NaN, which is not equal to itself.)
        assert_eq!(
            format!("{:?}", from_file.0),
            format!("{:?}", from_memory.0),
            "{file}"
        );
        assert_eq!(from_file.1.time, from_memory.1.time, "{file}");
        assert_eq!(from_file.1.depth, from_memory.1.depth, "{file}");
    }
    // Errors name the data by its name.
    let e = load_field_member(
        Source::Memory {
            name: "<memory 7>",
            bytes: b"not a NetCDF file",
        },
        &start,
        None,
        None,
        plane,
        None,
        None,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("<memory 7>: cannot read as NetCDF"),
        "{e}"
    );
}
