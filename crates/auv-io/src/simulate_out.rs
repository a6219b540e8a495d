//! What `simulate` writes: `timeseries.csv` (decimated, streamed row by row) and
//! `summary.json`; and what `calibrate` writes.

use auv_core::plan::optimal::PlanReport;
use auv_core::sim::calibrate::Calibration;
use auv_core::sim::closed_loop::{Sample, Summary};
use serde::Serialize;
use std::io::{self, Write};

/// Columns of `timeseries.csv`.
pub const TIMESERIES_HEADER: &str = "t_s,x_m,y_m,z_m,phi_rad,theta_rad,psi_rad,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps,\
x_ref_m,y_ref_m,z_ref_m,psi_ref_rad,s_ref_m,speed_ref_mps,water_speed_cmd_mps,cross_track_m,along_track_m,on_straight,\
tau_x_n,tau_y_n,tau_z_n,tau_k_nm,tau_m_nm,tau_n_nm,saturated,battery_v,battery_a,thrusters_a,energy_j,\
propulsion_mechanical_j,thruster_losses_j,hotel_j,leakage_j,battery_losses_j,\
est_current_n_mps,est_current_e_mps,est_current_d_mps,est_sigma_mps,replans";

/// Writes one row of `timeseries.csv`.
pub fn write_sample<W: Write>(w: &mut W, s: &Sample) -> io::Result<()> {
    write!(w, "{:.3}", s.t_s)?;
    for v in s.x.iter() {
        write!(w, ",{:.6e}", v)?;
    }
    let r = &s.eta_ref;
    write!(
        w,
        ",{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{}",
        r[0],
        r[1],
        r[2],
        r[5],
        s.s_ref_m,
        s.speed_ref_mps,
        s.water_speed_mps,
        s.cross_track_m,
        s.along_track_m,
        u8::from(s.on_straight)
    )?;
    for v in s.tau.iter() {
        write!(w, ",{:.6e}", v)?;
    }
    let l = &s.ledger;
    write!(
        w,
        ",{},{:.6e},{:.6e},{:.6e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
        u8::from(s.saturated),
        s.electrical.terminal_v,
        s.electrical.battery_a,
        s.electrical.thrusters_a,
        s.energy_j,
        l.propulsion_mechanical.value(),
        l.thruster_losses.value(),
        l.hotel.value(),
        l.leakage.value(),
        l.battery_losses.value()
    )?;
    let (e, sig) = s
        .estimate
        .unwrap_or((auv_core::Vector3::zeros(), f64::INFINITY));
    if sig.is_finite() {
        writeln!(
            w,
            ",{:.6e},{:.6e},{:.6e},{:.6e},{}",
            e.x, e.y, e.z, sig, s.replans
        )
    } else {
        writeln!(w, ",,,,,{}", s.replans)
    }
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

#[derive(Serialize)]
struct PlannedJson {
    mode: &'static str,
    range_m: f64,
    endurance_s: f64,
    energy_used_j: f64,
    reached_end: bool,
    stop_reason: &'static str,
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
    planned: PlannedJson,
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
            planned: PlannedJson {
                mode: plan.planner,
                range_m: o.range_m,
                endurance_s: o.endurance_s,
                energy_used_j: o.energy_used_j,
                reached_end: o.reached_end,
                stop_reason: o.stop_reason.as_str(),
            },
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
