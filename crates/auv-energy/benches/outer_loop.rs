//! Speed of the outer loop (the paper's Fig. 4): one estimator tick (three estimators, the
//! Kalman filter, the CUSUM test, the paper's speed) and a re-plan of a 50 km remaining path.
//! Run: `cargo bench -p auv-energy --bench outer_loop`.

use auv_core::current::{Alternating, Constituent, Tidal};
use auv_core::plan::along::CurrentKind;
use auv_core::plan::path::Path;
use auv_core::plan::{Mission, Mode, Objective};
use auv_core::sim::closed_loop::{Observation, SpeedSchedule};
use auv_core::sim::outer_loop::{EstimatorSettings, OuterLoop};
use auv_core::{Vector3, Vector6};

fn main() {
    divan::main();
}

#[path = "../../../tests/support/missions.rs"]
mod missions;

fn mission(kind: CurrentKind) -> Mission {
    Mission {
        path: Path::straight(60_000.0).unwrap(),
        transient_j: 5e4,
        ..missions::cubic_mission(kind, 2.5e6, 0.0)
    }
}

fn optimizer(kind: CurrentKind, mode: Mode, settings: EstimatorSettings) -> OuterLoop {
    let v = auv_io::load_vehicle_file("bluerov2-heavy")
        .unwrap()
        .vehicle6()
        .unwrap();
    OuterLoop::new(
        v,
        mission(kind),
        mode.planner(),
        Objective::MaxRange,
        20.0,
        settings,
    )
}

#[divan::bench]
fn estimator_tick(bencher: divan::Bencher) {
    // Every observation is a full update (rate 50 Hz at a 50 Hz control loop).
    let settings = EstimatorSettings {
        rate_hz: 50.0,
        quiet_s: 0.0,
        ..EstimatorSettings::default()
    };
    let mut opt = optimizer(
        CurrentKind::Uniform(Vector3::new(0.2, 0.0, 0.0)),
        Mode::Paper,
        settings,
    );
    let mut nu = Vector6::zeros();
    nu[0] = 0.6;
    let mut tau = Vector6::zeros();
    tau[0] = 30.0;
    let mut k = 0usize;
    bencher.bench_local(|| {
        k += 1;
        opt.observe(&Observation {
            t_s: k as f64 * 0.02,
            dt_s: 0.02,
            s_ref_m: 0.0,
            ref_accel_mps2: 0.0,
            ref_heading_rate_rad_s: 0.0,
            tangent: Vector3::x(),
            eta: Vector6::zeros(),
            nu,
            tau,
            battery_v: 15.8,
            battery_a: 12.0,
            dvl_water_body: Some(Vector3::new(0.4, 0.0, 0.0)),
        });
    });
}

#[divan::bench(sample_count = 20)]
fn replan_50km_reversing(bencher: divan::Bencher) {
    let kind = CurrentKind::Alternating(Alternating {
        velocities_ned_mps: vec![Vector3::new(0.2, 0.0, 0.0), Vector3::new(-0.2, 0.0, 0.0)],
        period_s: 21600.0,
    });
    let mut opt = optimizer(kind, Mode::Optimal, EstimatorSettings::default());
    bencher.bench_local(|| opt.replan(10_000.0, 3600.0));
}

#[divan::bench(sample_count = 20)]
fn replan_50km_tidal(bencher: divan::Bencher) {
    let kind = CurrentKind::Tidal(Tidal {
        mean_ned_mps: Vector3::new(0.02, 0.0, 0.0),
        constituents: vec![Constituent {
            period_s: 44714.0,
            amplitude_ned_mps: Vector3::new(0.3, 0.05, 0.0),
            phase_rad: 0.0,
        }],
    });
    let mut opt = optimizer(kind, Mode::Optimal, EstimatorSettings::default());
    bencher.bench_local(|| opt.replan(10_000.0, 3600.0));
}
