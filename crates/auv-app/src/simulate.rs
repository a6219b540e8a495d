//! `simulate`: the 6-DOF closed loop along a scenario's path, following the planner's speed
//! schedule in the scenario's current, as every front end runs it: the mission checked and
//! planned ([`prepare`]), its size checked ([`Run::check_size`]), flown tick by tick with an
//! observer of the samples and a hook a front end polls for interruption ([`Run::fly`]), and
//! its `summary.json` ([`Run::summary_json`]).

use crate::simulate_out::{check_run_size, SummaryJson};
use crate::Error;
use auv_core::sim::closed_loop::{Observer, Summary};
use auv_core::sim::mission::{Prepared, SetupError};
use auv_io::Scenario;
use std::time::{Duration, Instant};

/// A simulation ready to fly: the scenario's mission checked and planned at launch.
pub struct Run<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// Its name in errors (the file, or `<dict>`).
    pub src: &'a str,
    /// The vehicle's name.
    pub vehicle: String,
    /// The mission checked and planned.
    pub prepared: Prepared,
}

/// Checks and plans the mission of `sc` (named `src`): it needs a `[vehicle]`; a setup that
/// cannot fly (too much energy for the pack, a path too sharp, an unstable control rate)
/// names its key; a launch plan that fails is [`Error::Plan`].
pub fn prepare<'a>(sc: &'a Scenario, src: &'a str) -> Result<Run<'a>, Error> {
    let Some(vehicle) = &sc.vehicle else {
        return Err(auv_io::InputError::key(
            src,
            "vehicle",
            "missing: simulate needs a [vehicle] (preset or file)",
        )
        .into());
    };
    let prepared = sc.mission_sim()?.prepare().map_err(|e| match e {
        SetupError::Plan(p) => Error::plan(src, p),
        e => auv_io::InputError::key(src, e.key().unwrap_or("path"), e.to_string()).into(),
    })?;
    Ok(Run {
        scenario: sc,
        src,
        vehicle: vehicle.params.name.clone(),
        prepared,
    })
}

/// How often [`Run::fly`] looks at the clock (control ticks), and how often it then calls
/// its poll (wall time): about 20 times a second, whatever the steps per tick.
const CLOCK_TICKS: u64 = 64;
const POLL_EVERY: Duration = Duration::from_millis(50);

impl Run<'_> {
    /// Refuses a run beyond the limits on integration steps and, when its time series is
    /// kept (`series`), on output rows, saying how to run it anyway (`allow`: "pass
    /// --allow-large").
    pub fn check_size(&self, series: bool, allow: &str) -> Result<(), Error> {
        Ok(check_run_size(
            self.src,
            &self.prepared,
            &self.scenario.simulation,
            series,
            allow,
        )?)
    }

    /// Whether the vehicle's fins and propeller have states (three more columns).
    pub fn with_actuators(&self) -> bool {
        self.prepared.vehicle().kind.body().is_some()
    }

    /// Flies the mission to its end, each sample given to `observer`; `poll` is called about
    /// 20 times a second of wall time, and an error from it stops the run (an interrupt).
    pub fn fly<E>(
        &mut self,
        observer: &mut impl Observer,
        mut poll: impl FnMut() -> Result<(), E>,
    ) -> Result<Summary, E> {
        let mut sim = self.prepared.simulation();
        let (mut ticks, mut last) = (0u64, Instant::now());
        while sim.step(observer).is_none() {
            ticks += 1;
            if ticks % CLOCK_TICKS == 0 && last.elapsed() >= POLL_EVERY {
                poll()?;
                last = Instant::now();
            }
        }
        Ok(sim.summary())
    }

    /// `summary.json` of the flown `summary`.
    pub fn summary_json(&self, summary: &Summary) -> SummaryJson {
        let sc = self.scenario;
        SummaryJson::new(
            &sc.name,
            &self.vehicle,
            sc.mission.initial_energy_j,
            summary,
            &self.prepared.launch,
            &self.prepared.outer_loop.replans_s,
            &self.prepared.outer_loop.changes_s,
        )
    }

    /// A numerical failure is not a result: the run's outputs say what happened, this error
    /// says it failed (`None` when it did not).
    pub fn failure(&self, summary: &Summary) -> Option<Error> {
        summary.stop_reason.is_failure().then(|| {
            Error::Failed(format!(
                "{}: the simulation failed ({}): {}",
                self.src,
                summary.stop_reason.as_str(),
                summary.fault.as_deref().unwrap_or("no detail")
            ))
        })
    }
}
