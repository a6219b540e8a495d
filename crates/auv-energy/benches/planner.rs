//! Speed of the energy planner. Run: `cargo bench -p auv-energy --bench planner`.
//!
//! - the closed-form optimum (along-path current, Cardano) and the 1-D optimum with a cross
//!   current (bisection);
//! - the optimal planner on a 50 km zig-zag path (the current's direction relative to the path
//!   changes leg by leg) under a two-constituent tide, 24 h of battery, at default resolution;
//! - the optimal planner on the case study's reversing current.

use auv_core::current::{Alternating, Constituent, Tidal};
use auv_core::plan::along::{CurrentKind, PathCurrent};
use auv_core::plan::best_speed::{along_current_speed, best_speed, PathComponents};
use auv_core::plan::optimal::{plan, Settings};
use auv_core::plan::path::Path;
use auv_core::plan::power::Cubic;
use auv_core::plan::{Mission, Mode, Objective};
use auv_core::Vector3;
use divan::black_box;
use std::sync::Arc;

fn main() {
    divan::main();
}

const POWER: Cubic = Cubic {
    hotel_w: 20.0,
    coefficient: 24.0,
    max_speed_mps: 2.0,
};

#[divan::bench]
fn closed_form_optimum() -> f64 {
    along_current_speed(black_box(20.0), black_box(24.0), black_box(-0.2))
}

#[divan::bench]
fn cross_current_optimum() -> f64 {
    let c = PathComponents {
        along_mps: black_box(-0.2),
        cross_mps: black_box(0.15),
    };
    best_speed(&POWER, 0.0, c).unwrap().water_speed_mps
}

fn tidal_zigzag() -> Mission {
    // 10 legs of 5 km, alternating 30 deg either side of north.
    let mut pts = vec![Vector3::zeros()];
    for k in 0..10 {
        let a = if k % 2 == 0 { 1.0 } else { -1.0 } * std::f64::consts::FRAC_PI_6;
        let last = pts[pts.len() - 1];
        pts.push(last + Vector3::new(a.cos(), a.sin(), 0.0) * 5000.0);
    }
    Mission {
        path: Path::new(pts).unwrap(),
        current: PathCurrent::new(CurrentKind::Tidal(Tidal {
            mean_ned_mps: Vector3::new(0.03, 0.01, 0.0),
            constituents: vec![
                Constituent {
                    period_s: 44714.0,
                    amplitude_ned_mps: Vector3::new(0.35, 0.1, 0.0),
                    phase_rad: 0.3,
                },
                Constituent {
                    period_s: 43200.0,
                    amplitude_ned_mps: Vector3::new(0.1, 0.05, 0.0),
                    phase_rad: 1.1,
                },
            ],
        })),
        power: Arc::new(POWER),
        leakage_w: 0.5,
        initial_energy_j: 24.0 * 3600.0 * 30.0,
        final_energy_j: 0.0,
        transient_j: 5e3,
    }
}

#[divan::bench(sample_count = 20)]
fn optimal_50km_tidal(bencher: divan::Bencher) {
    let m = tidal_zigzag();
    let s = Settings::default();
    bencher.bench_local(|| {
        plan(&m, Mode::Optimal, Objective::MaxRange, &s)
            .unwrap()
            .outcome
            .range_m
    });
}

#[divan::bench(sample_count = 20)]
fn optimal_case_study_reversing(bencher: divan::Bencher) {
    let m = Mission {
        path: Path::straight(1e6).unwrap(),
        current: PathCurrent::new(CurrentKind::Alternating(Alternating {
            velocities_ned_mps: vec![Vector3::new(0.2, 0.0, 0.0), Vector3::new(-0.2, 0.0, 0.0)],
            period_s: 21600.0,
        })),
        power: Arc::new(POWER),
        leakage_w: 0.0,
        initial_energy_j: 1.728e6,
        final_energy_j: 0.0,
        transient_j: 5e4,
    };
    let s = Settings::default();
    bencher.bench_local(|| {
        plan(&m, Mode::Optimal, Objective::MaxRange, &s)
            .unwrap()
            .outcome
            .range_m
    });
}
