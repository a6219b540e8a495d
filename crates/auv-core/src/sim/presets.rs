//! The vehicles this project publishes, built in code so that computation and its tests need
//! no files: the BlueROV2 Heavy of von Benzon et al. 2022 (J. Mar. Sci. Eng. 10:1898,
//! Table A1; `docs/vehicle-model.md`) with eight T200 thrusters and a 4S Li-ion battery. The
//! preset files of `auv-io` hold the same numbers (a test there keeps them equal).

use super::closed_loop::Vehicle6;
use super::kind::thrusters::Thrusters;
use crate::control::allocation::{Allocator, ThrusterGeometry};
use crate::control::thruster::t200;
use crate::energy::BatteryParams;
use crate::vehicle::{VehicleModel, VehicleParams};
use crate::{Matrix3, Vector3, Vector6};

/// The BlueROV2 Heavy's rigid body and hydrodynamics.
pub fn bluerov2_heavy_params() -> VehicleParams {
    VehicleParams {
        name: "bluerov2-heavy".to_string(),
        mass_kg: 13.5,
        gravity_mps2: 9.81,
        water_density_kgpm3: 1000.0,
        displaced_volume_m3: 0.0134,
        r_g_m: Vector3::zeros(),
        r_b_m: Vector3::new(0.0, 0.0, -0.01),
        inertia_kgm2: Matrix3::from_diagonal(&Vector3::new(0.26, 0.23, 0.37)),
        added_mass: Vector6::from([6.36, 7.12, 18.68, 0.189, 0.135, 0.222]),
        linear_damping: Vector6::from([13.7, 0.0, 33.0, 0.0, 0.8, 0.0]),
        quadratic_damping: Vector6::from([141.0, 217.0, 190.0, 1.19, 0.47, 1.5]),
    }
}

/// The BlueROV2 Heavy as identified by Wu (2018, MEng thesis, Flinders University), the
/// second published set (`docs/vehicle-model.md`).
pub fn bluerov2_heavy_wu2018_params() -> VehicleParams {
    VehicleParams {
        name: "bluerov2-heavy-wu2018".to_string(),
        mass_kg: 11.5,
        gravity_mps2: 9.81,
        water_density_kgpm3: 1000.0,
        displaced_volume_m3: 0.011702344546381244,
        r_g_m: Vector3::new(0.0, 0.0, 0.02),
        r_b_m: Vector3::zeros(),
        inertia_kgm2: Matrix3::from_diagonal(&Vector3::new(0.16, 0.16, 0.16)),
        added_mass: Vector6::from([5.5, 12.7, 14.57, 0.12, 0.12, 0.12]),
        linear_damping: Vector6::from([4.03, 6.22, 5.18, 0.07, 0.07, 0.07]),
        quadratic_damping: Vector6::from([18.18, 21.66, 36.99, 1.55, 1.55, 1.55]),
    }
}

/// The rigid body and hydrodynamics of each published preset, by name.
pub fn params(name: &str) -> Option<VehicleParams> {
    match name {
        "bluerov2-heavy" => Some(bluerov2_heavy_params()),
        "bluerov2-heavy-wu2018" => Some(bluerov2_heavy_wu2018_params()),
        _ => None,
    }
}

/// The BlueROV2 Heavy's eight thrusters: four vectored horizontal, four vertical.
pub fn bluerov2_heavy_thrusters() -> Vec<ThrusterGeometry> {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let t = |p: [f64; 3], d: [f64; 3]| ThrusterGeometry {
        position_m: Vector3::from(p),
        direction: Vector3::from(d),
    };
    vec![
        t([0.156, 0.111, 0.085], [h, -h, 0.0]),
        t([0.156, -0.111, 0.085], [h, h, 0.0]),
        t([-0.156, 0.111, 0.085], [-h, -h, 0.0]),
        t([-0.156, -0.111, 0.085], [-h, h, 0.0]),
        t([0.120, 0.218, 0.0], [0.0, 0.0, -1.0]),
        t([0.120, -0.218, 0.0], [0.0, 0.0, -1.0]),
        t([-0.120, 0.218, 0.0], [0.0, 0.0, -1.0]),
        t([-0.120, -0.218, 0.0], [0.0, 0.0, -1.0]),
    ]
}

/// The BlueROV2 Heavy ready for the closed loop.
pub fn bluerov2_heavy() -> Vehicle6 {
    Vehicle6 {
        model: VehicleModel::new(bluerov2_heavy_params()).expect("published parameters are valid"),
        kind: std::sync::Arc::new(Thrusters {
            allocator: Allocator::new(&bluerov2_heavy_thrusters()).expect("the layout has rank 6"),
            thruster: t200(),
        }),
        battery: BatteryParams::bluerov2(),
    }
}
