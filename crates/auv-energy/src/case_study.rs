//! `auv-energy case-study`: the paper's Section 4.1, nine cases, by its rule and by the
//! optimal planner.

use crate::{args, emit, BadInput};
use anyhow::{Context, Result};
use auv_app::case_study::{csv, json, run as run_cases, table, CaseStudy};
use std::path::PathBuf;

/// Flags of `case-study`.
#[derive(clap::Args, Debug)]
pub struct CaseStudyArgs {
    /// Write case_study.json and case_study.csv into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    outputs: crate::report::Outputs,
    /// Hours between reversals of the current in the reversing cases.
    #[arg(long, value_name = "H", default_value = "6", value_parser = args::period_h, allow_hyphen_values = true)]
    period_h: f64,
}

/// Runs `case-study`.
pub fn run(a: CaseStudyArgs) -> Result<()> {
    let CaseStudy { rows, curves } = run_cases(a.period_h)?;
    let charts = auv_io::figures::case_study_figures(&curves);
    let text = table(&rows, a.period_h);
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)
            .map_err(|e| BadInput(format!("--out: cannot create {}: {e}", dir.display())))?;
        let write = |name: &str, text: String| {
            let p = dir.join(name);
            auv_io::output::write_atomic(&p, text)
                .with_context(|| format!("writing {}", p.display()))
        };
        write("case_study.json", json(&rows, a.period_h))?;
        write("case_study.csv", csv(&rows))?;
        for c in &charts {
            auv_io::plots::write(c, dir)?;
        }
    }
    if a.outputs.any() {
        let summary: Vec<(String, String)> = rows
            .iter()
            .map(|r| {
                (
                    format!("case {}: {}", r.case, r.label),
                    format!(
                        "{:.3} km by the paper's rule, {:.3} km optimal ({:+.2} %)",
                        r.range_m / 1e3,
                        r.optimal_range_m / 1e3,
                        r.gain_percent()
                    ),
                )
            })
            .collect();
        a.outputs.emit(
            "The paper's case study (Section 4.1)",
            &summary,
            Some(&text),
            &charts,
        )?;
    }
    emit(&text)
}
