//! A fixed path parameterized by arc length `s` (m): a polyline of NED waypoints, or legs that
//! are geodesics on WGS-84 between geographic waypoints ([`Path::geodesic`], Karney 2013 via
//! [`crate::geodesy`]). The planner works along `s`; the current's along- and cross-path
//! components come from the path's direction where the vehicle is ([`Path::direction_at`]:
//! a leg's tangent, or the geodesic's azimuth at that point).
//!
//! A geodesic path also has NED waypoints, on its local tangent plane: what the closed loop
//! flies (the vehicle's dynamics run in that flat frame). Its positions ([`Path::position_on`])
//! are the geodesic's points mapped onto that plane, which a gridded current maps back to the
//! same latitude and longitude; its lengths are the geodesics', the same in both directions
//! and whatever the plane's origin.

use crate::current::grid::LocalTangentPlane;
use crate::geodesy::{GeoFix, GeodesicLeg};
use crate::Vector3;
use std::sync::Arc;

/// Why a path cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PathError {
    /// Fewer than two waypoints.
    #[error("a path needs at least 2 waypoints, got {0}")]
    TooShort(usize),
    /// Two consecutive waypoints coincide.
    #[error("waypoints {0} and {1} coincide")]
    ZeroLeg(usize, usize),
    /// A coordinate is not finite.
    #[error("waypoint {0} has a non-finite coordinate")]
    NonFinite(usize),
    /// A latitude beyond the poles.
    #[error("waypoint {0} has a latitude beyond +-90 deg")]
    Latitude(usize),
}

/// The geodesic legs of a path between geographic waypoints.
#[derive(Clone, Debug)]
struct GeoPath {
    plane: LocalTangentPlane,
    /// `[lat_deg, lon_deg, depth_m]` of each waypoint.
    waypoints: Vec<[f64; 3]>,
    legs: Vec<GeodesicLeg>,
}

impl PartialEq for GeoPath {
    fn eq(&self, other: &Self) -> bool {
        self.plane == other.plane && self.waypoints == other.waypoints
    }
}

/// A polyline path in NED metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    points: Vec<Vector3>,
    /// Arc length at each waypoint.
    cumulative_m: Vec<f64>,
    /// Unit tangent of each leg.
    tangents: Vec<Vector3>,
    /// The geodesics, when the waypoints are geographic.
    geo: Option<Arc<GeoPath>>,
}

impl Path {
    /// A path through `points` (at least two, consecutive ones distinct).
    ///
    /// ```
    /// use auv_core::plan::path::Path;
    /// use auv_core::Vector3;
    /// let p = Path::new(vec![
    ///     Vector3::zeros(),
    ///     Vector3::new(3000.0, 0.0, 0.0),
    ///     Vector3::new(3000.0, 4000.0, 0.0),
    /// ])?;
    /// assert_eq!(p.length_m(), 7000.0);
    /// assert_eq!(p.corners_m(), &[3000.0]);
    /// assert_eq!(p.leg_at(3500.0), 1);
    /// assert!(Path::new(vec![Vector3::zeros()]).is_err());
    /// # Ok::<(), auv_core::plan::path::PathError>(())
    /// ```
    pub fn new(points: Vec<Vector3>) -> Result<Self, PathError> {
        if points.len() < 2 {
            return Err(PathError::TooShort(points.len()));
        }
        if let Some(i) = points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
            return Err(PathError::NonFinite(i));
        }
        let mut cumulative_m = vec![0.0];
        let mut tangents = Vec::with_capacity(points.len() - 1);
        for i in 1..points.len() {
            let d = points[i] - points[i - 1];
            let len = d.norm();
            if len <= 0.0 {
                return Err(PathError::ZeroLeg(i - 1, i));
            }
            tangents.push(d / len);
            cumulative_m.push(cumulative_m[i - 1] + len);
        }
        Ok(Self {
            points,
            cumulative_m,
            tangents,
            geo: None,
        })
    }

    /// A path whose legs are geodesics on WGS-84 between the geographic waypoints
    /// `[lat_deg, lon_deg, depth_m]` (at least two, consecutive ones distinct; longitudes in
    /// any turn, a leg may cross the antimeridian), with its NED waypoints on `plane`. A leg's
    /// length is `sqrt(g^2 + dz^2)` for the geodesic distance `g` and the change of depth `dz`
    /// (the depth changes in proportion along it).
    ///
    /// ```
    /// use auv_core::current::grid::LocalTangentPlane;
    /// use auv_core::plan::path::Path;
    /// let wp = vec![[36.0, -122.0, 5.0], [37.9, -122.0, 5.0]];
    /// let p = Path::geodesic(LocalTangentPlane::new(36.0, -122.0), wp.clone())?;
    /// let far = Path::geodesic(LocalTangentPlane::new(10.0, -150.0), wp)?;
    /// // Along the meridian: 210 855.796 m by GeographicLib 2.1 (Python).
    /// assert!((p.length_m() - 210_855.796).abs() < 1e-3);
    /// assert_eq!(p.length_m(), far.length_m()); // whatever the plane
    /// assert!((p.reversed().length_m() - p.length_m()).abs() < 1e-6);
    /// # Ok::<(), auv_core::plan::path::PathError>(())
    /// ```
    pub fn geodesic(plane: LocalTangentPlane, waypoints: Vec<[f64; 3]>) -> Result<Self, PathError> {
        if waypoints.len() < 2 {
            return Err(PathError::TooShort(waypoints.len()));
        }
        if let Some(i) = waypoints
            .iter()
            .position(|p| !p.iter().all(|v| v.is_finite()))
        {
            return Err(PathError::NonFinite(i));
        }
        if let Some(i) = waypoints.iter().position(|p| p[0].abs() > 90.0) {
            return Err(PathError::Latitude(i));
        }
        let mut cumulative_m = vec![0.0];
        let mut tangents = Vec::with_capacity(waypoints.len() - 1);
        let mut legs = Vec::with_capacity(waypoints.len() - 1);
        let points: Vec<Vector3> = waypoints
            .iter()
            .map(|w| {
                let (n, e) = plane.to_ned(w[0], w[1]);
                Vector3::new(n, e, w[2])
            })
            .collect();
        for i in 1..waypoints.len() {
            let (a, b) = (waypoints[i - 1], waypoints[i]);
            let leg = GeodesicLeg::between(a[0], a[1], b[0], b[1]);
            let len = leg.length_m().hypot(b[2] - a[2]);
            let d = points[i] - points[i - 1];
            if len <= 0.0 || d.norm() <= 0.0 {
                return Err(PathError::ZeroLeg(i - 1, i));
            }
            tangents.push(d / d.norm());
            cumulative_m.push(cumulative_m[i - 1] + len);
            legs.push(leg);
        }
        Ok(Self {
            points,
            cumulative_m,
            tangents,
            geo: Some(Arc::new(GeoPath {
                plane,
                waypoints,
                legs,
            })),
        })
    }

    /// Whether the legs are geodesics between geographic waypoints.
    pub fn is_geodesic(&self) -> bool {
        self.geo.is_some()
    }

    /// For a geodesic path, the point at arc length `s` on leg `leg` (latitude, longitude,
    /// the geodesic's azimuth) and the depth there.
    pub fn geo_on(&self, leg: usize, s_m: f64) -> Option<(GeoFix, f64)> {
        let g = self.geo.as_deref()?;
        let (a, b) = (g.waypoints[leg], g.waypoints[leg + 1]);
        let len = self.cumulative_m[leg + 1] - self.cumulative_m[leg];
        let x = (s_m - self.cumulative_m[leg]) / len;
        let l = &g.legs[leg];
        let along = if x == 1.0 {
            l.length_m()
        } else {
            x * l.length_m()
        };
        Some((l.at(along), a[2] + (b[2] - a[2]) * x))
    }

    /// For a geodesic path, latitude and longitude (deg) at `per_leg + 1` evenly spaced points
    /// of every leg (its ends included): the area the path covers, for reading a current file.
    pub fn geo_trace(&self, per_leg: usize) -> Option<Vec<(f64, f64)>> {
        let g = self.geo.as_deref()?;
        let n = per_leg.max(1);
        let mut out = Vec::with_capacity(g.legs.len() * (n + 1));
        for leg in 0..g.legs.len() {
            let (a, b) = (self.cumulative_m[leg], self.cumulative_m[leg + 1]);
            for k in 0..=n {
                let s = if k == n {
                    b
                } else {
                    a + (b - a) * k as f64 / n as f64
                };
                let (fix, _) = self.geo_on(leg, s)?;
                out.push((fix.lat_deg, fix.lon_deg));
            }
        }
        Some(out)
    }

    /// The unit direction of the path (north, east, down) at arc length `s` on leg `leg`: the
    /// leg's tangent, or on a geodesic its azimuth there with the leg's slope.
    #[inline]
    pub fn direction_at(&self, leg: usize, s_m: f64) -> Vector3 {
        match self.geo_on(leg, s_m) {
            None => self.tangents[leg],
            Some((fix, _)) => self.direction_of(leg, &fix),
        }
    }

    /// The position ([`Self::position_on`]) and the direction ([`Self::direction_at`]) at arc
    /// length `s` on leg `leg`, from one evaluation of the geodesic.
    #[inline]
    pub fn frame_at(&self, leg: usize, s_m: f64) -> (Vector3, Vector3) {
        match (&self.geo, self.geo_on(leg, s_m)) {
            (Some(g), Some((fix, depth))) => {
                let (n, e) = g.plane.to_ned(fix.lat_deg, fix.lon_deg);
                (Vector3::new(n, e, depth), self.direction_of(leg, &fix))
            }
            _ => (self.position_on(leg, s_m), self.tangents[leg]),
        }
    }

    /// The unit direction on geodesic leg `leg` where the geodesic is at `fix`.
    fn direction_of(&self, leg: usize, fix: &GeoFix) -> Vector3 {
        let g = self.geo.as_deref().expect("geodesic");
        let len = self.cumulative_m[leg + 1] - self.cumulative_m[leg];
        let horizontal = g.legs[leg].length_m() / len;
        let dz = (g.waypoints[leg + 1][2] - g.waypoints[leg][2]) / len;
        let (sa, ca) = fix.azimuth_sin_cos;
        Vector3::new(ca * horizontal, sa * horizontal, dz)
    }

    /// The same kind of path through other waypoints: geodesic when this one is (the
    /// waypoints then `[lat, lon, depth]`), NED otherwise.
    fn remade(&self, ned: Vec<Vector3>, geo: Option<Vec<[f64; 3]>>) -> Result<Self, PathError> {
        match (&self.geo, geo) {
            (Some(g), Some(w)) => Self::geodesic(g.plane, w),
            _ => Self::new(ned),
        }
    }

    /// A straight line north from the origin at 0 m depth, `length_m` long.
    pub fn straight(length_m: f64) -> Result<Self, PathError> {
        Self::new(vec![Vector3::zeros(), Vector3::new(length_m, 0.0, 0.0)])
    }

    /// The waypoints.
    pub fn points(&self) -> &[Vector3] {
        &self.points
    }

    /// Total length (m).
    pub fn length_m(&self) -> f64 {
        *self.cumulative_m.last().unwrap()
    }

    /// Arc length of the interior waypoints (the corners), in order.
    pub fn corners_m(&self) -> &[f64] {
        let n = self.cumulative_m.len();
        &self.cumulative_m[1..n - 1]
    }

    /// Whether the path ends where it starts (a closed loop).
    pub fn is_closed(&self) -> bool {
        (self.points[0] - self.points[self.points.len() - 1]).norm() < 1e-9
    }

    /// The leg that holds arc length `s` (the leg after a corner, at a corner).
    #[inline]
    pub fn leg_at(&self, s_m: f64) -> usize {
        let n = self.tangents.len();
        match self.cumulative_m[1..n].binary_search_by(|c| c.total_cmp(&s_m)) {
            Ok(i) => i + 1,
            Err(i) => i,
        }
    }

    /// Unit tangent of leg `leg`.
    #[inline]
    pub fn tangent(&self, leg: usize) -> Vector3 {
        self.tangents[leg]
    }

    /// Position at arc length `s` on leg `leg` (NED; on a geodesic path, the geodesic's point
    /// on the plane).
    #[inline]
    pub fn position_on(&self, leg: usize, s_m: f64) -> Vector3 {
        match (&self.geo, self.geo_on(leg, s_m)) {
            (Some(g), Some((fix, depth))) => {
                let (n, e) = g.plane.to_ned(fix.lat_deg, fix.lon_deg);
                Vector3::new(n, e, depth)
            }
            _ => self.points[leg] + self.tangents[leg] * (s_m - self.cumulative_m[leg]),
        }
    }

    /// Position at arc length `s` (clamped to the path).
    pub fn position(&self, s_m: f64) -> Vector3 {
        let s = s_m.clamp(0.0, self.length_m());
        self.position_on(self.leg_at(s), s)
    }

    /// What is left of the path from arc length `s` on, or `None` at the end.
    pub fn suffix(&self, s_m: f64) -> Option<Self> {
        if s_m >= self.length_m() - 1e-6 {
            return None;
        }
        let s = s_m.max(0.0);
        let leg = self.leg_at(s);
        let mut pts = vec![self.position_on(leg, s)];
        pts.extend(self.points[leg + 1..].iter().copied());
        let geo = self.geo.as_deref().map(|g| {
            let (fix, depth) = self.geo_on(leg, s).expect("geodesic");
            let mut w = vec![[fix.lat_deg, fix.lon_deg, depth]];
            w.extend(g.waypoints[leg + 1..].iter().copied());
            w
        });
        self.remade(pts, geo).ok()
    }

    /// The same path run backwards.
    pub fn reversed(&self) -> Self {
        let mut p = self.points.clone();
        p.reverse();
        let geo = self.geo.as_deref().map(|g| {
            let mut w = g.waypoints.clone();
            w.reverse();
            w
        });
        self.remade(p, geo).expect("a valid path reversed is valid")
    }

    /// The path there and back again: the waypoints, then the same in reverse.
    pub fn out_and_back(&self) -> Self {
        let mut p = self.points.clone();
        p.extend(self.points.iter().rev().skip(1));
        let geo = self.geo.as_deref().map(|g| {
            let mut w = g.waypoints.clone();
            w.extend(g.waypoints.iter().rev().skip(1));
            w
        });
        self.remade(p, geo).expect("a valid path doubled is valid")
    }

    /// A closed loop started at waypoint `start` instead of waypoint 0. For an open path this
    /// is `None`.
    pub fn loop_from(&self, start: usize) -> Option<Self> {
        if !self.is_closed() || start >= self.points.len() - 1 {
            return None;
        }
        let n = self.points.len() - 1; // distinct vertices
        let p: Vec<Vector3> = (0..=n).map(|k| self.points[(start + k) % n]).collect();
        let geo = self
            .geo
            .as_deref()
            .map(|g| (0..=n).map(|k| g.waypoints[(start + k) % n]).collect());
        Some(self.remade(p, geo).expect("a rotated loop is valid"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_length_and_legs() {
        let p = Path::new(vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
            Vector3::new(100.0, 50.0, 0.0),
        ])
        .unwrap();
        assert_eq!(p.length_m(), 150.0);
        assert_eq!(p.corners_m(), &[100.0]);
        assert_eq!(p.leg_at(99.0), 0);
        assert_eq!(p.leg_at(100.0), 1);
        assert_eq!(p.leg_at(150.0), 1);
        assert_eq!(p.position(125.0), Vector3::new(100.0, 25.0, 0.0));
        let ob = p.out_and_back();
        assert_eq!(ob.length_m(), 300.0);
        assert!(ob.is_closed());
        // An out-and-back reads the same both ways.
        assert_eq!(ob.reversed().position(10.0), Vector3::new(10.0, 0.0, 0.0));
        assert_eq!(p.reversed().position(10.0), Vector3::new(100.0, 40.0, 0.0));
        assert!(matches!(
            Path::new(vec![Vector3::zeros(), Vector3::zeros()]),
            Err(PathError::ZeroLeg(0, 1))
        ));
    }

    #[test]
    fn loops_rotate() {
        let sq = Path::new(vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(10.0, 10.0, 0.0),
            Vector3::new(0.0, 0.0, 0.0),
        ])
        .unwrap();
        let r = sq.loop_from(1).unwrap();
        assert_eq!(r.points()[0], Vector3::new(10.0, 0.0, 0.0));
        assert_eq!(r.points()[3], Vector3::new(10.0, 0.0, 0.0));
        assert!((r.length_m() - sq.length_m()).abs() < 1e-9);
        assert!(sq.loop_from(3).is_none());
    }
}
