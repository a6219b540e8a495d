//! Bounds on every physical input: values no real mission reaches, so that a typo (`1e30`
//! for `1e3`) or a number beyond what `f64` arithmetic can carry through a plan (an energy of
//! `1e308` in which a 50 kJ transient vanishes) is rejected as bad input, naming the key,
//! instead of printing NaN or a plan that is not one.
//!
//! The quantity of a key is read off its unit suffix (the project's naming rule: `_j`,
//! `_w`, `_mps`, ...), with the water's velocity (`velocity`, `amplitude`, `mean` in the
//! key) bounded tighter than a vehicle's speed. [`LIMITS`] is the table `docs/validation.md` prints.

use crate::InputError;

/// The bound of one kind of quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// What it bounds.
    pub quantity: &'static str,
    /// How a key is recognized.
    pub keys: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Largest magnitude accepted.
    pub max_abs: f64,
    /// Why that bound.
    pub why: &'static str,
}

/// Every bound, in the order a key is matched against them (the first that matches).
pub const LIMITS: &[Limit] = &[
    Limit {
        quantity: "water velocity (current)",
        keys: "`*velocit*_mps`, `*amplitude*_mps`, `*mean*_mps`, NetCDF/CSV velocities",
        unit: "m/s",
        max_abs: 10.0,
        why: "the fastest ocean currents (tidal races) are about 5 m/s",
    },
    Limit {
        quantity: "speed",
        keys: "`*_mps`",
        unit: "m/s",
        max_abs: 20.0,
        why: "faster than any underwater vehicle",
    },
    Limit {
        quantity: "energy",
        keys: "`*_j`",
        unit: "J",
        max_abs: 1e10,
        why: "2.8 MWh; the largest AUV batteries hold about 0.3 GJ",
    },
    Limit {
        quantity: "power",
        keys: "`*_w`",
        unit: "W",
        max_abs: 1e5,
        why: "100 kW, above any AUV's total draw",
    },
    Limit {
        quantity: "distance, position, length",
        keys: "`*_m`, waypoints",
        unit: "m",
        max_abs: 2e7,
        why: "half the Earth's circumference",
    },
    Limit {
        quantity: "time, period, duration",
        keys: "`*_s`",
        unit: "s",
        max_abs: 1e9,
        why: "about 32 years",
    },
    Limit {
        quantity: "rate, frequency",
        keys: "`*_hz`, `*_rad_s`",
        unit: "Hz, rad/s",
        max_abs: 1e4,
        why: "far above any control loop's",
    },
    Limit {
        quantity: "angle",
        keys: "`*_deg`",
        unit: "deg",
        max_abs: 1e4,
        why: "many turns",
    },
    Limit {
        quantity: "propulsion coefficient c",
        keys: "`propulsion_coefficient`",
        unit: "W/(m/s)^3",
        max_abs: 1e7,
        why: "a vehicle that draws 10 MW at 1 m/s",
    },
    Limit {
        quantity: "controller gains",
        keys: "`controller.kp`, `kv`, `ki`",
        unit: "1/s^2, 1/s, 1/s^3",
        max_abs: 1e6,
        why: "bandwidths of a kilohertz and beyond",
    },
    Limit {
        quantity: "battery voltage, current, charge, resistance",
        keys: "`*_v`, `*_a`, `*_ah`, `*_ohm`",
        unit: "V, A, Ah, ohm",
        max_abs: 1e5,
        why: "beyond any vehicle's battery",
    },
    Limit {
        quantity: "mass",
        keys: "`*mass*`, `*_kg`",
        unit: "kg",
        max_abs: 1e6,
        why: "a thousand tonnes",
    },
    Limit {
        quantity: "any other number",
        keys: "everything else",
        unit: "",
        max_abs: 1e9,
        why: "keeps every product of two inputs finite",
    },
];

/// Most integration steps a run (`simulate`, `open-loop`) takes unless told `--allow-large`
/// (minutes of computing).
pub const MAX_RUN_STEPS: f64 = 1e9;

/// Most output rows a run writes unless told `--allow-large` (gigabytes of CSV).
pub const MAX_RUN_ROWS: f64 = 1e7;

/// The bound that applies to `key`.
pub fn limit_for(key: &str) -> &'static Limit {
    // The last path element, without indices: `current.stretches[1].velocity_ned_mps`.
    let leaf = key.rsplit('.').next().unwrap_or(key);
    let leaf = leaf.split('[').next().unwrap_or(leaf);
    let find = |q: &str| LIMITS.iter().find(|l| l.quantity == q).expect("listed");
    let ends = |s: &str| leaf.ends_with(s);
    if ends("_mps")
        && ["velocit", "amplitude", "mean"]
            .iter()
            .any(|w| leaf.contains(w))
    {
        find("water velocity (current)")
    } else if ends("_mps") {
        find("speed")
    } else if ends("_j") {
        find("energy")
    } else if ends("_w") {
        find("power")
    } else if ends("_m") || leaf.contains("waypoints") || leaf.contains("position") {
        find("distance, position, length")
    } else if ends("_s") && !ends("_rad_s") {
        find("time, period, duration")
    } else if ends("_hz") || ends("_rad_s") {
        find("rate, frequency")
    } else if ends("_deg") {
        find("angle")
    } else if leaf == "propulsion_coefficient" {
        find("propulsion coefficient c")
    } else if key.starts_with("controller.") && ["kp", "kv", "ki"].contains(&leaf) {
        find("controller gains")
    } else if ends("_v") || ends("_a") || ends("_ah") || ends("_ohm") {
        find("battery voltage, current, charge, resistance")
    } else if leaf.contains("mass") || ends("_kg") {
        find("mass")
    } else {
        find("any other number")
    }
}

/// Checks that `v` is a finite number within the bound of `key`.
///
/// ```
/// use auv_io::limits::check;
/// assert_eq!(check("s.toml", "power.hotel_w", 20.0).unwrap(), 20.0);
/// let e = check("s.toml", "power.hotel_w", 1e308).unwrap_err();
/// assert_eq!(e.key.as_deref(), Some("power.hotel_w"));
/// assert!(check("s.toml", "current.velocity_ned_mps", 11.0).is_err()); // no ocean is that fast
/// assert!(check("s.toml", "battery.initial_energy_j", f64::NAN).is_err());
/// ```
pub fn check(source_name: &str, key: &str, v: f64) -> Result<f64, InputError> {
    if !v.is_finite() {
        return Err(InputError::key(
            source_name,
            key,
            format!("must be a finite number, got {v}"),
        ));
    }
    let l = limit_for(key);
    if v.abs() > l.max_abs {
        return Err(InputError::key(
            source_name,
            key,
            format!(
                "{} {} is beyond the bound for {} of {:e} {} ({})",
                num(v),
                l.unit,
                l.quantity,
                l.max_abs,
                l.unit,
                l.why
            ),
        ));
    }
    Ok(v)
}

/// A number as a reader takes it in: plain when moderate, in exponent form otherwise.
pub fn num(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The table of bounds in Markdown, as `docs/validation.md` prints it.
pub fn markdown_table() -> String {
    let mut s = String::from("| quantity | keys | bound (magnitude) | why |\n|---|---|---|---|\n");
    for l in LIMITS {
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            l.quantity,
            l.keys,
            format!("{} {}", num(l.max_abs), l.unit).trim_end(),
            l.why
        ));
    }
    s
}

/// The bound of one telemetry field: a sample outside it is rejected (counted and reported by
/// `log` and `govern`), never used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TelemetryLimit {
    /// What is checked, by its name in the reports (`rejected` in `log --json` and
    /// `govern --json`).
    pub check: &'static str,
    /// The MAVLink fields it reads.
    pub fields: &'static str,
    /// What is accepted.
    pub bound: &'static str,
    /// What happens to a sample outside it.
    pub then: &'static str,
}

/// Telemetry: the fastest a vehicle or the water moves over ground (m/s), the speed bound.
pub const TELEMETRY_MAX_SPEED_MPS: f64 = 20.0;
/// A position fix farther than this (m) beyond what that speed covers since the last fix is a
/// jump; so many consecutive fixes that agree with each other make a new place.
pub const TELEMETRY_JUMP_SLACK_M: f64 = 100.0;
/// Consecutive fixes that agree with each other but not with the last accepted one, after
/// which they are the vehicle's new place (a navigation reset).
pub const TELEMETRY_JUMP_CONFIRM: usize = 5;
/// Battery voltage accepted (V): a single cell's floor to a high-voltage pack.
pub const TELEMETRY_VOLTAGE_V: (f64, f64) = (1.0, 1000.0);
/// Battery current accepted (A): a sensor's offset below zero to far above any thruster draw.
pub const TELEMETRY_CURRENT_A: (f64, f64) = (-10.0, 1000.0);
/// The autopilot's energy count may rise no faster than this (W), the power bound.
pub const TELEMETRY_MAX_POWER_W: f64 = 1e5;

/// Every telemetry check, as `docs/mavlink.md` prints it.
pub const TELEMETRY: &[TelemetryLimit] = &[
    TelemetryLimit {
        check: "time",
        fields: "the tlog's 8-byte stamp against `time_boot_ms` (GLOBAL_POSITION_INT, LOCAL_POSITION_NED, ATTITUDE, SYSTEM_TIME, ...)",
        bound: "within 1 s of the autopilot's clock (its boot session's median offset); a packet without a clock, between the clocked packets around it",
        then: "retimed by the autopilot's clock (counted as `retimed`); where the autopilot's time goes back by more than 1 s a new flight starts (`--flight K` chooses; more than 20: refused as out of order)",
    },
    TelemetryLimit {
        check: "position",
        fields: "GLOBAL_POSITION_INT `lat`, `lon`; LOCAL_POSITION_NED `x`, `y`",
        bound: "latitude within 90 deg, longitude within 180 deg, local positions finite and within 2e7 m",
        then: "no sample from that report",
    },
    TelemetryLimit {
        check: "position_jump",
        fields: "the same, against the last accepted fix",
        bound: "no farther than 20 m/s times the time since, plus 100 m; five fixes in a row that agree with each other are a new place (a navigation reset)",
        then: "no sample from that report",
    },
    TelemetryLimit {
        check: "velocity",
        fields: "GLOBAL_POSITION_INT `vx`, `vy`; LOCAL_POSITION_NED `vx`, `vy`",
        bound: "finite, each within 20 m/s",
        then: "the sample has no velocity over ground",
    },
    TelemetryLimit {
        check: "attitude",
        fields: "ATTITUDE `roll`, `pitch`, `yaw`",
        bound: "finite, within 2 pi rad",
        then: "the last accepted attitude is kept",
    },
    TelemetryLimit {
        check: "voltage",
        fields: "SYS_STATUS `voltage_battery`; BATTERY_STATUS `voltages[0]` (UINT16_MAX: not sent)",
        bound: "1 V to 1000 V",
        then: "the battery figures of that message are not used",
    },
    TelemetryLimit {
        check: "current",
        fields: "SYS_STATUS and BATTERY_STATUS `current_battery` (-1: not sent)",
        bound: "-10 A to 1000 A, and not at the int16 limits (a saturated sensor)",
        then: "the battery figures of that message are not used",
    },
    TelemetryLimit {
        check: "energy_count",
        fields: "BATTERY_STATUS `energy_consumed` (-1: not sent), else `current_consumed` times the voltage",
        bound: "not negative, rising no faster than 100 kW; a count that falls is a restart (a reboot) only when the next count confirms it",
        then: "that count is not used",
    },
    TelemetryLimit {
        check: "mission_seq",
        fields: "MISSION_CURRENT `seq` (`govern --replay`)",
        bound: "an item of the mission the log holds, or one past its last (the mission done)",
        then: "the last item kept",
    },
    TelemetryLimit {
        check: "outlier",
        fields: "the velocity over ground, across the heading, against the governor's estimate of the current",
        bound: "within 20 sigma of the estimate (normalized innovation squared 400), or the second such sample in a row (a change of the current)",
        then: "that sample's measurements are left out of the filter",
    },
    TelemetryLimit {
        check: "dvl",
        fields: "VISION_POSITION_DELTA (over `time_delta_usec`), VISION_SPEED_ESTIMATE",
        bound: "finite, each component within 20 m/s",
        then: "no DVL velocity from that message",
    },
];

/// The telemetry checks in Markdown, as `docs/mavlink.md` prints them.
pub fn telemetry_markdown_table() -> String {
    let mut s = String::from("| check | fields | accepted | outside it |\n|---|---|---|---|\n");
    for l in TELEMETRY {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            l.check, l.fields, l.bound, l.then
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_map_to_their_quantity() {
        let q = |k: &str| limit_for(k).quantity;
        assert_eq!(q("current.velocity_ned_mps"), "water velocity (current)");
        assert_eq!(
            q("current.constituents[0].amplitude_ned_mps"),
            "water velocity (current)"
        );
        assert_eq!(q("current.mean_ned_mps"), "water velocity (current)");
        assert_eq!(q("power.max_speed_mps"), "speed");
        assert_eq!(q("battery.initial_energy_j"), "energy");
        assert_eq!(q("power.hotel_w"), "power");
        assert_eq!(q("path.straight_m"), "distance, position, length");
        assert_eq!(q("path.waypoints_ned_m[3]"), "distance, position, length");
        assert_eq!(q("simulation.dt_s"), "time, period, duration");
        assert_eq!(q("controller.timing_bandwidth_rad_s"), "rate, frequency");
        assert_eq!(q("controller.kp"), "controller gains");
        assert_eq!(q("mass_kg"), "mass");
        assert!(check("f", "power.hotel_w", 1e308)
            .unwrap_err()
            .to_string()
            .contains("power.hotel_w"));
        assert!(check("f", "power.hotel_w", f64::NAN).is_err());
        assert_eq!(check("f", "power.hotel_w", 20.0).unwrap(), 20.0);
    }

    #[test]
    fn the_mavlink_doc_prints_the_telemetry_checks() {
        let doc = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/mavlink.md"
        ))
        .unwrap();
        assert!(
            doc.contains(&telemetry_markdown_table()),
            "docs/mavlink.md's table of telemetry checks is not TELEMETRY; paste:\n{}",
            telemetry_markdown_table()
        );
    }

    #[test]
    fn the_validation_doc_prints_the_table() {
        let readme = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/validation.md"
        ))
        .unwrap();
        assert!(
            readme.contains(&markdown_table()),
            "docs/validation.md's table of bounds is not LIMITS; paste:\n{}",
            markdown_table()
        );
    }
}
