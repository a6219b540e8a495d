//! Speed of the 6-DOF model: one derivative evaluation and one RK4 step of the
//! `bluerov2-heavy` preset in a uniform current, and one derivative of the REMUS 100 (heading
//! 0.7 rad as the ROV, and heading south-west, where its sines and cosines take a reduction by
//! a multiple of pi/2). Run:
//! `cargo bench -p auv-energy --bench dynamics`. The derivatives run 10 000 calls per sample:
//! divan's default (100) leaves a call of 30 ns within its timer's overhead.

use auv_core::current::Uniform;
use auv_core::integrate::{rk4_step, Dynamics};
use auv_core::sim::Plant;
use auv_core::vehicle::VehicleModel;
use auv_core::{Vector12, Vector3, Vector6};
use divan::black_box;

fn main() {
    divan::main();
}

fn plant_and_state(model: &VehicleModel) -> (Plant<'_, Uniform>, Vector12) {
    let plant = Plant::new(
        model,
        Uniform::new(Vector3::new(0.2, 0.1, 0.0)),
        Vector6::new(30.0, 5.0, -2.0, 0.0, 0.0, 0.3),
    );
    let x = Vector12::from_column_slice(&[
        3.0, 1.0, 0.5, 0.01, 0.02, 0.7, 0.6, 0.1, -0.02, 0.01, -0.03, 0.3,
    ]);
    (plant, x)
}

/// One derivative from scratch: the attitude's three sines and cosines computed (what the
/// RK4 stages after the first find), as the REMUS 100's derivative below always does. What
/// this benchmark measured when the plant kept nothing between calls (commit 21b700d, which
/// `yardstick.sh` runs beside it).
#[divan::bench(sample_size = 10_000)]
fn derivative(bencher: divan::Bencher) {
    let model = VehicleModel::new(auv_io::load_vehicle("bluerov2-heavy").unwrap()).unwrap();
    let (plant, x) = plant_and_state(&model);
    bencher.bench_local(|| {
        let fresh = Plant::new(&model, plant.current, plant.tau);
        fresh.derivative(black_box(1.0), black_box(&x)).unwrap()
    });
}

/// One derivative at an attitude whose sines and cosines the plant kept from its last call
/// (what a closed-loop step's first stage finds): no trigonometry.
#[divan::bench(sample_size = 10_000)]
fn derivative_kept_attitude(bencher: divan::Bencher) {
    let model = VehicleModel::new(auv_io::load_vehicle("bluerov2-heavy").unwrap()).unwrap();
    let (plant, x) = plant_and_state(&model);
    bencher.bench_local(|| plant.derivative(black_box(1.0), black_box(&x)).unwrap());
}

#[divan::bench]
fn rk4_step_6dof(bencher: divan::Bencher) {
    let model = VehicleModel::new(auv_io::load_vehicle("bluerov2-heavy").unwrap()).unwrap();
    let (plant, x0) = plant_and_state(&model);
    bencher.bench_local(|| {
        let mut x = black_box(x0);
        rk4_step(&plant, black_box(1.0), &mut x, 0.01).unwrap();
        x
    });
}

/// The REMUS 100 (Fossen 2021, 8.4.2) in a 0.3 m/s current, turning and climbing: one
/// derivative of its 15 states (pose, velocity, rudder, stern planes, propeller).
fn remus_state() -> auv_core::remus100::Vector15 {
    auv_core::remus100::Vector15::from_column_slice(&[
        3.0, 1.0, 10.0, 0.02, 0.05, 0.7, 1.6, 0.05, -0.02, 0.01, -0.02, 0.05, 0.08, -0.05, 1200.0,
    ])
}

/// One REMUS 100 derivative at [`remus_state`] turned to heading `psi_rad`.
fn bench_remus100(bencher: divan::Bencher, psi_rad: f64) {
    use auv_core::remus100::{Actuators, HorizontalCurrent, Remus100, Remus100Plant};
    let model = Remus100::new();
    let plant = Remus100Plant::new(
        &model,
        Actuators {
            rudder_rad: 0.087,
            stern_rad: -0.05,
            propeller_rpm: 1200.0,
        },
        HorizontalCurrent {
            speed_mps: 0.3,
            direction_rad: 1.0,
        },
    );
    let mut x = remus_state();
    x[5] = psi_rad;
    bencher.bench_local(|| plant.derivative(black_box(1.0), black_box(&x)).unwrap());
}

/// Heading 0.7 rad, as the ROV's above.
#[divan::bench(sample_size = 10_000)]
fn derivative_remus100(bencher: divan::Bencher) {
    bench_remus100(bencher, 0.7);
}

/// Heading south-west (2.4 rad): outside the +-45 degrees where the sines and cosines need no
/// reduction by a multiple of pi/2.
#[divan::bench(sample_size = 10_000)]
fn derivative_remus100_heading_sw(bencher: divan::Bencher) {
    bench_remus100(bencher, 2.4);
}
