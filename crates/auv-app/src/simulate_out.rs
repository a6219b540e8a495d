//! What `simulate` writes: `timeseries.csv` (decimated, streamed row by row) and
//! `summary.json`; and what `calibrate` writes.

use auv_core::plan::optimal::PlanReport;
use auv_core::sim::calibrate::Calibration;
use auv_core::sim::closed_loop::{Sample, Summary};
use serde::Serialize;
use std::io::{self, Write};

/// How a column's value is written.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Cell {
    /// Three decimals (times).
    Fixed3(f64),
    /// Scientific, 7 significant digits.
    Sci6(f64),
    /// Scientific, 10 significant digits (energies, whose changes are small).
    Sci9(f64),
    /// 0 or 1.
    Flag(bool),
    /// A count.
    Count(usize),
    /// No value (no estimate yet).
    Empty,
}

/// A component of the outer loop's estimate, or nothing while it has none.
fn estimate(s: &Sample, part: fn(&auv_core::Vector3, f64) -> f64) -> Cell {
    match s.estimate {
        Some((e, sig)) if sig.is_finite() => Cell::Sci6(part(&e, sig)),
        _ => Cell::Empty,
    }
}

/// A column: its name and its value in a sample.
type Column = (&'static str, fn(&Sample) -> Cell);

/// The columns of `timeseries.csv` (`docs/scenario.md`): each name with its value, defined
/// once for the header and the rows.
const COLUMNS: [Column; 44] = [
    ("t_s", |s| Cell::Fixed3(s.t_s)),
    ("x_m", |s| Cell::Sci6(s.x[0])),
    ("y_m", |s| Cell::Sci6(s.x[1])),
    ("z_m", |s| Cell::Sci6(s.x[2])),
    ("phi_rad", |s| Cell::Sci6(s.x[3])),
    ("theta_rad", |s| Cell::Sci6(s.x[4])),
    ("psi_rad", |s| Cell::Sci6(s.x[5])),
    ("u_mps", |s| Cell::Sci6(s.x[6])),
    ("v_mps", |s| Cell::Sci6(s.x[7])),
    ("w_mps", |s| Cell::Sci6(s.x[8])),
    ("p_radps", |s| Cell::Sci6(s.x[9])),
    ("q_radps", |s| Cell::Sci6(s.x[10])),
    ("r_radps", |s| Cell::Sci6(s.x[11])),
    ("x_ref_m", |s| Cell::Sci6(s.eta_ref[0])),
    ("y_ref_m", |s| Cell::Sci6(s.eta_ref[1])),
    ("z_ref_m", |s| Cell::Sci6(s.eta_ref[2])),
    ("psi_ref_rad", |s| Cell::Sci6(s.eta_ref[5])),
    ("s_ref_m", |s| Cell::Sci6(s.s_ref_m)),
    ("speed_ref_mps", |s| Cell::Sci6(s.speed_ref_mps)),
    ("water_speed_cmd_mps", |s| Cell::Sci6(s.water_speed_mps)),
    ("cross_track_m", |s| Cell::Sci6(s.cross_track_m)),
    ("along_track_m", |s| Cell::Sci6(s.along_track_m)),
    ("on_straight", |s| Cell::Flag(s.on_straight)),
    ("tau_x_n", |s| Cell::Sci6(s.tau[0])),
    ("tau_y_n", |s| Cell::Sci6(s.tau[1])),
    ("tau_z_n", |s| Cell::Sci6(s.tau[2])),
    ("tau_k_nm", |s| Cell::Sci6(s.tau[3])),
    ("tau_m_nm", |s| Cell::Sci6(s.tau[4])),
    ("tau_n_nm", |s| Cell::Sci6(s.tau[5])),
    ("saturated", |s| Cell::Flag(s.saturated)),
    ("battery_v", |s| Cell::Sci6(s.electrical.terminal_v)),
    ("battery_a", |s| Cell::Sci6(s.electrical.battery_a)),
    ("thrusters_a", |s| Cell::Sci6(s.electrical.thrusters_a)),
    ("energy_j", |s| Cell::Sci9(s.energy_j)),
    ("propulsion_mechanical_j", |s| {
        Cell::Sci9(s.ledger.propulsion_mechanical.value())
    }),
    ("thruster_losses_j", |s| {
        Cell::Sci9(s.ledger.thruster_losses.value())
    }),
    ("hotel_j", |s| Cell::Sci9(s.ledger.hotel.value())),
    ("leakage_j", |s| Cell::Sci9(s.ledger.leakage.value())),
    ("battery_losses_j", |s| {
        Cell::Sci9(s.ledger.battery_losses.value())
    }),
    ("est_current_n_mps", |s| estimate(s, |e, _| e.x)),
    ("est_current_e_mps", |s| estimate(s, |e, _| e.y)),
    ("est_current_d_mps", |s| estimate(s, |e, _| e.z)),
    ("est_sigma_mps", |s| estimate(s, |_, sig| sig)),
    ("replans", |s| Cell::Count(s.replans)),
];

/// The columns a vehicle with actuator states (a torpedo) adds at the end.
const ACTUATOR_COLUMNS: [Column; 3] = [
    ("delta_r_rad", |s| Cell::Sci6(s.actuators[0])),
    ("delta_s_rad", |s| Cell::Sci6(s.actuators[1])),
    ("n_rpm", |s| Cell::Sci6(s.actuators[2])),
];

/// The columns written: all of [`COLUMNS`], then the actuators' states when `actuators`.
fn columns(actuators: bool) -> impl Iterator<Item = &'static Column> {
    let extra: &'static [Column] = if actuators { &ACTUATOR_COLUMNS } else { &[] };
    COLUMNS.iter().chain(extra)
}

/// The header line of `timeseries.csv` (without the line end); `actuators` for a vehicle
/// whose actuators have states (a torpedo: `delta_r_rad,delta_s_rad,n_rpm` at the end).
pub fn timeseries_header(actuators: bool) -> String {
    columns(actuators)
        .map(|(name, _)| *name)
        .collect::<Vec<_>>()
        .join(",")
}

/// Writes one row of `timeseries.csv` (`actuators` as for [`timeseries_header`]).
pub fn write_sample<W: Write>(w: &mut W, s: &Sample, actuators: bool) -> io::Result<()> {
    for (i, (_, value)) in columns(actuators).enumerate() {
        if i > 0 {
            w.write_all(b",")?;
        }
        match value(s) {
            Cell::Fixed3(v) => write!(w, "{v:.3}")?,
            Cell::Sci6(v) => write!(w, "{v:.6e}")?,
            Cell::Sci9(v) => write!(w, "{v:.9e}")?,
            Cell::Flag(b) => write!(w, "{}", u8::from(b))?,
            Cell::Count(n) => write!(w, "{n}")?,
            Cell::Empty => {}
        }
    }
    w.write_all(b"\n")
}

/// The values of one sample, in the columns of [`timeseries_header`], as numbers at full
/// precision (for a program's arrays, where `timeseries.csv` rounds): a flag is 0 or 1, a
/// count its value, no value (no estimate yet) NaN.
pub fn sample_values(s: &Sample, actuators: bool, out: &mut Vec<f64>) {
    out.extend(columns(actuators).map(|(_, value)| match value(s) {
        Cell::Fixed3(v) | Cell::Sci6(v) | Cell::Sci9(v) => v,
        Cell::Flag(b) => f64::from(u8::from(b)),
        Cell::Count(n) => n as f64,
        Cell::Empty => f64::NAN,
    }));
}

/// Refuses a run beyond [`auv_io::limits::MAX_RUN_STEPS`] integration steps, or, when it
/// writes its time series (`writes_rows`), beyond [`auv_io::limits::MAX_RUN_ROWS`] rows, naming
/// the key to change; `allow` says how to run it anyway (`pass --allow-large`).
pub fn check_run_size(
    src: &str,
    prepared: &auv_core::sim::mission::Prepared,
    settings: &auv_io::scenario::SimulationSettings,
    writes_rows: bool,
    allow: &str,
) -> Result<(), auv_io::InputError> {
    use auv_io::limits::{num, MAX_RUN_ROWS, MAX_RUN_STEPS};
    let (steps, rows) = (prepared.steps(), prepared.rows());
    if steps > MAX_RUN_STEPS {
        return Err(auv_io::InputError::key(
            src,
            "simulation.dt_s",
            format!(
                "{} s steps over the mission (about {} s) are {} steps, beyond the limit of {MAX_RUN_STEPS:e}; {allow} to run it anyway",
                num(settings.dt_s),
                num(prepared.horizon_s.round()),
                num(steps.ceil())
            ),
        ));
    }
    if writes_rows && rows > MAX_RUN_ROWS {
        return Err(auv_io::InputError::key(
            src,
            "simulation.output_every_s",
            format!(
                "the time series would have {} rows (about {:.1} GB), beyond the limit of {MAX_RUN_ROWS:e}; {allow} to write it anyway",
                num(rows.ceil()),
                rows * 400.0 / 1e9
            ),
        ));
    }
    Ok(())
}

#[derive(Serialize)]
struct LedgerJson {
    propulsion_mechanical_j: f64,
    thruster_losses_j: f64,
    hotel_j: f64,
    leakage_j: f64,
    battery_losses_j: f64,
}

#[derive(Serialize)]
struct TransientJson {
    t_s: f64,
    energy_j: f64,
}

/// `summary.json`.
#[derive(Serialize)]
pub struct SummaryJson {
    name: String,
    vehicle: String,
    distance_m: f64,
    duration_s: f64,
    energy_used_j: f64,
    final_energy_j: f64,
    stop_reason: &'static str,
    fault: Option<String>,
    max_cross_track_m: f64,
    rms_cross_track_m: f64,
    max_cross_track_straight_m: f64,
    saturation_s: f64,
    mean_power_w: f64,
    ledger: LedgerJson,
    transients: Vec<TransientJson>,
    planned: crate::plan_report::OutcomeJson,
    planned_range_m: f64,
    replans: usize,
    replan_times_s: Vec<f64>,
    detected_changes_s: Vec<f64>,
    final_estimate_ned_mps: Option<[f64; 3]>,
    final_estimate_error_mps: Option<f64>,
}

impl SummaryJson {
    /// The summary of a run and the plan it followed.
    pub fn new(
        name: &str,
        vehicle: &str,
        initial_energy_j: f64,
        s: &Summary,
        plan: &PlanReport,
        replans_s: &[f64],
        changes_s: &[f64],
    ) -> Self {
        let l = &s.ledger;
        let o = &plan.outcome;
        Self {
            name: name.to_string(),
            vehicle: vehicle.to_string(),
            distance_m: s.distance_m,
            duration_s: s.duration_s,
            energy_used_j: s.energy_used_j,
            final_energy_j: initial_energy_j - s.energy_used_j,
            stop_reason: s.stop_reason.as_str(),
            fault: s.fault.clone(),
            max_cross_track_m: s.max_cross_track_m,
            rms_cross_track_m: s.rms_cross_track_m,
            max_cross_track_straight_m: s.max_cross_track_straight_m,
            saturation_s: s.saturation_s,
            mean_power_w: s.mean_power_w,
            ledger: LedgerJson {
                propulsion_mechanical_j: l.propulsion_mechanical.value(),
                thruster_losses_j: l.thruster_losses.value(),
                hotel_j: l.hotel.value(),
                leakage_j: l.leakage.value(),
                battery_losses_j: l.battery_losses.value(),
            },
            transients: s
                .transients
                .iter()
                .map(|t| TransientJson {
                    t_s: t.t_s,
                    energy_j: t.energy_j,
                })
                .collect(),
            planned: crate::plan_report::OutcomeJson::new(plan),
            planned_range_m: o.range_m,
            replans: s.replans,
            replan_times_s: replans_s.to_vec(),
            detected_changes_s: changes_s.to_vec(),
            final_estimate_ned_mps: s.final_estimate.map(|(e, _)| [e.x, e.y, e.z]),
            final_estimate_error_mps: s.final_estimate.map(|(_, err)| err),
        }
    }
}

/// The calibration table (`speed_mps,power_w`, the power-table format).
pub fn calibration_csv(c: &Calibration) -> String {
    let mut s = String::from("speed_mps,power_w\n");
    for p in &c.points {
        s.push_str(&format!("{},{}\n", p.speed_mps, p.power_w));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header names every column once, in the contract's order, and a row has as many
    /// fields (the estimate's left empty while there is none).
    #[test]
    fn header_and_rows_agree() {
        let h = timeseries_header(false);
        let names: Vec<&str> = h.split(',').collect();
        assert_eq!(names.len(), 44);
        assert_eq!(names[0], "t_s");
        assert_eq!(names[43], "replans");
        let mut seen = std::collections::BTreeSet::new();
        assert!(names.iter().all(|n| seen.insert(*n)), "a name twice");
        let s = Sample {
            t_s: 1.5,
            x: auv_core::Vector12::zeros(),
            eta_ref: auv_core::Vector6::zeros(),
            s_ref_m: 0.0,
            speed_ref_mps: 0.0,
            water_speed_mps: 0.5,
            cross_track_m: 0.0,
            along_track_m: 0.0,
            on_straight: true,
            tau: auv_core::Vector6::zeros(),
            saturated: false,
            electrical: Default::default(),
            energy_j: 1e5,
            ledger: Default::default(),
            estimate: None,
            replans: 2,
            actuators: Default::default(),
        };
        let mut out = Vec::new();
        write_sample(&mut out, &s, false).unwrap();
        let row = String::from_utf8(out).unwrap();
        let fields: Vec<&str> = row.trim_end().split(',').collect();
        assert_eq!(fields.len(), 44);
        // A torpedo's rows carry its actuators' states at the end.
        let t = timeseries_header(true);
        assert!(t.starts_with(&h) && t.ends_with(",replans,delta_r_rad,delta_s_rad,n_rpm"));
        let mut a = s;
        a.actuators[0] = 0.1;
        a.actuators[2] = 900.0;
        let mut out = Vec::new();
        write_sample(&mut out, &a, true).unwrap();
        let row = String::from_utf8(out).unwrap();
        let f: Vec<&str> = row.trim_end().split(',').collect();
        assert_eq!(f[44..], ["1.000000e-1", "0.000000e0", "9.000000e2"]);
        assert_eq!((fields[0], fields[22], fields[43]), ("1.500", "1", "2"));
        assert_eq!(fields[39..43], ["", "", "", ""]);
        // The values for a program: one per column, at full precision, NaN where empty.
        let mut v = Vec::new();
        sample_values(&a, true, &mut v);
        assert_eq!(v.len(), 47);
        assert_eq!((v[0], v[22], v[43], v[46]), (1.5, 1.0, 2.0, 900.0));
        assert!(v[39..43].iter().all(|x| x.is_nan()));
        let with = Sample {
            estimate: Some((auv_core::Vector3::new(0.1, 0.0, 0.0), 0.01)),
            ..s
        };
        let mut out = Vec::new();
        write_sample(&mut out, &with, false).unwrap();
        let row = String::from_utf8(out).unwrap();
        assert_eq!(row.split(',').nth(39), Some("1.000000e-1"));
    }
}
