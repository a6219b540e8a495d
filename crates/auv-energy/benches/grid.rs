//! Speed of gridded-current lookups: quadrilinear interpolation with its time derivative
//! along the motion, on a HYCOM-sized regional grid (24 times, 10 depths, 100 x 100
//! horizontal, uniform spacing). Run: `cargo bench -p auv-energy --bench grid`.

use auv_core::current::grid::{Axis, GridCurrent, LocalTangentPlane};
use auv_core::current::CurrentField;
use auv_core::Vector3;
use divan::black_box;

fn main() {
    divan::main();
}

fn grid() -> GridCurrent {
    let t: Vec<f64> = (0..24).map(|k| k as f64 * 3600.0).collect();
    let z: Vec<f64> = vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0, 30.0, 50.0];
    let lat: Vec<f64> = (0..100).map(|k| 35.5 + 0.01 * k as f64).collect();
    let lon: Vec<f64> = (0..100).map(|k| -122.5 + 0.01 * k as f64).collect();
    let n = t.len() * z.len() * lat.len() * lon.len();
    let e: Vec<f64> = (0..n)
        .map(|k| ((k % 97) as f64 * 0.01).sin() * 0.3)
        .collect();
    let nn: Vec<f64> = (0..n)
        .map(|k| ((k % 89) as f64 * 0.013).cos() * 0.2)
        .collect();
    GridCurrent::new(
        Axis::new("time", t).unwrap(),
        Axis::new("depth", z).unwrap(),
        Axis::new("lat", lat).unwrap(),
        Axis::new("lon", lon).unwrap(),
        e,
        nn,
        None,
        LocalTangentPlane::new(36.0, -122.0),
    )
    .unwrap()
}

/// 1000 lookups along a diagonal through the grid, in time as well.
#[divan::bench]
fn lookups_1000(bencher: divan::Bencher) {
    let g = grid();
    let motion = Vector3::new(0.5, 0.2, 0.01);
    bencher.bench_local(|| {
        let mut acc = 0.0;
        for k in 0..1000 {
            let f = k as f64 / 1000.0;
            let p = Vector3::new(
                -40_000.0 + 80_000.0 * f,
                -30_000.0 + 60_000.0 * f,
                1.0 + 40.0 * f,
            );
            let s = g
                .sample(black_box(&p), black_box(80_000.0 * f), &motion)
                .unwrap();
            acc += s.velocity_ned_mps.x + s.rate_ned_mps2.y;
        }
        acc
    });
}
