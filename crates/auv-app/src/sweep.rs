//! `sweep`: every combination of launch time, ensemble member, direction, hotel load and
//! vehicle planned in full, on every core, the same rows whatever the number of threads or of
//! shards. The request is checked against the scenario ([`SweepRequest::setup`]), planned in
//! blocks ([`SweepSetup::rows`]) and written as `auv_io::sweep_out` lays it out
//! ([`SweepSetup::write`]).

use crate::Error;
use auv_core::plan::optimal::Settings;
use auv_core::plan::sweep::{blocks, Combination, Row, Summary};
use auv_io::sweep_out::{ShardInfo, SweepWriter};
use auv_io::Scenario;
use std::path::Path;

/// What a sweep varies, as a user asks for it (the flags of `sweep`, the arguments of the
/// Python package's `sweep`); [`SweepRequest::setup`] checks it against the scenario.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepRequest {
    /// Launch times `[from, to, step]` (s); `None`: 0 only.
    pub launch_window: Option<[f64; 3]>,
    /// Member numbers (0-based); `None`: every member.
    pub members: Option<Vec<usize>>,
    /// Hotel loads (W); `None`: the scenario's.
    pub hotel_w: Option<Vec<f64>>,
    /// Both directions along the path.
    pub directions: bool,
}

/// A sweep ready to plan: each vehicle's mission in each member's current, the axes and
/// every combination.
pub struct SweepSetup {
    /// `members[v][k]`: vehicle `v`'s planning mission in member `k`'s current (the
    /// scenario's current without an `[ensemble]`).
    pub members: Vec<Vec<auv_core::plan::Mission>>,
    /// What is varied.
    pub axes: auv_core::plan::sweep::Axes,
    /// Every combination, numbered.
    pub combinations: Vec<Combination>,
    /// Each vehicle's name (the `vehicle` column; empty without a `[vehicle]`).
    pub vehicles: Vec<String>,
    /// `members` made cheap to plan, on first use ([`auv_core::plan::sweep::prepared`]).
    prepared: std::sync::OnceLock<Vec<Vec<auv_core::plan::Mission>>>,
}

/// The most combinations a sweep may have.
pub const MAX_COMBINATIONS: usize = 1_000_000;

/// The most launch times a window may give.
pub const MAX_LAUNCH_TIMES: f64 = 10_000.0;

/// Checks a launch window `[from, to, step]` (s; `sweep`'s and `choose`'s): finite,
/// `from <= to`, `step > 0`, at most [`MAX_LAUNCH_TIMES`] steps; the number of whole steps.
pub fn launch_steps([from, to, step]: [f64; 3]) -> Result<usize, String> {
    if !(from.is_finite() && to.is_finite() && step > 0.0 && to >= from) {
        return Err(format!(
            "need FROM <= TO and STEP > 0, got {from},{to},{step}"
        ));
    }
    // The time bound of every input (`limits`): beyond it a step of seconds no longer
    // advances a clock in f64.
    let bound = auv_io::limits::limit_for("launch_s").max_abs;
    if from.abs() > bound || to.abs() > bound {
        return Err(format!(
            "launch times must lie within {} s (about 32 years; the bound on every time), got {},{}",
            auv_io::limits::num(bound),
            auv_io::limits::num(from),
            auv_io::limits::num(to)
        ));
    }
    if (to - from) / step > MAX_LAUNCH_TIMES {
        return Err(format!("more than {MAX_LAUNCH_TIMES} launch times"));
    }
    Ok(((to - from) / step + 1e-9).floor() as usize)
}

impl SweepRequest {
    /// Checks the request against the scenario: member numbers within its members, a window
    /// `from <= to` with `step > 0` of at most [`MAX_LAUNCH_TIMES`] launches, hotel loads
    /// within 0 to 100 kW, at most [`MAX_COMBINATIONS`] combinations.
    pub fn setup(&self, sc: &Scenario) -> Result<SweepSetup, Error> {
        self.setup_vehicles(std::slice::from_ref(sc))
    }

    /// [`Self::setup`] over several vehicles: `scenarios` the same scenario with each vehicle
    /// in turn (the vehicle the outermost axis of the combinations).
    pub fn setup_vehicles(&self, scenarios: &[Scenario]) -> Result<SweepSetup, Error> {
        use auv_core::plan::sweep::{combinations, Axes, Direction};
        let bad = |argument: &str, reason: String| Error::argument(argument, reason);
        if scenarios.is_empty() {
            return Err(bad("vehicles", "an empty list".into()));
        }
        let all_members: Vec<Vec<auv_core::plan::Mission>> = scenarios
            .iter()
            .map(|s| {
                if s.ensemble.is_empty() {
                    vec![s.planning_mission()]
                } else {
                    s.member_missions()
                }
            })
            .collect();
        let members = &all_members[0];
        let member_ids = match &self.members {
            None => (0..members.len()).collect(),
            Some(list) => {
                if list.is_empty() {
                    return Err(bad("members", "an empty list".into()));
                }
                if let Some(k) = list.iter().find(|k| **k >= members.len()) {
                    return Err(bad(
                        "members",
                        format!("`{k}` is not a member number (0 to {})", members.len() - 1),
                    ));
                }
                // A member given twice would be planned twice and counted as two.
                if let Some((i, k)) = list
                    .iter()
                    .enumerate()
                    .find(|(i, k)| list[..*i].contains(k))
                {
                    return Err(bad(
                        "members",
                        format!(
                            "member {k} is given twice (at places {} and {i} of the list)",
                            list.iter().position(|x| x == k).unwrap_or(0)
                        ),
                    ));
                }
                list.clone()
            }
        };
        let launch_s = match self.launch_window {
            None => vec![0.0],
            Some(w @ [from, _, step]) => {
                let n = launch_steps(w).map_err(|why| bad("launch_window", why))?;
                (0..=n).map(|k| from + k as f64 * step).collect()
            }
        };
        let hotel_w = match &self.hotel_w {
            None => vec![None],
            Some(list) => {
                if list.is_empty() {
                    return Err(bad("hotel_w", "an empty list".into()));
                }
                if let Some(h) = list.iter().find(|h| !(**h >= 0.0 && **h <= 1e5)) {
                    return Err(bad(
                        "hotel_w",
                        format!(
                            "must be a finite number within [0, 100000] (a hotel load, W), got {h}"
                        ),
                    ));
                }
                list.iter().copied().map(Some).collect()
            }
        };
        let axes = Axes {
            launch_s,
            members: member_ids,
            directions: if self.directions {
                vec![Direction::Forward, Direction::Reverse]
            } else {
                vec![Direction::Forward]
            },
            hotel_w,
            vehicles: scenarios.len(),
        };
        let count = axes.vehicles
            * axes.launch_s.len()
            * axes.members.len()
            * axes.directions.len()
            * axes.hotel_w.len();
        if count > MAX_COMBINATIONS {
            return Err(bad(
                "launch_window",
                format!("{count} combinations: more than {MAX_COMBINATIONS}"),
            ));
        }
        let combinations = combinations(&axes);
        Ok(SweepSetup {
            members: all_members,
            prepared: std::sync::OnceLock::new(),
            axes,
            combinations,
            vehicles: scenarios
                .iter()
                .map(|s| {
                    s.vehicle
                        .as_ref()
                        .map_or(String::new(), |v| v.params.name.clone())
                })
                .collect(),
        })
    }
}

/// A pool of `jobs` threads (`None`: one per core). Results do not depend on it.
pub fn pool(jobs: Option<usize>) -> Result<rayon::ThreadPool, Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| Error::Failed(format!("cannot start the threads: {e}")))
}

/// What [`SweepSetup::write`] did.
pub struct Written {
    /// Combinations planned.
    pub planned: usize,
    /// Of them, those whose plan failed (a row with its error).
    pub failed: usize,
    /// The summaries written (per launch time, direction, hotel load and vehicle).
    pub summaries: Vec<Summary>,
}

/// Combinations planned in one block at least: few enough blocks that the cores seldom wait
/// for a block's slowest plan, each a few MB of rows at most.
const BATCH: usize = 4096;

impl SweepSetup {
    /// The rows of `combos` (combinations of this setup) planned by `sc`'s planner on `pool`,
    /// in the combinations' order.
    pub fn rows(
        &self,
        sc: &Scenario,
        combos: &[Combination],
        pool: &rayon::ThreadPool,
    ) -> Vec<Row> {
        self.rows_with_progress(sc, combos, pool, &|_, _| {})
    }

    /// [`Self::rows`], calling `progress` with the plans done and `combos.len()`.
    pub fn rows_with_progress(
        &self,
        sc: &Scenario,
        combos: &[Combination],
        pool: &rayon::ThreadPool,
        progress: auv_core::plan::Progress<'_>,
    ) -> Vec<Row> {
        pool.install(|| {
            let members = self
                .prepared
                .get_or_init(|| auv_core::plan::sweep::prepared(&self.members, &self.axes));
            auv_core::plan::sweep::run_with_progress(
                members,
                combos,
                &*sc.planner,
                sc.objective,
                &Settings::default(),
                progress,
            )
        })
    }

    /// Plans `combos` and writes them into `dir` (`sweep.csv`, `sweep.parquet`,
    /// `summary.csv`, `summary.json`, and `shard.json` for a shard), in blocks of whole
    /// launch times, so that the rows are not all kept whatever the sweep's size; `progress`
    /// is called with the plans done and `combos.len()`.
    pub fn write(
        &self,
        sc: &Scenario,
        combos: &[Combination],
        pool: &rayon::ThreadPool,
        dir: &Path,
        shard: Option<ShardInfo>,
        progress: auv_core::plan::Progress<'_>,
    ) -> Result<Written, Error> {
        let mut writer = SweepWriter::create(dir, &self.vehicles)?;
        let (mut planned, mut failed) = (0usize, 0usize);
        for block in blocks(combos, BATCH) {
            let before = planned;
            let rows = self.rows_with_progress(sc, &combos[block], pool, &|done, _| {
                progress(before + done, combos.len())
            });
            planned += rows.len();
            failed += rows.iter().filter(|r| r.error.is_some()).count();
            writer.push(&rows)?;
        }
        let summaries = writer.summaries().to_vec();
        writer.finish(&sc.name, shard)?;
        Ok(Written {
            planned,
            failed,
            summaries,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(ensemble: &str) -> Scenario {
        let text = format!(
            "[power]\nhotel_w = 20.0\npropulsion_coefficient = 24.0\nmax_speed_mps = 2.0\n[battery]\ninitial_energy_j = 1.728e6\n[path]\nstraight_m = 5000.0\n{ensemble}"
        );
        auv_io::parse_scenario("s.toml", &text, ".".as_ref())
            .unwrap()
            .into_scenario()
            .unwrap()
    }

    /// The argument a refusal names.
    fn argument(e: Error) -> String {
        match e {
            Error::Argument { argument, .. } => argument,
            e => panic!("not an argument's refusal: {e}"),
        }
    }

    fn bad_vehicles(r: &SweepRequest) -> String {
        argument(r.setup_vehicles(&[]).err().expect("refused"))
    }

    /// The request is checked against the scenario, each refusal naming its argument.
    #[test]
    fn requests_are_checked_naming_the_argument() {
        let sc = scenario("[ensemble]\nmembers = [{ kind = \"uniform\", velocity_ned_mps = [0.1, 0.0, 0.0] }, { kind = \"uniform\", velocity_ned_mps = [-0.1, 0.0, 0.0] }]\n");
        let ok = SweepRequest {
            launch_window: Some([0.0, 7200.0, 3600.0]),
            members: Some(vec![1]),
            hotel_w: Some(vec![10.0, 30.0]),
            directions: true,
        }
        .setup(&sc)
        .unwrap();
        assert_eq!((ok.members.len(), ok.members[0].len()), (1, 2));
        assert_eq!(ok.combinations.len(), 3 * 2 * 2);
        assert_eq!(ok.axes.members, vec![1]);
        let bad = |r: SweepRequest| argument(r.setup(&sc).err().expect("refused"));
        let base = SweepRequest::default();
        assert_eq!(
            bad(SweepRequest {
                members: Some(vec![2]),
                ..base.clone()
            }),
            "members"
        );
        assert_eq!(
            bad(SweepRequest {
                members: Some(vec![]),
                ..base.clone()
            }),
            "members"
        );
        for w in [
            [10.0, 0.0, 1.0],
            [0.0, 1.0, 0.0],
            [0.0, f64::NAN, 1.0],
            [0.0, 1e9, 1.0],
        ] {
            assert_eq!(
                bad(SweepRequest {
                    launch_window: Some(w),
                    ..base.clone()
                }),
                "launch_window",
                "{w:?}"
            );
        }
        for h in [vec![-1.0], vec![f64::INFINITY], vec![]] {
            assert_eq!(
                bad(SweepRequest {
                    hotel_w: Some(h),
                    ..base.clone()
                }),
                "hotel_w"
            );
        }
        // Without an [ensemble], the scenario is the one member.
        let one = SweepRequest::default().setup(&scenario("")).unwrap();
        assert_eq!((one.members[0].len(), one.combinations.len()), (1, 1));
        // Two vehicles (here the same scenario twice): twice the combinations, vehicle first.
        let two = SweepRequest::default()
            .setup_vehicles(&[sc.clone(), sc.clone()])
            .unwrap();
        assert_eq!(two.combinations.len(), 4);
        assert_eq!(two.combinations[2].vehicle, 1);
        assert_eq!(bad_vehicles(&SweepRequest::default()), "vehicles");
    }
}
