//! Sweeps: every combination of launch time, ensemble member, direction and hotel load planned
//! in full, on every core, with the same results whatever the number of threads or shards.
//!
//! A forecast is not the current the vehicle will meet: an ensemble's members are as many
//! currents it may meet. Over the members, the summary of each launch time (and hotel load,
//! and direction) is the probability of reaching the end of the path with the reserve intact
//! (the fraction of members whose plan reaches it), and the quantiles of the range and of the
//! energy left at the stop. Each member is planned with its own optimum (perfect knowledge of
//! that member): the sweep says what the forecast's spread does to a mission, not which single
//! schedule to fly under it.
//!
//! Combinations are numbered in a fixed order (launch, then member, then direction, then hotel
//! load); a shard `k` of `n` takes those whose number is `k - 1` modulo `n`, so that shards
//! merged by number are exactly the whole.

use super::choose::reversed;
use super::optimal::Settings;
use super::planner::Planner;
use super::power::Rescaled;
use super::{Mission, Objective};
use std::sync::Arc;

/// Which way along the path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Direction {
    /// As given.
    Forward,
    /// Reversed.
    Reverse,
}

impl Direction {
    /// `forward` or `reverse`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Forward => "forward",
            Self::Reverse => "reverse",
        }
    }
}

/// What a sweep varies: each list at least one value.
#[derive(Clone, Debug, PartialEq)]
pub struct Axes {
    /// Launch times (s, offsets into the currents' own time axes).
    pub launch_s: Vec<f64>,
    /// Indices of the ensemble members (into the missions given to [`run`]).
    pub members: Vec<usize>,
    /// Directions.
    pub directions: Vec<Direction>,
    /// Hotel loads (W); `None` keeps the scenario's.
    pub hotel_w: Vec<Option<f64>>,
    /// Number of vehicles (at least 1; indices into the missions given to [`run`]).
    pub vehicles: usize,
}

/// One combination, numbered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Combination {
    /// Its number in the full sweep (0-based).
    pub index: usize,
    /// Vehicle index.
    pub vehicle: usize,
    /// Launch time (s).
    pub launch_s: f64,
    /// Member index.
    pub member: usize,
    /// Direction.
    pub direction: Direction,
    /// Hotel load (W), `None` for the scenario's.
    pub hotel_w: Option<f64>,
}

/// Every combination of `axes`, numbered in the sweep's fixed order.
pub fn combinations(axes: &Axes) -> Vec<Combination> {
    let mut out = Vec::with_capacity(
        axes.vehicles.max(1)
            * axes.launch_s.len()
            * axes.members.len()
            * axes.directions.len()
            * axes.hotel_w.len(),
    );
    for vehicle in 0..axes.vehicles.max(1) {
        for &launch_s in &axes.launch_s {
            for &member in &axes.members {
                for &direction in &axes.directions {
                    for &hotel_w in &axes.hotel_w {
                        out.push(Combination {
                            index: out.len(),
                            vehicle,
                            launch_s,
                            member,
                            direction,
                            hotel_w,
                        });
                    }
                }
            }
        }
    }
    out
}

/// Shard `k` of `n` (1-based `k`): the combinations whose number is `k - 1` modulo `n`.
pub fn shard(all: Vec<Combination>, k: usize, n: usize) -> Vec<Combination> {
    all.into_iter()
        .filter(|c| n <= 1 || c.index % n == k - 1)
        .collect()
}

/// The combinations split into blocks of whole launch times, each of at least `min_len`
/// combinations (but the last): blocks that hold whole groups (all the members of a launch
/// time, direction and hotel load), to plan on every core and write one after the other.
pub fn blocks(combos: &[Combination], min_len: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < combos.len() {
        let mut end = (start + min_len.max(1)).min(combos.len());
        while end < combos.len() && combos[end].launch_s == combos[end - 1].launch_s {
            end += 1;
        }
        out.push(start..end);
        start = end;
    }
    out
}

/// Each vehicle's members made cheap to plan for every combination of `axes` (perturbed
/// members tabulated over the launch times and the longest mission the smallest hotel load
/// allows: [`super::ensemble`]); the plans are those of the members as given, to the table's
/// tolerance. Call once before [`run`]ning blocks of combinations.
pub fn prepared(members: &[Vec<Mission>], axes: &Axes) -> Vec<Vec<Mission>> {
    let lo = axes.launch_s.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = axes
        .launch_s
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    members
        .iter()
        .map(|ms| {
            let min_hotel_w = ms
                .iter()
                .map(|m| m.power.hotel_w())
                .chain(axes.hotel_w.iter().flatten().copied())
                .fold(f64::INFINITY, f64::min);
            if lo.is_finite() && hi.is_finite() {
                super::ensemble::for_planning(ms, (lo, hi), min_hotel_w)
            } else {
                ms.clone()
            }
        })
        .collect()
}

/// The mission of combination `c`, from each vehicle's members' missions.
pub fn mission_of(members: &[Vec<Mission>], c: &Combination) -> Mission {
    let mut m = members[c.vehicle][c.member].clone();
    m.current.launch_time_s += c.launch_s;
    if let Some(h) = c.hotel_w {
        // Another hotel load: `P(u) - P(0) + hotel_w`.
        m.power = Arc::new(Rescaled {
            inner: m.power.clone(),
            hotel_w: h,
            scale: 1.0,
        });
    }
    match c.direction {
        Direction::Forward => m,
        Direction::Reverse => reversed(&m),
    }
}

/// What a combination's plan gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The combination.
    pub combination: Combination,
    /// The hotel load planned with (W).
    pub hotel_w: f64,
    /// The planner's name.
    pub mode: &'static str,
    /// Range (m).
    pub range_m: f64,
    /// Endurance (s).
    pub endurance_s: f64,
    /// Energy used (J).
    pub energy_used_j: f64,
    /// Energy left at the stop (J).
    pub energy_left_j: f64,
    /// Whether the plan reaches the end of the path (with the reserve intact: plans stop at
    /// the reserve).
    pub reached_end: bool,
    /// Why the plan stopped; `None` when it failed (the tables' `error`).
    pub stop_reason: Option<super::StopReason>,
    /// Why the plan failed, if it did.
    pub error: Option<String>,
}

/// Plans every combination in `combos` (on the current rayon pool: every core, or the pool
/// the caller installs), `members[v][k]` holding vehicle `v`'s mission in member `k`'s
/// current. The rows come back in the
/// combinations' order, whatever the number of threads.
pub fn run(
    members: &[Vec<Mission>],
    combos: &[Combination],
    planner: &dyn Planner,
    objective: Objective,
    settings: &Settings,
) -> Vec<Row> {
    run_with_progress(members, combos, planner, objective, settings, &|_, _| {})
}

/// [`run`], calling `progress(done, combos.len())` as each plan is done.
pub fn run_with_progress(
    members: &[Vec<Mission>],
    combos: &[Combination],
    planner: &dyn Planner,
    objective: Objective,
    settings: &Settings,
    progress: super::Progress<'_>,
) -> Vec<Row> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let done = AtomicUsize::new(0);
    combos
        .par_iter()
        .map(|c| {
            let m = mission_of(members, c);
            let hotel_w = m.power.hotel_w();
            let planned = planner.plan(&m, objective, settings);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, combos.len());
            match planned {
                Ok(r) => {
                    let o = r.outcome;
                    Row {
                        combination: *c,
                        hotel_w,
                        mode: r.planner,
                        range_m: o.range_m,
                        endurance_s: o.endurance_s,
                        energy_used_j: o.energy_used_j,
                        energy_left_j: m.initial_energy_j - o.energy_used_j,
                        reached_end: o.reached_end,
                        stop_reason: Some(o.stop_reason),
                        error: None,
                    }
                }
                Err(e) => Row {
                    combination: *c,
                    hotel_w,
                    mode: planner.name(),
                    range_m: f64::NAN,
                    endurance_s: f64::NAN,
                    energy_used_j: f64::NAN,
                    energy_left_j: f64::NAN,
                    reached_end: false,
                    stop_reason: None,
                    error: Some(e.to_string()),
                },
            }
        })
        .collect()
}

/// Over the members, for one launch time, direction and hotel load.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Vehicle index.
    pub vehicle: usize,
    /// Launch time (s).
    pub launch_s: f64,
    /// Direction.
    pub direction: Direction,
    /// Hotel load (W).
    pub hotel_w: f64,
    /// Members planned.
    pub members: usize,
    /// Members whose plan failed (counted as not reaching the end).
    pub failed: usize,
    /// Fraction of the members whose plan reaches the end with the reserve intact.
    pub p_reach_end: f64,
    /// Range quantiles 10, 50, 90 % (m), over the members planned.
    pub range_q_m: [f64; 3],
    /// Quantiles 10, 50, 90 % of the energy left at the stop (J).
    pub energy_left_q_j: [f64; 3],
}

/// The `q` quantile of sorted `v` by linear interpolation between order statistics (Hyndman
/// and Fan's type 7, the default of R and NumPy); NaN for no values.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let h = (n - 1) as f64 * q;
            let i = (h.floor() as usize).min(n - 2);
            sorted[i] + (h - i as f64) * (sorted[i + 1] - sorted[i])
        }
    }
}

/// The summaries of `rows`, one per launch time, direction and hotel load, in the rows' order.
pub fn summarize(rows: &[Row]) -> Vec<Summary> {
    let mut keys: Vec<(usize, f64, Direction, f64)> = Vec::new();
    for r in rows {
        let c = &r.combination;
        let k = (c.vehicle, c.launch_s, c.direction, r.hotel_w);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(vehicle, launch_s, direction, hotel_w)| {
            let of: Vec<&Row> = rows
                .iter()
                .filter(|r| {
                    r.combination.vehicle == vehicle
                        && r.combination.launch_s == launch_s
                        && r.combination.direction == direction
                        && r.hotel_w == hotel_w
                })
                .collect();
            let ok: Vec<&&Row> = of.iter().filter(|r| r.error.is_none()).collect();
            let sorted = |f: fn(&Row) -> f64| {
                let mut v: Vec<f64> = ok.iter().map(|r| f(r)).collect();
                v.sort_by(f64::total_cmp);
                [quantile(&v, 0.1), quantile(&v, 0.5), quantile(&v, 0.9)]
            };
            Summary {
                vehicle,
                launch_s,
                direction,
                hotel_w,
                members: of.len(),
                failed: of.len() - ok.len(),
                p_reach_end: of.iter().filter(|r| r.reached_end).count() as f64
                    / of.len().max(1) as f64,
                range_q_m: sorted(|r| r.range_m),
                energy_left_q_j: sorted(|r| r.energy_left_j),
            }
        })
        .collect()
}

/// The best launch among `summaries` for each vehicle, direction and hotel load: the highest
/// probability of reaching the end, then the longest median range, then the most median
/// energy left, then the earliest.
pub fn best_launches(summaries: &[Summary]) -> Vec<&Summary> {
    let mut groups: Vec<(usize, Direction, f64)> = Vec::new();
    for s in summaries {
        if !groups.contains(&(s.vehicle, s.direction, s.hotel_w)) {
            groups.push((s.vehicle, s.direction, s.hotel_w));
        }
    }
    groups
        .into_iter()
        .filter_map(|(v, d, h)| {
            summaries
                .iter()
                .filter(|s| s.vehicle == v && s.direction == d && s.hotel_w == h)
                .fold(None::<&Summary>, |best, s| match best {
                    None => Some(s),
                    Some(b) => {
                        let key = |x: &Summary| {
                            (
                                x.p_reach_end,
                                x.range_q_m[1].max(f64::MIN),
                                x.energy_left_q_j[1].max(f64::MIN),
                            )
                        };
                        if key(s) > key(b) {
                            Some(s)
                        } else {
                            Some(b)
                        }
                    }
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_are_numbered_and_shards_partition_them() {
        let axes = Axes {
            launch_s: vec![0.0, 3600.0, 7200.0],
            members: vec![0, 1, 2, 3],
            directions: vec![Direction::Forward, Direction::Reverse],
            hotel_w: vec![None, Some(30.0)],
            vehicles: 2,
        };
        let all = combinations(&axes);
        assert_eq!(all.len(), 96);
        assert!(all.iter().enumerate().all(|(i, c)| c.index == i));
        // The vehicle outermost: each vehicle's combinations in the one-vehicle order.
        assert!(all[..48].iter().all(|c| c.vehicle == 0));
        assert!(all[48..].iter().all(|c| c.vehicle == 1));
        let one = combinations(&Axes {
            vehicles: 1,
            ..axes.clone()
        });
        assert!(one.iter().zip(&all[48..]).all(|(a, b)| (
            a.launch_s,
            a.member,
            a.direction,
            a.hotel_w
        ) == (
            b.launch_s,
            b.member,
            b.direction,
            b.hotel_w
        )));
        let mut seen: Vec<usize> = (1..=5)
            .flat_map(|k| shard(all.clone(), k, 5).into_iter().map(|c| c.index))
            .collect();
        seen.sort();
        assert_eq!(seen, (0..96).collect::<Vec<_>>());
    }

    /// Blocks hold whole launch times, at least `min_len` combinations but the last, and
    /// cover every combination once, in order.
    #[test]
    fn blocks_hold_whole_launch_times() {
        let axes = Axes {
            launch_s: vec![0.0, 3600.0, 7200.0, 10800.0],
            members: vec![0, 1, 2],
            directions: vec![Direction::Forward],
            hotel_w: vec![None, Some(30.0)],
            vehicles: 1,
        };
        let all = combinations(&axes);
        for min_len in [0, 1, 5, 6, 7, 24, 100] {
            let b = blocks(&all, min_len);
            assert_eq!(b.first().map(|r| r.start), Some(0));
            assert_eq!(b.last().map(|r| r.end), Some(all.len()));
            assert!(b.windows(2).all(|w| w[0].end == w[1].start));
            for r in &b {
                assert_eq!(r.len() % 6, 0, "{min_len}: {r:?} splits a launch time");
                assert!(r.end == all.len() || r.len() >= min_len);
            }
        }
        assert!(blocks(&[], 10).is_empty());
    }

    #[test]
    fn quantiles_interpolate_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert!((quantile(&v, 0.1) - 1.4).abs() < 1e-12);
        assert!((quantile(&v, 0.9) - 4.6).abs() < 1e-12);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
