//! The closed loop (controller, allocation, T200 thrusters, battery, ledger) on the shipped
//! BlueROV2 Heavy.

use auv_core::control::reference::SmoothPath;
use auv_core::current::Uniform;
use auv_core::sim::closed_loop::{
    ConstantSpeed, EnergySetup, Loop, LoopConfig, LoopStop, Sample, Simulation, Summary,
};
use auv_core::Vector3;

fn energy() -> EnergySetup {
    EnergySetup {
        initial_energy_j: 9.0e5,
        final_energy_j: 0.0,
        hotel_w: 20.0,
        leakage_w: 0.5,
    }
}

fn run(
    path: &SmoothPath,
    current: Vector3,
    speed: f64,
    cfg: &LoopConfig,
) -> (Summary, Vec<(f64, f64, bool)>) {
    let v = auv_core::sim::presets::bluerov2_heavy();
    let mut ct = Vec::new();
    let field = Uniform::new(current);
    let s = Simulation::new(
        Loop {
            vehicle: &v,
            current: &field,
            forecast: &field,
            path,
            energy: energy(),
            config: *cfg,
        },
        &mut ConstantSpeed(speed),
    )
    .run(&mut |smp: &Sample| {
        ct.push((
            smp.t_s,
            smp.cross_track_m,
            path.is_straight(smp.s_ref_m, 2.0),
        ));
    });
    (s, ct)
}

/// A 3-D path with corners in a 0.3 m/s current the controller does not know: the integral
/// action brings the cross-track error on the straight legs below 5 cm and keeps it there.
#[test]
fn tracks_a_3d_path_in_an_unknown_current() {
    let path = SmoothPath::new(
        &[
            Vector3::new(0.0, 0.0, 2.0),
            Vector3::new(120.0, 0.0, 2.0),
            Vector3::new(120.0, 80.0, 8.0),
            Vector3::new(0.0, 80.0, 8.0),
            Vector3::new(0.0, 0.0, 4.0),
        ],
        4.0,
    )
    .unwrap();
    let cfg = LoopConfig::default();
    let (s, ct) = run(&path, Vector3::new(0.25, -0.15, 0.05), 0.5, &cfg);
    assert_eq!(s.stop_reason, LoopStop::EndOfPath, "{s:?}");
    println!("{s:?}");
    // On each straight leg, after 60 s on it, below 5 cm.
    let mut on_since = None;
    let mut worst: f64 = 0.0;
    for &(t, e, straight) in &ct {
        if straight {
            let since = *on_since.get_or_insert(t);
            if t - since > 60.0 {
                worst = worst.max(e);
            }
        } else {
            on_since = None;
        }
    }
    assert!(
        worst < 0.05,
        "worst settled cross-track on straights {worst}"
    );
    let used = s.energy_used_j;
    assert!(
        (s.ledger.parts_sum_j() - used).abs() <= 1e-9 * used,
        "{} vs {used}",
        s.ledger.parts_sum_j()
    );
}

/// The calibrated power curve of the BlueROV2 Heavy rises with speed; the cubic fit is
/// reported with its error.
#[test]
fn calibration_is_monotone_and_fitted() {
    use auv_core::sim::calibrate::{calibrate, CalibrationSettings};
    let v = auv_core::sim::presets::bluerov2_heavy();
    let c = calibrate(&v, 20.0, &CalibrationSettings::default());
    println!("{c:?}");
    assert!(c.points.len() >= 10);
    assert!(
        c.points.windows(2).all(|w| w[1].power_w > w[0].power_w),
        "{:?}",
        c.points
    );
    // At rest the vehicle only pays hotel and holds its small buoyancy offset.
    assert!(
        c.points[0].speed_mps == 0.0 && c.points[0].power_w > 20.0 && c.points[0].power_w < 60.0
    );
    // Surge capacity of four T200 at 45 deg against 141 N/(m/s)^2 of drag: about 0.9 m/s.
    assert!(
        c.max_speed_mps > 0.6 && c.max_speed_mps < 1.2,
        "{}",
        c.max_speed_mps
    );
    assert!(c.fit_coefficient > 0.0 && c.fit_rms_w.is_finite());
}

/// Without a current the tracking error converges exponentially (the closed loop of eq. 7-8).
#[test]
fn converges_exponentially_without_current() {
    let path = SmoothPath::new(
        &[Vector3::new(0.0, 0.0, 3.0), Vector3::new(400.0, 0.0, 3.0)],
        4.0,
    )
    .unwrap();
    let cfg = LoopConfig {
        initial_offset_m: Vector3::new(0.0, 1.5, 0.5),
        ticks_per_sample: 1,
        ..LoopConfig::default()
    };
    let (s, ct) = run(&path, Vector3::zeros(), 0.4, &cfg);
    assert_eq!(s.stop_reason, LoopStop::EndOfPath);
    let at = |t: f64| ct.iter().find(|c| c.0 >= t).unwrap().1;
    let (e10, e20, e30, e40) = (at(10.0), at(20.0), at(30.0), at(40.0));
    assert!(
        e10 < 1.6 && e20 < e10 && e30 < e20 && e40 < e30,
        "{e10} {e20} {e30} {e40}"
    );
    // A constant decay rate: successive ratios agree, and are well below one.
    let (r1, r2) = (e30 / e20, e40 / e30);
    assert!(r1 < 0.6 && r2 < 0.6, "{r1} {r2}");
    assert!((r1 - r2).abs() < 0.25 * r1.max(r2), "{r1} {r2}");
    assert!(at(120.0) < 1e-3);
}

/// The ledger's parts add up to E_0 - E_b within 1e-9 over a long run, and stored energy
/// never rises.
#[test]
fn ledger_balances_over_a_long_run() {
    let path = SmoothPath::new(
        &[
            Vector3::new(0.0, 0.0, 3.0),
            Vector3::new(600.0, 0.0, 3.0),
            Vector3::new(600.0, 400.0, 3.0),
            Vector3::new(0.0, 0.0, 3.0),
        ],
        5.0,
    )
    .unwrap();
    let v = auv_core::sim::presets::bluerov2_heavy();
    let field = Uniform::new(Vector3::new(-0.1, 0.2, 0.0));
    let mut last_e = f64::INFINITY;
    let mut rising = 0;
    let s = Simulation::new(
        Loop {
            vehicle: &v,
            current: &field,
            forecast: &field,
            path: &path,
            energy: energy(),
            config: LoopConfig::default(),
        },
        &mut ConstantSpeed(0.4),
    )
    .run(&mut |smp: &Sample| {
        if smp.energy_j > last_e {
            rising += 1;
        }
        last_e = smp.energy_j;
    });
    assert!(s.duration_s > 3000.0, "{s:?}");
    assert_eq!(rising, 0);
    let used = s.energy_used_j;
    assert!((s.ledger.parts_sum_j() - used).abs() <= 1e-9 * used);
    assert!((s.ledger.total.value() - used).abs() <= 1e-9 * used);
    for part in [
        s.ledger.propulsion_mechanical,
        s.ledger.thruster_losses,
        s.ledger.hotel,
        s.ledger.leakage,
        s.ledger.battery_losses,
    ] {
        assert!(part.value() > 0.0);
    }
}

/// A current stronger than the vehicle, a speed it cannot hold, a corner too sharp: each ends
/// the run with its reason, never NaN.
#[test]
fn faults_end_the_run_with_a_reason() {
    let straight = SmoothPath::new(
        &[Vector3::new(0.0, 0.0, 3.0), Vector3::new(400.0, 0.0, 3.0)],
        4.0,
    )
    .unwrap();
    let cfg = LoopConfig {
        saturation_limit_s: 10.0,
        ..LoopConfig::default()
    };
    // Against 1.2 m/s of current at 1.5 m/s through the water: the thrusters cannot.
    let (s, _) = run(&straight, Vector3::new(-1.2, 0.0, 0.0), 1.5, &cfg);
    assert!(
        matches!(s.stop_reason, LoopStop::Saturation | LoopStop::TrackingLost),
        "{s:?}"
    );
    assert!(s.fault.is_some() && s.energy_used_j.is_finite() && s.max_cross_track_m.is_finite());
    // The schedule asks for less than the current: no headway.
    let (s, _) = run(&straight, Vector3::new(-0.8, 0.0, 0.0), 0.5, &cfg);
    assert_eq!(s.stop_reason, LoopStop::NoHeadway);
    // A zig-zag of tight corners at speed.
    let zig: Vec<Vector3> = (0..12)
        .map(|k| Vector3::new(k as f64 * 3.0, if k % 2 == 0 { 0.0 } else { 3.0 }, 3.0))
        .collect();
    let sharp = SmoothPath::new(&zig, 0.3).unwrap();
    let (s, _) = run(
        &sharp,
        Vector3::zeros(),
        0.8,
        &LoopConfig {
            saturation_limit_s: 3.0,
            max_position_error_m: 2.0,
            ..LoopConfig::default()
        },
    );
    assert!(
        matches!(s.stop_reason, LoopStop::Saturation | LoopStop::TrackingLost),
        "{s:?}"
    );
}

/// Told to hold a heading, the fully actuated vehicle keeps it round the corners and still
/// follows the path.
#[test]
fn holds_a_fixed_heading_when_told() {
    let path = SmoothPath::new(
        &[
            Vector3::new(0.0, 0.0, 3.0),
            Vector3::new(60.0, 0.0, 3.0),
            Vector3::new(60.0, 40.0, 3.0),
        ],
        4.0,
    )
    .unwrap();
    let v = auv_core::sim::presets::bluerov2_heavy();
    let water = Uniform::new(Vector3::new(0.05, 0.05, 0.0));
    let heading = 0.5f64;
    let cfg = LoopConfig {
        fixed_heading_rad: Some(heading),
        ticks_per_sample: 10,
        ..LoopConfig::default()
    };
    let mut worst_heading: f64 = 0.0;
    let s = Simulation::new(
        Loop {
            vehicle: &v,
            current: &water,
            forecast: &water,
            path: &path,
            energy: energy(),
            config: cfg,
        },
        &mut ConstantSpeed(0.3),
    )
    .run(&mut |smp: &Sample| {
        worst_heading = worst_heading.max((smp.x[5] - heading).abs());
    });
    assert_eq!(s.stop_reason, LoopStop::EndOfPath, "{s:?}");
    assert!(
        worst_heading < 0.02,
        "heading wandered by {worst_heading} rad"
    );
    assert!(s.max_cross_track_m < 0.3, "{}", s.max_cross_track_m);
}
