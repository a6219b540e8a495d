//! The REMUS 100 against the reference trajectory of Fossen's own model
//! (`tests/data/remus100_turn-climb.csv` at the repository root: PythonVehicleSimulator's `remus100.py`, commit
//! c717e073d7a8, its derivative integrated by DOP853 at rtol 2.2e-14): rudder 5 deg, stern
//! planes -3 deg, 1200 rpm, from 1.5 m/s at 10 m, for 60 s. RK4 at dt = 0.01 s of the same
//! model is within about 1e-7 of it; a term wrong anywhere shows far above the tolerance.

use auv_core::integrate::rk4_step;
use auv_core::remus100::{Actuators, HorizontalCurrent, Remus100, Remus100Plant, Vector15};

fn reference() -> Vec<Vec<f64>> {
    include_str!("../../../tests/data/remus100_turn-climb.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn remus100_follows_the_reference_implementation() {
    let model = Remus100::new();
    let plant = Remus100Plant::new(
        &model,
        Actuators {
            rudder_rad: 5f64.to_radians(),
            stern_rad: (-3f64).to_radians(),
            propeller_rpm: 1200.0,
        },
        HorizontalCurrent::default(),
    );
    let rows = reference();
    let mut x = Vector15::zeros();
    x[2] = 10.0;
    x[6] = 1.5;
    x[14] = 1200.0;
    let dt = 0.01;
    let mut worst = [0.0f64; 17];
    for (k, row) in rows.iter().enumerate() {
        if k > 0 {
            for j in 0..10 {
                rk4_step(&plant, (k - 1) as f64 * 0.1 + j as f64 * dt, &mut x, dt).unwrap();
            }
        }
        for i in 0..15 {
            // The propeller in rpm: relative to its size.
            let scale = if i == 14 { 1200.0 } else { 1.0 };
            worst[i] = worst[i].max((x[i] - row[i + 1]).abs() / scale);
        }
        let nu = auv_core::Vector6::from_fn(|i, _| x[6 + i]);
        let a = Actuators {
            rudder_rad: x[12],
            stern_rad: x[13],
            propeller_rpm: x[14],
        };
        let p = model.shaft_power_w(&nu, &a);
        worst[15] = worst[15].max((p - row[16]).abs() / row[16].abs().max(1.0));
    }
    let names = [
        "x",
        "y",
        "z",
        "phi",
        "theta",
        "psi",
        "u",
        "v",
        "w",
        "p",
        "q",
        "r",
        "delta_r",
        "delta_s",
        "n",
        "shaft_power",
    ];
    for (i, n) in names.iter().enumerate() {
        // 1e-6 m, 1e-7 rad for the angles, 1e-6 m/s (rad/s), 1e-6 of the propeller's speed
        // and of the shaft power.
        let tol = if (3..6).contains(&i) { 1e-7 } else { 1e-6 };
        assert!(
            worst[i] < tol,
            "{n}: off by {:.3e} (rows: {})",
            worst[i],
            rows.len()
        );
    }
}

/// The derivative itself against Fossen's `remus100.dynamics` at 60 random states
/// (`tests/data/remus100_derivatives.csv`: one Euler step of length 1 s of the reference code,
/// commit c717e073d7a8, so the step is the derivative): currents of any direction, reverse
/// and beyond-limit propeller speeds, fins beyond their limits, roll, pitch and yaw rates.
/// The actuators' next value is the saturated state plus the rate, as the reference steps it.
#[test]
fn remus100_derivative_matches_the_reference_at_random_states() {
    let model = Remus100::new();
    let rows: Vec<Vec<f64>> = include_str!("../../../tests/data/remus100_derivatives.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 60);
    let sat = |x: f64, m: f64| if x.abs() >= m { m.copysign(x) } else { x };
    for (k, r) in rows.iter().enumerate() {
        let current = HorizontalCurrent {
            speed_mps: r[0],
            direction_rad: r[1],
        };
        let eta = auv_core::Vector6::from([0.0, 0.0, 10.0, r[2], r[3], r[4]]);
        let nu = auv_core::Vector6::from_fn(|i, _| r[5 + i]);
        let a = Actuators {
            rudder_rad: r[11],
            stern_rad: r[12],
            propeller_rpm: r[13],
        };
        let cmd = Actuators {
            rudder_rad: r[14],
            stern_rad: r[15],
            propeller_rpm: r[16],
        };
        let (nu_dot, rate) = model.acceleration(&eta, &nu, &a, &cmd, &current);
        for i in 0..6 {
            let want = r[17 + i];
            assert!(
                (nu_dot[i] - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "state {k}, nu_dot[{i}]: {} vs {want}",
                nu_dot[i]
            );
        }
        let fin = 15f64.to_radians();
        let next = [
            sat(a.rudder_rad, fin) + rate.rudder_rad,
            sat(a.stern_rad, fin) + rate.stern_rad,
            sat(a.propeller_rpm, 1525.0) + rate.propeller_rpm,
        ];
        for i in 0..3 {
            let want = r[23 + i];
            assert!(
                (next[i] - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "state {k}, actuator {i}: {} vs {want}",
                next[i]
            );
        }
    }
}
