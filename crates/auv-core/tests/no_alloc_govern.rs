//! The energy governor's per-sample work (the power estimator, the two Kalman updates, the
//! CUSUM, the energy count) does not allocate when no re-plan or report is due: a counting
//! global allocator watches its ticks.

use auv_core::govern::{Governor, Settings};
use auv_core::plan::along::CurrentKind;
use auv_core::plan::optimal::Optimal;
use auv_core::plan::Objective;
use auv_core::telemetry::Sample;
use auv_core::Vector3;
use std::sync::Arc;
#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;
#[path = "../../../tests/support/missions.rs"]
mod missions;
use missions::cubic_mission;

#[test]
fn a_governor_tick_does_not_allocate() {
    let mission = cubic_mission(CurrentKind::Uniform(Vector3::zeros()), 2e6, 1e5);
    let mut g = Governor::new(
        mission,
        Arc::new(Optimal),
        Objective::MaxRange,
        vec![[0.0, 0.0], [10_000.0, 0.0]],
        0.0,
        Settings {
            replan_period_s: f64::INFINITY,
            replan_shift_mps: f64::INFINITY,
            publish_period_s: f64::INFINITY,
            // No change detection either in this run: a re-plan follows a change.
            cusum: (2.0, f64::INFINITY),
            ..Settings::default()
        },
    );
    let sample = |k: usize| Sample {
        t_s: k as f64 * 0.2,
        position_ned_m: Some([1.1 * k as f64 * 0.2, 0.0]),
        velocity_ned_mps: Some([1.1, 0.02]),
        heading_rad: Some(0.01),
        power_w: Some(44.0),
        consumed_j: Some(k as f64 * 8.8),
        mission_seq: Some(1),
        armed: Some(true),
        ..Sample::default()
    };
    // The first tick plans (and allocates); the rest must not.
    assert!(g.tick(&sample(0)).is_some());
    let before = allocations();
    let mut reports = 0;
    for k in 1..5000 {
        if g.tick(&sample(k)).is_some() {
            reports += 1;
        }
    }
    assert_eq!(reports, 0);
    assert_eq!(allocations() - before, 0, "the governor's ticks allocated");
}
