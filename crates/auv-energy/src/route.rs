//! `auv-energy route`: the route and speed schedule between a scenario's `[route]` ends.

use crate::{emit, BadInput};
use anyhow::Result;
use auv_app::route_report::{route_maps, route_scenario_text, route_table, RouteJson};
use std::path::{Path, PathBuf};

/// Flags of `route`.
#[derive(clap::Args, Debug)]
pub struct RouteArgs {
    /// The scenario file (TOML) with a `[route]` table in place of `[path]`.
    scenario: PathBuf,
    /// Print one JSON object (the scripting contract) instead of the table.
    #[arg(long)]
    json: bool,
    /// Write a scenario with the route as its `[path]` (and the planner that flies its
    /// schedule), for `plan`, `simulate` and the rest.
    #[arg(long, value_name = "OUT.toml")]
    write_scenario: Option<PathBuf>,
    #[command(flatten)]
    outputs: crate::report::Outputs,
}

/// Runs `route`.
pub fn run(a: RouteArgs) -> Result<()> {
    // The written scenario may not replace the one read (its route request would be lost).
    if let Some(out) = &a.write_scenario {
        if let (Ok(x), Ok(y)) = (
            std::fs::canonicalize(out),
            std::fs::canonicalize(&a.scenario),
        ) {
            if x == y {
                return Err(BadInput::flag(
                    "write-scenario",
                    format!(
                        "{} is the scenario read: write the routed scenario to another file",
                        out.display()
                    ),
                )
                .into());
            }
        }
    }
    let sc = auv_app::load(&a.scenario, auv_app::Sections::Route)?;
    let (spec, r) = auv_app::route_report::route(&a.scenario.display().to_string(), &sc)?;
    let table = route_table(&sc.name, &r);
    if a.outputs.any() {
        let o = &r.plan.outcome;
        let rows = vec![
            ("objective".to_string(), r.objective.as_str().to_string()),
            (
                "length".to_string(),
                format!("{:.3} km", r.mission.path.length_m() / 1e3),
            ),
            ("reached goal".to_string(), o.reached_end.to_string()),
            (
                "time".to_string(),
                format!("{:.3} h", o.endurance_s / 3600.0),
            ),
            (
                "energy used".to_string(),
                format!("{:.1} kJ", o.energy_used_j / 1e3),
            ),
        ];
        let maps = route_maps(spec, &r);
        let charts = auv_io::figures::plan_figures(&r.mission, &o.segments);
        a.outputs
            .emit_with_maps(&sc.name, &rows, Some(&table), &maps, &charts)?;
    }
    if let Some(out) = &a.write_scenario {
        let text = std::fs::read_to_string(&a.scenario)
            .map_err(|e| BadInput(format!("{}: cannot read: {e}", a.scenario.display())))?;
        let dir = a.scenario.parent().unwrap_or(Path::new("."));
        let out_dir = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        crate::report::make_dir(out_dir, "--write-scenario")?;
        let body = route_scenario_text(
            &a.scenario.display().to_string(),
            &text,
            dir,
            out_dir,
            spec,
            &r,
        )?;
        auv_io::output::write_atomic(out, body).map_err(|e| {
            BadInput(format!(
                "--write-scenario: cannot write {}: {e}",
                out.display()
            ))
        })?;
    }
    if a.json {
        let j = RouteJson::new(&sc.name, &r);
        return emit(&format!("{}\n", serde_json::to_string_pretty(&j)?));
    }
    emit(&table)
}
