//! `[power]`: the electrical power against water speed that the planner uses, and the hotel
//! load. Either given (`P = hotel_w + propulsion_coefficient u^3` up to `max_speed_mps`, the
//! paper's eq. 24; or a measured `table`, total power against speed) or, for a scenario with a
//! `[vehicle]` and neither, calibrated from the 6-DOF closed loop (never while parsing: see
//! [`super::ScenarioFile::resolve`]).

use super::{non_negative, positive, resolve};
use crate::vehicle_file::VehicleFile;
use crate::InputError;
use auv_core::plan::power::{Capped, Cubic, PowerModel, Table};
use auv_core::sim::calibrate::Calibration;
use serde::Deserialize;
use std::path::Path as FsPath;
use std::sync::Arc;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPower {
    hotel_w: Option<f64>,
    propulsion_coefficient: Option<f64>,
    table: Option<String>,
    max_speed_mps: Option<f64>,
}

/// Where the power curve comes from.
pub(crate) enum PowerSpec {
    /// Given in the file.
    Given(Arc<dyn PowerModel>),
    /// To be calibrated from the vehicle, capped at `max_speed_mps` if given.
    Calibrate { max_speed_mps: Option<f64> },
}

/// The hotel load, and what it is checked against once the curve is known.
pub(crate) struct Hotel {
    /// `power.hotel_w`, else the vehicle's `[hotel]`, else 20 W.
    pub load_w: f64,
    given: Option<f64>,
    vehicle: Option<f64>,
    table_given: bool,
}

impl Hotel {
    pub(crate) fn parse(
        src: &str,
        raw: Option<&RawPower>,
        vehicle: Option<&VehicleFile>,
    ) -> Result<Self, InputError> {
        let given = match raw.and_then(|p| p.hotel_w) {
            Some(h) => Some(non_negative(src, "power.hotel_w", h)?),
            None => None,
        };
        let vehicle = vehicle.and_then(|v| v.hotel_w);
        let table_given = raw.is_some_and(|p| p.table.is_some());
        if !table_given
            && raw.is_some_and(|p| p.propulsion_coefficient.is_some())
            && given.is_none()
        {
            return Err(InputError::key(
                src,
                "power.hotel_w",
                "missing: the hotel load p_ns of P = hotel + c u^3 is needed with propulsion_coefficient",
            ));
        }
        Ok(Self {
            load_w: given.or(vehicle).unwrap_or(20.0),
            given,
            vehicle,
            table_given,
        })
    }

    /// The hotel load the simulation draws, checked against the curve: a measured table is
    /// total power, so at rest it holds the hotel load (and, for a calibrated ROV, the
    /// thrusters holding station); `hotel_w` beside it is the non-propulsive part, at most the
    /// table's power at rest, and without it the table's power at rest is taken.
    pub(crate) fn resolve(&self, src: &str, power: &dyn PowerModel) -> Result<f64, InputError> {
        if !self.table_given {
            return Ok(self.load_w);
        }
        let p0 = power.hotel_w();
        match self.given.or(self.vehicle) {
            Some(h) if h > p0 * (1.0 + 1e-9) + 1e-9 => Err(InputError::key(
                src,
                if self.given.is_some() { "power.hotel_w" } else { "vehicle" },
                format!(
                    "the hotel load {h} W is more than the table's power at rest {p0} W (the table is total power, hotel included)"
                ),
            )),
            Some(h) => Ok(h),
            None => Ok(p0),
        }
    }
}

/// The power curve of `[power]`, or the calibration it is to come from.
pub(crate) fn parse_power(
    src: &str,
    raw: Option<&RawPower>,
    vehicle: Option<&VehicleFile>,
    hotel_w: f64,
    dir: &FsPath,
) -> Result<PowerSpec, InputError> {
    let curve_given = raw.is_some_and(|p| p.propulsion_coefficient.is_some() || p.table.is_some());
    if curve_given {
        let p = raw.expect("a curve was given");
        return parse_given_power(src, p, hotel_w, dir).map(PowerSpec::Given);
    }
    let Some(v) = vehicle else {
        return Err(InputError::key(
            src,
            if raw.is_some() { "power.propulsion_coefficient" } else { "power" },
            "missing: give propulsion_coefficient (with max_speed_mps) or table, or a [vehicle] to calibrate",
        ));
    };
    // The vehicle must be one the closed loop can fly.
    v.vehicle6()
        .map_err(|e| InputError::key(src, "vehicle", e.to_string()))?;
    let max_speed_mps = match raw.and_then(|p| p.max_speed_mps) {
        Some(m) => Some(positive(src, "power.max_speed_mps", m)?),
        None => None,
    };
    Ok(PowerSpec::Calibrate { max_speed_mps })
}

/// The calibration's table as the power curve, capped at `max_speed_mps` when that is lower
/// than the fastest speed the vehicle sustained.
pub(crate) fn from_calibration(
    src: &str,
    cal: &Calibration,
    max_speed_mps: Option<f64>,
) -> Result<Arc<dyn PowerModel>, InputError> {
    let rows: Vec<(f64, f64)> = cal
        .points
        .iter()
        .map(|p| (p.speed_mps, p.power_w))
        .collect();
    let table = Table::new(&rows)
        .map_err(|e| InputError::key(src, "vehicle", format!("calibration failed: {e}")))?;
    Ok(match max_speed_mps {
        Some(m) if m < table.max_speed_mps() => Arc::new(Capped {
            inner: table,
            max_speed_mps: m,
        }),
        _ => Arc::new(table),
    })
}

fn parse_given_power(
    src: &str,
    p: &RawPower,
    hotel: f64,
    dir: &FsPath,
) -> Result<Arc<dyn PowerModel>, InputError> {
    match (p.propulsion_coefficient, &p.table) {
        (Some(_), Some(_)) => Err(InputError::key(
            src,
            "power.table",
            "give either propulsion_coefficient or table, not both",
        )),
        (Some(c), None) => {
            let c = positive(src, "power.propulsion_coefficient", c)?;
            let Some(max) = p.max_speed_mps else {
                return Err(InputError::key(
                    src,
                    "power.max_speed_mps",
                    "missing: the fastest speed through the water is needed with propulsion_coefficient",
                ));
            };
            let max = positive(src, "power.max_speed_mps", max)?;
            Ok(Arc::new(Cubic {
                hotel_w: hotel,
                coefficient: c,
                max_speed_mps: max,
            }))
        }
        (None, Some(t)) => {
            let file = resolve(dir, t);
            let table = crate::power_table::load_power_table(&file)
                .map_err(|e| InputError::key(src, "power.table", e.to_string()))?;
            match p.max_speed_mps {
                None => Ok(Arc::new(table)),
                Some(m) => {
                    let m = positive(src, "power.max_speed_mps", m)?;
                    if m > table.max_speed_mps() {
                        return Err(InputError::key(
                            src,
                            "power.max_speed_mps",
                            format!(
                                "{m} m/s is beyond the table's last speed {} m/s",
                                table.max_speed_mps()
                            ),
                        ));
                    }
                    Ok(Arc::new(Capped {
                        inner: table,
                        max_speed_mps: m,
                    }))
                }
            }
        }
        (None, None) => unreachable!("checked by the caller"),
    }
}
