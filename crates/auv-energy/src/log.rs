//! `auv-energy log`: energy analysis of a vehicle's telemetry log (MAVLink `.tlog`).

use crate::{emit, BadInput};
use anyhow::Result;
use auv_app::log_report::{log_table, power_table_csv, LogJson};
use std::path::PathBuf;

/// Flags of `log`.
#[derive(clap::Args, Debug)]
pub struct LogArgs {
    /// The telemetry log (`.tlog`, as QGroundControl, MAVProxy and pymavlink write it).
    file: PathBuf,
    /// Print one JSON object (the scripting contract) instead of the table.
    #[arg(long)]
    json: bool,
    /// Write the power against speed through the water seen in steady flight as a power table
    /// (`speed_mps,power_w`, for a scenario's `[power] table`).
    #[arg(long, value_name = "OUT.csv")]
    power_table: Option<PathBuf>,
    /// The flight to read (1-based), where the log's time goes back (a log joined to
    /// another); default: the one with the most position reports.
    #[arg(long, value_name = "K")]
    flight: Option<usize>,
}

/// Runs `log`.
pub fn run(a: LogArgs) -> Result<()> {
    let name = a.file.display().to_string();
    let bytes =
        std::fs::read(&a.file).map_err(|e| BadInput(format!("{name}: cannot read: {e}")))?;
    let flight = auv_io::tlog_time::read_flight(&name, &bytes, a.flight)?;
    let analysis = auv_core::telemetry::analyze(&flight.samples);
    if let Some(out) = &a.power_table {
        let csv = power_table_csv(&analysis).ok_or_else(|| {
            BadInput(format!(
                "--power-table: {name} has fewer than two points of power against water speed (a rest and steady legs on two headings, or a water speed sensor, are needed)"
            ))
        })?;
        auv_io::output::write_atomic(out, csv).map_err(|e| {
            BadInput(format!(
                "--power-table: cannot write {}: {e}",
                out.display()
            ))
        })?;
    }
    if a.json {
        let j = LogJson::new(&name, &flight, &analysis);
        return emit(&format!("{}\n", serde_json::to_string_pretty(&j)?));
    }
    emit(&log_table(&name, &flight, &analysis))
}
