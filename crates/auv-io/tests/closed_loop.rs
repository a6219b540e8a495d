//! The closed loop (controller, allocation, T200 thrusters, battery, ledger) on the shipped
//! BlueROV2 Heavy.

use auv_core::control::reference::SmoothPath;
use auv_core::current::Uniform;
use auv_core::sim::closed_loop::{run_closed_loop, ConstantSpeed, EnergySetup, LoopConfig, LoopStop, Summary};
use auv_core::Vector3;

fn energy() -> EnergySetup {
    EnergySetup {
        initial_energy_j: 9.0e5,
        final_energy_j: 0.0,
        hotel_w: 20.0,
        leakage_w: 0.5,
    }
}

fn run(path: &SmoothPath, current: Vector3, speed: f64, cfg: &LoopConfig) -> (Summary, Vec<(f64, f64, bool)>) {
    let v = auv_io::load_vehicle_file("bluerov2-heavy").unwrap().vehicle6().unwrap();
    let mut ct = Vec::new();
    let field = Uniform::new(current);
    let s = run_closed_loop(&v, &field, &field, path, &ConstantSpeed(speed), &energy(), cfg, |smp| {
        ct.push((smp.t_s, smp.cross_track_m, path.is_straight(smp.s_ref_m, 2.0)));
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
    assert!(worst < 0.05, "worst settled cross-track on straights {worst}");
    let used = s.energy_used_j;
    assert!((s.ledger.parts_sum_j() - used).abs() <= 1e-9 * used, "{} vs {used}", s.ledger.parts_sum_j());
}

#[test]
#[ignore]
fn debug_straight() {
    let path = SmoothPath::new(&[Vector3::new(0.0, 0.0, 2.0), Vector3::new(120.0, 0.0, 2.0), Vector3::new(120.0, 80.0, 8.0)], 4.0).unwrap();
    let v = auv_io::load_vehicle_file("bluerov2-heavy").unwrap().vehicle6().unwrap();
    let field = Uniform::new(Vector3::new(0.25, -0.15, 0.05));
    let cfg = LoopConfig { ticks_per_sample: 25, ..LoopConfig::default() };
    let s = run_closed_loop(&v, &field, &field, &path, &ConstantSpeed(0.5), &energy(), &cfg, |smp| {
        if (smp.t_s as i64) % 5 == 0 && smp.t_s.fract() == 0.0 {
            println!("t {:.1} x {:.3} y {:.4} z {:.4} psi {:.4} psiref {:.4} u {:.3} ct {:.3} at {:.3} s {:.1} vref {:.3} tau {:.2?} P {:.1} sat {}", smp.t_s, smp.x[0], smp.x[1], smp.x[2], smp.x[5], smp.eta_ref[5], smp.x[6], smp.cross_track_m, smp.along_track_m, smp.s_ref_m, smp.speed_ref_mps, smp.tau.as_slice(), smp.electrical.terminal_v * smp.electrical.battery_a, smp.saturated);
        }
    });
    println!("{:?} {:?} mean {}", s.stop_reason, s.fault, s.mean_power_w);
}
