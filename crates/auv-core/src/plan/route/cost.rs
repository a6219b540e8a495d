//! The cost of sailing a straight leg in the plane at the route's depth, integrated along the
//! leg: the vehicle crabs to stay on the leg (ground speed `g = w + sqrt(u^2 - w_perp^2)`, the
//! planner's kinematics, `plan::best_speed`), and
//!
//! - `dt/ds = 1 / g`,
//! - `dE/ds = (P(u) + alpha_b) / g`,
//! - the cost `dJ/ds = (w_E (P(u) + alpha_b) + w_T) / g`,
//!
//! with the water speed `u` fixed (time-optimal routes) or the best one for the local current
//! and the value of time `lambda` (energy-optimal routes: `u` minimizes
//! `(P(u) + alpha_b + lambda) / g(u)`, [`best_speed`], the optimal planner's rule for a current
//! steady where the vehicle is). Integrated by RK4 in arc length with a fixed number of steps,
//! so the cost is a smooth function of the leg's ends and start time (what the refinement's
//! finite differences need).

use super::super::along::PathCurrent;
use super::super::best_speed::{best_speed, PathComponents};
use super::super::power::PowerModel;
use crate::current::CurrentError;
use crate::Vector3;

/// How the water speed is chosen along a leg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Speed {
    /// Always this water speed (m/s).
    Fixed(f64),
    /// The best for the local current with the value of time `lambda_w` (W).
    Best {
        /// The value of time (W): what an hour saved is worth in energy per hour.
        lambda_w: f64,
    },
}

/// What a leg costs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct LegCost {
    /// The objective's cost (J for energy objectives, s for time).
    pub cost: f64,
    /// Duration (s).
    pub time_s: f64,
    /// Battery energy (J).
    pub energy_j: f64,
}

/// The horizontal water velocity `(north, east)` (m/s) of `current` at `p` `(north, east)`
/// (m), `depth_m`, mission time `t_s` (the path's own lookup, at arc length 0: stretches
/// along a path are not a current in space, and a route refuses them).
#[inline]
pub(crate) fn water(
    current: &PathCurrent,
    depth_m: f64,
    p: [f64; 2],
    t_s: f64,
) -> Result<[f64; 2], CurrentError> {
    let v = current.velocity_at(&Vector3::new(p[0], p[1], depth_m), 0.0, t_s)?;
    Ok([v.x, v.y])
}

/// The cost model of a route problem.
#[derive(Clone, Copy)]
pub(crate) struct Model<'a> {
    pub current: &'a PathCurrent,
    pub depth_m: f64,
    pub power: &'a dyn PowerModel,
    pub leakage_w: f64,
    pub speed: Speed,
    /// `(w_E, w_T)`: `J = w_E E + w_T T`.
    pub weights: (f64, f64),
}

/// Why a place cannot be sailed through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Blocked {
    /// No current data there (outside the data, on land).
    NoData,
    /// The current is too strong to stay on the leg.
    NoHeadway,
}

impl Model<'_> {
    /// The horizontal water velocity `(north, east)` at a point and mission time.
    #[inline]
    pub(crate) fn water(&self, p: [f64; 2], t_s: f64) -> Result<[f64; 2], CurrentError> {
        water(self.current, self.depth_m, p, t_s)
    }

    /// `(dt/ds, dE/ds, dJ/ds)` heading along `dir` at `p`, time `t`.
    #[inline]
    fn rates(&self, p: [f64; 2], dir: [f64; 2], t_s: f64) -> Result<[f64; 3], Blocked> {
        let v = self.water(p, t_s).map_err(|_| Blocked::NoData)?;
        let c = PathComponents {
            along_mps: v[0] * dir[0] + v[1] * dir[1],
            cross_mps: (v[0] * dir[1] - v[1] * dir[0]).abs(),
        };
        let (u, g) = match self.speed {
            Speed::Fixed(u) => (u, c.ground_speed(u).ok_or(Blocked::NoHeadway)?),
            Speed::Best { lambda_w } => {
                let b = best_speed(self.power, self.leakage_w + lambda_w, c)
                    .map_err(|_| Blocked::NoHeadway)?;
                (b.water_speed_mps, b.ground_speed_mps)
            }
        };
        if g <= 1e-9 || !g.is_finite() {
            return Err(Blocked::NoHeadway);
        }
        let p_w = self.power.power_w(u) + self.leakage_w;
        let (we, wt) = self.weights;
        Ok([1.0 / g, p_w / g, (we * p_w + wt) / g])
    }

    /// The cost of the straight leg `a -> b` started at `t0_s`, by RK4 in `steps` steps of
    /// arc length.
    pub(crate) fn leg(
        &self,
        a: [f64; 2],
        b: [f64; 2],
        t0_s: f64,
        steps: usize,
    ) -> Result<LegCost, Blocked> {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len = d[0].hypot(d[1]);
        if len <= 0.0 {
            return Ok(LegCost {
                cost: 0.0,
                time_s: 0.0,
                energy_j: 0.0,
            });
        }
        let dir = [d[0] / len, d[1] / len];
        let h = len / steps as f64;
        let at = |s: f64| [a[0] + dir[0] * s, a[1] + dir[1] * s];
        let (mut t, mut e, mut j) = (t0_s, 0.0, 0.0);
        for k in 0..steps {
            let s = k as f64 * h;
            let k1 = self.rates(at(s), dir, t)?;
            let k2 = self.rates(at(s + 0.5 * h), dir, t + 0.5 * h * k1[0])?;
            let k3 = self.rates(at(s + 0.5 * h), dir, t + 0.5 * h * k2[0])?;
            let k4 = self.rates(at(s + h), dir, t + h * k3[0])?;
            let w = h / 6.0;
            t += w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
            e += w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
            j += w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]);
        }
        Ok(LegCost {
            cost: j,
            time_s: t - t0_s,
            energy_j: e,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::along::CurrentKind;
    use crate::plan::power::Cubic;

    #[test]
    fn a_leg_in_still_water_costs_its_length_over_the_speed() {
        let pc = PathCurrent::new(CurrentKind::Uniform(Vector3::zeros()));
        let power = Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        };
        let m = Model {
            current: &pc,
            depth_m: 0.0,
            power: &power,
            leakage_w: 1.0,
            speed: Speed::Fixed(1.0),
            weights: (0.0, 1.0),
        };
        let c = m.leg([0.0, 0.0], [300.0, 400.0], 0.0, 3).unwrap();
        assert!((c.time_s - 500.0).abs() < 1e-9 && (c.cost - 500.0).abs() < 1e-9);
        assert!((c.energy_j - 45.0 * 500.0).abs() < 1e-6);
        // Against a current faster than the vehicle: blocked.
        let strong = PathCurrent::new(CurrentKind::Uniform(Vector3::new(-1.5, 0.0, 0.0)));
        let m = Model {
            current: &strong,
            ..m
        };
        assert_eq!(
            m.leg([0.0, 0.0], [100.0, 0.0], 0.0, 2),
            Err(Blocked::NoHeadway)
        );
    }
}
