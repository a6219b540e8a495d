//! The audit of a plan: an independent re-evaluation of the schedule a planner returns.
//!
//! A plan is a list of segments, each a water speed held over a time interval. The audit flies
//! that schedule again with a different integration than the planners use: it marches in
//! *time* (the planners work in arc length or event to event), holding each segment's water
//! speed `u`, with the current sampled directly from its field at the position reached
//! (`v_c(p(s), t)` split along and across the path's tangent) and the power curve evaluated
//! directly. The position obeys `ds/dt = w + sqrt(u^2 - w_perp^2)` (the crab angle that keeps
//! the vehicle on the path), integrated by RK4 in steps of at most [`MAX_STEP_S`], with every
//! abrupt change of the current (a corner, the end of a stretch, a reversal in time) located
//! exactly and its transient energy `Delta E_trans` (eq. 22) paid there; the battery falls by
//! `(P(u) + alpha_b) dt` (the corrected eq. 10-14).
//!
//! The audit's discrepancies with the plan (position at the end of each segment, time, battery
//! energy) are what a plan reports as its `range_error_m` and `energy_error_j`; a plan whose
//! discrepancies exceed [`RELATIVE_TOLERANCE`] of its range or of the usable energy is refined
//! or refused, never printed (see [`super::optimal::plan`]).

use super::along::CurrentKind;
use super::best_speed::PathComponents;
use super::{Mission, Outcome};
use crate::current::CurrentError;
use crate::integrate::{rk4_step, Scalar, StepError};
use crate::numeric::{illinois, Probe};
use crate::Vector3;

/// Longest audit step in time (s) for currents that change continuously (an hour where they
/// are constant between events, which RK4 integrates exactly).
pub const MAX_STEP_S: f64 = 20.0;

/// A plan passes its audit when its discrepancies are within this fraction of its range (or
/// 1 m) and of the usable energy.
pub const RELATIVE_TOLERANCE: f64 = 1e-3;

/// What the audit found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Audit {
    /// Distance along the path the audited schedule reaches (m).
    pub range_m: f64,
    /// Energy the audited schedule uses, `E_0 - E_b` at its end (J).
    pub energy_used_j: f64,
    /// Largest discrepancy of position at a segment's end or at the stop (m).
    pub range_error_m: f64,
    /// Largest discrepancy of battery energy at a segment's end or at the stop (J).
    pub energy_error_j: f64,
    /// Discrepancy of the mission time: gaps between segments and the stop (s).
    pub time_error_s: f64,
    /// Time the schedule holds a water speed slower than the cross-path current, so that the
    /// vehicle cannot stay on the path (s); zero for any honest plan.
    pub off_path_s: f64,
    /// Transients the audited schedule meets.
    pub transients: usize,
}

impl Audit {
    /// Whether the plan is reproduced within `tol` (a fraction, [`RELATIVE_TOLERANCE`] by
    /// default) of its range, time and usable energy, meeting the same transients.
    pub fn passes(&self, m: &Mission, o: &Outcome, tol: f64) -> bool {
        self.range_error_m <= tol * o.range_m.max(1.0)
            && self.energy_error_j <= tol * m.budget_j().max(1.0)
            && self.time_error_s <= tol * o.endurance_s.max(1.0)
            && self.off_path_s <= tol * o.endurance_s.max(1.0)
            && self.transients == o.transients
            && self.range_error_m.is_finite()
            && self.energy_error_j.is_finite()
    }
}

/// The current as the audit samples it: by position in NED from the field, or by arc length for
/// stretches (which are defined by distance run, not by geography).
struct Sampler<'a> {
    m: &'a Mission,
    field: Option<std::sync::Arc<dyn crate::current::CurrentField>>,
}

impl Sampler<'_> {
    /// The water velocity at arc length `s` on leg `leg`, position `p` there.
    fn velocity(&self, p: &Vector3, s_m: f64, t_s: f64) -> Result<Vector3, CurrentError> {
        match (&self.m.current.kind, &self.field) {
            (CurrentKind::Stretches(st), _) => Ok(st
                .iter()
                .find(|x| s_m >= x.from_m && s_m < x.to_m)
                .map_or(Vector3::zeros(), |x| x.velocity_ned_mps)),
            (_, Some(f)) => Ok(f.sample(p, t_s, &Vector3::zeros())?.velocity_ned_mps),
            (_, None) => unreachable!("a field for every kind but stretches"),
        }
    }

    fn components(&self, leg: usize, s_m: f64, t_s: f64) -> Result<PathComponents, CurrentError> {
        // Position and direction from one evaluation of the path (a geodesic's is not free).
        let (p, tan) = self.m.path.frame_at(leg, s_m);
        let v = self.velocity(&p, s_m, t_s)?;
        let along = v.dot(&tan);
        Ok(PathComponents {
            along_mps: along,
            cross_mps: (v - tan * along).norm(),
        })
    }
}

/// Where the audit is: position, time, battery.
#[derive(Clone, Copy, Debug)]
struct State {
    s: f64,
    t: f64,
    e: f64,
    /// Transient energy paid (J).
    paid_j: f64,
}

/// Audits `o`, a plan of mission `m` with its segments recorded.
///
/// ```
/// use auv_core::plan::along::{CurrentKind, PathCurrent};
/// use auv_core::plan::audit::{audit, RELATIVE_TOLERANCE};
/// use auv_core::plan::path::Path;
/// use auv_core::plan::power::Cubic;
/// use auv_core::plan::propagate::{run, Options, Policy};
/// use auv_core::plan::Mission;
/// use auv_core::Vector3;
/// use std::sync::Arc;
///
/// let m = Mission {
///     path: Path::straight(10_000.0)?,
///     current: PathCurrent::new(CurrentKind::Uniform(Vector3::new(-0.3, 0.1, 0.0))),
///     power: Arc::new(Cubic { hotel_w: 20.0, coefficient: 24.0, max_speed_mps: 2.0 }),
///     leakage_w: 0.5,
///     initial_energy_j: 1e6,
///     final_energy_j: 1e5,
///     transient_j: 0.0,
/// };
/// let o = run(&m, Policy::Constant(0.9), &Options::default())?;
/// let a = audit(&m, &o)?;
/// assert!(a.passes(&m, &o, RELATIVE_TOLERANCE));
/// assert!((a.range_m - o.range_m).abs() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn audit(m: &Mission, o: &Outcome) -> Result<Audit, CurrentError> {
    let sampler = Sampler {
        m,
        field: match m.current.kind {
            CurrentKind::Stretches(_) => None,
            _ => Some(m.current.field(&m.path)),
        },
    };
    let path = &m.path;
    let l = path.length_m();
    let mut events: Vec<f64> = m.current.space_events(path);
    events.push(l);
    let leak = m.leakage_w;
    let mut a = Audit::default();
    let mut st = State {
        s: 0.0,
        t: 0.0,
        e: m.initial_energy_j,
        paid_j: 0.0,
    };
    let mut exhausted = false;
    // The last change in time met (each is met once).
    let mut last_event: Option<f64> = None;
    // Transients paid so far, by the plan and by the audit: segment by segment the energy
    // spent sailing is compared, since the audit may meet an event a hair before or after a
    // segment's end; the totals are compared at the stop.
    let mut plan_paid_j = 0.0;
    for seg in &o.segments {
        plan_paid_j += seg.transient_j;
        a.time_error_s = a.time_error_s.max((seg.start_s - st.t).abs());
        st.t = seg.start_s;
        let u = seg.water_speed_mps;
        let p = m.power.power_w(u) + leak;
        while st.t < seg.end_s && !exhausted {
            let t_end = m
                .current
                .next_time_event(st.t)
                .map_or(seg.end_s, |te| te.min(seg.end_s));
            exhausted = fly(&sampler, &events, u, p, t_end, &mut st, &mut a)?;
            if !exhausted && st.t >= t_end && t_end < seg.end_s && last_event != Some(t_end) {
                // A change of the current in time, inside the segment.
                last_event = Some(t_end);
                exhausted = time_event(&sampler, &events, &mut st, &mut a)?;
            }
        }
        // Arriving at the end of the path and a change in time at the same instant (to
        // rounding): the mission is over, as for the planners.
        let arrived = st.s >= l - 1e-9 * (1.0 + l);
        if !exhausted && !arrived && seg.end_s > seg.start_s {
            // A change in time exactly at the segment's end.
            let eps = 1e-9 * (1.0 + seg.end_s.abs());
            if let Some(te) = m
                .current
                .next_time_event(seg.end_s - eps)
                .filter(|te| (te - seg.end_s).abs() <= eps && last_event != Some(*te))
            {
                last_event = Some(te);
                st.t = seg.end_s;
                exhausted = time_event(&sampler, &events, &mut st, &mut a)?;
            }
        }
        a.range_error_m = a.range_error_m.max((st.s - seg.end_m).abs());
        let sailing = (st.e + st.paid_j) - (seg.energy_end_j + plan_paid_j);
        a.energy_error_j = a.energy_error_j.max(sailing.abs());
    }
    a.time_error_s = a.time_error_s.max((st.t - o.endurance_s).abs());
    a.range_m = st.s;
    a.energy_used_j = m.initial_energy_j - st.e;
    a.range_error_m = a.range_error_m.max((st.s - o.range_m).abs());
    a.energy_error_j = a
        .energy_error_j
        .max((a.energy_used_j - o.energy_used_j).abs());
    Ok(a)
}

/// The interval between space events that holds `s` (at an event, the one after it).
fn region(events: &[f64], s: f64) -> (f64, f64) {
    let i = events.partition_point(|&e| e <= s);
    let a = if i == 0 { 0.0 } else { events[i - 1] };
    let b = events.get(i).copied().unwrap_or(f64::INFINITY);
    (a, b)
}

/// Nudged into the open interval `(a, b)` so that a position at a boundary samples the
/// interval's own current.
#[inline]
fn inside(s: f64, a: f64, b: f64) -> f64 {
    let eps = 1e-9 * (1.0 + s.abs());
    if b - a <= 2.0 * eps {
        return 0.5 * (a + b);
    }
    s.clamp(a + eps, b - eps)
}

/// Ground speed at water speed `u` and whether `u` keeps the vehicle on the path.
#[inline]
fn ground(c: PathComponents, u: f64) -> (f64, bool) {
    let q = u * u - c.cross_mps * c.cross_mps;
    (c.along_mps + q.max(0.0).sqrt(), q >= -1e-12)
}

/// Pays the transient if the current differs on the two sides of an event; `true` when the
/// battery is exhausted by it.
fn pay(
    m: &Mission,
    before: PathComponents,
    after: PathComponents,
    st: &mut State,
    a: &mut Audit,
) -> bool {
    if !super::propagate::changed(before, after) || m.transient_j <= 0.0 {
        return false;
    }
    if st.e - m.final_energy_j <= 1e-9 * m.budget_j() {
        return true;
    }
    a.transients += 1;
    let paid = m.transient_j.min(st.e - m.final_energy_j);
    st.e -= paid;
    st.paid_j += paid;
    st.e <= m.final_energy_j
}

fn time_event(
    sm: &Sampler<'_>,
    events: &[f64],
    st: &mut State,
    a: &mut Audit,
) -> Result<bool, CurrentError> {
    let (ra, rb) = region(events, st.s);
    let sx = inside(st.s, ra, rb);
    let leg = sm.m.path.leg_at(sx);
    let dt = 1e-9 * (1.0 + st.t.abs());
    let before = sm.components(leg, sx, st.t - dt)?;
    let after = sm.components(leg, sx, st.t + dt)?;
    Ok(pay(sm.m, before, after, st, a))
}

/// Flies water speed `u` (battery power `p`) from `st` until `t_end`, the end of the path, or
/// the reserve; `true` when the battery is exhausted.
fn fly(
    sm: &Sampler<'_>,
    events: &[f64],
    u: f64,
    p: f64,
    t_end: f64,
    st: &mut State,
    a: &mut Audit,
) -> Result<bool, CurrentError> {
    let m = sm.m;
    let l = m.path.length_m();
    // Time events split the interval before this call, so the clock is sampled inside it.
    let (t_lo, t_hi) = (st.t, t_end);
    let clamp_t = |t: f64| {
        let eps = 1e-9 * (1.0 + t.abs());
        if t_hi - t_lo > 2.0 * eps {
            t.clamp(t_lo + eps, t_hi - eps)
        } else {
            0.5 * (t_lo + t_hi)
        }
    };
    while st.t < t_end {
        if st.s >= l {
            // The path is done; the rest of the interval is not sailed.
            st.t = t_end;
            break;
        }
        let (ra, rb) = region(events, st.s);
        let leg = m.path.leg_at(inside(st.s, ra, rb));
        // Ground speed at the segment's water speed, the current sampled in this interval;
        // whether a stage could hold the path is noted on the side.
        let on_path = std::cell::Cell::new(true);
        let rate = Scalar(|t: f64, s: f64| -> Result<f64, CurrentError> {
            let (g, ok) = ground(sm.components(leg, inside(s, ra, rb), clamp_t(t))?, u);
            on_path.set(on_path.get() && ok);
            Ok(g)
        });
        // Where the current is constant between events the motion is exact at any step.
        let max_step = if m.piecewise_constant() {
            3600.0
        } else {
            MAX_STEP_S
        };
        let last = t_end - st.t <= max_step;
        let h = if last { t_end - st.t } else { max_step };
        let step = |h: f64| -> Result<(f64, bool), CurrentError> {
            on_path.set(true);
            let mut x = nalgebra::SVector::<f64, 1>::new(st.s);
            match rk4_step(&rate, st.t, &mut x, h) {
                Ok(()) => Ok((x[0], on_path.get())),
                Err(StepError::Model { source, .. }) => Err(source),
                // A non-finite position: not a position, and never on the path.
                Err(StepError::NonFinite { .. }) => Ok((f64::INFINITY, false)),
            }
        };
        let (s_new, on_path) = step(h)?;
        let boundary = rb.min(l);
        if s_new < boundary - 1e-9 * (1.0 + boundary) {
            if !on_path {
                a.off_path_s += h;
            }
            // Never back across the event just passed: a segment's last instants after an
            // event met a hair early (to rounding) are held there, not drifted back.
            st.s = s_new.max(ra);
            st.t = if last { t_end } else { st.t + h };
            st.e -= p * h;
            continue;
        }
        // The step reaches the next event: find when, by regula falsi (Illinois) on the
        // distance to it, bracketed.
        let bracket = illinois(
            (0.0, h),
            (st.s - boundary, s_new - boundary),
            100,
            1e-12 * (1.0 + st.t),
            |c| {
                let f = step(c)?.0 - boundary;
                Ok::<_, CurrentError>(Some(Probe {
                    below: f < 0.0,
                    f,
                    done: f.abs() <= 1e-10 * (1.0 + boundary),
                }))
            },
        )?;
        // The step that lands on the event: the probe that was there, else the upper end.
        let tau = bracket.landed.unwrap_or(bracket.hi);
        if !on_path {
            a.off_path_s += tau;
        }
        st.t += tau;
        st.e -= p * tau;
        st.s = boundary;
        if st.s >= l {
            st.t = st.t.min(t_end);
            break;
        }
        // Across the event: the current on both sides, at the same time (inside this
        // interval of time: a change in time at the same instant is met on its own).
        let tc = clamp_t(st.t);
        let before = sm.components(leg, inside(boundary, ra, rb), tc)?;
        let (na, nb) = region(events, boundary);
        let after = sm.components(
            m.path.leg_at(inside(boundary, na, nb)),
            inside(boundary, na, nb),
            tc,
        )?;
        if pay(m, before, after, st, a) {
            return Ok(true);
        }
    }
    Ok(false)
}
