//! `auv-energy choose`: compare mission choices (direction, start point, launch time) by
//! planning each in full.

use crate::{args, emit, BadInput};
use anyhow::Result;
use auv_io::plan_report::{choose_json, ChooseError, ChooseRequest};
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
    let request = ChooseRequest {
        directions: a.directions,
        starts: a.starts,
        launch_window: a.launch_window,
    };
    let results = request
        .compare(&sc, &a.scenario.display().to_string())
        .map_err(|e| match e {
            ChooseError::Plan(p) => crate::plan_error(&a.scenario, p),
            ChooseError::Request(arg, why) => BadInput::flag(arg, why).into(),
        })?;
    if a.json {
        return emit(&choose_json(&sc, &results));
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
