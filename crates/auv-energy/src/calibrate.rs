//! `auv-energy calibrate`: the vehicle's power against speed from the 6-DOF closed loop, and
//! the fit of the paper's `P = hotel + c u^3`.

use crate::{args, emit, BadInput};
use anyhow::{Context, Result};
use auv_app::simulate_out::calibration_csv;
use auv_core::sim::calibrate::{calibrate, CalibrationSettings};
use std::path::PathBuf;

/// Flags of `calibrate`.
#[derive(clap::Args, Debug)]
pub struct CalibrateArgs {
    /// Vehicle: a preset name or a vehicle file with `[[thrusters]]`.
    #[arg(long, value_name = "NAME|FILE")]
    vehicle: String,
    /// Hotel load (W); default the vehicle's `[hotel]`, else 20.
    #[arg(long, value_name = "W", value_parser = |s: &str| args::within(s, 0.0, 1e5, "W: above any vehicle's hotel load"), allow_hyphen_values = true)]
    hotel_w: Option<f64>,
    /// Write the curve (speed_mps,power_w) to this CSV file, usable as a scenario's power table.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
}

/// Runs `calibrate`.
pub fn run(a: CalibrateArgs) -> Result<()> {
    let vf = auv_io::load_vehicle_file(&a.vehicle).context("--vehicle")?;
    let v = vf
        .vehicle6()
        .map_err(|e| BadInput(format!("--vehicle: {e}")))?;
    let hotel = a.hotel_w.or(vf.hotel_w).unwrap_or(20.0);
    let c = calibrate(&v, hotel, &CalibrationSettings::default());
    // Only a table that plans as written is written: the same check the scenario loader makes.
    let rows: Vec<(f64, f64)> = c.points.iter().map(|p| (p.speed_mps, p.power_w)).collect();
    if let Err(e) = auv_core::plan::power::Table::new(&rows) {
        anyhow::bail!(
            "--vehicle {}: the calibration gives no usable power table ({e}); the vehicle holds station at most (fastest sustained water speed {:.3} m/s)",
            a.vehicle,
            c.max_speed_mps
        );
    }
    let csv = calibration_csv(&c);
    if let Some(f) = &a.out {
        auv_io::output::write_atomic(f, &csv)
            .map_err(|e| BadInput(format!("--out: cannot write {}: {e}", f.display())))?;
    }
    let mut text = format!(
        "{}: hotel {hotel} W, fastest sustained water speed {:.3} m/s\n\n{:>10} {:>10} {:>10}\n",
        vf.params.name, c.max_speed_mps, "speed_mps", "power_w", "fit_w"
    );
    for p in &c.points {
        text.push_str(&format!(
            "{:>10.4} {:>10.2} {:>10.2}\n",
            p.speed_mps,
            p.power_w,
            c.fit_hotel_w + c.fit_coefficient * p.speed_mps.powi(3)
        ));
    }
    text.push_str(&format!(
        "\nfit P = hotel + c u^3: hotel = {:.3} W, c = {:.3} W/(m/s)^3; RMS error {:.3} W, worst {:.1} %\n",
        c.fit_hotel_w,
        c.fit_coefficient,
        c.fit_rms_w,
        100.0 * c.fit_max_relative
    ));
    emit(&text)
}
