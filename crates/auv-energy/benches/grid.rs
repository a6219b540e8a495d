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

/// `n` eastward and northward values of a field with structure but no meaning (m/s).
fn synthetic(n: usize) -> (Vec<f64>, Vec<f64>) {
    (
        (0..n)
            .map(|k| ((k % 97) as f64 * 0.01).sin() * 0.3)
            .collect(),
        (0..n)
            .map(|k| ((k % 89) as f64 * 0.013).cos() * 0.2)
            .collect(),
    )
}

fn grid() -> GridCurrent {
    let t: Vec<f64> = (0..24).map(|k| k as f64 * 3600.0).collect();
    let z: Vec<f64> = vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0, 30.0, 50.0];
    let lat: Vec<f64> = (0..100).map(|k| 35.5 + 0.01 * k as f64).collect();
    let lon: Vec<f64> = (0..100).map(|k| -122.5 + 0.01 * k as f64).collect();
    let (e, nn) = synthetic(t.len() * z.len() * lat.len() * lon.len());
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

/// A 500 x 500 curvilinear grid, 1 km cells rotated by 30 deg around (36 N, 122 W), 10 fixed
/// levels, 5 daily times: a lookup finds the cell by the bucket index and Newton's method.
fn curvilinear(
    ny: usize,
    nx: usize,
    cell_m: f64,
    terrain_following: bool,
) -> auv_core::current::curvilinear::CurvilinearGrid {
    use auv_core::current::curvilinear::{CurvilinearGrid, Levels};
    let plane = LocalTangentPlane::new(36.0, -122.0);
    let th = 30f64.to_radians();
    let (mut lat, mut lon) = (Vec::with_capacity(ny * nx), Vec::with_capacity(ny * nx));
    for j in 0..ny {
        for i in 0..nx {
            let x = (i as f64 - nx as f64 / 2.0) * cell_m;
            let y = (j as f64 - ny as f64 / 2.0) * cell_m;
            let (la, lo) = plane.to_geo(x * th.sin() + y * th.cos(), x * th.cos() - y * th.sin());
            lat.push(la);
            lon.push(lo);
        }
    }
    let times: Vec<f64> = (0..5).map(|d| d as f64 * 86400.0).collect();
    let z: Vec<f64> = vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0, 30.0, 50.0];
    let (e, nn) = synthetic(times.len() * z.len() * ny * nx);
    let levels = if terrain_following {
        // ROMS-like: 10 levels spread over a sea floor 60 to 140 m deep, varying in space.
        let floor: Vec<f64> = (0..ny * nx)
            .map(|q| 100.0 + 40.0 * ((q % nx) as f64 * 0.05).sin() * ((q / nx) as f64 * 0.07).cos())
            .collect();
        let depth = (0..times.len() * z.len() * ny * nx)
            .map(|k| {
                let (lev, q) = ((k / (ny * nx)) % z.len(), k % (ny * nx));
                floor[q] * (lev as f64 + 0.5) / z.len() as f64
            })
            .collect();
        Levels::Columns {
            levels: z.len(),
            depth_m: depth,
            floor_m: floor,
        }
    } else {
        Levels::Fixed(Axis::new("depth", z).unwrap())
    };
    CurvilinearGrid::new(
        ny,
        nx,
        lat,
        lon,
        Axis::new("time", times).unwrap(),
        levels,
        e,
        nn,
        plane,
    )
    .unwrap()
}

/// 1000 lookups (with the rate along the motion) scattered over a 500 x 500 curvilinear grid.
#[divan::bench(sample_count = 30)]
fn curvilinear_500x500_lookups_1000(bencher: divan::Bencher) {
    let g = curvilinear(500, 500, 1000.0, false);
    let motion = Vector3::new(0.5, 0.2, 0.01);
    bencher.bench_local(|| {
        let mut acc = 0.0;
        for k in 0..1000 {
            let f = |j: usize| ((k * 37 + j * 101) % 997) as f64 / 996.0;
            let p = Vector3::new(
                -150_000.0 + 300_000.0 * f(1),
                -150_000.0 + 300_000.0 * f(2),
                1.0 + 40.0 * f(3),
            );
            let s = g
                .sample(black_box(&p), black_box(150_000.0 * f(4)), &motion)
                .unwrap();
            acc += s.velocity_ned_mps.x + s.rate_ned_mps2.y;
        }
        acc
    });
}

/// The optimal plan of a 200 km geodesic transect at 10 m through a 4 km ROMS-like model
/// (100 x 100 nodes, 10 terrain-following levels over a varying sea floor, daily fields over
/// 4 days), 30 h of battery.
#[divan::bench(sample_count = 10)]
fn plan_200km_on_a_4km_roms_like_model(bencher: divan::Bencher) {
    use auv_core::plan::along::{CurrentKind, PathCurrent};
    use auv_core::plan::optimal::{plan, Settings};
    use auv_core::plan::path::Path;
    use auv_core::plan::power::Cubic;
    use auv_core::plan::{Mission, Mode, Objective};
    use std::sync::Arc;
    let g = curvilinear(100, 100, 4000.0, true);
    let plane = g.plane;
    let (a, b) = (
        plane.to_geo(-70_000.0, -70_000.0),
        plane.to_geo(70_000.0, 70_000.0),
    );
    let m = Mission {
        path: Path::geodesic(plane, vec![[a.0, a.1, 10.0], [b.0, b.1, 10.0]]).unwrap(),
        current: PathCurrent::new(CurrentKind::Field(Arc::new(g))),
        power: Arc::new(Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        }),
        leakage_w: 0.0,
        initial_energy_j: 30.0 * 3600.0 * 60.0,
        final_energy_j: 0.0,
        transient_j: 0.0,
    };
    let s = Settings::default();
    bencher.bench_local(|| {
        plan(&m, Mode::Optimal, Objective::MaxRange, &s)
            .unwrap()
            .outcome
            .range_m
    });
}
