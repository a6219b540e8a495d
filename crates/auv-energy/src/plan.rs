//! `auv-energy plan`: the speed schedule and predicted energy of a scenario.

use crate::emit;
use anyhow::Result;
use auv_core::plan::optimal::{plan, Settings};
use auv_core::plan::Mode;
use auv_io::plan_report::{plan_scenario, plan_table, PlanJson, ScenarioPlan};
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
    let sc = crate::load_scenario(&a.scenario)?;
    let settings = Settings::default();
    let statistic = a
        .robust
        .as_deref()
        .map(auv_io::plan_report::parse_statistic)
        .transpose()
        .map_err(|e| crate::BadInput(format!("--robust: {e}")))?;
    let ScenarioPlan { report, robust } =
        plan_scenario(&sc, statistic).map_err(|e| crate::plan_error(&a.scenario, e))?;
    if a.outputs.any() {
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
        let table = plan_table(&sc.name, &sc.mission, sc.objective, &report);
        let charts = auv_io::figures::plan_figures(&sc.mission, &o.segments);
        a.outputs.emit(&sc.name, &rows, Some(&table), &charts)?;
    }
    if a.json {
        let j = PlanJson::new(&sc.name, &sc.mission, sc.objective, &report)
            .with_robust(robust.as_ref());
        return emit(&format!("{}\n", serde_json::to_string_pretty(&j)?));
    }
    let mut text = plan_table(&sc.name, &sc.mission, sc.objective, &report);
    if sc.planner.name() == "optimal" {
        let paper = plan(&sc.mission, Mode::Paper, sc.objective, &settings)
            .map_err(|e| crate::plan_error(&a.scenario, e))?;
        let (r, p) = (report.outcome.range_m, paper.outcome.range_m);
        text.push_str(&format!(
            "\npaper's rule: {:.3} km, {:.1} kJ; optimal: {:+.3} km ({:+.2} %), {:+.1} kJ",
            p / 1e3,
            paper.outcome.energy_used_j / 1e3,
            (r - p) / 1e3,
            if p > 0.0 { 100.0 * (r - p) / p } else { 0.0 },
            (report.outcome.energy_used_j - paper.outcome.energy_used_j) / 1e3
        ));
    }
    if let Some(r) = &robust {
        text.push_str(&auv_io::plan_report::robust_table(r));
    }
    emit(&text)
}
