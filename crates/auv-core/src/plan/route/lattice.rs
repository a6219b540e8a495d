//! The search's lattice: the area searched around the straight line, the nodes in it, and
//! a found path simplified to its turning points.

use super::*;

/// The corners `(north, east)` (m) of the box the search covers for a route from `from` to
/// `to` (within `region` when given): what a current's data must cover. Refused like
/// [`route`] refuses them: points that coincide, a grid above `settings.max_nodes`.
pub fn search_area(
    from_ned_m: [f64; 2],
    to_ned_m: [f64; 2],
    region: Option<Region>,
    settings: &RouteSettings,
) -> Result<[[f64; 2]; 4], RouteError> {
    let dist = (to_ned_m[0] - from_ned_m[0]).hypot(to_ned_m[1] - from_ned_m[1]);
    if dist.is_nan() || dist < 1.0 {
        return Err(RouteError::SamePoint(dist));
    }
    let l = lattice(
        from_ned_m,
        to_ned_m,
        region,
        settings,
        dist,
        settings.max_nodes,
    )?;
    let (i1, j1) = (l.i0 + l.ni - 1, l.j0 + l.nj - 1);
    Ok([
        l.position(l.i0, l.j0),
        l.position(l.i0, j1),
        l.position(i1, l.j0),
        l.position(i1, j1),
    ])
}

/// The search grid: aligned with the straight line, covering the margin and the region.
pub(super) fn lattice(
    a: [f64; 2],
    b: [f64; 2],
    region: Option<Region>,
    settings: &RouteSettings,
    dist: f64,
    max_nodes: usize,
) -> Result<search::Lattice, RouteError> {
    let n = settings.search_cells.clamp(1, 4096) as i32;
    let h = dist / n as f64;
    let ea = [(b[0] - a[0]) / dist, (b[1] - a[1]) / dist];
    let eb = [-ea[1], ea[0]];
    let m = (settings.margin.clamp(0.0, 4.0) * n as f64).ceil() as i32;
    let (mut i_lo, mut i_hi, mut j_lo, mut j_hi) = (-m, n + m, -m, m);
    if let Some(r) = region {
        // The lattice covers the region (nodes outside it are closed); the margin does not
        // reach beyond it.
        let corners = [
            [r.min_ned_m[0], r.min_ned_m[1]],
            [r.min_ned_m[0], r.max_ned_m[1]],
            [r.max_ned_m[0], r.min_ned_m[1]],
            [r.max_ned_m[0], r.max_ned_m[1]],
        ];
        let (mut ci0, mut ci1, mut cj0, mut cj1) = (0, n, 0, 0);
        for c in corners {
            let d = [c[0] - a[0], c[1] - a[1]];
            let (ci, cj) = (
                (d[0] * ea[0] + d[1] * ea[1]) / h,
                (d[0] * eb[0] + d[1] * eb[1]) / h,
            );
            ci0 = ci0.min(ci.floor() as i32);
            ci1 = ci1.max(ci.ceil() as i32);
            cj0 = cj0.min(cj.floor() as i32);
            cj1 = cj1.max(cj.ceil() as i32);
        }
        (i_lo, i_hi, j_lo, j_hi) = (ci0, ci1, cj0, cj1);
    }
    let (ni, nj) = ((i_hi - i_lo + 1) as usize, (j_hi - j_lo + 1) as usize);
    let nodes = ni.saturating_mul(nj);
    if nodes > max_nodes {
        return Err(RouteError::TooLarge {
            nodes,
            max: max_nodes,
        });
    }
    Ok(search::Lattice {
        origin: a,
        ea,
        eb,
        h_m: h,
        cells: n,
        i0: i_lo,
        ni: ni as i32,
        j0: j_lo,
        nj: nj as i32,
    })
}

/// Douglas-Peucker: the fewest waypoints of `p` within `tol_m` of it.
pub(super) fn simplify(p: &[[f64; 2]], tol_m: f64) -> Vec<[f64; 2]> {
    fn rec(p: &[[f64; 2]], i: usize, j: usize, tol: f64, keep: &mut [bool]) {
        if j <= i + 1 {
            return;
        }
        let (a, b) = (p[i], p[j]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let l = d[0].hypot(d[1]);
        let (mut far, mut at) = (0.0, i);
        for (k, q) in p.iter().enumerate().take(j).skip(i + 1) {
            let e = if l > 0.0 {
                ((q[0] - a[0]) * d[1] - (q[1] - a[1]) * d[0]).abs() / l
            } else {
                (q[0] - a[0]).hypot(q[1] - a[1])
            };
            if e > far {
                far = e;
                at = k;
            }
        }
        if far > tol {
            keep[at] = true;
            rec(p, i, at, tol, keep);
            rec(p, at, j, tol, keep);
        }
    }
    let n = p.len();
    if n <= 2 {
        return p.to_vec();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    rec(p, 0, n - 1, tol_m, &mut keep);
    p.iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(q, _)| *q)
        .collect()
}
