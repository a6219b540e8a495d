//! Route planning: the route *and* the speed schedule between two points, in a current that
//! varies in space and time, on the same power curve, battery and current as the fixed-path
//! planner.
//!
//! Objectives ([`RouteObjective`]):
//! - `MinEnergy` (optionally by a deadline): the least battery energy to the goal, the speed
//!   free along the way;
//! - `MinTime`: the earliest arrival at a fixed speed through the water (Zermelo's navigation
//!   problem);
//! - `MaxRange`: toward a goal beyond the battery, as close to it as the battery allows (the
//!   least energy to it when it is within reach).
//!
//! The method, in three stages:
//! 1. **Global search** (`search.rs`): a time-dependent Dijkstra search on a grid of nodes
//!    aligned with the straight line (the start and the goal are nodes), 16 headings, over a
//!    box around the straight line (by default half its length beyond each end and to each
//!    side) or the given region; land, places without data and avoided polygons are
//!    obstacles. An edge's cost is that of the objective with the speed rule of
//!    `cost.rs` (for `MinEnergy` with a deadline, the value of time `lambda` is bisected until
//!    the route arrives on time).
//! 2. **Refinement** (`refine.rs`): Newton's method on the waypoints' offsets normal to the
//!    route, the arrival-time coupling through its adjoint (the co-state of time), at 8, 16,
//!    32, ... legs: a discrete form of Zermelo's conditions (steady current) or of the
//!    time-dependent problem, to local optimality.
//! 3. **The schedule**: the refined route (its nearly collinear waypoints merged) becomes a
//!    path (geodesic legs for geographic routes), planned by the fixed-path planners (the
//!    optimal planner for energy, a constant water speed for time) and audited like any
//!    plan; the straight line is planned the same way, and the route is returned only when
//!    its plan is better than the straight line's (else the straight line is the route).
//!
//! The accuracy is stated ([`Estimate`]): the change of the cost between the last two levels of
//! the refinement (discretization of the route), between RK4 step sizes (integration along it),
//! and from merging waypoints.

mod cost;
mod lattice;
mod refine;
mod region;
mod search;

use super::along::{CurrentKind, PathCurrent};
use super::constant::Constant;
use super::optimal::{Optimal, PlanReport, Settings};
use super::path::{Path, PathError};
use super::planner::Planner;
use super::{Mission, Objective, PlanError};
use crate::current::grid::LocalTangentPlane;
use crate::Vector3;
use cost::{LegCost, Model, Speed};
pub use lattice::search_area;
use lattice::{lattice, simplify};
pub use refine::Level;
pub(crate) use region::Geometry;
pub use region::{Polygon, Region};

/// What a route optimizes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RouteObjective {
    /// The least energy to the goal, optionally arriving by `deadline_s` (mission time, s).
    MinEnergy {
        /// Latest arrival (s).
        deadline_s: Option<f64>,
    },
    /// The earliest arrival at a constant speed through the water.
    MinTime {
        /// The water speed (m/s), within the vehicle's speeds.
        water_speed_mps: f64,
    },
    /// As far toward the goal as the battery allows (the least energy if it is within reach).
    MaxRange,
}

impl RouteObjective {
    /// The contract's name: `min_energy`, `min_time`, `max_range`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::MinEnergy { .. } => "min_energy",
            Self::MinTime { .. } => "min_time",
            Self::MaxRange => "max_range",
        }
    }

    /// The fixed-path planner's objective for the schedule along the route.
    pub fn plan_objective(&self) -> Objective {
        match *self {
            Self::MinEnergy { deadline_s } => Objective::MinEnergy { deadline_s },
            _ => Objective::MaxRange,
        }
    }
}

/// A route to plan.
#[derive(Clone, Debug)]
pub struct RouteProblem {
    /// The mission: power curve, battery, current (its path is replaced by the route's).
    pub mission: Mission,
    /// Start `(north, east)` on the plane (m).
    pub from_ned_m: [f64; 2],
    /// Goal `(north, east)` on the plane (m).
    pub to_ned_m: [f64; 2],
    /// Depth of the route (m, down).
    pub depth_m: f64,
    /// The local tangent plane of a geographic route (its legs are then geodesics).
    pub plane: Option<LocalTangentPlane>,
    /// What to optimize.
    pub objective: RouteObjective,
    /// The box the route must stay in (default: the search box around the straight line,
    /// within the current's data).
    pub region: Option<Region>,
    /// Polygons to avoid.
    pub avoid: Vec<Polygon>,
}

/// Resolution and tolerances of the method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RouteSettings {
    /// Cells of the search grid along the straight line (8..=512).
    pub search_cells: usize,
    /// How far the search box reaches beyond each end and to each side, as a fraction of the
    /// straight line's length (0..=4; the region, when given, is covered whatever this).
    pub margin: f64,
    /// Most legs of the refined route (8 doubled: 8, 16, ..., 128 by default).
    pub max_legs: usize,
    /// The refinement stops when its estimated discretization error (a third of the change
    /// between two levels) is within this fraction of the cost.
    pub rel_tol: f64,
    /// Most nodes of the search grid.
    pub max_nodes: usize,
}

impl Default for RouteSettings {
    fn default() -> Self {
        Self {
            search_cells: 64,
            margin: 0.5,
            max_legs: 128,
            rel_tol: 1e-4,
            max_nodes: 1_000_000,
        }
    }
}

/// Why no route could be planned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RouteError {
    /// The start and the goal coincide.
    #[error("the start and the goal are {0:.3} m apart: nothing to route")]
    SamePoint(f64),
    /// The start or the goal cannot be used.
    #[error("the {which} ({north_m:.1}, {east_m:.1}) m: {reason}")]
    Endpoint {
        /// `start` or `goal`.
        which: &'static str,
        /// North (m).
        north_m: f64,
        /// East (m).
        east_m: f64,
        /// Why.
        reason: String,
    },
    /// The current is along a path (stretches), not in space.
    #[error("a route needs a current given in space and time; `stretches` are along a fixed path")]
    NotSpatial,
    /// The current's data end before the goal can be reached.
    #[error("no route reaches the goal before the current's data end (the search was stopped by the end of the data at mission time {:.2} h): give a longer forecast, a deadline, or a faster water speed", t_s / 3600.0)]
    OutOfTime {
        /// The latest mission time (s) at which the search met the end of the data.
        t_s: f64,
    },
    /// The search grid would be too large.
    #[error("the search grid would have {nodes} nodes (at most {max}): lower search_cells or the margin, or give a smaller region")]
    TooLarge {
        /// Nodes asked for.
        nodes: usize,
        /// The limit.
        max: usize,
    },
    /// No way from the start to the goal: obstacles, or currents too strong everywhere.
    #[error("no route from the start to the goal within the search box: land or avoided areas close it off, or the current is too strong to make headway")]
    NoRoute,
    /// The straight line crosses an avoided polygon or leaves the region.
    #[error("the straight line crosses an avoided area")]
    Avoided,
    /// The straight line crosses land or leaves the current's data.
    #[error("the straight line crosses land or leaves the current's data at ({north_m:.1}, {east_m:.1}) m")]
    Land {
        /// North (m).
        north_m: f64,
        /// East (m).
        east_m: f64,
    },
    /// A path could not be made of the waypoints.
    #[error(transparent)]
    Path(#[from] PathError),
    /// The schedule along the route could not be planned.
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// What the global search found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchSummary {
    /// Nodes of the grid.
    pub nodes: usize,
    /// Nodes that are not obstacles.
    pub open_nodes: usize,
    /// Nodes settled by the search.
    pub settled: usize,
    /// Spacing of the grid (m).
    pub spacing_m: f64,
    /// Headings of the stencil.
    pub directions: usize,
    /// The search's route cost (J or s).
    pub cost: f64,
    /// Its duration (s) and energy (J).
    pub time_s: f64,
    /// Its energy (J).
    pub energy_j: f64,
    /// Whether the goal was reached within the battery.
    pub reached: bool,
    /// The value of time the search used (W; 0 without a deadline, or for `min_time`).
    pub lambda_w: f64,
    /// Dijkstra searches run (more than one when bisecting a deadline's value of time).
    pub searches: usize,
}

/// The stated accuracy of the route's cost (J or s, as the objective).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The refined route's cost by the route model.
    pub cost: f64,
    /// Its duration (s).
    pub time_s: f64,
    /// Its energy (J).
    pub energy_j: f64,
    /// Discretization of the route: a third of the change between the last two levels
    /// (second-order convergence), or the change from the search's route with one level.
    pub discretization: f64,
    /// Integration along the route: the change when the RK4 steps are halved.
    pub integration: f64,
    /// From merging nearly collinear waypoints.
    pub simplification: f64,
    /// The sum, relative to the cost.
    pub relative: f64,
}

/// A planned route.
#[derive(Clone, Debug)]
pub struct RouteReport {
    /// The mission along the route (its path is the route).
    pub mission: Mission,
    /// The audited schedule along the route.
    pub plan: PlanReport,
    /// What the route optimizes (with the water speed of `min_time` resolved).
    pub objective: RouteObjective,
    /// The planner's objective for it.
    pub plan_objective: Objective,
    /// The route's waypoints on the plane (NED, at the route's depth).
    pub waypoints_ned_m: Vec<Vector3>,
    /// `[lat, lon, depth]` of each waypoint, for a geographic route.
    pub waypoints_geo: Option<Vec<[f64; 3]>>,
    /// The straight line's mission and plan (or why it cannot be planned: land or an avoided
    /// area on the way).
    pub straight: (Mission, Result<PlanReport, RouteError>),
    /// Whether the straight line was kept (no route found better than it).
    pub straight_chosen: bool,
    /// The global search.
    pub search: SearchSummary,
    /// The refinement's levels.
    pub refinement: Vec<Level>,
    /// The accuracy.
    pub estimate: Estimate,
}

impl RouteReport {
    /// The distance (m) left from where the plan stops to the goal: 0 when it gets there.
    pub fn distance_to_goal_m(&self) -> f64 {
        if self.plan.outcome.reached_end {
            return 0.0;
        }
        let goal = self
            .waypoints_ned_m
            .last()
            .map_or([0.0, 0.0], |g| [g.x, g.y]);
        distance_left(&self.mission, self.plan.outcome.range_m, goal)
    }
}

/// Plans the route of `problem`: the global search, its refinement, the schedule along it,
/// the comparison with the straight line.
///
/// ```
/// use auv_core::plan::along::{CurrentKind, PathCurrent};
/// use auv_core::plan::route::{route, RouteObjective, RouteProblem, RouteSettings};
/// use auv_core::plan::{path::Path, power::Cubic, Mission};
/// use auv_core::Vector3;
/// let mission = Mission {
///     path: Path::straight(10_000.0)?,
///     current: PathCurrent::new(CurrentKind::Uniform(Vector3::new(0.0, 0.3, 0.0))),
///     power: std::sync::Arc::new(Cubic { hotel_w: 20.0, coefficient: 24.0, max_speed_mps: 2.0 }),
///     leakage_w: 0.0,
///     initial_energy_j: 5e6,
///     final_energy_j: 0.0,
///     transient_j: 0.0,
/// };
/// let problem = RouteProblem {
///     mission,
///     from_ned_m: [0.0, 0.0],
///     to_ned_m: [10_000.0, 0.0],
///     depth_m: 5.0,
///     plane: None,
///     objective: RouteObjective::MinEnergy { deadline_s: None },
///     region: None,
///     avoid: vec![],
/// };
/// let settings = RouteSettings { search_cells: 16, ..RouteSettings::default() };
/// let r = route(&problem, &settings)?;
/// // In a uniform current the straight line is the best route.
/// assert_eq!(r.waypoints_ned_m.len(), 2);
/// assert!(r.plan.outcome.reached_end);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn route(problem: &RouteProblem, settings: &RouteSettings) -> Result<RouteReport, RouteError> {
    let (a, b) = (problem.from_ned_m, problem.to_ned_m);
    let dist = (b[0] - a[0]).hypot(b[1] - a[1]);
    if dist.is_nan() || dist < 1.0 {
        return Err(RouteError::SamePoint(dist));
    }
    if matches!(problem.mission.current.kind, CurrentKind::Stretches(_)) {
        return Err(RouteError::NotSpatial);
    }
    let power = problem.mission.power.as_ref();
    if let RouteObjective::MinTime { water_speed_mps: u } = problem.objective {
        super::propagate::speeds_within(power, u, u)?;
    }
    let geo = Geometry {
        region: problem.region,
        avoid: problem.avoid.clone(),
    };
    let model_for = |lambda_w: f64| {
        let (speed, weights) = match problem.objective {
            RouteObjective::MinTime { water_speed_mps } => {
                (Speed::Fixed(water_speed_mps), (0.0, 1.0))
            }
            RouteObjective::MinEnergy { .. } | RouteObjective::MaxRange => {
                (Speed::Best { lambda_w }, (1.0, lambda_w))
            }
        };
        Model {
            current: &problem.mission.current,
            depth_m: problem.depth_m,
            power,
            leakage_w: problem.mission.leakage_w,
            speed,
            weights,
        }
    };
    let probe = model_for(0.0);
    for (which, p) in [("start", a), ("goal", b)] {
        let reason = if !geo.allows_point(p) {
            Some("outside the region or inside an avoided polygon".to_string())
        } else {
            probe.water(p, 0.0).err().map(|e| e.to_string())
        };
        if let Some(reason) = reason {
            return Err(RouteError::Endpoint {
                which,
                north_m: p[0],
                east_m: p[1],
                reason,
            });
        }
    }
    let lat = lattice(a, b, problem.region, settings, dist, settings.max_nodes)?;
    let open = search::open_nodes(&lat, &geo, &probe);
    let budget = matches!(problem.objective, RouteObjective::MaxRange)
        .then(|| problem.mission.budget_j() - problem.mission.transient_j.max(0.0));
    let run = |lambda_w: f64| search::search(&lat, &open, &geo, &model_for(lambda_w), budget);
    let mut searches = 1;
    let mut lambda_w = 0.0;
    let no_route = |w: search::NoWay| match w.out_of_time_s {
        Some(t_s) => RouteError::OutOfTime { t_s },
        None => RouteError::NoRoute,
    };
    let deadline = match problem.objective {
        RouteObjective::MinEnergy { deadline_s } => deadline_s,
        _ => None,
    };
    let first = run(0.0);
    let found = match (first, deadline) {
        (Ok(f), d) if d.is_none_or(|d| f.cost.time_s <= d) => f,
        (Ok(f), None) => f,
        (Err(w), None) => return Err(no_route(w)),
        (first, Some(deadline)) => {
            // Late (or the data ended first): on a grid of half the cells, raise the value of
            // time until the search's route is on time, then bisect between late and on
            // time; then the full grid at that value (raised a little while it is late).
            let cells = (settings.search_cells / 2).max(8);
            let coarse = RouteSettings {
                search_cells: cells,
                ..*settings
            };
            let clat = lattice(a, b, problem.region, &coarse, dist, settings.max_nodes)?;
            let copen = search::open_nodes(&clat, &geo, &probe);
            let crun =
                |lambda_w: f64| search::search(&clat, &copen, &geo, &model_for(lambda_w), budget);
            let mut lo = 0.0;
            let mut hi = power.hotel_w().max(1.0);
            let (mut late, mut why) = match first {
                Ok(f) => (Some(f), None),
                Err(w) => (None, Some(w)),
            };
            let mut bracketed = false;
            for _ in 0..24 {
                searches += 1;
                match crun(hi) {
                    Ok(f) if f.cost.time_s <= deadline => {
                        bracketed = true;
                        break;
                    }
                    _ => {}
                }
                lo = hi;
                hi *= 4.0;
            }
            if bracketed {
                // Late (or no route) below, on time above.
                (_, hi) =
                    crate::numeric::try_bisect::<std::convert::Infallible>((lo, hi), 8, |mid| {
                        searches += 1;
                        Ok(!matches!(crun(mid), Ok(f) if f.cost.time_s <= deadline))
                    })
                    .unwrap_or_else(|never| match never {});
            }
            let mut on_time = None;
            for _ in 0..6 {
                searches += 1;
                match run(hi) {
                    Ok(f) if f.cost.time_s <= deadline => {
                        on_time = Some(f);
                        break;
                    }
                    Ok(f) => late = Some(f),
                    Err(w) => why = Some(w),
                }
                hi *= 1.25;
            }
            lambda_w = hi;
            match (on_time, late, why) {
                (Some(f), _, _) => f,
                // The deadline cannot be met: the fastest route found (the plan says late).
                (None, Some(f), _) => f,
                (None, None, Some(w)) => return Err(no_route(w)),
                (None, None, None) => return Err(RouteError::NoRoute),
            }
        }
    };
    let search_summary = SearchSummary {
        nodes: lat.len(),
        open_nodes: found.open_nodes,
        settled: found.settled,
        spacing_m: lat.h_m,
        directions: search::DIRECTIONS,
        cost: found.cost.cost,
        time_s: found.cost.time_s,
        energy_j: found.cost.energy_j,
        reached: found.reached,
        lambda_w,
        searches,
    };
    // The refinement (to the node nearest the goal when the goal is beyond the battery).
    let model = model_for(lambda_w);
    let flight = refine::Flight {
        model: &model,
        geo: &geo,
    };
    let total_steps = 512;
    let refine = |from: &[[f64; 2]]| {
        flight.refine(
            from,
            8,
            settings.max_legs.max(8),
            total_steps,
            settings.rel_tol,
        )
    };
    // From the search's route, and (when the goal is reached) from the straight line as well:
    // the better local optimum is kept, a guard against a search grid too coarse for the
    // basin it found.
    let from_search = if found.route.len() >= 2 {
        refine(&found.route)
    } else {
        None
    };
    let from_straight = if found.reached && geo.allows_leg(a, b) {
        refine(&[a, b])
    } else {
        None
    };
    let refined = match (from_search, from_straight) {
        (Some(x), Some(y)) => Some(if y.cost.cost < x.cost.cost { y } else { x }),
        (x, y) => x.or(y),
    };
    let (mut pts, levels, estimate) = match refined {
        Some(r) => {
            let fine = flight.fly(&r.route, 2 * r.steps).map(|x| x.total);
            let integration = fine.map_or(0.0, |f| (f.cost - r.cost.cost).abs());
            let discretization = match r.levels.as_slice() {
                [.., x, y] => (x.cost - y.cost).abs() / 3.0,
                _ => (found.cost.cost - r.cost.cost).abs(),
            };
            let simple = simplify(&r.route, 1e-4 * dist);
            let simplification = flight
                .fly(&simple, r.steps)
                .map_or(f64::INFINITY, |s| (s.total.cost - r.cost.cost).abs());
            let (pts, simplification) = if simplification.is_finite() {
                (simple, simplification)
            } else {
                (r.route.clone(), 0.0)
            };
            let sum = discretization + integration + simplification;
            let est = Estimate {
                cost: r.cost.cost,
                time_s: r.cost.time_s,
                energy_j: r.cost.energy_j,
                discretization,
                integration,
                simplification,
                relative: sum / r.cost.cost.abs().max(1e-300),
            };
            (pts, r.levels, est)
        }
        None => (found.route.clone(), Vec::new(), unrefined(&found.cost)),
    };
    if !found.reached {
        // Toward a goal beyond the battery: the route runs on to the goal.
        if pts.last() != Some(&b) {
            pts.push(b);
        }
    }
    let objective = problem.objective.plan_objective();
    let planner: Box<dyn Planner + Sync> = match problem.objective {
        RouteObjective::MinTime { water_speed_mps } => Box::new(Constant::Water(water_speed_mps)),
        _ => Box::new(Optimal),
    };
    // Without the paper's rule as a baseline: it ignores deadlines, and a myopic schedule
    // that sails past the end of a forecast (which fails a plan) says nothing about a route
    // that the search and the refinement kept inside the data.
    let plan_settings = Settings {
        paper_baseline: false,
        ..Settings::default()
    };
    let mission_on = |pts: &[[f64; 2]]| -> Result<Placed, RouteError> {
        // Waypoints a hair apart (a refined route folding on itself) make no leg.
        let mut kept: Vec<[f64; 2]> = Vec::with_capacity(pts.len());
        for (i, p) in pts.iter().enumerate() {
            let last = i + 1 == pts.len();
            match kept.last() {
                Some(q) if (p[0] - q[0]).hypot(p[1] - q[1]) < 1e-3 => {
                    if last {
                        *kept.last_mut().expect("a point") = *p;
                    }
                }
                _ => kept.push(*p),
            }
        }
        let pts = kept.as_slice();
        let ned: Vec<Vector3> = pts
            .iter()
            .map(|p| Vector3::new(p[0], p[1], problem.depth_m))
            .collect();
        let (path, geo_pts) = match problem.plane {
            Some(plane) => {
                let g: Vec<[f64; 3]> = pts
                    .iter()
                    .map(|p| {
                        let (la, lo) = plane.to_geo(p[0], p[1]);
                        [la, lo, problem.depth_m]
                    })
                    .collect();
                (Path::geodesic(plane, g.clone())?, Some(g))
            }
            None => (Path::new(ned.clone())?, None),
        };
        Ok((
            Mission {
                path,
                ..problem.mission.clone()
            },
            ned,
            geo_pts,
        ))
    };
    let (straight_mission, _, straight_geo) = mission_on(&[a, b])?;
    let route_mission = if pts.len() > 2 {
        Some(mission_on(&pts)?)
    } else {
        None
    };
    // The two plans are independent: planned side by side.
    let planner = planner.as_ref();
    let (straight_plan, route_plan) = rayon::join(
        || {
            if !geo.allows_leg(a, b) {
                Err(RouteError::Avoided)
            } else if let Some(at) = no_data_on(&probe, a, b) {
                Err(RouteError::Land {
                    north_m: at[0],
                    east_m: at[1],
                })
            } else {
                planner
                    .plan(&straight_mission, objective, &plan_settings)
                    .map_err(RouteError::from)
            }
        },
        || {
            route_mission
                .as_ref()
                .map(|(m, _, _)| planner.plan(m, objective, &plan_settings))
        },
    );
    let candidate = match (route_mission, route_plan) {
        (Some((m, ned, g)), Some(Ok(p))) => Some((m, ned, g, p)),
        (_, Some(Err(e))) if straight_plan.is_err() => return Err(e.into()),
        _ => None,
    };
    let goal = b;
    let rank = |m: &Mission, p: &PlanReport| rank(m, p, problem.objective, goal);
    let take_route = match (&candidate, &straight_plan) {
        (Some((m, _, _, p)), Ok(sp)) => better(rank(m, p), rank(&straight_mission, sp)),
        (Some(_), Err(_)) => true,
        (None, _) => false,
    };
    let (mission, plan, waypoints_ned_m, waypoints_geo) = if take_route {
        let (m, ned, g, p) = candidate.expect("a candidate");
        (m, p, ned, g)
    } else {
        let p = straight_plan.clone()?;
        (
            straight_mission.clone(),
            p,
            vec![
                Vector3::new(a[0], a[1], problem.depth_m),
                Vector3::new(b[0], b[1], problem.depth_m),
            ],
            straight_geo,
        )
    };
    Ok(RouteReport {
        mission,
        plan,
        objective: problem.objective,
        plan_objective: objective,
        waypoints_ned_m,
        waypoints_geo,
        straight: (straight_mission, straight_plan),
        straight_chosen: !take_route,
        search: search_summary,
        refinement: levels,
        estimate,
    })
}

/// The first of 512 points along `a -> b` where the current has no data at the start (land, a
/// masked cell, outside the data), if any.
fn no_data_on(model: &Model, a: [f64; 2], b: [f64; 2]) -> Option<[f64; 2]> {
    (0..=512).map(|k| k as f64 / 512.0).find_map(|f| {
        let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
        model.water(p, 0.0).is_err().then_some(p)
    })
}

/// A route placed: its mission, its NED waypoints, and its geographic ones when it has them.
type Placed = (Mission, Vec<Vector3>, Option<Vec<[f64; 3]>>);

fn unrefined(c: &LegCost) -> Estimate {
    Estimate {
        cost: c.cost,
        time_s: c.time_s,
        energy_j: c.energy_j,
        discretization: f64::NAN,
        integration: f64::NAN,
        simplification: 0.0,
        relative: f64::NAN,
    }
}

/// The distance (m) on the plane from where a plan along `m` stops, `range_m` along its path,
/// to `goal`.
fn distance_left(m: &Mission, range_m: f64, goal: [f64; 2]) -> f64 {
    let at = m.path.position(range_m);
    (at.x - goal[0]).hypot(at.y - goal[1])
}

/// How good a plan along a route is, smaller better: `(not reached, late, value)` with the
/// value the objective's (time or energy) when the goal is reached, else the distance left to
/// the goal from where the battery ran out.
fn rank(
    m: &Mission,
    p: &PlanReport,
    objective: RouteObjective,
    goal: [f64; 2],
) -> (bool, bool, f64) {
    let o = &p.outcome;
    if !o.reached_end {
        return (true, false, distance_left(m, o.range_m, goal));
    }
    match objective {
        RouteObjective::MinTime { .. } => (false, false, o.endurance_s),
        RouteObjective::MinEnergy { deadline_s } => {
            let late = deadline_s.is_some_and(|d| o.endurance_s > d * (1.0 + 1e-9));
            (
                false,
                late,
                if late { o.endurance_s } else { o.energy_used_j },
            )
        }
        RouteObjective::MaxRange => (false, false, o.energy_used_j),
    }
}

/// Whether `x` is better than `y` by more than rounding.
fn better(x: (bool, bool, f64), y: (bool, bool, f64)) -> bool {
    if (x.0, x.1) != (y.0, y.1) {
        return (x.0, x.1) < (y.0, y.1);
    }
    x.2 < y.2 - 1e-9 * y.2.abs()
}

/// The current at a point of the plane, for drawing and checks: `(north, east)` (m/s) at
/// `(north, east)` (m), `depth_m`, mission time `t_s`; `None` without data (land).
pub fn water_at(current: &PathCurrent, p: [f64; 2], depth_m: f64, t_s: f64) -> Option<[f64; 2]> {
    if matches!(current.kind, CurrentKind::Stretches(_)) {
        return None;
    }
    cost::water(current, depth_m, p, t_s).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_contain_and_meet() {
        let sq = Polygon {
            vertices_ned_m: vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]],
        };
        assert!(sq.contains([0.5, 0.5]) && !sq.contains([1.5, 0.5]));
        assert!(sq.meets([-1.0, 0.5], [2.0, 0.5]));
        assert!(!sq.meets([-1.0, 2.0], [2.0, 2.0]));
    }

    #[test]
    fn simplification_merges_collinear_points() {
        let p = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 1.0]];
        assert_eq!(simplify(&p, 1e-6), vec![[0.0, 0.0], [2.0, 0.0], [3.0, 1.0]]);
    }
}
