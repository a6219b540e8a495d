//! `auv-energy choose`: compare mission choices (direction, start point, launch time) by
//! planning each in full.

use crate::{args, emit, BadInput};
use anyhow::Result;
use auv_core::plan::choose::{compare, directions, launch_times, start_points, Alternative};
use auv_core::plan::optimal::Settings;
use auv_io::plan_report::{ChooseJson, ComparisonJson};
use std::fmt::Write;
use std::path::PathBuf;

/// Flags of `choose`.
#[derive(clap::Args, Debug)]
pub struct ChooseArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// Compare the two directions along the path.
    #[arg(long)]
    directions: bool,
    /// Compare start points (each waypoint of a closed loop; either end of an out-and-back).
    #[arg(long)]
    starts: bool,
    /// Compare launch times FROM to TO every STEP (s, into the current's time axis).
    #[arg(long, value_name = "FROM,TO,STEP", value_parser = args::numbers::<3>, allow_hyphen_values = true)]
    launch_window: Option<[f64; 3]>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    json: bool,
}

/// Runs `choose`.
pub fn run(a: ChooseArgs) -> Result<()> {
    let sc = crate::load_scenario(&a.scenario)?;
    let m = &sc.mission;
    let mut groups: Vec<(&str, Vec<Alternative>)> = Vec::new();
    let starts = start_points(m, &sc.base_path, sc.out_and_back);
    let none_asked = !a.directions && !a.starts && a.launch_window.is_none();
    if a.directions || none_asked {
        groups.push(("direction", directions(m)));
    }
    if a.starts || (none_asked && starts.is_some()) {
        match starts {
            Some(s) => groups.push(("start", s)),
            None => {
                return Err(BadInput(format!(
                    "--starts: {}: the path is neither a closed loop nor an out-and-back (return_to_start)",
                    a.scenario.display()
                ))
                .into())
            }
        }
    }
    if let Some([from, to, step]) = a.launch_window {
        if !(step > 0.0 && to >= from) {
            return Err(BadInput(format!(
                "--launch-window: need FROM <= TO and STEP > 0, got {from},{to},{step}"
            ))
            .into());
        }
        if (to - from) / step > 10_000.0 {
            return Err(BadInput("--launch-window: more than 10000 launch times".into()).into());
        }
        groups.push(("launch_time", launch_times(m, from, to, step)));
    }
    let settings = Settings::default();
    let mut results = Vec::with_capacity(groups.len());
    for (what, alts) in &groups {
        let (res, best) = compare(alts, &*sc.planner, sc.objective, &settings)
            .map_err(|e| crate::plan_error(&a.scenario, e))?;
        results.push((*what, res, best));
    }
    if a.json {
        let j = ChooseJson {
            comparisons: results
                .iter()
                .map(|(what, res, best)| ComparisonJson::new(what, res, *best))
                .collect(),
            mode: sc.planner.name(),
            name: &sc.name,
        };
        return emit(&format!("{}\n", serde_json::to_string_pretty(&j)?));
    }
    let mut text = String::new();
    for (what, res, best) in &results {
        let best = *best;
        writeln!(text, "{} ({} mode), {}:", sc.name, sc.planner.name(), what)?;
        writeln!(
            text,
            "  {:<28} {:>10} {:>10} {:>12} {:>8} {:>12}",
            "option", "range_km", "time_h", "energy_kJ", "end", "vs best"
        )?;
        let b = &res[best].report.outcome;
        for (i, c) in res.iter().enumerate() {
            let o = &c.report.outcome;
            let vs = if i == best {
                "best".to_string()
            } else if b.reached_end && o.reached_end {
                format!(
                    "{:+.2} % energy",
                    100.0 * (o.energy_used_j - b.energy_used_j) / b.energy_used_j
                )
            } else {
                format!(
                    "{:+.2} % range",
                    100.0 * (o.range_m - b.range_m) / b.range_m.max(1e-9)
                )
            };
            writeln!(
                text,
                "  {:<28} {:>10.3} {:>10.3} {:>12.1} {:>8} {:>12}",
                c.label,
                o.range_m / 1e3,
                o.endurance_s / 3600.0,
                o.energy_used_j / 1e3,
                if o.reached_end { "yes" } else { "no" },
                vs
            )?;
        }
        writeln!(text)?;
    }
    emit(&text)
}
