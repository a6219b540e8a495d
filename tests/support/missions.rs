//! The mission the tests and benchmarks plan on most: the paper's power curve
//! `P = 20 + 24 u^3` W (fastest 2 m/s), no leakage, no transients, a placeholder path (the
//! test gives its own) and the current `kind`.
#![allow(dead_code)]

use auv_core::plan::along::{CurrentKind, PathCurrent};
use auv_core::plan::path::Path;
use auv_core::plan::power::Cubic;
use auv_core::plan::Mission;
use std::sync::Arc;

/// The mission in `kind` with `initial_energy_j` and reserve `final_energy_j`.
pub fn cubic_mission(kind: CurrentKind, initial_energy_j: f64, final_energy_j: f64) -> Mission {
    Mission {
        path: Path::straight(1.0).expect("a path"),
        current: PathCurrent::new(kind),
        power: Arc::new(Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        }),
        leakage_w: 0.0,
        initial_energy_j,
        final_energy_j,
        transient_j: 0.0,
    }
}
