//! Speed of route planning (issue: a 200 km route on a 1/12 degree grid with 48 hourly fields
//! in under 5 s, memory under 1 GB): a synthetic eddy field (a drifting streamfunction, up to
//! 0.6 m/s, eddies of about 60 km) on a regional 1/12 degree grid of 4 x 5 degrees, 48 hourly
//! fields, one level; a 200 km route across it, least time at 1.5 m/s and least energy by a deadline of 46 h.
//! Run: `cargo bench -p auv-energy --bench route`.

use auv_core::current::grid::{Axis, GridCurrent, LocalTangentPlane};
use auv_core::plan::along::{CurrentKind, PathCurrent};
use auv_core::plan::path::Path;
use auv_core::plan::power::Cubic;
use auv_core::plan::route::{route, RouteObjective, RouteProblem, RouteSettings};
use auv_core::plan::Mission;
use std::sync::Arc;

fn main() {
    divan::main();
}

/// 48 hourly fields of drifting eddies on 1/12 degree cells over 34-38 N, 126-121 W.
fn eddies() -> GridCurrent {
    let t: Vec<f64> = (0..48).map(|k| k as f64 * 3600.0).collect();
    let lat: Vec<f64> = (0..=48).map(|k| 34.0 + k as f64 / 12.0).collect();
    let lon: Vec<f64> = (0..=60).map(|k| -126.0 + k as f64 / 12.0).collect();
    let (mut e, mut n) = (Vec::new(), Vec::new());
    let k = 2.0 * std::f64::consts::PI / 120_000.0;
    for (it, tt) in t.iter().enumerate() {
        let _ = it;
        let drift = 0.1 * tt; // eddies drifting west at 0.1 m/s
        for la in &lat {
            for lo in &lon {
                let y = (lo + 124.0) * 90_000.0 + drift; // east (m), roughly
                let x = (la - 36.0) * 111_000.0; // north (m)
                                                 // psi = A sin(k x) sin(k y): u_north = -dpsi/dy, v_east = dpsi/dx
                let a = 0.6 / k;
                n.push(-a * k * (k * x).sin() * (k * y).cos());
                e.push(a * k * (k * x).cos() * (k * y).sin());
            }
        }
    }
    GridCurrent::new(
        Axis::new("time", t).unwrap(),
        Axis::new("depth", vec![0.0]).unwrap(),
        Axis::new("lat", lat).unwrap(),
        Axis::new("lon", lon).unwrap(),
        e,
        n,
        None,
        LocalTangentPlane::new(36.0, -124.2),
    )
    .unwrap()
}

fn problem(objective: RouteObjective) -> RouteProblem {
    let plane = LocalTangentPlane::new(36.0, -124.2);
    let (n1, e1) = plane.to_ned(36.0, -121.98); // about 200 km east
    RouteProblem {
        mission: Mission {
            path: Path::straight(1.0).unwrap(),
            current: PathCurrent::new(CurrentKind::Field(Arc::new(eddies()))),
            power: Arc::new(Cubic {
                hotel_w: 20.0,
                coefficient: 24.0,
                max_speed_mps: 2.0,
            }),
            leakage_w: 0.0,
            initial_energy_j: 1e9,
            final_energy_j: 0.0,
            transient_j: 0.0,
        },
        from_ned_m: [0.0, 0.0],
        to_ned_m: [n1, e1],
        depth_m: 0.0,
        plane: Some(plane),
        objective,
        region: None,
        avoid: vec![],
    }
}

/// The least time at 1.5 m/s through the water, 200 km.
#[divan::bench(sample_count = 5)]
fn min_time_200_km(bencher: divan::Bencher) {
    let p = problem(RouteObjective::MinTime {
        water_speed_mps: 1.5,
    });
    bencher.bench_local(|| route(&p, &RouteSettings::default()).unwrap());
}

/// The least energy, speed free, 200 km, arriving within the forecast (46 h).
#[divan::bench(sample_count = 5)]
fn min_energy_by_deadline_200_km(bencher: divan::Bencher) {
    let p = problem(RouteObjective::MinEnergy {
        deadline_s: Some(46.0 * 3600.0),
    });
    bencher.bench_local(|| route(&p, &RouteSettings::default()).unwrap());
}
