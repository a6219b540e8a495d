//! The `paper` planner: Section 4 of the paper as published (steps 5-7). Whenever the current
//! changes, the water speed that would maximize the range if the present current lasted to the
//! end: the corrected closed forms of eq. 28-31 ([`super::best_speed::best_speed`]). Myopic, and
//! optimal only for currents frozen in time (errata 5 of `docs/paper-notes.md`).

use super::best_speed::{best_speed, PathComponents};
use super::optimal::{PlanReport, Settings};
use super::planner::{audited_policy, InFlight, ParamError, Params, Planner, Registration};
use super::propagate::Policy;
use super::{Mission, Objective, PlanError};
use std::sync::Arc;

/// The paper's myopic rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Paper;

impl Planner for Paper {
    fn name(&self) -> &'static str {
        "paper"
    }

    fn plan(
        &self,
        m: &Mission,
        _: Objective,
        settings: &Settings,
    ) -> Result<PlanReport, PlanError> {
        audited_policy(m, Policy::Paper, self.name(), settings)
    }

    fn in_flight(&self) -> InFlight {
        InFlight::Rule(rule)
    }
}

/// The range-optimal water speed for the current of the moment.
fn rule(m: &Mission, c: PathComponents) -> Option<f64> {
    best_speed(m.power.as_ref(), m.leakage_w, c)
        .ok()
        .map(|b| b.water_speed_mps)
}

/// `mode = "paper"`: no settings.
pub const REGISTRATION: Registration = Registration {
    name: "paper",
    keys: &[],
    build,
};

fn build(_: &Params) -> Result<Arc<dyn Planner>, ParamError> {
    Ok(Arc::new(Paper))
}
