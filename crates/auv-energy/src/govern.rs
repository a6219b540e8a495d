//! `auv-energy govern --replay`: the energy governor (`auv_core::govern`) run over a recorded
//! telemetry log as if live: what it would have estimated, advised and warned.

use crate::{emit, BadInput};
use anyhow::Result;
use std::io::Write;
use std::path::PathBuf;

/// Flags of `govern`.
#[derive(clap::Args, Debug)]
pub struct GovernArgs {
    /// The scenario: the power curve, the battery (initial energy and reserve) and the planner.
    #[arg(long)]
    scenario: PathBuf,
    /// The telemetry log (`.tlog`) to run on as if live; its mission (the items a ground
    /// station downloaded) is the path, else the scenario's NED waypoints from the first fix.
    #[arg(long, value_name = "FILE.tlog")]
    replay: PathBuf,
    /// Write every report as a JSON line.
    #[arg(long, value_name = "FILE.jsonl")]
    log: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
}

/// Runs `govern`.
pub fn run(a: GovernArgs) -> Result<()> {
    let sc = crate::load_scenario(&a.scenario)?;
    let name = a.replay.display().to_string();
    let bytes =
        std::fs::read(&a.replay).map_err(|e| BadInput(format!("{name}: cannot read: {e}")))?;
    let r = auv_io::govern_report::replay(&sc, &name, &bytes)?;
    if let Some(p) = &a.log {
        let mut text = String::new();
        for rep in &r.reports {
            text.push_str(&auv_io::govern_report::report_line(rep));
            text.push('\n');
        }
        auv_io::output::write_atomic(p, text)
            .map_err(|e| BadInput(format!("--log: cannot write {}: {e}", p.display())))?;
    }
    let _ = std::io::stdout().flush();
    if a.json {
        return emit(&format!("{}\n", r.json(&name)));
    }
    emit(&r.table(&name))
}
