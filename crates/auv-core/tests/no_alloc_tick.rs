//! The closed loop's per-tick work (reference, controller, allocation, thrusters, battery,
//! ledger, transient detection, RK4 steps, sensors, checks) does not allocate: a counting
//! global allocator watches the ticks of a real `Simulation`, stepped one at a time.

use auv_core::control::reference::SmoothPath;
use auv_core::current::Uniform;
use auv_core::sim::closed_loop::{
    ConstantSpeed, EnergySetup, Loop, LoopConfig, Sample, Simulation,
};
use auv_core::Vector3;
#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

#[test]
fn a_control_tick_does_not_allocate() {
    let v = auv_core::sim::presets::bluerov2_heavy();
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
    let energy = EnergySetup {
        initial_energy_j: 5e5,
        final_energy_j: 1e5,
        hotel_w: 20.0,
        leakage_w: 0.1,
    };
    let mut schedule = ConstantSpeed(0.5);
    let mut sim = Simulation::new(
        Loop {
            vehicle: &v,
            current: &water,
            forecast: &water,
            path: &path,
            energy,
            config: LoopConfig::default(),
        },
        &mut schedule,
    );
    let mut samples = 0usize;
    let mut observer = |_: &Sample| samples += 1;
    ticks_do_not_allocate(&mut sim, 15000, &mut observer);
    assert!(sim.reference_m() > 100.0, "the run went round the corner");
    assert!(samples > 100);
}

/// Steps `sim` up to `ticks` control ticks (the first, which may set things up, unwatched),
/// asserting that none allocates.
fn ticks_do_not_allocate<C, F, S>(
    sim: &mut Simulation<'_, C, F, S>,
    ticks: usize,
    observer: &mut impl FnMut(&Sample),
) where
    C: auv_core::current::CurrentField + ?Sized,
    F: auv_core::current::CurrentField + ?Sized,
    S: auv_core::sim::closed_loop::SpeedSchedule,
{
    assert_eq!(sim.step(observer), None);
    for k in 1..ticks {
        let before = allocations();
        let stop = sim.step(observer);
        let n = allocations() - before;
        assert_eq!(n, 0, "tick {k} allocated {n} times");
        if stop.is_some() {
            break;
        }
    }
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
    use auv_core::sim::outer_loop::{EstimatorSettings, OuterLoop};
    use auv_core::Vector6;
    use std::sync::Arc;
    let v = auv_core::sim::presets::bluerov2_heavy();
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
    let mut opt = OuterLoop::new(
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

#[test]
fn a_torpedo_control_tick_does_not_allocate() {
    // The REMUS 100: its own body (actuator lags, fin and propeller forces) integrated over
    // the tick, its guidance and autopilots, the drive's power.
    let v = auv_core::sim::presets::remus100();
    let pts = [
        Vector3::new(0.0, 0.0, 10.0),
        Vector3::new(300.0, 0.0, 10.0),
        Vector3::new(300.0, 200.0, 12.0),
    ];
    let path = auv_core::sim::mission::turnable_path(&pts, 5.0, &*v.kind, 1.2).unwrap();
    let water = Uniform::new(Vector3::new(0.1, 0.2, 0.0));
    let energy = EnergySetup {
        initial_energy_j: 5e5,
        final_energy_j: 1e5,
        hotel_w: 13.6,
        leakage_w: 0.1,
    };
    let mut schedule = ConstantSpeed(1.2);
    let mut sim = Simulation::new(
        Loop {
            vehicle: &v,
            current: &water,
            forecast: &water,
            path: &path,
            energy,
            config: LoopConfig::default(),
        },
        &mut schedule,
    );
    ticks_do_not_allocate(&mut sim, 20000, &mut |_: &Sample| {});
    assert!(sim.reference_m() > 300.0, "the run went round the corner");
    assert!(sim.actuators()[2] > 300.0, "the propeller turns");
}
