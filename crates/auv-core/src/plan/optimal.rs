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
//! time, errata 5 of the notes), and at an abrupt change in time `mu` jumps so that `H` is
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

use super::optimum::{extra_load_for_speed, PathComponents};
use super::propagate::{run, Options, Policy};
use super::{Mission, Mode, Objective, Outcome, PlanError};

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
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            scan_points: 64,
            refine_maxima: 3,
            refine_iterations: 48,
            options: Options::default(),
            target_relative_error: 1e-3,
            max_halvings: 4,
            baselines: true,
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
    /// The mode asked for.
    pub mode: Mode,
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

/// Plans the mission in `mode` (the objective matters to `optimal` only).
pub fn plan(
    m: &Mission,
    mode: Mode,
    objective: Objective,
    settings: &Settings,
) -> Result<PlanReport, PlanError> {
    let opt = settings.options;
    let policy = match mode {
        Mode::Optimal => return optimal(m, objective, settings),
        Mode::Paper => Policy::Paper,
        Mode::Constant(u) => Policy::Constant(u),
        Mode::ConstantGround(g) => Policy::ConstantGround(g),
    };
    let outcome = run(m, policy, &opt)?;
    let err = step_error(m, policy, &opt, &outcome)?;
    Ok(PlanReport {
        outcome,
        mode,
        source: None,
        range_error_m: err.0,
        energy_error_j: err.1,
        evaluations: 2,
    })
}

/// Change of range and energy when the integration step is halved (zero for exact
/// propagation).
fn step_error(
    m: &Mission,
    policy: Policy,
    opt: &Options,
    o: &Outcome,
) -> Result<(f64, f64), PlanError> {
    if m.current.is_piecewise_constant() {
        return Ok((0.0, 0.0));
    }
    let fine = Options {
        record: false,
        step_m: opt.step_m / 2.0,
        max_step_s: opt.max_step_s / 2.0,
    };
    let f = run(m, policy, &fine)?;
    Ok((
        (f.range_m - o.range_m).abs(),
        (f.energy_used_j - o.energy_used_j).abs(),
    ))
}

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
    let mut halvings = 0usize;
    loop {
        let (best_policy, best) = search(m, objective, settings, &opt, &mut evaluations)?;
        let mut outcome = run(
            m,
            best_policy,
            &Options {
                record: true,
                ..opt
            },
        )?;
        evaluations += 1;
        // Compare with the same schedule at half the step.
        let (dr, de) = step_error(m, best_policy, &opt, &outcome)?;
        evaluations += usize::from(!m.current.is_piecewise_constant());
        let range_scale = outcome.range_m.max(1.0);
        let converged = dr <= settings.target_relative_error * range_scale
            && de <= settings.target_relative_error * outcome.energy_used_j.max(1.0);
        if converged || halvings >= settings.max_halvings || m.current.is_piecewise_constant() {
            debug_assert_eq!(outcome.range_m, best.range_m);
            let source = match best_policy {
                Policy::Extremal { mu0_w } => Source::Extremal(mu0_w),
                Policy::Paper => Source::Paper,
                Policy::Constant(u) => Source::Constant(u),
                // The search sails constant water speeds, never ground speeds.
                Policy::ConstantGround(_) => unreachable!("not a search candidate"),
            };
            outcome.segments.shrink_to_fit();
            return Ok(PlanReport {
                outcome,
                mode: Mode::Optimal,
                source: Some(source),
                range_error_m: dr,
                energy_error_j: de,
                evaluations,
            });
        }
        opt.step_m /= 2.0;
        opt.max_step_s /= 2.0;
        halvings += 1;
    }
}

/// The best schedule of the extremal family, the paper's rule and constant speeds.
fn search(
    m: &Mission,
    objective: Objective,
    settings: &Settings,
    opt: &Options,
    evaluations: &mut usize,
) -> Result<(Policy, Outcome), PlanError> {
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
    // Baselines: the paper's rule.
    let (s_paper, o_paper) = eval(Policy::Paper)?;
    let mut best = (s_paper, Policy::Paper, o_paper);
    let power = m.power.as_ref();
    let u_max = power.max_speed_mps();
    let path = &m.path;
    let c0 = m.current.components(path, path.leg_at(0.0), 0.0, 1e-9)?;
    let u_lo = c0.min_headway_speed();
    if u_lo >= u_max {
        // No headway at launch: every schedule ends where it starts.
        return Ok((best.1, best.2));
    }
    // Constant speeds: scan then golden section.
    if settings.baselines {
        let const_policy = |x: f64| Policy::Constant(u_lo + (u_max - u_lo) * x.clamp(1e-9, 1.0));
        let const_best = maximize(&mut eval, &const_policy, 0.0, 1.0, 24, 1, 40)?;
        if const_best.0 > best.0 {
            best = const_best;
        }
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
    let ext_best = maximize(
        &mut eval,
        &ext_policy,
        -0.5,
        1.5,
        settings.scan_points,
        settings.refine_maxima,
        settings.refine_iterations,
    )?;
    // Ties go to the extremal (the planner's own schedule).
    if ext_best.0 >= best.0 {
        best = ext_best;
    }
    Ok((best.1, best.2))
}

/// Maximizes `eval(policy(x))` over `x` in `[a, b]`: a scan of `n` points, then golden-section
/// search on the brackets of the `k` best local maxima. Returns the best seen.
fn maximize<E, F>(
    eval: &mut E,
    policy: &F,
    a: f64,
    b: f64,
    n: usize,
    k: usize,
    iterations: usize,
) -> Result<(f64, Policy, Outcome), PlanError>
where
    E: FnMut(Policy) -> Result<(f64, Outcome), PlanError>,
    F: Fn(f64) -> Policy,
{
    let n = n.max(3);
    let xs: Vec<f64> = (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect();
    let mut scores = Vec::with_capacity(n);
    let mut best: Option<(f64, Policy, Outcome)> = None;
    let keep = |s: f64, p: Policy, o: Outcome, best: &mut Option<(f64, Policy, Outcome)>| {
        if best.as_ref().is_none_or(|b| s > b.0) {
            *best = Some((s, p, o));
        }
    };
    for &x in &xs {
        let p = policy(x);
        let (s, o) = eval(p)?;
        scores.push(s);
        keep(s, p, o, &mut best);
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
