//! One-dimensional optima of the energy cost of distance, for a current that is steady where
//! the vehicle is. With water speed `u`, along-path current `w` (positive = favourable) and
//! cross-path current `w_perp`, the vehicle crabs to stay on the path and its ground speed is
//! `g(u) = w + sqrt(u^2 - w_perp^2)`. The range per joule is `g(u) / P(u)`; its maximum is
//! where `P'(u) g(u) = P(u) g'(u)`.
//!
//! - No current, `P = p + c u^3`: `u* = (p / 2c)^(1/3)` and `L_max = E (4 / (27 c p^2))^(1/3)`
//!   (the paper's eq. 28-29).
//! - Along-path current: `2c u^3 + 3c w u^2 - p = 0`, one positive root for every `w`
//!   (errata 4 of `docs/paper-notes.md`: eq. 30-31 as printed are wrong), found by Cardano's formula and
//!   polished by a bracketed Newton iteration, stable for strong favourable and adverse
//!   currents.
//! - Cross-path current or a measured curve: `g/P` is quasi-concave (concave over convex), so
//!   the sign of its derivative changes once; bisection on that sign finds the optimum to
//!   machine precision.
//!
//! `extra_w` adds to the hotel load: leakage, or the planner's value of time `mu` (the time
//! co-state of the optimal planner, see [`super::optimal`]).

use super::power::PowerModel;

/// The best speed for a current, and what it gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedChoice {
    /// Speed through the water (m/s).
    pub water_speed_mps: f64,
    /// Speed over ground along the path (m/s), > 0.
    pub ground_speed_mps: f64,
    /// Total power at that speed, including `extra_w` (W).
    pub power_w: f64,
}

impl SpeedChoice {
    /// Energy per metre of path (J/m).
    pub fn energy_per_m(&self) -> f64 {
        self.power_w / self.ground_speed_mps
    }
}

/// Along- and cross-path components of the current where the vehicle is.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathComponents {
    /// Component along the direction of travel (m/s), positive = favourable.
    pub along_mps: f64,
    /// Magnitude of the component perpendicular to the path (m/s), >= 0.
    pub cross_mps: f64,
}

impl PathComponents {
    /// Ground speed at water speed `u` when crabbing to stay on the path, or `None` if `u`
    /// cannot cancel the cross-path current.
    #[inline]
    pub fn ground_speed(&self, u: f64) -> Option<f64> {
        let s = u * u - self.cross_mps * self.cross_mps;
        if s < 0.0 {
            None
        } else {
            Some(self.along_mps + s.sqrt())
        }
    }

    /// The water speed that gives ground speed `g` (>= 0): `sqrt((g - w)^2 + w_perp^2)`.
    #[inline]
    pub fn water_speed_for(&self, g: f64) -> f64 {
        (g - self.along_mps).hypot(self.cross_mps)
    }

    /// Slowest water speed that makes headway, `u` with `g(u) = 0` or `w_perp`, whichever is
    /// larger.
    #[inline]
    pub fn min_headway_speed(&self) -> f64 {
        if self.along_mps > 0.0 {
            self.cross_mps
        } else {
            self.along_mps.hypot(self.cross_mps)
        }
    }
}

/// The vehicle cannot make headway: the current is stronger than its fastest speed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("no headway: along-path current {along_mps:.3} m/s, cross-path {cross_mps:.3} m/s, fastest water speed {max_speed_mps:.3} m/s")]
pub struct NoHeadway {
    /// Along-path current.
    pub along_mps: f64,
    /// Cross-path current.
    pub cross_mps: f64,
    /// The vehicle's fastest water speed.
    pub max_speed_mps: f64,
}

/// The speed that maximizes range with no current, `u* = (p / 2c)^(1/3)` (eq. 28).
///
/// ```
/// // The case study's anchor: 20 W hotel, c = 24 kg/m.
/// let u = auv_core::plan::best_speed::no_current_speed(20.0, 24.0);
/// assert!((u - 0.7469).abs() < 1e-4);
/// ```
pub fn no_current_speed(hotel_w: f64, c: f64) -> f64 {
    (hotel_w / (2.0 * c)).cbrt()
}

/// The maximal range with no current from an energy `energy_j`, `E (4 / (27 c p^2))^(1/3)`
/// (eq. 29).
pub fn no_current_range_m(energy_j: f64, hotel_w: f64, c: f64) -> f64 {
    energy_j * (4.0 / (27.0 * c * hotel_w * hotel_w)).cbrt()
}

/// The one positive root of `2c u^3 + 3c w u^2 - p = 0`: the range-optimal water speed in an
/// along-path current `w` (positive = favourable), `P = p + c u^3`, unbounded speed. For
/// `p <= 0` the optimum is to drift (`0`) in a favourable current and `-1.5 w` against it.
///
/// ```
/// use auv_core::plan::best_speed::{along_current_speed, no_current_speed};
/// // Faster against the current, slower with it (errata 4: eq. 30-31 as printed are wrong).
/// let still = no_current_speed(20.0, 24.0);
/// assert!(along_current_speed(20.0, 24.0, -0.2) > still);
/// assert!(along_current_speed(20.0, 24.0, 0.2) < still);
/// let u = along_current_speed(20.0, 24.0, -0.2);
/// assert!((2.0 * 24.0 * u.powi(3) + 3.0 * 24.0 * -0.2 * u * u - 20.0).abs() < 1e-9);
/// ```
pub fn along_current_speed(p: f64, c: f64, w: f64) -> f64 {
    if p <= 0.0 {
        return (-1.5 * w).max(0.0);
    }
    let f = |u: f64| (2.0 * c * u + 3.0 * c * w) * u * u - p;
    let df = |u: f64| 6.0 * c * u * (u + w);
    // Bracket: f(lo) < 0 <= f(hi) (see the module doc).
    let u0 = (p / (2.0 * c)).cbrt();
    let lo = (-w).max(0.0);
    let hi = u0 + (-1.5 * w).max(0.0);
    // Cardano on the depressed cubic y^3 + P y + Q = 0 with u = y - w/2.
    let pp = -0.75 * w * w;
    let qq = 0.25 * w * w * w - p / (2.0 * c);
    let disc = 0.25 * qq * qq + pp * pp * pp / 27.0;
    let y = if disc >= 0.0 {
        let half = -0.5 * qq;
        let a = (half + half.signum() * disc.sqrt()).cbrt();
        if a == 0.0 {
            0.0
        } else {
            a - pp / (3.0 * a)
        }
    } else {
        // Three real roots; the largest is the positive one.
        let m = 2.0 * (-pp / 3.0).sqrt();
        let arg = (3.0 * qq / (pp * m)).clamp(-1.0, 1.0);
        m * (arg.acos() / 3.0).cos()
    };
    let mut u = y - 0.5 * w;
    if !(u > lo && u < hi) {
        u = 0.5 * (lo + hi);
    }
    // Newton's method, bisecting when a step would leave the bracket.
    crate::numeric::safeguarded_newton((lo, hi), u, 100, (4.0 * f64::EPSILON, f64::EPSILON), |u| {
        (f(u), df(u))
    })
}

/// The range-optimal water speed for `power + extra_w` in a current, bounded by the vehicle's
/// fastest speed. Closed form for a cubic model with no cross current, bisection on the sign
/// of `d(g/P)/du` otherwise.
///
/// ```
/// use auv_core::plan::best_speed::{best_speed, PathComponents};
/// use auv_core::plan::power::Cubic;
/// let power = Cubic { hotel_w: 20.0, coefficient: 24.0, max_speed_mps: 2.0 };
/// // A cross current costs speed: the vehicle crabs to stay on the path.
/// let c = PathComponents { along_mps: 0.0, cross_mps: 0.3 };
/// let b = best_speed(&power, 0.0, c).unwrap();
/// assert!((b.ground_speed_mps - (b.water_speed_mps.powi(2) - 0.09).sqrt()).abs() < 1e-12);
/// // Against a current faster than the vehicle there is no headway.
/// let strong = PathComponents { along_mps: -2.5, cross_mps: 0.0 };
/// assert!(best_speed(&power, 0.0, strong).is_err());
/// ```
pub fn best_speed<P: PowerModel + ?Sized>(
    power: &P,
    extra_w: f64,
    c: PathComponents,
) -> Result<SpeedChoice, NoHeadway> {
    let u_max = power.max_speed_mps();
    let no_headway = NoHeadway {
        along_mps: c.along_mps,
        cross_mps: c.cross_mps,
        max_speed_mps: u_max,
    };
    let u_lo = c.min_headway_speed();
    if u_lo >= u_max {
        return Err(no_headway);
    }
    let choice = |u: f64| {
        let g = c.ground_speed(u).unwrap_or(0.0);
        SpeedChoice {
            water_speed_mps: u,
            ground_speed_mps: g,
            power_w: power.power_w(u) + extra_w,
        }
    };
    let u = match power.cubic_coefficient() {
        Some(k) if c.cross_mps == 0.0 => {
            along_current_speed(power.hotel_w() + extra_w, k, c.along_mps).clamp(u_lo, u_max)
        }
        _ => optimum_by_derivative(power, extra_w, c, u_lo, u_max),
    };
    // The vehicle's slowest speed: `g/P` is quasi-concave, so the best speed within the
    // limits is the unconstrained best raised to the slowest allowed.
    let u = u.max(power.min_speed_mps().min(u_max));
    let ch = choice(u);
    if ch.ground_speed_mps > 0.0 {
        Ok(ch)
    } else {
        Err(no_headway)
    }
}

/// The maximum of `g/(P + extra)` on `(u_lo, u_max]`, where `d(g/P)/du` has the sign of
/// `h(u) = g'(u) (P(u) + extra) - g(u) P'(u)`, positive then negative (quasi-concavity).
/// A Newton iteration on `h` (with `h' = g'' P - g P''`) kept inside a shrinking bracket,
/// bisecting whenever a step would leave it.
fn optimum_by_derivative<P: PowerModel + ?Sized>(
    power: &P,
    extra_w: f64,
    c: PathComponents,
    u_lo: f64,
    u_max: f64,
) -> f64 {
    let cc = c.cross_mps * c.cross_mps;
    let h_and_dh = |u: f64| {
        let s = (u * u - cc).max(0.0).sqrt();
        if s <= 0.0 {
            return (f64::INFINITY, 0.0);
        }
        let g = c.along_mps + s;
        let dg = u / s;
        let ddg = -cc / (s * s * s);
        let p = power.power_w(u) + extra_w;
        let dp = power.slope_w_per_mps(u);
        (dg * p - g * dp, ddg * p - g * power.curvature(u))
    };
    if h_and_dh(u_max).0 >= 0.0 {
        return u_max;
    }
    // `h` decreases: Newton on `-h`, which increases, kept inside the bracket.
    crate::numeric::safeguarded_newton(
        (u_lo, u_max),
        0.5 * (u_lo + u_max),
        200,
        (2.0 * f64::EPSILON, 2.0 * f64::EPSILON),
        |u| {
            let (h, dh) = h_and_dh(u);
            (-h, -dh)
        },
    )
}

/// The extra load `x` (W, on top of `power`) for which `u` is the range-optimal water speed:
/// from `d(g/P)/du = 0`, `P(u) + x = g(u) P'(u) / g'(u)`. Inverse of [`best_speed`] in its
/// `extra_w` for speeds inside `(min_headway_speed, max_speed)`.
pub fn extra_load_for_speed<P: PowerModel + ?Sized>(power: &P, u: f64, c: PathComponents) -> f64 {
    let s = (u * u - c.cross_mps * c.cross_mps).max(0.0).sqrt();
    let g = c.along_mps + s;
    let dg = if s > 0.0 { u / s } else { f64::INFINITY };
    g * power_slope(power, u) / dg - power.power_w(u)
}

/// `P'(u)`, the right derivative (see [`PowerModel::slope_w_per_mps`]).
#[inline]
fn power_slope<P: PowerModel + ?Sized>(power: &P, u: f64) -> f64 {
    power.slope_w_per_mps(u)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::power::{Cubic, Table};
    use proptest::prelude::*;

    /// Brute force, independent of the analytic derivative: a scan of the range per joule
    /// `g/P` for the best point, then bisection on the sign of its central difference
    /// (width 1e-6 m/s), which locates the maximum to about 1e-10 m/s.
    fn brute<P: PowerModel>(power: &P, c: PathComponents) -> f64 {
        let lo = c.min_headway_speed();
        let hi = power.max_speed_mps();
        let rate = |u: f64| {
            c.ground_speed(u)
                .map_or(f64::NEG_INFINITY, |g| g / power.power_w(u))
        };
        let n = 2000;
        let mut best = lo;
        let mut best_r = f64::NEG_INFINITY;
        for k in 1..=n {
            let u = lo + (hi - lo) * k as f64 / n as f64;
            let r = rate(u);
            if r > best_r {
                best_r = r;
                best = u;
            }
        }
        let step = (hi - lo) / n as f64;
        let (mut a, mut b) = ((best - step).max(lo), (best + step).min(hi));
        let h = 1e-6;
        let rising = |u: f64| rate((u + h).min(hi)) > rate((u - h).max(lo + 1e-300));
        if rising(b) {
            return b;
        }
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if rising(mid) {
                a = mid;
            } else {
                b = mid;
            }
        }
        0.5 * (a + b)
    }

    #[test]
    fn case_study_without_current() {
        let u = no_current_speed(20.0, 24.0);
        assert!((u - 0.7469).abs() < 5e-5, "{u}");
        let p = Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        };
        assert!((p.power_w(u) - 30.0).abs() < 1e-12);
        let l = no_current_range_m(1.728e6, 20.0, 24.0);
        assert!((l - 43_020.0).abs() < 10.0, "{l}");
        assert!((l - u * 1.728e6 / 30.0).abs() < 1e-6);
    }

    proptest! {
        /// The cubic's root satisfies the optimality condition and beats its neighbours.
        #[test]
        fn along_root_is_the_optimum(p in 0.1f64..500.0, c in 0.5f64..200.0, w in -3.0f64..3.0) {
            let u = along_current_speed(p, c, w);
            prop_assert!(u > 0.0 && u + w > 0.0);
            let f = (2.0 * c * u + 3.0 * c * w) * u * u - p;
            prop_assert!(f.abs() <= 1e-12 * (p + c * u * u * u + (3.0 * c * w * u * u).abs()), "residual {f}");
            let rate = |u: f64| (u + w) / (p + c * u * u * u);
            prop_assert!(rate(u) >= rate(u * (1.0 + 1e-6)) && rate(u) >= rate(u * (1.0 - 1e-6)));
        }

        /// Closed forms and the bisection agree with brute-force search to 1e-9 m/s.
        #[test]
        fn optima_match_brute_force(
            hotel in 1.0f64..100.0, c in 1.0f64..100.0, w in -0.9f64..0.9, wp in 0.0f64..0.9
        ) {
            let p = Cubic { hotel_w: hotel, coefficient: c, max_speed_mps: 2.0 };
            let comps = PathComponents { along_mps: w, cross_mps: wp };
            // The fastest water speed (2 m/s) beats any of these currents (|c| < 1.3 m/s): there
            // is always an optimum, and it must be found.
            let best = best_speed(&p, 0.0, comps);
            prop_assert!(best.is_ok(), "no optimum found for {:?}: {:?}", comps, best.err());
            let best = best.unwrap();
            let b = brute(&p, comps);
            prop_assert!((best.water_speed_mps - b).abs() < 1e-9 * (1.0 + b) + 1e-9,
                "{} vs brute {}", best.water_speed_mps, b);
            let along = PathComponents { along_mps: w, cross_mps: 0.0 };
            let closed = best_speed(&p, 0.0, along).unwrap();
            prop_assert!((closed.water_speed_mps - brute(&p, along)).abs() < 1e-9);
        }

        /// A table sampled from the cubic gives nearly the cubic's optimum.
        #[test]
        fn table_optimum_is_close_to_cubic(w in -0.5f64..0.5, wp in 0.0f64..0.4) {
            let cubic = Cubic { hotel_w: 20.0, coefficient: 24.0, max_speed_mps: 2.0 };
            let rows: Vec<(f64, f64)> = (0..=400).map(|k| {
                let u = k as f64 * 0.005;
                (u, cubic.power_w(u))
            }).collect();
            let t = Table::new(&rows).unwrap();
            let comps = PathComponents { along_mps: w, cross_mps: wp };
            let a = best_speed(&cubic, 0.0, comps).unwrap();
            let b = best_speed(&t, 0.0, comps).unwrap();
            prop_assert!((a.energy_per_m() - b.energy_per_m()).abs() < 1e-4 * a.energy_per_m());
            // Piecewise-linear power: the optimum sits at a table point or between.
            let bt = brute(&t, comps);
            let rate = |u: f64| comps.ground_speed(u).unwrap() / t.power_w(u);
            prop_assert!(rate(b.water_speed_mps) >= rate(bt) * (1.0 - 1e-12));
        }
    }

    #[test]
    fn extreme_currents_are_stable() {
        // Strong favourable current: u ~ sqrt(p / (3 c w)).
        let u = along_current_speed(20.0, 24.0, 50.0);
        assert!((u - (20.0f64 / (3.0 * 24.0 * 50.0)).sqrt()).abs() / u < 1e-3);
        // Strong adverse current: u -> 1.5 |w|.
        let u = along_current_speed(20.0, 24.0, -50.0);
        assert!(u > 50.0 && (u / 75.0 - 1.0).abs() < 1e-3, "{u}");
        let p = Cubic {
            hotel_w: 20.0,
            coefficient: 24.0,
            max_speed_mps: 2.0,
        };
        let e = best_speed(
            &p,
            0.0,
            PathComponents {
                along_mps: -2.5,
                cross_mps: 0.0,
            },
        );
        assert!(e.is_err());
        let e = best_speed(
            &p,
            0.0,
            PathComponents {
                along_mps: 0.5,
                cross_mps: 2.0,
            },
        );
        assert!(e.is_err());
        // Speed limit binds against a strong current.
        let b = best_speed(
            &p,
            0.0,
            PathComponents {
                along_mps: -1.5,
                cross_mps: 0.0,
            },
        )
        .unwrap();
        assert_eq!(b.water_speed_mps, 2.0);
    }
}
