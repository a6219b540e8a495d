//! Currents on a curvilinear grid: velocity at the nodes of a grid whose latitude and
//! longitude are 2-D arrays (ROMS and CROCO's rho points, a polar-stereographic or rotated
//! model grid), on fixed depth levels or on terrain-following levels whose depth varies from
//! column to column and in time (ROMS s-coordinates, `z = f(s, C(s), h, zeta)`).
//!
//! A position is found in its cell by a spatial index (a uniform grid of buckets over the
//! cells' latitude/longitude boxes), then in the cell by inverting its bilinear map
//! `P(a, b) = P00 + a (P10 - P00) + b (P01 - P00) + a b (P11 - P10 - P01 + P00)` by Newton's
//! method (index space: `a` along the grid's `i`, `b` along `j`). In each of the cell's four
//! columns the current is interpolated linearly in depth (above the top level, the top
//! level's; below the deepest level, the deepest level's down to the sea floor of that
//! column, then refused), then bilinearly in `(a, b)`, and linearly in time. The velocities
//! are east/north (a loader rotates grid-relative components by the grid's angle first). A
//! corner with weight is masked (NaN) or a point outside every cell: an error naming it.
//!
//! The rate along the motion, `d v/dt + (grad v) p_dot`, uses the same interpolant's
//! derivatives: in time, in depth, and in `(a, b)` mapped to north and east metres through
//! the inverse of the cell map's Jacobian.

use super::grid::{iso_from_unix, Axis, GridError, LocalTangentPlane};
use super::{CurrentError, CurrentField, CurrentSample};
use crate::Vector3;

/// ROMS's vertical coordinate transform (`Vtransform`), from the s-coordinate to the height
/// above the mean surface (Shchepetkin and McWilliams 2005; the ROMS wiki's "Vertical S-coordinate").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RomsTransform {
    /// Vtransform 1: `z0 = hc s + (h - hc) C(s)`, `z = z0 + zeta (1 + z0 / h)`.
    One,
    /// Vtransform 2: `z0 = (hc s + h C(s)) / (hc + h)`, `z = zeta + (zeta + h) z0`.
    Two,
}

impl RomsTransform {
    /// The height `z` (m, up, 0 at the mean surface) of the s-level `s` (in [-1, 0]) with
    /// stretching `cs` = C(s), critical depth `hc_m`, water depth `h_m` and free surface
    /// `zeta_m`.
    ///
    /// ```
    /// use auv_core::current::curvilinear::RomsTransform;
    /// // The bottom level lies on the sea floor, the top one on the free surface, either way.
    /// for t in [RomsTransform::One, RomsTransform::Two] {
    ///     assert!((t.height_m(-1.0, -1.0, 10.0, 100.0, 0.5) + 100.0).abs() < 1e-9);
    ///     assert!((t.height_m(0.0, 0.0, 10.0, 100.0, 0.5) - 0.5).abs() < 1e-9);
    /// }
    /// ```
    pub fn height_m(self, s: f64, cs: f64, hc_m: f64, h_m: f64, zeta_m: f64) -> f64 {
        match self {
            Self::One => {
                let z0 = hc_m * s + (h_m - hc_m) * cs;
                z0 + zeta_m * (1.0 + z0 / h_m)
            }
            Self::Two => {
                let z0 = (hc_m * s + h_m * cs) / (hc_m + h_m);
                zeta_m + (zeta_m + h_m) * z0
            }
        }
    }
}

/// How the levels of a curvilinear grid lie in depth.
#[derive(Clone, Debug, PartialEq)]
pub enum Levels {
    /// The same depths (m, positive down, increasing) in every column, at every time.
    Fixed(Axis),
    /// Depths per time, level and node (m, positive down; `[time][level][j][i]`, increasing
    /// with the level in every column), and the sea floor's depth per node (`[j][i]`, m).
    Columns {
        /// Number of levels.
        levels: usize,
        /// The levels' depths.
        depth_m: Vec<f64>,
        /// The sea floor.
        floor_m: Vec<f64>,
    },
}

/// A spatial index over the cells: buckets on a uniform latitude/longitude grid, each with
/// the cells whose box meets it (in a fixed order: the search is deterministic).
#[derive(Clone, Debug, PartialEq)]
struct Buckets {
    lat0: f64,
    lon0: f64,
    per_lat: f64,
    per_lon: f64,
    rows: usize,
    cols: usize,
    starts: Vec<u32>,
    cells: Vec<u32>,
    /// Each cell's box `[lat_min, lat_max, lon_min, lon_max]`, to pass over the cells of a
    /// bucket that cannot hold the point before solving for its position in them.
    boxes: Vec<[f64; 4]>,
}

/// A current on a curvilinear grid of `ny x nx` nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvilinearGrid {
    ny: usize,
    nx: usize,
    lat_deg: Vec<f64>,
    lon_deg: Vec<f64>,
    /// Times (s, mission time).
    pub time: Axis,
    levels: Levels,
    /// `[north, east, 0]` per `[time][level][j][i]` (NaN where masked).
    data: Vec<Vector3>,
    buckets: Buckets,
    /// The NED frame's origin.
    pub plane: LocalTangentPlane,
    start_unix_s: Option<f64>,
}

/// `x` (deg) in `[-180, 180)`.
fn wrap180(x: f64) -> f64 {
    (x + 180.0).rem_euclid(360.0) - 180.0
}

/// The cell coordinates `(a, b)` of `(x, y)` in the quadrilateral `p` (corners `00, 10, 01,
/// 11`, as `(x, y)`), and the map's Jacobian there `[[dx/da, dx/db], [dy/da, dy/db]]`;
/// `None` if Newton's method does not converge (a degenerate cell).
#[allow(clippy::type_complexity)]
fn invert_bilinear(p: &[[f64; 2]; 4], x: f64, y: f64) -> Option<((f64, f64), [[f64; 2]; 2])> {
    let [p00, p10, p01, p11] = *p;
    let e = [p10[0] - p00[0], p10[1] - p00[1]];
    let f = [p01[0] - p00[0], p01[1] - p00[1]];
    let g = [
        p11[0] - p10[0] - p01[0] + p00[0],
        p11[1] - p10[1] - p01[1] + p00[1],
    ];
    let (mut a, mut b) = (0.5, 0.5);
    // Quadratic convergence down to the rounding of the coordinates (about 1e-12 of a cell
    // for a cell of 0.01 deg at longitude 120): stop when a step is below 1e-10 of a cell.
    for _ in 0..16 {
        let rx = p00[0] + a * e[0] + b * f[0] + a * b * g[0] - x;
        let ry = p00[1] + a * e[1] + b * f[1] + a * b * g[1] - y;
        let j = [
            [e[0] + b * g[0], f[0] + a * g[0]],
            [e[1] + b * g[1], f[1] + a * g[1]],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let da = (rx * j[1][1] - ry * j[0][1]) / det;
        let db = (ry * j[0][0] - rx * j[1][0]) / det;
        a -= da;
        b -= db;
        if da.abs() < 1e-10 && db.abs() < 1e-10 {
            let j = [
                [e[0] + b * g[0], f[0] + a * g[0]],
                [e[1] + b * g[1], f[1] + a * g[1]],
            ];
            return Some(((a, b), j));
        }
    }
    None
}

impl CurvilinearGrid {
    /// A grid of nodes at latitudes and longitudes `lat_deg`, `lon_deg` (`[j][i]`, `ny x nx`,
    /// both at least 2), over `time`, on `levels`, with eastward and northward velocity (m/s,
    /// `[time][level][j][i]`, NaN where masked). Longitudes are taken continuous from the first
    /// node (a grid must not span more than 180 deg of longitude from it).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ny: usize,
        nx: usize,
        lat_deg: Vec<f64>,
        lon_deg: Vec<f64>,
        time: Axis,
        levels: Levels,
        east: Vec<f64>,
        north: Vec<f64>,
        plane: LocalTangentPlane,
    ) -> Result<Self, GridError> {
        if ny < 2 || nx < 2 {
            return Err(GridError::Axis(
                "curvilinear grid (needs 2 x 2 nodes at least)",
            ));
        }
        let nodes = ny * nx;
        for (name, v) in [("latitude", &lat_deg), ("longitude", &lon_deg)] {
            if v.len() != nodes {
                return Err(GridError::Size(name, nodes, v.len()));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(GridError::Axis(name));
            }
        }
        let nk = match &levels {
            Levels::Fixed(a) => a.values().len(),
            Levels::Columns {
                levels,
                depth_m,
                floor_m,
            } => {
                let want = time.values().len() * levels * nodes;
                if depth_m.len() != want {
                    return Err(GridError::Size("level depths", want, depth_m.len()));
                }
                if floor_m.len() != nodes {
                    return Err(GridError::Size("sea floor", nodes, floor_m.len()));
                }
                *levels
            }
        };
        let n = time.values().len() * nk * nodes;
        for (name, v) in [("east", &east), ("north", &north)] {
            if v.len() != n {
                return Err(GridError::Size(name, n, v.len()));
            }
        }
        let ref_lon = lon_deg[0];
        let lon_deg: Vec<f64> = lon_deg
            .iter()
            .map(|l| ref_lon + wrap180(l - ref_lon))
            .collect();
        let data = (0..n)
            .map(|k| Vector3::new(north[k], east[k], 0.0))
            .collect();
        let buckets = Self::index(ny, nx, &lat_deg, &lon_deg);
        Ok(Self {
            ny,
            nx,
            lat_deg,
            lon_deg,
            time,
            levels,
            data,
            buckets,
            plane,
            start_unix_s: None,
        })
    }

    /// The buckets: about one per cell, on the grid's latitude/longitude box.
    fn index(ny: usize, nx: usize, lat: &[f64], lon: &[f64]) -> Buckets {
        let (mut la0, mut la1, mut lo0, mut lo1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for k in 0..ny * nx {
            la0 = la0.min(lat[k]);
            la1 = la1.max(lat[k]);
            lo0 = lo0.min(lon[k]);
            lo1 = lo1.max(lon[k]);
        }
        let (rows, cols) = (ny.max(2) - 1, nx.max(2) - 1);
        let per_lat = rows as f64 / (la1 - la0).max(1e-12);
        let per_lon = cols as f64 / (lo1 - lo0).max(1e-12);
        let bucket = |la: f64, lo: f64| {
            (
                (((la - la0) * per_lat) as usize).min(rows - 1),
                (((lo - lo0) * per_lon) as usize).min(cols - 1),
            )
        };
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); rows * cols];
        let mut boxes = Vec::with_capacity((ny - 1) * (nx - 1));
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let ks = [
                    j * nx + i,
                    j * nx + i + 1,
                    (j + 1) * nx + i,
                    (j + 1) * nx + i + 1,
                ];
                let (mut a0, mut a1, mut o0, mut o1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
                for k in ks {
                    a0 = a0.min(lat[k]);
                    a1 = a1.max(lat[k]);
                    o0 = o0.min(lon[k]);
                    o1 = o1.max(lon[k]);
                }
                boxes.push([a0, a1, o0, o1]);
                let ((r0, c0), (r1, c1)) = (bucket(a0, o0), bucket(a1, o1));
                for row in lists.chunks_mut(cols).take(r1 + 1).skip(r0) {
                    for list in row.iter_mut().take(c1 + 1).skip(c0) {
                        list.push((j * (nx - 1) + i) as u32);
                    }
                }
            }
        }
        let mut starts = Vec::with_capacity(lists.len() + 1);
        let mut cells = Vec::new();
        starts.push(0);
        for l in &lists {
            cells.extend_from_slice(l);
            starts.push(cells.len() as u32);
        }
        Buckets {
            lat0: la0,
            lon0: lo0,
            per_lat,
            per_lon,
            rows,
            cols,
            starts,
            cells,
            boxes,
        }
    }

    /// The same grid, told the mission start (seconds since 1970-01-01 UTC, Gregorian): times
    /// in its messages are then dates.
    pub fn with_mission_start_unix(mut self, start_unix_s: f64) -> Self {
        self.start_unix_s = Some(start_unix_s);
        self
    }

    /// Nodes per row and column: `(ny, nx)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.ny, self.nx)
    }

    /// Fraction of the values that are masked.
    pub fn masked_fraction(&self) -> f64 {
        super::grid::masked_fraction(&self.data)
    }

    /// Grids of the same nodes and levels, each a span of time, joined along time (a forecast
    /// delivered one file per day); a time present in two is kept once (the earlier's).
    pub fn join_in_time(parts: Vec<CurvilinearGrid>) -> Result<CurvilinearGrid, GridError> {
        let mut it = parts.into_iter();
        let Some(mut out) = it.next() else {
            return Err(GridError::Axis("time"));
        };
        for (k, p) in it.enumerate() {
            let k = k + 1;
            if p.lat_deg != out.lat_deg || p.lon_deg != out.lon_deg {
                return Err(GridError::Mismatch(k, 0, "different nodes".into()));
            }
            let nodes = out.ny * out.nx;
            let (nk, fixed) = match (&out.levels, &p.levels) {
                (Levels::Fixed(a), Levels::Fixed(b)) if a == b => (a.values().len(), true),
                (
                    Levels::Columns {
                        levels: a,
                        floor_m: fa,
                        ..
                    },
                    Levels::Columns {
                        levels: b,
                        floor_m: fb,
                        ..
                    },
                ) if a == b && fa == fb => (*a, false),
                _ => return Err(GridError::Mismatch(k, 0, "different levels".into())),
            };
            let per_time = nk * nodes;
            let mut times = out.time.values().to_vec();
            for i in super::grid::appended_times(&out.time, &p.time, k)? {
                times.push(p.time.values()[i]);
                out.data
                    .extend_from_slice(&p.data[i * per_time..(i + 1) * per_time]);
                if !fixed {
                    if let (
                        Levels::Columns { depth_m: d, .. },
                        Levels::Columns { depth_m: dp, .. },
                    ) = (&mut out.levels, &p.levels)
                    {
                        d.extend_from_slice(&dp[i * per_time..(i + 1) * per_time]);
                    }
                }
            }
            out.time = Axis::new("time", times)?;
        }
        Ok(out)
    }

    /// The cell holding `(lat, lon)` and the position in it: `(j, i, a, b, jacobian)` with the
    /// Jacobian of `(lon, lat)` in `(a, b)`.
    #[allow(clippy::type_complexity)]
    fn locate(&self, lat: f64, lon: f64) -> Option<(usize, usize, f64, f64, [[f64; 2]; 2])> {
        let b = &self.buckets;
        let r = (lat - b.lat0) * b.per_lat;
        let c = (lon - b.lon0) * b.per_lon;
        let tol = 1e-9;
        if !(r >= -tol && r <= b.rows as f64 + tol && c >= -tol && c <= b.cols as f64 + tol) {
            return None;
        }
        let (r, c) = (
            (r.max(0.0) as usize).min(b.rows - 1),
            (c.max(0.0) as usize).min(b.cols - 1),
        );
        let k = r * b.cols + c;
        let nx = self.nx;
        for &cell in &b.cells[b.starts[k] as usize..b.starts[k + 1] as usize] {
            let bx = &b.boxes[cell as usize];
            let m = 1e-9 * (bx[1] - bx[0] + bx[3] - bx[2]);
            if lat < bx[0] - m || lat > bx[1] + m || lon < bx[2] - m || lon > bx[3] + m {
                continue;
            }
            let (j, i) = (cell as usize / (nx - 1), cell as usize % (nx - 1));
            let node = |jj: usize, ii: usize| {
                let q = jj * nx + ii;
                [self.lon_deg[q], self.lat_deg[q]]
            };
            let quad = [
                node(j, i),
                node(j, i + 1),
                node(j + 1, i),
                node(j + 1, i + 1),
            ];
            if let Some(((a, bb), jac)) = invert_bilinear(&quad, lon, lat) {
                let e = 1e-10;
                if a >= -e && a <= 1.0 + e && bb >= -e && bb <= 1.0 + e {
                    return Some((j, i, a.clamp(0.0, 1.0), bb.clamp(0.0, 1.0), jac));
                }
            }
        }
        None
    }

    /// Depth of level `k` in column `q` at time index `it` (m).
    #[inline]
    fn level_depth(&self, it: usize, k: usize, q: usize) -> f64 {
        match &self.levels {
            Levels::Fixed(a) => a.values()[k],
            Levels::Columns {
                levels, depth_m, ..
            } => depth_m[(it * levels + k) * self.ny * self.nx + q],
        }
    }

    /// The value and its depth slope in column `q` (node index) at time index `it`, depth `z`:
    /// `Err(reason)` below the column's floor or deepest level.
    #[inline]
    fn column(&self, it: usize, q: usize, z: f64) -> Result<(Vector3, Vector3), &'static str> {
        let nodes = self.ny * self.nx;
        let nk = match &self.levels {
            Levels::Fixed(a) => a.values().len(),
            Levels::Columns { levels, .. } => *levels,
        };
        let v = |k: usize| self.data[(it * nk + k) * nodes + q];
        let depth = |k: usize| self.level_depth(it, k, q);
        if nk == 1 || z <= depth(0) {
            return Ok((v(0), Vector3::zeros()));
        }
        if z > depth(nk - 1) {
            return match &self.levels {
                Levels::Columns { floor_m, .. } if z <= floor_m[q] => {
                    Ok((v(nk - 1), Vector3::zeros()))
                }
                Levels::Columns { .. } => Err("below the sea floor"),
                Levels::Fixed(_) => Err("below the deepest level"),
            };
        }
        // The level above: the last whose depth is at most z.
        let (mut lo, mut hi) = (0usize, nk - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if depth(mid) <= z {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (d0, d1) = (depth(lo), depth(hi));
        let w = (z - d0) / (d1 - d0);
        let (a, b) = (v(lo), v(hi));
        Ok((a + (b - a) * w, (b - a) / (d1 - d0)))
    }

    fn no_data(&self, p: &Vector3, t: f64, lat: f64, lon: f64, reason: &str) -> CurrentError {
        let when = match self.start_unix_s {
            Some(s0) => iso_from_unix(s0 + t),
            None => format!("t = {t:.1} s"),
        };
        CurrentError::NoData {
            x_m: p.x,
            y_m: p.y,
            z_m: p.z,
            t_s: t,
            reason: format!(
                "at {lat:.5} N, {:.5} E, {:.1} m deep, {when}: {reason}",
                wrap180(lon),
                p.z
            ),
        }
    }
}

impl CurrentField for CurvilinearGrid {
    fn sample(
        &self,
        p: &Vector3,
        t_s: f64,
        motion: &Vector3,
    ) -> Result<CurrentSample, CurrentError> {
        let (lat, lon) = self.plane.to_geo(p.x, p.y);
        let lon = self.lon_deg[0] + wrap180(lon - self.lon_deg[0]);
        let Some((it, wt)) = self.time.locate(t_s) else {
            let v = self.time.values();
            let show = |x: f64| match self.start_unix_s {
                Some(s0) => iso_from_unix(s0 + x),
                None => format!("{x:.1} s"),
            };
            return Err(self.no_data(
                p,
                t_s,
                lat,
                lon,
                &format!(
                    "time outside the data ({} to {})",
                    show(v[0]),
                    show(v[v.len() - 1])
                ),
            ));
        };
        let Some((j, i, a, b, jac)) = self.locate(lat, lon) else {
            return Err(self.no_data(p, t_s, lat, lon, "outside the grid"));
        };
        let nx = self.nx;
        let q = [
            j * nx + i,
            j * nx + i + 1,
            (j + 1) * nx + i,
            (j + 1) * nx + i + 1,
        ];
        let w = [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b];
        let nt = self.time.values().len();
        let times: &[(usize, f64)] = if nt > 1 {
            &[(it, 1.0 - wt), (it + 1, wt)]
        } else {
            &[(it, 1.0)]
        };
        let (mut value, mut d_z, mut d_a, mut d_b) = (
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        let mut at_time = [Vector3::zeros(); 2];
        for (n, &(ti, tw)) in times.iter().enumerate() {
            let mut c = [Vector3::zeros(); 4];
            let mut dz = [Vector3::zeros(); 4];
            let mut missing = [false; 4];
            for k in 0..4 {
                match self.column(ti, q[k], p.z) {
                    Ok((v, s))
                        if !(v.x.is_nan() || v.y.is_nan() || s.x.is_nan() || s.y.is_nan()) =>
                    {
                        c[k] = v;
                        dz[k] = s;
                    }
                    // A weightless corner (the point on a cell edge) does not count: it may
                    // be land, or shallower than the point.
                    _ if w[k] == 0.0 => missing[k] = true,
                    Ok(_) => {
                        return Err(self.no_data(
                            p,
                            t_s,
                            lat,
                            lon,
                            "on land or where the data are missing (masked cell)",
                        ))
                    }
                    Err(why) => return Err(self.no_data(p, t_s, lat, lon, why)),
                }
            }
            // A missing corner takes its neighbour's value across the edge with weight, so
            // the slope across that edge is zero.
            for k in 0..4 {
                if missing[k] {
                    let flip_a = k ^ 1;
                    let flip_b = k ^ 2;
                    let from = if w[flip_a] > 0.0 || !missing[flip_a] {
                        flip_a
                    } else {
                        flip_b
                    };
                    let from = if missing[from] { k ^ 3 } else { from };
                    c[k] = c[from];
                    dz[k] = dz[from];
                }
            }
            let v_t = c[0] * w[0] + c[1] * w[1] + c[2] * w[2] + c[3] * w[3];
            at_time[n] = v_t;
            value += v_t * tw;
            d_z += (dz[0] * w[0] + dz[1] * w[1] + dz[2] * w[2] + dz[3] * w[3]) * tw;
            d_a += ((c[1] - c[0]) * (1.0 - b) + (c[3] - c[2]) * b) * tw;
            d_b += ((c[2] - c[0]) * (1.0 - a) + (c[3] - c[1]) * a) * tw;
        }
        let d_t = if nt > 1 {
            (at_time[1] - at_time[0]) / self.time.span(it)
        } else {
            Vector3::zeros()
        };
        // (a, b) -> (north, east) metres: the Jacobian of (lon, lat) scaled to metres.
        let (m_lat, m_lon) = self.plane.metres_per_degree();
        let (e_a, e_b) = (jac[0][0] * m_lon, jac[0][1] * m_lon);
        let (n_a, n_b) = (jac[1][0] * m_lat, jac[1][1] * m_lat);
        let det = n_a * e_b - n_b * e_a;
        // Motion in (a, b): solve [n_a n_b; e_a e_b] [da; db] = [north; east].
        let (da, db) = if det != 0.0 {
            (
                (motion.x * e_b - motion.y * n_b) / det,
                (motion.y * n_a - motion.x * e_a) / det,
            )
        } else {
            (0.0, 0.0)
        };
        let rate = d_t + d_a * da + d_b * db + d_z * motion.z;
        Ok(CurrentSample {
            velocity_ned_mps: value,
            rate_ned_mps2: rate,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid rotated by 30 deg in a local plane, with levels in depth, and a linear field:
    /// interpolation reproduces it, its rate matches a finite difference, outside and below
    /// are refused.
    fn rotated() -> (CurvilinearGrid, impl Fn(f64, f64, f64, f64) -> (f64, f64)) {
        let plane = LocalTangentPlane::new(36.0, -122.0);
        let (ny, nx) = (6, 8);
        let th = 30f64.to_radians();
        let (mut lat, mut lon) = (Vec::new(), Vec::new());
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (i as f64 * 2000.0, j as f64 * 1500.0);
                let east = x * th.cos() - y * th.sin();
                let north = x * th.sin() + y * th.cos();
                let (la, lo) = plane.to_geo(north, east);
                lat.push(la);
                lon.push(lo);
            }
        }
        let f = |t: f64, z: f64, la: f64, lo: f64| {
            (
                0.1 + 0.01 * t / 3600.0 + 0.002 * z + 0.5 * (la - 36.0) - 0.3 * (lo + 122.0),
                -0.05 - 0.004 * z + 0.2 * (la - 36.0) + 0.4 * (lo + 122.0),
            )
        };
        let times = vec![0.0, 3600.0, 7200.0];
        let z = vec![0.0, 20.0, 60.0];
        let (mut e, mut n) = (Vec::new(), Vec::new());
        for &t in &times {
            for &d in &z {
                for k in 0..ny * nx {
                    let (u, v) = f(t, d, lat[k], lon[k]);
                    e.push(u);
                    n.push(v);
                }
            }
        }
        let g = CurvilinearGrid::new(
            ny,
            nx,
            lat,
            lon,
            Axis::new("time", times).unwrap(),
            Levels::Fixed(Axis::new("depth", z).unwrap()),
            e,
            n,
            plane,
        )
        .unwrap();
        (g, f)
    }

    #[test]
    fn a_linear_field_on_a_rotated_grid_is_reproduced_with_its_rate() {
        let (g, f) = rotated();
        let m = Vector3::new(0.4, -0.2, 0.05);
        for &(north, east, z, t) in &[
            (3000.0, 2000.0, 5.0, 100.0),
            (6000.0, -1000.0, 30.0, 5000.0),
            (4500.0, 6000.0, 59.0, 7100.0),
        ] {
            let p = Vector3::new(north, east, z);
            let s = g.sample(&p, t, &m).unwrap();
            let (la, lo) = g.plane.to_geo(north, east);
            let (u, v) = f(t, z, la, lo);
            assert!((s.velocity_ned_mps.y - u).abs() < 1e-9, "{s:?} vs {u}");
            assert!((s.velocity_ned_mps.x - v).abs() < 1e-9, "{s:?} vs {v}");
            let h = 0.5;
            let a = g.sample(&(p + m * h), t + h, &m).unwrap().velocity_ned_mps;
            let b = g.sample(&(p - m * h), t - h, &m).unwrap().velocity_ned_mps;
            let fd = (a - b) / (2.0 * h);
            assert!(
                (s.rate_ned_mps2 - fd).norm() < 1e-8,
                "{} vs {fd}",
                s.rate_ned_mps2
            );
        }
        let far = g
            .sample(&Vector3::new(-5000.0, 0.0, 5.0), 10.0, &m)
            .unwrap_err();
        assert!(far.to_string().contains("outside the grid"), "{far}");
        let deep = g
            .sample(&Vector3::new(3000.0, 2000.0, 61.0), 10.0, &m)
            .unwrap_err();
        assert!(
            deep.to_string().contains("below the deepest level"),
            "{deep}"
        );
        let late = g
            .sample(&Vector3::new(3000.0, 2000.0, 5.0), 8000.0, &m)
            .unwrap_err();
        assert!(late.to_string().contains("time outside"), "{late}");
    }

    #[test]
    fn every_point_of_every_cell_is_found_and_bilinear_inversion_is_exact() {
        let (g, _) = rotated();
        let (ny, nx) = g.shape();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                for (a, b) in [(0.0, 0.0), (0.3, 0.7), (1.0, 0.5), (0.99, 0.01)] {
                    let q =
                        |jj: usize, ii: usize| (g.lat_deg[jj * nx + ii], g.lon_deg[jj * nx + ii]);
                    let (p00, p10, p01, p11) = (q(j, i), q(j, i + 1), q(j + 1, i), q(j + 1, i + 1));
                    let lat = p00.0 * (1.0 - a) * (1.0 - b)
                        + p10.0 * a * (1.0 - b)
                        + p01.0 * (1.0 - a) * b
                        + p11.0 * a * b;
                    let lon = p00.1 * (1.0 - a) * (1.0 - b)
                        + p10.1 * a * (1.0 - b)
                        + p01.1 * (1.0 - a) * b
                        + p11.1 * a * b;
                    let (jj, ii, aa, bb, _) = g.locate(lat, lon).expect("found");
                    // The same point of the grid (on a shared edge, the neighbour's coordinates).
                    let (x0, y0) = (i as f64 + a, j as f64 + b);
                    let (x1, y1) = (ii as f64 + aa, jj as f64 + bb);
                    assert!(
                        (x0 - x1).abs() < 1e-9 && (y0 - y1).abs() < 1e-9,
                        "{j} {i} {a} {b}"
                    );
                }
            }
        }
    }
}
