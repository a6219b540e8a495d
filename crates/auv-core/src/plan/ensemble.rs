//! Ensemble members made as cheap to plan as one forecast: members made by perturbation
//! ([`crate::current::perturbed::Perturbed`]) tabulated along the path over the time the
//! missions can last ([`crate::current::tabulated`]), on one grid, so their mean is a table too.
//!
//! The time a mission can last is bounded by its battery: the vehicle cannot spend less than
//! its hotel load and the battery's leakage, moving or waiting, so it stops within
//! `(E_0 - E_e) / (P_hotel + alpha_b)` of launch. Members of any other kind, or too many
//! nodes for the table's budget, are left as they are (sampled exactly: the same plans,
//! slower).

use super::along::{CurrentKind, PathCurrent};
use super::Mission;
use crate::current::perturbed::Perturbed;
use crate::current::tabulated::{Tabulated, DEFAULT_TOLERANCE_MPS};
use crate::current::CurrentField;
use std::sync::Arc;

/// How long after launch `m` must have stopped with a hotel load of `hotel_w` (s): its
/// usable energy over the least power it can draw; `None` when that power is not positive.
pub fn horizon_s(m: &Mission, hotel_w: f64) -> Option<f64> {
    let rest_w = hotel_w + m.leakage_w;
    (rest_w > 0.0 && m.budget_j() >= 0.0).then(|| m.budget_j() / rest_w)
}

/// The member a mission's current perturbs, if it is one.
fn perturbed(m: &Mission) -> Option<&Perturbed> {
    match &m.current.kind {
        CurrentKind::Field(f) => f.as_any()?.downcast_ref::<Perturbed>(),
        _ => None,
    }
}

/// The members' missions with their perturbed currents tabulated along their (common) path
/// for field times `[t0_s, t1_s]`; `None` when they are not all perturbed members on one path,
/// or too large to tabulate.
pub fn tabulated(members: &[Mission], t0_s: f64, t1_s: f64) -> Option<Vec<Mission>> {
    let first = members.first()?;
    let fields: Vec<&Perturbed> = members.iter().map(perturbed).collect::<Option<_>>()?;
    if members
        .iter()
        .any(|m| m.path.points() != first.path.points() || m.path.is_geodesic())
    {
        return None;
    }
    let tables = Tabulated::ensemble(
        &fields,
        first.path.points(),
        t0_s,
        t1_s,
        DEFAULT_TOLERANCE_MPS,
    )?;
    Some(
        members
            .iter()
            .zip(tables)
            .map(|(m, t)| Mission {
                current: PathCurrent {
                    kind: CurrentKind::Field(Arc::new(t)),
                    launch_time_s: m.current.launch_time_s,
                },
                ..m.clone()
            })
            .collect(),
    )
}

/// The members tabulated for missions launched `launch_s` later (an interval, s) with a hotel
/// load of at least `min_hotel_w`, or the members as they are when they cannot be.
pub fn for_planning(members: &[Mission], launch_s: (f64, f64), min_hotel_w: f64) -> Vec<Mission> {
    let span = || {
        let t0 = members
            .iter()
            .map(|m| m.current.launch_time_s)
            .fold(f64::INFINITY, f64::min);
        let t1 = members
            .iter()
            .map(|m| m.current.launch_time_s)
            .fold(f64::NEG_INFINITY, f64::max);
        let h = members
            .iter()
            .map(|m| horizon_s(m, min_hotel_w))
            .try_fold(0.0f64, |a, h| Some(a.max(h?)))?;
        Some((t0 + launch_s.0, t1 + launch_s.1 + h))
    };
    span()
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .and_then(|(a, b)| tabulated(members, a, b))
        .unwrap_or_else(|| members.to_vec())
}

/// The mean of members tabulated together, as a field: `None` unless every member is one.
pub(crate) fn tabulated_mean(members: &[Mission]) -> Option<Arc<dyn CurrentField>> {
    let tables: Vec<&Tabulated> = members
        .iter()
        .map(|m| match &m.current.kind {
            CurrentKind::Field(f) => f.as_any()?.downcast_ref::<Tabulated>(),
            _ => None,
        })
        .collect::<Option<_>>()?;
    let t0 = members[0].current.launch_time_s;
    if members.iter().any(|m| m.current.launch_time_s != t0) {
        return None;
    }
    Some(Arc::new(Tabulated::mean(&tables)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::perturbed::Perturbation;
    use crate::current::{Constituent, Tidal};
    use crate::plan::optimal::{plan, Settings};
    use crate::plan::path::Path;
    use crate::plan::power::Cubic;
    use crate::plan::{Mode, Objective};
    use crate::Vector3;

    /// Members of a perturbed tide on a 24 km out-and-back with a corner.
    fn members(n: u64) -> Vec<Mission> {
        let tide = Tidal {
            mean_ned_mps: Vector3::new(0.02, 0.0, 0.0),
            constituents: vec![Constituent {
                period_s: 44_714.0,
                amplitude_ned_mps: Vector3::new(0.3, 0.05, 0.0),
                phase_rad: 0.0,
            }],
        };
        let path = Path::new(vec![
            Vector3::new(0.0, 0.0, 5.0),
            Vector3::new(8000.0, 4000.0, 5.0),
            Vector3::new(12_000.0, 0.0, 5.0),
        ])
        .unwrap()
        .out_and_back();
        let base = PathCurrent::new(CurrentKind::Tidal(tide)).field(&path);
        let p = Perturbation {
            std_mps: 0.05,
            length_m: 5000.0,
            time_s: 21_600.0,
            seed: 3,
        };
        (0..n)
            .map(|k| Mission {
                path: path.clone(),
                current: PathCurrent::new(CurrentKind::Field(Arc::new(Perturbed::new(
                    base.clone(),
                    &p,
                    k,
                )))),
                power: Arc::new(Cubic {
                    hotel_w: 20.0,
                    coefficient: 24.0,
                    max_speed_mps: 2.0,
                }),
                leakage_w: 0.5,
                initial_energy_j: 0.95e6,
                final_energy_j: 1e5,
                transient_j: 5000.0,
            })
            .collect()
    }

    /// A tabulated member plans as the member does: range, energy and endurance within 1e-6
    /// (the audit's tolerance is 1e-3), in both objectives.
    #[test]
    fn tabulated_members_plan_as_the_members() {
        let exact = members(3);
        let launch = 5000.0;
        let shifted: Vec<Mission> = exact
            .iter()
            .map(|m| Mission {
                current: PathCurrent {
                    launch_time_s: launch,
                    ..m.current.clone()
                },
                ..m.clone()
            })
            .collect();
        let tabulated = for_planning(&shifted, (0.0, 0.0), 20.0);
        assert!(tabulated.iter().all(|m| matches!(&m.current.kind,
            CurrentKind::Field(f) if f.as_any().is_some_and(|a| a.is::<Tabulated>()))));
        for objective in [
            Objective::MaxRange,
            Objective::MinEnergy { deadline_s: None },
            Objective::MinEnergy {
                deadline_s: Some(30_000.0),
            },
        ] {
            for (e, t) in shifted.iter().zip(&tabulated) {
                let a = plan(e, Mode::Optimal, objective, &Settings::default()).unwrap();
                let b = plan(t, Mode::Optimal, objective, &Settings::default()).unwrap();
                let (a, b) = (&a.outcome, &b.outcome);
                let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * x.abs().max(1.0);
                assert!(close(a.range_m, b.range_m), "{} {}", a.range_m, b.range_m);
                assert!(close(a.energy_used_j, b.energy_used_j));
                assert!(close(a.endurance_s, b.endurance_s));
                assert_eq!(a.stop_reason, b.stop_reason);
            }
        }
    }

    /// The horizon bounds every mission, and members that are not perturbed are left alone.
    #[test]
    fn the_horizon_and_what_is_not_tabulated() {
        let m = &members(1)[0];
        let h = horizon_s(m, 20.0).unwrap();
        assert!((h - 0.85e6 / 20.5).abs() < 1e-9);
        let r = plan(m, Mode::Optimal, Objective::MaxRange, &Settings::default()).unwrap();
        assert!(r.outcome.endurance_s <= h);
        assert!(horizon_s(m, -0.5).is_none());
        let mut tide = m.clone();
        tide.current = PathCurrent::new(CurrentKind::Uniform(Vector3::new(0.1, 0.0, 0.0)));
        let same = for_planning(std::slice::from_ref(&tide), (0.0, 0.0), 20.0);
        assert!(matches!(same[0].current.kind, CurrentKind::Uniform(_)));
    }
}
