//! Files for `auv-energy`: vehicle parameter files and presets, scenario files, and the
//! tables the tool writes. Every reader parses into raw serde structs first, then validates
//! into the typed values of `auv-core`; every error names the file, the key and the reason.

#![warn(missing_docs)]

pub mod current_file;
pub mod current_sample;
pub mod curvilinear_file;
pub mod error;
pub mod figures;
pub mod limits;
pub mod output;
pub mod plots;
pub mod power_table;
pub mod scenario;
pub mod sweep_out;
pub mod sweep_parquet;
pub mod tlog;
pub mod tlog_checks;
pub mod tlog_mission;
pub mod tlog_time;
pub mod toml_util;
pub mod trajectory;
pub mod vehicle_file;

pub use error::InputError;
pub use scenario::{load_govern_scenario, load_scenario, parse_scenario, Scenario};
pub use vehicle_file::{load_vehicle, load_vehicle_file, parse_vehicle, VehicleFile, PRESETS};
