//! The planner seam: a [`Planner`] turns a [`Mission`] into an audited [`PlanReport`], and says
//! how the outer loop flies it ([`InFlight`]). The built-in planners are
//! [`super::constant::Constant`], [`super::paper::Paper`] and [`super::optimal::Optimal`]; the
//! scenario file selects one by name through [`REGISTRY`].
//!
//! A new planner is one file (a type implementing [`Planner`], and a [`Registration`] that
//! builds it from the scenario's `[planner]` numbers) and one line in [`REGISTRY`]:
//!
//! ```
//! use auv_core::plan::optimal::{PlanReport, Settings};
//! use auv_core::plan::planner::{audited_policy, Planner};
//! use auv_core::plan::propagate::Policy;
//! use auv_core::plan::{Mission, Objective, PlanError};
//!
//! /// Sails at 90 % of the vehicle's fastest water speed.
//! #[derive(Debug)]
//! struct NinetyPercent;
//!
//! impl Planner for NinetyPercent {
//!     fn name(&self) -> &'static str {
//!         "ninety_percent"
//!     }
//!     fn plan(&self, m: &Mission, _: Objective, s: &Settings) -> Result<PlanReport, PlanError> {
//!         let u = 0.9 * m.power.max_speed_mps();
//!         // Run, record and audit the schedule (refused if the audit fails).
//!         audited_policy(m, Policy::Constant(u), self.name(), s)
//!     }
//! }
//!
//! let m = Mission {
//!     path: auv_core::plan::path::Path::straight(20_000.0)?,
//!     current: auv_core::plan::along::PathCurrent::new(
//!         auv_core::plan::along::CurrentKind::Uniform(auv_core::Vector3::new(0.1, 0.0, 0.0)),
//!     ),
//!     power: std::sync::Arc::new(auv_core::plan::power::Cubic {
//!         hotel_w: 20.0,
//!         coefficient: 24.0,
//!         max_speed_mps: 2.0,
//!     }),
//!     leakage_w: 0.0,
//!     initial_energy_j: 1.728e6,
//!     final_energy_j: 0.0,
//!     transient_j: 0.0,
//! };
//! let r = NinetyPercent.plan(&m, Objective::MaxRange, &Settings::default())?;
//! assert_eq!(r.planner, "ninety_percent");
//! assert!(r.outcome.range_m > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::best_speed::PathComponents;
use super::optimal::{PlanReport, Settings};
use super::propagate::{run, Options, Policy};
use super::{Mission, Objective, Outcome, PlanError};
use crate::plan::audit::{audit, Audit};
use std::sync::Arc;

/// A way to choose the water speed along a fixed path.
pub trait Planner: Send + Sync + std::fmt::Debug {
    /// The contract's name (`mode` in the scenario file and in `plan --json`).
    fn name(&self) -> &'static str;

    /// The audited plan of `m` for `objective` (planners that have no objective ignore it).
    /// Every returned plan has passed [`super::audit`]; a schedule that does not is refined or
    /// refused with [`PlanError::AuditFailed`].
    fn plan(
        &self,
        m: &Mission,
        objective: Objective,
        settings: &Settings,
    ) -> Result<PlanReport, PlanError>;

    /// How the outer loop flies this planner on board (the paper's Fig. 4); by default it flies
    /// the plan's schedule and re-plans the rest of the path on each detected change.
    fn in_flight(&self) -> InFlight {
        InFlight::Replan
    }
}

/// What the outer loop does with a planner in flight (see [`crate::sim::outer_loop`]).
#[derive(Clone, Copy, Debug)]
pub enum InFlight {
    /// Fly the plan's schedule (holding station where it holds); after a detected change of
    /// the current, re-plan the rest of the path with [`Planner::plan`] on the forecast
    /// corrected by the estimate.
    Replan,
    /// A rule on the current of the moment: at each update of the estimate, the water speed
    /// the rule gives for the estimated current along the path (`None`: keep the last); a
    /// detected change counts as a re-plan. The paper's steps 5-7.
    Rule(fn(&Mission, PathComponents) -> Option<f64>),
    /// One water speed (m/s), whatever the estimate.
    WaterSpeed(f64),
    /// One speed over ground along the path (m/s): the water speed follows the estimate.
    GroundSpeed(f64),
}

/// A planner's numeric settings from the scenario's `[planner]` table (every key but `mode`,
/// `objective` and `deadline_s`), by key, already finite and within the bounds of
/// `auv_io::limits`.
#[derive(Clone, Copy, Debug)]
pub struct Params<'a> {
    /// The keys and their values.
    pub values: &'a [(String, f64)],
    /// The vehicle's fastest water speed (m/s), for checks.
    pub max_speed_mps: f64,
    /// The vehicle's slowest water speed (m/s), for checks (zero for one that can hold
    /// station).
    pub min_speed_mps: f64,
}

impl Params<'_> {
    /// The value of `key`, if given.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.values.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }
}

/// Why a planner's settings are refused: the key (inside `[planner]`) and the reason.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{key}: {reason}")]
pub struct ParamError {
    /// The key inside `[planner]`.
    pub key: &'static str,
    /// Why.
    pub reason: String,
}

/// How a planner enters the registry: its name, the `[planner]` keys it reads, and how it is
/// built from them.
#[derive(Clone, Copy, Debug)]
pub struct Registration {
    /// The `mode` that selects it.
    pub name: &'static str,
    /// The `[planner]` keys it reads besides `mode`, `objective` and `deadline_s`.
    pub keys: &'static [&'static str],
    /// Builds it from those keys' values.
    pub build: fn(&Params) -> Result<Arc<dyn Planner>, ParamError>,
}

/// The planners a scenario can name, in the order of the documentation.
pub const REGISTRY: &[Registration] = &[
    super::optimal::REGISTRATION,
    super::paper::REGISTRATION,
    super::constant::REGISTRATION,
];

/// The registered planner called `name`.
pub fn find(name: &str) -> Option<&'static Registration> {
    REGISTRY.iter().find(|r| r.name == name)
}

/// The names in [`REGISTRY`], for messages: `optimal, paper or constant`.
pub fn names() -> String {
    let n: Vec<&str> = REGISTRY.iter().map(|r| r.name).collect();
    match n.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// Plans one fixed [`Policy`] as a planner should: runs it with the schedule recorded, audits
/// it, halves the integration step (where propagation is not exact) until the audit passes,
/// and refuses it with [`PlanError::AuditFailed`] if it never does.
pub fn audited_policy(
    m: &Mission,
    policy: Policy,
    planner: &'static str,
    settings: &Settings,
) -> Result<PlanReport, PlanError> {
    let mut opt = settings.options;
    let mut evaluations = 0;
    let mut last = None;
    for _ in 0..=halvings(m, settings) {
        let (outcome, a) = audited(m, policy, &opt)?;
        evaluations += 1;
        if a.passes(m, &outcome, settings.target_relative_error) {
            return Ok(report(outcome, a, planner, None, evaluations));
        }
        last = Some((outcome, a));
        opt = refined(&opt);
    }
    let (o, a) = last.expect("at least one attempt");
    Err(audit_failed(&o, &a, settings))
}

/// Step halvings worth trying: none where propagation is exact.
pub(crate) fn halvings(m: &Mission, settings: &Settings) -> usize {
    if m.piecewise_constant() {
        0
    } else {
        settings.max_halvings
    }
}

/// The same settings at half the step.
pub(crate) fn refined(opt: &Options) -> Options {
    Options {
        step_m: opt.step_m / 2.0,
        max_step_s: opt.max_step_s / 2.0,
        ..*opt
    }
}

/// Runs `policy` with its schedule recorded, and audits it.
pub(crate) fn audited(
    m: &Mission,
    policy: Policy,
    opt: &Options,
) -> Result<(Outcome, Audit), PlanError> {
    let mut outcome = run(
        m,
        policy,
        &Options {
            record: true,
            ..*opt
        },
    )?;
    outcome.segments.shrink_to_fit();
    let a = audit(m, &outcome)?;
    Ok((outcome, a))
}

/// The report of an outcome that passed its audit `a`.
pub(crate) fn report(
    outcome: Outcome,
    a: Audit,
    planner: &'static str,
    source: Option<super::optimal::Source>,
    evaluations: usize,
) -> PlanReport {
    PlanReport {
        outcome,
        planner,
        source,
        range_error_m: a.range_error_m,
        energy_error_j: a.energy_error_j,
        evaluations,
    }
}

/// The refusal of an outcome that failed its audit `a`.
pub(crate) fn audit_failed(o: &Outcome, a: &Audit, settings: &Settings) -> PlanError {
    PlanError::AuditFailed {
        range_m: o.range_m,
        energy_j: o.energy_used_j,
        audited_range_m: a.range_m,
        audited_energy_j: a.energy_used_j,
        range_error_m: a.range_error_m,
        energy_error_j: a.energy_error_j,
        tolerance: settings.target_relative_error,
    }
}
