//! Robust schedules: one speed schedule to fly when the current is uncertain, chosen among
//! candidates by how it fares under every member of an ensemble.
//!
//! Each candidate is a schedule as water speed against distance
//! ([`super::propagate::SpeedByDistance`]), flown by the propagator in each member's current
//! from launch until the battery's reserve, the end of the path or the loss of headway:
//!
//! - each member's own optimum (the optimal planner on that member alone), for at most
//!   [`MAX_MEMBER_CANDIDATES`] members spread over the ranking of their optima;
//! - the optimum for the ensemble mean (the members' velocities averaged at each place and
//!   time), and the paper's rule planned on the mean;
//! - constant water speeds: the still-water range-optimal speed and 30 % to 100 % of the
//!   fastest, every 10 %.
//!
//! The one chosen maximizes a statistic over the members ([`Statistic`]): the `q`-quantile
//! of the range, or the probability of reaching the end with the reserve intact (the fraction
//! of members in which the schedule reaches it), ties broken by the least mean energy used.
//! This is **the best of a candidate set, not a stochastic optimum**: a schedule outside the
//! set may do better. What perfect knowledge of the member would add is measured against the
//! members' own optima (each flown in its own current): the value of perfect information, in
//! the statistic's own units. A schedule by distance has no clock, so a candidate's holds
//! (waiting in a current it cannot stem) are not carried over.

use super::along::{CurrentKind, PathCurrent};
use super::best_speed::{best_speed, PathComponents};
use super::optimal::{PlanReport, Settings};
use super::propagate::{run, Options, Policy, SpeedByDistance};
use super::sweep::quantile;
use super::{Mission, Mode, Objective, PlanError, StopReason};
use crate::current::{CurrentError, CurrentField, CurrentSample};
use crate::Vector3;
use std::sync::Arc;

/// What a robust schedule maximizes over the members.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Statistic {
    /// The `q`-quantile of the range (0 < q < 1; 0.1: the range reached in 90 % of the
    /// members), then the least mean energy.
    RangeQuantile(f64),
    /// The probability of reaching the end with the reserve intact, then the least mean
    /// energy.
    ReachProbability,
}

impl Statistic {
    /// `range_quantile` or `reach_probability`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::RangeQuantile(_) => "range_quantile",
            Self::ReachProbability => "reach_probability",
        }
    }
}

/// The ensemble mean: the members' velocities (and rates) averaged.
struct Mean {
    members: Vec<Arc<dyn CurrentField>>,
}

impl CurrentField for Mean {
    fn sample(&self, p: &Vector3, t: f64, m: &Vector3) -> Result<CurrentSample, CurrentError> {
        let mut v = Vector3::zeros();
        let mut r = Vector3::zeros();
        for f in &self.members {
            let s = f.sample(p, t, m)?;
            v += s.velocity_ned_mps;
            r += s.rate_ned_mps2;
        }
        let n = self.members.len().max(1) as f64;
        Ok(CurrentSample {
            velocity_ned_mps: v / n,
            rate_ned_mps2: r / n,
        })
    }
}

/// The mean of members that are all uniform or tidal, on one clock: a tide again (every
/// constituent of every member, its amplitude divided by the number of members, those of one
/// period merged: [`crate::current::Tidal::merged`]), exact.
fn analytic_mean(members: &[Mission]) -> Option<PathCurrent> {
    use crate::current::Tidal;
    let t0 = members[0].current.launch_time_s;
    let n = members.len() as f64;
    let mut mean = Tidal::default();
    let mut tidal = false;
    for m in members {
        if m.current.launch_time_s != t0 {
            return None;
        }
        match &m.current.kind {
            CurrentKind::Uniform(v) => mean.mean_ned_mps += v / n,
            CurrentKind::Tidal(t) => {
                tidal = true;
                mean.mean_ned_mps += t.mean_ned_mps / n;
                mean.constituents.extend(t.constituents.iter().map(|c| {
                    let mut c = *c;
                    c.amplitude_ned_mps /= n;
                    c
                }));
            }
            _ => return None,
        }
    }
    let kind = if tidal {
        CurrentKind::Tidal(mean.merged())
    } else {
        CurrentKind::Uniform(mean.mean_ned_mps)
    };
    Some(PathCurrent {
        kind,
        launch_time_s: t0,
    })
}

/// The mission in the members' mean current (the members' missions differ only in their
/// current): exact and as cheap as one member for uniform and tidal members, a table as cheap
/// as one member for members tabulated together ([`super::ensemble`]), else the members
/// sampled and averaged at each place and time.
pub fn mean_mission(members: &[Mission]) -> Mission {
    let base = &members[0];
    let tabulated = || {
        super::ensemble::tabulated_mean(members).map(|f| PathCurrent {
            kind: CurrentKind::Field(f),
            launch_time_s: base.current.launch_time_s,
        })
    };
    let current = analytic_mean(members)
        .or_else(tabulated)
        .unwrap_or_else(|| {
            let fields = members.iter().map(|m| m.current.field(&m.path)).collect();
            PathCurrent::new(CurrentKind::Field(Arc::new(Mean { members: fields })))
        });
    Mission {
        current,
        ..base.clone()
    }
}

/// How one schedule fares in one member's current.
#[derive(Clone, Debug, PartialEq)]
pub struct MemberOutcome {
    /// Distance run along the path (m); 0 when the run failed.
    pub range_m: f64,
    /// Energy used (J).
    pub energy_used_j: f64,
    /// Mission time at the stop (s).
    pub endurance_s: f64,
    /// Whether it reached the end of the path with the reserve intact.
    pub reached_end: bool,
    /// Why it stopped; `None` when the current could not be evaluated on the way (the
    /// contract's `error`).
    pub stop_reason: Option<StopReason>,
}

/// A statistic's view of one schedule over the members.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution {
    /// The fraction of members in which it reaches the end.
    pub p_reach_end: f64,
    /// Quantiles 10, 50 and 90 % of the range (m).
    pub range_q_m: [f64; 3],
    /// The statistic's quantile of the range (m), for [`Statistic::RangeQuantile`] (else the
    /// median).
    pub range_at_q_m: f64,
    /// Mean energy used over the members (J).
    pub mean_energy_used_j: f64,
}

impl Distribution {
    fn of(outcomes: &[MemberOutcome], statistic: Statistic) -> Self {
        let n = outcomes.len().max(1) as f64;
        let mut ranges: Vec<f64> = outcomes.iter().map(|o| o.range_m).collect();
        ranges.sort_by(f64::total_cmp);
        let q = match statistic {
            Statistic::RangeQuantile(q) => q,
            Statistic::ReachProbability => 0.5,
        };
        Self {
            p_reach_end: outcomes.iter().filter(|o| o.reached_end).count() as f64 / n,
            range_q_m: [
                quantile(&ranges, 0.1),
                quantile(&ranges, 0.5),
                quantile(&ranges, 0.9),
            ],
            range_at_q_m: quantile(&ranges, q),
            mean_energy_used_j: outcomes.iter().map(|o| o.energy_used_j).sum::<f64>() / n,
        }
    }

    /// The statistic's value (larger is better).
    pub fn value(&self, statistic: Statistic) -> f64 {
        match statistic {
            Statistic::RangeQuantile(_) => self.range_at_q_m,
            Statistic::ReachProbability => self.p_reach_end,
        }
    }
}

/// One candidate schedule and how it fares under every member.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// What it is: `member 3 optimum`, `ensemble-mean optimum`, `paper's rule on the mean`,
    /// `constant 1.20 m/s`.
    pub label: String,
    /// The schedule.
    pub schedule: SpeedByDistance,
    /// Its outcome in each member's current, in member order.
    pub outcomes: Vec<MemberOutcome>,
    /// Over the members.
    pub distribution: Distribution,
}

/// The robust choice and what every alternative would have given.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustReport {
    /// What was maximized.
    pub statistic: Statistic,
    /// Every candidate, in the order listed in the module's documentation.
    pub candidates: Vec<Candidate>,
    /// The index of the chosen one.
    pub chosen: usize,
    /// Each member's own optimum flown in its own current.
    pub member_optima: Vec<MemberOutcome>,
    /// Over the members' own optima: what perfect knowledge of the member gives.
    pub perfect_information: Distribution,
}

impl RobustReport {
    /// The chosen candidate.
    pub fn chosen(&self) -> &Candidate {
        &self.candidates[self.chosen]
    }

    /// The value of perfect information: the statistic over the members' own optima less the
    /// chosen schedule's (m of range quantile, or probability); never negative for the range
    /// quantile, since each member's optimum goes at least as far in its own current.
    pub fn value_of_perfect_information(&self) -> f64 {
        self.perfect_information.value(self.statistic)
            - self.chosen().distribution.value(self.statistic)
    }
}

fn member_outcome(o: &super::Outcome) -> MemberOutcome {
    MemberOutcome {
        range_m: o.range_m,
        energy_used_j: o.energy_used_j,
        endurance_s: o.endurance_s,
        reached_end: o.reached_end && o.stop_reason == StopReason::EndOfPath,
        stop_reason: Some(o.stop_reason),
    }
}

fn outcome_of(r: Result<super::Outcome, PlanError>) -> Result<MemberOutcome, PlanError> {
    match r {
        Ok(o) => Ok(member_outcome(&o)),
        // A schedule that leaves the data (or lands) in one member's current fails there.
        Err(PlanError::Current(_)) => Ok(MemberOutcome {
            range_m: 0.0,
            energy_used_j: 0.0,
            endurance_s: 0.0,
            reached_end: false,
            stop_reason: None,
        }),
        Err(e) => Err(e),
    }
}

/// The most members whose own optimum is a candidate: every one in an ensemble of up to this
/// many, else this many spread evenly over the members ranked by their optima. Each
/// candidate is flown in every member, so beyond it the candidates would cost the square of
/// the members.
pub const MAX_MEMBER_CANDIDATES: usize = 32;

/// The members whose optimum is a candidate, in member order: all of them, or
/// [`MAX_MEMBER_CANDIDATES`] at evenly spaced ranks of their optima (by range, then by the
/// least energy used, then by member number), the first and the last included.
fn member_candidates(optima: &[PlanReport]) -> Vec<usize> {
    let n = optima.len();
    if n <= MAX_MEMBER_CANDIDATES {
        return (0..n).collect();
    }
    let mut ranked: Vec<usize> = (0..n).collect();
    ranked.sort_by(|&a, &b| {
        let (x, y) = (&optima[a].outcome, &optima[b].outcome);
        x.range_m
            .total_cmp(&y.range_m)
            .then(y.energy_used_j.total_cmp(&x.energy_used_j))
            .then(a.cmp(&b))
    });
    let k = MAX_MEMBER_CANDIDATES;
    let mut out: Vec<usize> = (0..k).map(|i| ranked[i * (n - 1) / (k - 1)]).collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Evaluates the candidates under every member of `members` (each member's mission: the same
/// path, power curve and battery in its own current) and picks the best by `statistic`
/// (see the module's documentation), on every core.
pub fn robust(
    members: &[Mission],
    objective: Objective,
    settings: &Settings,
    statistic: Statistic,
) -> Result<RobustReport, PlanError> {
    robust_with_progress(members, objective, settings, statistic, &|_, _| {})
}

/// [`robust`], calling `progress(done, total)` as each of its `total` units of work is done
/// (the members' optima and the mean's two plans, then the candidates, each flown in every
/// member): from any thread, `done` counting up but not always in order.
pub fn robust_with_progress(
    members: &[Mission],
    objective: Objective,
    settings: &Settings,
    statistic: Statistic,
    progress: super::Progress<'_>,
) -> Result<RobustReport, PlanError> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    assert!(!members.is_empty(), "an ensemble has members");
    let n = members.len();
    let count = AtomicUsize::new(0);
    // Candidates: at most this many member optima, the mean's two, and the constant speeds.
    let total = AtomicUsize::new(n + 2 + n.min(MAX_MEMBER_CANDIDATES) + 2 + 9);
    let tick = || {
        progress(
            count.fetch_add(1, Ordering::Relaxed) + 1,
            total.load(Ordering::Relaxed),
        )
    };
    // Perturbed members tabulated once for every plan and flight below.
    let min_hotel_w = members
        .iter()
        .map(|m| m.power.hotel_w())
        .fold(f64::INFINITY, f64::min);
    let members = &super::ensemble::for_planning(members, (0.0, 0.0), min_hotel_w);
    let plan = |m: &Mission, mode: Mode| super::optimal::plan(m, mode, objective, settings);
    let optima: Vec<PlanReport> = members
        .par_iter()
        .map(|m| {
            let r = plan(m, Mode::Optimal);
            tick();
            r
        })
        .collect::<Result<_, _>>()?;
    let mean = mean_mission(members);
    let mean_optimal = plan(&mean, Mode::Optimal)?;
    tick();
    let mean_paper = plan(&mean, Mode::Paper)?;
    tick();
    let mut schedules: Vec<(String, SpeedByDistance)> = Vec::new();
    for k in member_candidates(&optima) {
        if let Some(s) = SpeedByDistance::from_segments(&optima[k].outcome.segments) {
            schedules.push((format!("member {k} optimum"), s));
        }
    }
    for (label, r) in [
        ("ensemble-mean optimum", &mean_optimal),
        ("paper's rule on the mean", &mean_paper),
    ] {
        if let Some(s) = SpeedByDistance::from_segments(&r.outcome.segments) {
            schedules.push((label.to_string(), s));
        }
    }
    let power = members[0].power.as_ref();
    let (u_min, u_max) = (power.min_speed_mps(), power.max_speed_mps());
    let mut speeds: Vec<f64> = (3..=10).map(|k| u_max * k as f64 / 10.0).collect();
    if let Ok(b) = best_speed(power, members[0].leakage_w, PathComponents::default()) {
        speeds.insert(0, b.water_speed_mps);
    }
    for u in speeds {
        let u = u.clamp(u_min, u_max);
        if u > 0.0 {
            schedules.push((format!("constant {u:.2} m/s"), SpeedByDistance::constant(u)));
        }
    }
    let opt = Options {
        record: false,
        ..Options::default()
    };
    total.store(n + 2 + schedules.len(), Ordering::Relaxed);
    let candidates: Vec<Candidate> = schedules
        .into_par_iter()
        .map(|(label, schedule)| {
            let outcomes = members
                .iter()
                .map(|m| outcome_of(run(m, Policy::ByDistance(&schedule), &opt)))
                .collect::<Result<Vec<_>, _>>()?;
            tick();
            let distribution = Distribution::of(&outcomes, statistic);
            Ok(Candidate {
                label,
                schedule,
                outcomes,
                distribution,
            })
        })
        .collect::<Result<_, PlanError>>()?;
    // The best by the statistic, then the least mean energy; the first of equals.
    let mut chosen = 0;
    for (i, c) in candidates.iter().enumerate().skip(1) {
        let (a, b) = (&c.distribution, &candidates[chosen].distribution);
        let (va, vb) = (a.value(statistic), b.value(statistic));
        if va > vb || (va == vb && a.mean_energy_used_j < b.mean_energy_used_j) {
            chosen = i;
        }
    }
    let member_optima: Vec<MemberOutcome> =
        optima.iter().map(|r| member_outcome(&r.outcome)).collect();
    let perfect_information = Distribution::of(&member_optima, statistic);
    Ok(RobustReport {
        statistic,
        candidates,
        chosen,
        member_optima,
        perfect_information,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::{Constituent, Tidal};
    use crate::plan::path::Path;
    use crate::plan::power::Cubic;

    fn mission(phase_deg: f64, amplitude: f64) -> Mission {
        Mission {
            path: Path::straight(30_000.0).unwrap(),
            current: PathCurrent::new(CurrentKind::Tidal(Tidal {
                mean_ned_mps: Vector3::zeros(),
                constituents: vec![Constituent {
                    period_s: 44_712.0,
                    amplitude_ned_mps: Vector3::new(amplitude, 0.0, 0.0),
                    phase_rad: phase_deg.to_radians(),
                }],
            })),
            power: Arc::new(Cubic {
                hotel_w: 20.0,
                coefficient: 24.0,
                max_speed_mps: 2.0,
            }),
            leakage_w: 0.0,
            initial_energy_j: 1.3e6,
            final_energy_j: 0.0,
            transient_j: 0.0,
        }
    }

    /// A member's own optimum, flown as a schedule by distance in its own current, goes as
    /// far on the same energy as its plan: the propagation by distance is the planner's.
    #[test]
    fn a_member_optimum_flown_by_distance_is_its_plan() {
        let m = mission(40.0, 0.4);
        let r = super::super::optimal::plan(
            &m,
            Mode::Optimal,
            Objective::MaxRange,
            &Settings::default(),
        )
        .unwrap();
        let s = SpeedByDistance::from_segments(&r.outcome.segments).unwrap();
        let o = run(&m, Policy::ByDistance(&s), &Options::default()).unwrap();
        assert!(
            (o.range_m - r.outcome.range_m).abs() <= 1e-6 * r.outcome.range_m,
            "{} vs {}",
            o.range_m,
            r.outcome.range_m
        );
        // And a constant schedule is the constant policy, exactly.
        let c = SpeedByDistance::constant(1.1);
        let a = run(&m, Policy::ByDistance(&c), &Options::default()).unwrap();
        let b = run(&m, Policy::Constant(1.1), &Options::default()).unwrap();
        assert_eq!((a.range_m, a.energy_used_j), (b.range_m, b.energy_used_j));
    }

    /// The mean of tides is a tide: it equals the members sampled and averaged.
    #[test]
    fn the_mean_of_tides_is_the_averaged_members() {
        let members: Vec<Mission> = (0..5)
            .map(|k| mission(70.0 * k as f64, 0.3 + 0.05 * k as f64))
            .collect();
        let exact = mean_mission(&members);
        assert!(matches!(exact.current.kind, CurrentKind::Tidal(_)));
        let fields: Vec<_> = members.iter().map(|m| m.current.field(&m.path)).collect();
        let sampled = Mean { members: fields };
        let f = exact.current.field(&exact.path);
        for k in 0..50 {
            let (p, t) = (Vector3::new(100.0 * k as f64, 0.0, 5.0), 977.0 * k as f64);
            let a = f.sample(&p, t, &Vector3::zeros()).unwrap();
            let b = sampled.sample(&p, t, &Vector3::zeros()).unwrap();
            assert!((a.velocity_ned_mps - b.velocity_ned_mps).norm() < 1e-12);
            assert!((a.rate_ned_mps2 - b.rate_ned_mps2).norm() < 1e-12);
        }
    }

    /// The choice maximizes the statistic over the candidates; the members' own optima are at
    /// least as good (the value of perfect information is not negative for range).
    #[test]
    fn the_choice_is_the_best_candidate_and_perfect_information_bounds_it() {
        let members: Vec<Mission> = (0..6).map(|k| mission(60.0 * k as f64, 0.45)).collect();
        for statistic in [Statistic::RangeQuantile(0.1), Statistic::ReachProbability] {
            let r = robust(
                &members,
                Objective::MaxRange,
                &Settings::default(),
                statistic,
            )
            .unwrap();
            assert!(r.candidates.len() >= 6 + 2 + 8);
            let best = r.chosen().distribution.value(statistic);
            assert!(r
                .candidates
                .iter()
                .all(|c| c.distribution.value(statistic) <= best));
            for (k, c) in r.candidates.iter().enumerate() {
                assert_eq!(c.outcomes.len(), 6, "{k}");
            }
            // Elementwise: a member's optimum goes farthest in its own current.
            for c in &r.candidates {
                for (o, opt) in c.outcomes.iter().zip(&r.member_optima) {
                    assert!(
                        o.range_m <= opt.range_m * (1.0 + 1e-6) + 1e-6,
                        "{}",
                        c.label
                    );
                }
            }
            if let Statistic::RangeQuantile(_) = statistic {
                assert!(r.value_of_perfect_information() >= -1e-6);
            }
        }
    }

    /// Beyond [`MAX_MEMBER_CANDIDATES`] members, that many member optima are candidates,
    /// spread over their ranking: the shortest and the farthest among them.
    #[test]
    fn many_members_give_a_bounded_spread_of_member_candidates() {
        let n = MAX_MEMBER_CANDIDATES + 8;
        let members: Vec<Mission> = (0..n)
            .map(|k| Mission {
                // Short of the end in every member, by how much depending on the tide.
                initial_energy_j: 0.6e6,
                ..mission(9.0 * k as f64, 0.2 + 0.01 * k as f64)
            })
            .collect();
        let r = robust(
            &members,
            Objective::MaxRange,
            &Settings::default(),
            Statistic::RangeQuantile(0.1),
        )
        .unwrap();
        let picked: Vec<usize> = r
            .candidates
            .iter()
            .filter_map(|c| {
                c.label
                    .strip_suffix(" optimum")?
                    .strip_prefix("member ")?
                    .parse()
                    .ok()
            })
            .collect();
        assert_eq!(picked.len(), MAX_MEMBER_CANDIDATES);
        assert!(picked.windows(2).all(|w| w[0] < w[1]), "{picked:?}");
        let range = |k: &usize| r.member_optima[*k].range_m;
        let extremes = |ks: &mut dyn Iterator<Item = f64>| {
            ks.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
        };
        let all = extremes(&mut (0..n).map(|k| range(&k)));
        assert!(all.0 < all.1, "the members differ: {all:?}");
        assert_eq!(extremes(&mut picked.iter().map(range)), all);
        // Every member's optimum still bounds the candidates, and every candidate is flown in
        // every member.
        assert!(r.candidates.iter().all(|c| c.outcomes.len() == n));
        assert_eq!(r.member_optima.len(), n);
    }
}
