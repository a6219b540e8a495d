//! The application layer of `auv-energy`: what every front end (the command-line tool, the
//! Python package, a web server) calls. It loads and completes scenarios (with the cached
//! calibration of their vehicle), runs the commands (plan, route, choose, simulate, sweep,
//! govern over a log or a live link, log analysis, the case study) and reports each failure
//! as one [`Error`] that a front end maps to its exit code or exception. It reads and writes
//! through `auv-io` (the formats) and computes with `auv-core` (the physics); a front end only
//! parses its arguments, calls, and prints.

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
pub mod route_report;
pub mod scenario;
pub mod simulate;
pub mod simulate_mavlink;
pub mod simulate_out;
pub mod sweep;

pub use error::{Error, Result};
pub use scenario::{load, Sections, Source};
