//! Running a speed schedule along the path, exactly: the battery energy, time and position as
//! the vehicle sails, with the transient energy paid at each abrupt change of the current.
//!
//! For currents that are constant between events (uniform, alternating, stretches) the
//! motion is propagated analytically from event to event: no discretization at all. For
//! currents that vary continuously (tides, gridded fields) it is marched in time: each step
//! (at most `step_m` and `max_step_s`) is sailed at one water speed chosen at its middle, the
//! position by RK4 in time, the battery as that speed's power over the step, the planner's
//! co-state (see [`super::costate`]) by the midpoint rule; events, the end of headway and the
//! battery's reserve inside a step are located by regula falsi (Illinois).

use super::best_speed::{best_speed, NoHeadway, PathComponents};
use super::costate::jump_mu;
use super::{Mission, Outcome, PlanError, Segment, StopReason};
use crate::integrate::{rk4_step, Scalar, StepError};
use crate::numeric::{illinois, Probe};

/// How the water speed is chosen along the way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Policy<'a> {
    /// One water speed throughout (m/s).
    Constant(f64),
    /// One speed over ground along the path throughout (m/s): the water speed follows the
    /// current (survey-style timing).
    ConstantGround(f64),
    /// The paper's rule: the range-optimal speed for the current of the moment.
    Paper,
    /// A Pontryagin extremal of the optimal planner: the range-optimal speed for the hotel load
    /// plus the value of time `mu`, with `mu = mu0_w` at launch (see [`super::optimal`]).
    Extremal {
        /// Initial value of time (W).
        mu0_w: f64,
    },
    /// A water speed for each stretch of the path, whatever the current: a schedule as water
    /// speed against distance (one plan's schedule flown in another current).
    ByDistance(&'a SpeedByDistance),
}

/// A schedule as water speed against distance along the path: speed `speed_mps[i]` up to
/// `end_m[i]` (increasing), the last speed on to the end of the path. A schedule has no
/// clock: a plan's holds (waiting with no headway) and its timing are not carried over.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedByDistance {
    end_m: Vec<f64>,
    speed_mps: Vec<f64>,
}

impl SpeedByDistance {
    /// The schedule of a plan's segments (those that move along the path; equal speeds
    /// merged), or `None` for a plan that never moves.
    pub fn from_segments(segments: &[Segment]) -> Option<Self> {
        let mut out = Self {
            end_m: Vec::new(),
            speed_mps: Vec::new(),
        };
        for s in segments.iter().filter(|s| s.end_m > s.start_m) {
            match (out.speed_mps.last(), out.end_m.last_mut()) {
                (Some(u), Some(e)) if *u == s.water_speed_mps => *e = s.end_m,
                _ => {
                    out.end_m.push(s.end_m);
                    out.speed_mps.push(s.water_speed_mps);
                }
            }
        }
        (!out.speed_mps.is_empty()).then_some(out)
    }

    /// One speed throughout.
    pub fn constant(speed_mps: f64) -> Self {
        Self {
            end_m: vec![f64::INFINITY],
            speed_mps: vec![speed_mps],
        }
    }

    /// The speed at arc length `s_m` (the stretch ahead at a boundary).
    pub fn speed_at(&self, s_m: f64) -> f64 {
        let i = self.end_m.partition_point(|e| *e <= s_m);
        self.speed_mps[i.min(self.speed_mps.len() - 1)]
    }

    /// The stretches: `(start_m, end_m, speed_mps)`, the last one's end the path's `length_m`.
    pub fn stretches(&self, length_m: f64) -> Vec<(f64, f64, f64)> {
        let mut start = 0.0;
        let mut out = Vec::with_capacity(self.end_m.len());
        for (i, (&e, &u)) in self.end_m.iter().zip(&self.speed_mps).enumerate() {
            let end = if i + 1 == self.end_m.len() {
                length_m
            } else {
                e.min(length_m)
            };
            if end > start {
                out.push((start, end, u));
            }
            start = end;
        }
        out
    }

    /// The slowest and fastest speeds.
    pub fn speed_range(&self) -> (f64, f64) {
        self.speed_mps
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), u| {
                (a.min(*u), b.max(*u))
            })
    }

    /// The changes of speed inside `(0, length_m)`.
    fn breaks(&self, length_m: f64) -> impl Iterator<Item = f64> + '_ {
        let n = self.end_m.len().saturating_sub(1);
        self.end_m[..n]
            .iter()
            .copied()
            .filter(move |e| *e > 0.0 && *e < length_m)
    }
}

/// The events in space of a run: the current's, and a schedule's changes of speed.
fn space_events(m: &Mission, policy: Policy<'_>) -> Vec<f64> {
    let mut events = m.current.space_events(&m.path);
    if let Policy::ByDistance(d) = policy {
        events.extend(d.breaks(m.path.length_m()));
        events.sort_by(f64::total_cmp);
        events.dedup();
    }
    events
}

/// Numerical settings of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Keep the segments (off for the optimizer's inner evaluations).
    pub record: bool,
    /// Longest integration step in arc length for continuously varying currents (m).
    pub step_m: f64,
    /// Longest integration step in time (s).
    pub max_step_s: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            record: true,
            step_m: 200.0,
            max_step_s: 600.0,
        }
    }
}

/// Water speed, ground speed and battery power (power curve plus leakage) chosen by a policy.
#[derive(Clone, Copy, Debug)]
struct Choice {
    u: f64,
    g: f64,
    p: f64,
}

fn choose(
    m: &Mission,
    policy: Policy<'_>,
    mu: f64,
    c: PathComponents,
    s_m: f64,
) -> Result<Choice, NoHeadway> {
    let leak = m.leakage_w;
    let policy = match policy {
        Policy::ByDistance(d) => Policy::Constant(d.speed_at(s_m)),
        p => p,
    };
    let power = m.power.as_ref();
    match policy {
        Policy::Constant(u) => match c.ground_speed(u) {
            Some(g) if g > 0.0 => Ok(Choice {
                u,
                g,
                p: power.power_w(u) + leak,
            }),
            _ => Err(NoHeadway {
                along_mps: c.along_mps,
                cross_mps: c.cross_mps,
                max_speed_mps: power.max_speed_mps(),
            }),
        },
        Policy::ConstantGround(g) => {
            let u = c.water_speed_for(g);
            let u_min = power.min_speed_mps();
            if g > 0.0 && u < u_min {
                // Slower than the vehicle can fly: its slowest speed, faster over ground.
                let g = c.ground_speed(u_min).unwrap_or(g);
                Ok(Choice {
                    u: u_min,
                    g,
                    p: power.power_w(u_min) + leak,
                })
            } else if g > 0.0 && u <= power.max_speed_mps() * (1.0 + 1e-12) {
                Ok(Choice {
                    u,
                    g,
                    p: power.power_w(u) + leak,
                })
            } else {
                Err(NoHeadway {
                    along_mps: c.along_mps,
                    cross_mps: c.cross_mps,
                    max_speed_mps: power.max_speed_mps(),
                })
            }
        }
        Policy::Paper => best_speed(power, leak, c).map(|b| Choice {
            u: b.water_speed_mps,
            g: b.ground_speed_mps,
            p: b.power_w,
        }),
        // The battery power is the curve at the chosen speed, never `(P + alpha + mu) - mu`:
        // for a large value of time that difference cancels to nothing.
        Policy::Extremal { .. } => best_speed(power, leak + mu, c).map(|b| Choice {
            u: b.water_speed_mps,
            g: b.ground_speed_mps,
            p: power.power_w(b.water_speed_mps) + leak,
        }),
        Policy::ByDistance(_) => unreachable!("a schedule by distance is a constant speed here"),
    }
}

/// Whether the current differs (to 1e-12 m/s) on the two sides of an event: a change that
/// costs a transient (eq. 22). The audit uses the same definition.
pub(crate) fn changed(a: PathComponents, b: PathComponents) -> bool {
    (a.along_mps - b.along_mps).abs() + (a.cross_mps - b.cross_mps).abs() > 1e-12
}

/// Collects the outcome while running.
struct Log {
    record: bool,
    segments: Vec<Segment>,
    transients: usize,
    pending_transient_j: f64,
}

impl Log {
    #[allow(clippy::too_many_arguments)]
    fn push(&mut self, t0: f64, t1: f64, s0: f64, s1: f64, ch: Choice, energy_end_j: f64) {
        if !self.record {
            return;
        }
        let transient_j = std::mem::take(&mut self.pending_transient_j);
        let g = if t1 > t0 { (s1 - s0) / (t1 - t0) } else { ch.g };
        if let Some(last) = self.segments.last_mut() {
            let same = (last.water_speed_mps - ch.u).abs() <= 1e-12 * ch.u.max(1.0)
                && (last.ground_speed_mps - g).abs() <= 1e-9 * g.abs().max(1.0)
                && transient_j == 0.0
                && last.end_s == t0;
            if same {
                last.end_s = t1;
                last.end_m = s1;
                last.energy_end_j = energy_end_j;
                return;
            }
        }
        self.segments.push(Segment {
            start_s: t0,
            end_s: t1,
            start_m: s0,
            end_m: s1,
            water_speed_mps: ch.u,
            ground_speed_mps: g,
            power_w: ch.p,
            transient_j,
            energy_end_j,
        });
    }
}

/// State of a run.
#[derive(Clone, Copy, Debug)]
struct State {
    s: f64,
    t: f64,
    e: f64,
    mu: f64,
}

/// Checks that water speeds from `lo` to `hi` are within the vehicle's slowest and fastest (to
/// rounding): [`PlanError::TooFast`] or [`PlanError::TooSlow`] otherwise.
pub(crate) fn speeds_within(
    power: &dyn super::power::PowerModel,
    lo: f64,
    hi: f64,
) -> Result<(), PlanError> {
    let max = power.max_speed_mps();
    if hi > max * (1.0 + 1e-12) {
        return Err(PlanError::TooFast {
            speed_mps: hi,
            max_mps: max,
        });
    }
    let min = power.min_speed_mps();
    if lo < min * (1.0 - 1e-12) {
        return Err(PlanError::TooSlow {
            speed_mps: lo,
            min_mps: min,
        });
    }
    Ok(())
}

/// Runs `policy` along the mission from launch until the battery reaches its reserve, the path
/// ends, or headway is lost.
pub fn run(m: &Mission, policy: Policy<'_>, opt: &Options) -> Result<Outcome, PlanError> {
    let speeds = match policy {
        Policy::Constant(u) => Some((u, u)),
        Policy::ByDistance(d) => Some(d.speed_range()),
        _ => None,
    };
    if let Some((lo, hi)) = speeds {
        speeds_within(m.power.as_ref(), lo, hi)?;
    }
    let mu0 = match policy {
        Policy::Extremal { mu0_w } => mu0_w,
        _ => 0.0,
    };
    let mut st = State {
        s: 0.0,
        t: 0.0,
        e: m.initial_energy_j,
        mu: mu0,
    };
    let mut log = Log {
        record: opt.record,
        segments: Vec::new(),
        transients: 0,
        pending_transient_j: 0.0,
    };
    let reason = if m.piecewise_constant() {
        run_exact(m, policy, &mut st, &mut log)?
    } else {
        run_integrated(m, policy, opt, &mut st, &mut log)?
    };
    if log.record && log.pending_transient_j > 0.0 {
        // A transient paid at the very end (the mission stopped right after the change):
        // a zero-length record carries it, so that the books balance.
        log.segments.push(Segment {
            start_s: st.t,
            end_s: st.t,
            start_m: st.s,
            end_m: st.s,
            water_speed_mps: 0.0,
            ground_speed_mps: 0.0,
            power_w: 0.0,
            transient_j: std::mem::take(&mut log.pending_transient_j),
            energy_end_j: st.e,
        });
    }
    Ok(Outcome {
        range_m: st.s,
        endurance_s: st.t,
        energy_used_j: m.initial_energy_j - st.e,
        reached_end: reason == StopReason::EndOfPath,
        stop_reason: reason,
        transients: log.transients,
        segments: log.segments,
    })
}

/// Pays the transient at an event where the current changes; `false` if the battery runs out.
fn pay_transient(m: &Mission, st: &mut State, log: &mut Log, t_event: f64) -> bool {
    if m.transient_j <= 0.0 {
        return true;
    }
    // The battery ran out exactly at the event: nothing left to lose.
    if st.e - m.final_energy_j <= 1e-9 * m.budget_j() {
        st.e = m.final_energy_j;
        return false;
    }
    log.transients += 1;
    if st.e - m.transient_j <= m.final_energy_j {
        let paid = st.e - m.final_energy_j;
        st.e = m.final_energy_j;
        if log.record {
            log.segments.push(Segment {
                start_s: t_event,
                end_s: t_event,
                start_m: st.s,
                end_m: st.s,
                water_speed_mps: 0.0,
                ground_speed_mps: 0.0,
                power_w: 0.0,
                transient_j: paid,
                energy_end_j: st.e,
            });
        }
        return false;
    }
    st.e -= m.transient_j;
    log.pending_transient_j += m.transient_j;
    true
}

/// Evaluation time just after `t`, so that a change exactly at `t` is seen, but before the
/// next change in time (two changes a hair apart are two changes).
#[inline]
fn after(m: &Mission, t: f64) -> f64 {
    let nudged = t + 1e-9 * (1.0 + t.abs());
    match m.current.next_time_event(t) {
        Some(te) if te < nudged => 0.5 * (t + te),
        _ => nudged,
    }
}

/// The first space event after `s` (or the path's end `l`), without a cursor.
#[inline]
fn event_after(events: &[f64], s: f64, l: f64) -> f64 {
    events
        .get(events.partition_point(|e| *e <= s))
        .copied()
        .unwrap_or(l)
}

/// The first space event after `s` (or the path's end `l`), moving the cursor `next` on.
#[inline]
fn next_event(events: &[f64], next: &mut usize, s: f64, l: f64) -> f64 {
    while *next < events.len() && events[*next] <= s {
        *next += 1;
    }
    events.get(*next).copied().unwrap_or(l)
}

fn run_exact(
    m: &Mission,
    policy: Policy<'_>,
    st: &mut State,
    log: &mut Log,
) -> Result<StopReason, PlanError> {
    let path = &m.path;
    let l = path.length_m();
    let events = space_events(m, policy);
    let mut next_ev = 0usize;
    loop {
        if st.s >= l {
            return Ok(StopReason::EndOfPath);
        }
        let s_next = next_event(&events, &mut next_ev, st.s, l);
        // The leg and the current between two events are one: taken in the middle of the
        // stretch ahead, which no rounding at its ends (a corner and the end of a stretch a
        // hair apart, stretches moved by a reversal or a rotation of the path) can misplace.
        let mid = 0.5 * (st.s + s_next);
        let leg = path.leg_at(mid);
        let comps = m.current.components(path, leg, mid, after(m, st.t))?;
        let Ok(ch) = choose(m, policy, st.mu, comps, mid) else {
            return Ok(StopReason::NoHeadway);
        };
        let dt_space = (s_next - st.s) / ch.g;
        let t_event = m.current.next_time_event(st.t);
        let dt_time = t_event.map_or(f64::INFINITY, |te| te - st.t);
        let dt_energy = if ch.p > 0.0 {
            (st.e - m.final_energy_j) / ch.p
        } else {
            f64::INFINITY
        };
        let dt = dt_space.min(dt_time).min(dt_energy);
        let (s0, t0) = (st.s, st.t);
        let hit_energy = dt_energy <= dt;
        let hit_space = dt_space <= dt;
        let hit_time = dt_time <= dt;
        st.t = if hit_time {
            t_event.unwrap()
        } else {
            st.t + dt
        };
        st.s = if hit_space {
            s_next
        } else {
            (st.s + ch.g * dt).min(l)
        };
        st.e = if hit_energy {
            m.final_energy_j
        } else {
            st.e - ch.p * dt
        };
        log.push(t0, st.t, s0, st.s, ch, st.e);
        if hit_energy {
            return Ok(StopReason::Battery);
        }
        if st.s >= l {
            return Ok(StopReason::EndOfPath);
        }
        let s_mid = 0.5 * (st.s + event_after(&events, st.s, l));
        let leg_after = path.leg_at(s_mid);
        let comps_after = m
            .current
            .components(path, leg_after, s_mid, after(m, st.t))?;
        if changed(comps, comps_after) && !pay_transient(m, st, log, st.t) {
            return Ok(StopReason::Battery);
        }
        if hit_time {
            if let Policy::Extremal { .. } = policy {
                // Only the change in time moves the value of time; evaluate it on the leg
                // the vehicle is on now.
                let before =
                    m.current
                        .components(path, leg_after, s_mid, st.t - 1e-9 * (1.0 + st.t))?;
                st.mu = jump_mu(m, st.mu, before, comps_after);
            }
        }
    }
}

/// The policy's choice at `(s, t)` on leg `leg` with value of time `mu`, and the rate of
/// change in time of the value of time there, `dmu/dt = (P + alpha_b + mu) (dg/dt) / g`
/// (the co-state equation `dmu/ds = (P + alpha_b + mu) (dg/dt) / g^2` of [`super::costate`]
/// times `ds/dt = g`; zero for every policy but the extremals). Near a hold (`g -> 0`) the
/// equation is singular; `g` is floored at [`HOLD_FLOOR_MPS`] there, which keeps the family
/// well defined (the audit checks whatever schedule results).
fn decide(
    m: &Mission,
    policy: Policy<'_>,
    leg: usize,
    s: f64,
    t: f64,
    mu: f64,
) -> Result<Result<(Choice, f64), NoHeadway>, PlanError> {
    let extremal = matches!(policy, Policy::Extremal { .. });
    let (comps, r) = if extremal {
        m.current.components_with_rate(&m.path, leg, s, t)?
    } else {
        (
            m.current.components(&m.path, leg, s, t)?,
            PathComponents::default(),
        )
    };
    let ch = match choose(m, policy, mu, comps, s) {
        Ok(c) => c,
        Err(e) => return Ok(Err(e)),
    };
    let dmu = if extremal {
        let root = (ch.u * ch.u - comps.cross_mps * comps.cross_mps)
            .max(1e-300)
            .sqrt();
        let dg_dt = r.along_mps - comps.cross_mps / root * r.cross_mps;
        (ch.p + mu) * dg_dt / ch.g.max(HOLD_FLOOR_MPS)
    } else {
        0.0
    };
    Ok(Ok((ch, dmu)))
}

/// Ground speed below which the co-state equation is regularized (m/s).
const HOLD_FLOOR_MPS: f64 = 1e-3;

/// One step of `dt` seconds from `y` on leg `leg`; `Ok(None)` if headway is lost inside it.
///
/// The policy chooses the water speed at the middle of the step (from a predictor), and the
/// step is sailed at that one speed: position by RK4 in time on `ds/dt = g(u; s, t)` with the
/// current sampled at each stage (well conditioned even when the vehicle nearly holds
/// station, where arc length would be a singular clock), the battery by that speed's power
/// over the step, the value of time by the midpoint rule. A step is thus exactly what its
/// segment records (one water speed), even where the policy's speed jumps (a measured curve's
/// optimum moves from knot to knot).
fn step(
    m: &Mission,
    policy: Policy<'_>,
    leg: usize,
    y: &State,
    dt: f64,
    s_next: f64,
) -> Result<Option<(State, Choice)>, PlanError> {
    // The current is sampled on this stretch between events only (a stage that looks past
    // the next event, or past the path's end, sees the current at the event).
    let on = |s: f64| s.min(s_next);
    let Ok((ch0, dmu0)) = decide(m, policy, leg, y.s, y.t, y.mu)? else {
        return Ok(None);
    };
    let Ok((ch, dmu_mid)) = decide(
        m,
        policy,
        leg,
        on(y.s + 0.5 * dt * ch0.g),
        y.t + 0.5 * dt,
        y.mu + 0.5 * dt * dmu0,
    )?
    else {
        return Ok(None);
    };
    let path = &m.path;
    // Position by RK4 in time at the frozen speed; a stage without headway ends the step.
    enum Stop {
        Current(PlanError),
        NoHeadway,
    }
    let speed = Scalar(|t: f64, s: f64| -> Result<f64, Stop> {
        let c = m
            .current
            .components(path, leg, on(s), t)
            .map_err(|e| Stop::Current(e.into()))?;
        c.ground_speed(ch.u)
            .filter(|g| *g >= 0.0)
            .ok_or(Stop::NoHeadway)
    });
    let mut x = nalgebra::SVector::<f64, 1>::new(y.s);
    match rk4_step(&speed, y.t, &mut x, dt) {
        Ok(()) => {}
        Err(StepError::Model {
            source: Stop::Current(e),
            ..
        }) => return Err(e),
        Err(_) => return Ok(None),
    }
    let ds = x[0] - y.s;
    let next = State {
        s: y.s + ds,
        t: y.t + dt,
        e: y.e - ch.p * dt,
        mu: y.mu + dt * dmu_mid,
    };
    Ok(Some((next, Choice { g: ds / dt, ..ch })))
}

/// What ends a step early.
#[derive(Clone, Copy, PartialEq)]
enum Limit {
    None,
    Battery,
    Event,
    Headway,
}

fn run_integrated(
    m: &Mission,
    policy: Policy<'_>,
    opt: &Options,
    st: &mut State,
    log: &mut Log,
) -> Result<StopReason, PlanError> {
    let path = &m.path;
    let l = path.length_m();
    let events = space_events(m, policy);
    let mut next_ev = 0usize;
    loop {
        if st.s >= l {
            return Ok(StopReason::EndOfPath);
        }
        let s_next = next_event(&events, &mut next_ev, st.s, l);
        // The leg of the stretch ahead (a corner a hair from another event is not misread).
        let leg = path.leg_at(0.5 * (st.s + s_next));
        let Ok((ch0, _)) = decide(m, policy, leg, st.s, st.t, st.mu)? else {
            return Ok(StopReason::NoHeadway);
        };
        let dt = opt.max_step_s.min(opt.step_m / ch0.g.max(1e-300)).max(1e-6);
        // What stops a step of `h` seconds short: the battery, the next event, headway.
        let limit = |r: &Option<(State, Choice)>| match r {
            None => Limit::Headway,
            Some((n, _)) if n.e <= m.final_energy_j => Limit::Battery,
            Some((n, _)) if n.s > s_next => Limit::Event,
            Some(_) => Limit::None,
        };
        let full = step(m, policy, leg, st, dt, s_next)?;
        let (next, ch, hit) = match limit(&full) {
            Limit::None => {
                let (n, c) = full.expect("a step with no limit");
                (n, c, Limit::None)
            }
            hit_full => {
                // The longest step that stays clear of the limit: for the next event or the
                // reserve, regula falsi (Illinois) on the distance to it, which converges in a
                // few steps; for headway, or if another limit shows up, bisection.
                let gap = |n: &State| match hit_full {
                    Limit::Event => n.s - s_next,
                    _ => m.final_energy_j - n.e,
                };
                let tol = match hit_full {
                    Limit::Event => 1e-9 * (1.0 + s_next),
                    _ => 1e-9 * m.budget_j().max(1.0),
                };
                let mut best: Option<(State, Choice)> = None;
                let mut hit = hit_full;
                let (mut lo, mut hi) = (0.0, dt);
                if matches!(hit_full, Limit::Event | Limit::Battery) {
                    let fb = full.as_ref().map_or(f64::NAN, |r| gap(&r.0));
                    let bracket = illinois((lo, hi), (gap(st), fb), 40, 0.0, |c| {
                        let r = step(m, policy, leg, st, c, s_next)?;
                        Ok::<_, PlanError>(match limit(&r) {
                            Limit::None => {
                                let f = gap(&r.as_ref().expect("a step").0);
                                best = r;
                                Some(Probe {
                                    below: true,
                                    f,
                                    done: -f <= tol,
                                })
                            }
                            h if h == hit_full => Some(Probe {
                                below: false,
                                f: gap(&r.as_ref().expect("a step").0),
                                done: false,
                            }),
                            // Another limit comes first: bisect below.
                            _ => None,
                        })
                    })?;
                    (lo, hi) = (bracket.lo, bracket.hi);
                }
                let converged = best.as_ref().is_some_and(|(n, _)| -gap(n) <= tol);
                for _ in 0..if converged { 0 } else { 80 } {
                    let mid = 0.5 * (lo + hi);
                    if mid <= lo || mid >= hi {
                        break;
                    }
                    let r = step(m, policy, leg, st, mid, s_next)?;
                    match limit(&r) {
                        Limit::None => {
                            lo = mid;
                            best = r;
                        }
                        h => {
                            hi = mid;
                            hit = h;
                        }
                    }
                    if hi - lo <= 1e-12 * (1.0 + st.t) {
                        break;
                    }
                }
                let (mut n, c) = best.unwrap_or((*st, ch0));
                match hit {
                    Limit::Battery if c.p > 0.0 => {
                        // The reserve is reached at the step's power: the books balance, and
                        // the last instant is sailed at the step's speed.
                        let extra_s = (n.e - m.final_energy_j) / c.p;
                        n.t += extra_s;
                        n.s += c.g * extra_s;
                        n.e = m.final_energy_j;
                    }
                    _ => {}
                }
                (n, c, hit)
            }
        };
        let (s0, t0) = (st.s, st.t);
        *st = next;
        // At the event: located to within 1e-6 m, or a full step that ends a rounding error
        // short of it (RK4's sum of 200 m steps lands 2e-12 m short of a corner at 12 km;
        // left there, a stretch of 2e-12 m would be taken for the next leg and the corner's
        // transient missed).
        let short_by = s_next - st.s;
        if (hit == Limit::Event && short_by.abs() <= 1e-6)
            || (hit == Limit::None && short_by <= 1e-9 * (1.0 + s_next))
        {
            st.s = s_next;
        }
        if st.t > t0 {
            let g = (st.s - s0) / (st.t - t0);
            log.push(t0, st.t, s0, st.s, Choice { g, ..ch }, st.e);
        }
        match hit {
            Limit::Battery => return Ok(StopReason::Battery),
            Limit::Headway => return Ok(StopReason::NoHeadway),
            _ => {}
        }
        if st.s >= l {
            st.s = l;
            return Ok(StopReason::EndOfPath);
        }
        if st.s == s_next {
            let before = m.current.components(path, leg, st.s, st.t)?;
            let ahead = event_after(&events, st.s, l);
            let after_c =
                m.current
                    .components(path, path.leg_at(0.5 * (st.s + ahead)), st.s, st.t)?;
            if changed(before, after_c) && !pay_transient(m, st, log, st.t) {
                return Ok(StopReason::Battery);
            }
        }
    }
}
