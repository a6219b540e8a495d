//! Ensemble members tabulated where the planner samples them: along the straight legs of the
//! path, over the mission's span of time.
//!
//! A [`Perturbed`] member costs a sine and a cosine per Fourier mode (64 of them) at every
//! sample, and the planner samples it tens of thousands of times per plan. Along a leg
//! `p = a + d x` the perturbation is a smooth function `f(x, t)` of arc length and time, so it
//! is tabulated once on a grid of nodes holding `f`, `df/dx`, `df/dt` and `d2f/dx dt` (the
//! field's own analytic values, one sine and cosine per mode and node) and read back by
//! bicubic Hermite interpolation: a few dozen multiplications instead of 64 sines.
//!
//! **Error bound.** Cubic Hermite interpolation on an interval of length `h` is within
//! `h^4 / 384 max|f''''|` of the function (de Boor, *A Practical Guide to Splines*, 2001,
//! ch. II). The tensor product `I = I_x I_t` satisfies `f - I f = (f - I_x f) + I_x (f - I_t f)`
//! and `|I_x g| <= max|g| + (h_x / 4) max|g_x|`, so
//! `|f - I f| <= h_x^4 M_x / 384 + h_t^4 (M_t + h_x M_xt / 4) / 384`, with `M_x`, `M_t`, `M_xt`
//! bounds on `|d4f/dx4|`, `|d4f/dt4|`, `|d5f/dx dt4|` summed over the modes
//! (`|beta_k|^4`, `|w_k|^4`, `|beta_k| |w_k|^4` times the amplitude, `beta_k = k_k . d`). The
//! spacings are chosen so that each half is at most half the tolerance
//! ([`DEFAULT_TOLERANCE_MPS`], 1e-6 m/s: five orders below a forecast's error, and far below
//! what moves a plan past its audit's 1e-3).
//!
//! A sample off every tabulated leg (the 6-DOF simulation's cross-track excursions, a geodesic
//! path), outside the tabulated time, or with a motion across its leg is evaluated exactly, so
//! the table changes how fast an answer comes, never whether it is right. Members tabulated
//! together share one grid (the finest any of them needs), so their mean is a table too.

use super::perturbed::Perturbed;
use super::{CurrentError, CurrentField, CurrentSample};
use crate::Vector3;
use std::sync::Arc;

/// The interpolation error the grid is chosen for (m/s, each component).
pub const DEFAULT_TOLERANCE_MPS: f64 = 1e-6;

/// Nodes (in all, over the members tabulated together) above which no table is made: 2^24
/// nodes of 64 bytes, 1 GiB. Beyond it the members are sampled exactly.
pub const MAX_NODES: usize = 1 << 24;

/// `[f, df/dx, df/dt, d2f/dx dt]` of each horizontal component (north, east) at a node.
type Node = [[f64; 4]; 2];

/// One straight leg's grid: `a + d x` for `0 <= x <= len_m`, `nx` intervals.
#[derive(Clone, Debug, PartialEq)]
struct Line {
    a: Vector3,
    d: Vector3,
    len_m: f64,
    nx: usize,
    hx_m: f64,
}

/// The grid members tabulated together share: the legs, and `nt` intervals of time from `t0_s`.
#[derive(Debug, PartialEq)]
struct Grid {
    lines: Vec<Line>,
    t0_s: f64,
    t1_s: f64,
    nt: usize,
    ht_s: f64,
    tolerance_mps: f64,
}

impl Grid {
    /// The grid for the legs through `points` over `[t0_s, t1_s]`, fine enough for every one
    /// of `members` to be within `tolerance_mps`.
    fn for_members(
        members: &[&Perturbed],
        points: &[Vector3],
        t0_s: f64,
        t1_s: f64,
        tolerance_mps: f64,
    ) -> Self {
        let mut lines = Vec::new();
        let mut time_bound = 0.0f64;
        for w in points.windows(2) {
            let len_m = (w[1] - w[0]).norm();
            if len_m.is_nan() || len_m <= 1e-9 {
                continue;
            }
            let d = (w[1] - w[0]) / len_m;
            let mut b = [0.0f64; 3];
            for m in members {
                let mb = m.fourth_derivative_bounds(&d);
                for (o, v) in b.iter_mut().zip(mb) {
                    *o = o.max(v);
                }
            }
            // h_x^4 M_x / 384 <= tol / 2.
            let hx = spacing(b[0], tolerance_mps, len_m);
            let nx = ((len_m / hx).ceil() as usize).max(1);
            let hx_m = len_m / nx as f64;
            time_bound = time_bound.max(b[1] + 0.25 * hx_m * b[2]);
            lines.push(Line {
                a: w[0],
                d,
                len_m,
                nx,
                hx_m,
            });
        }
        let span = (t1_s - t0_s).max(0.0);
        let width = if span > 0.0 { span } else { 1.0 };
        let ht = spacing(time_bound, tolerance_mps, width);
        let nt = ((width / ht).ceil() as usize).max(1);
        Self {
            lines,
            t0_s,
            t1_s: t0_s + span,
            nt,
            ht_s: width / nt as f64,
            tolerance_mps,
        }
    }

    fn nodes(&self) -> usize {
        self.lines.iter().map(|l| l.nx + 1).sum::<usize>() * (self.nt + 1)
    }

    /// The leg `p` lies on (the first, in path order) and its arc length there.
    #[inline]
    fn locate(&self, p: &Vector3) -> Option<(usize, f64)> {
        for (k, l) in self.lines.iter().enumerate() {
            let q = p - l.a;
            let x = q.dot(&l.d);
            let eps = 1e-6 * (1.0 + l.len_m);
            if x >= -eps && x <= l.len_m + eps && (q - l.d * x).norm_squared() <= eps * eps {
                return Some((k, x.clamp(0.0, l.len_m)));
            }
        }
        None
    }
}

/// The spacing `h` with `h^4 bound / 384 <= tolerance / 2`, at most `longest`.
fn spacing(bound: f64, tolerance: f64, longest: f64) -> f64 {
    if bound > 0.0 {
        (192.0 * tolerance / bound).powf(0.25).min(longest)
    } else {
        longest
    }
}

/// Cubic Hermite basis at `u` in `[0, 1]`: `[h00, h01, h10, h11]` (value at 0, at 1, slope at
/// 0, at 1) and their derivatives in `u`.
#[inline]
fn hermite(u: f64) -> ([f64; 4], [f64; 4]) {
    let (u2, u3) = (u * u, u * u * u);
    (
        [
            2.0 * u3 - 3.0 * u2 + 1.0,
            3.0 * u2 - 2.0 * u3,
            u3 - 2.0 * u2 + u,
            u3 - u2,
        ],
        [
            6.0 * u2 - 6.0 * u,
            6.0 * u - 6.0 * u2,
            3.0 * u2 - 4.0 * u + 1.0,
            3.0 * u2 - 2.0 * u,
        ],
    )
}

/// A [`Perturbed`] member with its perturbation tabulated along the legs of a path (see the
/// module's documentation); samples elsewhere are the member's exact values.
#[derive(Clone)]
pub struct Tabulated {
    exact: Perturbed,
    grid: Arc<Grid>,
    /// Per leg, node `(i, j)` (arc length, time) at `j * (nx + 1) + i`.
    nodes: Vec<Vec<Node>>,
}

impl Tabulated {
    /// `members` tabulated along the legs through `points` over field times `[t0_s, t1_s]`,
    /// on one grid within `tolerance_mps` for every member, the members on every core; `None`
    /// when the tables would exceed [`MAX_NODES`] (or there is nothing to tabulate).
    pub fn ensemble(
        members: &[&Perturbed],
        points: &[Vector3],
        t0_s: f64,
        t1_s: f64,
        tolerance_mps: f64,
    ) -> Option<Vec<Tabulated>> {
        use rayon::prelude::*;
        let valid = t0_s.is_finite() && t1_s.is_finite() && t1_s >= t0_s && tolerance_mps > 0.0;
        if members.is_empty() || !valid {
            return None;
        }
        let grid = Grid::for_members(members, points, t0_s, t1_s, tolerance_mps);
        if grid.lines.is_empty() || grid.nodes().checked_mul(members.len())? > MAX_NODES {
            return None;
        }
        let grid = Arc::new(grid);
        Some(
            members
                .par_iter()
                .map(|m| Tabulated {
                    exact: (*m).clone(),
                    nodes: grid
                        .lines
                        .iter()
                        .map(|l| {
                            let mut v = Vec::with_capacity((l.nx + 1) * (grid.nt + 1));
                            for j in 0..=grid.nt {
                                let t = grid.t0_s + j as f64 * grid.ht_s;
                                for i in 0..=l.nx {
                                    v.push(m.on_line(&l.a, &l.d, i as f64 * l.hx_m, t));
                                }
                            }
                            v
                        })
                        .collect(),
                    grid: grid.clone(),
                })
                .collect(),
        )
    }

    /// The mean of members tabulated together (one grid, one forecast): the mean member
    /// ([`Perturbed::mean_of`]) with the members' node values averaged, which is its table
    /// (interpolation is linear in the node values); `None` for members of different grids or
    /// forecasts.
    pub fn mean(members: &[&Tabulated]) -> Option<Tabulated> {
        let first = members.first()?;
        if !members.iter().all(|m| Arc::ptr_eq(&m.grid, &first.grid)) {
            return None;
        }
        let exact: Vec<&Perturbed> = members.iter().map(|m| &m.exact).collect();
        let exact = Perturbed::mean_of(&exact)?;
        let n = members.len() as f64;
        let mut nodes = first.nodes.clone();
        for (k, line) in nodes.iter_mut().enumerate() {
            for (i, node) in line.iter_mut().enumerate() {
                for (c, comp) in node.iter_mut().enumerate() {
                    for (q, v) in comp.iter_mut().enumerate() {
                        *v = members.iter().map(|m| m.nodes[k][i][c][q]).sum::<f64>() / n;
                    }
                }
            }
        }
        Some(Tabulated {
            exact,
            grid: first.grid.clone(),
            nodes,
        })
    }

    /// The member sampled exactly.
    pub fn exact(&self) -> &Perturbed {
        &self.exact
    }

    /// The interpolation error the table was made for (m/s, each component).
    pub fn tolerance_mps(&self) -> f64 {
        self.grid.tolerance_mps
    }

    /// Nodes per member (over every leg and time).
    pub fn node_count(&self) -> usize {
        self.grid.nodes()
    }

    /// The perturbation on leg `k` at arc length `x`, time `t` (inside the grid): each
    /// component's value, `d/dt` and (when `with_dx`) `d/dx` (else 0).
    #[inline]
    fn interpolate(&self, k: usize, x_m: f64, t_s: f64, with_dx: bool) -> [[f64; 3]; 2] {
        let g = &*self.grid;
        let l = &g.lines[k];
        // Both are >= 0 here, so truncation is the floor (and no call to libm's).
        let fx = (x_m / l.hx_m).max(0.0);
        let i = (fx as usize).min(l.nx - 1);
        let ft = ((t_s - g.t0_s) / g.ht_s).max(0.0);
        let j = (ft as usize).min(g.nt - 1);
        let (bu, du) = hermite(fx - i as f64);
        let (bv, dv) = hermite(ft - j as f64);
        let row = l.nx + 1;
        let data = &self.nodes[k];
        // Interpolate in time at the cell's four x-nodes first (value and slope in x, and
        // their time derivatives), then in x.
        let mut out = [[0.0; 3]; 2];
        for a in 0..2 {
            let n0 = &data[j * row + i + a];
            let n1 = &data[(j + 1) * row + i + a];
            let (w0, w1, s0, s1) = (bv[0], bv[1], bv[2] * g.ht_s, bv[3] * g.ht_s);
            let (dw0, dw1, ds0, ds1) = (dv[0] / g.ht_s, dv[1] / g.ht_s, dv[2], dv[3]);
            let (ux, uxs) = (bu[a], bu[2 + a] * l.hx_m);
            for c in 0..2 {
                let (p, q) = (&n0[c], &n1[c]);
                // f and f_x at (x_{i+a}, t), and their time derivatives.
                let f = w0 * p[0] + w1 * q[0] + s0 * p[2] + s1 * q[2];
                let fxx = w0 * p[1] + w1 * q[1] + s0 * p[3] + s1 * q[3];
                let ft = dw0 * p[0] + dw1 * q[0] + ds0 * p[2] + ds1 * q[2];
                let fxt = dw0 * p[1] + dw1 * q[1] + ds0 * p[3] + ds1 * q[3];
                let o = &mut out[c];
                o[0] += ux * f + uxs * fxx;
                o[1] += ux * ft + uxs * fxt;
                if with_dx {
                    o[2] += du[a] / l.hx_m * f + du[2 + a] * fxx;
                }
            }
        }
        out
    }
}

impl CurrentField for Tabulated {
    fn sample(&self, p: &Vector3, t: f64, m: &Vector3) -> Result<CurrentSample, CurrentError> {
        let g = &*self.grid;
        if t >= g.t0_s && t <= g.t1_s {
            if let Some((k, x)) = g.locate(p) {
                let d = &g.lines[k].d;
                let along = m.dot(d);
                // The table knows the derivative along its leg only.
                if (m - d * along).norm_squared() <= 1e-18 * (1.0 + m.norm_squared()) {
                    let mut s = self.exact.base().sample(p, t, m)?;
                    let f = self.interpolate(k, x, t, along != 0.0);
                    s.velocity_ned_mps += Vector3::new(f[0][0], f[1][0], 0.0);
                    s.rate_ned_mps2 +=
                        Vector3::new(f[0][1] + along * f[0][2], f[1][1] + along * f[1][2], 0.0);
                    return Ok(s);
                }
            }
        }
        self.exact.sample(p, t, m)
    }

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }

    fn has_time_derivative(&self) -> bool {
        self.exact.has_time_derivative()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::perturbed::Perturbation;
    use crate::current::Uniform;

    fn members(n: u64, std_mps: f64) -> Vec<Perturbed> {
        let base: Arc<dyn CurrentField> = Arc::new(Uniform::new(Vector3::new(0.1, -0.05, 0.0)));
        let p = Perturbation {
            std_mps,
            length_m: 5000.0,
            time_s: 21_600.0,
            seed: 11,
        };
        (0..n)
            .map(|k| Perturbed::new(base.clone(), &p, k))
            .collect()
    }

    fn points() -> Vec<Vector3> {
        vec![
            Vector3::new(0.0, 0.0, 5.0),
            Vector3::new(12_000.0, 3_000.0, 5.0),
            Vector3::new(12_000.0, 3_000.0, 5.0), // a repeated point: no leg
            Vector3::new(-2_000.0, 9_000.0, 40.0),
        ]
    }

    /// On the legs the table is within its tolerance of the exact member, value and rate (the
    /// rate to the interpolant's derivative accuracy); off them it is the exact member.
    #[test]
    fn within_tolerance_on_the_legs_and_exact_elsewhere() {
        let ms = members(4, 0.08);
        let refs: Vec<&Perturbed> = ms.iter().collect();
        let pts = points();
        let tabs = Tabulated::ensemble(&refs, &pts, 1000.0, 90_000.0, DEFAULT_TOLERANCE_MPS)
            .expect("small enough");
        let mut worst = 0.0f64;
        let mut worst_rate = 0.0f64;
        for (m, tab) in ms.iter().zip(&tabs) {
            for k in 0..997 {
                let leg = k % 2;
                let (a, b) = if leg == 0 {
                    (pts[0], pts[1])
                } else {
                    (pts[2], pts[3])
                };
                let x = (k as f64 * 0.618_033_988_7).fract();
                let p = a + (b - a) * x;
                let t = 1000.0 + 89_000.0 * (k as f64 * 0.414_213_562_3).fract();
                let motion = (b - a).normalize() * 0.9;
                for mo in [Vector3::zeros(), motion] {
                    let e = m.sample(&p, t, &mo).unwrap();
                    let g = tab.sample(&p, t, &mo).unwrap();
                    worst = worst.max((e.velocity_ned_mps - g.velocity_ned_mps).amax());
                    worst_rate = worst_rate.max((e.rate_ned_mps2 - g.rate_ned_mps2).amax());
                }
            }
            // Off the legs, outside the time, across the leg: exactly the member.
            let p = Vector3::new(500.0, 900.0, 5.0);
            assert_eq!(
                m.sample(&p, 5e3, &Vector3::zeros()),
                tab.sample(&p, 5e3, &Vector3::zeros())
            );
            let on = pts[0] + (pts[1] - pts[0]) * 0.3;
            assert_eq!(
                m.sample(&on, 1e6, &Vector3::zeros()),
                tab.sample(&on, 1e6, &Vector3::zeros())
            );
            let across = Vector3::new(0.0, 0.0, 1.0);
            assert_eq!(m.sample(&on, 5e3, &across), tab.sample(&on, 5e3, &across));
        }
        assert!(worst <= DEFAULT_TOLERANCE_MPS, "worst {worst:e}");
        assert!(worst > 0.0, "the table is an approximation, not the member");
        // The rate is the interpolant's derivative: O(h^3), 1e-8 m/s^2 is far below any
        // current's real rate of change uncertainty.
        assert!(worst_rate <= 1e-8, "worst rate {worst_rate:e}");
    }

    /// The mean of tabulated members is the tabulated mean of the members, and the exact mean
    /// is the members' average.
    #[test]
    fn the_mean_of_tables_is_the_table_of_the_mean() {
        let ms = members(7, 0.05);
        let refs: Vec<&Perturbed> = ms.iter().collect();
        let pts = points();
        let tabs = Tabulated::ensemble(&refs, &pts, 0.0, 50_000.0, DEFAULT_TOLERANCE_MPS).unwrap();
        let trefs: Vec<&Tabulated> = tabs.iter().collect();
        let mean = Tabulated::mean(&trefs).unwrap();
        for k in 0..200 {
            let x = (k as f64 * 0.618_033_988_7).fract();
            let p = pts[0] + (pts[1] - pts[0]) * x;
            let off = p + Vector3::new(3.0, 0.0, 0.0);
            let t = 50_000.0 * (k as f64 * 0.414_213_562_3).fract();
            for q in [p, off] {
                let avg = ms
                    .iter()
                    .map(|m| m.sample(&q, t, &Vector3::zeros()).unwrap().velocity_ned_mps)
                    .sum::<Vector3>()
                    / 7.0;
                let got = mean
                    .sample(&q, t, &Vector3::zeros())
                    .unwrap()
                    .velocity_ned_mps;
                assert!(
                    (avg - got).amax() <= DEFAULT_TOLERANCE_MPS,
                    "{k}: {avg} {got}"
                );
            }
        }
        // Members of two tabulations do not share a grid.
        let other = Tabulated::ensemble(&refs[..1], &pts, 0.0, 50_000.0, 1e-3).unwrap();
        assert!(Tabulated::mean(&[&tabs[0], &other[0]]).is_none());
    }

    /// Too many nodes: no table.
    #[test]
    fn no_table_beyond_the_node_budget() {
        let ms = members(2, 0.05);
        let refs: Vec<&Perturbed> = ms.iter().collect();
        let far = [Vector3::zeros(), Vector3::new(5.0e7, 0.0, 0.0)];
        assert!(Tabulated::ensemble(&refs, &far, 0.0, 1.0e9, 1e-9).is_none());
    }
}
