//! Which leg of a mission a vehicle is flying, from its position alone: for telemetry that
//! does not say (no MISSION_CURRENT). The mission is a polyline of waypoints; the vehicle
//! flies them in order, so the leg only moves forward: from leg `k` (waypoint `k` to `k + 1`)
//! to the next when the vehicle has passed the end of leg `k` (its projection on the leg is
//! beyond the end, or it is within [`ARRIVED_M`] of it), or is nearer the next leg than this
//! one by more than [`ARRIVED_M`]. The first position picks the nearest leg (the first of
//! equals), so a vehicle met halfway up a leg is on that leg.

/// A vehicle this close to a waypoint (m) has reached it (ArduSub's default waypoint radius
/// is 2 m; a position estimate's scatter adds to it).
pub const ARRIVED_M: f64 = 5.0;

/// Follows the leg flown along `waypoints`, from `first` on.
#[derive(Clone, Debug)]
pub struct LegFollower<'a> {
    waypoints: &'a [[f64; 2]],
    first: usize,
    /// The leg flown: from waypoint `leg` to `leg + 1`; `None` before the first position.
    leg: Option<usize>,
}

/// Distance from `p` to the segment `a`-`b` and the projection's parameter along it
/// (0 at `a`, 1 at `b`, unclamped).
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let s = if len2 > 0.0 {
        ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2
    } else {
        1.0
    };
    let c = s.clamp(0.0, 1.0);
    let q = [a[0] + c * d[0], a[1] + c * d[1]];
    ((p[0] - q[0]).hypot(p[1] - q[1]), s)
}

impl<'a> LegFollower<'a> {
    /// A follower of the legs from waypoint `first` (1 when waypoint 0 is ArduPilot's home,
    /// which is never flown to: the first leg then runs from home to waypoint 1).
    pub fn new(waypoints: &'a [[f64; 2]], first: usize) -> Self {
        Self {
            waypoints,
            first,
            leg: None,
        }
    }

    /// The waypoint the vehicle at `p` flies to (its index), `None` past the last or for a
    /// mission of fewer than two waypoints.
    pub fn target(&mut self, p: [f64; 2]) -> Option<u16> {
        let w = self.waypoints;
        if w.len() < 2 {
            return None;
        }
        // Legs k run from waypoint k to k + 1; the first flown ends at `first` (or 1).
        let first_leg = self.first.saturating_sub(1);
        let last_leg = w.len() - 2;
        let dist = |k: usize| to_segment(p, w[k], w[k + 1]);
        let mut leg = match self.leg {
            Some(k) => k,
            None => (first_leg..=last_leg)
                .min_by(|&a, &b| dist(a).0.total_cmp(&dist(b).0))
                .unwrap_or(first_leg),
        };
        while leg <= last_leg {
            let (d, s) = dist(leg);
            let end = w[leg + 1];
            let at_end = (p[0] - end[0]).hypot(p[1] - end[1]) <= ARRIVED_M;
            let nearer_next = leg < last_leg && dist(leg + 1).0 + ARRIVED_M < d;
            if s >= 1.0 || at_end || nearer_next {
                leg += 1;
            } else {
                break;
            }
        }
        self.leg = Some(leg);
        (leg <= last_leg).then(|| (leg + 1) as u16)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Home, 1000 m north, then 500 m east: a vehicle met 900 m up the northbound leg flies
    /// to waypoint 1, then to 2 once past 1, then past the end to none; an out-and-back does
    /// not jump to the way back where both legs overlap.
    #[test]
    fn the_leg_follows_the_position() {
        let w = [[0.0, 0.0], [1000.0, 0.0], [1000.0, 500.0]];
        let mut f = LegFollower::new(&w, 1);
        assert_eq!(f.target([900.0, 3.0]), Some(1));
        assert_eq!(f.target([998.0, 1.0]), Some(2));
        assert_eq!(f.target([1000.0, 250.0]), Some(2));
        assert_eq!(f.target([1000.0, 510.0]), None);
        let back = [[0.0, 0.0], [1000.0, 0.0], [0.0, 0.0]];
        let mut f = LegFollower::new(&back, 1);
        assert_eq!(f.target([10.0, 0.0]), Some(1));
        assert_eq!(f.target([500.0, 0.0]), Some(1));
        assert_eq!(f.target([1000.0, 0.0]), Some(2));
        assert_eq!(f.target([500.0, 0.0]), Some(2));
    }
}
