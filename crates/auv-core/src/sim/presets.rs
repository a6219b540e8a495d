//! The vehicles this project publishes, built in code so that computation and its tests need
//! no files: the BlueROV2 Heavy of von Benzon et al. 2022 (J. Mar. Sci. Eng. 10:1898,
//! Table A1; `docs/vehicle-model.md`) with eight T200 thrusters and a 4S Li-ion battery; and
//! the REMUS 100 torpedo AUV of Fossen (2021, Section 8.4.2) with a 1 kWh battery
//! ([`remus100`]). The preset files of `auv-io` hold the same numbers (a test there keeps them
//! equal).

use super::closed_loop::Vehicle6;
use super::kind::thrusters::Thrusters;
use super::kind::torpedo::{PilotGains, Torpedo};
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
        "remus100" => Some(crate::remus100::Remus100::new().equivalent_params()),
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

/// The REMUS 100's battery: 1 kWh of lithium-ion (Hydroid's REMUS 100 specification), taken
/// as a 7S pack (the 4S curve of [`crate::energy::default_ocv`] times 7/4: 21 V empty, 25.9 V
/// nominal, 29.4 V full), 38.545 A h so that it holds 1.000 kWh, 50 milliohm.
pub fn remus100_battery() -> BatteryParams {
    BatteryParams {
        capacity_ah: REMUS100_CAPACITY_AH,
        internal_resistance_ohm: 0.05,
        ocv_table: vec![
            (0.0, 21.0),
            (0.05, 23.1),
            (0.2, 24.85),
            (0.5, 25.9),
            (0.8, 27.3),
            (0.95, 28.7),
            (1.0, 29.4),
        ],
    }
}

/// The REMUS 100 battery's capacity (A h): 1 kWh over its mean open-circuit voltage.
pub const REMUS100_CAPACITY_AH: f64 = 38.545;

/// Motor and controller efficiency of the REMUS 100 preset (see [`remus100`]).
pub const REMUS100_DRIVE_EFFICIENCY: f64 = 0.9;

/// Hotel load of the REMUS 100 preset (W, see [`remus100`]).
pub const REMUS100_HOTEL_W: f64 = 13.6;

/// The slowest water speed the REMUS 100 preset is flown at (m/s, about 1 knot).
pub const REMUS100_MIN_SPEED_MPS: f64 = 0.5;

/// The REMUS 100 as a torpedo for the closed loop: Fossen's model term by term
/// ([`crate::remus100::Remus100`]), a 1 kWh battery ([`remus100_battery`]), a 90 % drive and a
/// 13.6 W hotel load. The published endurance, about 22 h at about 1.4 m/s cruise on 1 kWh
/// (`docs/vehicle-model.md`), is 45.5 W in all. The drive efficiency is taken as 0.9 (a
/// brushless motor and its controller); the hotel load is then what is left: with it the
/// calibrated closed loop gives 22.0 h at 1.4 m/s from a full battery (`calibrate --vehicle
/// remus100`, then a constant-speed plan). Give a vehicle's own hotel load and efficiency in a
/// vehicle file (`kind = "torpedo"`).
pub fn remus100() -> Vehicle6 {
    let hull = crate::remus100::Remus100::new();
    Vehicle6 {
        model: VehicleModel::new(hull.equivalent_params()).expect("the equivalent model is valid"),
        kind: std::sync::Arc::new(Torpedo {
            hull,
            drive_efficiency: REMUS100_DRIVE_EFFICIENCY,
            min_speed_mps: REMUS100_MIN_SPEED_MPS,
            gains: PilotGains::default(),
        }),
        battery: remus100_battery(),
    }
}
