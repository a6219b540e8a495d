//! Vehicle parameter files (`vehicle-model.md`, "Vehicle parameter file") and the shipped
//! presets. A vehicle is named either by a preset name or by a path to such a file.

use crate::toml_util::{fixed, parse_toml};
use crate::InputError;
use auv_core::vehicle::VehicleParams;
use auv_core::{Matrix3, Vector3, Vector6};
use serde::Deserialize;
use std::path::Path;

/// Shipped presets: name and file text.
pub const PRESETS: &[(&str, &str)] = &[
    (
        "bluerov2-heavy",
        include_str!("../presets/bluerov2-heavy.toml"),
    ),
    (
        "bluerov2-heavy-wu2018",
        include_str!("../presets/bluerov2-heavy-wu2018.toml"),
    ),
];

/// The vehicle file as written, before any check beyond TOML types.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    name: String,
    mass_kg: f64,
    gravity_mps2: f64,
    water_density_kgpm3: f64,
    displaced_volume_m3: f64,
    r_g_m: Vec<f64>,
    r_b_m: Vec<f64>,
    inertia_kgm2: Vec<f64>,
    added_mass: Vec<f64>,
    linear_damping: Vec<f64>,
    quadratic_damping: Vec<f64>,
}

/// Parses and validates a vehicle file's text; `source_name` is used in errors.
pub fn parse_vehicle(source_name: &str, text: &str) -> Result<VehicleParams, InputError> {
    let raw: RawVehicle = parse_toml(source_name, text)?;
    let inertia = match raw.inertia_kgm2.len() {
        3 => {
            let d = fixed::<3>(source_name, "inertia_kgm2", &raw.inertia_kgm2)?;
            Matrix3::from_diagonal(&Vector3::from(d))
        }
        9 => {
            let m = fixed::<9>(source_name, "inertia_kgm2", &raw.inertia_kgm2)?;
            Matrix3::from_row_slice(&m)
        }
        n => {
            return Err(InputError::key(
                source_name,
                "inertia_kgm2",
                format!("expected 3 numbers (diagonal) or 9 (row-major 3x3), got {n}"),
            ))
        }
    };
    let v6 = |key: &str, v: &[f64]| fixed::<6>(source_name, key, v).map(Vector6::from);
    let v3 = |key: &str, v: &[f64]| fixed::<3>(source_name, key, v).map(Vector3::from);
    let params = VehicleParams {
        name: raw.name,
        mass_kg: raw.mass_kg,
        gravity_mps2: raw.gravity_mps2,
        water_density_kgpm3: raw.water_density_kgpm3,
        displaced_volume_m3: raw.displaced_volume_m3,
        r_g_m: v3("r_g_m", &raw.r_g_m)?,
        r_b_m: v3("r_b_m", &raw.r_b_m)?,
        inertia_kgm2: inertia,
        added_mass: v6("added_mass", &raw.added_mass)?,
        linear_damping: v6("linear_damping", &raw.linear_damping)?,
        quadratic_damping: v6("quadratic_damping", &raw.quadratic_damping)?,
    };
    params
        .validate()
        .map_err(|e| InputError::key(source_name, e.key, e.reason))?;
    Ok(params)
}

/// A vehicle by preset name or by file path. Preset names win over files of the same name.
pub fn load_vehicle(name_or_path: &str) -> Result<VehicleParams, InputError> {
    if let Some((name, text)) = PRESETS.iter().find(|(n, _)| *n == name_or_path) {
        return parse_vehicle(&format!("preset {name}"), text);
    }
    let path = Path::new(name_or_path);
    let text = std::fs::read_to_string(path).map_err(|e| {
        let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        InputError::file(
            name_or_path,
            format!(
                "not a preset ({}) and cannot be read as a vehicle file: {e}",
                names.join(", ")
            ),
        )
    })?;
    parse_vehicle(name_or_path, &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = include_str!("../presets/bluerov2-heavy.toml");

    fn err_of(text: &str) -> InputError {
        parse_vehicle("v.toml", text).unwrap_err()
    }

    #[test]
    fn presets_parse() {
        for (name, _) in PRESETS {
            let p = load_vehicle(name).unwrap();
            assert_eq!(&p.name, name);
        }
        let wu = load_vehicle("bluerov2-heavy-wu2018").unwrap();
        let b = wu.water_density_kgpm3 * wu.gravity_mps2 * wu.displaced_volume_m3;
        assert!((b - 114.8).abs() < 1e-9);
    }

    #[test]
    fn errors_name_the_key() {
        let e = err_of(&GOOD.replace("mass_kg = 13.5", "mass_kg = -13.5"));
        assert_eq!(e.key.as_deref(), Some("mass_kg"));
        let e = err_of(&GOOD.replace("mass_kg = 13.5\n", ""));
        assert_eq!(e.key.as_deref(), Some("mass_kg"));
        assert!(e.reason.contains("missing"));
        let e = err_of(&GOOD.replace("r_g_m = [0.0, 0.0, 0.0]", "r_g_m = [0.0, 0.0]"));
        assert_eq!(e.key.as_deref(), Some("r_g_m"));
        let e = err_of(&GOOD.replace("added_mass = [6.36", "added_mass = [nan"));
        assert_eq!(e.key.as_deref(), Some("added_mass"));
        let e = err_of(&format!("{GOOD}\nfoo_bar = 1\n"));
        assert_eq!(e.key.as_deref(), Some("foo_bar"));
        let e = err_of(&GOOD.replace("mass_kg = 13.5", "mass_kg = \"heavy\""));
        assert_eq!(e.key.as_deref(), Some("mass_kg"));
        let e = err_of(&GOOD.replace(
            "inertia_kgm2 = [0.26, 0.23, 0.37]",
            "inertia_kgm2 = [0.26, 0.1, 0, 0, 0.23, 0, 0, 0, 0.37]",
        ));
        assert_eq!(e.key.as_deref(), Some("inertia_kgm2"));
        assert!(e.reason.contains("symmetric"));
        assert!(e.to_string().starts_with("v.toml: key `inertia_kgm2`"));
    }

    #[test]
    fn unknown_vehicle_lists_presets() {
        let e = load_vehicle("no-such-vehicle").unwrap_err();
        assert!(e.reason.contains("bluerov2-heavy"));
    }
}
