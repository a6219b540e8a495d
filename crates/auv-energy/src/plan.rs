//! `auv-energy plan`: the speed schedule and predicted energy of a scenario.

use crate::emit;
use anyhow::Result;
use auv_app::plan_report::plan_table;
use std::path::PathBuf;

/// Flags of `plan`.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// Print one JSON object (the scripting contract) instead of the table.
    #[arg(long)]
    json: bool,
    /// On a scenario with an `[ensemble]`: pick the robust schedule by `reach_probability`,
    /// `range_quantile:Q` (0 < Q < 1), or `off` (default: the scenario's `[ensemble] robust`).
    #[arg(long, value_name = "STATISTIC")]
    robust: Option<String>,
    #[command(flatten)]
    outputs: crate::report::Outputs,
}

/// Runs `plan`.
pub fn run(a: PlanArgs) -> Result<()> {
    let src = a.scenario.display().to_string();
    let sc = crate::load_scenario(&a.scenario)?;
    let p = {
        let progress = crate::progress::Reporter::new("robust plan", "steps");
        auv_app::plan::plan_with_progress(&sc, &src, a.robust.as_deref(), &|d, t| {
            progress.report(d, t)
        })?
    };
    if a.outputs.any() {
        let report = &p.report;
        let o = &report.outcome;
        let rows = vec![
            ("mode".to_string(), report.planner.to_string()),
            (
                "range".to_string(),
                format!(
                    "{:.3} km of {:.3} km",
                    o.range_m / 1e3,
                    sc.mission.path.length_m() / 1e3
                ),
            ),
            (
                "endurance".to_string(),
                format!("{:.3} h", o.endurance_s / 3600.0),
            ),
            (
                "energy used".to_string(),
                format!("{:.1} kJ", o.energy_used_j / 1e3),
            ),
            ("stop".to_string(), o.stop_reason.as_str().to_string()),
            ("transients".to_string(), o.transients.to_string()),
        ];
        let table = plan_table(&sc.name, &sc.mission, sc.objective, report);
        let charts = auv_io::figures::plan_figures(&sc.mission, &o.segments);
        a.outputs.emit(&sc.name, &rows, Some(&table), &charts)?;
    }
    if a.json {
        let j = auv_app::plan::json(&sc, &p);
        return emit(&format!("{}\n", serde_json::to_string_pretty(&j)?));
    }
    emit(&auv_app::plan::text(&sc, &src, &p)?)
}
