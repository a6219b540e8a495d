//! What `route` prints and writes: the JSON object of the contract (`docs/scenario.md`,
//! "route"), a readable table, the maps of the route over the current, and the scenario with
//! the route as its path (`--write-scenario`).

use crate::plan_report::{deadline, OutcomeJson, SegmentJson};
use auv_core::plan::route::{water_at, Level, RouteObjective, RouteReport};
use auv_core::plan::Mission;
use auv_io::plots::{Map, Series};
use auv_io::scenario::route::RouteSpec;
use auv_io::InputError;
use serde::Serialize;
use std::fmt::Write;

/// Plans the route of a scenario read with [`auv_io::scenario::Sections::Route`] (named
/// `src` in errors): its `[route]` and the route, or an error naming the key when it has none.
pub fn route_scenario<'a>(
    src: &str,
    sc: &'a auv_io::Scenario,
) -> Result<
    (
        &'a RouteSpec,
        Result<RouteReport, auv_core::plan::route::RouteError>,
    ),
    InputError,
> {
    let spec = sc.route.as_ref().ok_or_else(|| {
        InputError::key(
            src,
            "route",
            "missing: a route needs a [route] table (its ends: from_geo and to_geo, or from_ned_m and to_ned_m) in place of [path]",
        )
    })?;
    Ok((
        spec,
        auv_core::plan::route::route(&spec.problem(sc), &spec.settings),
    ))
}

/// Plans the route of `sc` (named `src`) as `route` does: its `[route]` and the route. A plan
/// that fails its audit is a failure of the program; anything else comes from the input.
pub fn route<'a>(
    src: &str,
    sc: &'a auv_io::Scenario,
) -> Result<(&'a RouteSpec, RouteReport), crate::Error> {
    let (spec, result) = route_scenario(src, sc)?;
    let r = result.map_err(|e| match e {
        auv_core::plan::route::RouteError::Plan(p) => crate::Error::plan(src, p),
        other => crate::Error::Refused(format!("{src}: {other}")),
    })?;
    Ok((spec, r))
}

/// A schedule along a path in the JSON: the route's, and the straight line's.
#[derive(Serialize)]
pub struct ScheduleJson {
    #[serde(flatten)]
    outcome: OutcomeJson,
    path_length_m: f64,
    transients: usize,
    range_error_m: f64,
    energy_error_j: f64,
    segments: Vec<SegmentJson>,
}

impl ScheduleJson {
    fn new(m: &Mission, r: &auv_core::plan::optimal::PlanReport) -> Self {
        Self {
            outcome: OutcomeJson::new(r),
            path_length_m: m.path.length_m(),
            transients: r.outcome.transients,
            range_error_m: r.range_error_m,
            energy_error_j: r.energy_error_j,
            segments: r.outcome.segments.iter().map(SegmentJson::from).collect(),
        }
    }
}

/// What the route gains over the straight line (straight line's less the route's: positive
/// when the route is better).
#[derive(Serialize)]
pub struct GainJson {
    energy_j: f64,
    energy_fraction: f64,
    time_s: f64,
    time_fraction: f64,
}

/// One level of the refinement.
#[derive(Serialize)]
pub struct LevelJson {
    legs: usize,
    cost: f64,
    iterations: usize,
    gradient: f64,
    converged: bool,
}

/// The method's account of itself.
#[derive(Serialize)]
pub struct MethodJson {
    search_nodes: usize,
    search_open_nodes: usize,
    search_spacing_m: f64,
    search_directions: usize,
    search_cost: f64,
    search_reached_goal: bool,
    value_of_time_w: f64,
    searches: usize,
    refinement: Vec<LevelJson>,
    converged: bool,
    /// The route model's cost of the refined route (J for energy, s for time).
    cost: f64,
    cost_unit: &'static str,
    discretization_error: Option<f64>,
    integration_error: Option<f64>,
    simplification_error: Option<f64>,
    /// Their sum relative to the cost: the stated accuracy.
    relative_error: Option<f64>,
}

/// The `route --json` object.
#[derive(Serialize)]
pub struct RouteJson {
    name: String,
    objective: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    water_speed_mps: Option<f64>,
    deadline_s: Option<f64>,
    deadline_met: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    waypoints_geo: Option<Vec<[f64; 3]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    waypoints_ned_m: Option<Vec<[f64; 3]>>,
    straight_line_chosen: bool,
    distance_to_goal_m: f64,
    #[serde(flatten)]
    schedule: ScheduleJson,
    straight_line: Option<ScheduleJson>,
    straight_line_error: Option<String>,
    gain: Option<GainJson>,
    method: MethodJson,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl RouteJson {
    /// The JSON view of a route.
    pub fn new(name: &str, r: &RouteReport) -> Self {
        let (deadline_s, deadline_met) = deadline(r.plan_objective, &r.plan.outcome);
        let o = &r.plan.outcome;
        let water_speed_mps = match r.objective {
            RouteObjective::MinTime { water_speed_mps } => Some(water_speed_mps),
            _ => None,
        };
        let (straight_line, straight_line_error, gain) = match &r.straight.1 {
            Ok(sp) => {
                let so = &sp.outcome;
                let gain = (so.reached_end && o.reached_end).then(|| GainJson {
                    energy_j: so.energy_used_j - o.energy_used_j,
                    energy_fraction: (so.energy_used_j - o.energy_used_j) / so.energy_used_j,
                    time_s: so.endurance_s - o.endurance_s,
                    time_fraction: (so.endurance_s - o.endurance_s) / so.endurance_s,
                });
                (Some(ScheduleJson::new(&r.straight.0, sp)), None, gain)
            }
            Err(e) => (None, Some(e.to_string()), None),
        };
        let wp = |v: &[auv_core::Vector3]| v.iter().map(|p| [p.x, p.y, p.z]).collect();
        let est = &r.estimate;
        let energy = !matches!(r.objective, RouteObjective::MinTime { .. });
        Self {
            name: name.to_string(),
            objective: r.objective.as_str(),
            water_speed_mps,
            deadline_s,
            deadline_met,
            waypoints_geo: r.waypoints_geo.clone(),
            waypoints_ned_m: r.waypoints_geo.is_none().then(|| wp(&r.waypoints_ned_m)),
            straight_line_chosen: r.straight_chosen,
            distance_to_goal_m: r.distance_to_goal_m(),
            schedule: ScheduleJson::new(&r.mission, &r.plan),
            straight_line,
            straight_line_error,
            gain,
            method: MethodJson {
                search_nodes: r.search.nodes,
                search_open_nodes: r.search.open_nodes,
                search_spacing_m: r.search.spacing_m,
                search_directions: r.search.directions,
                search_cost: r.search.cost,
                search_reached_goal: r.search.reached,
                value_of_time_w: r.search.lambda_w,
                searches: r.search.searches,
                refinement: r.refinement.iter().map(level_json).collect(),
                converged: !r.refinement.is_empty() && r.refinement.iter().all(|l| l.converged),
                cost: est.cost,
                cost_unit: if energy { "J" } else { "s" },
                discretization_error: finite(est.discretization),
                integration_error: finite(est.integration),
                simplification_error: finite(est.simplification),
                relative_error: finite(est.relative),
            },
        }
    }
}

fn level_json(l: &Level) -> LevelJson {
    LevelJson {
        legs: l.legs,
        cost: l.cost,
        iterations: l.iterations,
        gradient: l.gradient,
        converged: l.converged,
    }
}

/// The readable table of a route.
pub fn route_table(name: &str, r: &RouteReport) -> String {
    let o = &r.plan.outcome;
    let mut t = String::new();
    let objective = match r.objective {
        RouteObjective::MinEnergy { deadline_s: None } => "least energy".to_string(),
        RouteObjective::MinEnergy {
            deadline_s: Some(d),
        } => format!("least energy by {:.3} h", d / 3600.0),
        RouteObjective::MinTime { water_speed_mps } => {
            format!("earliest arrival at {water_speed_mps:.3} m/s through the water")
        }
        RouteObjective::MaxRange => "farthest toward the goal".to_string(),
    };
    let _ = writeln!(t, "route of {name}: {objective}");
    let _ = writeln!(
        t,
        "{:<22}{}",
        "route",
        if r.straight_chosen {
            "the straight line (no better route found)".to_string()
        } else {
            format!("{} waypoints", r.waypoints_ned_m.len())
        }
    );
    let _ = writeln!(
        t,
        "{:<22}{:.3} km (straight line {:.3} km)",
        "length",
        r.mission.path.length_m() / 1e3,
        r.straight.0.path.length_m() / 1e3
    );
    let _ = writeln!(
        t,
        "{:<22}{}",
        "reached goal",
        if o.reached_end {
            "yes".to_string()
        } else {
            format!(
                "no ({}), {:.3} km short",
                o.stop_reason.as_str(),
                r.distance_to_goal_m() / 1e3
            )
        }
    );
    let _ = writeln!(t, "{:<22}{:.3} h", "time", o.endurance_s / 3600.0);
    let _ = writeln!(t, "{:<22}{:.1} kJ", "energy", o.energy_used_j / 1e3);
    match &r.straight.1 {
        Ok(sp) => {
            let so = &sp.outcome;
            let pct = |a: f64, b: f64| if b != 0.0 { 100.0 * (b - a) / b } else { 0.0 };
            let _ = writeln!(
                t,
                "{:<22}{:.3} h, {:.1} kJ{}",
                "straight line",
                so.endurance_s / 3600.0,
                so.energy_used_j / 1e3,
                if so.reached_end {
                    ""
                } else {
                    " (does not reach the goal)"
                }
            );
            if so.reached_end && o.reached_end {
                let say = |x: f64, what: &str| {
                    if x >= 0.0 {
                        format!("{x:.2} % less {what}")
                    } else {
                        format!("{:.2} % more {what}", -x)
                    }
                };
                let _ = writeln!(
                    t,
                    "{:<22}{}, {}",
                    "gain",
                    say(pct(o.endurance_s, so.endurance_s), "time"),
                    say(pct(o.energy_used_j, so.energy_used_j), "energy")
                );
            }
        }
        Err(e) => {
            let _ = writeln!(t, "{:<22}not possible: {e}", "straight line");
        }
    }
    let s = &r.search;
    let _ = writeln!(
        t,
        "{:<22}{} nodes ({} open), {:.0} m apart, {} headings{}",
        "search",
        s.nodes,
        s.open_nodes,
        s.spacing_m,
        s.directions,
        if s.lambda_w > 0.0 {
            format!(", value of time {:.1} W", s.lambda_w)
        } else {
            String::new()
        }
    );
    let levels: Vec<String> = r
        .refinement
        .iter()
        .map(|l| format!("{} legs {} it", l.legs, l.iterations))
        .collect();
    let _ = writeln!(
        t,
        "{:<22}{}",
        "refinement",
        if levels.is_empty() {
            "none (the search's route)".to_string()
        } else {
            levels.join(", ")
        }
    );
    if r.estimate.relative.is_finite() {
        let _ = writeln!(
            t,
            "{:<22}{:.2e} relative (discretization {:.3e}, integration {:.1e}, merging {:.1e})",
            "accuracy",
            r.estimate.relative,
            r.estimate.discretization,
            r.estimate.integration,
            r.estimate.simplification
        );
    }
    t
}

/// The maps of the route: over the current at the start, and for a current that changes in
/// time, also half-way and at the arrival; land (no data) shaded.
pub fn route_maps(spec: &RouteSpec, r: &RouteReport) -> Vec<Map> {
    let current = &r.mission.current;
    let pts: Vec<(f64, f64)> = r
        .waypoints_ned_m
        .iter()
        .map(|p| (p.y / 1e3, p.x / 1e3))
        .collect();
    let (a, b) = (spec.from_ned_m, spec.to_ned_m);
    let straight = vec![(a[1] / 1e3, a[0] / 1e3), (b[1] / 1e3, b[0] / 1e3)];
    // The extent: the route and the straight line, with a margin of a fifth.
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts.iter().chain(&straight) {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    let pad = 0.2 * (x1 - x0).max(y1 - y0).max(1e-3);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let t_end = r.plan.outcome.endurance_s;
    let at = |t: f64| {
        let (nx, ny) = (24usize, 16usize);
        let (cx, cy) = ((x1 - x0) / nx as f64, (y1 - y0) / ny as f64);
        let mut vecs = Vec::new();
        let mut vmax: f64 = 0.0;
        for i in 0..nx {
            for j in 0..ny {
                let (x, y) = (x0 + (i as f64 + 0.5) * cx, y0 + (j as f64 + 0.5) * cy);
                if let Some(v) = water_at(current, [y * 1e3, x * 1e3], spec.depth_m, t) {
                    vmax = vmax.max(v[0].hypot(v[1]));
                    vecs.push((x, y, v));
                }
            }
        }
        let cell = cx.min(cy);
        let scale = if vmax > 0.0 { 0.9 * cell / vmax } else { 0.0 };
        let arrows = vecs
            .iter()
            .map(|(x, y, v)| {
                [
                    x - 0.5 * scale * v[1],
                    y - 0.5 * scale * v[0],
                    scale * v[1],
                    scale * v[0],
                ]
            })
            .collect();
        let (lx, ly) = (96usize, 64usize);
        let (dx, dy) = ((x1 - x0) / lx as f64, (y1 - y0) / ly as f64);
        let mut shaded = Vec::new();
        for i in 0..lx {
            for j in 0..ly {
                let (x, y) = (x0 + (i as f64 + 0.5) * dx, y0 + (j as f64 + 0.5) * dy);
                if water_at(current, [y * 1e3, x * 1e3], spec.depth_m, t).is_none() {
                    let (xa, ya) = (x0 + i as f64 * dx, y0 + j as f64 * dy);
                    shaded.push([xa, ya, xa + dx, ya + dy]);
                }
            }
        }
        (arrows, shaded, vmax)
    };
    let changes = [0.25, 0.5, 0.75].iter().any(|f| {
        [
            (a[0], a[1]),
            (b[0], b[1]),
            (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])),
        ]
        .iter()
        .any(|&(n, e)| {
            water_at(current, [n, e], spec.depth_m, 0.0)
                != water_at(current, [n, e], spec.depth_m, f * t_end)
        })
    });
    let times: Vec<(&str, &str, f64)> = if changes && t_end > 0.0 {
        vec![
            ("route_map", "at the start", 0.0),
            ("route_map_mid", "half-way", 0.5 * t_end),
            ("route_map_end", "at the arrival", t_end),
        ]
    } else {
        vec![("route_map", "", 0.0)]
    };
    times
        .into_iter()
        .map(|(name, when, t)| {
            let (arrows, shaded, vmax) = at(t);
            let title = if when.is_empty() {
                "Route over the current".to_string()
            } else {
                format!("Route over the current {when} (t = {:.2} h)", t / 3600.0)
            };
            let mut lines = vec![Series::new("straight line", straight.clone())];
            if !r.straight_chosen {
                lines.push(Series::new("route", pts.clone()));
            }
            Map {
                name: name.to_string(),
                title,
                x_label: "east (km)".into(),
                y_label: "north (km)".into(),
                extent: ((x0, x1), (y0, y1)),
                shaded,
                areas: spec
                    .avoid
                    .iter()
                    .map(|g| {
                        g.vertices_ned_m
                            .iter()
                            .map(|v| (v[1] / 1e3, v[0] / 1e3))
                            .collect()
                    })
                    .collect(),
                arrows,
                arrow_note: if vmax > 0.0 {
                    format!("arrows: longest {vmax:.2} m/s")
                } else {
                    "still water".into()
                },
                lines,
                markers: vec![("start".into(), straight[0]), ("goal".into(), straight[1])],
            }
        })
        .collect()
}

/// The scenario `text` (read from `src`, in directory `dir`) with the route as its `[path]`
/// in place of `[route]`, and the `[planner]` that flies the route's schedule (`optimal` with
/// the route's objective, or `constant` at the water speed of `min_time`), its relative file
/// names made absolute when it is written to `out_dir`, another directory.
pub fn route_scenario_text(
    src: &str,
    text: &str,
    dir: &std::path::Path,
    out_dir: &std::path::Path,
    spec: &RouteSpec,
    r: &RouteReport,
) -> Result<String, InputError> {
    let mut t: toml::Table = auv_io::toml_util::parse_toml(src, text)?;
    t.remove("route");
    let num = |x: f64| toml::Value::Float(x);
    let rows = |v: Vec<[f64; 3]>| {
        toml::Value::Array(
            v.into_iter()
                .map(|p| toml::Value::Array(p.iter().map(|x| num(*x)).collect()))
                .collect(),
        )
    };
    let mut path = toml::Table::new();
    match &r.waypoints_geo {
        Some(g) => {
            path.insert("waypoints_geo".into(), rows(g.clone()));
        }
        None => {
            path.insert(
                "waypoints_ned_m".into(),
                rows(r.waypoints_ned_m.iter().map(|p| [p.x, p.y, p.z]).collect()),
            );
        }
    }
    if let Some(p) = spec.plane {
        path.insert(
            "origin_geo".into(),
            toml::Value::Array(vec![num(p.lat0_deg), num(p.lon0_deg)]),
        );
    }
    t.insert("path".into(), toml::Value::Table(path));
    let mut planner = toml::Table::new();
    match r.objective {
        RouteObjective::MinTime { water_speed_mps } => {
            planner.insert("mode".into(), toml::Value::String("constant".into()));
            planner.insert("speed_mps".into(), num(water_speed_mps));
        }
        RouteObjective::MinEnergy { deadline_s } => {
            planner.insert("mode".into(), toml::Value::String("optimal".into()));
            planner.insert("objective".into(), toml::Value::String("min_energy".into()));
            if let Some(d) = deadline_s {
                planner.insert("deadline_s".into(), num(d));
            }
        }
        RouteObjective::MaxRange => {
            planner.insert("mode".into(), toml::Value::String("optimal".into()));
            planner.insert("objective".into(), toml::Value::String("max_range".into()));
        }
    }
    t.insert("planner".into(), toml::Value::Table(planner));
    let same_dir = match (std::fs::canonicalize(dir), std::fs::canonicalize(out_dir)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same_dir {
        absolute_files(&mut t, dir);
    }
    let header =
        format!("# Written by `auv-energy route` from {src}: its [route] became this [path].\n");
    toml::to_string(&t)
        .map(|body| header + &body)
        .map_err(|e| InputError::file(src, e.to_string()))
}

/// Makes the relative file names of a scenario (`file`, `grid_file`, `[power] table`,
/// `[vehicle] file`) absolute against `dir`.
fn absolute_files(t: &mut toml::Table, dir: &std::path::Path) {
    fn fix(v: &mut toml::Value, dir: &std::path::Path) {
        match v {
            toml::Value::String(s) if !std::path::Path::new(s.as_str()).is_absolute() => {
                let p = dir.join(s.as_str());
                let p = std::fs::canonicalize(&p)
                    .or_else(|_| std::path::absolute(&p))
                    .unwrap_or(p);
                *s = p.display().to_string();
            }
            toml::Value::Array(a) => a.iter_mut().for_each(|x| fix(x, dir)),
            _ => {}
        }
    }
    fn walk(t: &mut toml::Table, dir: &std::path::Path, table: &str) {
        for (k, v) in t.iter_mut() {
            match v {
                toml::Value::Table(sub) => walk(sub, dir, k),
                toml::Value::Array(a) if a.iter().all(|x| x.is_table()) && !a.is_empty() => {
                    for x in a.iter_mut() {
                        if let toml::Value::Table(sub) = x {
                            walk(sub, dir, table);
                        }
                    }
                }
                _ if k == "file" || k == "grid_file" || (table == "power" && k == "table") => {
                    fix(v, dir)
                }
                _ => {}
            }
        }
    }
    walk(t, dir, "");
}
