//! The energy planner against closed forms, the paper's rule, constant speeds and an
//! independent dynamic program.

use auv_core::current::{Alternating, Constituent, Tidal};
use auv_core::plan::along::{CurrentKind, PathCurrent, Stretch};
use auv_core::plan::best_speed::{
    best_speed, no_current_range_m, no_current_speed, PathComponents,
};
use auv_core::plan::optimal::{plan, score, Settings};
use auv_core::plan::path::Path;
use auv_core::plan::power::{Cubic, PowerModel, Table};
use auv_core::plan::propagate::{run, Options, Policy};
use auv_core::plan::{Mission, Mode, Objective, StopReason};
use auv_core::Vector3;
use proptest::prelude::*;
use std::sync::Arc;

fn cubic() -> Arc<Cubic> {
    Arc::new(Cubic {
        hotel_w: 20.0,
        coefficient: 24.0,
        max_speed_mps: 2.0,
    })
}

fn mission(path: Path, kind: CurrentKind, transient_j: f64) -> Mission {
    Mission {
        path,
        current: PathCurrent::new(kind),
        power: cubic(),
        leakage_w: 0.0,
        initial_energy_j: 1.728e6,
        final_energy_j: 0.0,
        transient_j,
    }
}

fn reversing(first: f64, period_s: f64) -> CurrentKind {
    CurrentKind::Alternating(Alternating {
        velocities_ned_mps: vec![
            Vector3::new(first, 0.0, 0.0),
            Vector3::new(-first, 0.0, 0.0),
        ],
        period_s,
    })
}

fn s() -> Settings {
    Settings::default()
}

/// Energy bookkeeping of a schedule: the segments' power times duration plus the transients
/// add up to the energy used, and energy never rises.
fn check_bookkeeping(m: &Mission, o: &auv_core::plan::Outcome) {
    let mut e = m.initial_energy_j;
    for g in &o.segments {
        e -= g.transient_j + g.power_w * (g.end_s - g.start_s);
        assert!(
            (e - g.energy_end_j).abs() <= 1e-6 * m.initial_energy_j,
            "{g:?}: {e}"
        );
        assert!(g.energy_end_j <= m.initial_energy_j && g.energy_end_j >= m.final_energy_j - 1e-6);
        assert!(g.end_s >= g.start_s && g.end_m >= g.start_m);
    }
    assert!((m.initial_energy_j - e - o.energy_used_j).abs() <= 1e-6 * m.initial_energy_j);
}

#[test]
fn case_study_without_current() {
    let m = mission(
        Path::straight(1e6).unwrap(),
        CurrentKind::Uniform(Vector3::zeros()),
        50e3,
    );
    for mode in [Mode::Paper, Mode::Optimal] {
        let r = plan(&m, mode, Objective::MaxRange, &s()).unwrap();
        let o = &r.outcome;
        assert_eq!(o.segments.len(), 1);
        let seg = o.segments[0];
        assert!((seg.water_speed_mps - 0.7469).abs() < 5e-5);
        assert!((seg.power_w - 30.0).abs() < 1e-6);
        assert!((o.endurance_s - 16.0 * 3600.0).abs() < 1e-2);
        assert!((o.range_m - 43_020.0).abs() < 5.0, "{}", o.range_m);
        assert!((o.range_m - no_current_range_m(1.728e6, 20.0, 24.0)).abs() < 1e-6);
        assert_eq!(o.stop_reason, StopReason::Battery);
        check_bookkeeping(&m, o);
    }
    assert!((no_current_speed(20.0, 24.0) - 0.7469).abs() < 5e-5);
}

/// In a uniform current the optimum is the closed form: range = budget g* / P*.
#[test]
fn optimal_matches_closed_forms_in_uniform_currents() {
    let rows: Vec<(f64, f64)> = (0..=80)
        .map(|k| {
            let u = k as f64 * 0.025;
            (u, 15.0 + 30.0 * u * u * u + 5.0 * u)
        })
        .collect();
    let table: Arc<dyn PowerModel> = Arc::new(Table::new(&rows).unwrap());
    for power in [cubic() as Arc<dyn PowerModel>, table] {
        for v in [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.3, 0.0, 0.0),
            Vector3::new(-0.5, 0.0, 0.0),
            Vector3::new(0.2, 0.35, 0.0),
            Vector3::new(-0.4, -0.3, 0.1),
        ] {
            let mut m = mission(Path::straight(1e7).unwrap(), CurrentKind::Uniform(v), 0.0);
            m.power = power.clone();
            m.leakage_w = 1.5;
            let c = PathComponents {
                along_mps: v.x,
                cross_mps: (v.y * v.y + v.z * v.z).sqrt(),
            };
            let b = best_speed(power.as_ref(), 1.5, c).unwrap();
            let expected = m.budget_j() * b.ground_speed_mps / b.power_w;
            let r = plan(&m, Mode::Optimal, Objective::MaxRange, &s()).unwrap();
            let rel = (r.outcome.range_m - expected).abs() / expected;
            assert!(
                rel < 1e-9,
                "{v:?}: {} vs {expected} ({rel})",
                r.outcome.range_m
            );
            let p = plan(&m, Mode::Paper, Objective::MaxRange, &s()).unwrap();
            assert!((p.outcome.range_m - expected).abs() / expected < 1e-12);
        }
    }
}

/// Where the current varies only along the path (no transients) the paper's myopic rule is
/// exact, and the optimal planner agrees with it.
#[test]
fn optimal_equals_myopic_rule_for_currents_frozen_in_time() {
    let st = vec![
        Stretch {
            from_m: 0.0,
            to_m: 10_000.0,
            velocity_ned_mps: Vector3::new(-0.3, 0.0, 0.0),
        },
        Stretch {
            from_m: 10_000.0,
            to_m: 25_000.0,
            velocity_ned_mps: Vector3::new(0.25, 0.1, 0.0),
        },
        Stretch {
            from_m: 25_000.0,
            to_m: 32_000.0,
            velocity_ned_mps: Vector3::new(0.0, -0.4, 0.0),
        },
    ];
    for length in [30_000.0, 1e6] {
        let m = mission(
            Path::straight(length).unwrap(),
            CurrentKind::Stretches(st.clone()),
            0.0,
        );
        for objective in [
            Objective::MaxRange,
            Objective::MinEnergy { deadline_s: None },
        ] {
            let o = plan(&m, Mode::Optimal, objective, &s()).unwrap().outcome;
            let p = plan(&m, Mode::Paper, objective, &s()).unwrap().outcome;
            assert!(
                (o.range_m - p.range_m).abs() <= 1e-6 * p.range_m,
                "{} vs {}",
                o.range_m,
                p.range_m
            );
            assert!((o.energy_used_j - p.energy_used_j).abs() <= 1e-6 * p.energy_used_j);
            check_bookkeeping(&m, &o);
        }
    }
}

/// A transient paid at each reversal; reversing currents: optimal beats the paper's rule
/// (errata 5) and beats every constant speed.
#[test]
fn reversals_with_transients() {
    for first in [0.2, -0.2] {
        let m = mission(
            Path::straight(1e6).unwrap(),
            reversing(first, 21600.0),
            50e3,
        );
        let o = plan(&m, Mode::Optimal, Objective::MaxRange, &s())
            .unwrap()
            .outcome;
        let p = plan(&m, Mode::Paper, Objective::MaxRange, &s())
            .unwrap()
            .outcome;
        assert!(
            o.range_m > p.range_m * 1.01,
            "{} vs {}",
            o.range_m,
            p.range_m
        );
        for k in 1..=40 {
            let u = 0.05 * k as f64;
            let c = run(&m, Policy::Constant(u), &Options::default()).unwrap();
            assert!(
                o.range_m >= c.range_m,
                "u = {u}: {} > {}",
                c.range_m,
                o.range_m
            );
        }
        check_bookkeeping(&m, &o);
        check_bookkeeping(&m, &p);
        assert_eq!(p.transients, 2);
    }
}

/// An independent dynamic program, in time, for a reversing current along a straight path:
/// decisions every `dt` (aligned with the reversals), water speeds on a grid of `du`, labels
/// `(s, E)` pruned to their Pareto front (farther or fuller). It shares no code with the
/// planner; every label is a schedule computed exactly, so its best range is a lower bound the
/// optimal planner must reach, and with fine grids it comes close to it.
#[test]
fn a_dynamic_program_cannot_beat_the_optimal_planner() {
    for (first, period_h, transient) in [
        (0.2, 6.0, 50e3),
        (-0.2, 6.0, 50e3),
        (0.3, 4.0, 20e3),
        (-0.35, 3.0, 0.0),
    ] {
        let m = mission(
            Path::straight(1e6).unwrap(),
            reversing(first, period_h * 3600.0),
            transient,
        );
        let opt = plan(&m, Mode::Optimal, Objective::MaxRange, &s())
            .unwrap()
            .outcome;
        let dp = dp_max_range(first, period_h * 3600.0, transient, 300.0, 0.01, 20.0);
        assert!(
            opt.range_m >= dp - 1e-6,
            "DP {dp} beats optimal {}",
            opt.range_m
        );
        // The DP cannot end exactly at a reversal (where the optimum for a counter-current
        // first runs out, saving a transient), so it trails by up to a few tenths of a percent.
        assert!(
            opt.range_m <= dp * 1.005,
            "optimal {} far above DP {dp}",
            opt.range_m
        );
    }
}

fn dp_max_range(first: f64, period_s: f64, transient: f64, dt: f64, du: f64, ds: f64) -> f64 {
    let (hotel, c, e0) = (20.0, 24.0, 1.728e6);
    let speeds: Vec<f64> = (1..)
        .map(|k| k as f64 * du)
        .take_while(|u| *u <= 2.0)
        .collect();
    let mut labels: Vec<(f64, f64)> = vec![(0.0, e0)];
    let mut best = 0.0f64;
    let mut w_prev = first;
    for k in 0.. {
        if labels.is_empty() {
            break;
        }
        let t = k as f64 * dt;
        let w = if ((t / period_s).floor() as i64) % 2 == 0 {
            first
        } else {
            -first
        };
        if k > 0 && w != w_prev && transient > 0.0 {
            labels.retain_mut(|(s, e)| {
                *e -= transient;
                best = best.max(*s);
                *e > 0.0
            });
        }
        w_prev = w;
        let mut next = Vec::with_capacity(labels.len() * speeds.len());
        for &(s, e) in &labels {
            for &u in &speeds {
                let (p, g) = (hotel + c * u * u * u, u + w);
                if g <= 0.0 {
                    continue;
                }
                let e1 = e - p * dt;
                if e1 > 0.0 {
                    next.push((s + g * dt, e1));
                } else {
                    best = best.max(s + g * e / p);
                }
            }
        }
        // Pareto front (keep a label only if no other is both farther and fuller), thinned
        // to one label per `ds` of distance.
        next.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
        let mut front: Vec<(f64, f64)> = Vec::new();
        for l in next {
            if front.last().is_none_or(|f| l.1 > f.1 && f.0 - l.0 >= ds) {
                front.push(l);
            }
        }
        labels = front;
    }
    best
}

#[test]
fn no_headway_is_a_result() {
    for v in [Vector3::new(-2.5, 0.0, 0.0), Vector3::new(0.5, 2.0, 0.0)] {
        let m = mission(
            Path::straight(10_000.0).unwrap(),
            CurrentKind::Uniform(v),
            0.0,
        );
        for mode in [Mode::Optimal, Mode::Paper, Mode::Constant(1.5)] {
            let o = plan(&m, mode, Objective::MaxRange, &s()).unwrap().outcome;
            assert_eq!(o.stop_reason, StopReason::NoHeadway);
            assert!(!o.reached_end);
            assert_eq!(o.range_m, 0.0);
            assert_eq!(o.energy_used_j, 0.0);
        }
    }
    // Headway lost half-way along: a stretch against the vehicle stronger than it.
    let st = vec![Stretch {
        from_m: 4000.0,
        to_m: 6000.0,
        velocity_ned_mps: Vector3::new(-2.2, 0.0, 0.0),
    }];
    let m = mission(
        Path::straight(10_000.0).unwrap(),
        CurrentKind::Stretches(st),
        0.0,
    );
    let o = plan(&m, Mode::Optimal, Objective::MaxRange, &s())
        .unwrap()
        .outcome;
    assert_eq!(o.stop_reason, StopReason::NoHeadway);
    assert!((o.range_m - 4000.0).abs() < 1e-9);
    // A tide that grows stronger than the vehicle: it stops when the tide overwhelms it.
    let tide = Tidal {
        mean_ned_mps: Vector3::zeros(),
        constituents: vec![Constituent {
            period_s: 44714.0,
            amplitude_ned_mps: Vector3::new(-2.5, 0.0, 0.0),
            phase_rad: std::f64::consts::FRAC_PI_2,
        }],
    };
    let m = mission(
        Path::straight(1e6).unwrap(),
        CurrentKind::Tidal(tide.clone()),
        0.0,
    );
    let o = plan(&m, Mode::Paper, Objective::MaxRange, &s())
        .unwrap()
        .outcome;
    assert_eq!(o.stop_reason, StopReason::NoHeadway);
    let v = tide.velocity_at(o.endurance_s);
    assert!((v.x + 2.0).abs() < 1e-3, "stopped where the tide is {v:?}");
}

#[test]
fn tidal_plans_report_a_small_discretization_error() {
    let tide = Tidal {
        mean_ned_mps: Vector3::new(0.03, 0.0, 0.0),
        constituents: vec![
            Constituent {
                period_s: 44714.0,
                amplitude_ned_mps: Vector3::new(0.35, 0.1, 0.0),
                phase_rad: 0.3,
            },
            Constituent {
                period_s: 43200.0,
                amplitude_ned_mps: Vector3::new(0.1, 0.05, 0.0),
                phase_rad: 1.1,
            },
        ],
    };
    let path = Path::new(vec![
        Vector3::zeros(),
        Vector3::new(20_000.0, 0.0, 0.0),
        Vector3::new(20_000.0, 15_000.0, 0.0),
        Vector3::new(0.0, 30_000.0, 0.0),
    ])
    .unwrap();
    let m = mission(path, CurrentKind::Tidal(tide), 5e3);
    for mode in [Mode::Optimal, Mode::Paper, Mode::Constant(0.8)] {
        let r = plan(&m, mode, Objective::MaxRange, &s()).unwrap();
        let o = &r.outcome;
        assert!(
            r.range_error_m <= 1e-3 * o.range_m,
            "{mode:?}: {}",
            r.range_error_m
        );
        // Against a much finer integration of the same schedule.
        let policy = match (mode, r.source) {
            (Mode::Optimal, Some(auv_core::plan::optimal::Source::Extremal(mu0))) => {
                Policy::Extremal { mu0_w: mu0 }
            }
            (Mode::Optimal, Some(auv_core::plan::optimal::Source::Constant(u)))
            | (Mode::Constant(u), _) => Policy::Constant(u),
            _ => Policy::Paper,
        };
        let fine = run(
            &m,
            policy,
            &Options {
                record: false,
                step_m: 5.0,
                max_step_s: 15.0,
            },
        )
        .unwrap();
        assert!(
            (fine.range_m - o.range_m).abs() <= 1e-3 * o.range_m,
            "{mode:?}: {} vs {}",
            fine.range_m,
            o.range_m
        );
        check_bookkeeping(&m, o);
    }
    let o = plan(&m, Mode::Optimal, Objective::MaxRange, &s())
        .unwrap()
        .outcome;
    let p = plan(&m, Mode::Paper, Objective::MaxRange, &s())
        .unwrap()
        .outcome;
    assert!(o.range_m >= p.range_m);
}

#[test]
fn min_energy_with_a_deadline() {
    let m = mission(
        Path::straight(30_000.0).unwrap(),
        reversing(0.2, 21600.0),
        10e3,
    );
    let free = plan(
        &m,
        Mode::Optimal,
        Objective::MinEnergy { deadline_s: None },
        &s(),
    )
    .unwrap()
    .outcome;
    assert!(free.reached_end);
    let deadline = 0.8 * free.endurance_s;
    let r = plan(
        &m,
        Mode::Optimal,
        Objective::MinEnergy {
            deadline_s: Some(deadline),
        },
        &s(),
    )
    .unwrap();
    let o = &r.outcome;
    assert!(o.reached_end);
    assert!(
        o.endurance_s <= deadline * (1.0 + 1e-9),
        "{} > {deadline}",
        o.endurance_s
    );
    assert!(o.energy_used_j >= free.energy_used_j);
    // No constant speed that meets the deadline uses less energy.
    for k in 1..=200 {
        let c = run(&m, Policy::Constant(0.01 * k as f64), &Options::default()).unwrap();
        if c.reached_end && c.endurance_s <= deadline {
            assert!(c.energy_used_j >= o.energy_used_j * (1.0 - 1e-9));
        }
    }
    check_bookkeeping(&m, o);
}

fn arb_kind() -> impl Strategy<Value = CurrentKind> {
    prop_oneof![
        (-0.6f64..0.6, -0.4f64..0.4)
            .prop_map(|(a, b)| CurrentKind::Uniform(Vector3::new(a, b, 0.0))),
        (-0.5f64..0.5, -0.3f64..0.3, 3600.0f64..30000.0).prop_map(|(a, b, p)| {
            CurrentKind::Alternating(Alternating {
                velocities_ned_mps: vec![Vector3::new(a, b, 0.0), Vector3::new(-a, 0.5 * b, 0.0)],
                period_s: p,
            })
        }),
        (-0.1f64..0.1, 0.0f64..0.6, 0.0f64..6.3).prop_map(|(mean, amp, ph)| CurrentKind::Tidal(
            Tidal {
                mean_ned_mps: Vector3::new(mean, 0.0, 0.0),
                constituents: vec![Constituent {
                    period_s: 44714.0,
                    amplitude_ned_mps: Vector3::new(amp, 0.3 * amp, 0.0),
                    phase_rad: ph
                }],
            }
        )),
        (prop::collection::vec((-0.5f64..0.5, -0.3f64..0.3), 1..5)).prop_map(|v| {
            CurrentKind::Stretches(
                v.iter()
                    .enumerate()
                    .map(|(i, (a, b))| Stretch {
                        from_m: i as f64 * 8000.0,
                        to_m: (i + 1) as f64 * 8000.0,
                        velocity_ned_mps: Vector3::new(*a, *b, 0.0),
                    })
                    .collect(),
            )
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..ProptestConfig::default()
    })]

    /// On random scenarios the optimal planner is never worse than the paper's rule or any
    /// constant speed, for either objective, and its books balance.
    #[test]
    fn optimal_is_never_worse(
        kind in arb_kind(),
        length in prop_oneof![Just(1e6), 5000.0f64..60000.0],
        transient in 0.0f64..60000.0,
        hotel in 5.0f64..60.0,
        leak in 0.0f64..3.0,
        u in 0.1f64..2.0,
        min_energy in any::<bool>(),
    ) {
        let mut m = mission(Path::straight(length).unwrap(), kind, transient);
        m.power = Arc::new(Cubic { hotel_w: hotel, coefficient: 24.0, max_speed_mps: 2.0 });
        m.leakage_w = leak;
        let objective = if min_energy { Objective::MinEnergy { deadline_s: None } } else { Objective::MaxRange };
        let o = plan(&m, Mode::Optimal, objective, &s()).unwrap().outcome;
        let p = plan(&m, Mode::Paper, objective, &s()).unwrap().outcome;
        let c = plan(&m, Mode::Constant(u), objective, &s()).unwrap().outcome;
        let so = score(&m, objective, &o);
        prop_assert!(so >= score(&m, objective, &p), "paper better: {:?} vs {:?}", p.range_m, o.range_m);
        prop_assert!(so >= score(&m, objective, &c), "constant {u} better: {:?} vs {:?}", c.range_m, o.range_m);
        prop_assert!(o.range_m.is_finite() && o.energy_used_j.is_finite() && o.endurance_s.is_finite());
        check_bookkeeping(&m, &o);
    }
}

/// A step that ends a rounding error short of a corner (RK4's sum of 200 m steps lands
/// 2e-12 m short of 12 km) still pays the corner's transient: at every constant speed and
/// along the extremals, in a tide too weak to matter, the propagation's transients and energy
/// are the audit's.
#[test]
fn a_corner_reached_a_rounding_error_short_still_pays_its_transient() {
    use auv_core::current::{Constituent, Tidal};
    use auv_core::plan::audit::audit;
    use auv_core::plan::propagate::{run, Options, Policy};
    let m = Mission {
        path: Path::new(vec![
            Vector3::new(0.0, 0.0, 5.0),
            Vector3::new(12_000.0, 0.0, 5.0),
            Vector3::new(0.0, 0.0, 5.0),
        ])
        .unwrap(),
        current: PathCurrent::new(CurrentKind::Tidal(Tidal {
            mean_ned_mps: Vector3::new(0.02, 0.0, 0.0),
            constituents: vec![Constituent {
                period_s: 44_714.0,
                amplitude_ned_mps: Vector3::zeros(),
                phase_rad: 0.0,
            }],
        })),
        power: Arc::new(Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        }),
        leakage_w: 0.5,
        initial_energy_j: 3.0e6,
        final_energy_j: 1.0e5,
        transient_j: 5000.0,
    };
    let mut policies: Vec<Policy> = (0..60)
        .map(|k| Policy::Constant(0.4 + 0.02 * k as f64 + 1e-4 * (k % 7) as f64))
        .collect();
    policies.extend((0..20).map(|k| Policy::Extremal {
        mu0_w: 0.01 * k as f64,
    }));
    for p in policies {
        let o = run(&m, p, &Options::default()).unwrap();
        assert!(o.reached_end, "{p:?}");
        assert_eq!(o.transients, 1, "{p:?}");
        let a = audit(&m, &o).unwrap();
        assert_eq!(a.transients, 1, "{p:?}");
        assert!(
            (a.energy_used_j - o.energy_used_j).abs() < 1e-3,
            "{p:?}: {} vs {}",
            a.energy_used_j,
            o.energy_used_j
        );
    }
}
