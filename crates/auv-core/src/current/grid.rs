//! Gridded currents: velocity on a rectilinear (time, depth, latitude, longitude) grid, as
//! ocean forecasts give it (HYCOM, Copernicus Marine, CF NetCDF, LRAUV CSV), interpolated
//! linearly in each dimension (quadrilinear), with its time derivative along the motion for
//! the dynamics' `nu_c_dot`. Missing or land cells are NaN: a position whose interpolation
//! touches one is an error naming where and when, never a silent zero; so is a time outside
//! the data or a depth below the deepest level (above the shallowest, the top level holds).
//! NED positions map to
//! latitude and longitude through a [`LocalTangentPlane`].

use super::{CurrentError, CurrentField, CurrentSample};
use crate::Vector3;

pub use super::plane::{LocalTangentPlane, WGS84_A, WGS84_F};

/// Why a grid cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridError {
    /// An axis is empty, not finite or not strictly increasing.
    #[error("axis {0}: needs at least one finite value, strictly increasing")]
    Axis(&'static str),
    /// A data array does not have the grid's size.
    #[error("{0}: expected {1} values for the grid, got {2}")]
    Size(&'static str, usize, usize),
    /// Grids joined in time disagree.
    #[error("grid {0} does not match grid {1}: {2}")]
    Mismatch(usize, usize, String),
}

/// A coordinate axis, increasing.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    values: Vec<f64>,
    /// First value and inverse step, when evenly spaced.
    uniform: Option<(f64, f64)>,
}

impl Axis {
    /// An axis of increasing `values` (one value: the field is constant along it).
    pub fn new(name: &'static str, values: Vec<f64>) -> Result<Self, GridError> {
        if values.is_empty()
            || values.iter().any(|v| !v.is_finite())
            || values.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(GridError::Axis(name));
        }
        let n = values.len();
        let uniform = (n > 1)
            .then(|| {
                let step = (values[n - 1] - values[0]) / (n - 1) as f64;
                values
                    .iter()
                    .enumerate()
                    .all(|(i, v)| {
                        (v - (values[0] + step * i as f64)).abs() <= 1e-9 * step.abs().max(1e-300)
                    })
                    .then_some((values[0], 1.0 / step))
            })
            .flatten();
        Ok(Self { values, uniform })
    }
    /// The values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// `(i, w)` with `x` between `values[i]` and `values[i + 1]` at fraction `w`; `None`
    /// outside the axis (a tolerance of 1e-9 of the span at the ends).
    #[inline]
    pub(crate) fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let v = &self.values;
        let n = v.len();
        if n == 1 {
            return Some((0, 0.0));
        }
        let tol = 1e-9 * (v[n - 1] - v[0]);
        if !(x >= v[0] - tol && x <= v[n - 1] + tol) {
            return None;
        }
        let i = match self.uniform {
            Some((x0, inv_h)) => (((x - x0) * inv_h).floor().max(0.0) as usize).min(n - 2),
            None => v.partition_point(|a| *a <= x).clamp(1, n - 1) - 1,
        };
        Some((i, ((x - v[i]) / (v[i + 1] - v[i])).clamp(0.0, 1.0)))
    }
    pub(crate) fn span(&self, i: usize) -> f64 {
        if self.values.len() == 1 {
            1.0
        } else {
            self.values[i + 1] - self.values[i]
        }
    }
}

/// A gridded current in space and time.
#[derive(Clone, Debug, PartialEq)]
pub struct GridCurrent {
    /// Times (s, mission time: the file's time minus the mission start).
    pub time: Axis,
    /// Depths (m, positive down).
    pub depth: Axis,
    /// Latitudes (deg).
    pub lat: Axis,
    /// Longitudes (deg), in the file's convention.
    pub lon: Axis,
    /// `[north, east, down]` per grid point (NaN where masked).
    data: Vec<Vector3>,
    has_up: bool,
    /// The NED frame's origin.
    pub plane: LocalTangentPlane,
    /// Longitudes run 0..360 in the file.
    lon_0_360: bool,
    /// The longitudes go round the globe: the cell from the last back to the first (+360 deg)
    /// closes it.
    lon_global: bool,
    /// The whole file's extent in time, depth, latitude and longitude, when only a part of it
    /// was read (for messages).
    file_extent: Option<[(f64, f64); 4]>,
    /// The mission start as seconds since 1970-01-01 UTC, when the file's calendar is the
    /// Gregorian one: times in messages are then dates.
    start_unix_s: Option<f64>,
}

/// `unix_s` (seconds since 1970-01-01T00:00:00Z, Gregorian) as ISO 8601 to the second
/// (Hinnant's days-to-civil algorithm).
pub fn iso_from_unix(unix_s: f64) -> String {
    if !unix_s.is_finite() || unix_s.abs() > 1e13 {
        return format!("{unix_s} s since 1970");
    }
    let secs = unix_s.round() as i64;
    let (days, sod) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        sod / 3600,
        sod % 3600 / 60,
        sod % 60
    )
}

/// A global longitude axis: its values and the closing step reach 360 deg (to 1e-6 deg).
pub fn spans_the_globe(lon_deg: &[f64]) -> bool {
    let n = lon_deg.len();
    n >= 3 && {
        let step = lon_deg[n - 1] - lon_deg[n - 2];
        lon_deg[n - 1] - lon_deg[0] + step >= 360.0 - 1e-6 && lon_deg[n - 1] - lon_deg[0] < 360.0
    }
}

/// The fraction of `data` that is masked (a NaN component).
pub(crate) fn masked_fraction(data: &[Vector3]) -> f64 {
    data.iter().filter(|v| v.iter().any(|c| c.is_nan())).count() as f64 / data.len().max(1) as f64
}

/// The indices of the times of part `k` of a forecast (`next`) that follow the times joined
/// so far (`so_far`): those after its last; a part that starts before the last time joined
/// overlaps it, an error naming both parts (a time equal to the last is kept once).
pub(crate) fn appended_times(
    so_far: &Axis,
    next: &Axis,
    k: usize,
) -> Result<Vec<usize>, GridError> {
    let last = *so_far.values.last().expect("non-empty axis");
    if next.values[0] < last {
        return Err(GridError::Mismatch(
            k,
            k - 1,
            format!(
                "its times start at {} s, before the previous part ends ({last} s)",
                next.values[0]
            ),
        ));
    }
    Ok((0..next.values.len())
        .filter(|&i| next.values[i] > last)
        .collect())
}

/// Corner indices and weight on one axis.
#[derive(Clone, Copy)]
struct Corners {
    idx: [usize; 2],
    w: f64,
}

impl Corners {
    /// The one corner that carries weight when the weight is exactly 0 or 1 (the other,
    /// weightless, may be masked without consequence).
    fn weighted_only(self) -> Self {
        match self.w {
            0.0 => Self {
                idx: [self.idx[0]; 2],
                ..self
            },
            1.0 => Self {
                idx: [self.idx[1]; 2],
                ..self
            },
            _ => self,
        }
    }
}

impl GridCurrent {
    /// A grid with eastward, northward and optionally upward velocity (m/s) in
    /// `[time][depth][lat][lon]` order, NaN where masked.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        time: Axis,
        depth: Axis,
        lat: Axis,
        lon: Axis,
        east: Vec<f64>,
        north: Vec<f64>,
        up: Option<Vec<f64>>,
        plane: LocalTangentPlane,
    ) -> Result<Self, GridError> {
        let n = time.values.len() * depth.values.len() * lat.values.len() * lon.values.len();
        for (name, v) in [
            ("east", Some(&east)),
            ("north", Some(&north)),
            ("up", up.as_ref()),
        ] {
            if let Some(v) = v {
                if v.len() != n {
                    return Err(GridError::Size(name, n, v.len()));
                }
            }
        }
        let lon_0_360 = lon.values.iter().any(|v| *v > 180.0);
        let lon_global = spans_the_globe(&lon.values);
        let data = (0..n)
            .map(|k| Vector3::new(north[k], east[k], up.as_ref().map_or(0.0, |u| -u[k])))
            .collect();
        Ok(Self {
            time,
            depth,
            lat,
            lon,
            data,
            has_up: up.is_some(),
            plane,
            lon_0_360,
            lon_global,
            file_extent: None,
            start_unix_s: None,
        })
    }

    /// The same grid, told the mission start (seconds since 1970-01-01 UTC, on a Gregorian
    /// calendar): times in its messages are then dates rather than mission seconds.
    pub fn with_mission_start_unix(mut self, start_unix_s: f64) -> Self {
        self.start_unix_s = Some(start_unix_s);
        self
    }

    /// The same grid, told the extent `[time, depth, lat, lon]` of the whole file it is a part
    /// of: a point outside the part is then reported against both.
    pub fn with_file_extent(mut self, extent: [(f64, f64); 4]) -> Self {
        self.file_extent = Some(extent);
        self
    }

    /// Fraction of grid values that are masked (land or missing).
    pub fn masked_fraction(&self) -> f64 {
        masked_fraction(&self.data)
    }

    /// The grids `parts`, each a span of time on the same depths, latitudes and longitudes (a
    /// forecast delivered one file per day), joined into one along time. Their times must
    /// follow each other; a time present in two parts is kept once (the earlier part's).
    pub fn join_in_time(parts: Vec<GridCurrent>) -> Result<GridCurrent, GridError> {
        let mut it = parts.into_iter();
        let Some(mut out) = it.next() else {
            return Err(GridError::Axis("time"));
        };
        for (k, p) in it.enumerate() {
            let k = k + 1;
            for (what, a, b) in [
                ("depths", &out.depth, &p.depth),
                ("latitudes", &out.lat, &p.lat),
                ("longitudes", &out.lon, &p.lon),
            ] {
                if a.values != b.values {
                    return Err(GridError::Mismatch(k, 0, format!("different {what}")));
                }
            }
            if out.has_up != p.has_up {
                return Err(GridError::Mismatch(
                    k,
                    0,
                    "one has an upward velocity, the other not".into(),
                ));
            }
            let per_time = out.data.len() / out.time.values.len();
            let mut times = out.time.values.clone();
            let mut data = std::mem::take(&mut out.data);
            for i in appended_times(&out.time, &p.time, k)? {
                times.push(p.time.values[i]);
                data.extend_from_slice(&p.data[i * per_time..(i + 1) * per_time]);
            }
            out.data = data;
            out.time = Axis::new("time", times)?;
            if let (Some(a), Some(b)) = (out.file_extent, p.file_extent) {
                let mut e = a;
                e[0] = (a[0].0.min(b[0].0), a[0].1.max(b[0].1));
                out.file_extent = Some(e);
            }
        }
        Ok(out)
    }

    /// Whether the grid has an upward component.
    pub fn has_up(&self) -> bool {
        self.has_up
    }

    #[inline]
    fn index(&self, it: usize, iz: usize, iy: usize, ix: usize) -> usize {
        ((it * self.depth.values.len() + iz) * self.lat.values.len() + iy) * self.lon.values.len()
            + ix
    }

    /// The value at the 16 corners, interpolated axis by axis (lon, lat, depth, time) with the
    /// slopes carried (per unit of each axis' cell fraction): for both times, the value and
    /// the slopes in depth, latitude and longitude. `None` if a corner used is masked.
    #[allow(clippy::type_complexity)]
    #[inline]
    fn interpolate(
        &self,
        [ts, zs, ys, xs]: [Corners; 4],
    ) -> Option<([Vector3; 2], [Vector3; 2], [Vector3; 2], [Vector3; 2])> {
        let lerp = |a: Vector3, b: Vector3, w: f64| a + (b - a) * w;
        let mut v_t = [Vector3::zeros(); 2];
        let (mut dz_t, mut dy_t, mut dx_t) = (
            [Vector3::zeros(); 2],
            [Vector3::zeros(); 2],
            [Vector3::zeros(); 2],
        );
        let mut bad = false;
        for a in 0..2 {
            let mut v_z = [Vector3::zeros(); 2];
            let (mut dy_z, mut dx_z) = ([Vector3::zeros(); 2], [Vector3::zeros(); 2]);
            for b in 0..2 {
                let mut v_y = [Vector3::zeros(); 2];
                let mut dx_y = [Vector3::zeros(); 2];
                for c in 0..2 {
                    let k = self.index(ts.idx[a], zs.idx[b], ys.idx[c], 0);
                    let (p0, p1) = (self.data[k + xs.idx[0]], self.data[k + xs.idx[1]]);
                    bad |= p0.x.is_nan()
                        | p0.y.is_nan()
                        | p0.z.is_nan()
                        | p1.x.is_nan()
                        | p1.y.is_nan()
                        | p1.z.is_nan();
                    v_y[c] = lerp(p0, p1, xs.w);
                    dx_y[c] = p1 - p0;
                }
                v_z[b] = lerp(v_y[0], v_y[1], ys.w);
                dy_z[b] = v_y[1] - v_y[0];
                dx_z[b] = lerp(dx_y[0], dx_y[1], ys.w);
            }
            v_t[a] = lerp(v_z[0], v_z[1], zs.w);
            dz_t[a] = v_z[1] - v_z[0];
            dy_t[a] = lerp(dy_z[0], dy_z[1], zs.w);
            dx_t[a] = lerp(dx_z[0], dx_z[1], zs.w);
        }
        (!bad).then_some((v_t, dz_t, dy_t, dx_t))
    }

    /// No data at `p` (NED) and `t`: the reason, with the position in latitude and longitude.
    fn no_data(&self, p: &Vector3, t: f64, reason: String) -> CurrentError {
        let (lat, lon) = self.plane.to_geo(p.x, p.y);
        CurrentError::NoData {
            x_m: p.x,
            y_m: p.y,
            z_m: p.z,
            t_s: t,
            reason: format!("at {lat:.5} N, {lon:.5} E, {:.1} m deep: {reason}", p.z),
        }
    }
}

impl CurrentField for GridCurrent {
    fn sample(
        &self,
        p: &Vector3,
        t_s: f64,
        motion: &Vector3,
    ) -> Result<CurrentSample, CurrentError> {
        let (lat, mut lon) = self.plane.to_geo(p.x, p.y);
        if self.lon_0_360 {
            lon = lon.rem_euclid(360.0);
        } else if !(-180.0..180.0).contains(&lon) {
            // A plane near the antimeridian gives longitudes past +-180 on its far side.
            lon = (lon + 180.0).rem_euclid(360.0) - 180.0;
        }
        let loc = |a: &Axis, x: f64, name: &str, k: usize| {
            a.locate(x).ok_or_else(|| {
                let (lo, hi) = (a.values[0], a.values[a.values.len() - 1]);
                // Times as dates when the calendar allows, else as mission seconds.
                let show = |v: f64| match (k, self.start_unix_s) {
                    (0, Some(s0)) => iso_from_unix(s0 + v),
                    _ => format!("{v:.4}"),
                };
                let name = match (k, self.start_unix_s) {
                    (0, Some(_)) => "time",
                    _ => name,
                };
                let why = match self.file_extent.map(|e| e[k]) {
                    Some((f0, f1)) if (f0, f1) != (lo, hi) => format!(
                        "{name} {} outside the part of the file read for the mission ({} to {}; the file holds {} to {})",
                        show(x), show(lo), show(hi), show(f0), show(f1)
                    ),
                    _ => format!("{name} {} outside the data ({} to {})", show(x), show(lo), show(hi)),
                };
                self.no_data(p, t_s, why)
            })
        };
        let (it, wt) = loc(&self.time, t_s, "time (s)", 0)?;
        // Shallower than the top level (the surface layer): the top level's current.
        let (iz, wz) = loc(&self.depth, p.z.max(self.depth.values[0]), "depth (m)", 1)?;
        let (iy, wy) = loc(&self.lat, lat, "latitude", 2)?;
        let lon_v = &self.lon.values;
        let nx = lon_v.len();
        // Round the globe: a longitude past the last value (or before the first) lies in the
        // closing cell, from the last value to the first plus 360 deg.
        let (ix, wx, ix1, lon_span) = match self.lon_global {
            true => {
                let l = lon_v[0] + (lon - lon_v[0]).rem_euclid(360.0);
                if l > lon_v[nx - 1] {
                    let span = lon_v[0] + 360.0 - lon_v[nx - 1];
                    (nx - 1, (l - lon_v[nx - 1]) / span, 0, span)
                } else {
                    let (i, w) = loc(&self.lon, l, "longitude", 3)?;
                    (i, w, i + 1, self.lon.span(i))
                }
            }
            false => {
                let (i, w) = loc(&self.lon, lon, "longitude", 3)?;
                (i, w, if nx > 1 { i + 1 } else { i }, self.lon.span(i))
            }
        };
        // Corner indices per axis (a single-valued axis uses its one value twice, so its
        // difference, the slope, is zero).
        let next = |i: usize, n: usize| if n > 1 { i + 1 } else { i };
        let corners = [
            Corners {
                idx: [it, next(it, self.time.values.len())],
                w: wt,
            },
            Corners {
                idx: [iz, next(iz, self.depth.values.len())],
                w: wz,
            },
            Corners {
                idx: [iy, next(iy, self.lat.values.len())],
                w: wy,
            },
            Corners {
                idx: [ix, ix1],
                w: wx,
            },
        ];
        let (v_t, dz_t, dy_t, dx_t) = match self.interpolate(corners) {
            Some(r) => r,
            // A masked corner whose weight is exactly zero does not count: at a grid level
            // (a HYCOM depth, a grid line) only the corners with weight are used (the slope
            // across that axis is then taken as zero).
            None => self
                .interpolate(corners.map(Corners::weighted_only))
                .ok_or_else(|| {
                    self.no_data(
                        p,
                        t_s,
                        "on land or where the data are missing (masked cell)".into(),
                    )
                })?,
        };
        let lerp = |a: Vector3, b: Vector3, w: f64| a + (b - a) * w;
        let value = lerp(v_t[0], v_t[1], wt);
        let d_t = v_t[1] - v_t[0];
        let d_z = lerp(dz_t[0], dz_t[1], wt);
        let d_y = lerp(dy_t[0], dy_t[1], wt);
        let d_x = lerp(dx_t[0], dx_t[1], wt);
        let (m_lat, m_lon) = self.plane.metres_per_degree();
        let (st, sz, sy, sx) = (
            self.time.span(it),
            self.depth.span(iz),
            self.lat.span(iy) * m_lat,
            lon_span * m_lon,
        );
        let rate = d_t / st + d_y * (motion.x / sy) + d_x * (motion.y / sx) + d_z * (motion.z / sz);
        Ok(CurrentSample {
            velocity_ned_mps: value,
            rate_ned_mps2: rate,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(t: f64, z: f64, lat: f64, lon: f64) -> (f64, f64) {
        (
            0.1 + 0.02 * t / 3600.0 + 0.001 * z + 0.5 * (lat - 36.0) - 0.3 * (lon + 122.0),
            -0.05 + 0.2 * (lat - 36.0),
        )
    }

    fn grid() -> GridCurrent {
        let t: Vec<f64> = (0..4).map(|k| k as f64 * 3600.0).collect();
        let z = vec![0.0, 10.0, 50.0];
        let lat: Vec<f64> = (0..5).map(|k| 35.9 + 0.05 * k as f64).collect();
        let lon = vec![-122.2, -122.1, -121.95, -121.8];
        let (mut e, mut n) = (Vec::new(), Vec::new());
        for &a in &t {
            for &b in &z {
                for &c in &lat {
                    for &d in &lon {
                        let (u, v) = linear(a, b, c, d);
                        e.push(u);
                        n.push(v);
                    }
                }
            }
        }
        GridCurrent::new(
            Axis::new("time", t).unwrap(),
            Axis::new("depth", z).unwrap(),
            Axis::new("lat", lat).unwrap(),
            Axis::new("lon", lon).unwrap(),
            e,
            n,
            None,
            LocalTangentPlane::new(36.0, -122.0),
        )
        .unwrap()
    }

    #[test]
    fn reproduces_linear_fields_and_their_rates() {
        let g = grid();
        let plane = g.plane;
        for &(north, east, z, t) in &[
            (0.0, 0.0, 5.0, 100.0),
            (3000.0, -8000.0, 30.0, 7000.0),
            (-9000.0, 15000.0, 2.0, 10700.0),
        ] {
            let s = g
                .sample(
                    &Vector3::new(north, east, z),
                    t,
                    &Vector3::new(0.5, -0.3, 0.1),
                )
                .unwrap();
            let (lat, lon) = plane.to_geo(north, east);
            let (u, v) = linear(t, z, lat, lon);
            assert!(
                (s.velocity_ned_mps.y - u).abs() < 1e-6 && (s.velocity_ned_mps.x - v).abs() < 1e-6,
                "{s:?}"
            );
            // Rate along the motion by a central difference.
            let h = 1.0;
            let m = Vector3::new(0.5, -0.3, 0.1);
            let a = g
                .sample(&(Vector3::new(north, east, z) + m * h), t + h, &m)
                .unwrap();
            let b = g
                .sample(&(Vector3::new(north, east, z) - m * h), t - h, &m)
                .unwrap();
            let fd = (a.velocity_ned_mps - b.velocity_ned_mps) / (2.0 * h);
            assert!(
                (s.rate_ned_mps2 - fd).norm() < 1e-7,
                "{} vs {fd}",
                s.rate_ned_mps2
            );
        }
        // Outside the data: an error naming the axis.
        let e = g
            .sample(&Vector3::new(0.0, 0.0, 80.0), 0.0, &Vector3::zeros())
            .unwrap_err();
        assert!(e.to_string().contains("depth"));
        let e = g
            .sample(&Vector3::new(0.0, 0.0, 1.0), -10.0, &Vector3::zeros())
            .unwrap_err();
        assert!(e.to_string().contains("time"));
    }

    /// On a smooth field the interpolation error falls as h^2: halving the spacing divides it
    /// by about four.
    #[test]
    fn converges_on_smooth_fields() {
        let f = |lat: f64, lon: f64| (8.0 * lat).sin() * (6.0 * lon).cos() * 0.3;
        let make = |n: usize| {
            let lat: Vec<f64> = (0..n)
                .map(|k| 35.9 + 0.3 * k as f64 / (n - 1) as f64)
                .collect();
            let lon: Vec<f64> = (0..n)
                .map(|k| -122.2 + 0.4 * k as f64 / (n - 1) as f64)
                .collect();
            let mut e = Vec::new();
            for &a in &lat {
                for &b in &lon {
                    e.push(f(a, b));
                }
            }
            let zero = vec![0.0; e.len()];
            GridCurrent::new(
                Axis::new("time", vec![0.0]).unwrap(),
                Axis::new("depth", vec![0.0]).unwrap(),
                Axis::new("lat", lat).unwrap(),
                Axis::new("lon", lon).unwrap(),
                e,
                zero,
                None,
                LocalTangentPlane::new(36.0, -122.0),
            )
            .unwrap()
        };
        let max_err = |g: &GridCurrent| {
            let mut worst = 0.0f64;
            for i in 0..40 {
                for j in 0..40 {
                    let (lat, lon) = (
                        35.91 + 0.28 * i as f64 / 39.0,
                        -122.19 + 0.38 * j as f64 / 39.0,
                    );
                    let (n, e) = g.plane.to_ned(lat, lon);
                    let s = g
                        .sample(&Vector3::new(n, e, 0.0), 0.0, &Vector3::zeros())
                        .unwrap();
                    worst = worst.max((s.velocity_ned_mps.y - f(lat, lon)).abs());
                }
            }
            worst
        };
        let (a, b, c) = (max_err(&make(11)), max_err(&make(21)), max_err(&make(41)));
        assert!(a / b > 3.0 && b / c > 3.0, "{a} {b} {c}");
    }

    #[test]
    fn masked_cells_are_errors() {
        let mut g = grid();
        let k = g.index(1, 1, 2, 1);
        g.data[k].y = f64::NAN;
        let (n, e) = g.plane.to_ned(g.lat.values[2], g.lon.values[1]);
        let err = g
            .sample(&Vector3::new(n, e, 10.0), 3600.0, &Vector3::zeros())
            .unwrap_err();
        assert!(err.to_string().contains("masked"));
        assert!(g.masked_fraction() > 0.0);
    }

    #[test]
    fn tangent_plane_round_trips() {
        let p = LocalTangentPlane::new(36.8, -121.9);
        let (n, e) = p.to_ned(36.9, -121.7);
        let (la, lo) = p.to_geo(n, e);
        assert!((la - 36.9).abs() < 1e-12 && (lo + 121.7).abs() < 1e-12);
        // 0.1 deg of latitude is about 11.1 km.
        assert!((n - 11_100.0).abs() < 20.0, "{n}");
    }

    /// On a grid level whose neighbour is masked (a HYCOM point at exactly 10 m above a masked
    /// 50 m level), the masked corner weighs nothing and the value is the level's; between
    /// the levels the masked corner counts and the point is refused.
    #[test]
    fn a_masked_corner_of_zero_weight_does_not_mask_the_point() {
        let mut g = grid();
        for it in 0..4 {
            for iy in 0..5 {
                for ix in 0..4 {
                    let k = g.index(it, 2, iy, ix);
                    g.data[k] = Vector3::repeat(f64::NAN);
                }
            }
        }
        let (n, e) = g.plane.to_ned(36.02, -122.03);
        let at = g
            .sample(&Vector3::new(n, e, 10.0), 1800.0, &Vector3::zeros())
            .unwrap();
        let (u, v) = linear(1800.0, 10.0, g.plane.to_geo(n, e).0, g.plane.to_geo(n, e).1);
        assert!(
            (at.velocity_ned_mps.y - u).abs() < 1e-9 && (at.velocity_ned_mps.x - v).abs() < 1e-9
        );
        let below = g.sample(&Vector3::new(n, e, 10.5), 1800.0, &Vector3::zeros());
        assert!(below.unwrap_err().to_string().contains("masked"));
    }

    /// A longitude axis round the globe (-179.5 .. 179.5 deg by 1 deg) closes across the
    /// antimeridian: 179.8 deg lies between 179.5 and -179.5 (= 180.5), in either convention.
    #[test]
    fn a_global_grid_wraps_at_the_antimeridian() {
        let lon: Vec<f64> = (0..360).map(|k| -179.5 + k as f64).collect();
        assert!(spans_the_globe(&lon) && !spans_the_globe(&lon[..300]));
        let lat = vec![-1.0, 0.0, 1.0];
        let east_of = |k: usize| k as f64 / 100.0;
        let (mut e, mut n) = (Vec::new(), Vec::new());
        for _ in &lat {
            for k in 0..lon.len() {
                e.push(east_of(k));
                n.push(0.0);
            }
        }
        let g = GridCurrent::new(
            Axis::new("time", vec![0.0]).unwrap(),
            Axis::new("depth", vec![0.0]).unwrap(),
            Axis::new("lat", lat).unwrap(),
            Axis::new("lon", lon).unwrap(),
            e,
            n,
            None,
            LocalTangentPlane::new(0.0, 179.8),
        )
        .unwrap();
        let s = g
            .sample(&Vector3::new(0.0, 0.0, 0.0), 0.0, &Vector3::zeros())
            .unwrap();
        // 0.3 of the way from the last column (3.59) to the first (0.0).
        let want = east_of(359) + (east_of(0) - east_of(359)) * 0.3;
        assert!((s.velocity_ned_mps.y - want).abs() < 1e-6, "{s:?}");
        // Inside the axis, as before.
        let (n2, e2) = g.plane.to_ned(0.0, 179.0);
        let s2 = g
            .sample(&Vector3::new(n2, e2, 0.0), 0.0, &Vector3::zeros())
            .unwrap();
        assert!((s2.velocity_ned_mps.y - (east_of(358) + 0.5 * 0.01)).abs() < 1e-6);
    }

    #[test]
    fn unix_seconds_print_as_dates() {
        assert_eq!(iso_from_unix(0.0), "1970-01-01T00:00:00Z");
        assert_eq!(iso_from_unix(951_782_400.0), "2000-02-29T00:00:00Z");
        assert_eq!(
            iso_from_unix(1_767_225_600.0 + 3723.4),
            "2026-01-01T01:02:03Z"
        );
        assert_eq!(iso_from_unix(-86400.0), "1969-12-31T00:00:00Z");
    }

    /// Daily parts join into one time axis; overlapping last/first times are kept once; a
    /// part on another grid, or out of order, is refused naming the parts.
    #[test]
    fn grids_join_in_time() {
        let part = |t: Vec<f64>, lat0: f64| {
            let (nt, nz, ny, nx) = (t.len(), 1, 2, 2);
            let n = nt * nz * ny * nx;
            let e: Vec<f64> = (0..n).map(|k| t[k / (nz * ny * nx)] / 3600.0).collect();
            GridCurrent::new(
                Axis::new("time", t).unwrap(),
                Axis::new("depth", vec![0.0]).unwrap(),
                Axis::new("lat", vec![lat0, lat0 + 1.0]).unwrap(),
                Axis::new("lon", vec![0.0, 1.0]).unwrap(),
                e,
                vec![0.0; n],
                None,
                LocalTangentPlane::new(lat0 + 0.5, 0.5),
            )
            .unwrap()
        };
        let g = GridCurrent::join_in_time(vec![
            part(vec![0.0, 43200.0, 86400.0], 0.0),
            part(vec![86400.0, 129600.0], 0.0),
        ])
        .unwrap();
        assert_eq!(g.time.values(), &[0.0, 43200.0, 86400.0, 129600.0]);
        let s = g
            .sample(&Vector3::zeros(), 108000.0, &Vector3::zeros())
            .unwrap();
        assert!((s.velocity_ned_mps.y - 30.0).abs() < 1e-9, "{s:?}");
        let other = GridCurrent::join_in_time(vec![part(vec![0.0], 0.0), part(vec![3600.0], 5.0)]);
        assert!(other.unwrap_err().to_string().contains("latitudes"));
        let back =
            GridCurrent::join_in_time(vec![part(vec![0.0, 7200.0], 0.0), part(vec![3600.0], 0.0)]);
        assert!(back.unwrap_err().to_string().contains("before"));
    }
}
