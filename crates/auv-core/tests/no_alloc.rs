//! Per-step code never allocates: a counting global allocator watches RK4 steps of the
//! 6-DOF plant in each shipped current field.

use auv_core::current::{Alternating, Constituent, CurrentField, Tidal, Uniform};
use auv_core::integrate::rk4_step;
use auv_core::sim::Plant;
use auv_core::vehicle::VehicleModel;
use auv_core::{Vector12, Vector3, Vector6};
#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

fn model() -> VehicleModel {
    VehicleModel::new(auv_core::sim::presets::bluerov2_heavy_params()).unwrap()
}

fn steps_allocate<C: CurrentField>(model: &VehicleModel, current: C) -> usize {
    let plant = Plant::new(model, current, Vector6::new(30.0, 5.0, -2.0, 0.0, 0.0, 0.3));
    let mut x = Vector12::zeros();
    rk4_step(&plant, 0.0, &mut x, 0.01).unwrap(); // warm-up
    let before = allocations();
    for k in 1..1000 {
        rk4_step(&plant, k as f64 * 0.01, &mut x, 0.01).unwrap();
    }
    allocations() - before
}

#[test]
fn rk4_steps_do_not_allocate() {
    let m = model();
    assert_eq!(
        steps_allocate(&m, Uniform::new(Vector3::new(0.2, 0.1, 0.0))),
        0
    );
    let alt = Alternating {
        velocities_ned_mps: vec![Vector3::new(0.2, 0.0, 0.0), Vector3::new(-0.2, 0.0, 0.0)],
        period_s: 3.0,
    };
    assert_eq!(steps_allocate(&m, &alt), 0);
    let tide = Tidal {
        mean_ned_mps: Vector3::new(0.05, 0.0, 0.0),
        constituents: vec![Constituent {
            period_s: 44714.0,
            amplitude_ned_mps: Vector3::new(0.3, 0.1, 0.0),
            phase_rad: 0.0,
        }],
    };
    assert_eq!(steps_allocate(&m, &tide), 0);
}
