//! The closed loop's per-tick work (reference, controller, allocation, thrusters, battery,
//! ledger, transient detection, RK4 steps) does not allocate: a counting global allocator
//! watches a thousand ticks.

use auv_core::control::allocation::{Forces, N_THRUSTERS};
use auv_core::control::reference::{reference, SmoothPath, TimingLaw};
use auv_core::control::tracking::{Gains, Tracker};
use auv_core::current::Uniform;
use auv_core::energy::{Battery, Ledger, TransientDetector};
use auv_core::integrate::rk4_step;
use auv_core::sim::Plant;
use auv_core::{Vector12, Vector3};
#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

#[test]
fn a_control_tick_does_not_allocate() {
    let v = auv_io::load_vehicle_file("bluerov2-heavy")
        .unwrap()
        .vehicle6()
        .unwrap();
    let path = SmoothPath::new(
        &[
            Vector3::new(0.0, 0.0, 2.0),
            Vector3::new(100.0, 0.0, 2.0),
            Vector3::new(100.0, 80.0, 4.0),
        ],
        5.0,
    )
    .unwrap();
    let water = Uniform::new(Vector3::new(0.1, 0.2, 0.0));
    let mut law = TimingLaw::at_rest(0.2);
    let mut tracker = Tracker::new(Gains::default());
    let mut battery = Battery::with_energy(v.battery.clone(), 5e5);
    let mut ledger = Ledger::default();
    let mut detector = TransientDetector::new();
    let mut x = Vector12::zeros();
    x[2] = 2.0;
    let mut tick = |k: usize, count: bool| {
        let before = allocations();
        let t = k as f64 * 0.02;
        let (r, _) = reference(&path, &law);
        let eta = x.fixed_rows::<6>(0).into_owned();
        let nu = x.fixed_rows::<6>(6).into_owned();
        let cmd = tracker.update(&v.model, &eta, &nu, &r, 0.02, true).unwrap();
        let (f, rv) = v.thruster.max_thrust_n(battery.terminal_v);
        let a = v
            .allocator
            .allocate(&cmd.tau, &Forces::repeat(f), &Forces::repeat(rv));
        let el = battery.solve(20.0, |volts| {
            (0..N_THRUSTERS)
                .map(|i| v.thruster.current_a(a.forces[i], volts))
                .sum()
        });
        let plant = Plant::new(&v.model, water, a.tau);
        rk4_step(&plant, t, &mut x, 0.01).unwrap();
        rk4_step(&plant, t + 0.01, &mut x, 0.01).unwrap();
        battery.drain(&el, 20.0, 0.1, 0.0, 0.02, &mut ledger);
        let _ = detector.update(t, el.terminal_v * el.thrusters_a, 0.02);
        law.step(0.5, 0.02);
        let n = allocations() - before;
        assert!(!count || n == 0, "tick {k} allocated {n} times");
    };
    tick(0, false);
    for k in 1..15000 {
        tick(k, true);
    }
    assert!(law.s_m > 100.0, "the run went round the corner");
}

/// A tick of the outer loop (sensor bookkeeping, the three estimators, the filter, the change
/// test, the paper's speed) does not allocate either.
#[test]
fn an_outer_loop_tick_does_not_allocate() {
    use auv_core::plan::along::{CurrentKind, PathCurrent};
    use auv_core::plan::path::Path;
    use auv_core::plan::power::Cubic;
    use auv_core::plan::{Mission, Mode, Objective};
    use auv_core::sim::closed_loop::{Observation, SpeedSchedule};
    use auv_core::sim::optimizer::{EstimatorSettings, Optimizer};
    use auv_core::Vector6;
    use std::sync::Arc;
    let v = auv_io::load_vehicle_file("bluerov2-heavy")
        .unwrap()
        .vehicle6()
        .unwrap();
    let m = Mission {
        path: Path::straight(5000.0).unwrap(),
        current: PathCurrent::new(CurrentKind::Uniform(Vector3::new(0.2, 0.0, 0.0))),
        power: Arc::new(Cubic {
            hotel_w: 20.0,
            coefficient: 2900.0,
            max_speed_mps: 0.8,
        }),
        leakage_w: 0.0,
        initial_energy_j: 5e5,
        final_energy_j: 0.0,
        transient_j: 0.0,
    };
    let settings = EstimatorSettings {
        rate_hz: 50.0,
        quiet_s: 0.0,
        ..EstimatorSettings::default()
    };
    let mut opt = Optimizer::new(
        v.clone(),
        m,
        Mode::Paper.planner(),
        Objective::MaxRange,
        20.0,
        settings,
    );
    let mut tau = Vector6::zeros();
    tau[0] = 30.0;
    let mut nu = Vector6::zeros();
    nu[0] = 0.6;
    let obs = |k: usize| Observation {
        t_s: k as f64 * 0.02,
        dt_s: 0.02,
        s_ref_m: k as f64 * 0.012,
        ref_accel_mps2: 0.0,
        ref_heading_rate_rad_s: 0.0,
        tangent: Vector3::x(),
        eta: Vector6::zeros(),
        nu,
        tau,
        battery_v: 15.8,
        battery_a: 12.0 + 0.01 * (k % 5) as f64,
        dvl_water_body: Some(Vector3::new(0.4, 0.0, 0.0)),
    };
    for k in 0..50 {
        opt.observe(&obs(k));
    }
    let before = allocations();
    for k in 50..1050 {
        opt.observe(&obs(k));
    }
    let n = allocations() - before;
    assert_eq!(n, 0, "1000 outer-loop ticks allocated {n} times");
    assert!(opt.changes_s.is_empty());
}
