//! The application layer of `auv-energy`: what every front end (the command-line tool, the
//! Python package, a web server) calls. It loads and completes scenarios (with the cached
//! calibration of their vehicle), runs the commands (plan, route, choose, simulate, sweep,
//! govern over a log or a live link, log analysis, the case study) and reports each failure
//! as one [`Error`] that a front end maps to its exit code or exception. It reads and writes
//! through `auv-io` (the formats) and computes with `auv-core` (the physics); a front end only
//! parses its arguments, calls, and prints.
//!
//! ```
//! use auv_app::{Sections, Source};
//! let text = r#"
//! [power]
//! hotel_w = 20.0
//! propulsion_coefficient = 24.0
//! max_speed_mps = 2.0
//! [battery]
//! initial_energy_j = 1.0e6
//! [path]
//! straight_m = 10000.0
//! [planner]
//! mode = "optimal"
//! "#;
//! let sc = Source::text("s.toml", text, ".").read(Sections::Path)?;
//! // What `plan --json` prints, and what Python's `auv_energy.plan` returns.
//! let p = auv_app::plan::plan(&sc, "s.toml", None)?;
//! let json = serde_json::to_value(auv_app::plan::json(&sc, &p)).unwrap();
//! assert_eq!(json["mode"], "optimal");
//! // An argument refused: bad input (exit 2), named as the front end names it.
//! let e = auv_app::plan::plan(&sc, "s.toml", Some("best")).err().unwrap();
//! assert_eq!(e.exit_code(), 2);
//! assert!(e.message_with(|a| format!("--{a}")).starts_with("--robust: `best`"));
//! # Ok::<(), auv_app::Error>(())
//! ```

#![warn(missing_docs)]

pub mod calibration_cache;
pub mod case_study;
pub mod choose;
pub mod error;
pub mod govern_live;
pub mod govern_report;
pub mod log_report;
pub mod mavlink_link;
pub mod mavlink_vehicle;
pub mod plan;
pub mod plan_report;
pub mod progress;
pub mod route_report;
pub mod scenario;
pub mod simulate;
pub mod simulate_mavlink;
pub mod simulate_out;
pub mod sweep;

pub use error::{Error, Result};
pub use scenario::{load, Sections, Source};
