//! Route planning against independent solutions: the straight line in a uniform current,
//! Zermelo's navigation equation integrated by shooting in a linear shear, and a brute-force
//! search over routes in the double gyre.

use auv_core::current::analytic::{DoubleGyre, Linear};
use auv_core::plan::along::CurrentKind;
use auv_core::plan::constant::Constant;
use auv_core::plan::optimal::{Optimal, Settings};
use auv_core::plan::path::Path;
use auv_core::plan::planner::Planner;
use auv_core::plan::route::{route, Polygon, RouteObjective, RouteProblem, RouteSettings};
use auv_core::plan::{Mission, Objective};
use auv_core::{Matrix3, Vector3};
use std::sync::Arc;

#[path = "../../../tests/support/missions.rs"]
mod missions;

fn mission(kind: CurrentKind, energy_j: f64) -> Mission {
    missions::cubic_mission(kind, energy_j, 0.0)
}

fn problem(m: Mission, to: [f64; 2], objective: RouteObjective) -> RouteProblem {
    RouteProblem {
        mission: m,
        from_ned_m: [0.0, 0.0],
        to_ned_m: to,
        depth_m: 0.0,
        plane: None,
        objective,
        region: None,
        avoid: vec![],
    }
}

#[test]
fn in_a_uniform_current_the_route_is_the_straight_line() {
    for v in [[0.3, 0.1], [-0.4, 0.2], [0.0, -0.5]] {
        let m = mission(CurrentKind::Uniform(Vector3::new(v[0], v[1], 0.0)), 2e7);
        let p = problem(
            m,
            [6000.0, 8000.0],
            RouteObjective::MinEnergy { deadline_s: None },
        );
        let r = route(&p, &RouteSettings::default()).unwrap();
        let (sm, sp) = &r.straight;
        let sp = sp.as_ref().unwrap();
        assert!(r.plan.outcome.reached_end);
        let rel = (r.plan.outcome.energy_used_j - sp.outcome.energy_used_j).abs()
            / sp.outcome.energy_used_j;
        assert!(rel < 1e-3, "energy off the straight line's by {rel}");
        // The fixed-path plan on the same straight line, planned on its own.
        let own = Optimal
            .plan(
                sm,
                Objective::MinEnergy { deadline_s: None },
                &Settings::default(),
            )
            .unwrap();
        assert!(
            (own.outcome.energy_used_j - r.plan.outcome.energy_used_j).abs()
                <= 1e-3 * own.outcome.energy_used_j
        );
        assert_eq!(r.waypoints_ned_m.len(), 2, "{:?}", r.waypoints_ned_m);
    }
}

/// Zermelo's problem in the shear `v_east = s * north`, integrated independently: the heading
/// `theta` (from north) follows the co-states, `lambda_north' = -s lambda_east`,
/// `lambda_east' = 0`, `(cos theta, sin theta) ~ (lambda_north, lambda_east)`; shooting on
/// the initial heading and the arrival time.
fn zermelo_shear(s: f64, speed: f64, goal: [f64; 2]) -> f64 {
    let fly = |theta0: f64, t_end: f64| -> [f64; 2] {
        let (ln0, le) = (theta0.cos(), theta0.sin());
        let n = 4000;
        let h = t_end / n as f64;
        let f = |t: f64, x: [f64; 2]| -> [f64; 2] {
            let ln = ln0 - s * le * t;
            let norm = ln.hypot(le);
            [speed * ln / norm, speed * le / norm + s * x[0]]
        };
        let mut x = [0.0, 0.0];
        for k in 0..n {
            let t = k as f64 * h;
            let k1 = f(t, x);
            let k2 = f(
                t + 0.5 * h,
                [x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]],
            );
            let k3 = f(
                t + 0.5 * h,
                [x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]],
            );
            let k4 = f(t + h, [x[0] + h * k3[0], x[1] + h * k3[1]]);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        x
    };
    // Newton on (theta0, T) from the straight line's heading and time.
    let mut z = [goal[1].atan2(goal[0]), goal[0].hypot(goal[1]) / speed];
    for _ in 0..50 {
        let x = fly(z[0], z[1]);
        let r = [x[0] - goal[0], x[1] - goal[1]];
        if r[0].hypot(r[1]) < 1e-7 {
            return z[1];
        }
        let (d0, d1) = (1e-7, 1e-4 * z[1]);
        let a = fly(z[0] + d0, z[1]);
        let b = fly(z[0], z[1] + d1);
        let j = [
            [(a[0] - x[0]) / d0, (b[0] - x[0]) / d1],
            [(a[1] - x[1]) / d0, (b[1] - x[1]) / d1],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let dz0 = (-r[0] * j[1][1] + r[1] * j[0][1]) / det;
        let dz1 = (-j[0][0] * r[1] + j[1][0] * r[0]) / det;
        z = [z[0] + dz0, z[1] + dz1];
    }
    panic!("shooting did not converge");
}

#[test]
fn min_time_in_a_linear_shear_matches_zermelo_by_shooting() {
    for (s, speed, goal) in [
        (1e-4, 1.0, [0.0, 10_000.0]),
        (2e-4, 1.2, [2000.0, 12_000.0]),
        (-1e-4, 0.8, [-3000.0, 8000.0]),
    ] {
        let mut g = Matrix3::zeros();
        g[(1, 0)] = s;
        let field = Linear {
            velocity_ned_mps: Vector3::zeros(),
            gradient_per_s: g,
        };
        let m = mission(CurrentKind::Field(Arc::new(field)), 1e9);
        let p = problem(
            m,
            goal,
            RouteObjective::MinTime {
                water_speed_mps: speed,
            },
        );
        let r = route(&p, &RouteSettings::default()).unwrap();
        let exact = zermelo_shear(s, speed, goal);
        let t = r.plan.outcome.endurance_s;
        assert!(r.plan.outcome.reached_end);
        let rel = (t - exact) / exact;
        assert!(
            rel.abs() < 1e-3,
            "shear {s}: route {t:.2} s, Zermelo {exact:.2} s ({rel:+.2e}); straight {:?}",
            r.straight.1.as_ref().map(|p| p.outcome.endurance_s)
        );
        // The route is honest about its accuracy.
        assert!(r.estimate.relative < 1e-3, "{:?}", r.estimate);
        assert!(!r.straight_chosen);
    }
}

fn gyre() -> CurrentKind {
    CurrentKind::Field(Arc::new(DoubleGyre {
        amplitude_mps: 0.5 / std::f64::consts::PI,
        epsilon: 0.25,
        omega_rad_s: 2.0 * std::f64::consts::PI / 20_000.0,
        length_m: 10_000.0,
    }))
}

/// Every route through one or two intermediate waypoints of a grid over the gyres, planned by
/// the fixed-path planner: the route must be no worse than the best of them.
#[test]
fn in_the_double_gyre_no_brute_force_route_is_better() {
    let (from, to) = ([2000.0, 2000.0], [8000.0, 18_000.0]);
    for objective in [
        RouteObjective::MinTime {
            water_speed_mps: 0.6,
        },
        RouteObjective::MinEnergy { deadline_s: None },
    ] {
        let mut p = problem(mission(gyre(), 1e9), to, objective);
        p.from_ned_m = from;
        let r = route(&p, &RouteSettings::default()).unwrap();
        let value = |o: &auv_core::plan::Outcome| match objective {
            RouteObjective::MinTime { .. } => o.endurance_s,
            _ => o.energy_used_j,
        };
        let planner: Box<dyn Planner> = match objective {
            RouteObjective::MinTime { water_speed_mps } => {
                Box::new(Constant::Water(water_speed_mps))
            }
            _ => Box::new(Optimal),
        };
        let mine = value(&r.plan.outcome);
        let mut best_alt = f64::INFINITY;
        let grid: Vec<[f64; 2]> = (0..=5)
            .flat_map(|i| (0..=10).map(move |j| [i as f64 * 2000.0, j as f64 * 2000.0]))
            .collect();
        let mut try_path = |pts: Vec<[f64; 2]>| {
            let Ok(path) = Path::new(pts.iter().map(|q| Vector3::new(q[0], q[1], 0.0)).collect())
            else {
                return;
            };
            let m = Mission {
                path,
                ..p.mission.clone()
            };
            if let Ok(pl) = planner.plan(&m, objective.plan_objective(), &Settings::default()) {
                if pl.outcome.reached_end {
                    best_alt = best_alt.min(value(&pl.outcome));
                }
            }
        };
        try_path(vec![from, to]);
        for w in &grid {
            try_path(vec![from, *w, to]);
        }
        // Two waypoints: a coarser set for the energy objective (each plan is an optimal
        // schedule in a time-varying current).
        let every = match objective {
            RouteObjective::MinTime { .. } => 2,
            _ => 7,
        };
        for (k, w1) in grid.iter().enumerate().step_by(3) {
            for w2 in grid.iter().skip(k % every).step_by(every) {
                try_path(vec![from, *w1, *w2, to]);
            }
        }
        // The comparison means something only if some alternative reached the goal.
        assert!(
            best_alt.is_finite(),
            "{}: no brute-force alternative reached the goal",
            objective.as_str()
        );
        assert!(
            mine <= best_alt * (1.0 + 1e-9),
            "{}: route {mine}, brute force {best_alt}",
            objective.as_str()
        );
    }
}

#[test]
fn an_avoided_polygon_is_gone_around() {
    let m = mission(CurrentKind::Uniform(Vector3::zeros()), 1e9);
    let mut p = problem(
        m,
        [10_000.0, 0.0],
        RouteObjective::MinTime {
            water_speed_mps: 1.0,
        },
    );
    let island = Polygon {
        vertices_ned_m: vec![
            [4000.0, -1000.0],
            [4000.0, 1500.0],
            [6000.0, 1500.0],
            [6000.0, -1000.0],
        ],
    };
    p.avoid = vec![island.clone()];
    let r = route(&p, &RouteSettings::default()).unwrap();
    let pts: Vec<[f64; 2]> = r.waypoints_ned_m.iter().map(|q| [q.x, q.y]).collect();
    for w in pts.windows(2) {
        assert!(!island.meets(w[0], w[1]), "{pts:?}");
    }
    // Around the short side: the detour over the corner at east -1000 m.
    let detour = 2.0 * 4000.0f64.hypot(1000.0) + 2000.0;
    let t = r.plan.outcome.endurance_s;
    assert!(t > 10_000.0 && t < detour * 1.01, "{t}");
}

fn shear(s: f64) -> CurrentKind {
    let mut g = Matrix3::zeros();
    g[(1, 0)] = s;
    CurrentKind::Field(Arc::new(Linear {
        velocity_ned_mps: Vector3::zeros(),
        gradient_per_s: g,
    }))
}

#[test]
fn a_deadline_is_met_at_an_energy_cost() {
    let goal = [0.0, 12_000.0];
    let free = route(
        &problem(
            mission(shear(1e-4), 1e8),
            goal,
            RouteObjective::MinEnergy { deadline_s: None },
        ),
        &RouteSettings::default(),
    )
    .unwrap();
    let t_free = free.plan.outcome.endurance_s;
    let deadline = 0.7 * t_free;
    let r = route(
        &problem(
            mission(shear(1e-4), 1e8),
            goal,
            RouteObjective::MinEnergy {
                deadline_s: Some(deadline),
            },
        ),
        &RouteSettings::default(),
    )
    .unwrap();
    let o = &r.plan.outcome;
    assert!(
        o.reached_end && o.endurance_s <= deadline * (1.0 + 1e-9),
        "{} > {deadline}",
        o.endurance_s
    );
    assert!(o.energy_used_j > free.plan.outcome.energy_used_j);
    assert!(r.search.lambda_w > 0.0);
}

#[test]
fn beyond_the_battery_the_route_gets_closer_than_the_straight_line() {
    // 12 km across the shear on the energy for about 8 km in still water.
    let goal = [0.0, 12_000.0];
    let m = mission(shear(2e-4), 3.0e5);
    let r = route(
        &problem(m, goal, RouteObjective::MaxRange),
        &RouteSettings::default(),
    )
    .unwrap();
    let left = |m: &Mission, o: &auv_core::plan::Outcome| {
        let p = m.path.position(o.range_m);
        (p.x - goal[0]).hypot(p.y - goal[1])
    };
    let o = &r.plan.outcome;
    assert!(!o.reached_end);
    let (sm, sp) = &r.straight;
    let sp = sp.as_ref().unwrap();
    assert!(!sp.outcome.reached_end);
    let (mine, straight) = (left(&r.mission, o), left(sm, &sp.outcome));
    assert!(mine < straight, "{mine} m left, straight line {straight} m");
    // And when the goal is within reach, it is reached with the least energy.
    let near = [0.0, 4000.0];
    let r = route(
        &problem(mission(shear(2e-4), 3.0e5), near, RouteObjective::MaxRange),
        &RouteSettings::default(),
    )
    .unwrap();
    assert!(r.plan.outcome.reached_end);
}

#[test]
fn a_goal_past_the_end_of_the_data_is_said_so() {
    // A tidal current uniform in space is defined always; a field of finite time is not:
    // the double gyre is, so use a linear field wrapped to end at 1000 s.
    struct Ends(Linear);
    impl auv_core::current::CurrentField for Ends {
        fn sample(
            &self,
            p: &Vector3,
            t: f64,
            m: &Vector3,
        ) -> Result<auv_core::current::CurrentSample, auv_core::current::CurrentError> {
            if t > 1000.0 {
                return Err(auv_core::current::CurrentError::NoData {
                    x_m: p.x,
                    y_m: p.y,
                    z_m: p.z,
                    t_s: t,
                    reason: "after the forecast".into(),
                });
            }
            self.0.sample(p, t, m)
        }
    }
    let m = mission(
        CurrentKind::Field(Arc::new(Ends(Linear {
            velocity_ned_mps: Vector3::zeros(),
            gradient_per_s: Matrix3::zeros(),
        }))),
        1e9,
    );
    let e = route(
        &problem(
            m,
            [10_000.0, 0.0],
            RouteObjective::MinTime {
                water_speed_mps: 1.0,
            },
        ),
        &RouteSettings::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, auv_core::plan::route::RouteError::OutOfTime { .. }),
        "{e}"
    );
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config { cases: 12, ..Default::default() })]
    /// Whatever the linear current, the route is never worse than the straight line.
    #[test]
    fn never_worse_than_the_straight_line(
        v0 in proptest::array::uniform2(-0.4f64..0.4),
        g in proptest::array::uniform4(-1e-4f64..1e-4),
        to in proptest::array::uniform2(-8000.0f64..8000.0),
        time in proptest::bool::ANY,
    ) {
        proptest::prop_assume!(to[0].hypot(to[1]) > 2000.0);
        let mut grad = Matrix3::zeros();
        grad[(0, 0)] = g[0];
        grad[(0, 1)] = g[1];
        grad[(1, 0)] = g[2];
        grad[(1, 1)] = g[3];
        let kind = CurrentKind::Field(Arc::new(Linear {
            velocity_ned_mps: Vector3::new(v0[0], v0[1], 0.0),
            gradient_per_s: grad,
        }));
        let objective = if time {
            RouteObjective::MinTime { water_speed_mps: 1.5 }
        } else {
            RouteObjective::MinEnergy { deadline_s: None }
        };
        let settings = RouteSettings { search_cells: 16, max_legs: 32, ..RouteSettings::default() };
        let p = problem(mission(kind, 1e9), to, objective);
        let r = match route(&p, &settings) {
            Ok(r) => r,
            // No route is an answer only where the straight line does not reach the goal
            // either.
            Err(e) => {
                let planner: Box<dyn Planner> = if time {
                    Box::new(Constant::Water(1.5))
                } else {
                    Box::new(Optimal)
                };
                let straight = Path::new(vec![Vector3::zeros(), Vector3::new(to[0], to[1], 0.0)])
                    .unwrap();
                let m = Mission { path: straight, ..p.mission.clone() };
                let reached = planner
                    .plan(&m, objective.plan_objective(), &Settings::default())
                    .is_ok_and(|pl| pl.outcome.reached_end);
                proptest::prop_assert!(!reached, "no route ({}), but the straight line reaches", e);
                return Ok(());
            }
        };
        if let Ok(sp) = &r.straight.1 {
            let (o, so) = (&r.plan.outcome, &sp.outcome);
            if so.reached_end {
                proptest::prop_assert!(o.reached_end);
                let (x, y) = if time { (o.endurance_s, so.endurance_s) } else { (o.energy_used_j, so.energy_used_j) };
                proptest::prop_assert!(x <= y, "route {} straight {}", x, y);
            }
        }
    }
}

/// The least-energy route uses no more energy than the time-optimal routes (at several water
/// speeds) flown with the optimal speed schedule along them.
#[test]
fn the_energy_route_beats_time_optimal_routes_flown_at_the_best_speed() {
    for (kind, from, to) in [
        (shear(1e-4), [0.0, 0.0], [0.0, 10_000.0]),
        (gyre(), [2000.0, 2000.0], [8000.0, 18_000.0]),
    ] {
        let mut p = problem(
            mission(kind, 1e9),
            to,
            RouteObjective::MinEnergy { deadline_s: None },
        );
        p.from_ned_m = from;
        let mine = route(&p, &RouteSettings::default())
            .unwrap()
            .plan
            .outcome
            .energy_used_j;
        for u in [0.6, 1.0, 1.5] {
            let q = RouteProblem {
                objective: RouteObjective::MinTime { water_speed_mps: u },
                ..p.clone()
            };
            let Ok(t) = route(&q, &RouteSettings::default()) else {
                continue;
            };
            let flown = Optimal
                .plan(
                    &t.mission,
                    Objective::MinEnergy { deadline_s: None },
                    &Settings::default(),
                )
                .unwrap();
            assert!(
                mine <= flown.outcome.energy_used_j * (1.0 + 1e-6),
                "min_energy {mine} J, min_time route at {u} m/s flown optimally {} J",
                flown.outcome.energy_used_j
            );
        }
    }
}
