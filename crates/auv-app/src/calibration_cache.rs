//! Calibrations kept on disk: a scenario whose `[vehicle]` has no power curve is calibrated by
//! about 36 closed-loop runs (see [`auv_core::sim::calibrate`]); the result depends only on
//! the vehicle, the hotel load, the calibration settings and the program, so it is stored
//! under a hash of all four and read back the next time (a second `plan` of a vehicle
//! scenario takes milliseconds instead of most of a second).
//!
//! The directory is `$AUV_ENERGY_CACHE_DIR`, else `$XDG_CACHE_HOME/auv-energy`, else
//! `$HOME/.cache/auv-energy`; `AUV_ENERGY_CACHE_DIR=off` turns the cache off. The program's
//! identity is its executable's size and modification time, so a rebuilt or upgraded program
//! never reads another's calibration. The cache is best effort: a file that cannot be read,
//! parsed or written is ignored (the calibration is run).

use auv_core::sim::calibrate::{calibrate, Calibration, CalibrationPoint, CalibrationSettings};
use auv_core::sim::closed_loop::Vehicle6;
use auv_io::vehicle_file::VehicleFile;
use auv_io::InputError;
use std::path::PathBuf;

/// The cache directory, or `None` when it is off or no place is known.
pub fn cache_dir() -> Option<PathBuf> {
    match std::env::var_os("AUV_ENERGY_CACHE_DIR") {
        Some(d) if d == "off" || d.is_empty() => None,
        Some(d) => Some(PathBuf::from(d)),
        None => std::env::var_os("XDG_CACHE_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|d| d.join("auv-energy")),
    }
}

/// FNV-1a, 64 bits: a stable hash (the same on every run and machine).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The key of a calibration: the vehicle, the hotel load, the settings and the program.
pub fn key(vehicle: &VehicleFile, hotel_w: f64, settings: &CalibrationSettings) -> String {
    let program = std::env::current_exe()
        .and_then(std::fs::metadata)
        .map(|m| format!("{} {:?}", m.len(), m.modified().ok()))
        .unwrap_or_default();
    let text = format!(
        "{} | {program} | {} | {:?} | {:?} | {:?} | {:?} | {:?} | {settings:?}",
        env!("CARGO_PKG_VERSION"),
        vehicle.kind.name,
        vehicle.params,
        vehicle.battery,
        vehicle.thrusters,
        vehicle.torpedo,
        hotel_w.to_bits()
    );
    format!("{:016x}", fnv1a(text.as_bytes()))
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Stored {
    points: Vec<(f64, f64)>,
    max_speed_mps: f64,
    fit_hotel_w: f64,
    fit_coefficient: f64,
    fit_rms_w: f64,
    fit_max_relative: f64,
    #[serde(default)]
    min_speed_mps: f64,
}

impl From<&Calibration> for Stored {
    fn from(c: &Calibration) -> Self {
        Self {
            points: c.points.iter().map(|p| (p.speed_mps, p.power_w)).collect(),
            max_speed_mps: c.max_speed_mps,
            fit_hotel_w: c.fit_hotel_w,
            fit_coefficient: c.fit_coefficient,
            fit_rms_w: c.fit_rms_w,
            fit_max_relative: c.fit_max_relative,
            min_speed_mps: c.min_speed_mps,
        }
    }
}

impl From<Stored> for Calibration {
    fn from(s: Stored) -> Self {
        Self {
            points: s
                .points
                .into_iter()
                .map(|(speed_mps, power_w)| CalibrationPoint { speed_mps, power_w })
                .collect(),
            max_speed_mps: s.max_speed_mps,
            fit_hotel_w: s.fit_hotel_w,
            fit_coefficient: s.fit_coefficient,
            fit_rms_w: s.fit_rms_w,
            fit_max_relative: s.fit_max_relative,
            min_speed_mps: s.min_speed_mps,
        }
    }
}

/// The calibration of `v6` (built from `vehicle`) at `hotel_w`: from the cache when it holds
/// it, else run and stored.
pub fn calibrate_cached(
    vehicle: &VehicleFile,
    v6: &Vehicle6,
    hotel_w: f64,
    settings: &CalibrationSettings,
) -> Calibration {
    let Some(dir) = cache_dir() else {
        return calibrate(v6, hotel_w, settings);
    };
    let file = dir.join(format!(
        "calibration-{}.json",
        key(vehicle, hotel_w, settings)
    ));
    if let Some(c) = std::fs::read(&file)
        .ok()
        .and_then(|b| serde_json::from_slice::<Stored>(&b).ok())
    {
        return c.into();
    }
    let c = calibrate(v6, hotel_w, settings);
    if std::fs::create_dir_all(&dir).is_ok() {
        if let Ok(text) = serde_json::to_vec(&Stored::from(&c)) {
            let _ = auv_io::output::write_atomic(&file, text);
        }
    }
    c
}

/// The calibration of `vehicle` at `hotel_w` with the default settings, cached on disk: what
/// a command passes to [`auv_io::scenario::ScenarioFile::resolve`]. A vehicle the closed loop
/// cannot fly is refused naming the key `vehicle`.
pub fn calibrate_vehicle(vehicle: &VehicleFile, hotel_w: f64) -> Result<Calibration, InputError> {
    let v6 = vehicle
        .vehicle6()
        .map_err(|e| InputError::key(&vehicle.source, "vehicle", e.to_string()))?;
    Ok(calibrate_cached(
        vehicle,
        &v6,
        hotel_w,
        &CalibrationSettings::default(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stored_calibration_reads_back_exactly() {
        let c = Calibration {
            points: vec![
                CalibrationPoint {
                    speed_mps: 0.0,
                    power_w: 22.00978136563377,
                },
                CalibrationPoint {
                    speed_mps: 0.1 + 0.2,
                    power_w: 1.0 / 3.0,
                },
            ],
            max_speed_mps: 0.83,
            min_speed_mps: 0.25,
            fit_hotel_w: 18.1,
            fit_coefficient: 2938.575,
            fit_rms_w: 8.9,
            fit_max_relative: 0.25,
        };
        let text = serde_json::to_vec(&Stored::from(&c)).unwrap();
        let back: Calibration = serde_json::from_slice::<Stored>(&text).unwrap().into();
        assert_eq!(back, c);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    /// Every number reads back to the same bits (serde_json's `float_roundtrip`: without it
    /// some read back one unit in the last place off, and a cached calibration planned
    /// differently from a fresh one).
    #[test]
    fn stored_numbers_read_back_to_the_bit() {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let points: Vec<CalibrationPoint> = (0..20_000)
            .map(|_| {
                x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                let a = (x >> 11) as f64 / (1u64 << 53) as f64;
                CalibrationPoint {
                    speed_mps: 3.0 * a,
                    power_w: 20.0 + 1.0e4 * a * a * a,
                }
            })
            .collect();
        let c = Calibration {
            points,
            max_speed_mps: 2.0,
            min_speed_mps: 0.0,
            fit_hotel_w: 20.0,
            fit_coefficient: 24.0,
            fit_rms_w: 0.0,
            fit_max_relative: 0.0,
        };
        let text = serde_json::to_vec(&Stored::from(&c)).unwrap();
        let back: Calibration = serde_json::from_slice::<Stored>(&text).unwrap().into();
        for (a, b) in back.points.iter().zip(&c.points) {
            assert_eq!(a.speed_mps.to_bits(), b.speed_mps.to_bits());
            assert_eq!(a.power_w.to_bits(), b.power_w.to_bits());
        }
    }
}
