//! The refinement: a direct method on the route as a polyline of `K` legs whose interior
//! waypoints move along the normals of the route they start from (one unknown `a_i` each),
//! to a local minimum of the cost `J = sum_j c_j(a_j, a_{j+1}, t_j)` where the leg `j` starts
//! at the time `t_j` the previous legs take to reach it.
//!
//! Each iteration is a damped Newton step. The time coupling enters through the adjoint of
//! the arrival times, `mu_K = 0`, `mu_j = dc_j/dt + mu_{j+1} (1 + dtau_j/dt)` (the co-state of
//! time along the route, `tau_j` the leg's duration), so that the gradient and the (tridiagonal)
//! Hessian are those of `phi_j = c_j + mu_{j+1} tau_j` summed over the legs; their derivatives
//! come from central differences of single legs. The step solves `(H + nu I) d = -g` (Thomas'
//! algorithm; `nu` raised until the matrix is positive definite and the step lowers `J`),
//! each waypoint moving at most 30 % of the station spacing. In a steady current this is
//! Newton's method on the discrete Zermelo problem, converging quadratically.
//!
//! The number of legs doubles from level to level (8, 16, 32, ...), each level starting from
//! the previous one's route; the change of the cost between the last two levels estimates the
//! discretization error (the polyline's error falls as `1/K^2`).

use super::cost::{LegCost, Model};
use super::Geometry;

/// One level of the refinement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    /// Legs of the route at this level.
    pub legs: usize,
    /// The cost at the end of the level (J or s, as the objective).
    pub cost: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Largest gradient component at the end, times the station spacing (the cost a waypoint
    /// could still gain by moving one spacing, to first order).
    pub gradient: f64,
    /// Whether the iteration stopped at its tolerance (rather than its iteration limit).
    pub converged: bool,
}

/// What the refinement gives.
#[derive(Clone, Debug)]
pub(crate) struct Refined {
    pub route: Vec<[f64; 2]>,
    pub cost: LegCost,
    pub levels: Vec<Level>,
    /// Steps of RK4 per leg at the last level.
    pub steps: usize,
}

/// `k` legs of equal length along the polyline `poly`.
pub(crate) fn resample(poly: &[[f64; 2]], k: usize) -> Vec<[f64; 2]> {
    let mut cum = vec![0.0];
    for w in poly.windows(2) {
        let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        cum.push(cum.last().copied().unwrap_or(0.0) + d);
    }
    let total = *cum.last().unwrap_or(&0.0);
    let mut out = Vec::with_capacity(k + 1);
    let mut leg = 0;
    for i in 0..=k {
        let s = total * i as f64 / k as f64;
        while leg + 2 < cum.len() && cum[leg + 1] < s {
            leg += 1;
        }
        let (a, b) = (poly[leg], poly[(leg + 1).min(poly.len() - 1)]);
        let span = cum[(leg + 1).min(cum.len() - 1)] - cum[leg];
        let f = if span > 0.0 {
            ((s - cum[leg]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
    }
    out[0] = poly[0];
    out[k] = poly[poly.len() - 1];
    out
}

/// The unit normals at the interior points (the perpendicular of the chord between the
/// neighbours); zero at the ends.
fn normals(p: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut n = vec![[0.0, 0.0]; p.len()];
    for i in 1..p.len().saturating_sub(1) {
        let d = [p[i + 1][0] - p[i - 1][0], p[i + 1][1] - p[i - 1][1]];
        let l = d[0].hypot(d[1]);
        if l > 0.0 {
            n[i] = [-d[1] / l, d[0] / l];
        }
    }
    n
}

/// A polyline flown: its totals, and each leg's start time and cost.
pub(crate) struct Flown {
    pub total: LegCost,
    pub starts: Vec<f64>,
    pub legs: Vec<LegCost>,
}

/// The cost model with its constraints, flown over polylines.
pub(crate) struct Flight<'a> {
    pub model: &'a Model<'a>,
    pub geo: &'a Geometry,
}

impl Flight<'_> {
    /// One leg, or `None` if it is blocked (no data, no headway, an obstacle).
    fn leg(&self, a: [f64; 2], b: [f64; 2], t: f64, steps: usize) -> Option<LegCost> {
        if !self.geo.allows_point(b) || !self.geo.allows_leg(a, b) {
            return None;
        }
        self.model.leg(a, b, t, steps).ok()
    }

    /// The whole polyline, or `None` if any leg is blocked.
    pub(crate) fn fly(&self, p: &[[f64; 2]], steps: usize) -> Option<Flown> {
        let mut total = LegCost::default();
        let mut starts = Vec::with_capacity(p.len());
        let mut legs = Vec::with_capacity(p.len());
        for w in p.windows(2) {
            starts.push(total.time_s);
            let c = self.leg(w[0], w[1], total.time_s, steps)?;
            total.cost += c.cost;
            total.time_s += c.time_s;
            total.energy_j += c.energy_j;
            legs.push(c);
        }
        Some(Flown {
            total,
            starts,
            legs,
        })
    }

    /// Refines `initial` over levels of `start_legs`, doubling up to `max_legs`, stopping
    /// early when the discretization error estimated from two levels is within `rel_tol`; `total_steps` RK4 steps over the route (at
    /// least 2 per leg).
    pub(crate) fn refine(
        &self,
        initial: &[[f64; 2]],
        start_legs: usize,
        max_legs: usize,
        total_steps: usize,
        rel_tol: f64,
    ) -> Option<Refined> {
        let mut route: Vec<[f64; 2]> = initial.to_vec();
        let mut levels: Vec<Level> = Vec::new();
        let mut best: Option<Refined> = None;
        let mut k = start_legs.max(2);
        while k <= max_legs.max(2) {
            let steps = (total_steps / k).max(2);
            let base = resample(&route, k);
            if let Some((p, level, cost)) = self.level(&base, steps) {
                // Richardson: with an error falling as 1/K^2, a third of the change between
                // two levels is what remains.
                let agree = levels.last().is_some_and(|l| {
                    (l.cost - level.cost).abs() / 3.0 <= rel_tol * level.cost.abs()
                });
                levels.push(level);
                route = p.clone();
                best = Some(Refined {
                    route: p,
                    cost,
                    levels: levels.clone(),
                    steps,
                });
                if agree && k >= 16 {
                    break;
                }
            }
            k *= 2;
        }
        best
    }

    /// Newton iterations on one level's normal offsets from `base`.
    fn level(&self, base: &[[f64; 2]], steps: usize) -> Option<(Vec<[f64; 2]>, Level, LegCost)> {
        let k = base.len() - 1;
        let n = normals(base);
        let spacing = {
            let mut l = 0.0;
            for w in base.windows(2) {
                l += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            }
            l / k as f64
        };
        let place = |a: &[f64]| -> Vec<[f64; 2]> {
            base.iter()
                .zip(&n)
                .zip(a)
                .map(|((p, nn), ai)| [p[0] + ai * nn[0], p[1] + ai * nn[1]])
                .collect()
        };
        let mut a = vec![0.0; k + 1];
        let Flown {
            total: mut cur,
            mut starts,
            mut legs,
        } = self.fly(base, steps)?;
        let delta = 1e-3 * spacing;
        let mut iterations = 0;
        let mut converged = k < 2;
        let mut gmax = 0.0;
        let mut nu = 0.0;
        let scale_j = cur.cost.abs().max(1e-300);
        // Whether the costs depend on the start time at all (a steady current: they do not,
        // and the time differences are skipped after the first iteration).
        let mut unsteady = true;
        while !converged && iterations < 60 {
            iterations += 1;
            let p = place(&a);
            // Time sensitivities of each leg, and the adjoint of the arrival times.
            let mut dc_dt = vec![0.0; k];
            let mut dtau_dt = vec![0.0; k];
            for j in (0..k).filter(|_| unsteady) {
                let dt = 1e-3 * legs[j].time_s.abs() + 1e-6;
                if let (Some(up), Some(dn)) = (
                    self.leg(p[j], p[j + 1], starts[j] + dt, steps),
                    self.leg(p[j], p[j + 1], starts[j] - dt, steps),
                ) {
                    dc_dt[j] = (up.cost - dn.cost) / (2.0 * dt);
                    dtau_dt[j] = (up.time_s - dn.time_s) / (2.0 * dt);
                }
            }
            unsteady = dc_dt.iter().chain(&dtau_dt).any(|x| *x != 0.0);
            let mut mu = vec![0.0; k + 1];
            for j in (0..k).rev() {
                mu[j] = dc_dt[j] + mu[j + 1] * (1.0 + dtau_dt[j]);
            }
            // Gradient and tridiagonal Hessian of sum_j phi_j, phi_j = c_j + mu_{j+1} tau_j.
            let mut g = vec![0.0; k + 1];
            let mut diag = vec![0.0; k + 1];
            let mut off = vec![0.0; k + 1]; // off[i] couples a_i and a_{i+1}
            let mut frozen = vec![false; k + 1];
            for j in 0..k {
                let free_a = j >= 1;
                let free_b = j < k - 1;
                let phi = |sa: f64, sb: f64| -> Option<f64> {
                    let pa = [p[j][0] + sa * n[j][0], p[j][1] + sa * n[j][1]];
                    let pb = [
                        p[j + 1][0] + sb * n[j + 1][0],
                        p[j + 1][1] + sb * n[j + 1][1],
                    ];
                    self.leg(pa, pb, starts[j], steps)
                        .map(|c| c.cost + mu[j + 1] * c.time_s)
                };
                let f00 = legs[j].cost + mu[j + 1] * legs[j].time_s;
                let d = delta;
                if free_a {
                    match (phi(d, 0.0), phi(-d, 0.0)) {
                        (Some(fp), Some(fm)) => {
                            g[j] += (fp - fm) / (2.0 * d);
                            diag[j] += (fp - 2.0 * f00 + fm) / (d * d);
                        }
                        _ => frozen[j] = true,
                    }
                }
                if free_b {
                    match (phi(0.0, d), phi(0.0, -d)) {
                        (Some(fp), Some(fm)) => {
                            g[j + 1] += (fp - fm) / (2.0 * d);
                            diag[j + 1] += (fp - 2.0 * f00 + fm) / (d * d);
                        }
                        _ => frozen[j + 1] = true,
                    }
                }
                if free_a && free_b {
                    match (phi(d, d), phi(d, -d), phi(-d, d), phi(-d, -d)) {
                        (Some(pp), Some(pm), Some(mp), Some(mm)) => {
                            off[j] += (pp - pm - mp + mm) / (4.0 * d * d);
                        }
                        _ => {
                            frozen[j] = true;
                            frozen[j + 1] = true;
                        }
                    }
                }
            }
            frozen[0] = true;
            frozen[k] = true;
            for i in 0..=k {
                if frozen[i] {
                    g[i] = 0.0;
                    diag[i] = 1.0;
                    off[i] = 0.0;
                    if i > 0 {
                        off[i - 1] = 0.0;
                    }
                }
            }
            gmax = g.iter().fold(0.0_f64, |m, x| m.max(x.abs())) * spacing;
            if gmax <= 1e-12 * scale_j {
                converged = true;
                break;
            }
            // Damped Newton step with a line search; more damping when it fails.
            let dscale = diag.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
            let mut accepted = false;
            for _ in 0..8 {
                let Some(mut step) = solve_tridiagonal(&diag, &off, &g, nu) else {
                    nu = if nu == 0.0 { 1e-6 * dscale } else { nu * 10.0 };
                    continue;
                };
                let biggest = step.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                if biggest > 0.3 * spacing {
                    let f = 0.3 * spacing / biggest;
                    step.iter_mut().for_each(|x| *x *= f);
                }
                let slope: f64 = g.iter().zip(&step).map(|(gi, si)| gi * si).sum();
                let mut alpha = 1.0;
                for _ in 0..6 {
                    let trial: Vec<f64> = a.iter().zip(&step).map(|(x, s)| x + alpha * s).collect();
                    if let Some(f) = self.fly(&place(&trial), steps) {
                        if f.total.cost < cur.cost + 1e-4 * alpha * slope.min(0.0) {
                            let gain = cur.cost - f.total.cost;
                            a = trial;
                            cur = f.total;
                            starts = f.starts;
                            legs = f.legs;
                            accepted = true;
                            if gain <= 1e-9 * scale_j {
                                converged = true;
                            }
                            break;
                        }
                    }
                    alpha *= 0.5;
                }
                if accepted {
                    nu *= 0.1;
                    if nu < 1e-12 * dscale {
                        nu = 0.0;
                    }
                    break;
                }
                nu = if nu == 0.0 { 1e-6 * dscale } else { nu * 10.0 };
            }
            if !accepted {
                // No step lowers the cost: a minimum to the precision of the differences.
                converged = true;
            }
        }
        let p = place(&a);
        Some((
            p,
            Level {
                legs: k,
                cost: cur.cost,
                iterations,
                gradient: gmax,
                converged,
            },
            cur,
        ))
    }
}

/// Solves `(T + nu I) x = -g` for the symmetric tridiagonal `T` (`diag`, `off[i]` between `i`
/// and `i + 1`) by Thomas' algorithm; `None` if a pivot is not positive (not a descent
/// direction).
fn solve_tridiagonal(diag: &[f64], off: &[f64], g: &[f64], nu: f64) -> Option<Vec<f64>> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut prev_c = 0.0;
    let mut prev_d = 0.0;
    for i in 0..n {
        let sub = if i > 0 { off[i - 1] } else { 0.0 };
        let piv = diag[i] + nu - sub * prev_c;
        if piv <= 0.0 || !piv.is_finite() {
            return None;
        }
        c[i] = if i + 1 < n { off[i] / piv } else { 0.0 };
        d[i] = (-g[i] - sub * prev_d) / piv;
        prev_c = c[i];
        prev_d = d[i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = d[i] - if i + 1 < n { c[i] * x[i + 1] } else { 0.0 };
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_keeps_the_ends_and_spaces_evenly() {
        let p = resample(&[[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]], 7);
        assert_eq!(p.len(), 8);
        assert_eq!(p[0], [0.0, 0.0]);
        assert_eq!(p[7], [3.0, 4.0]);
        assert!((p[3][0] - 3.0).abs() < 1e-12 && p[3][1].abs() < 1e-12);
    }

    #[test]
    fn thomas_solves_a_tridiagonal_system() {
        let x = solve_tridiagonal(
            &[2.0, 2.0, 2.0],
            &[-1.0, -1.0, 0.0],
            &[-1.0, 0.0, -1.0],
            0.0,
        )
        .unwrap();
        for v in x {
            assert!((v - 1.0).abs() < 1e-12);
        }
        assert!(solve_tridiagonal(&[-1.0], &[0.0], &[1.0], 0.0).is_none());
    }
}
