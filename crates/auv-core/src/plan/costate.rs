//! The co-state theory of the optimal planner (Pontryagin's minimum principle).
//!
//! With arc length `s` as the independent variable and mission time `t` as the state,
//! `dt/ds = 1/g(u; s, t)` and `dE/ds = (P(u) + alpha_b)/g`. The co-state `mu` of time (the value
//! of time, W) gives the Hamiltonian `H = (P(u) + alpha_b + mu) / g(u)`, minimized over the
//! water speed at every point: the range-optimal speed of the paper's eq. 28-31 (corrected, see
//! `docs/paper-notes.md`) with the hotel load raised by `mu`. The co-state obeys
//! `dmu/ds = -dH/dt = (P + alpha_b + mu) (dg/dt) / g^2`: constant while the current does not
//! change in time, and at an abrupt change in time it jumps so that `H` is continuous
//! ([`jump_mu`]). [`super::propagate`] integrates it; [`super::optimal`] searches its launch value.

use super::best_speed::{best_speed, PathComponents};
use super::Mission;

/// The planner's Hamiltonian `H = min_u (P(u) + alpha_b + mu) / g(u)` (J/m), or `None` without
/// headway.
pub fn hamiltonian(m: &Mission, mu: f64, c: PathComponents) -> Option<f64> {
    best_speed(m.power.as_ref(), m.leakage_w + mu, c)
        .ok()
        .map(|b| b.power_w / b.ground_speed_mps)
}

/// The value of time after an abrupt change in time of the current from `before` to `after`:
/// the Hamiltonian is continuous across it (the switching surface `t = T` does not depend on
/// `s`), and `H` increases with `mu`, so bisection finds the one solution.
pub fn jump_mu(m: &Mission, mu: f64, before: PathComponents, after: PathComponents) -> f64 {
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
    // No headway (`None`) is on the low side: `H` exists above some value of time.
    crate::numeric::bisect((lo, hi), 100, |x| h(x).is_none_or(|v| v < h0))
}
