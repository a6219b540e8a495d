//! `choose`: mission choices compared by planning each in full (the directions along the
//! path, its start points, launch times), and what `choose` prints: the JSON object of the
//! contract (`docs/scenario.md`, "choose") and a table per group.

use crate::Error;
use std::fmt::Write;

/// What `choose` compares (its flags; the Python package's `choose` arguments).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChooseRequest {
    /// The two directions along the path.
    pub directions: bool,
    /// The start points (a closed loop's waypoints; an out-and-back's ends).
    pub starts: bool,
    /// Launch times `[from, to, step]` (s).
    pub launch_window: Option<[f64; 3]>,
}

/// One group of compared alternatives: what is chosen, each alternative planned, the best.
pub type Comparison = (&'static str, Vec<auv_core::plan::choose::Compared>, usize);

impl ChooseRequest {
    /// Plans the alternatives asked for (nothing asked: the directions, and the start points
    /// when the path has them); `file` names the scenario in errors.
    /// A request that does not fit the scenario names its argument (`starts`,
    /// `launch_window`); a plan that fails is [`Error::Plan`].
    pub fn compare(&self, sc: &auv_io::Scenario, file: &str) -> Result<Vec<Comparison>, Error> {
        use auv_core::plan::choose::{compare, directions, launch_times, start_points};
        let m = &sc.mission;
        let mut groups = Vec::new();
        let starts = start_points(m, &sc.base_path, sc.out_and_back);
        let none_asked = !self.directions && !self.starts && self.launch_window.is_none();
        if self.directions || none_asked {
            groups.push(("direction", directions(m)));
        }
        if self.starts || (none_asked && starts.is_some()) {
            match starts {
                Some(s) => groups.push(("start", s)),
                None => {
                    return Err(Error::argument(
                        "starts",
                        format!("{file}: the path is neither a closed loop nor an out-and-back (return_to_start)"),
                    ))
                }
            }
        }
        if let Some(w @ [from, to, step]) = self.launch_window {
            crate::sweep::launch_steps(w).map_err(|why| Error::argument("launch_window", why))?;
            groups.push(("launch_time", launch_times(m, from, to, step)));
        }
        let settings = auv_core::plan::optimal::Settings::default();
        let mut out = Vec::with_capacity(groups.len());
        for (what, alts) in &groups {
            let (res, best) = compare(alts, &*sc.planner, sc.objective, &settings)
                .map_err(|e| Error::plan(file, e))?;
            out.push((*what, res, best));
        }
        Ok(out)
    }
}

/// `choose --json` of `results` for the scenario `sc`, as text (with its final line end).
pub fn choose_json(sc: &auv_io::Scenario, results: &[Comparison]) -> String {
    let j = ChooseJson {
        comparisons: results
            .iter()
            .map(|(what, res, best)| ComparisonJson::new(what, res, *best))
            .collect(),
        mode: sc.planner.name(),
        name: &sc.name,
    };
    format!(
        "{}\n",
        serde_json::to_string_pretty(&j).expect("JSON of plain values")
    )
}

/// `choose --json`: the scripting contract of a comparison (`docs/scenario.md`). Fields are in
/// the order the contract has always printed them (alphabetical).
#[derive(Debug, serde::Serialize)]
pub struct ChooseJson<'a> {
    /// One group per kind of choice (direction, start point, launch time).
    pub comparisons: Vec<ComparisonJson<'a>>,
    /// The planner.
    pub mode: &'a str,
    /// The scenario's name.
    pub name: &'a str,
}

/// One group of alternatives.
#[derive(Debug, serde::Serialize)]
pub struct ComparisonJson<'a> {
    /// The best alternative's label.
    pub best: &'a str,
    /// The alternatives.
    pub options: Vec<OptionJson<'a>>,
    /// What is chosen: `direction`, `start_point`, `launch_time`.
    pub what: &'a str,
}

/// One alternative's outcome.
#[derive(Debug, serde::Serialize)]
pub struct OptionJson<'a> {
    /// Mission time at the stop (s).
    pub endurance_s: f64,
    /// Energy used (J).
    pub energy_used_j: f64,
    /// The alternative's label.
    pub label: &'a str,
    /// Distance run along the path (m).
    pub range_m: f64,
    /// Whether the end of the path was reached.
    pub reached_end: bool,
    /// Why it stopped.
    pub stop_reason: &'static str,
    /// Transients paid.
    pub transients: usize,
}

impl<'a> ComparisonJson<'a> {
    /// The group `what` of compared alternatives `res`, `best` the index of the best.
    pub fn new(what: &'a str, res: &'a [auv_core::plan::choose::Compared], best: usize) -> Self {
        Self {
            best: &res[best].label,
            options: res
                .iter()
                .map(|c| {
                    let o = &c.report.outcome;
                    OptionJson {
                        endurance_s: o.endurance_s,
                        energy_used_j: o.energy_used_j,
                        label: &c.label,
                        range_m: o.range_m,
                        reached_end: o.reached_end,
                        stop_reason: o.stop_reason.as_str(),
                        transients: o.transients,
                    }
                })
                .collect(),
            what,
        }
    }
}

/// The readable tables of `choose`: one per group, each alternative against the best.
pub fn choose_table(sc: &auv_io::Scenario, results: &[Comparison]) -> String {
    let mut text = String::new();
    for (what, res, best) in results {
        let best = *best;
        let _ = writeln!(text, "{} ({} mode), {}:", sc.name, sc.planner.name(), what);
        let _ = writeln!(
            text,
            "  {:<28} {:>10} {:>10} {:>12} {:>8} {:>12}",
            "option", "range_km", "time_h", "energy_kJ", "end", "vs best"
        );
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
            let _ = writeln!(
                text,
                "  {:<28} {:>10.3} {:>10.3} {:>12.1} {:>8} {:>12}",
                c.label,
                o.range_m / 1e3,
                o.endurance_s / 3600.0,
                o.energy_used_j / 1e3,
                if o.reached_end { "yes" } else { "no" },
                vs
            );
        }
        let _ = writeln!(text);
    }
    text
}
