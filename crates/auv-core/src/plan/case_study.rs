//! The paper's case study (Section 4.1, Fig. 5): `E_0 = 1728 kJ`, `E_e = 0`, `p_ns = 20 W`,
//! `c = 24 kg/m`, `v_c = +-0.2 m/s`, `Delta E_trans = 50 kJ` at each change of the current,
//! which reverses every `period` in the reversing cases (the paper does not give the period;
//! errata 8 of `docs/paper-notes.md`: about 6 h). A straight path long enough that the battery ends
//! every mission. "Optimal" as the paper means it is its rule (`paper` mode); cases 4, 5, 8 and
//! 9 keep the no-current optimum speed `(p_ns / 2c)^(1/3)` whatever the current.

use super::along::{CurrentKind, PathCurrent};
use super::best_speed::no_current_speed;
use super::path::Path;
use super::power::Cubic;
use super::{Mission, Mode};
use crate::current::Alternating;
use crate::Vector3;
use std::sync::Arc;

/// The case study's constants.
pub const INITIAL_ENERGY_J: f64 = 1.728e6;
/// Hotel load `p_ns` (W).
pub const HOTEL_W: f64 = 20.0;
/// Propulsion coefficient `c` (W per (m/s)^3).
pub const COEFFICIENT: f64 = 24.0;
/// Current magnitude `v_c` (m/s).
pub const CURRENT_MPS: f64 = 0.2;
/// Transient energy per change of the current (J).
pub const TRANSIENT_J: f64 = 5e4;
/// Fastest water speed assumed (m/s); no case comes near it.
pub const MAX_SPEED_MPS: f64 = 2.0;

/// One of the nine cases.
#[derive(Clone)]
pub struct Case {
    /// 1 to 9, as the paper numbers them.
    pub number: u8,
    /// The paper's description.
    pub label: &'static str,
    /// The mission.
    pub mission: Mission,
    /// How the paper runs it: its rule, or the no-current speed kept.
    pub mode: Mode,
}

/// The nine cases with reversals every `period_s`.
pub fn cases(period_s: f64) -> Vec<Case> {
    let power = Arc::new(Cubic {
        hotel_w: HOTEL_W,
        coefficient: COEFFICIENT,
        max_speed_mps: MAX_SPEED_MPS,
    });
    let v = |x: f64| Vector3::new(x, 0.0, 0.0);
    let mission = |kind: CurrentKind| Mission {
        path: Path::straight(1e7).expect("a positive length"),
        current: PathCurrent::new(kind),
        power: power.clone(),
        leakage_w: 0.0,
        initial_energy_j: INITIAL_ENERGY_J,
        final_energy_j: 0.0,
        transient_j: TRANSIENT_J,
    };
    let uniform = |x: f64| CurrentKind::Uniform(v(x));
    let reversing = |first: f64| {
        CurrentKind::Alternating(Alternating {
            velocities_ned_mps: vec![v(first), v(-first)],
            period_s,
        })
    };
    let kept = Mode::Constant(no_current_speed(HOTEL_W, COEFFICIENT));
    let w = CURRENT_MPS;
    let spec: [(u8, &'static str, CurrentKind, Mode); 9] = [
        (1, "optimal, no current", uniform(0.0), Mode::Paper),
        (2, "optimal, favourable current", uniform(w), Mode::Paper),
        (
            3,
            "optimal, reversing, favourable first",
            reversing(w),
            Mode::Paper,
        ),
        (
            4,
            "no-current speed kept, favourable current",
            uniform(w),
            kept,
        ),
        (
            5,
            "no-current speed kept, reversing, favourable first",
            reversing(w),
            kept,
        ),
        (6, "optimal, counter-current", uniform(-w), Mode::Paper),
        (
            7,
            "optimal, reversing, counter first",
            reversing(-w),
            Mode::Paper,
        ),
        (
            8,
            "no-current speed kept, counter-current",
            uniform(-w),
            kept,
        ),
        (
            9,
            "no-current speed kept, reversing, counter first",
            reversing(-w),
            kept,
        ),
    ];
    spec.into_iter()
        .map(|(number, label, kind, mode)| Case {
            number,
            label,
            mission: mission(kind),
            mode,
        })
        .collect()
}

/// Every case of [`cases`] planned by its rule (the paper's) and by the optimal planner, on
/// every core; the results in case order, the first error in order whatever the threads.
pub fn plan_all(
    period_s: f64,
) -> Result<Vec<(Case, super::optimal::PlanReport, super::optimal::PlanReport)>, super::PlanError> {
    use super::optimal::{plan, Settings};
    use super::Objective;
    use rayon::prelude::*;
    let settings = Settings::default();
    let all = cases(period_s);
    let planned: Vec<_> = all
        .par_iter()
        .map(|c| {
            Ok::<_, super::PlanError>((
                plan(&c.mission, c.mode, Objective::MaxRange, &settings)?,
                plan(&c.mission, Mode::Optimal, Objective::MaxRange, &settings)?,
            ))
        })
        .collect();
    all.into_iter()
        .zip(planned)
        .map(|(c, r)| r.map(|(paper, optimal)| (c, paper, optimal)))
        .collect()
}
