//! Physics properties of the 6-DOF model on both shipped presets.

use auv_core::current::Uniform;
use auv_core::integrate::{rk4_step, StepError};
use auv_core::sim::{run_open_loop, split_state, Plant, PlantError, Timing};
use auv_core::vehicle::{VehicleModel, VehicleParams};
use auv_core::{Vector12, Vector3, Vector6};
use proptest::prelude::*;

fn preset(name: &str) -> VehicleParams {
    auv_core::sim::presets::params(name).unwrap()
}

/// The preset with weight equal to buoyancy and the centre of buoyancy at the centre of
/// gravity: no restoring forces at all.
fn neutral(name: &str) -> VehicleModel {
    let mut p = preset(name);
    p.displaced_volume_m3 = p.mass_kg / p.water_density_kgpm3;
    p.r_b_m = p.r_g_m;
    VehicleModel::new(p).unwrap()
}

fn state(eta: [f64; 6], nu: [f64; 6]) -> Vector12 {
    let mut x = Vector12::zeros();
    x.fixed_rows_mut::<6>(0).copy_from(&Vector6::from(eta));
    x.fixed_rows_mut::<6>(6).copy_from(&Vector6::from(nu));
    x
}

const PRESETS: [&str; 2] = ["bluerov2-heavy", "bluerov2-heavy-wu2018"];

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..ProptestConfig::default()
    })]

    /// Without thrust, current or restoring forces, kinetic energy 1/2 nu^T M nu never
    /// increases (Coriolis does no work, damping only dissipates). Tolerance: 1e-10 J per
    /// step for the RK4 truncation error.
    #[test]
    fn kinetic_energy_never_increases(
        which in 0usize..2,
        nu in prop::array::uniform6(-1.0f64..1.0),
        angles in prop::array::uniform3(-0.5f64..0.5),
    ) {
        let model = neutral(PRESETS[which]);
        let plant = Plant::new(&model, Uniform::still(), Vector6::zeros());
        let mut x = state([0.0, 0.0, 0.0, angles[0], angles[1], angles[2]], nu);
        let mut ke = model.kinetic_energy_j(&split_state(&x).1);
        for k in 0..2000 {
            rk4_step(&plant, k as f64 * 0.01, &mut x, 0.01).unwrap();
            let next = model.kinetic_energy_j(&split_state(&x).1);
            prop_assert!(next <= ke + 1e-10, "step {k}: {next} > {ke}");
            ke = next;
        }
    }

    /// With zero thrust in a uniform current the vehicle ends up drifting with the water:
    /// the relative velocity decays to zero. Axes with only quadratic damping decay
    /// algebraically, |v_r| ~ m / (Dq t) (about 3e-5 m/s after 3000 s for the sway of
    /// `bluerov2-heavy`, 1.3e-4 rad/s for its roll and yaw rates), so the bounds are 1e-4 m/s
    /// and 5e-4 rad/s at 3000 s.
    #[test]
    fn vehicle_drifts_with_the_water(
        which in 0usize..2,
        vc in prop::array::uniform2(-0.5f64..0.5),
        psi in -3.0f64..3.0,
    ) {
        let model = neutral(PRESETS[which]);
        let vc = Vector3::new(vc[0], vc[1], 0.0);
        let plant = Plant::new(&model, Uniform::new(vc), Vector6::zeros());
        let x0 = state([0.0, 0.0, 5.0, 0.0, 0.0, psi], [0.0; 6]);
        let x = run_open_loop(&plant, x0, Timing::new(0.05, 10.0, 3000.0).unwrap(), |_, _| {}).unwrap();
        let (eta, nu) = split_state(&x);
        let e = auv_core::frames::EulerTrig::new(eta[3], eta[4], eta[5]);
        let r = auv_core::frames::rotation_body_to_ned(&e);
        let ground = r * Vector3::new(nu[0], nu[1], nu[2]);
        prop_assert!((ground - vc).norm() < 1e-4, "ground {ground} vs current {vc}");
        prop_assert!(Vector3::new(nu[3], nu[4], nu[5]).norm() < 5e-4);
    }
}

/// Under constant surge thrust X the steady surge speed solves X = Dl u + Dq u^2.
#[test]
fn steady_surge_speed_balances_drag() {
    for name in PRESETS {
        // With the centre of gravity at the origin surge decouples from pitch (otherwise a
        // thrust at the origin would also pitch the vehicle). Equal added mass on the linear
        // axes removes the Munk moment, which otherwise makes straight surge unstable in pitch
        // and lets round-off in W - B grow into a tumble.
        let mut p = preset(name);
        p.displaced_volume_m3 = p.mass_kg / p.water_density_kgpm3;
        p.r_g_m = Vector3::zeros();
        p.r_b_m = Vector3::new(0.0, 0.0, -0.02);
        p.added_mass[1] = p.added_mass[0];
        p.added_mass[2] = p.added_mass[0];
        let model = VehicleModel::new(p.clone()).unwrap();
        for x_n in [5.0, 30.0, 80.0] {
            let plant = Plant::new(
                &model,
                Uniform::still(),
                Vector6::new(x_n, 0.0, 0.0, 0.0, 0.0, 0.0),
            );
            let x = run_open_loop(
                &plant,
                Vector12::zeros(),
                Timing::new(0.01, 1.0, 200.0).unwrap(),
                |_, _| {},
            )
            .unwrap();
            let (dl, dq) = (p.linear_damping[0], p.quadratic_damping[0]);
            let u_expected = (-dl + (dl * dl + 4.0 * dq * x_n).sqrt()) / (2.0 * dq);
            let u = x[6];
            assert!(
                (u - u_expected).abs() < 1e-9,
                "{name} X = {x_n}: u = {u}, expected {u_expected}"
            );
        }
    }
}

/// The Euler singularity is reported as an error, never as NaN.
#[test]
fn pitching_through_ninety_degrees_is_an_error() {
    let model = VehicleModel::new(preset("bluerov2-heavy")).unwrap();
    let plant = Plant::new(
        &model,
        Uniform::still(),
        Vector6::new(0.0, 0.0, 0.0, 0.0, 20.0, 0.0),
    );
    let x0 = state([0.0; 6], [0.0, 0.0, 0.0, 0.0, 3.0, 0.0]);
    let mut last = Vector12::zeros();
    let err = run_open_loop(
        &plant,
        x0,
        Timing::new(0.01, 0.01, 10.0).unwrap(),
        |_, x| last = *x,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            StepError::Model {
                source: PlantError::Euler(_),
                ..
            }
        ),
        "{err:?}"
    );
    assert!(last.iter().all(|v| v.is_finite()));
    assert!(last[4].abs() < std::f64::consts::FRAC_PI_2);
}

/// A step far too large for the dynamics is a non-finite-state error, never NaN output.
#[test]
fn huge_step_diverges_into_an_error() {
    let model = VehicleModel::new(preset("bluerov2-heavy")).unwrap();
    let plant = Plant::new(
        &model,
        Uniform::still(),
        Vector6::new(100.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    );
    let err = run_open_loop(
        &plant,
        Vector12::zeros(),
        Timing::new(50.0, 50.0, 5000.0).unwrap(),
        |_, x| assert!(x.iter().all(|v| v.is_finite())),
    )
    .unwrap_err();
    assert!(matches!(
        err,
        StepError::NonFinite { .. } | StepError::Model { .. }
    ));
}
