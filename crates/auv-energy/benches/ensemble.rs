//! Speed of ensembles (`examples/ensemble-tidal.toml`: a 24 km out-and-back in a tide, members
//! perturbed by 0.05 m/s correlated over 5 km and 6 h). Run:
//! `cargo bench -p auv-energy --bench ensemble`.
//!
//! - one sample of a perturbed member's current on its path: exact (64 Fourier modes) and
//!   tabulated (`auv_core::current::tabulated`);
//! - the optimal plan of the forecast alone, of one member exactly, and of one member
//!   tabulated (with the tabulation, as `plan` and `sweep` do it);
//! - the robust schedule over 20, 100 and 1000 members (`plan` of the example with
//!   `[ensemble]`, the members' count changed);
//! - a sweep of 40 plans (20 members, 2 hotel loads at one launch time), for plans per second.

use auv_core::plan::ensemble::for_planning;
use auv_core::plan::optimal::{plan, Settings};
use auv_core::plan::robust::{robust, Statistic};
use auv_core::plan::sweep::{combinations, prepared, run, Axes, Direction};
use auv_core::plan::{Mission, Mode};
use auv_core::Vector3;
use divan::black_box;

fn main() {
    divan::main();
}

/// The example with `members` members.
fn scenario(members: usize) -> auv_io::Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/ensemble-tidal.toml"
    );
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("members = 20", &format!("members = {members}"));
    auv_io::parse_scenario("ensemble-tidal.toml", &text, ".".as_ref())
        .unwrap()
        .into_scenario()
        .unwrap()
}

fn members(n: usize) -> (auv_io::Scenario, Vec<Mission>) {
    let sc = scenario(n);
    let m = sc.member_missions();
    (sc, m)
}

const SAMPLES: usize = 1000;

fn samples(m: &Mission) -> f64 {
    let f = m.current.field(&m.path);
    let l = m.path.length_m();
    (0..SAMPLES)
        .map(|k| {
            let s = l * (k as f64 * 0.618_033_988_7).fract();
            let t = 40_000.0 * (k as f64 * 0.414_213_562_3).fract();
            let p = m.path.position(s);
            f.sample(black_box(&p), t, &Vector3::zeros())
                .unwrap()
                .velocity_ned_mps
                .x
        })
        .sum()
}

#[divan::bench]
fn samples_1000_exact(bencher: divan::Bencher) {
    let (_, ms) = members(1);
    bencher.bench_local(|| samples(&ms[0]));
}

#[divan::bench]
fn samples_1000_tabulated(bencher: divan::Bencher) {
    let (sc, ms) = members(1);
    let t = for_planning(&ms, (0.0, 0.0), sc.mission.power.hotel_w());
    bencher.bench_local(|| samples(&t[0]));
}

fn optimal(m: &Mission, sc: &auv_io::Scenario) -> f64 {
    plan(m, Mode::Optimal, sc.objective, &Settings::default())
        .unwrap()
        .outcome
        .range_m
}

#[divan::bench(sample_count = 10)]
fn plan_forecast_alone(bencher: divan::Bencher) {
    let sc = scenario(1);
    bencher.bench_local(|| optimal(&sc.mission, &sc));
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn plan_member_exact(bencher: divan::Bencher) {
    let (sc, ms) = members(1);
    bencher.bench_local(|| optimal(&ms[0], &sc));
}

#[divan::bench(sample_count = 10)]
fn plan_member_tabulated(bencher: divan::Bencher) {
    let (sc, ms) = members(1);
    bencher.bench_local(|| {
        let t = for_planning(&ms, (0.0, 0.0), sc.mission.power.hotel_w());
        optimal(&t[0], &sc)
    });
}

fn robust_of(n: usize, bencher: divan::Bencher) {
    let (sc, ms) = members(n);
    bencher.bench_local(|| {
        robust(
            &ms,
            sc.objective,
            &Settings::default(),
            Statistic::ReachProbability,
        )
        .unwrap()
        .chosen
    });
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn robust_20_members(bencher: divan::Bencher) {
    robust_of(20, bencher);
}

#[divan::bench(sample_count = 2, sample_size = 1)]
fn robust_100_members(bencher: divan::Bencher) {
    robust_of(100, bencher);
}

#[divan::bench(sample_count = 1, sample_size = 1)]
fn robust_1000_members(bencher: divan::Bencher) {
    robust_of(1000, bencher);
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn sweep_40_plans(bencher: divan::Bencher) {
    let (sc, ms) = members(20);
    let axes = Axes {
        launch_s: vec![3600.0],
        members: (0..20).collect(),
        directions: vec![Direction::Forward],
        hotel_w: vec![Some(15.0), Some(30.0)],
        vehicles: 1,
    };
    let members = vec![ms];
    let combos = combinations(&axes);
    bencher.bench_local(|| {
        let p = prepared(&members, &axes);
        run(
            &p,
            &combos,
            &*sc.planner,
            sc.objective,
            &Settings::default(),
        )
        .len()
    });
}
