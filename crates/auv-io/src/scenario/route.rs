//! `[route]`: in place of `[path]`, the two ends of a route for `auv-energy route` to choose
//! the way and the speed between (see [`auv_core::plan::route`]).
//!
//! | key | meaning | bounds, default |
//! |---|---|---|
//! | `from_geo`, `to_geo` | start and goal `[lat, lon]` (deg): a geographic route, legs geodesics | lat within +-89, lon within +-360 |
//! | `from_ned_m`, `to_ned_m` | start and goal `[north, east]` (m) on the plane (analytic currents; with `origin_geo` for gridded ones) | +-2e7 m |
//! | `origin_geo` | the plane's origin `[lat, lon]` for NED ends | default: `from_geo` |
//! | `depth_m` | depth of the route (m) | 0..=11000, default 0 |
//! | `objective` | `min_energy`, `min_time` or `max_range` | default `min_energy` |
//! | `deadline_s` | latest arrival for `min_energy` (s) | > 0 |
//! | `water_speed_mps` | the water speed of `min_time` (m/s) | within the vehicle's speeds; default its fastest |
//! | `region_geo`, `region_ned_m` | the box the route stays in: `[[south, west], [north, east]]` | default: the search box, within the data |
//! | `avoid_geo`, `avoid_ned_m` | polygons to avoid, each a list of at least 3 corners | none |
//! | `search_cells` | cells of the search grid along the straight line | 8..=512, default 64 |
//! | `margin` | reach of the search box beyond each end and to each side, in straight-line lengths | 0..=4, default 0.5 |
//! | `max_legs` | most legs of the refined route | 8..=1024, default 128 |
//! | `tolerance` | relative discretization error at which the refinement stops | 1e-7..=0.1, default 1e-4 |

use super::positive;
use crate::toml_util::{finite, fixed};
use crate::InputError;
use auv_core::current::grid::LocalTangentPlane;
use auv_core::plan::path::Path;
use auv_core::plan::route::{Polygon, Region, RouteObjective, RouteProblem, RouteSettings};
use auv_core::Vector3;
use serde::Deserialize;

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum ObjectiveName {
    MinEnergy,
    MinTime,
    MaxRange,
}

/// The keys of `[route]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRoute {
    from_geo: Option<Vec<f64>>,
    to_geo: Option<Vec<f64>>,
    from_ned_m: Option<Vec<f64>>,
    to_ned_m: Option<Vec<f64>>,
    origin_geo: Option<Vec<f64>>,
    depth_m: Option<f64>,
    objective: Option<ObjectiveName>,
    deadline_s: Option<f64>,
    water_speed_mps: Option<f64>,
    region_geo: Option<Vec<Vec<f64>>>,
    region_ned_m: Option<Vec<Vec<f64>>>,
    avoid_geo: Option<Vec<Vec<Vec<f64>>>>,
    avoid_ned_m: Option<Vec<Vec<Vec<f64>>>>,
    search_cells: Option<i64>,
    margin: Option<f64>,
    max_legs: Option<i64>,
    tolerance: Option<f64>,
}

/// What a route optimizes, as the file gives it (the default water speed of `min_time` is
/// the vehicle's fastest, known once the power curve is).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RouteGoal {
    /// The least energy, optionally by a deadline (s).
    MinEnergy(Option<f64>),
    /// The earliest arrival at a water speed (m/s; `None`: the fastest sustained).
    MinTime(Option<f64>),
    /// As far toward the goal as the battery allows.
    MaxRange,
}

/// A validated `[route]`.
#[derive(Clone, Debug)]
pub struct RouteSpec {
    /// Start `(north, east)` on the plane (m).
    pub from_ned_m: [f64; 2],
    /// Goal `(north, east)` on the plane (m).
    pub to_ned_m: [f64; 2],
    /// Depth (m).
    pub depth_m: f64,
    /// The plane's geographic origin, when there is one.
    pub plane: Option<LocalTangentPlane>,
    /// Whether the ends were given as latitude and longitude (the route is then written as
    /// `waypoints_geo`).
    pub geographic: bool,
    /// What to optimize.
    pub goal: RouteGoal,
    /// The box to stay in.
    pub region: Option<Region>,
    /// Polygons to avoid.
    pub avoid: Vec<Polygon>,
    /// Resolution and tolerances.
    pub settings: RouteSettings,
}

fn lat_lon(src: &str, key: &str, v: &[f64]) -> Result<[f64; 2], InputError> {
    let [lat, lon] = fixed::<2>(src, key, v)?;
    super::path::check_lat_lon(src, key, lat, lon)?;
    Ok([lat, lon])
}

fn integer(
    src: &str,
    key: &str,
    v: Option<i64>,
    lo: i64,
    hi: i64,
    default: i64,
) -> Result<usize, InputError> {
    let v = v.unwrap_or(default);
    if v < lo || v > hi {
        return Err(InputError::key(
            src,
            key,
            format!("must be within {lo}..={hi}, got {v}"),
        ));
    }
    Ok(v as usize)
}

/// Validates `[route]`.
pub(crate) fn parse_route(src: &str, r: &RawRoute) -> Result<RouteSpec, InputError> {
    let k = |x: &str| format!("route.{x}");
    let geographic = r.from_geo.is_some() || r.to_geo.is_some();
    let ned = r.from_ned_m.is_some() || r.to_ned_m.is_some();
    if geographic && ned {
        return Err(InputError::key(
            src,
            "route",
            "give the ends either as from_geo/to_geo or as from_ned_m/to_ned_m, not both",
        ));
    }
    let origin = match &r.origin_geo {
        Some(o) => Some(lat_lon(src, &k("origin_geo"), o)?),
        None => None,
    };
    let (plane, from, to) = if geographic {
        let f = r
            .from_geo
            .as_ref()
            .ok_or_else(|| InputError::key(src, k("from_geo"), "missing: the start [lat, lon]"))?;
        let t = r
            .to_geo
            .as_ref()
            .ok_or_else(|| InputError::key(src, k("to_geo"), "missing: the goal [lat, lon]"))?;
        let (f, t) = (
            lat_lon(src, &k("from_geo"), f)?,
            lat_lon(src, &k("to_geo"), t)?,
        );
        let o = origin.unwrap_or(f);
        let plane = LocalTangentPlane::new(o[0], o[1]);
        let (fn_, fe) = plane.to_ned(f[0], f[1]);
        let (tn, te) = plane.to_ned(t[0], t[1]);
        (Some(plane), [fn_, fe], [tn, te])
    } else if ned {
        let f = r.from_ned_m.as_ref().ok_or_else(|| {
            InputError::key(src, k("from_ned_m"), "missing: the start [north, east] (m)")
        })?;
        let t = r.to_ned_m.as_ref().ok_or_else(|| {
            InputError::key(src, k("to_ned_m"), "missing: the goal [north, east] (m)")
        })?;
        (
            origin.map(|o| LocalTangentPlane::new(o[0], o[1])),
            fixed::<2>(src, &k("from_ned_m"), f)?,
            fixed::<2>(src, &k("to_ned_m"), t)?,
        )
    } else {
        return Err(InputError::key(
            src,
            "route",
            "needs its ends: from_geo and to_geo ([lat, lon]), or from_ned_m and to_ned_m ([north, east] m)",
        ));
    };
    let dist = (to[0] - from[0]).hypot(to[1] - from[1]);
    if dist < 1.0 {
        return Err(InputError::key(
            src,
            if geographic {
                k("to_geo")
            } else {
                k("to_ned_m")
            },
            format!("the goal is {dist:.3} m from the start: nothing to route"),
        ));
    }
    let depth_m = finite(src, &k("depth_m"), r.depth_m.unwrap_or(0.0))?;
    if !(0.0..=11_000.0).contains(&depth_m) {
        return Err(InputError::key(
            src,
            k("depth_m"),
            format!("must be within 0..=11000 m, got {depth_m}"),
        ));
    }
    let objective = r.objective.unwrap_or(ObjectiveName::MinEnergy);
    if r.deadline_s.is_some() && objective != ObjectiveName::MinEnergy {
        return Err(InputError::key(
            src,
            k("deadline_s"),
            "only with objective = \"min_energy\"",
        ));
    }
    if r.water_speed_mps.is_some() && objective != ObjectiveName::MinTime {
        return Err(InputError::key(
            src,
            k("water_speed_mps"),
            "only with objective = \"min_time\" (the other objectives choose the speed)",
        ));
    }
    let goal = match objective {
        ObjectiveName::MinEnergy => RouteGoal::MinEnergy(
            r.deadline_s
                .map(|d| positive(src, &k("deadline_s"), d))
                .transpose()?,
        ),
        ObjectiveName::MinTime => RouteGoal::MinTime(
            r.water_speed_mps
                .map(|u| positive(src, &k("water_speed_mps"), u))
                .transpose()?,
        ),
        ObjectiveName::MaxRange => RouteGoal::MaxRange,
    };
    let to_plane = |key: &str, q: &[f64]| -> Result<[f64; 2], InputError> {
        if key.contains("_geo") {
            let [lat, lon] = lat_lon(src, key, q)?;
            let p = plane.ok_or_else(|| {
                InputError::key(
                    src,
                    key,
                    "geographic corners need a geographic route (from_geo/to_geo) or origin_geo",
                )
            })?;
            let (n, e) = p.to_ned(lat, lon);
            Ok([n, e])
        } else {
            fixed::<2>(src, key, q)
        }
    };
    if r.region_geo.is_some() && r.region_ned_m.is_some() {
        return Err(InputError::key(
            src,
            k("region_geo"),
            "give region_geo or region_ned_m, not both",
        ));
    }
    let region = match (&r.region_geo, &r.region_ned_m) {
        (Some(b), _) => Some(("region_geo", b)),
        (_, Some(b)) => Some(("region_ned_m", b)),
        _ => None,
    };
    let region = match region {
        None => None,
        Some((name, b)) => {
            let key = k(name);
            if b.len() != 2 {
                return Err(InputError::key(
                    src,
                    key,
                    "expected two corners, [[south, west], [north, east]]",
                ));
            }
            let p0 = to_plane(&format!("{key}[0]"), &b[0])?;
            let p1 = to_plane(&format!("{key}[1]"), &b[1])?;
            if p1[0] <= p0[0] || p1[1] <= p0[1] {
                return Err(InputError::key(
                    src,
                    key,
                    "the second corner must be north and east of the first",
                ));
            }
            let reg = Region {
                min_ned_m: p0,
                max_ned_m: p1,
            };
            Some(reg)
        }
    };
    let mut avoid = Vec::new();
    for (name, list) in [("avoid_geo", &r.avoid_geo), ("avoid_ned_m", &r.avoid_ned_m)] {
        for (i, poly) in list.iter().flatten().enumerate() {
            let key = format!("{}[{i}]", k(name));
            if poly.len() < 3 {
                return Err(InputError::key(
                    src,
                    key,
                    "a polygon needs at least 3 corners",
                ));
            }
            let v = poly
                .iter()
                .enumerate()
                .map(|(j, q)| to_plane(&format!("{key}[{j}]"), q))
                .collect::<Result<Vec<_>, _>>()?;
            avoid.push(Polygon { vertices_ned_m: v });
        }
    }
    let d = RouteSettings::default();
    let margin = finite(src, &k("margin"), r.margin.unwrap_or(d.margin))?;
    if !(0.0..=4.0).contains(&margin) {
        return Err(InputError::key(
            src,
            k("margin"),
            format!("must be within 0..=4, got {margin}"),
        ));
    }
    let tolerance = finite(src, &k("tolerance"), r.tolerance.unwrap_or(d.rel_tol))?;
    if !(1e-7..=0.1).contains(&tolerance) {
        return Err(InputError::key(
            src,
            k("tolerance"),
            format!("must be within 1e-7..=0.1, got {tolerance}"),
        ));
    }
    let settings = RouteSettings {
        search_cells: integer(
            src,
            &k("search_cells"),
            r.search_cells,
            8,
            512,
            d.search_cells as i64,
        )?,
        margin,
        max_legs: integer(src, &k("max_legs"), r.max_legs, 8, 1024, d.max_legs as i64)?,
        rel_tol: tolerance,
        max_nodes: d.max_nodes,
    };
    let spec = RouteSpec {
        from_ned_m: from,
        to_ned_m: to,
        depth_m,
        plane,
        geographic,
        goal,
        region,
        avoid,
        settings,
    };
    for (which, p) in [("start", from), ("goal", to)] {
        if spec.region.is_some_and(|reg| !reg.contains(p)) {
            return Err(InputError::key(
                src,
                "route.region",
                format!("the {which} is outside the region"),
            ));
        }
        if let Some(i) = spec.avoid.iter().position(|g| g.contains(p)) {
            return Err(InputError::key(
                src,
                "route.avoid",
                format!("the {which} is inside avoided polygon {i}"),
            ));
        }
    }
    // A search grid too large for the region and margin is refused here, before any data is
    // read.
    auv_core::plan::route::search_area(from, to, spec.region, &spec.settings)
        .map_err(|e| InputError::key(src, k("search_cells"), e.to_string()))?;
    Ok(spec)
}

impl RouteSpec {
    /// The straight line between the ends (what the parser reads the current around, and the
    /// route is compared with).
    pub fn straight_path(&self) -> Result<Path, InputError> {
        let (a, b, z) = (self.from_ned_m, self.to_ned_m, self.depth_m);
        let p = match (self.geographic, self.plane) {
            (true, Some(plane)) => {
                let g = |p: [f64; 2]| {
                    let (la, lo) = plane.to_geo(p[0], p[1]);
                    [la, lo, z]
                };
                Path::geodesic(plane, vec![g(a), g(b)])
            }
            _ => Path::new(vec![
                Vector3::new(a[0], a[1], z),
                Vector3::new(b[0], b[1], z),
            ]),
        };
        p.map_err(|e| InputError::key("route", "route", e.to_string()))
    }

    /// The search box's corners `(north, east)` (m) on the route's plane: where the route
    /// may go, and so where a current must hold its bounds.
    pub fn area_ned(&self) -> Option<Vec<[f64; 2]>> {
        let c = auv_core::plan::route::search_area(
            self.from_ned_m,
            self.to_ned_m,
            self.region,
            &self.settings,
        )
        .ok()?;
        Some(c.to_vec())
    }

    /// The latitudes and longitudes of the search box's corners (the area a gridded current is
    /// read over), for a route with a geographic plane.
    pub fn area_geo(&self) -> Option<Vec<(f64, f64)>> {
        let plane = self.plane?;
        let c = self.area_ned()?;
        Some(c.iter().map(|p| plane.to_geo(p[0], p[1])).collect())
    }

    /// The route problem over a scenario's planning mission (the forecast when it has one),
    /// the default water speed of `min_time` the vehicle's fastest.
    pub fn problem(&self, sc: &crate::Scenario) -> RouteProblem {
        let mission = sc.planning_mission();
        let objective = match self.goal {
            RouteGoal::MinEnergy(deadline_s) => RouteObjective::MinEnergy { deadline_s },
            RouteGoal::MinTime(u) => RouteObjective::MinTime {
                water_speed_mps: u.unwrap_or_else(|| mission.power.max_speed_mps()),
            },
            RouteGoal::MaxRange => RouteObjective::MaxRange,
        };
        RouteProblem {
            mission,
            from_ned_m: self.from_ned_m,
            to_ned_m: self.to_ned_m,
            depth_m: self.depth_m,
            plane: self.plane.filter(|_| self.geographic),
            objective,
            region: self.region,
            avoid: self.avoid.clone(),
        }
    }
}
