//! Vehicle parameter files (`docs/vehicle-model.md`, "Vehicle parameter file") and the shipped
//! presets. A vehicle is named either by a preset name or by a path to such a file.

use crate::toml_util::{finite, fixed, parse_toml};
use crate::InputError;
use auv_core::control::allocation::{Allocator, ThrusterGeometry};
use auv_core::energy::{default_ocv, BatteryParams};
use auv_core::sim::closed_loop::Vehicle6;
use auv_core::vehicle::{VehicleModel, VehicleParams};
use auv_core::{Matrix3, Vector3, Vector6};
use serde::Deserialize;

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
    ("remus100", include_str!("../presets/remus100.toml")),
];

/// The vehicle file as written, before any check beyond TOML types.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVehicle {
    name: String,
    kind: Option<String>,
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
    hotel: Option<RawHotel>,
    battery: Option<RawBattery>,
    thrusters: Option<Vec<RawThruster>>,
}

/// A torpedo vehicle file (`kind = "torpedo"`) as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTorpedo {
    name: String,
    #[allow(dead_code)]
    kind: String,
    model: Option<String>,
    min_speed_mps: Option<f64>,
    propulsion: Option<RawPropulsion>,
    hotel: Option<RawHotel>,
    battery: Option<RawBattery>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPropulsion {
    drive_efficiency: f64,
}

/// Only the `kind` key, to choose the file's form.
#[derive(Debug, Deserialize)]
struct KindOnly {
    kind: Option<toml::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHotel {
    power_w: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBattery {
    capacity_ah: f64,
    internal_resistance_ohm: Option<f64>,
    ocv_v: Option<Vec<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawThruster {
    position_m: Vec<f64>,
    direction: Vec<f64>,
    model: Option<String>,
}

/// A vehicle file: the 6-DOF parameters and, when given, what a closed-loop run needs.
#[derive(Clone, Debug)]
pub struct VehicleFile {
    /// Rigid body and hydrodynamics.
    pub params: VehicleParams,
    /// Hotel load `[hotel] power_w` (W).
    pub hotel_w: Option<f64>,
    /// `[battery]`.
    pub battery: Option<BatteryParams>,
    /// `[[thrusters]]`.
    pub thrusters: Option<Vec<ThrusterGeometry>>,
    /// `kind`: the vehicle kind's entry in [`KINDS`] (default `thrusters`).
    pub kind: &'static KindEntry,
    /// A torpedo's own keys (`kind = "torpedo"`).
    pub torpedo: Option<TorpedoSpec>,
    /// Where it came from (for errors).
    pub source: String,
}

/// What a torpedo vehicle file gives beyond the hull model.
#[derive(Clone, Debug, PartialEq)]
pub struct TorpedoSpec {
    /// `model`: the hydrodynamic model (`remus100`, Fossen 2021, Section 8.4.2).
    pub model: String,
    /// `propulsion.drive_efficiency`: motor and controller, battery to shaft, in (0, 1].
    pub drive_efficiency: f64,
    /// `min_speed_mps`: the slowest water speed it is flown at (m/s).
    pub min_speed_mps: f64,
}

pub use auv_core::control::thruster::{t200, T200_CSV};
use auv_core::sim::kind::thrusters::Thrusters;
use auv_core::sim::kind::torpedo::{PilotGains, Torpedo};
use auv_core::sim::kind::VehicleKind;
use auv_core::sim::presets;
use std::sync::Arc;

/// Parses and validates a vehicle file's text; `source_name` is used in errors.
pub fn parse_vehicle(source_name: &str, text: &str) -> Result<VehicleParams, InputError> {
    parse_vehicle_file(source_name, text).map(|v| v.params)
}

/// Parses and validates a vehicle file with its optional tables: a 6-DOF parameter file
/// (`kind = "thrusters"`, the default) or a torpedo file (`kind = "torpedo"`).
pub fn parse_vehicle_file(source_name: &str, text: &str) -> Result<VehicleFile, InputError> {
    let k: KindOnly = parse_toml(source_name, text)?;
    match k.kind {
        Some(toml::Value::String(name)) if name == "torpedo" => {
            return parse_torpedo_file(source_name, text)
        }
        Some(toml::Value::String(_)) | None => {}
        Some(other) => {
            return Err(InputError::key(
                source_name,
                "kind",
                format!("expected a string, got {}", other.type_str()),
            ))
        }
    }
    parse_rigid_body_file(source_name, text)
}

/// `[hotel] power_w`, checked.
fn hotel_of(src: &str, h: Option<&RawHotel>) -> Result<Option<f64>, InputError> {
    match h {
        Some(h) => {
            let v = finite(src, "hotel.power_w", h.power_w)?;
            if v < 0.0 {
                return Err(InputError::key(src, "hotel.power_w", "must be >= 0"));
            }
            Ok(Some(v))
        }
        None => Ok(None),
    }
}

/// `[battery]`, checked; `default_ocv` when it gives no curve.
fn battery_of(
    src: &str,
    b: Option<&RawBattery>,
    default_ocv: fn() -> Vec<(f64, f64)>,
) -> Result<Option<BatteryParams>, InputError> {
    let Some(b) = b else {
        return Ok(None);
    };
    let ocv = match &b.ocv_v {
        None => default_ocv(),
        Some(rows) => rows
            .iter()
            .enumerate()
            .map(|(i, r)| fixed::<2>(src, &format!("battery.ocv_v[{i}]"), r).map(|a| (a[0], a[1])))
            .collect::<Result<Vec<_>, _>>()?,
    };
    let p = BatteryParams {
        capacity_ah: finite(src, "battery.capacity_ah", b.capacity_ah)?,
        internal_resistance_ohm: finite(
            src,
            "battery.internal_resistance_ohm",
            b.internal_resistance_ohm.unwrap_or(0.02),
        )?,
        ocv_table: ocv,
    };
    p.validate()
        .map_err(|e| InputError::key(src, e.key, e.reason))?;
    Ok(Some(p))
}

/// A torpedo vehicle file: the hull model by name, the drive, the slowest speed, hotel and
/// battery (the 7S Li-ion curve of the REMUS 100 when it gives none).
fn parse_torpedo_file(src: &str, text: &str) -> Result<VehicleFile, InputError> {
    let raw: RawTorpedo = parse_toml(src, text)?;
    let model = raw.model.unwrap_or_else(|| "remus100".into());
    if model != "remus100" {
        return Err(InputError::key(
            src,
            "model",
            format!("unknown torpedo model `{model}`: expected remus100"),
        ));
    }
    let hull = auv_core::remus100::Remus100::new();
    let mut params = hull.equivalent_params();
    params.name = raw.name;
    let drive_efficiency = match &raw.propulsion {
        Some(p) => finite(src, "propulsion.drive_efficiency", p.drive_efficiency)?,
        None => presets::REMUS100_DRIVE_EFFICIENCY,
    };
    if !(drive_efficiency > 0.0 && drive_efficiency <= 1.0) {
        return Err(InputError::key(
            src,
            "propulsion.drive_efficiency",
            format!("{drive_efficiency} is outside (0, 1]"),
        ));
    }
    let min_speed_mps = finite(
        src,
        "min_speed_mps",
        raw.min_speed_mps.unwrap_or(presets::REMUS100_MIN_SPEED_MPS),
    )?;
    if !(0.0..=2.0).contains(&min_speed_mps) {
        return Err(InputError::key(
            src,
            "min_speed_mps",
            format!("{min_speed_mps} m/s is outside 0..2 m/s"),
        ));
    }
    Ok(VehicleFile {
        params,
        hotel_w: hotel_of(src, raw.hotel.as_ref())?,
        battery: battery_of(src, raw.battery.as_ref(), || {
            presets::remus100_battery().ocv_table
        })?,
        thrusters: None,
        kind: KINDS
            .iter()
            .find(|k| k.name == "torpedo")
            .expect("the torpedo kind is registered"),
        torpedo: Some(TorpedoSpec {
            model,
            drive_efficiency,
            min_speed_mps,
        }),
        source: src.to_string(),
    })
}

/// A 6-DOF parameter file (`docs/vehicle-model.md`).
fn parse_rigid_body_file(source_name: &str, text: &str) -> Result<VehicleFile, InputError> {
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
    let src = source_name;
    let hotel_w = hotel_of(src, raw.hotel.as_ref())?;
    let battery = battery_of(src, raw.battery.as_ref(), default_ocv)?;
    let thrusters = match &raw.thrusters {
        Some(ts) => {
            let mut out = Vec::with_capacity(ts.len());
            for (i, t) in ts.iter().enumerate() {
                if let Some(m) = &t.model {
                    if m != "t200" {
                        return Err(InputError::key(
                            src,
                            format!("thrusters[{i}].model"),
                            format!("unknown thruster model `{m}` (only t200 has data)"),
                        ));
                    }
                }
                out.push(ThrusterGeometry {
                    position_m: Vector3::from(fixed::<3>(
                        src,
                        &format!("thrusters[{i}].position_m"),
                        &t.position_m,
                    )?),
                    direction: Vector3::from(fixed::<3>(
                        src,
                        &format!("thrusters[{i}].direction"),
                        &t.direction,
                    )?),
                });
            }
            Allocator::new(&out).map_err(|e| InputError::key(src, "thrusters", e.to_string()))?;
            Some(out)
        }
        None => None,
    };
    let kind_name = raw.kind.as_deref().unwrap_or("thrusters");
    let kind = KINDS.iter().find(|k| k.name == kind_name).ok_or_else(|| {
        let names: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
        InputError::key(
            source_name,
            "kind",
            format!(
                "unknown kind `{kind_name}`: expected {}",
                names.join(" or ")
            ),
        )
    })?;
    Ok(VehicleFile {
        params,
        hotel_w,
        battery,
        thrusters,
        kind,
        torpedo: None,
        source: source_name.to_string(),
    })
}

/// A vehicle kind as vehicle files name it: how the closed loop's kind is built from the
/// file (see `auv_core::sim::kind`).
#[derive(Debug)]
pub struct KindEntry {
    /// The `kind` key's value.
    pub name: &'static str,
    /// Builds the kind from the file (its own tables: `[[thrusters]]` for `thrusters`).
    pub build: fn(&VehicleFile) -> Result<Arc<dyn VehicleKind>, InputError>,
    /// The battery when the file has no `[battery]`.
    pub default_battery: fn() -> BatteryParams,
}

/// The vehicle kinds a vehicle file can name: a new kind is one file in
/// `auv_core::sim::kind` and one entry here.
pub const KINDS: &[KindEntry] = &[
    KindEntry {
        name: "thrusters",
        build: thrusters_kind,
        default_battery: BatteryParams::bluerov2,
    },
    KindEntry {
        name: "torpedo",
        build: torpedo_kind,
        default_battery: presets::remus100_battery,
    },
];

/// `kind = "torpedo"`: the hull model, its drive and slowest speed.
fn torpedo_kind(v: &VehicleFile) -> Result<Arc<dyn VehicleKind>, InputError> {
    let t = v.torpedo.as_ref().ok_or_else(|| {
        InputError::key(&v.source, "kind", "a torpedo needs a torpedo vehicle file")
    })?;
    Ok(Arc::new(Torpedo {
        hull: auv_core::remus100::Remus100::new(),
        drive_efficiency: t.drive_efficiency,
        min_speed_mps: t.min_speed_mps,
        gains: PilotGains::default(),
    }))
}

/// `kind = "thrusters"`: the `[[thrusters]]` tables (T200 curves).
fn thrusters_kind(v: &VehicleFile) -> Result<Arc<dyn VehicleKind>, InputError> {
    let th = v.thrusters.as_ref().ok_or_else(|| {
        InputError::key(
            &v.source,
            "thrusters",
            "missing: a closed-loop run needs [[thrusters]] tables",
        )
    })?;
    Ok(Arc::new(Thrusters {
        allocator: Allocator::new(th)
            .map_err(|e| InputError::key(&v.source, "thrusters", e.to_string()))?,
        thruster: t200(),
    }))
}

/// A vehicle file by preset name or path, with its optional tables.
pub fn load_vehicle_file(name_or_path: &str) -> Result<VehicleFile, InputError> {
    if let Some((name, text)) = PRESETS.iter().find(|(n, _)| *n == name_or_path) {
        return parse_vehicle_file(&format!("preset {name}"), text);
    }
    let text = std::fs::read_to_string(name_or_path).map_err(|e| {
        let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        InputError::file(
            name_or_path,
            format!(
                "not a preset ({}) and cannot be read as a vehicle file: {e}",
                names.join(", ")
            ),
        )
    })?;
    parse_vehicle_file(name_or_path, &text)
}

impl VehicleFile {
    /// The energy its battery holds when full (J): the file's `[battery]`, else its kind's.
    pub fn full_energy_j(&self) -> f64 {
        match &self.battery {
            Some(b) => b.full_energy_j(),
            None => (self.kind.default_battery)().full_energy_j(),
        }
    }

    /// The vehicle for a closed-loop run, its kind built by its entry in [`KINDS`] (for
    /// `thrusters`, from the `[[thrusters]]` tables); the battery defaults to the BlueROV2's.
    pub fn vehicle6(&self) -> Result<Vehicle6, InputError> {
        let kind = (self.kind.build)(self)?;
        Ok(Vehicle6 {
            model: VehicleModel::new(self.params.clone())
                .map_err(|e| InputError::key(&self.source, e.key, e.reason))?,
            kind,
            battery: self
                .battery
                .clone()
                .unwrap_or_else(self.kind.default_battery),
        })
    }
}

/// A vehicle by preset name or by file path. Preset names win over files of the same name.
pub fn load_vehicle(name_or_path: &str) -> Result<VehicleParams, InputError> {
    load_vehicle_file(name_or_path).map(|v| v.params)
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
        let e = err_of(&format!("foo_bar = 1\n{GOOD}"));
        assert_eq!(e.key.as_deref(), Some("foo_bar"));
        let e = err_of(&format!("{GOOD}\nfoo_bar = 1\n"));
        // The exact place: the last `[[thrusters]]` table, by index.
        assert_eq!(e.key.as_deref(), Some("thrusters[7].foo_bar"));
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
    fn presets_carry_thrusters_battery_and_hotel() {
        for (name, _) in PRESETS.iter().filter(|(n, _)| n.starts_with("bluerov2")) {
            let v = load_vehicle_file(name).unwrap();
            assert_eq!(v.thrusters.as_ref().unwrap().len(), 8);
            assert_eq!(v.hotel_w, Some(20.0));
            assert_eq!(v.battery.as_ref().unwrap().capacity_ah, 18.0);
            v.vehicle6().unwrap();
        }
        // The T200 at 16 V: 5.25 kgf forward at 23.8 A, 4.07 kgf reverse at 24.3 A.
        let t = t200();
        let (f, r) = t.max_thrust_n(16.0);
        assert!(
            (f / 9.80665 - 5.25).abs() < 0.01 && (r / 9.80665 - 4.07).abs() < 0.01,
            "{f} {r}"
        );
        assert!((t.current_a(f, 16.0) - 23.83).abs() < 0.1);
        assert!((t.current_a(-r, 16.0) - 24.3).abs() < 0.1);
        assert_eq!(t.current_a(0.0, 16.0), 0.0);
    }

    #[test]
    fn bad_tables_name_the_key() {
        let e = err_of(&GOOD.replace("capacity_ah = 18.0", "capacity_ah = -1.0"));
        assert_eq!(e.key.as_deref(), Some("battery.capacity_ah"));
        let e = err_of(&GOOD.replacen("direction = [0.0, 0.0, -1.0]", "direction = [0.0, 0.0]", 1));
        assert_eq!(e.key.as_deref(), Some("thrusters[4].direction"));
        let e = err_of(&GOOD.replacen(
            "position_m = [0.156, 0.111, 0.085]\n",
            "position_m = [0.156, 0.111, 0.085]\nmodel = \"t500\"\n",
            1,
        ));
        assert_eq!(e.key.as_deref(), Some("thrusters[0].model"));
    }

    const REMUS: &str = include_str!("../presets/remus100.toml");

    #[test]
    fn a_torpedo_file_is_checked_key_by_key() {
        let v = parse_vehicle_file("t.toml", REMUS).unwrap();
        assert_eq!(v.kind.name, "torpedo");
        assert!(v.thrusters.is_none());
        let t = v.torpedo.as_ref().unwrap();
        assert_eq!((t.drive_efficiency, t.min_speed_mps), (0.9, 0.5));
        assert_eq!(v.vehicle6().unwrap().kind.name(), "torpedo");
        let bad = |from: &str, to: &str| {
            assert!(REMUS.contains(from), "{from}");
            parse_vehicle_file("t.toml", &REMUS.replace(from, to)).unwrap_err()
        };
        let e = bad("drive_efficiency = 0.9", "drive_efficiency = 1.5");
        assert_eq!(e.key.as_deref(), Some("propulsion.drive_efficiency"));
        let e = bad("min_speed_mps = 0.5", "min_speed_mps = -1");
        assert_eq!(e.key.as_deref(), Some("min_speed_mps"));
        let e = bad("model = \"remus100\"", "model = \"iver3\"");
        assert_eq!(e.key.as_deref(), Some("model"));
        assert!(e.reason.contains("expected remus100"), "{e}");
        let e = bad("capacity_ah = 38.545", "capacity_ah = -2");
        assert_eq!(e.key.as_deref(), Some("battery.capacity_ah"));
        // A rigid-body key has no place in a torpedo file.
        let e = bad("min_speed_mps = 0.5", "min_speed_mps = 0.5\nmass_kg = 30");
        assert_eq!(e.key.as_deref(), Some("mass_kg"));
        let e = bad("kind = \"torpedo\"", "kind = 3");
        assert_eq!(e.key.as_deref(), Some("kind"));
        // Without [battery], the REMUS 100's.
        let start = REMUS.find("[battery]").unwrap();
        let v = parse_vehicle_file("t.toml", &REMUS[..start]).unwrap();
        assert!(v.battery.is_none());
        assert_eq!(v.vehicle6().unwrap().battery, presets::remus100_battery());
    }

    #[test]
    fn unknown_vehicle_lists_presets() {
        let e = load_vehicle("no-such-vehicle").unwrap_err();
        assert!(e.reason.contains("bluerov2-heavy"));
    }

    #[test]
    fn the_kind_is_named_and_checked() {
        let v = parse_vehicle_file("v.toml", GOOD).unwrap();
        assert_eq!(v.kind.name, "thrusters");
        assert_eq!(v.vehicle6().unwrap().kind.name(), "thrusters");
        let t = GOOD.replace("name = ", "kind = \"thrusters\"\nname = ");
        assert_eq!(
            parse_vehicle_file("v.toml", &t).unwrap().kind.name,
            "thrusters"
        );
        let e = err_of(&GOOD.replace("name = ", "kind = \"glider\"\nname = "));
        assert_eq!(e.key.as_deref(), Some("kind"));
        assert!(
            e.reason
                .contains("unknown kind `glider`: expected thrusters"),
            "{e}"
        );
    }
}
