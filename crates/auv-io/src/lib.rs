//! Files for `auv-energy`: vehicle parameter files and presets, scenario files, and the
//! tables the tool writes. Every reader parses into raw serde structs first, then validates
//! into the typed values of `auv-core`; every error names the file, the key and the reason.
//! No physics here: running the commands is `auv-app`'s.
//!
//! ```
//! // A vehicle preset, and a bad key of a scenario named by the file, the key and the reason.
//! let v = auv_io::load_vehicle("remus100")?;
//! assert_eq!(v.name, "remus100");
//! let text = "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n\
//!             [battery]\ninitial_energy_j = -1.0\n[path]\nstraight_m = 100.0\n";
//! let e = auv_io::parse_scenario("s.toml", text, ".".as_ref())
//!     .err()
//!     .expect("a negative energy is refused");
//! assert!(e.to_string().starts_with("s.toml: key `battery.initial_energy_j`"), "{e}");
//! # Ok::<(), auv_io::InputError>(())
//! ```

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
pub use scenario::{load_scenario, parse_scenario, Scenario};
pub use vehicle_file::{load_vehicle, load_vehicle_file, parse_vehicle, VehicleFile, PRESETS};
