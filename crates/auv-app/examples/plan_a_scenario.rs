//! The README's "Use as a library": load a scenario file and plan it. Run from the repository
//! root: `cargo run -p auv-app --example plan_a_scenario [SCENARIO.toml]`.

use auv_core::plan::optimal::Settings;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/tidal-out-and-back.toml".into());
    // Read and validate (no physics), then complete the power curve: calibrated from the
    // vehicle (cached on disk) only when the file gives none.
    let sc = auv_app::load(file.as_ref(), auv_app::Sections::Path)?;
    let report = sc
        .planner
        .plan(&sc.mission, sc.objective, &Settings::default())?;
    println!(
        "{} ({}): {:.0} m, {:.0} J, audit within {:.3} m",
        sc.name,
        report.planner,
        report.outcome.range_m,
        report.outcome.energy_used_j,
        report.range_error_m
    );
    Ok(())
}
