//! `plan`: the speed schedule of a scenario by its planner, the robust schedule over its
//! ensemble, and what `plan` prints (the JSON object of the contract, or the table with the
//! paper's rule beside the optimal plan).

use crate::plan_report::{parse_statistic, plan_table, robust_table, PlanJson, ScenarioPlan};
use crate::Error;
use auv_core::plan::optimal::Settings;
use auv_core::plan::Mode;
use auv_io::Scenario;

/// Plans the scenario `sc` (named `src` in errors): its planner on its mission, and on a
/// scenario with an `[ensemble]` the robust schedule by `robust` (`reach_probability`,
/// `range_quantile:Q`, `off`; `None`: the scenario's `[ensemble] robust`).
///
/// ```
/// let text = r#"
/// [power]
/// hotel_w = 20.0
/// propulsion_coefficient = 24.0
/// max_speed_mps = 2.0
/// [battery]
/// initial_energy_j = 1.728e6
/// [path]
/// straight_m = 50000.0
/// [planner]
/// mode = "optimal"
/// "#;
/// let sc = auv_app::Source::text("s.toml", text, ".").read(auv_app::Sections::Path)?;
/// let p = auv_app::plan::plan(&sc, "s.toml", None)?;
/// assert!(p.report.outcome.range_m > 1e3 && p.report.outcome.range_m <= 50_000.0);
/// let e = auv_app::plan::plan(&sc, "s.toml", Some("median")).err().unwrap();
/// assert!(e.is_bad_input() && e.to_string().starts_with("robust: `median`"));
/// # Ok::<(), auv_app::Error>(())
/// ```
pub fn plan(sc: &Scenario, src: &str, robust: Option<&str>) -> Result<ScenarioPlan, Error> {
    plan_with_progress(sc, src, robust, &|_, _| {})
}

/// [`plan`], calling `progress` with the robust planner's units of work done and their total
/// (not called without an ensemble: one plan is quick).
pub fn plan_with_progress(
    sc: &Scenario,
    src: &str,
    robust: Option<&str>,
    progress: auv_core::plan::Progress<'_>,
) -> Result<ScenarioPlan, Error> {
    let statistic = robust
        .map(parse_statistic)
        .transpose()
        .map_err(|e| Error::argument("robust", e))?;
    crate::plan_report::plan_scenario(sc, statistic, progress).map_err(|e| Error::plan(src, e))
}

/// The JSON object `plan --json` prints for the plan `p` of `sc`.
pub fn json(sc: &Scenario, p: &ScenarioPlan) -> PlanJson {
    PlanJson::new(&sc.name, &sc.mission, sc.objective, &p.report).with_robust(p.robust.as_ref())
}

/// The table `plan` prints for the plan `p` of `sc` (named `src`): the schedule, with the
/// optimal planner the paper's rule beside it, and the robust schedule when there is one.
pub fn text(sc: &Scenario, src: &str, p: &ScenarioPlan) -> Result<String, Error> {
    let report = &p.report;
    let mut text = plan_table(&sc.name, &sc.mission, sc.objective, report);
    if sc.planner.name() == "optimal" {
        let paper = auv_core::plan::optimal::plan(
            &sc.mission,
            Mode::Paper,
            sc.objective,
            &Settings::default(),
        )
        .map_err(|e| Error::plan(src, e))?;
        let (r, q) = (report.outcome.range_m, paper.outcome.range_m);
        text.push_str(&format!(
            "\npaper's rule: {:.3} km, {:.1} kJ; optimal: {:+.3} km ({:+.2} %), {:+.1} kJ",
            q / 1e3,
            paper.outcome.energy_used_j / 1e3,
            (r - q) / 1e3,
            if q > 0.0 { 100.0 * (r - q) / q } else { 0.0 },
            (report.outcome.energy_used_j - paper.outcome.energy_used_j) / 1e3
        ));
    }
    if let Some(r) = &p.robust {
        text.push_str(&robust_table(r));
    }
    Ok(text)
}
