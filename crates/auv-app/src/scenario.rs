//! Scenarios as every command takes them: read and validated by `auv-io`, then completed,
//! their power curve calibrated from their vehicle (through the on-disk cache,
//! [`crate::calibration_cache`]) when the file gives none.
//!
//! ```
//! let text = r#"
//! [power]
//! hotel_w = 20.0
//! propulsion_coefficient = 24.0
//! max_speed_mps = 2.0
//! [battery]
//! initial_energy_j = 1.728e6
//! [path]
//! straight_m = 50000.0
//! "#;
//! let source = auv_app::scenario::Source::text("s.toml", text, ".");
//! let sc = source.read(auv_app::scenario::Sections::Path)?;
//! assert_eq!(sc.mission.path.length_m(), 50000.0);
//! let bad = auv_app::scenario::Source::text("s.toml", &text.replace("20.0", "-20.0"), ".");
//! let e = bad.read(auv_app::scenario::Sections::Path).err().unwrap();
//! assert!(e.is_bad_input() && e.to_string().contains("s.toml: key `power.hotel_w`"));
//! # Ok::<(), auv_app::Error>(())
//! ```

use crate::calibration_cache::calibrate_vehicle;
use crate::Error;
use auv_io::scenario::{MemoryFiles, ScenarioFile};
use auv_io::{InputError, Scenario};
use std::path::{Path, PathBuf};

/// Which sections a command reads: a `[path]` (plan, simulate, choose, sweep), a `[route]`
/// (route), or a scenario whose path may come from the autopilot's mission (govern).
pub use auv_io::scenario::Sections;

/// Where a scenario's text came from: kept so that it can be read again (with another
/// vehicle in a sweep over vehicles).
#[derive(Clone, Debug)]
pub struct Source {
    /// Its name in errors (the file, or `<dict>`).
    pub src: String,
    /// Its TOML text.
    pub text: String,
    /// The directory its relative file names resolve against.
    pub dir: PathBuf,
    /// Current data held in memory, by the name its `file` keys give.
    pub memory: MemoryFiles,
}

impl Source {
    /// The scenario file at `path` (read now; named by its path in errors).
    pub fn file(path: &Path) -> Result<Self, Error> {
        let src = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::file(&src, format!("cannot read: {e}")))?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Ok(Self {
            src,
            text,
            dir,
            memory: MemoryFiles::new(),
        })
    }

    /// Scenario text named `src`, its relative names against `dir`.
    pub fn text(src: &str, text: &str, dir: impl Into<PathBuf>) -> Self {
        Self {
            src: src.to_string(),
            text: text.to_string(),
            dir: dir.into(),
            memory: MemoryFiles::new(),
        }
    }

    /// The same, with current data held in `memory`.
    pub fn with_memory(mut self, memory: MemoryFiles) -> Self {
        self.memory = memory;
        self
    }

    /// Reads, validates and completes the scenario, with the sections `sections` allows.
    pub fn read(&self, sections: Sections) -> Result<Scenario, Error> {
        complete(self.parse(&self.text, sections)?)
    }

    /// The scenario once per vehicle of `vehicles` (presets or vehicle files, each in place
    /// of its `[vehicle]`). A vehicle's name may not be empty.
    pub fn per_vehicle(&self, vehicles: &[String]) -> Result<Vec<Scenario>, Error> {
        vehicles
            .iter()
            .map(|v| {
                if v.trim().is_empty() {
                    return Err(Error::argument("vehicles", "an empty vehicle name"));
                }
                let text = auv_io::scenario::with_vehicle(&self.src, &self.text, v.trim())?;
                complete(self.parse(&text, Sections::Path)?)
            })
            .collect()
    }

    fn parse(&self, text: &str, sections: Sections) -> Result<ScenarioFile, InputError> {
        auv_io::scenario::parse_sections(&self.src, text, &self.dir, &self.memory, sections)
    }
}

/// Completes a read scenario: its power curve calibrated from its vehicle when it needs one.
pub fn complete(file: ScenarioFile) -> Result<Scenario, Error> {
    Ok(file.resolve(calibrate_vehicle)?)
}

/// Reads and completes the scenario file at `path`, with `sections`: where every command
/// that plans starts.
pub fn load(path: &Path, sections: Sections) -> Result<Scenario, Error> {
    Source::file(path)?.read(sections)
}
