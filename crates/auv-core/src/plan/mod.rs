//! The energy optimizer: the speed schedule along a fixed path that takes the vehicle
//! farthest before the battery reaches its reserve (or to the end with the least energy).
//!
//! The battery energy falls as `dE/dt = -(P(u) + alpha_b)` (the corrected eq. 10-14: hotel,
//! propulsion and leakage together in the power curve) and by `Delta E_trans` at each abrupt
//! change of the current (eq. 22). The vehicle moves along the path at ground speed
//! `w + sqrt(u^2 - w_perp^2)`. Three ways to choose the water speed `u`:
//!
//! - `constant`: one water speed throughout (or one ground speed, the water speed following
//!   the current);
//! - `paper`: Section 4 as published (steps 5-7): whenever the current changes, the speed that
//!   would maximize range if the present current lasted to the end (myopic);
//! - `optimal`: the globally optimal schedule, see [`optimal`].
//!
//! Every plan is audited before it is returned: [`audit`] flies the schedule again by an
//! independent integration, and a plan it does not reproduce within 0.1 % is refined or
//! refused ([`PlanError::AuditFailed`]).
//!
//! Modules: [`power`] (power curves), [`best_speed`] (the best speed for a current: closed forms and 1-D optima), [`path`],
//! [`along`] (the current seen along the path), [`propagate`] (running a schedule exactly),
//! [`costate`] (the value of time), [`planner`] (the seam and its registry), the planners
//! [`constant`], [`paper`] and [`optimal`], [`audit`], [`choose`] (mission choices).

pub mod along;
pub mod audit;
pub mod best_speed;
pub mod case_study;
pub mod choose;
pub mod constant;
pub mod costate;
pub mod ensemble;
pub mod optimal;
pub mod paper;
pub mod path;
pub mod planner;
pub mod power;
pub mod propagate;
pub mod robust;
pub mod route;
pub mod sweep;

/// A long computation's progress, for a front end to show: called with the units of work done
/// and their total, from any thread, `done` counting up but not always in order.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

use along::PathCurrent;
use path::Path;
use power::PowerModel;
use std::sync::Arc;

/// Everything the planner needs to know about a mission.
#[derive(Clone)]
pub struct Mission {
    /// The fixed path.
    pub path: Path,
    /// The current along it.
    pub current: PathCurrent,
    /// Electrical power against water speed (hotel included).
    pub power: Arc<dyn PowerModel>,
    /// Battery self-discharge `alpha_b` (W).
    pub leakage_w: f64,
    /// Battery energy at launch `E_0` (J).
    pub initial_energy_j: f64,
    /// Reserve kept at the end `E_e` (J).
    pub final_energy_j: f64,
    /// Energy lost at each abrupt change of the current, `Delta E_trans` (J, eq. 22).
    pub transient_j: f64,
}

impl std::fmt::Debug for Mission {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mission")
            .field("path", &self.path.points())
            .field("current", &self.current)
            .field("hotel_w", &self.power.hotel_w())
            .field("cubic_coefficient", &self.power.cubic_coefficient())
            .field("max_speed_mps", &self.power.max_speed_mps())
            .field("leakage_w", &self.leakage_w)
            .field("initial_energy_j", &self.initial_energy_j)
            .field("final_energy_j", &self.final_energy_j)
            .field("transient_j", &self.transient_j)
            .finish()
    }
}

impl Mission {
    /// Usable energy `E_0 - E_e` (J).
    pub fn budget_j(&self) -> f64 {
        self.initial_energy_j - self.final_energy_j
    }

    /// Whether the current's along- and cross-path components are constant between events
    /// (corners, stretch ends, reversals), so that a schedule runs exactly without
    /// integration: a current constant between events on straight legs. On a geodesic the
    /// direction turns along each leg, and so do the components.
    pub fn piecewise_constant(&self) -> bool {
        self.current.is_piecewise_constant() && !self.path.is_geodesic()
    }
}

/// Why a planned mission ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The battery reached its reserve `E_e`.
    Battery,
    /// The end of the path was reached.
    EndOfPath,
    /// The current is stronger than the vehicle can make headway against.
    NoHeadway,
}

impl StopReason {
    /// The contract's name: `battery`, `end_of_path`, `no_headway`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Battery => "battery",
            Self::EndOfPath => "end_of_path",
            Self::NoHeadway => "no_headway",
        }
    }

    /// The stop named `name` in the contract ([`Self::as_str`]), if it is one.
    pub fn parse(name: &str) -> Option<Self> {
        [Self::Battery, Self::EndOfPath, Self::NoHeadway]
            .into_iter()
            .find(|s| s.as_str() == name)
    }

    /// The name of a plan's stop in the tables: its stop, or `error` when the plan failed
    /// (`None`).
    pub fn name_or_error(stop: Option<Self>) -> &'static str {
        stop.map_or("error", |s| s.as_str())
    }
}

/// A stretch of the plan sailed at one water speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Mission time at the start (s).
    pub start_s: f64,
    /// Mission time at the end (s).
    pub end_s: f64,
    /// Arc length at the start (m).
    pub start_m: f64,
    /// Arc length at the end (m).
    pub end_m: f64,
    /// Speed through the water (m/s).
    pub water_speed_mps: f64,
    /// Mean speed over ground along the path (m/s).
    pub ground_speed_mps: f64,
    /// Battery power drawn: power curve plus leakage (W).
    pub power_w: f64,
    /// Transient energy paid at the start of this segment (J).
    pub transient_j: f64,
    /// Battery energy at the end (J).
    pub energy_end_j: f64,
}

/// The result of running a schedule along the path.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Distance run along the path (m).
    pub range_m: f64,
    /// Mission time at the stop (s).
    pub endurance_s: f64,
    /// `E_0 - E_b` at the stop (J).
    pub energy_used_j: f64,
    /// Whether the end of the path was reached.
    pub reached_end: bool,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// Number of transients paid.
    pub transients: usize,
    /// The schedule (empty when not recorded).
    pub segments: Vec<Segment>,
}

/// The built-in planners, for code that names one (a scenario file selects any registered
/// [`planner::Planner`] by name, see [`planner::REGISTRY`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// One water speed (m/s).
    Constant(f64),
    /// One speed over ground along the path (m/s).
    ConstantGround(f64),
    /// The paper's myopic rule.
    Paper,
    /// The globally optimal planner.
    Optimal,
}

impl Mode {
    /// The contract's name: `constant`, `paper`, `optimal`.
    pub fn as_str(&self) -> &'static str {
        self.planner().name()
    }

    /// The planner this names.
    pub fn planner(&self) -> Arc<dyn planner::Planner> {
        match *self {
            Self::Constant(u) => Arc::new(constant::Constant::Water(u)),
            Self::ConstantGround(g) => Arc::new(constant::Constant::Ground(g)),
            Self::Paper => Arc::new(paper::Paper),
            Self::Optimal => Arc::new(optimal::Optimal),
        }
    }
}

/// What the optimal planner optimizes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Objective {
    /// The farthest distance from `E_0` down to `E_e` (or the least energy to the end, if the
    /// end is within reach).
    MaxRange,
    /// The least energy to reach the end of the path, optionally by a deadline (s).
    MinEnergy {
        /// Latest arrival (mission time, s).
        deadline_s: Option<f64>,
    },
}

/// Why planning failed (as opposed to a mission that cannot make headway, which is a result).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The current could not be evaluated somewhere on the way.
    #[error(transparent)]
    Current(#[from] crate::current::CurrentError),
    /// No schedule the planner could find passes its audit: the independent re-evaluation
    /// disagrees with the planner by more than the tolerance, even at the finest step.
    #[error("the plan does not pass its audit: flown again, the schedule reaches {audited_range_m:.1} m using {audited_energy_j:.1} J where the planner says {range_m:.1} m and {energy_j:.1} J (range off by {range_error_m:.3} m, energy by {energy_error_j:.3} J, tolerance {tolerance})")]
    AuditFailed {
        /// Range the planner computed (m).
        range_m: f64,
        /// Energy the planner computed (J).
        energy_j: f64,
        /// Range the audit reproduced (m).
        audited_range_m: f64,
        /// Energy the audit reproduced (J).
        audited_energy_j: f64,
        /// Largest discrepancy of position (m).
        range_error_m: f64,
        /// Largest discrepancy of energy (J).
        energy_error_j: f64,
        /// Relative tolerance.
        tolerance: f64,
    },
    /// A constant speed above the vehicle's fastest.
    #[error("speed {speed_mps} m/s is above the vehicle's fastest water speed {max_mps} m/s")]
    TooFast {
        /// Asked-for speed.
        speed_mps: f64,
        /// The fastest.
        max_mps: f64,
    },
    /// A constant speed below the slowest the vehicle can be flown at (a torpedo's fins).
    #[error("speed {speed_mps} m/s is below the vehicle's slowest water speed {min_mps} m/s (below it the fins cannot steer)")]
    TooSlow {
        /// Asked-for speed.
        speed_mps: f64,
        /// The slowest.
        min_mps: f64,
    },
}
