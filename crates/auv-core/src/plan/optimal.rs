//! The globally optimal planner.
//!
//! Take arc length `s` as the independent variable and mission time `t` as the state:
//! `dt/ds = 1/g(u; s, t)`, energy `dE/ds = (P(u) + alpha_b)/g`. Pontryagin's minimum
//! principle with the co-state `mu` of time (the value of time, W) gives the Hamiltonian
//! `H = (P(u) + alpha_b + mu) / g(u)`: at every point the optimal water speed is the
//! range-optimal speed for the current of the moment with the hotel load raised by `mu`
//! (the paper's rule is the special case `mu = 0`). The co-state evolves as
//! `dmu/ds = -dH/dt = (P + alpha_b + mu) (dg/dt) / g^2`, so `mu` is constant while the current
//! does not change in time (which is why the myopic rule is exact for currents frozen in
//! time, errata 5 of `docs/paper-notes.md`), and at an abrupt change in time `mu` jumps so that `H` is
//! continuous. Every optimal schedule is therefore a member of a one-parameter family of
//! extremals, indexed by the value of time at launch `mu0`; the transient energies of eq. 22,
//! deadlines and the battery's end only decide which member is best.
//!
//! The planner runs each member exactly (see [`super::propagate`]) and searches `mu0`
//! globally: a scan of the whole family (initial speeds from the slowest that makes headway
//! to the fastest, and beyond on both sides), then golden-section refinement around the best
//! local maxima. The schedules of the paper's rule and of the best constant speed are
//! evaluated too, so the result is never worse than either. For continuously varying currents
//! the integration step is halved until the range changes by less than 0.1 %, and the
//! remaining change is reported as the discretization error.

use super::best_speed::{extra_load_for_speed, PathComponents};
use super::planner::{audit_failed, audited, halvings, refined, report, Planner, Registration};
use super::propagate::{run, Options, Policy};
use super::{Mission, Mode, Objective, Outcome, PlanError};
use std::sync::Arc;

/// Settings of the optimal planner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Members of the family scanned (over initial speeds).
    pub scan_points: usize,
    /// Local maxima refined by golden section.
    pub refine_maxima: usize,
    /// Golden-section iterations per maximum.
    pub refine_iterations: usize,
    /// Integration settings for continuously varying currents (the initial resolution).
    pub options: Options,
    /// Target relative discretization error of the range.
    pub target_relative_error: f64,
    /// Halvings of the integration step allowed to reach the target.
    pub max_halvings: usize,
    /// Also search constant speeds (so the result is never worse than any); off for the
    /// outer loop's real-time re-plans.
    pub baselines: bool,
    /// Also evaluate the paper's rule (so the result is never worse than it). Off to test the
    /// extremal search on its own, and for a route's schedule (`super::route`: the myopic
    /// rule ignores deadlines, and its sailing past the end of a forecast would fail a plan
    /// whose route was kept inside the data).
    pub paper_baseline: bool,
    /// Edges between numbers of transients bisected per family, for currents constant between
    /// events (see `maximize`); 0 for the outer loop's real-time re-plans.
    pub edges: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            scan_points: 64,
            refine_maxima: 3,
            refine_iterations: 32,
            options: Options::default(),
            target_relative_error: 1e-3,
            max_halvings: 4,
            baselines: true,
            paper_baseline: true,
            edges: 2,
        }
    }
}

/// Which schedule the planner chose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    /// An extremal with this initial value of time (W).
    Extremal(f64),
    /// The paper's rule was as good.
    Paper,
    /// A constant speed was as good (m/s).
    Constant(f64),
}

/// A plan with its quality report.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanReport {
    /// The schedule and what it achieves.
    pub outcome: Outcome,
    /// The planner's name (`constant`, `paper`, `optimal`, or a registered one's).
    pub planner: &'static str,
    /// Where the optimal schedule came from (`None` for `constant` and `paper`).
    pub source: Option<Source>,
    /// Estimated error of `range_m` from discretization and search (m).
    pub range_error_m: f64,
    /// Estimated error of `energy_used_j` from discretization and search (J).
    pub energy_error_j: f64,
    /// Schedules evaluated.
    pub evaluations: usize,
}

/// How good an outcome is for an objective: larger is better. Reaching the end beats not
/// reaching it; among schedules that reach it, less energy is better; among those that do not,
/// more range. For `MinEnergy` with a deadline, arriving late ranks between the two.
pub fn score(m: &Mission, objective: Objective, o: &Outcome) -> f64 {
    let l = m.path.length_m();
    let remaining = (m.budget_j() - o.energy_used_j).max(0.0) / m.budget_j().max(1e-300);
    if !o.reached_end {
        return o.range_m;
    }
    match objective {
        Objective::MaxRange | Objective::MinEnergy { deadline_s: None } => l * (2.0 + remaining),
        Objective::MinEnergy {
            deadline_s: Some(d),
        } => {
            if o.endurance_s <= d * (1.0 + 1e-12) + 1e-9 {
                l * (3.0 + remaining)
            } else {
                l * (1.0 + 1.0 / (1.0 + (o.endurance_s - d) / 3600.0))
            }
        }
    }
}

/// Plans the mission with the built-in planner `mode` (the objective matters to `optimal`
/// only), and audits the plan (see [`super::audit`]): a plan whose independent re-evaluation
/// disagrees by more than `settings.target_relative_error` is refined by halving the
/// integration step, and refused with [`PlanError::AuditFailed`] if no refinement gets there.
/// The same as `mode.planner().plan(m, objective, settings)`; any [`Planner`] plans the same
/// way.
///
/// ```
/// use auv_core::current::Alternating;
/// use auv_core::plan::along::{CurrentKind, PathCurrent};
/// use auv_core::plan::optimal::{plan, Settings};
/// use auv_core::plan::path::Path;
/// use auv_core::plan::power::Cubic;
/// use auv_core::plan::{Mission, Mode, Objective};
/// use auv_core::Vector3;
/// use std::sync::Arc;
///
/// // The paper's case study: 1728 kJ, P = 20 W + 24 u^3, +-0.2 m/s reversing every 6 h,
/// // 50 kJ lost at each reversal.
/// let mission = Mission {
///     path: Path::straight(100_000.0)?,
///     current: PathCurrent::new(CurrentKind::Alternating(Alternating {
///         velocities_ned_mps: vec![Vector3::new(0.2, 0.0, 0.0), Vector3::new(-0.2, 0.0, 0.0)],
///         period_s: 21_600.0,
///     })),
///     power: Arc::new(Cubic { hotel_w: 20.0, coefficient: 24.0, max_speed_mps: 2.0 }),
///     leakage_w: 0.0,
///     initial_energy_j: 1.728e6,
///     final_energy_j: 0.0,
///     transient_j: 50e3,
/// };
/// let settings = Settings::default();
/// let optimal = plan(&mission, Mode::Optimal, Objective::MaxRange, &settings)?;
/// let paper = plan(&mission, Mode::Paper, Objective::MaxRange, &settings)?;
/// assert!(optimal.outcome.range_m > paper.outcome.range_m); // +3.5 % (README, case 3)
/// assert!(optimal.range_error_m <= 1e-3 * optimal.outcome.range_m); // the audit's verdict
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan(
    m: &Mission,
    mode: Mode,
    objective: Objective,
    settings: &Settings,
) -> Result<PlanReport, PlanError> {
    mode.planner().plan(m, objective, settings)
}

/// The globally optimal planner: the best member of the extremal family, never worse than the
/// paper's rule or the best constant speed (see the module's documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Optimal;

impl Planner for Optimal {
    fn name(&self) -> &'static str {
        "optimal"
    }

    fn plan(
        &self,
        m: &Mission,
        objective: Objective,
        settings: &Settings,
    ) -> Result<PlanReport, PlanError> {
        optimal(m, objective, settings)
    }
}

/// `mode = "optimal"`: no settings besides the objective.
pub const REGISTRATION: Registration = Registration {
    name: "optimal",
    keys: &[],
    build: |_| Ok(Arc::new(Optimal)),
};

/// Maps the search parameter `x` to an initial value of time: `x` in `[0, 1]` spans the
/// initial speeds from the slowest with headway to the fastest; beyond, `mu0` keeps falling
/// (`x < 0`) or rising (`x > 1`) by `span` per half unit.
struct Family {
    u_lo: f64,
    u_max: f64,
    comps: PathComponents,
    span: f64,
    leak: f64,
}

impl Family {
    fn mu0(&self, m: &Mission, x: f64) -> f64 {
        let power = m.power.as_ref();
        let eps = 1e-6;
        let at = |f: f64| {
            let u = self.u_lo + (self.u_max - self.u_lo) * (eps + (1.0 - 2.0 * eps) * f);
            extra_load_for_speed(power, u, self.comps) - self.leak
        };
        if x < 0.0 {
            at(0.0) + x / 0.5 * self.span
        } else if x > 1.0 {
            at(1.0) + (x - 1.0) / 0.5 * self.span
        } else {
            at(x)
        }
    }
}

fn optimal(
    m: &Mission,
    objective: Objective,
    settings: &Settings,
) -> Result<PlanReport, PlanError> {
    let mut opt = settings.options;
    let mut evaluations = 0usize;
    let levels = halvings(m, settings);
    let mut last = None;
    for level in 0..=levels {
        let candidates = search(m, objective, settings, &opt, &mut evaluations)?;
        // The best candidate, refined until it passes its audit; at the finest step, the best
        // candidate that passes.
        let tries = if level == levels { candidates.len() } else { 1 };
        for &(policy, _) in candidates.iter().take(tries) {
            let (outcome, a) = audited(m, policy, &opt)?;
            evaluations += 1;
            if a.passes(m, &outcome, settings.target_relative_error) {
                let source = match policy {
                    Policy::Extremal { mu0_w } => Source::Extremal(mu0_w),
                    Policy::Paper => Source::Paper,
                    Policy::Constant(u) => Source::Constant(u),
                    // The search sails constant water speeds, never ground speeds.
                    Policy::ConstantGround(g) => Source::Constant(g),
                    Policy::ByDistance(_) => unreachable!("the search flies no fixed schedule"),
                };
                return Ok(report(outcome, a, "optimal", Some(source), evaluations));
            }
            if last.is_none() {
                last = Some((outcome, a));
            }
        }
        opt = refined(&opt);
    }
    let (o, a) = last.expect("at least one candidate");
    Err(audit_failed(&o, &a, settings))
}

/// The best schedule of the extremal family, the paper's rule and the best constant speed,
/// best first, with their scores.
fn search(
    m: &Mission,
    objective: Objective,
    settings: &Settings,
    opt: &Options,
    evaluations: &mut usize,
) -> Result<Vec<(Policy<'static>, f64)>, PlanError> {
    let inner = Options {
        record: false,
        ..*opt
    };
    // A schedule that leaves the current's data (a forecast's time span, its area) is not a
    // candidate; the paper's rule must stay inside it, or the plan fails.
    let mut eval = |p: Policy| -> Result<(f64, Outcome), PlanError> {
        *evaluations += 1;
        match run(m, p, &inner) {
            Ok(o) => Ok((score(m, objective, &o), o)),
            Err(PlanError::Current(_)) if p != Policy::Paper => Ok((
                f64::NEG_INFINITY,
                Outcome {
                    range_m: 0.0,
                    endurance_s: 0.0,
                    energy_used_j: 0.0,
                    reached_end: false,
                    stop_reason: super::StopReason::NoHeadway,
                    transients: 0,
                    segments: Vec::new(),
                },
            )),
            Err(e) => Err(e),
        }
    };
    let power = m.power.as_ref();
    let u_max = power.max_speed_mps();
    let path = &m.path;
    let c0 = m.current.components(path, path.leg_at(0.0), 0.0, 1e-9)?;
    let u_lo = c0.min_headway_speed().max(power.min_speed_mps().min(u_max));
    // Edges between numbers of transients are searched where they are cheap and common: in
    // currents constant between events (reversals, stretches).
    let edges = if m.piecewise_constant() {
        settings.edges
    } else {
        0
    };
    // Candidates, each with its score.
    let mut out: Vec<(Policy, f64)> = Vec::with_capacity(3);
    if settings.paper_baseline || u_lo >= u_max {
        out.push((Policy::Paper, eval(Policy::Paper)?.0));
    }
    if u_lo >= u_max {
        // No headway at launch: every schedule ends where it starts.
        return Ok(out);
    }
    // Constant speeds: scan then golden section.
    if settings.baselines {
        let const_policy = |x: f64| Policy::Constant(u_lo + (u_max - u_lo) * x.clamp(1e-9, 1.0));
        let (score, policy, _) = maximize(
            &mut eval,
            &const_policy,
            0.0,
            1.0,
            Scan {
                points: 24,
                maxima: 1,
                iterations: 30,
                edges,
            },
        )?;
        out.push((policy, score));
    }
    // The extremal family.
    let fam = Family {
        u_lo,
        u_max,
        comps: c0,
        span: 20.0 * (power.power_w(u_max) + m.leakage_w),
        leak: m.leakage_w,
    };
    let ext_policy = |x: f64| Policy::Extremal {
        mu0_w: fam.mu0(m, x),
    };
    let (score, policy, _) = maximize(
        &mut eval,
        &ext_policy,
        -0.5,
        1.5,
        Scan {
            points: settings.scan_points,
            maxima: settings.refine_maxima,
            iterations: settings.refine_iterations,
            edges,
        },
    )?;
    // The member with no value of time at launch (the myopic rule's, for a current frozen in
    // time), which a scan over initial speeds can step over when a measured curve's optimum
    // sits on a knot for a whole range of loads.
    let (score, policy) = {
        let p0 = Policy::Extremal { mu0_w: 0.0 };
        let s0 = eval(p0)?.0;
        if s0 > score {
            (s0, p0)
        } else {
            (score, policy)
        }
    };
    // Best first; ties go to the extremal (the planner's own schedule), then to the paper's
    // rule.
    out.insert(0, (policy, score));
    out.sort_by(|a, b| b.1.total_cmp(&a.1));
    Ok(out)
}

/// How [`maximize`] searches: scan points, local maxima refined, golden-section iterations,
/// edges between numbers of transients bisected.
#[derive(Clone, Copy)]
struct Scan {
    points: usize,
    maxima: usize,
    iterations: usize,
    edges: usize,
}

/// Maximizes `eval(policy(x))` over `x` in `[a, b]`: a scan of `n` points, then golden-section
/// search on the brackets of the `k` best local maxima. Returns the best seen.
fn maximize<E, F>(
    eval: &mut E,
    policy: &F,
    a: f64,
    b: f64,
    how: Scan,
) -> Result<(f64, Policy<'static>, Outcome), PlanError>
where
    E: FnMut(Policy) -> Result<(f64, Outcome), PlanError>,
    F: Fn(f64) -> Policy<'static>,
{
    let Scan {
        points: n,
        maxima: k,
        iterations,
        edges: edges_max,
    } = how;
    let n = n.max(3);
    let xs: Vec<f64> = (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect();
    let mut scores = Vec::with_capacity(n);
    let mut best: Option<(f64, Policy, Outcome)> = None;
    let keep = |s: f64,
                p: Policy<'static>,
                o: Outcome,
                best: &mut Option<(f64, Policy<'static>, Outcome)>| {
        if best.as_ref().is_none_or(|b| s > b.0) {
            *best = Some((s, p, o));
        }
    };
    let mut transients = Vec::with_capacity(n);
    for &x in &xs {
        let p = policy(x);
        let (s, o) = eval(p)?;
        scores.push(s);
        transients.push(o.transients);
        keep(s, p, o, &mut best);
    }
    // Where the number of transients changes between two scan points the score jumps, and the
    // best schedule is often at the edge (arriving, or emptying the battery, just before a
    // change of the current): bisect for each edge, the better side kept (the best two edges,
    // by the better score of their two points, `edges_max` at most).
    let mut edges: Vec<usize> = (0..n - 1)
        .filter(|&i| transients[i] != transients[i + 1])
        .collect();
    edges.sort_by(|&i, &j| {
        scores[j]
            .max(scores[j + 1])
            .total_cmp(&scores[i].max(scores[i + 1]))
    });
    edges.truncate(edges_max);
    for &i in &edges {
        let t_lo = transients[i];
        // Each point bisected is a candidate too.
        crate::numeric::try_bisect::<PlanError>((xs[i], xs[i + 1]), 16, |mid| {
            let p = policy(mid);
            let (s, o) = eval(p)?;
            let same = o.transients == t_lo;
            keep(s, p, o, &mut best);
            Ok(same)
        })?;
    }
    // Local maxima of the scan (plateaus count once), best first.
    let mut maxima: Vec<usize> = (0..n)
        .filter(|&i| {
            let l = if i > 0 {
                scores[i - 1]
            } else {
                f64::NEG_INFINITY
            };
            let r = if i + 1 < n {
                scores[i + 1]
            } else {
                f64::NEG_INFINITY
            };
            scores[i] >= l && scores[i] > r || (scores[i] > l && scores[i] >= r)
        })
        .collect();
    maxima.sort_by(|&i, &j| scores[j].total_cmp(&scores[i]));
    maxima.truncate(k);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for &i in &maxima {
        let mut lo = xs[i.saturating_sub(1)];
        let mut hi = xs[(i + 1).min(n - 1)];
        let mut x1 = hi - phi * (hi - lo);
        let mut x2 = lo + phi * (hi - lo);
        let (mut f1, o1) = eval(policy(x1))?;
        keep(f1, policy(x1), o1, &mut best);
        let (mut f2, o2) = eval(policy(x2))?;
        keep(f2, policy(x2), o2, &mut best);
        for _ in 0..iterations {
            if f1 >= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - phi * (hi - lo);
                let (f, o) = eval(policy(x1))?;
                f1 = f;
                keep(f, policy(x1), o, &mut best);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + phi * (hi - lo);
                let (f, o) = eval(policy(x2))?;
                f2 = f;
                keep(f, policy(x2), o, &mut best);
            }
        }
    }
    Ok(best.expect("at least one evaluation"))
}
