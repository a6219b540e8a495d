//! The outer loop's current estimation and change detection in the closed loop, on the
//! BlueROV2 Heavy with noisy sensors.

use auv_core::control::reference::SmoothPath;
use auv_core::current::{Alternating, CurrentField, Uniform};
use auv_core::plan::along::{CurrentKind, PathCurrent};
use auv_core::plan::path::Path;
use auv_core::plan::power::Cubic;
use auv_core::plan::{Mission, Mode, Objective};
use auv_core::sim::closed_loop::{EnergySetup, Loop, LoopConfig, Sample, Simulation};
use auv_core::sim::outer_loop::{EstimatorSettings, OuterLoop};
use auv_core::Vector3;
use std::sync::Arc;

fn setup(
    length: f64,
) -> (
    auv_core::sim::closed_loop::Vehicle6,
    Path,
    SmoothPath,
    EnergySetup,
) {
    let v = auv_core::sim::presets::bluerov2_heavy();
    let pts = [Vector3::new(0.0, 0.0, 3.0), Vector3::new(length, 0.0, 3.0)];
    let e = EnergySetup {
        initial_energy_j: v.battery.full_energy_j(),
        final_energy_j: 0.0,
        hotel_w: 20.0,
        leakage_w: 0.0,
    };
    (
        v,
        Path::new(pts.to_vec()).unwrap(),
        SmoothPath::new(&pts, 5.0).unwrap(),
        e,
    )
}

/// A forecast that knows nothing: still water.
fn blind_mission(path: &Path) -> Mission {
    Mission {
        path: path.clone(),
        current: PathCurrent::new(CurrentKind::Uniform(Vector3::zeros())),
        power: Arc::new(Cubic {
            hotel_w: 20.0,
            coefficient: 2900.0,
            max_speed_mps: 0.8,
        }),
        leakage_w: 0.0,
        initial_energy_j: 9.5e5,
        final_energy_j: 0.0,
        transient_j: 0.0,
    }
}

fn only(power: bool, thrust: bool, dvl: bool) -> EstimatorSettings {
    EstimatorSettings {
        use_power: power,
        use_thrust: thrust,
        use_dvl: dvl,
        ..EstimatorSettings::default()
    }
}

/// Each estimator alone finds a steady 0.2 m/s current within 0.02 m/s within 60 s, from a
/// forecast of still water, and stays there.
#[test]
fn each_estimator_finds_a_steady_current_within_a_minute() {
    let (v, path, smooth, energy) = setup(2000.0);
    let truth = Vector3::new(0.2, 0.0, 0.0);
    let water = Uniform::new(truth);
    for (name, est) in [
        ("power", only(true, false, false)),
        ("thrust", only(false, true, false)),
        ("dvl", only(false, false, true)),
    ] {
        let mut opt = OuterLoop::new(
            v.clone(),
            blind_mission(&path),
            Mode::Constant(0.4).planner(),
            Objective::MaxRange,
            20.0,
            est,
        );
        let cfg = LoopConfig {
            max_duration_s: 300.0,
            ticks_per_sample: 50,
            feed_forward_estimate: false,
            ..LoopConfig::default()
        };
        let mut worst_after = 0.0f64;
        let mut first_within = None;
        Simulation::new(
            Loop {
                vehicle: &v,
                current: &water,
                forecast: &water,
                path: &smooth,
                energy,
                config: cfg,
            },
            &mut opt,
        )
        .run(&mut |s: &Sample| {
            let (e, _) = s.estimate.unwrap();
            let err = (e - truth).norm();
            if err < 0.02 && first_within.is_none() {
                first_within = Some(s.t_s);
            }
            if s.t_s >= 60.0 {
                worst_after = worst_after.max(err);
            }
        });
        assert!(
            first_within.is_some_and(|t| t <= 60.0),
            "{name}: first within 0.02 m/s at {first_within:?}"
        );
        assert!(
            worst_after < 0.02,
            "{name}: worst error after 60 s {worst_after}"
        );
        assert!(
            opt.changes_s.is_empty() || opt.changes_s.iter().all(|t| *t < 60.0),
            "{name}: changes {:?}",
            opt.changes_s
        );
    }
}

/// A reversal of the current is detected within 30 s, each time.
#[test]
fn a_reversal_is_detected_within_30_s() {
    let (v, path, smooth, energy) = setup(3000.0);
    let field = Alternating {
        velocities_ned_mps: vec![Vector3::new(0.2, 0.0, 0.0), Vector3::new(-0.2, 0.0, 0.0)],
        period_s: 600.0,
    };
    let mut opt = OuterLoop::new(
        v.clone(),
        blind_mission(&path),
        Mode::Constant(0.4).planner(),
        Objective::MaxRange,
        20.0,
        EstimatorSettings::default(),
    );
    let cfg = LoopConfig {
        max_duration_s: 2100.0,
        ..LoopConfig::default()
    };
    Simulation::new(
        Loop {
            vehicle: &v,
            current: &field,
            forecast: &field,
            path: &smooth,
            energy,
            config: cfg,
        },
        &mut opt,
    )
    .run(&mut |_: &Sample| {});
    for reversal in [600.0, 1200.0, 1800.0] {
        assert!(
            opt.changes_s
                .iter()
                .any(|t| *t >= reversal && *t <= reversal + 30.0),
            "reversal at {reversal} s: detections {:?}",
            opt.changes_s
        );
    }
    // Nothing else but the start (while the forecast of still water is corrected).
    let spurious: Vec<f64> = opt
        .changes_s
        .iter()
        .copied()
        .filter(|t| {
            *t > 90.0
                && ![600.0, 1200.0, 1800.0]
                    .iter()
                    .any(|r| *t >= *r && *t <= r + 30.0)
        })
        .collect();
    assert!(spurious.is_empty(), "{spurious:?}");
}

/// An hour of steady current with sensor noise raises no alarm (after the first correction
/// of the forecast).
#[test]
fn no_false_alarm_in_an_hour_of_steady_current() {
    let (v, path, smooth, energy) = setup(4000.0);
    let truth = Vector3::new(0.15, -0.1, 0.0);
    let water = Uniform::new(truth);
    let mut m = blind_mission(&path);
    m.current = PathCurrent::new(CurrentKind::Uniform(truth));
    let mut opt = OuterLoop::new(
        v.clone(),
        m,
        Mode::Constant(0.4).planner(),
        Objective::MaxRange,
        20.0,
        EstimatorSettings::default(),
    );
    let cfg = LoopConfig {
        max_duration_s: 3600.0,
        ..LoopConfig::default()
    };
    let s = Simulation::new(
        Loop {
            vehicle: &v,
            current: &water,
            forecast: &water,
            path: &smooth,
            energy,
            config: cfg,
        },
        &mut opt,
    )
    .run(&mut |_: &Sample| {});
    assert!(s.duration_s >= 3599.0, "{:?}", s.stop_reason);
    assert!(
        opt.changes_s.is_empty(),
        "false alarms at {:?}",
        opt.changes_s
    );
    let (e, err) = s.final_estimate.unwrap();
    assert!(err < 0.02, "{e} vs {truth}");
    let _ = water.sample(&Vector3::zeros(), 0.0, &Vector3::zeros());
}

/// The closed loop against the planner, with the power curve calibrated from the same vehicle.
mod against_the_planner {
    use super::*;
    use auv_core::plan::power::Table;
    use auv_core::sim::calibrate::{calibrate, CalibrationSettings};
    use auv_core::sim::closed_loop::{LoopStop, Summary};

    fn calibrated() -> Arc<Table> {
        let v = auv_core::sim::presets::bluerov2_heavy();
        let c = calibrate(&v, 20.0, &CalibrationSettings::default());
        let rows: Vec<(f64, f64)> = c.points.iter().map(|p| (p.speed_mps, p.power_w)).collect();
        Arc::new(Table::new(&rows).unwrap())
    }

    fn mission(power: Arc<Table>, kind: CurrentKind, energy_j: f64, transient_j: f64) -> Mission {
        Mission {
            path: Path::new(vec![
                Vector3::new(0.0, 0.0, 3.0),
                Vector3::new(60_000.0, 0.0, 3.0),
            ])
            .unwrap(),
            current: PathCurrent::new(kind),
            power,
            leakage_w: 0.0,
            initial_energy_j: energy_j,
            final_energy_j: 0.0,
            transient_j,
        }
    }

    fn fly(m: &Mission, mode: Mode) -> (Summary, OuterLoop) {
        let v = auv_core::sim::presets::bluerov2_heavy();
        let smooth = SmoothPath::new(m.path.points(), 5.0).unwrap();
        let field = m.current.field(&m.path);
        let energy = EnergySetup {
            initial_energy_j: m.initial_energy_j,
            final_energy_j: 0.0,
            hotel_w: 20.0,
            leakage_w: 0.0,
        };
        let mut opt = OuterLoop::new(
            v.clone(),
            m.clone(),
            mode.planner(),
            Objective::MaxRange,
            20.0,
            EstimatorSettings::default(),
        );
        let s = Simulation::new(
            Loop {
                vehicle: &v,
                current: &*field,
                forecast: &*field,
                path: &smooth,
                energy,
                config: LoopConfig::default(),
            },
            &mut opt,
        )
        .run(&mut |_: &Sample| {});
        assert_eq!(s.stop_reason, LoopStop::Battery, "{s:?}");
        (s, opt)
    }

    /// A constant-speed mission goes within 3 % of the range the planner predicted.
    #[test]
    fn constant_speed_range_matches_the_plan() {
        let m = mission(
            calibrated(),
            CurrentKind::Uniform(Vector3::new(0.1, 0.0, 0.0)),
            6.0e5,
            0.0,
        );
        let (s, opt) = fly(&m, Mode::Constant(0.4));
        let rel = (s.distance_m - opt.planned_range_m).abs() / opt.planned_range_m;
        assert!(
            rel < 0.03,
            "achieved {} m, planned {} m ({:.2} %)",
            s.distance_m,
            opt.planned_range_m,
            100.0 * rel
        );
    }

    /// On a current that reverses in time (the case study's kind), optimal with a correct
    /// forecast goes at least as far as the paper's rule on the estimate and as the no-current
    /// optimum speed kept. The paper's rule, myopic, loses to the kept speed here, in the closed
    /// loop as the planner predicts (and as in the case study, cases 3 and 5: errata 5).
    #[test]
    fn reversing_current_optimal_beats_both() {
        let power = calibrated();
        let kind = CurrentKind::Alternating(Alternating {
            velocities_ned_mps: vec![Vector3::new(0.08, 0.0, 0.0), Vector3::new(-0.08, 0.0, 0.0)],
            period_s: 3600.0,
        });
        let m = mission(power.clone(), kind, 4.0e5, 2000.0);
        let u_star = best_speed(power.as_ref(), 0.0, PathComponents::default())
            .unwrap()
            .water_speed_mps;
        let (kept, _) = fly(&m, Mode::Constant(u_star));
        let (paper, po) = fly(&m, Mode::Paper);
        let (optimal, oo) = fly(&m, Mode::Optimal);
        println!(
            "kept {} paper {} optimal {} (u* {u_star})",
            kept.distance_m, paper.distance_m, optimal.distance_m
        );
        assert!(
            optimal.distance_m >= paper.distance_m,
            "optimal {} < paper {}",
            optimal.distance_m,
            paper.distance_m
        );
        assert!(
            optimal.distance_m >= kept.distance_m,
            "optimal {} < kept {}",
            optimal.distance_m,
            kept.distance_m
        );
        let r = |mode| {
            plan(&m, mode, Objective::MaxRange, &Settings::default())
                .unwrap()
                .outcome
                .range_m
        };
        assert_eq!(
            paper.distance_m < kept.distance_m,
            r(Mode::Paper) < r(Mode::Constant(u_star))
        );
        // The reversals were seen and acted on.
        assert!(
            po.changes_s.len() >= 2 && oo.replans_s.len() >= 2,
            "{:?} {:?}",
            po.changes_s,
            oo.replans_s
        );
    }

    /// Where the current varies along the path and not in time, the paper's rule is exact and
    /// beats the kept speed in the closed loop too.
    #[test]
    fn current_by_stretches_paper_beats_the_kept_speed() {
        let power = calibrated();
        let st: Vec<Stretch> = (0..120)
            .map(|k| Stretch {
                from_m: k as f64 * 500.0,
                to_m: (k + 1) as f64 * 500.0,
                velocity_ned_mps: Vector3::new(if k % 2 == 0 { 0.08 } else { -0.08 }, 0.0, 0.0),
            })
            .collect();
        let m = mission(power.clone(), CurrentKind::Stretches(st), 4.0e5, 0.0);
        let u_star = best_speed(power.as_ref(), 0.0, PathComponents::default())
            .unwrap()
            .water_speed_mps;
        let (kept, _) = fly(&m, Mode::Constant(u_star));
        let (paper, _) = fly(&m, Mode::Paper);
        println!("kept {} paper {}", kept.distance_m, paper.distance_m);
        assert!(
            paper.distance_m >= kept.distance_m,
            "paper {} < kept {}",
            paper.distance_m,
            kept.distance_m
        );
    }

    use auv_core::plan::along::Stretch;
    use auv_core::plan::best_speed::{best_speed, PathComponents};
    use auv_core::plan::optimal::{plan, Settings};
}
