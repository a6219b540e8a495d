//! Speed of the energy governor (`auv_core::govern`): a tick (the two Kalman updates and the
//! CUSUM, no re-plan due) and a re-plan of a 50 km mission (four legs) in the estimated
//! current. Run: `cargo bench -p auv-energy --bench governor`.

use auv_core::govern::{Governor, Settings};
use auv_core::plan::along::CurrentKind;
use auv_core::plan::optimal::Optimal;
use auv_core::plan::Objective;
use auv_core::telemetry::Sample;
use auv_core::Vector3;
use divan::black_box;
use std::sync::Arc;
#[path = "../../../tests/support/heavy_motors.rs"]
mod heavy_motors;
#[path = "../../../tests/support/missions.rs"]
mod missions;
use missions::cubic_mission;

fn main() {
    divan::main();
}

fn governor(replan_period_s: f64) -> Governor {
    let mission = cubic_mission(CurrentKind::Uniform(Vector3::zeros()), 5e6, 5e5);
    let waypoints = vec![
        [0.0, 0.0],
        [15_000.0, 0.0],
        [15_000.0, 10_000.0],
        [30_000.0, 10_000.0],
        [30_000.0, 25_000.0],
    ];
    Governor::new(
        mission,
        Arc::new(Optimal),
        Objective::MinEnergy { deadline_s: None },
        waypoints,
        5.0,
        Settings {
            replan_period_s,
            publish_period_s: f64::INFINITY,
            ..Settings::default()
        },
    )
}

fn sample(k: usize) -> Sample {
    let t = k as f64 * 0.2;
    Sample {
        t_s: t,
        position_ned_m: Some([1.1 * t, 0.0]),
        velocity_ned_mps: Some([1.1, -0.05]),
        heading_rad: Some(0.05),
        power_w: Some(44.0 + 0.1 * ((k % 7) as f64)),
        mission_seq: Some(1),
        armed: Some(true),
        ..Sample::default()
    }
}

/// One tick with no re-plan due (the first tick, which plans, is outside the timing).
#[divan::bench]
fn tick(bencher: divan::Bencher) {
    let mut g = governor(f64::INFINITY);
    let _ = g.tick(&sample(0));
    let mut k = 1;
    bencher.bench_local(|| {
        k += 1;
        black_box(g.tick(black_box(&sample(k))))
    });
}

/// The same tick with the thrust estimator reading a BlueROV2 Heavy's motor outputs (the
/// T200's curve for each of eight motors, the damping balanced) and the power curve learnt.
#[divan::bench]
fn tick_with_thrust_and_learning(bencher: divan::Bencher) {
    let mission = cubic_mission(CurrentKind::Uniform(Vector3::zeros()), 5e6, 5e5);
    let mut g = Governor::new(
        mission,
        Arc::new(Optimal),
        Objective::MinEnergy { deadline_s: None },
        vec![[0.0, 0.0], [15_000.0, 0.0]],
        5.0,
        Settings {
            replan_period_s: f64::INFINITY,
            publish_period_s: f64::INFINITY,
            power_curve: Some(auv_core::estimate::power_curve::Settings::default()),
            ..Settings::default()
        },
    );
    g.set_thrust(heavy_motors::heavy_thrust());
    let with_motors = |k: usize| Sample {
        voltage_v: Some(16.0),
        servo_pwm_us: Some(heavy_motors::FORWARD_PULSES),
        ..sample(k)
    };
    let _ = g.tick(&with_motors(0));
    let mut k = 1;
    bencher.bench_local(|| {
        k += 1;
        black_box(g.tick(black_box(&with_motors(k))))
    });
}

/// A tick that re-plans the 50 km mission in the estimated current.
#[divan::bench]
fn replan_50_km(bencher: divan::Bencher) {
    let mut g = governor(0.0);
    let mut k = 0;
    bencher.bench_local(|| {
        k += 1;
        black_box(g.tick(black_box(&sample(k))))
    });
}
