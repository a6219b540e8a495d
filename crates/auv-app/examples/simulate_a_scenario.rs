//! The README's "Use as a library", simulation: fly a vehicle scenario's closed loop tick by
//! tick, watching it, then to the end. Run from the repository root:
//! `cargo run -p auv-app --example simulate_a_scenario [SCENARIO.toml]`.

use auv_core::sim::closed_loop::Sample;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/bluerov2-closed-loop.toml".into());
    let sc = auv_app::load(file.as_ref(), auv_app::Sections::Path)?;
    // Checked (battery, step, control rate), planned at launch, the outer loop built.
    let mut prepared = sc.mission_sim()?.prepare()?;
    println!(
        "plan: {:.1} m in {:.0} s",
        prepared.launch.outcome.range_m, prepared.launch.outcome.endurance_s
    );
    let mut sim = prepared.simulation();
    let mut worst_cross_track_m = 0.0f64;
    let mut watch = |s: &Sample| worst_cross_track_m = worst_cross_track_m.max(s.cross_track_m);
    // The first minute, one control tick at a time.
    while sim.time_s() < 60.0 && sim.step(&mut watch).is_none() {}
    println!(
        "after {:.0} s: {:.1} m along the path, {:.0} J left",
        sim.time_s(),
        sim.reference_m(),
        sim.energy_j()
    );
    let summary = sim.run(&mut watch);
    println!(
        "{}: {:.1} m in {:.1} s, {:.0} J used, stop: {}, worst cross-track {:.3} m",
        sc.name,
        summary.distance_m,
        summary.duration_s,
        summary.energy_used_j,
        summary.stop_reason.as_str(),
        worst_cross_track_m
    );
    Ok(())
}
