//! Mission choices built on the planner (the paper's Section 3.4-3.5, Fig. 3): which way to
//! sail a loop or an out-and-back, where to start, when to launch. Each alternative is planned
//! in full and compared by the objective, rather than assuming the paper's claims: in a
//! current steady in time the direction of a loop changes nothing (errata 7 of `docs/paper-notes.md`),
//! but in a current that changes in time it can.

use super::optimal::{score, PlanReport, Settings};
use super::path::Path;
use super::planner::Planner;
use super::{Mission, Objective, PlanError};

/// One alternative: a label and the mission it stands for.
#[derive(Clone)]
pub struct Alternative {
    /// What the alternative is, e.g. `forward`, `start at waypoint 2`, `launch +3.0 h`.
    pub label: String,
    /// The mission.
    pub mission: Mission,
}

/// The mission run backwards along its path (currents tied to the path's distance, i.e.
/// stretches, stay where they are).
pub fn reversed(m: &Mission) -> Mission {
    Mission {
        path: m.path.reversed(),
        current: m.current.for_reversed_path(m.path.length_m()),
        ..m.clone()
    }
}

/// A closed-loop mission started `offset_m` further along, on `path` (the rotated loop).
fn rotated(m: &Mission, path: Path, offset_m: f64) -> Mission {
    Mission {
        current: m.current.for_rotated_loop(offset_m, m.path.length_m()),
        path,
        ..m.clone()
    }
}

/// The path as given and reversed.
pub fn directions(m: &Mission) -> Vec<Alternative> {
    vec![
        Alternative {
            label: "forward".into(),
            mission: m.clone(),
        },
        Alternative {
            label: "reverse".into(),
            mission: reversed(m),
        },
    ]
}

/// Start points: for a closed loop, each distinct waypoint; for an out-and-back of `base`
/// (A to B and back, `m.path` being that out-and-back), starting at A or at B. `None` when
/// the path offers no choice.
pub fn start_points(m: &Mission, base: &Path, out_and_back: bool) -> Option<Vec<Alternative>> {
    if out_and_back {
        // B-A-B is A-B-A started half-way round.
        let half = base.length_m();
        let from_b = base.reversed().out_and_back();
        return Some(vec![
            Alternative {
                label: "start at first waypoint".into(),
                mission: m.clone(),
            },
            Alternative {
                label: "start at last waypoint".into(),
                mission: rotated(m, from_b, half),
            },
        ]);
    }
    if !m.path.is_closed() {
        return None;
    }
    let n = m.path.points().len() - 1;
    let corners = m.path.corners_m();
    Some(
        (0..n)
            .filter_map(|k| {
                let offset = if k == 0 { 0.0 } else { corners[k - 1] };
                m.path.loop_from(k).map(|p| Alternative {
                    label: format!("start at waypoint {k}"),
                    mission: rotated(m, p, offset),
                })
            })
            .collect(),
    )
}

/// Launch times from `from_s` to `to_s` (inclusive) every `step_s`, as offsets into the
/// current's own time axis.
pub fn launch_times(m: &Mission, from_s: f64, to_s: f64, step_s: f64) -> Vec<Alternative> {
    let n = ((to_s - from_s) / step_s + 1e-9).floor().max(0.0) as usize;
    (0..=n)
        .map(|k| {
            let t = from_s + k as f64 * step_s;
            let mut mission = m.clone();
            mission.current.launch_time_s += t;
            Alternative {
                label: format!("launch at {:+.2} h", t / 3600.0),
                mission,
            }
        })
        .collect()
}

/// A planned alternative.
#[derive(Clone, Debug)]
pub struct Compared {
    /// The alternative's label.
    pub label: String,
    /// Its plan.
    pub report: PlanReport,
    /// Its score for the objective (larger is better, see [`score`]).
    pub score: f64,
}

/// Plans every alternative (on every core) and returns them with the index of the best.
pub fn compare(
    alternatives: &[Alternative],
    planner: &dyn Planner,
    objective: Objective,
    settings: &Settings,
) -> Result<(Vec<Compared>, usize), PlanError> {
    // On every core (rayon); the results, and the first error in order, are the sequential
    // ones whatever the number of threads.
    use rayon::prelude::*;
    let planned: Vec<Result<Compared, PlanError>> = alternatives
        .par_iter()
        .map(|a| {
            let report = planner.plan(&a.mission, objective, settings)?;
            let score = score(&a.mission, objective, &report.outcome);
            Ok(Compared {
                label: a.label.clone(),
                report,
                score,
            })
        })
        .collect();
    let out = planned.into_iter().collect::<Result<Vec<_>, _>>()?;
    let best = (0..out.len())
        .max_by(|&i, &j| out[i].score.total_cmp(&out[j].score).then(j.cmp(&i)))
        .unwrap_or(0);
    Ok((out, best))
}
