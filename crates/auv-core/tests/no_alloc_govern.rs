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
#[path = "../../../tests/support/heavy_motors.rs"]
mod heavy_motors;
#[path = "../../../tests/support/missions.rs"]
mod missions;
use missions::cubic_mission;

/// A governor that never re-plans or reports after its first tick: 10 km east, no periodic
/// re-plan, no publishing, no change detection (a re-plan follows a change).
fn quiet_governor() -> Governor {
    let mission = cubic_mission(CurrentKind::Uniform(Vector3::zeros()), 2e6, 1e5);
    Governor::new(
        mission,
        Arc::new(Optimal),
        Objective::MaxRange,
        vec![[0.0, 0.0], [10_000.0, 0.0]],
        0.0,
        Settings {
            replan_period_s: f64::INFINITY,
            replan_shift_mps: f64::INFINITY,
            publish_period_s: f64::INFINITY,
            cusum: (2.0, f64::INFINITY),
            ..Settings::default()
        },
    )
}

/// Sample `k` (at 5 Hz) of a vehicle cruising east at 1.1 m/s over ground on 44 W.
fn cruising(k: usize) -> Sample {
    Sample {
        t_s: k as f64 * 0.2,
        position_ned_m: Some([1.1 * k as f64 * 0.2, 0.0]),
        velocity_ned_mps: Some([1.1, 0.02]),
        heading_rad: Some(0.01),
        power_w: Some(44.0),
        consumed_j: Some(k as f64 * 8.8),
        mission_seq: Some(1),
        armed: Some(true),
        ..Sample::default()
    }
}

#[test]
fn a_governor_tick_does_not_allocate() {
    let mut g = quiet_governor();
    let sample = cruising;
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

/// Learning the power curve (steady blocks gathered, the fit refitted every minute, blocks
/// retired from the window) allocates nothing either.
#[test]
fn learning_the_power_curve_does_not_allocate() {
    use auv_core::estimate::power_curve::{PowerCalibrator, Settings as Learn};
    use auv_core::plan::power::Cubic;
    let curve = Cubic {
        hotel_w: 20.0,
        coefficient: 24.0,
        max_speed_mps: 2.0,
    };
    let mut cal = PowerCalibrator::new(
        &curve,
        Learn {
            window_s: 600.0,
            ..Learn::default()
        },
    );
    let sample = |k: usize| {
        let t = k as f64 * 0.5;
        // Disarmed for a minute, then legs of five minutes on alternating headings.
        let armed = t >= 60.0;
        let yaw = if (t / 300.0) as usize % 2 == 0 {
            0.3
        } else {
            2.0
        };
        let (u, c) = (if armed { 1.0 } else { 0.0 }, [0.1, -0.05]);
        Sample {
            t_s: t,
            velocity_ned_mps: Some([u * f64::cos(yaw) + c[0], u * f64::sin(yaw) + c[1]]),
            heading_rad: Some(yaw),
            power_w: Some(30.0 + 30.0 * u),
            mission_seq: Some((t / 300.0) as u16),
            armed: Some(armed),
            ..Sample::default()
        }
    };
    let before = allocations();
    let mut refits = 0;
    for k in 0..14_400 {
        if cal.update(&sample(k), 0.0, &curve) {
            refits += 1;
        }
    }
    assert_eq!(
        allocations() - before,
        0,
        "learning the power curve allocated"
    );
    assert!(
        refits > 80 && cal.fit().blocks > 80,
        "{refits} {:?}",
        cal.fit()
    );
}

/// The thrust estimator on the motor outputs (the T200's curve, the frame's geometry, the
/// damping balanced) in the governor's tick allocates nothing either.
#[test]
fn the_thrust_estimator_in_a_tick_does_not_allocate() {
    let mut g = quiet_governor();
    g.set_thrust(heavy_motors::heavy_thrust());
    let sample = |k: usize| Sample {
        voltage_v: Some(16.0),
        servo_pwm_us: Some(heavy_motors::FORWARD_PULSES),
        ..cruising(k)
    };
    let first = g.tick(&sample(0)).unwrap();
    assert!(first.thrust_water_speed_mps.unwrap() > 0.3, "{first:?}");
    let before = allocations();
    for k in 1..5000 {
        assert!(g.tick(&sample(k)).is_none());
    }
    assert_eq!(
        allocations() - before,
        0,
        "the thrust estimator's ticks allocated"
    );
}
