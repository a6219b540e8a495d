//! The governor on synthetic telemetry: the water speed from the power, damaged samples left
//! out of the filter, a reversal of the current detected.

use super::*;
use crate::plan::power::Cubic;

fn governor() -> Governor {
    let mission = Mission {
        path: Path::straight(1.0).unwrap(),
        current: PathCurrent::new(CurrentKind::Uniform(Vector3::zeros())),
        power: Arc::new(Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        }),
        leakage_w: 0.0,
        initial_energy_j: 2e6,
        final_energy_j: 1e5,
        transient_j: 0.0,
    };
    Governor::new(
        mission,
        Arc::new(Optimal),
        Objective::MaxRange,
        vec![[0.0, 0.0], [5000.0, 5000.0], [10_000.0, 0.0]],
        0.0,
        Settings::default(),
    )
}

#[test]
fn the_power_gives_back_the_water_speed() {
    let p = Cubic {
        hotel_w: 20.0,
        coefficient: 24.0,
        max_speed_mps: 2.0,
    };
    for u in [0.3, 1.0, 1.7] {
        let w = p.power_w(u);
        assert!((water_speed_for_power(&p, w) - u).abs() < 1e-9);
    }
    assert_eq!(water_speed_for_power(&p, 5.0), 0.0);
    assert_eq!(water_speed_for_power(&p, 1e6), 2.0);
}

/// A damaged velocity now and then (5 m/s off), a heading and a power that are not
/// numbers: left out, the estimate stays on the current and no change is detected.
#[test]
fn outliers_and_non_numbers_stay_out_of_the_filter() {
    let mut g = governor();
    let c = [0.2, 0.1];
    let yaw: f64 = 0.785;
    let mut changes = 0;
    let mut last = None;
    for k in 0..2000 {
        let t = k as f64 * 0.5;
        let mut v = [yaw.cos() + c[0], yaw.sin() + c[1]];
        if k % 97 == 50 {
            v = [5.0, -4.0];
        }
        let s = Sample {
            t_s: t,
            position_ned_m: Some([t * v[0], t * v[1]]),
            velocity_ned_mps: Some(v),
            heading_rad: Some(if k == 700 { f64::NAN } else { yaw }),
            power_w: Some(if k == 900 { f64::NAN } else { 44.0 }),
            mission_seq: Some(1),
            armed: Some(true),
            ..Sample::default()
        };
        if let Some(r) = g.tick(&s) {
            changes += usize::from(r.change_detected);
            last = Some(r);
        }
    }
    let r = last.unwrap();
    let e = r.current_ned_mps;
    assert!(
        (e[0] - 0.2).abs() < 0.01 && (e[1] - 0.1).abs() < 0.01,
        "{e:?}"
    );
    assert!(r.energy_left_j.is_finite());
    assert_eq!(changes, 0);
    assert_eq!(g.outliers(), 2000 / 97 + 1);
}

/// Flying north-east then south-east at 1 m/s through the water in a current that
/// reverses half-way: the estimate converges on each, the reversal is detected.
#[test]
fn the_estimate_follows_the_current_and_a_reversal_is_detected() {
    let mut g = governor();
    let mut p = [0.0, 0.0];
    let mut changes = Vec::new();
    let mut last = None;
    for k in 0..4000 {
        let t = k as f64 * 0.5;
        let c = if t < 1000.0 { [0.2, 0.1] } else { [-0.2, -0.1] };
        let yaw: f64 = if t < 1400.0 { 0.785 } else { 2.356 };
        let (u, h) = (1.0, [yaw.cos(), yaw.sin()]);
        let v = [u * h[0] + c[0], u * h[1] + c[1]];
        let s = Sample {
            t_s: t,
            position_ned_m: Some(p),
            velocity_ned_mps: Some(v),
            heading_rad: Some(yaw),
            power_w: Some(20.0 + 24.0 * u * u * u),
            mission_seq: Some(if t < 1400.0 { 1 } else { 2 }),
            armed: Some(true),
            ..Sample::default()
        };
        p = [p[0] + 0.5 * v[0], p[1] + 0.5 * v[1]];
        if let Some(r) = g.tick(&s) {
            if r.change_detected {
                changes.push(t);
            }
            if (t - 990.0).abs() < 1e-9 {
                let e = r.current_ned_mps;
                assert!(
                    (e[0] - 0.2).abs() < 0.01 && (e[1] - 0.1).abs() < 0.01,
                    "{e:?}"
                );
                assert!(r.planned_speed_mps.is_some() && r.energy_home_j.is_finite());
            }
            last = Some(r);
        }
    }
    assert!(
        changes.iter().any(|t| *t >= 1000.0 && *t < 1030.0),
        "{changes:?}"
    );
    let e = last.unwrap().current_ned_mps;
    assert!(
        (e[0] + 0.2).abs() < 0.01 && (e[1] + 0.1).abs() < 0.01,
        "{e:?}"
    );
}
