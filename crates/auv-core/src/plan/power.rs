//! Electrical power as a function of speed through the water, `P(u)` (W), total: hotel load
//! plus propulsion. The paper's model is `P = p_ns + c u^3` (Section 3.3, eq. 24); a measured
//! curve (`speed_mps,power_w`, the format `auv-energy calibrate` writes) is interpolated
//! linearly on its lower convex hull, so that every planner sees a convex curve (a non-convex
//! stretch is never optimal to sail at: alternating the two hull speeds costs less).

/// A power curve `P(u)` for `0 <= u <= max_speed_mps()`.
pub trait PowerModel: Send + Sync {
    /// Total electrical power at water speed `speed_mps` (W).
    fn power_w(&self, speed_mps: f64) -> f64;
    /// Fastest speed through the water (m/s).
    fn max_speed_mps(&self) -> f64;
    /// Slowest speed through the water the vehicle may be flown at (m/s): zero for a vehicle
    /// that can hold station or drift; a torpedo's fins need a speed to steer.
    fn min_speed_mps(&self) -> f64 {
        0.0
    }
    /// Power at rest, `P(0)` (W): the hotel load.
    fn hotel_w(&self) -> f64 {
        self.power_w(0.0)
    }
    /// The cubic coefficient `c` when the model is `hotel + c u^3`, which has closed forms.
    fn cubic_coefficient(&self) -> Option<f64> {
        None
    }
    /// The right derivative `dP/du` at `u` (W per m/s). The default is a one-sided difference
    /// quotient of width 1e-7 m/s.
    fn slope_w_per_mps(&self, u: f64) -> f64 {
        let h = 1e-7;
        let b = (u + h).min(self.max_speed_mps());
        let a = b - h;
        (self.power_w(b) - self.power_w(a)) / h
    }
    /// `d^2P/du^2` at `u` (W per (m/s)^2), for Newton steps; zero where the curve is
    /// piecewise linear. The default differences [`Self::slope_w_per_mps`] over 1e-5 m/s.
    fn curvature(&self, u: f64) -> f64 {
        let h = 1e-5;
        let b = (u + h).min(self.max_speed_mps());
        (self.slope_w_per_mps(b) - self.slope_w_per_mps(b - h)) / h
    }
}

/// `P(u) = hotel + c u^3` (the paper's eq. 24, `c` lumping hull drag and propulsive efficiency).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cubic {
    /// Hotel load `p_ns` (W), >= 0.
    pub hotel_w: f64,
    /// `c` (W per (m/s)^3), > 0.
    pub coefficient: f64,
    /// Fastest speed through the water (m/s), > 0.
    pub max_speed_mps: f64,
}

impl PowerModel for Cubic {
    #[inline]
    fn power_w(&self, u: f64) -> f64 {
        self.hotel_w + self.coefficient * u * u * u
    }
    fn max_speed_mps(&self) -> f64 {
        self.max_speed_mps
    }
    fn hotel_w(&self) -> f64 {
        self.hotel_w
    }
    fn cubic_coefficient(&self) -> Option<f64> {
        Some(self.coefficient)
    }
    fn slope_w_per_mps(&self, u: f64) -> f64 {
        3.0 * self.coefficient * u * u
    }
    fn curvature(&self, u: f64) -> f64 {
        6.0 * self.coefficient * u
    }
}

/// Why a power table cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    /// Fewer than two rows.
    #[error("a power table needs at least 2 rows, got {0}")]
    TooShort(usize),
    /// A value is negative or not finite.
    #[error("row {row}: speed and power must be finite and >= 0 (got {speed_mps}, {power_w})")]
    Value {
        /// Row (1-based, after the header).
        row: usize,
        /// Speed.
        speed_mps: f64,
        /// Power.
        power_w: f64,
    },
    /// Speeds are not strictly increasing.
    #[error("row {row}: speeds must increase strictly ({speed_mps} m/s after {previous_mps} m/s)")]
    NotIncreasing {
        /// Row (1-based).
        row: usize,
        /// This speed.
        speed_mps: f64,
        /// The previous speed.
        previous_mps: f64,
    },
    /// Power falls as speed rises: not a physical propulsion curve.
    #[error("row {row}: power must not fall as speed rises ({power_w} W at {speed_mps} m/s after {previous_w} W)")]
    NotMonotone {
        /// Row (1-based).
        row: usize,
        /// Speed.
        speed_mps: f64,
        /// Power.
        power_w: f64,
        /// The previous power.
        previous_w: f64,
    },
}

/// A measured curve, interpolated linearly on its lower convex hull. The first speed is taken
/// as 0 if the table starts above it (the first power then counts as the hotel load); the
/// last speed is the fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    speeds_mps: Vec<f64>,
    powers_w: Vec<f64>,
    /// Number of points the convexification removed.
    removed: usize,
}

impl Table {
    /// Checks the rows (finite, >= 0, speeds strictly increasing, power non-decreasing) and
    /// keeps the lower convex hull.
    pub fn new(rows: &[(f64, f64)]) -> Result<Self, TableError> {
        if rows.len() < 2 {
            return Err(TableError::TooShort(rows.len()));
        }
        for (i, &(u, p)) in rows.iter().enumerate() {
            if !(u.is_finite() && p.is_finite() && u >= 0.0 && p >= 0.0) {
                return Err(TableError::Value {
                    row: i + 1,
                    speed_mps: u,
                    power_w: p,
                });
            }
            if i > 0 {
                let (u0, p0) = rows[i - 1];
                if u <= u0 {
                    return Err(TableError::NotIncreasing {
                        row: i + 1,
                        speed_mps: u,
                        previous_mps: u0,
                    });
                }
                if p < p0 {
                    return Err(TableError::NotMonotone {
                        row: i + 1,
                        speed_mps: u,
                        power_w: p,
                        previous_w: p0,
                    });
                }
            }
        }
        let mut pts: Vec<(f64, f64)> = rows.to_vec();
        if pts[0].0 > 0.0 {
            pts.insert(0, (0.0, pts[0].1));
        }
        // Lower convex hull (monotone chain): drop points above the chord of their neighbours.
        let mut hull: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
        for p in &pts {
            while hull.len() >= 2 {
                let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
                let cross = (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
                if cross <= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(*p);
        }
        let removed = pts.len() - hull.len();
        Ok(Self {
            speeds_mps: hull.iter().map(|p| p.0).collect(),
            powers_w: hull.iter().map(|p| p.1).collect(),
            removed,
        })
    }

    /// How many measured points lay above the convex hull and were dropped.
    pub fn points_removed_by_convexification(&self) -> usize {
        self.removed
    }

    /// The hull's points `(speed, power)`.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.speeds_mps
            .iter()
            .copied()
            .zip(self.powers_w.iter().copied())
    }
}

impl PowerModel for Table {
    #[inline]
    fn power_w(&self, u: f64) -> f64 {
        let s = &self.speeds_mps;
        let n = s.len();
        if u <= s[0] {
            return self.powers_w[0];
        }
        // Beyond the last point: extend the last slope (only reached by round-off).
        let i = match s.binary_search_by(|v| v.total_cmp(&u)) {
            Ok(i) => return self.powers_w[i],
            Err(i) => i.min(n - 1),
        };
        let (u0, u1) = (s[i - 1], s[i]);
        let (p0, p1) = (self.powers_w[i - 1], self.powers_w[i]);
        p0 + (p1 - p0) * (u - u0) / (u1 - u0)
    }
    fn max_speed_mps(&self) -> f64 {
        *self.speeds_mps.last().unwrap()
    }
    fn hotel_w(&self) -> f64 {
        self.powers_w[0]
    }
    /// The slope of the hull segment to the right of `u` (the last segment at the end).
    fn slope_w_per_mps(&self, u: f64) -> f64 {
        let s = &self.speeds_mps;
        let n = s.len();
        let i = s.partition_point(|v| *v <= u).clamp(1, n - 1);
        (self.powers_w[i] - self.powers_w[i - 1]) / (s[i] - s[i - 1])
    }
    fn curvature(&self, _u: f64) -> f64 {
        0.0
    }
}

/// A power model plus a constant extra load: the battery's leakage `alpha_b` (eq. 13 as
/// corrected: `E_lb = alpha_b t`) drains it like hotel power.
#[derive(Clone, Copy, Debug)]
pub struct WithLeakage<'a, P: ?Sized> {
    /// The vehicle's curve.
    pub inner: &'a P,
    /// Leakage (W).
    pub leakage_w: f64,
}

impl<P: PowerModel + ?Sized> PowerModel for WithLeakage<'_, P> {
    #[inline]
    fn power_w(&self, u: f64) -> f64 {
        self.inner.power_w(u) + self.leakage_w
    }
    fn max_speed_mps(&self) -> f64 {
        self.inner.max_speed_mps()
    }
    fn min_speed_mps(&self) -> f64 {
        self.inner.min_speed_mps()
    }
    fn hotel_w(&self) -> f64 {
        self.inner.hotel_w() + self.leakage_w
    }
    fn cubic_coefficient(&self) -> Option<f64> {
        self.inner.cubic_coefficient()
    }
    fn slope_w_per_mps(&self, u: f64) -> f64 {
        self.inner.slope_w_per_mps(u)
    }
    fn curvature(&self, u: f64) -> f64 {
        self.inner.curvature(u)
    }
}

/// A power curve within speed limits narrower than its own: a table measured beyond what the
/// operator allows (`power.max_speed_mps`), or a vehicle that cannot be flown slower than
/// `min_speed_mps` (a torpedo, `power.min_speed_mps` or its calibration): the same power,
/// narrower limits.
#[derive(Clone, Debug)]
pub struct Capped<P> {
    /// The curve.
    pub inner: P,
    /// The slowest water speed allowed (m/s), at least the curve's own.
    pub min_speed_mps: f64,
    /// The fastest water speed allowed (m/s), at most the curve's own.
    pub max_speed_mps: f64,
}

impl<P: PowerModel> PowerModel for Capped<P> {
    #[inline]
    fn power_w(&self, u: f64) -> f64 {
        self.inner.power_w(u)
    }
    fn max_speed_mps(&self) -> f64 {
        self.max_speed_mps
    }
    fn min_speed_mps(&self) -> f64 {
        self.min_speed_mps
    }
    fn hotel_w(&self) -> f64 {
        self.inner.hotel_w()
    }
    fn cubic_coefficient(&self) -> Option<f64> {
        self.inner.cubic_coefficient()
    }
    fn slope_w_per_mps(&self, u: f64) -> f64 {
        self.inner.slope_w_per_mps(u)
    }
    fn curvature(&self, u: f64) -> f64 {
        self.inner.curvature(u)
    }
}

/// A curve of the right shape at the wrong level, corrected from the vehicle's own telemetry:
/// `P'(u) = hotel_w + scale (P(u) - P(0))`, the hotel load measured and the propulsion scaled
/// (a heavier payload, a fouled hull, a motor of another efficiency keep the curve's shape).
/// Convex and monotone when `P` is, for `scale > 0`; the same speed limits.
#[derive(Clone, Copy, Debug)]
pub struct Rescaled<P> {
    /// The curve whose shape is kept.
    pub inner: P,
    /// The hotel load (W), `P'(0)`.
    pub hotel_w: f64,
    /// The factor on the propulsion power `P(u) - P(0)`, > 0.
    pub scale: f64,
}

impl<P: PowerModel> PowerModel for Rescaled<P> {
    #[inline]
    fn power_w(&self, u: f64) -> f64 {
        self.hotel_w + self.scale * (self.inner.power_w(u) - self.inner.hotel_w())
    }
    fn max_speed_mps(&self) -> f64 {
        self.inner.max_speed_mps()
    }
    fn min_speed_mps(&self) -> f64 {
        self.inner.min_speed_mps()
    }
    fn hotel_w(&self) -> f64 {
        self.hotel_w
    }
    fn cubic_coefficient(&self) -> Option<f64> {
        self.inner.cubic_coefficient().map(|c| c * self.scale)
    }
    fn slope_w_per_mps(&self, u: f64) -> f64 {
        self.scale * self.inner.slope_w_per_mps(u)
    }
    fn curvature(&self, u: f64) -> f64 {
        self.scale * self.inner.curvature(u)
    }
}

/// A shared curve is the curve.
impl<P: PowerModel + ?Sized> PowerModel for std::sync::Arc<P> {
    #[inline]
    fn power_w(&self, u: f64) -> f64 {
        (**self).power_w(u)
    }
    fn max_speed_mps(&self) -> f64 {
        (**self).max_speed_mps()
    }
    fn min_speed_mps(&self) -> f64 {
        (**self).min_speed_mps()
    }
    fn hotel_w(&self) -> f64 {
        (**self).hotel_w()
    }
    fn cubic_coefficient(&self) -> Option<f64> {
        (**self).cubic_coefficient()
    }
    fn slope_w_per_mps(&self, u: f64) -> f64 {
        (**self).slope_w_per_mps(u)
    }
    fn curvature(&self, u: f64) -> f64 {
        (**self).curvature(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rescaled_curve_moves_the_hotel_and_scales_the_propulsion() {
        let c = Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        };
        let r = Rescaled {
            inner: c,
            hotel_w: 35.0,
            scale: 1.5,
        };
        for u in [0.0, 0.7, 2.0] {
            let want = 35.0 + 36.0 * u * u * u;
            assert!((r.power_w(u) - want).abs() < 1e-12);
            assert!((r.slope_w_per_mps(u) - 108.0 * u * u).abs() < 1e-9);
        }
        assert_eq!(r.cubic_coefficient(), Some(36.0));
        assert_eq!((r.hotel_w(), r.max_speed_mps()), (35.0, 2.0));
    }

    #[test]
    fn table_is_checked_and_convexified() {
        assert!(matches!(
            Table::new(&[(0.0, 1.0)]),
            Err(TableError::TooShort(1))
        ));
        assert!(matches!(
            Table::new(&[(0.0, 10.0), (0.5, 9.0)]),
            Err(TableError::NotMonotone { row: 2, .. })
        ));
        assert!(matches!(
            Table::new(&[(0.5, 10.0), (0.5, 11.0)]),
            Err(TableError::NotIncreasing { row: 2, .. })
        ));
        // (1, 40) lies above the chord from (0.5, 15) to (1.5, 50): removed.
        let t = Table::new(&[(0.0, 10.0), (0.5, 15.0), (1.0, 40.0), (1.5, 50.0)]).unwrap();
        assert_eq!(t.points_removed_by_convexification(), 1);
        assert!((t.power_w(1.0) - 32.5).abs() < 1e-12);
        assert!((t.power_w(0.25) - 12.5).abs() < 1e-12);
        assert!((t.slope_w_per_mps(0.5) - 35.0).abs() < 1e-12);
        assert!((t.slope_w_per_mps(0.49) - 10.0).abs() < 1e-12);
        assert!((t.slope_w_per_mps(1.5) - 35.0).abs() < 1e-12);
        assert_eq!(t.max_speed_mps(), 1.5);
        // Starting above zero: the first power is the hotel load.
        let t = Table::new(&[(0.2, 20.0), (1.0, 44.0)]).unwrap();
        assert_eq!(t.hotel_w(), 20.0);
        assert_eq!(t.power_w(0.1), 20.0);
    }
}
