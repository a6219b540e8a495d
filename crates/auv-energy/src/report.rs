//! `--plot DIR` and `--report FILE.html`, shared by `plan`, `route`, `simulate` and `case-study`.

use crate::BadInput;
use anyhow::Result;
use auv_io::plots::{html_report, svg, write, Chart, Map};
use std::path::{Path, PathBuf};

/// Where figures and the report go.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct Outputs {
    /// Write the figures (PNG and SVG) into this directory.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Write a self-contained HTML report (summary table, figures inline as SVG).
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
}

impl Outputs {
    /// Whether anything is asked for (so figures are only computed when needed).
    pub fn any(&self) -> bool {
        self.plot.is_some() || self.report.is_some()
    }

    /// Draws `charts` into the plot directory and/or the report.
    pub fn emit(
        &self,
        title: &str,
        rows: &[(String, String)],
        pre: Option<&str>,
        charts: &[Chart],
    ) -> Result<()> {
        self.emit_with_maps(title, rows, pre, &[], charts)
    }

    /// [`Self::emit`] with maps drawn first.
    pub fn emit_with_maps(
        &self,
        title: &str,
        rows: &[(String, String)],
        pre: Option<&str>,
        maps: &[Map],
        charts: &[Chart],
    ) -> Result<()> {
        if let Some(dir) = &self.plot {
            make_dir(dir, "--plot")?;
            for m in maps {
                write(m, dir)?;
            }
            for c in charts {
                write(c, dir)?;
            }
        }
        if let Some(file) = &self.report {
            let figs = maps
                .iter()
                .map(|m| Ok((m.title.clone(), svg(m)?)))
                .chain(charts.iter().map(|c| Ok((c.title.clone(), svg(c)?))))
                .collect::<Result<Vec<_>, auv_io::plots::PlotError>>()?;
            if let Some(parent) = file.parent().filter(|p| !p.as_os_str().is_empty()) {
                make_dir(parent, "--report")?;
            }
            auv_io::output::write_atomic(file, html_report(title, rows, pre, &figs))
                .map_err(|e| BadInput(format!("--report: cannot write {}: {e}", file.display())))?;
        }
        Ok(())
    }
}

/// Creates `dir`, naming the flag on failure.
pub fn make_dir(dir: &Path, flag: &str) -> Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| BadInput(format!("{flag}: cannot create {}: {e}", dir.display())))?;
    Ok(())
}
