//! `auv-energy choose`: compare mission choices (direction, start point, launch time) by
//! planning each in full.

use crate::{args, emit};
use anyhow::Result;
use auv_app::choose::{choose_json, choose_table, ChooseRequest};
use std::path::PathBuf;

/// Flags of `choose`.
#[derive(clap::Args, Debug)]
pub struct ChooseArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// Compare the two directions along the path.
    #[arg(long)]
    directions: bool,
    /// Compare start points (each waypoint of a closed loop; either end of an out-and-back).
    #[arg(long)]
    starts: bool,
    /// Compare launch times FROM to TO every STEP (s, into the current's time axis).
    #[arg(long, value_name = "FROM,TO,STEP", value_parser = args::numbers::<3>, allow_hyphen_values = true)]
    launch_window: Option<[f64; 3]>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    json: bool,
}

/// Runs `choose`.
pub fn run(a: ChooseArgs) -> Result<()> {
    let sc = crate::load_scenario(&a.scenario)?;
    let request = ChooseRequest {
        directions: a.directions,
        starts: a.starts,
        launch_window: a.launch_window,
    };
    let results = request.compare(&sc, &a.scenario.display().to_string())?;
    if a.json {
        return emit(&choose_json(&sc, &results));
    }
    emit(&choose_table(&sc, &results))
}
