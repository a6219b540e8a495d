//! Invariants that every plan satisfies, checked over many random scenarios: tides with the
//! launch phase swept over a whole cycle, reversals, stretches, cross currents, zig-zag paths,
//! both objectives, with and without deadlines, for every mode. These are the physics a plan
//! cannot break whatever the planner does inside; the audit (`plan::audit`) is checked here to
//! be what the plan reports.

use auv_core::current::{Alternating, Constituent, Tidal};
use auv_core::plan::along::{CurrentKind, PathCurrent, Stretch};
use auv_core::plan::audit::audit;
use auv_core::plan::optimal::{plan, score, PlanReport, Settings};
use auv_core::plan::path::Path;
use auv_core::plan::power::{Cubic, PowerModel, Table};
use auv_core::plan::{Mission, Mode, Objective, Outcome};
use auv_core::Vector3;
use proptest::prelude::*;
use std::f64::consts::PI;
use std::sync::Arc;

/// A current of each kind the planner distinguishes, with cross components.
fn arb_kind() -> impl Strategy<Value = CurrentKind> {
    prop_oneof![
        (-0.6f64..0.6, -0.4f64..0.4)
            .prop_map(|(a, b)| CurrentKind::Uniform(Vector3::new(a, b, 0.0))),
        (-0.5f64..0.5, -0.3f64..0.3, 1800.0f64..30000.0).prop_map(|(a, b, p)| {
            CurrentKind::Alternating(Alternating {
                velocities_ned_mps: vec![Vector3::new(a, b, 0.0), Vector3::new(-a, 0.5 * b, 0.0)],
                period_s: p,
            })
        }),
        // Tides: the launch phase anywhere in the cycle, up to strong enough to hold the
        // vehicle nearly still against it.
        (-0.1f64..0.1, 0.0f64..0.9, 0.0f64..(2.0 * PI), 0.0f64..0.5).prop_map(
            |(mean, amp, ph, cross)| CurrentKind::Tidal(Tidal {
                mean_ned_mps: Vector3::new(mean, 0.0, 0.0),
                constituents: vec![
                    Constituent {
                        period_s: 44714.0,
                        amplitude_ned_mps: Vector3::new(amp, cross * amp, 0.0),
                        phase_rad: ph,
                    },
                    Constituent {
                        period_s: 43200.0,
                        amplitude_ned_mps: Vector3::new(0.2 * amp, 0.0, 0.0),
                        phase_rad: 0.5 * ph,
                    },
                ],
            })
        ),
        (prop::collection::vec((-0.5f64..0.5, -0.3f64..0.3), 1..5)).prop_map(|v| {
            CurrentKind::Stretches(
                v.iter()
                    .enumerate()
                    .map(|(i, (a, b))| Stretch {
                        from_m: i as f64 * 7000.0,
                        to_m: (i + 1) as f64 * 7000.0,
                        velocity_ned_mps: Vector3::new(*a, *b, 0.0),
                    })
                    .collect(),
            )
        }),
    ]
}

fn arb_path() -> impl Strategy<Value = Path> {
    prop_oneof![
        (3000.0f64..60000.0).prop_map(|l| Path::straight(l).unwrap()),
        // A zig-zag with legs in every direction (corners are events too).
        (prop::collection::vec((2000.0f64..12000.0, -PI..PI), 2..5)).prop_map(|legs| {
            let mut p = vec![Vector3::zeros()];
            for (len, dir) in legs {
                let last = *p.last().unwrap();
                p.push(last + Vector3::new(len * dir.cos(), len * dir.sin(), 0.0));
            }
            Path::new(p).unwrap()
        }),
    ]
}

/// A power curve: the paper's cubic, or a measured table (with a quadratic term) of the same
/// hotel load and coefficient.
fn power(table: bool, hotel: f64, c: f64) -> Arc<dyn PowerModel> {
    if table {
        let rows: Vec<(f64, f64)> = (0..=40)
            .map(|k| {
                let u = k as f64 * 0.05;
                (u, hotel + c * u * u * u + 4.0 * u * u)
            })
            .collect();
        Arc::new(Table::new(&rows).unwrap())
    } else {
        Arc::new(Cubic {
            hotel_w: hotel,
            coefficient: c,
            max_speed_mps: 2.0,
        })
    }
}

/// The invariants of one plan.
fn check(m: &Mission, r: &PlanReport) -> Result<(), TestCaseError> {
    let o: &Outcome = &r.outcome;
    let budget = m.budget_j();
    prop_assert!(o.range_m.is_finite() && o.endurance_s.is_finite() && o.energy_used_j.is_finite());
    prop_assert!(o.range_m >= 0.0 && o.range_m <= m.path.length_m() * (1.0 + 1e-12));
    prop_assert!(o.energy_used_j <= budget * (1.0 + 1e-9) + 1e-6);
    // The hotel load and the leakage are paid all the time.
    let floor = (m.power.hotel_w() + m.leakage_w) * o.endurance_s;
    prop_assert!(
        o.energy_used_j >= floor * (1.0 - 1e-9) - 1e-6,
        "energy {} below hotel and leakage {floor}",
        o.energy_used_j
    );
    let mut e = m.initial_energy_j;
    let (mut t, mut s) = (0.0, 0.0);
    for g in &o.segments {
        // Contiguous in time and distance.
        prop_assert!(
            (g.start_s - t).abs() <= 1e-9 * (1.0 + t),
            "gap in time at {t}"
        );
        prop_assert!(
            (g.start_m - s).abs() <= 1e-9 * (1.0 + s),
            "gap in distance at {s}"
        );
        prop_assert!(g.end_s >= g.start_s && g.end_m >= g.start_m);
        // Each segment's power is the curve at its speed (plus leakage), unless it is the
        // zero-length record of a transient.
        if g.end_s > g.start_s {
            let p = m.power.power_w(g.water_speed_mps) + m.leakage_w;
            prop_assert!((g.power_w - p).abs() <= 1e-9 * p, "{g:?}: power {p}");
            prop_assert!(g.water_speed_mps <= m.power.max_speed_mps() * (1.0 + 1e-12));
        }
        // The books balance.
        e -= g.transient_j + g.power_w * (g.end_s - g.start_s);
        prop_assert!(
            (e - g.energy_end_j).abs() <= 1e-9 * m.initial_energy_j,
            "{g:?}: {e}"
        );
        prop_assert!(g.energy_end_j >= m.final_energy_j - 1e-6 * budget);
        // The ground speed is the current's at the segment: exactly for currents constant
        // between events; for currents that change during the segment, between the least and
        // the greatest ground speed that the segment's water speed gives over it.
        // (Slivers between two events a hair apart are too short to sample inside.)
        if g.end_s - g.start_s > 1e-6 * (1.0 + g.start_s) {
            let at = |f: f64| {
                let (sm, tm) = (
                    g.start_m + f * (g.end_m - g.start_m),
                    g.start_s + f * (g.end_s - g.start_s),
                );
                let c = m
                    .current
                    .components(&m.path, m.path.leg_at(sm), sm, tm)
                    .unwrap();
                let q = (g.water_speed_mps.powi(2) - c.cross_mps.powi(2)).max(0.0);
                c.along_mps + q.sqrt()
            };
            let (lo, hi) = if m.current.is_piecewise_constant() {
                (at(0.5), at(0.5))
            } else {
                (0..=16)
                    .map(|k| at(k as f64 / 16.0))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                        (a.min(x), b.max(x))
                    })
            };
            // (Landing on an event is exact to a micrometre.)
            let tol = 1e-9 * (1.0 + hi.abs()) + 1e-6 / (g.end_s - g.start_s);
            prop_assert!(
                g.ground_speed_mps >= lo - tol && g.ground_speed_mps <= hi + tol,
                "{g:?}: ground speed between {lo} and {hi}, plan {:?} of {m:?}",
                r.planner
            );
        }
        t = g.end_s;
        s = g.end_m;
    }
    if !o.segments.is_empty() {
        prop_assert!((t - o.endurance_s).abs() <= 1e-9 * (1.0 + t));
        prop_assert!((s - o.range_m).abs() <= 1e-9 * (1.0 + s));
        prop_assert!(
            (m.initial_energy_j - e - o.energy_used_j).abs() <= 1e-9 * m.initial_energy_j,
            "books {} against {}: {:?} {:?} of {m:?}",
            m.initial_energy_j - e,
            o.energy_used_j,
            r.planner,
            o.segments.last()
        );
    }
    if o.reached_end {
        prop_assert!((o.range_m - m.path.length_m()).abs() <= 1e-6 * m.path.length_m());
    }
    // The reported errors are the audit's, and within 0.1 %.
    let a = audit(m, o).unwrap();
    prop_assert_eq!(a.range_error_m, r.range_error_m);
    prop_assert_eq!(a.energy_error_j, r.energy_error_j);
    prop_assert!(r.range_error_m <= 1e-3 * o.range_m.max(1.0));
    prop_assert!(r.energy_error_j <= 1e-3 * budget);
    Ok(())
}

fn mission(
    path: Path,
    kind: CurrentKind,
    power: Arc<dyn PowerModel>,
    transient_j: f64,
    leak: f64,
) -> Mission {
    Mission {
        path,
        current: PathCurrent::new(kind),
        power,
        leakage_w: leak,
        initial_energy_j: 1.728e6,
        final_energy_j: 1e5,
        transient_j,
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(40),
        failure_persistence: None,
        // The same cases on every run (CI is reproducible); widen the search locally with
        // PROPTEST_CASES and another seed.
        rng_seed: proptest::test_runner::RngSeed::Fixed(
            option_env!("AUV_PROPTEST_SEED").map_or(20261214, |s| s.parse().unwrap_or(20261214)),
        ),
        ..ProptestConfig::default()
    })]

    /// Every mode's plan keeps the invariants, and `optimal` is never worse than `paper` or
    /// the constant speed: less energy when they reach the end, no less far when they do not.
    #[test]
    fn every_plan_keeps_the_invariants(
        kind in arb_kind(),
        path in arb_path(),
        (table, hotel, c) in (any::<bool>(), 5.0f64..60.0, 10.0f64..60.0),
        transient in 0.0f64..60000.0,
        leak in 0.0f64..3.0,
        u in 0.2f64..1.8,
        objective in 0usize..3,
        deadline_factor in 0.7f64..1.5,
    ) {
        let m = mission(path, kind, power(table, hotel, c), transient, leak);
        let settings = Settings::default();
        let paper = plan(&m, Mode::Paper, Objective::MaxRange, &settings).map_err(|e| TestCaseError::fail(format!("paper: {e} in {m:?}")))?;
        check(&m, &paper)?;
        let constant = plan(&m, Mode::Constant(u), Objective::MaxRange, &settings).map_err(|e| TestCaseError::fail(format!("constant: {e} in {m:?}")))?;
        check(&m, &constant)?;
        let objective = match objective {
            0 => Objective::MaxRange,
            1 => Objective::MinEnergy { deadline_s: None },
            _ => Objective::MinEnergy { deadline_s: Some(deadline_factor * paper.outcome.endurance_s.max(600.0)) },
        };
        let opt = plan(&m, Mode::Optimal, objective, &settings).map_err(|e| TestCaseError::fail(format!("{e} for {objective:?} in {m:?}")))?;
        check(&m, &opt)?;
        let so = score(&m, objective, &opt.outcome);
        // The scores compare reaching the end (less energy is better) and not (farther is
        // better); allow the audit's tolerance.
        let slack = 1e-3 * m.path.length_m();
        for (name, other) in [("paper", &paper), ("constant", &constant)] {
            prop_assert!(
                so >= score(&m, objective, &other.outcome) - slack,
                "{name} better for {objective:?}: {} m, {} J vs {} m, {} J ({:?}) in {m:?}",
                other.outcome.range_m, other.outcome.energy_used_j,
                opt.outcome.range_m, opt.outcome.energy_used_j, opt.source
            );
        }
    }

    /// The extremal search alone, with the paper's rule and constant speeds switched off, is
    /// still never worse than the paper's rule (up to the search's resolution): the family of
    /// extremals holds the optimum, it is not the baselines that make `optimal` good.
    #[test]
    fn the_extremal_search_alone_beats_the_paper(
        kind in arb_kind(),
        length in 5000.0f64..60000.0,
        (table, hotel, c) in (any::<bool>(), 5.0f64..60.0, 10.0f64..60.0),
        transient in 0.0f64..60000.0,
        leak in 0.0f64..3.0,
        min_energy in any::<bool>(),
    ) {
        let m = mission(Path::straight(length).unwrap(), kind, power(table, hotel, c), transient, leak);
        let objective = if min_energy { Objective::MinEnergy { deadline_s: None } } else { Objective::MaxRange };
        let alone = Settings { baselines: false, paper_baseline: false, ..Settings::default() };
        let opt = plan(&m, Mode::Optimal, objective, &alone).unwrap();
        check(&m, &opt)?;
        prop_assert!(matches!(opt.source, Some(auv_core::plan::optimal::Source::Extremal(_))));
        let paper = plan(&m, Mode::Paper, objective, &Settings::default()).unwrap();
        let (so, sp) = (score(&m, objective, &opt.outcome), score(&m, objective, &paper.outcome));
        prop_assert!(
            so >= sp - 2e-3 * length,
            "paper better for {objective:?}: {} m, {} J vs {} m, {} J in {m:?}",
            paper.outcome.range_m, paper.outcome.energy_used_j,
            opt.outcome.range_m, opt.outcome.energy_used_j
        );
    }
}

/// The tide: the example's out-and-back with the phase that used to print 5.7 kJ for
/// 3.3 h. Swept over a whole tidal cycle, every launch's plan pays at least its hotel load.
#[test]
fn a_tide_swept_over_its_cycle_never_gives_free_energy() {
    let path = Path::new(vec![
        Vector3::new(0.0, 0.0, 5.0),
        Vector3::new(12000.0, 0.0, 5.0),
        Vector3::new(0.0, 0.0, 5.0),
    ])
    .unwrap();
    let power = power(false, 20.0, 24.0);
    for k in 0..24 {
        let phase = -86.95442f64.to_radians() + 2.0 * PI * k as f64 / 24.0;
        let kind = CurrentKind::Tidal(Tidal {
            mean_ned_mps: Vector3::new(0.02, 0.0, 0.0),
            constituents: vec![Constituent {
                period_s: 44714.0,
                amplitude_ned_mps: Vector3::new(0.3, 0.05, 0.0),
                phase_rad: phase,
            }],
        });
        let mut m = mission(path.clone(), kind, power.clone(), 5000.0, 0.5);
        m.final_energy_j = 1e5;
        let r = plan(
            &m,
            Mode::Optimal,
            Objective::MinEnergy { deadline_s: None },
            &Settings::default(),
        )
        .unwrap();
        let o = &r.outcome;
        assert!(o.reached_end, "phase {k}");
        assert!(
            o.energy_used_j >= 20.5 * o.endurance_s,
            "phase {k}: {} J in {} s",
            o.energy_used_j,
            o.endurance_s
        );
        assert!(
            r.range_error_m <= 24.0 && r.energy_error_j <= 1628.0,
            "{r:?}"
        );
    }
}
