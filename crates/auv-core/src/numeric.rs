//! Root finding shared across the crate, allocation-free: regula falsi in its Illinois form
//! (the retained end's value halved when the same end is kept twice), which keeps the bracket
//! and converges superlinearly, for the propagator and the audit (where a step meets an event
//! or the reserve); Newton's method kept inside a shrinking bracket, for the best speed in a
//! current; and bisection on a monotone predicate, plain ([`bisect`]: the battery's state of
//! charge, the jump of the value of time, the paper's power estimator) or fallible and
//! observed ([`try_bisect`]: the planner's edges between numbers of transients, the route's
//! value of time).

/// Bisection for the boundary of a monotone predicate on `[lo, hi]`: `below(x)` is true on
/// the lower side. At most `iterations` halvings, fewer once the midpoint no longer splits the
/// bracket (the result is then the same as with all of them). Returns the bracket's midpoint.
pub(crate) fn bisect(
    (mut lo, mut hi): (f64, f64),
    iterations: usize,
    mut below: impl FnMut(f64) -> bool,
) -> f64 {
    for _ in 0..iterations {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// [`bisect`] whose predicate may fail (its error ends the search and is returned) and may
/// record what it evaluates: the final bracket `(lo, hi)`, `below` true at `lo`'s side.
pub(crate) fn try_bisect<E>(
    (mut lo, mut hi): (f64, f64),
    iterations: usize,
    mut below: impl FnMut(f64) -> Result<bool, E>,
) -> Result<(f64, f64), E> {
    for _ in 0..iterations {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((lo, hi))
}

/// A root of `f` in `[lo, hi]`, `f` increasing there (`f(lo) < 0 < f(hi)`), by Newton's
/// method from `u0` kept inside the bracket: each evaluation shrinks it, and a step that would
/// leave it, or a derivative that is not positive, bisects instead. Stops at a zero (or a
/// value that is not a number), when a step moves less than `step_tol` times the point, or
/// when the bracket is narrower than `bracket_tol` times its upper end; at most `iterations`
/// evaluations. `f` gives the value and the derivative.
pub(crate) fn safeguarded_newton(
    (mut lo, mut hi): (f64, f64),
    u0: f64,
    iterations: usize,
    (step_tol, bracket_tol): (f64, f64),
    mut f: impl FnMut(f64) -> (f64, f64),
) -> f64 {
    let mut u = u0;
    for _ in 0..iterations {
        let (fu, d) = f(u);
        if fu < 0.0 {
            lo = u;
        } else if fu > 0.0 {
            hi = u;
        } else {
            return u;
        }
        let mut next = u - fu / d;
        if !(next > lo && next < hi) || d <= 0.0 {
            next = 0.5 * (lo + hi);
        }
        if (next - u).abs() <= step_tol * u.abs() || hi - lo <= bracket_tol * hi {
            return next;
        }
        u = next;
    }
    u
}

/// One evaluation inside the bracket.
pub(crate) struct Probe {
    /// Whether the point is on the lower side (replaces `lo`), else the upper (replaces `hi`).
    pub below: bool,
    /// The function's value there: negative below, non-negative above.
    pub f: f64,
    /// Whether this point is close enough to stop.
    pub done: bool,
}

/// The bracket at the end, and the point that was close enough, if one was.
pub(crate) struct Falsi {
    /// Last point below.
    pub lo: f64,
    /// Last point above.
    pub hi: f64,
    /// The probe that was `done`.
    pub landed: Option<f64>,
}

/// Illinois regula falsi on `[lo, hi]` with `f(lo) = fa < 0 <= fb = f(hi)`, at most
/// `iterations` probes, stopping when a probe is `done`, the bracket is narrower than `x_tol`,
/// or `probe` abandons (`None`).
pub(crate) fn illinois<E>(
    (mut lo, mut hi): (f64, f64),
    (mut fa, mut fb): (f64, f64),
    iterations: usize,
    x_tol: f64,
    mut probe: impl FnMut(f64) -> Result<Option<Probe>, E>,
) -> Result<Falsi, E> {
    let mut side = 0i8;
    let mut landed = None;
    for _ in 0..iterations {
        if !(fa < 0.0 && fb >= 0.0) {
            break;
        }
        let mut c = (lo * fb - hi * fa) / (fb - fa);
        if !(c > lo && c < hi) {
            c = 0.5 * (lo + hi);
            if c <= lo || c >= hi {
                break;
            }
        }
        let Some(p) = probe(c)? else { break };
        if p.below {
            (lo, fa) = (c, p.f);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (hi, fb) = (c, p.f);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if p.done {
            landed = Some(c);
            break;
        }
        if hi - lo <= x_tol {
            break;
        }
    }
    Ok(Falsi { lo, hi, landed })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_root_of_a_cubic_in_few_probes() {
        let f = |x: f64| x * x * x - 2.0;
        let mut probes = 0;
        let r = illinois((0.0, 2.0), (f(0.0), f(2.0)), 100, 0.0, |x| {
            probes += 1;
            let v = f(x);
            Ok::<_, ()>(Some(Probe {
                below: v < 0.0,
                f: v,
                done: v.abs() < 1e-12,
            }))
        })
        .unwrap();
        assert!((r.landed.unwrap() - 2f64.cbrt()).abs() < 1e-12);
        assert!(probes < 20, "{probes}");
        assert!(r.lo <= 2f64.cbrt() && r.hi >= 2f64.cbrt());
    }
}
