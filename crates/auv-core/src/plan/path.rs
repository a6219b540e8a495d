//! A fixed path: a polyline of NED waypoints parameterized by arc length `s` (m). The
//! planner works along `s`; the current's along- and cross-path components come from the
//! tangent of the leg the vehicle is on.

use crate::Vector3;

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
}

/// A polyline path in NED metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    points: Vec<Vector3>,
    /// Arc length at each waypoint.
    cumulative_m: Vec<f64>,
    /// Unit tangent of each leg.
    tangents: Vec<Vector3>,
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
        })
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

    /// Position at arc length `s` on leg `leg`.
    #[inline]
    pub fn position_on(&self, leg: usize, s_m: f64) -> Vector3 {
        self.points[leg] + self.tangents[leg] * (s_m - self.cumulative_m[leg])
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
        Self::new(pts).ok()
    }

    /// The same path run backwards.
    pub fn reversed(&self) -> Self {
        let mut p = self.points.clone();
        p.reverse();
        Self::new(p).expect("a valid path reversed is valid")
    }

    /// The path there and back again: the waypoints, then the same in reverse.
    pub fn out_and_back(&self) -> Self {
        let mut p = self.points.clone();
        p.extend(self.points.iter().rev().skip(1));
        Self::new(p).expect("a valid path doubled is valid")
    }

    /// A closed loop started at waypoint `start` instead of waypoint 0. For an open path this
    /// is `None`.
    pub fn loop_from(&self, start: usize) -> Option<Self> {
        if !self.is_closed() || start >= self.points.len() - 1 {
            return None;
        }
        let n = self.points.len() - 1; // distinct vertices
        let p: Vec<Vector3> = (0..=n).map(|k| self.points[(start + k) % n]).collect();
        Some(Self::new(p).expect("a rotated loop is valid"))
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
