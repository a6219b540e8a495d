//! What `plan` prints: the JSON object of the contract (`docs/scenario.md`) and a readable table.

use auv_core::plan::optimal::PlanReport;
use auv_core::plan::robust::{Distribution, MemberOutcome, RobustReport, Statistic};
use auv_core::plan::{Mission, Objective, Segment};
use serde::Serialize;
use std::fmt::Write;

/// One segment of the schedule, as in the contract.
#[derive(Serialize)]
pub struct SegmentJson {
    start_s: f64,
    end_s: f64,
    start_m: f64,
    end_m: f64,
    water_speed_mps: f64,
    ground_speed_mps: f64,
    power_w: f64,
    energy_end_j: f64,
    transient_j: f64,
}

impl From<&Segment> for SegmentJson {
    fn from(s: &Segment) -> Self {
        Self {
            start_s: s.start_s,
            end_s: s.end_s,
            start_m: s.start_m,
            end_m: s.end_m,
            water_speed_mps: s.water_speed_mps,
            ground_speed_mps: s.ground_speed_mps,
            power_w: s.power_w,
            energy_end_j: s.energy_end_j,
            transient_j: s.transient_j,
        }
    }
}

/// What a plan achieved, as every report of one gives it (`summary.json`'s `planned`, the
/// route's schedule and its straight line).
#[derive(Serialize)]
pub struct OutcomeJson {
    mode: &'static str,
    range_m: f64,
    endurance_s: f64,
    energy_used_j: f64,
    reached_end: bool,
    stop_reason: &'static str,
}

impl OutcomeJson {
    /// The outcome of `r`.
    pub fn new(r: &PlanReport) -> Self {
        let o = &r.outcome;
        Self {
            mode: r.planner,
            range_m: o.range_m,
            endurance_s: o.endurance_s,
            energy_used_j: o.energy_used_j,
            reached_end: o.reached_end,
            stop_reason: o.stop_reason.as_str(),
        }
    }
}

/// The `plan --json` object.
#[derive(Serialize)]
pub struct PlanJson {
    name: String,
    mode: &'static str,
    objective: &'static str,
    deadline_s: Option<f64>,
    deadline_met: Option<bool>,
    range_m: f64,
    endurance_s: f64,
    energy_used_j: f64,
    reached_end: bool,
    stop_reason: &'static str,
    path_length_m: f64,
    transients: usize,
    range_error_m: f64,
    energy_error_j: f64,
    segments: Vec<SegmentJson>,
    /// On a scenario with an `[ensemble]`: the robust schedule (see [`RobustJson`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    robust: Option<RobustJson>,
}

/// The contract's name of an objective.
pub fn objective_name(o: Objective) -> &'static str {
    match o {
        Objective::MaxRange => "max_range",
        Objective::MinEnergy { .. } => "min_energy",
    }
}

/// The objective's deadline (s), and whether `o` met it (reached the end by then, to
/// rounding); `(None, None)` without one.
pub fn deadline(objective: Objective, o: &auv_core::plan::Outcome) -> (Option<f64>, Option<bool>) {
    let deadline_s = match objective {
        Objective::MinEnergy { deadline_s } => deadline_s,
        Objective::MaxRange => None,
    };
    (
        deadline_s,
        deadline_s.map(|d| o.reached_end && o.endurance_s <= d * (1.0 + 1e-12)),
    )
}

impl PlanJson {
    /// The JSON view of a plan.
    pub fn new(name: &str, m: &Mission, objective: Objective, r: &PlanReport) -> Self {
        let o = &r.outcome;
        let (deadline_s, deadline_met) = deadline(objective, o);
        Self {
            name: name.to_string(),
            mode: r.planner,
            objective: objective_name(objective),
            deadline_s,
            deadline_met,
            range_m: o.range_m,
            endurance_s: o.endurance_s,
            energy_used_j: o.energy_used_j,
            reached_end: o.reached_end,
            stop_reason: o.stop_reason.as_str(),
            path_length_m: m.path.length_m(),
            transients: o.transients,
            range_error_m: r.range_error_m,
            energy_error_j: r.energy_error_j,
            segments: o.segments.iter().map(SegmentJson::from).collect(),
            robust: None,
        }
    }

    /// With the robust schedule over the scenario's ensemble.
    pub fn with_robust(mut self, r: Option<&RobustReport>) -> Self {
        self.robust = r.map(|r| RobustJson::new(r, self.path_length_m));
        self
    }
}

/// A plan, and on a scenario with an `[ensemble]` (unless its `robust` is `"off"`) the robust
/// schedule over its members: what `plan` prints.
pub struct ScenarioPlan {
    /// The plan in the scenario's `[current]` (its `[forecast]` when given), by its planner.
    pub report: PlanReport,
    /// The robust schedule, when there is an ensemble.
    pub robust: Option<RobustReport>,
}

/// Plans the scenario as `plan` does: its planner on its mission, and the robust schedule
/// over its ensemble by `statistic` (`None`: the scenario's `[ensemble] robust`;
/// `Some(None)`: none), its progress reported to `progress`.
pub fn plan_scenario(
    sc: &auv_io::Scenario,
    statistic: Option<Option<Statistic>>,
    progress: auv_core::plan::Progress<'_>,
) -> Result<ScenarioPlan, auv_core::plan::PlanError> {
    let settings = auv_core::plan::optimal::Settings::default();
    let report = sc.planner.plan(&sc.mission, sc.objective, &settings)?;
    let robust = match statistic.unwrap_or(sc.robust) {
        Some(st) if !sc.ensemble.is_empty() => Some(auv_core::plan::robust::robust_with_progress(
            &sc.member_missions(),
            sc.objective,
            &settings,
            st,
            progress,
        )?),
        _ => None,
    };
    Ok(ScenarioPlan { report, robust })
}

/// A distribution over the members.
#[derive(Serialize)]
pub struct DistributionJson {
    p_reach_end: f64,
    range_q10_m: f64,
    range_q50_m: f64,
    range_q90_m: f64,
    range_at_q_m: f64,
    mean_energy_used_j: f64,
}

impl From<&Distribution> for DistributionJson {
    fn from(d: &Distribution) -> Self {
        Self {
            p_reach_end: d.p_reach_end,
            range_q10_m: d.range_q_m[0],
            range_q50_m: d.range_q_m[1],
            range_q90_m: d.range_q_m[2],
            range_at_q_m: d.range_at_q_m,
            mean_energy_used_j: d.mean_energy_used_j,
        }
    }
}

/// One schedule's outcome in one member's current.
#[derive(Serialize)]
pub struct MemberJson {
    range_m: f64,
    energy_used_j: f64,
    endurance_s: f64,
    reached_end: bool,
    stop_reason: &'static str,
}

impl From<&MemberOutcome> for MemberJson {
    fn from(o: &MemberOutcome) -> Self {
        Self {
            range_m: o.range_m,
            energy_used_j: o.energy_used_j,
            endurance_s: o.endurance_s,
            reached_end: o.reached_end,
            stop_reason: auv_core::plan::StopReason::name_or_error(o.stop_reason),
        }
    }
}

/// A stretch of a schedule by distance.
#[derive(Serialize)]
pub struct StretchJson {
    start_m: f64,
    end_m: f64,
    water_speed_mps: f64,
}

/// A candidate's summary.
#[derive(Serialize)]
pub struct CandidateJson {
    label: String,
    #[serde(flatten)]
    distribution: DistributionJson,
}

/// `plan --json`'s `robust` object (`docs/scenario.md`).
#[derive(Serialize)]
pub struct RobustJson {
    statistic: &'static str,
    range_quantile: Option<f64>,
    what: &'static str,
    members: usize,
    chosen: String,
    distribution: DistributionJson,
    per_member: Vec<MemberJson>,
    schedule: Vec<StretchJson>,
    perfect_information: DistributionJson,
    value_of_perfect_information: f64,
    candidates: Vec<CandidateJson>,
}

impl RobustJson {
    /// The JSON view of a robust report on a path of `length_m`.
    pub fn new(r: &RobustReport, length_m: f64) -> Self {
        let c = r.chosen();
        Self {
            statistic: r.statistic.name(),
            range_quantile: match r.statistic {
                Statistic::RangeQuantile(q) => Some(q),
                Statistic::ReachProbability => None,
            },
            what: "the best of a candidate set (each member's optimum, the ensemble mean's optimum and the paper's rule on it, constant speeds), each flown as water speed against distance in every member's current; not a stochastic optimum",
            members: c.outcomes.len(),
            chosen: c.label.clone(),
            distribution: (&c.distribution).into(),
            per_member: c.outcomes.iter().map(MemberJson::from).collect(),
            schedule: c
                .schedule
                .stretches(length_m)
                .into_iter()
                .map(|(a, b, u)| StretchJson {
                    start_m: a,
                    end_m: b,
                    water_speed_mps: u,
                })
                .collect(),
            perfect_information: (&r.perfect_information).into(),
            value_of_perfect_information: r.value_of_perfect_information(),
            candidates: r
                .candidates
                .iter()
                .map(|c| CandidateJson {
                    label: c.label.clone(),
                    distribution: (&c.distribution).into(),
                })
                .collect(),
        }
    }
}

/// The readable robust section of `plan`: every candidate over the members, the choice and
/// the value of perfect information.
pub fn robust_table(r: &RobustReport) -> String {
    let mut s = String::new();
    let stat = match r.statistic {
        Statistic::RangeQuantile(q) => format!("the {:.0} % quantile of range", 100.0 * q),
        Statistic::ReachProbability => "the probability of reaching the end".to_string(),
    };
    let c = r.chosen();
    let _ = writeln!(
        s,
        "\n\nrobust schedule over {} members, by {stat} (then the least mean energy):",
        c.outcomes.len()
    );
    let _ = writeln!(
        s,
        "  the best of {} candidates, each flown as water speed against distance in every member; not a stochastic optimum",
        r.candidates.len()
    );
    let _ = writeln!(
        s,
        "  {:<28} {:>8} {:>9} {:>9} {:>9} {:>11}",
        "candidate", "p_end", "q10_km", "q50_km", "q90_km", "mean_kJ"
    );
    for (i, k) in r.candidates.iter().enumerate() {
        let d = &k.distribution;
        let _ = writeln!(
            s,
            "  {:<28} {:>8.3} {:>9.3} {:>9.3} {:>9.3} {:>11.1}{}",
            k.label,
            d.p_reach_end,
            d.range_q_m[0] / 1e3,
            d.range_q_m[1] / 1e3,
            d.range_q_m[2] / 1e3,
            d.mean_energy_used_j / 1e3,
            if i == r.chosen { "  <- chosen" } else { "" }
        );
    }
    let p = &r.perfect_information;
    let _ = writeln!(
        s,
        "  {:<28} {:>8.3} {:>9.3} {:>9.3} {:>9.3} {:>11.1}",
        "(each member's own optimum)",
        p.p_reach_end,
        p.range_q_m[0] / 1e3,
        p.range_q_m[1] / 1e3,
        p.range_q_m[2] / 1e3,
        p.mean_energy_used_j / 1e3
    );
    let vpi = r.value_of_perfect_information();
    let _ = writeln!(
        s,
        "  value of perfect information: {}, and {:.1} kJ less mean energy",
        match r.statistic {
            Statistic::RangeQuantile(_) => format!("{:+.3} km", vpi / 1e3),
            Statistic::ReachProbability => format!("{vpi:+.3} in probability"),
        },
        (c.distribution.mean_energy_used_j - p.mean_energy_used_j) / 1e3
    );
    s
}

/// A readable summary of a plan: totals, then the schedule (long schedules are shortened to
/// their first and last rows).
pub fn plan_table(name: &str, m: &Mission, objective: Objective, r: &PlanReport) -> String {
    let o = &r.outcome;
    let mut s = String::new();
    let _ = writeln!(s, "scenario     {name}");
    let _ = writeln!(
        s,
        "mode         {} (objective {})",
        r.planner,
        objective_name(objective)
    );
    let _ = writeln!(
        s,
        "range        {:.3} km of {:.3} km ({})",
        o.range_m / 1e3,
        m.path.length_m() / 1e3,
        if o.reached_end {
            "end of path reached".to_string()
        } else {
            format!("stopped: {}", o.stop_reason.as_str())
        }
    );
    let _ = writeln!(s, "endurance    {:.3} h", o.endurance_s / 3600.0);
    let _ = writeln!(
        s,
        "energy used  {:.1} kJ of {:.1} kJ usable",
        o.energy_used_j / 1e3,
        m.budget_j() / 1e3
    );
    let _ = writeln!(
        s,
        "transients   {} ({:.1} kJ each)",
        o.transients,
        m.transient_j / 1e3
    );
    let _ = writeln!(
        s,
        "error est.   {:.3} m, {:.3} J",
        r.range_error_m, r.energy_error_j
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>9} {:>9} {:>10} {:>10} {:>9} {:>9} {:>8} {:>11}",
        "start_h", "end_h", "start_km", "end_km", "water_m/s", "ground_m/s", "power_W", "energy_kJ"
    );
    let n = o.segments.len();
    for (i, g) in o.segments.iter().enumerate() {
        if n > 24 && i == 10 {
            let _ = writeln!(s, "{:>9} ({} more segments)", "...", n - 20);
        }
        if n > 24 && (10..n - 10).contains(&i) {
            continue;
        }
        let _ = writeln!(
            s,
            "{:>9.3} {:>9.3} {:>10.3} {:>10.3} {:>9.4} {:>10.4} {:>8.2} {:>11.1}",
            g.start_s / 3600.0,
            g.end_s / 3600.0,
            g.start_m / 1e3,
            g.end_m / 1e3,
            g.water_speed_mps,
            g.ground_speed_mps,
            g.power_w,
            g.energy_end_j / 1e3
        );
    }
    s
}

/// Parses `--robust` (and the Python package's `robust=`): `reach_probability`,
/// `range_quantile:Q` (0 < Q < 1) or `off`.
pub fn parse_statistic(s: &str) -> Result<Option<Statistic>, String> {
    let s = s.trim();
    match s {
        "reach_probability" => Ok(Some(Statistic::ReachProbability)),
        "off" => Ok(None),
        _ => match s
            .strip_prefix("range_quantile:")
            .map(|q| q.trim().parse::<f64>())
        {
            Some(Ok(q)) if q > 0.0 && q < 1.0 => Ok(Some(Statistic::RangeQuantile(q))),
            _ => Err(format!(
                "`{s}`: expected reach_probability, range_quantile:Q with 0 < Q < 1, or off"
            )),
        },
    }
}
