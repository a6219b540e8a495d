//! Running a speed schedule along the path, exactly: the battery energy, time and position as
//! the vehicle sails, with the transient energy paid at each abrupt change of the current.
//!
//! For currents that are constant between events (uniform, alternating, stretches) the
//! motion is propagated analytically from event to event: no discretization at all. For
//! currents that vary continuously (tides, gridded fields) it is integrated in arc length
//! with RK4 on `dt/ds = 1/g`, `dE/ds = -P/g` (and the planner's co-state, see
//! [`super::optimal`]), in steps of at most `step_m` and `max_step_s`; the end of the battery
//! or of headway inside a step is found by bisection of the step.

use super::optimum::{best_speed, NoHeadway, PathComponents};
use super::{Mission, Outcome, PlanError, Segment, StopReason};

/// How the water speed is chosen along the way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Policy {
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

fn choose(m: &Mission, policy: Policy, mu: f64, c: PathComponents) -> Result<Choice, NoHeadway> {
    let leak = m.leakage_w;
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
            if g > 0.0 && u <= power.max_speed_mps() * (1.0 + 1e-12) {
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
        Policy::Extremal { .. } => best_speed(power, leak + mu, c).map(|b| Choice {
            u: b.water_speed_mps,
            g: b.ground_speed_mps,
            p: b.power_w - mu,
        }),
    }
}

/// The planner's Hamiltonian `H = min_u (P(u) + alpha_b + mu) / g(u)` (J/m), or `None` without
/// headway.
pub(crate) fn hamiltonian(m: &Mission, mu: f64, c: PathComponents) -> Option<f64> {
    best_speed(m.power.as_ref(), m.leakage_w + mu, c)
        .ok()
        .map(|b| b.power_w / b.ground_speed_mps)
}

/// The value of time after an abrupt change in time of the current from `before` to `after`:
/// the Hamiltonian is continuous across it (the switching surface `t = T` does not depend on
/// `s`), and `H` increases with `mu`, so bisection finds the one solution.
pub(crate) fn jump_mu(m: &Mission, mu: f64, before: PathComponents, after: PathComponents) -> f64 {
    if before == after {
        return mu;
    }
    let Some(h0) = hamiltonian(m, mu, before) else {
        return mu;
    };
    let h = |x: f64| hamiltonian(m, x, after);
    let scale = m.power.hotel_w() + m.leakage_w + mu.abs() + 1.0;
    let (mut lo, mut hi) = (mu - scale, mu + scale);
    let mut tries = 0;
    while h(lo).is_some_and(|v| v > h0) && tries < 60 {
        lo -= scale * (1u64 << tries.min(40)) as f64;
        tries += 1;
    }
    tries = 0;
    while h(hi).is_none_or(|v| v < h0) && tries < 60 {
        hi += scale * (1u64 << tries.min(40)) as f64;
        tries += 1;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        match h(mid) {
            Some(v) if v < h0 => lo = mid,
            Some(_) => hi = mid,
            None => lo = mid,
        }
    }
    0.5 * (lo + hi)
}

fn changed(a: PathComponents, b: PathComponents) -> bool {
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

/// Runs `policy` along the mission from launch until the battery reaches its reserve, the path
/// ends, or headway is lost.
pub fn run(m: &Mission, policy: Policy, opt: &Options) -> Result<Outcome, PlanError> {
    if let Policy::Constant(u) = policy {
        let max = m.power.max_speed_mps();
        if u > max * (1.0 + 1e-12) {
            return Err(PlanError::TooFast {
                speed_mps: u,
                max_mps: max,
            });
        }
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
    let reason = if m.current.is_piecewise_constant() {
        run_exact(m, policy, &mut st, &mut log)?
    } else {
        run_integrated(m, policy, opt, &mut st, &mut log)?
    };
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

/// Evaluation time just after `t`, so that a change exactly at `t` is seen.
#[inline]
fn after(t: f64) -> f64 {
    t + 1e-9 * (1.0 + t.abs())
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
    policy: Policy,
    st: &mut State,
    log: &mut Log,
) -> Result<StopReason, PlanError> {
    let path = &m.path;
    let l = path.length_m();
    let events = m.current.space_events(path);
    let mut next_ev = 0usize;
    loop {
        if st.s >= l {
            return Ok(StopReason::EndOfPath);
        }
        let leg = path.leg_at(st.s);
        let comps = m.current.components(path, leg, st.s, after(st.t))?;
        let Ok(ch) = choose(m, policy, st.mu, comps) else {
            return Ok(StopReason::NoHeadway);
        };
        let s_next = next_event(&events, &mut next_ev, st.s, l);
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
        let leg_after = path.leg_at(st.s);
        let comps_after = m.current.components(path, leg_after, st.s, after(st.t))?;
        if changed(comps, comps_after) && !pay_transient(m, st, log, st.t) {
            return Ok(StopReason::Battery);
        }
        if hit_time {
            if let Policy::Extremal { .. } = policy {
                // Only the change in time moves the value of time; evaluate it on the leg
                // the vehicle is on now.
                let before =
                    m.current
                        .components(path, leg_after, st.s, st.t - 1e-9 * (1.0 + st.t))?;
                st.mu = jump_mu(m, st.mu, before, comps_after);
            }
        }
    }
}

/// Derivatives in arc length of `(t, E, mu)` at `(s, y)` on leg `leg`, and the choice made.
fn rates(
    m: &Mission,
    policy: Policy,
    leg: usize,
    s: f64,
    y: &State,
) -> Result<Result<([f64; 3], Choice), NoHeadway>, PlanError> {
    let extremal = matches!(policy, Policy::Extremal { .. });
    let (comps, r) = if extremal {
        m.current.components_with_rate(&m.path, leg, s, y.t)?
    } else {
        (
            m.current.components(&m.path, leg, s, y.t)?,
            PathComponents::default(),
        )
    };
    let ch = match choose(m, policy, y.mu, comps) {
        Ok(c) => c,
        Err(e) => return Ok(Err(e)),
    };
    let dt = 1.0 / ch.g;
    let de = -ch.p / ch.g;
    let dmu = if extremal {
        let root = (ch.u * ch.u - comps.cross_mps * comps.cross_mps)
            .max(1e-300)
            .sqrt();
        let dg_dt = r.along_mps - comps.cross_mps / root * r.cross_mps;
        (ch.p + y.mu) * dg_dt / (ch.g * ch.g)
    } else {
        0.0
    };
    Ok(Ok(([dt, de, dmu], ch)))
}

/// One RK4 step of length `h` from `y` at `s`; `Ok(None)` if headway is lost inside it.
fn rk4(
    m: &Mission,
    policy: Policy,
    leg: usize,
    s: f64,
    y: &State,
    h: f64,
) -> Result<Option<(State, Choice)>, PlanError> {
    let add = |y: &State, k: &[f64; 3], f: f64| State {
        s: y.s,
        t: y.t + k[0] * f,
        e: y.e + k[1] * f,
        mu: y.mu + k[2] * f,
    };
    let Ok((k1, _)) = rates(m, policy, leg, s, y)? else {
        return Ok(None);
    };
    let Ok((k2, ch_mid)) = rates(m, policy, leg, s + 0.5 * h, &add(y, &k1, 0.5 * h))? else {
        return Ok(None);
    };
    let Ok((k3, _)) = rates(m, policy, leg, s + 0.5 * h, &add(y, &k2, 0.5 * h))? else {
        return Ok(None);
    };
    let Ok((k4, _)) = rates(m, policy, leg, s + h, &add(y, &k3, h))? else {
        return Ok(None);
    };
    let k: [f64; 3] = std::array::from_fn(|i| (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]) / 6.0);
    let mut next = add(y, &k, h);
    next.s = s + h;
    Ok(Some((next, ch_mid)))
}

fn run_integrated(
    m: &Mission,
    policy: Policy,
    opt: &Options,
    st: &mut State,
    log: &mut Log,
) -> Result<StopReason, PlanError> {
    let path = &m.path;
    let l = path.length_m();
    let events = m.current.space_events(path);
    let mut next_ev = 0usize;
    loop {
        if st.s >= l {
            return Ok(StopReason::EndOfPath);
        }
        let leg = path.leg_at(st.s);
        let comps = m.current.components(path, leg, st.s, st.t)?;
        let Ok(ch0) = choose(m, policy, st.mu, comps) else {
            return Ok(StopReason::NoHeadway);
        };
        let s_next = next_event(&events, &mut next_ev, st.s, l);
        let mut h = opt
            .step_m
            .min(ch0.g * opt.max_step_s)
            .min(s_next - st.s)
            .max(1e-9);
        // Shorten the step while it takes much longer in time than `max_step_s` (the ground
        // speed may fall inside it).
        let full = loop {
            let r = rk4(m, policy, leg, st.s, st, h)?;
            match &r {
                Some((n, _)) if n.t - st.t > 2.0 * opt.max_step_s && h > 1e-6 => h *= 0.5,
                _ => break r,
            }
        };
        // A step is good if the battery lasts and headway remains at its end.
        let good = |r: &Option<(State, Choice)>| -> Result<bool, PlanError> {
            let Some((n, _)) = r else { return Ok(false) };
            if !(n.e > m.final_energy_j && n.t.is_finite()) {
                return Ok(false);
            }
            let c = m.current.components(path, leg, n.s, n.t)?;
            Ok(choose(m, policy, n.mu, c).is_ok())
        };
        let (next, ch, stop) = if good(&full)? {
            let (n, c) = full.unwrap();
            (n, c, None)
        } else {
            // The battery or headway ends inside the step: bisect for where.
            let battery = full.as_ref().is_some_and(|(n, _)| n.e <= m.final_energy_j);
            let (mut lo, mut hi) = (0.0, h);
            let mut best: Option<(State, Choice)> = None;
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let r = rk4(m, policy, leg, st.s, st, mid)?;
                if good(&r)? {
                    lo = mid;
                    best = r;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-9 * (1.0 + st.s) {
                    break;
                }
            }
            let reason = if battery {
                StopReason::Battery
            } else {
                StopReason::NoHeadway
            };
            let (mut n, c) = best.unwrap_or((*st, ch0));
            if battery {
                n.e = m.final_energy_j;
            }
            (n, c, Some(reason))
        };
        let (s0, t0, e0) = (st.s, st.t, st.e);
        *st = next;
        if st.s > s0 {
            // The segment's power is the mean battery power over the step.
            let mean = Choice {
                p: if st.t > t0 {
                    (e0 - st.e) / (st.t - t0)
                } else {
                    ch.p
                },
                ..ch
            };
            log.push(t0, st.t, s0, st.s, mean, st.e);
        }
        if let Some(r) = stop {
            return Ok(r);
        }
        if st.s >= l {
            return Ok(StopReason::EndOfPath);
        }
        if (st.s - s_next).abs() <= 1e-9 * (1.0 + s_next) {
            st.s = s_next;
            let before = m.current.components(path, leg, st.s, st.t)?;
            let after_c = m.current.components(path, path.leg_at(st.s), st.s, st.t)?;
            if changed(before, after_c) && !pay_transient(m, st, log, st.t) {
                return Ok(StopReason::Battery);
            }
        }
    }
}
