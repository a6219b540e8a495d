//! The README's "Use as a library": load a scenario file and plan it. Run from the repository
//! root: `cargo run -p auv-io --example plan_a_scenario [SCENARIO.toml]`.

use auv_core::plan::optimal::{plan, Settings};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let file = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/tidal-out-and-back.toml".into());
    let sc = auv_io::load_scenario(std::path::Path::new(&file))?;
    let report = plan(&sc.mission, sc.mode, sc.objective, &Settings::default())?;
    println!(
        "{:.0} m, {:.0} J, audit within {:.3} m",
        report.outcome.range_m, report.outcome.energy_used_j, report.range_error_m
    );
    Ok(())
}
