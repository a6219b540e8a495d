//! A simulated mission from its parts: the paper's whole system (Fig. 1 and Fig. 4) on one
//! vehicle along one path. [`MissionSim::prepare`] checks what can be checked before flying
//! (the battery holds the energy asked for, the integration step and the control rate suit
//! the vehicle, [`super::stability`]), plans at launch with the mission's planner, and builds
//! the outer loop ([`super::outer_loop::OuterLoop`]); [`Prepared::simulation`] gives the
//! steppable closed loop ([`super::closed_loop::Simulation`]).

use super::closed_loop::{EnergySetup, Loop, LoopConfig, Simulation, Vehicle6};
use super::outer_loop::{EstimatorSettings, OuterLoop};
use super::stability::StabilityError;
use crate::control::reference::{SmoothPath, SmoothPathError};
use crate::current::CurrentField;
use crate::plan::optimal::{PlanReport, Settings};
use crate::plan::planner::Planner;
use crate::plan::{Mission, Objective, PlanError};
use std::sync::Arc;

/// Everything a simulated mission needs.
#[derive(Clone)]
pub struct MissionSim {
    /// The vehicle.
    pub vehicle: Vehicle6,
    /// The mission with the true current (what the vehicle meets).
    pub mission: Mission,
    /// The mission the planner and the outer loop believe in (the forecast's current).
    pub planning: Mission,
    /// The planner, at launch and for re-plans.
    pub planner: Arc<dyn Planner>,
    /// What it optimizes.
    pub objective: Objective,
    /// Hotel load `p_ns` (W).
    pub hotel_w: f64,
    /// The outer loop's estimators.
    pub estimator: EstimatorSettings,
    /// The loop's settings.
    pub config: LoopConfig,
}

/// Why a mission cannot be simulated; [`SetupError::key`] names the scenario key at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// More energy at launch than the vehicle's battery holds when full.
    #[error("{initial_j} J is more than the vehicle's battery holds when full ({full_j:.0} J)")]
    TooMuchEnergy {
        /// Energy asked for (J).
        initial_j: f64,
        /// The battery's full energy (J).
        full_j: f64,
    },
    /// The integration step or the control period does not suit the vehicle.
    #[error(transparent)]
    Stability(#[from] StabilityError),
    /// The path cannot be smoothed for the reference generator.
    #[error(transparent)]
    Path(#[from] SmoothPathError),
    /// The launch plan failed.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A waypoint where the path turns back on itself, for a vehicle that cannot turn on the
    /// spot.
    #[error("the path turns back by {turn_deg:.0} deg at waypoint {waypoint} (counting from 0): this vehicle cannot turn on the spot; give it a U-turn instead, two waypoints at least {lane_m:.0} m apart across the lane at this speed, or turns of at most 150 deg")]
    Reversal {
        /// The waypoint's index.
        waypoint: usize,
        /// The turn there (deg).
        turn_deg: f64,
        /// The lane spacing a U-turn needs (m).
        lane_m: f64,
    },
    /// A heading to hold was asked of a vehicle that cannot hold one off its path.
    #[error("this vehicle ({kind}) flies along its path and cannot hold a given heading")]
    HeadingHold {
        /// The vehicle kind.
        kind: &'static str,
    },
    /// A corner of the path is too sharp for a vehicle that cannot turn on the spot, however
    /// wide its blend within the legs.
    #[error("a corner of the path turns on a radius of {radius_m:.1} m at best (its legs are too short to blend it wider); the vehicle needs {needed_m:.1} m at {speed_mps:.2} m/s (1.5 times its tightest steady turn): space the waypoints wider")]
    TooSharp {
        /// The tightest radius of the path's widest blend (m).
        radius_m: f64,
        /// The radius needed (m).
        needed_m: f64,
        /// The water speed it was needed at (m/s).
        speed_mps: f64,
    },
}

impl SetupError {
    /// The scenario key at fault (`None` for a planning failure, which says its own).
    pub fn key(&self) -> Option<&'static str> {
        match self {
            Self::TooMuchEnergy { .. } => Some("battery.initial_energy_j"),
            Self::Stability(StabilityError::Step { .. }) => Some("simulation.dt_s"),
            Self::Stability(StabilityError::Control { .. }) => Some("simulation.control_rate_hz"),
            Self::Path(_) | Self::TooSharp { .. } | Self::Reversal { .. } => Some("path"),
            Self::HeadingHold { .. } => Some("simulation.heading_deg"),
            Self::Plan(_) => None,
        }
    }
}

/// A mission checked and planned, ready to fly.
pub struct Prepared {
    /// The launch plan (what the planner predicts).
    pub launch: PlanReport,
    /// How long the run may be: the plan's endurance with a margin, at most the loop's cap (s).
    pub horizon_s: f64,
    /// The outer loop (its re-plans and detected changes are public).
    pub outer_loop: OuterLoop,
    vehicle: Vehicle6,
    path: SmoothPath,
    current: Arc<dyn CurrentField>,
    forecast: Arc<dyn CurrentField>,
    energy: EnergySetup,
    config: LoopConfig,
}

impl MissionSim {
    /// Checks, plans at launch, and builds the outer loop.
    pub fn prepare(self) -> Result<Prepared, SetupError> {
        let full_j = self.vehicle.battery.full_energy_j();
        let m = &self.mission;
        if m.initial_energy_j > full_j * (1.0 + 1e-9) {
            return Err(SetupError::TooMuchEnergy {
                initial_j: m.initial_energy_j,
                full_j,
            });
        }
        let c = &self.config;
        let kind = &self.vehicle.kind;
        if c.fixed_heading_rad.is_some() && !kind.holds_any_heading() {
            return Err(SetupError::HeadingHold { kind: kind.name() });
        }
        self.vehicle.kind.check_steps(
            &self.vehicle.model,
            &c.gains,
            c.dt_s,
            c.dt_s * c.steps_per_tick as f64,
        )?;
        let launch = self
            .planner
            .plan(&self.planning, self.objective, &Settings::default())?;
        let horizon_s = c
            .max_duration_s
            .min((2.0 * launch.outcome.endurance_s).max(3600.0));
        let path = self.turnable_path(&launch)?;
        let outer_loop = OuterLoop::new(
            self.vehicle.clone(),
            self.planning.clone(),
            self.planner.clone(),
            self.objective,
            self.hotel_w,
            self.estimator,
        );
        Ok(Prepared {
            launch,
            horizon_s,
            outer_loop,
            forecast: self.planning.current.field(&self.planning.path),
            current: m.current.field(&m.path),
            energy: EnergySetup {
                initial_energy_j: m.initial_energy_j,
                final_energy_j: m.final_energy_j,
                hotel_w: self.hotel_w,
                leakage_w: m.leakage_w,
            },
            path,
            config: self.config,
            vehicle: self.vehicle,
        })
    }
}

impl MissionSim {
    /// The smoothed path for the launch plan's slowest speed (see [`turnable_path`]).
    fn turnable_path(&self, launch: &PlanReport) -> Result<SmoothPath, SetupError> {
        let slowest = launch
            .outcome
            .segments
            .iter()
            .map(|s| s.water_speed_mps)
            .fold(f64::INFINITY, f64::min);
        let kind = &*self.vehicle.kind;
        let slowest = if slowest.is_finite() {
            slowest
        } else {
            kind.min_water_speed_mps()
        };
        turnable_path(
            self.mission.path.points(),
            self.config.corner_blend_m,
            kind,
            slowest,
        )
    }
}

/// The cosine of the sharpest turn at a waypoint a vehicle with a turning radius is given
/// (150 deg).
const REVERSAL_COS: f64 = -0.866_025_403_784_438_6;

/// The narrowest lane spacing (m, to 1 %) at which a U-turn (two right-angle corners) is
/// flown at `speed_mps` by a vehicle of turning radius `radius_m`: the smallest cross leg
/// [`widened`] accepts.
fn narrowest_u_turn_m(blend_m: f64, speed_mps: f64, radius_m: f64) -> f64 {
    use crate::Vector3;
    let fits = |lane: f64| {
        let long = 100.0 * lane.max(radius_m);
        let pts = [
            Vector3::zeros(),
            Vector3::new(long, 0.0, 0.0),
            Vector3::new(long, lane, 0.0),
            Vector3::new(0.0, lane, 0.0),
        ];
        widened(&pts, blend_m, radius_m, speed_mps).is_ok()
    };
    let (mut lo, mut hi) = (radius_m, 2.0 * radius_m);
    while !fits(hi) && hi < 1e3 * radius_m {
        lo = hi;
        hi *= 2.0;
    }
    while hi - lo > 0.01 * hi {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// The path through `points` smoothed with corner blends of `blend_m`, widened (by steps of
/// 25 %) until no turn is tighter than 1.5 times the turning radius of `kind` at water speed
/// `speed_mps`, for a vehicle that cannot turn on the spot
/// ([`super::kind::VehicleKind::turn_radius_m`]); refused when the legs are too short for
/// such a turn ([`SetupError::TooSharp`]).
pub fn turnable_path(
    points: &[crate::Vector3],
    blend_m: f64,
    kind: &dyn super::kind::VehicleKind,
    speed_mps: f64,
) -> Result<SmoothPath, SetupError> {
    let Some(radius) = kind.turn_radius_m(speed_mps) else {
        return Ok(SmoothPath::new(points, blend_m)?);
    };
    // A near-reversal is blended into a teardrop whose tip turns on the spot: a vehicle that
    // cannot must be given a U-turn (two waypoints across the lane) instead.
    for (k, w) in points.windows(3).enumerate() {
        let (a, b) = (w[1] - w[0], w[2] - w[1]);
        let (la, lb) = (a.norm(), b.norm());
        if la > 0.0 && lb > 0.0 {
            let cos = a.dot(&b) / (la * lb);
            if cos < REVERSAL_COS {
                return Err(SetupError::Reversal {
                    waypoint: k + 1,
                    turn_deg: cos.clamp(-1.0, 1.0).acos().to_degrees(),
                    lane_m: narrowest_u_turn_m(blend_m, speed_mps, radius),
                });
            }
        }
    }
    widened(points, blend_m, radius, speed_mps)
}

/// [`turnable_path`]'s widening for a vehicle of turning radius `radius_m`.
fn widened(
    points: &[crate::Vector3],
    blend_m: f64,
    radius_m: f64,
    speed_mps: f64,
) -> Result<SmoothPath, SetupError> {
    let mut path = SmoothPath::new(points, blend_m)?;
    let need_m = 1.5 * radius_m;
    let mut blend = blend_m.max(1.0);
    let mut kappa = path.max_turn_curvature_per_m();
    while kappa * need_m > 1.0 {
        blend *= 1.25;
        let wider = SmoothPath::new(points, blend)?;
        let k = wider.max_turn_curvature_per_m();
        if k >= kappa * (1.0 - 1e-6) {
            return Err(SetupError::TooSharp {
                radius_m: 1.0 / kappa,
                needed_m: need_m,
                speed_mps,
            });
        }
        path = wider;
        kappa = k;
    }
    Ok(path)
}

impl Prepared {
    /// Integration steps over the horizon.
    pub fn steps(&self) -> f64 {
        self.horizon_s / self.config.dt_s
    }

    /// Output rows over the horizon.
    pub fn rows(&self) -> f64 {
        let c = &self.config;
        self.horizon_s / (c.dt_s * (c.steps_per_tick * c.ticks_per_sample) as f64)
    }

    /// The vehicle flown.
    pub fn vehicle(&self) -> &Vehicle6 {
        &self.vehicle
    }

    /// The smoothed path the reference follows.
    pub fn path(&self) -> &SmoothPath {
        &self.path
    }

    /// The energy setup (launch energy, reserve, hotel load, leakage).
    pub fn energy(&self) -> EnergySetup {
        self.energy
    }

    /// The loop's settings.
    pub fn config(&self) -> LoopConfig {
        self.config
    }

    /// The true current the vehicle meets.
    pub fn current(&self) -> &(dyn CurrentField + 'static) {
        &*self.current
    }

    /// The forecast current the schedule is given as known.
    pub fn forecast(&self) -> &(dyn CurrentField + 'static) {
        &*self.forecast
    }

    /// The closed loop, at launch, with `schedule` in place of the outer loop: a water speed
    /// commanded from outside (as over MAVLink), which the vehicle holds through the water it
    /// is in (its reference moves at that speed through the true current, not the forecast).
    pub fn simulation_with<'a, S: super::closed_loop::SpeedSchedule>(
        &'a self,
        schedule: &'a mut S,
    ) -> Simulation<'a, dyn CurrentField, dyn CurrentField, S> {
        Simulation::new(
            Loop {
                vehicle: &self.vehicle,
                current: &*self.current,
                forecast: &*self.current,
                path: &self.path,
                energy: self.energy,
                config: self.config,
            },
            schedule,
        )
    }

    /// The closed loop, at launch, with the outer loop as its speed schedule.
    pub fn simulation(&mut self) -> Simulation<'_, dyn CurrentField, dyn CurrentField, OuterLoop> {
        Simulation::new(
            Loop {
                vehicle: &self.vehicle,
                current: &*self.current,
                forecast: &*self.forecast,
                path: &self.path,
                energy: self.energy,
                config: self.config,
            },
            &mut self.outer_loop,
        )
    }
}
