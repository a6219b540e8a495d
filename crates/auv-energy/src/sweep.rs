//! `auv-energy sweep` and `sweep-merge`: every combination of launch time, ensemble member,
//! direction and hotel load planned in full, on every core or as one shard of a job array,
//! the shards merged into exactly what one process writes.

use crate::{args, emit, BadInput};
use anyhow::Result;
use auv_app::sweep::SweepRequest;
use auv_core::plan::sweep::shard;
use auv_io::sweep_out::{merge, ShardInfo};
use std::path::PathBuf;

/// Flags of `sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The scenario file (TOML); its `[ensemble]` gives the members.
    scenario: PathBuf,
    /// Launch times FROM to TO every STEP (s, into the currents' time axes); default 0.
    #[arg(long, value_name = "FROM,TO,STEP", value_parser = args::numbers::<3>, allow_hyphen_values = true)]
    launch_window: Option<[f64; 3]>,
    /// `all` (the default) or a comma-separated list of member numbers (from 0).
    #[arg(long, value_name = "all|LIST")]
    members: Option<String>,
    /// Hotel loads to sweep (W, comma-separated); default the scenario's.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    hotel_w: Option<String>,
    /// Both directions along the path.
    #[arg(long)]
    directions: bool,
    /// Vehicles to sweep (comma-separated presets or vehicle files), each in place of the
    /// scenario's `[vehicle]`, its power curve calibrated; default the scenario's.
    #[arg(long, value_name = "LIST")]
    vehicles: Option<String>,
    /// The directory to write `sweep.csv`, `summary.csv` and `summary.json` to.
    #[arg(long)]
    out: PathBuf,
    /// Threads (default: every core). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    jobs: Option<u16>,
    /// Run shard K of N (1-based): the combinations numbered K-1 modulo N.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Also draw the figures to DIR (PNG, SVG): the probability of reaching the end as a heat
    /// map over launch time and hotel load, and against launch time with the range quantiles.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// Flags of `sweep-merge`.
#[derive(clap::Args, Debug)]
pub struct SweepMergeArgs {
    /// The shards' output directories.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// The directory for the merged sweep.
    #[arg(long)]
    out: PathBuf,
}

/// The comma-separated values of `flag`, each `what`.
fn list_of<T: std::str::FromStr>(list: &str, flag: &str, what: &str) -> Result<Vec<T>, BadInput> {
    list.split(',')
        .map(|s| {
            s.trim()
                .parse::<T>()
                .map_err(|_| BadInput(format!("{flag}: `{s}` is not {what}")))
        })
        .collect()
}

/// Runs `sweep`.
pub fn run(a: SweepArgs) -> Result<()> {
    let members = match a.members.as_deref().map(str::trim) {
        None | Some("all") => None,
        Some(list) => Some(list_of::<usize>(list, "--members", "a member number")?),
    };
    let hotel_w = match &a.hotel_w {
        None => None,
        Some(list) => Some(list_of::<f64>(list, "--hotel-w", "a number")?),
    };
    let request = SweepRequest {
        launch_window: a.launch_window,
        members,
        hotel_w,
        directions: a.directions,
    };
    let scenarios = match &a.vehicles {
        None => vec![crate::load_scenario(&a.scenario)?],
        Some(list) => {
            let names: Vec<String> = list.split(',').map(|v| v.trim().to_string()).collect();
            if names.iter().any(String::is_empty) {
                return Err(BadInput(format!("--vehicles: an empty name in `{list}`")).into());
            }
            auv_app::Source::file(&a.scenario)?.per_vehicle(&names)?
        }
    };
    let sc = &scenarios[0];
    let mut setup = request.setup_vehicles(&scenarios)?;
    let total = setup.combinations.len();
    let shard_info = match &a.shard {
        None => None,
        Some(s) => {
            let parsed = s
                .split_once('/')
                .and_then(|(k, n)| {
                    Some((
                        k.trim().parse::<usize>().ok()?,
                        n.trim().parse::<usize>().ok()?,
                    ))
                })
                .filter(|(k, n)| *n >= 1 && (1..=*n).contains(k));
            let (k, n) = parsed
                .ok_or_else(|| BadInput(format!("--shard: `{s}` is not K/N with 1 <= K <= N")))?;
            // What sweep this is a shard of: the scenario, its files and every axis resolved.
            let axes = format!(
                "{:?}|{:?}|{:?}|{:?}",
                setup.axes, request.members, setup.vehicles, a.vehicles
            );
            let sweep = auv_io::sweep_out::sweep_digest(&a.scenario, &axes, total)?;
            Some(ShardInfo {
                k,
                n,
                total,
                sweep: Some(sweep),
            })
        }
    };
    // The combinations move out of the setup: `write` is given the ones this process plans.
    let combos = match &shard_info {
        Some(s) => shard(std::mem::take(&mut setup.combinations), s.k, s.n),
        None => std::mem::take(&mut setup.combinations),
    };
    let pool = auv_app::sweep::pool(a.jobs.map(usize::from))?;
    let written = {
        let progress = crate::progress::Reporter::new("sweep", "plans");
        setup.write(sc, &combos, &pool, &a.out, shard_info, &|d, t| {
            progress.report(d, t)
        })?
    };
    let (planned, failed, summaries) = (written.planned, written.failed, written.summaries);
    if let Some(dir) = &a.plot {
        std::fs::create_dir_all(dir)
            .map_err(|e| BadInput(format!("--plot: cannot create {}: {e}", dir.display())))?;
        for c in auv_io::sweep_out::sweep_figures(&summaries) {
            auv_io::plots::write(&c, dir)?;
        }
        for h in auv_io::sweep_out::sweep_heatmaps(&summaries) {
            auv_io::plots::write(&h, dir)?;
        }
    }
    emit(&format!(
        "{}: {planned} of {total} combinations planned ({failed} failed); wrote {}\n",
        sc.name,
        a.out.display()
    ))
}

/// Runs `sweep-merge`.
pub fn run_merge(a: SweepMergeArgs) -> Result<()> {
    let dirs: Vec<&std::path::Path> = a.shards.iter().map(|p| p.as_path()).collect();
    merge(&dirs, &a.out)?;
    emit(&format!(
        "merged {} shards into {}\n",
        dirs.len(),
        a.out.display()
    ))
}
