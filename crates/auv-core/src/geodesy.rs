//! Geodesics on the WGS-84 ellipsoid: the shortest path between two points of the Earth's
//! surface, its length and the position and azimuth at any distance along it, by Karney's
//! algorithms (C. F. F. Karney, "Algorithms for geodesics", J. Geodesy 87, 43-55, 2013; the
//! direct problem by his eq. 7-20 and the series in the third flattening `n`, the inverse by
//! Newton's method on the azimuth, eq. 33-45), through the pure-Rust port `geographiclib-rs`.
//! Accurate to about 15 nm for any pair of points; symmetric in its two ends to rounding.
//!
//! A leg between two waypoints given by latitude and longitude is a [`GeodesicLeg`]: the
//! planner's arc length along it is the geodesic distance, and the path's direction at each
//! point is the geodesic's azimuth there (not the straight line of a map projection).

use geographiclib_rs::{geodesic_capability as caps, Geodesic, GeodesicLine, InverseGeodesic};

/// The WGS-84 ellipsoid (semi-major axis 6 378 137 m, flattening 1/298.257223563).
pub fn wgs84() -> Geodesic {
    Geodesic::wgs84()
}

/// The geodesic distance (m) between `(lat1, lon1)` and `(lat2, lon2)` (deg) on WGS-84.
///
/// ```
/// // JFK to Singapore Changi: 15 347 512.941 m by GeographicLib 2.1 (Python).
/// let d = auv_core::geodesy::distance_m(40.64, -73.78, 1.36, 103.99);
/// assert!((d - 15_347_512.941).abs() < 1e-3);
/// ```
pub fn distance_m(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> f64 {
    wgs84().inverse(lat1_deg, lon1_deg, lat2_deg, lon2_deg)
}

/// A point on a geodesic: where it is and which way the geodesic runs there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoFix {
    /// Latitude (deg).
    pub lat_deg: f64,
    /// Longitude (deg; on a leg, continuous from its start: it may pass +-180).
    pub lon_deg: f64,
    /// Sine and cosine of the geodesic's azimuth (clockwise from north): its east and north
    /// components.
    pub azimuth_sin_cos: (f64, f64),
}

impl GeoFix {
    /// The geodesic's azimuth, clockwise from north (deg).
    pub fn azimuth_deg(&self) -> f64 {
        self.azimuth_sin_cos
            .0
            .atan2(self.azimuth_sin_cos.1)
            .to_degrees()
    }
}

/// The geodesic from one point to another.
///
/// Points along it come from a table of the direct problem's solutions every
/// [`GeodesicLeg::NODE_SPACING_M`] at most, with cubic Hermite interpolation between nodes in
/// latitude, longitude and the azimuth's sine and cosine, their derivatives along the geodesic
/// from its differential equations (`d phi/ds = cos alpha / M`,
/// `d lambda/ds = sin alpha / (N cos phi)`, `d alpha/ds = sin alpha tan phi / N`, with `M`, `N`
/// the meridional and prime-vertical radii of curvature): within 1 um of the direct solution
/// (a test holds it), at a fraction of its cost; beyond 80 deg of latitude the nodes are four
/// times closer. A leg that passes within a degree of a pole is evaluated by the direct
/// problem throughout.
#[derive(Clone, Debug)]
pub struct GeodesicLeg {
    line: GeodesicLine,
    length_m: f64,
    from: (f64, f64),
    to: (f64, f64),
    azimuth_end_deg: f64,
    /// Node spacing (m) and per node `[phi, lambda, sin alpha, cos alpha]` (rad) and their
    /// derivatives per metre; empty near a pole.
    spacing_m: f64,
    per_spacing: f64,
    nodes: Vec<[f64; 8]>,
}

/// `[phi, lambda, sin alpha, cos alpha]` and their derivatives along a geodesic (per metre),
/// at latitude `phi`, longitude `lambda` (rad, continuous) and azimuth `alpha` (deg).
fn node(lat_deg: f64, lon_rad: f64, azi_deg: f64) -> [f64; 8] {
    let e2 = crate::current::grid::WGS84_F * (2.0 - crate::current::grid::WGS84_F);
    let phi = lat_deg.to_radians();
    let (sp, cp) = phi.sin_cos();
    let (sa, ca) = azi_deg.to_radians().sin_cos();
    let w2 = 1.0 - e2 * sp * sp;
    let n = crate::current::grid::WGS84_A / w2.sqrt();
    let m = n * (1.0 - e2) / w2;
    let dalpha = sa * sp / (cp * n);
    [
        phi,
        lon_rad,
        sa,
        ca,
        ca / m,
        sa / (n * cp),
        ca * dalpha,
        -sa * dalpha,
    ]
}

/// The outputs asked of a geodesic line.
const OUT: u64 = caps::LATITUDE | caps::LONGITUDE | caps::AZIMUTH | caps::DISTANCE_IN;

impl GeodesicLeg {
    /// The geodesic from `(lat1, lon1)` to `(lat2, lon2)` (deg; latitudes within +-90). Two
    /// antipodal points have many geodesics: the one Karney's algorithm returns is taken.
    ///
    /// ```
    /// use auv_core::geodesy::GeodesicLeg;
    /// let leg = GeodesicLeg::between(36.0, -122.0, 36.5, -121.0);
    /// let mid = leg.at(leg.length_m() / 2.0);
    /// assert!((leg.at(leg.length_m()).lat_deg - 36.5).abs() < 1e-12);
    /// assert!(mid.azimuth_deg() > 50.0 && mid.azimuth_deg() < 60.0);
    /// ```
    pub fn between(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> Self {
        let g = wgs84();
        let (length_m, azi1, azi2, _a12): (f64, f64, f64, f64) =
            g.inverse(lat1_deg, lon1_deg, lat2_deg, lon2_deg);
        let line = GeodesicLine::new(&g, lat1_deg, lon1_deg, azi1, Some(OUT), None, None);
        let mut leg = Self {
            line,
            length_m,
            from: (lat1_deg, lon1_deg),
            to: (lat2_deg, lon2_deg),
            azimuth_end_deg: azi2,
            spacing_m: 0.0,
            per_spacing: 0.0,
            nodes: Vec::new(),
        };
        let table = |spacing_m: f64| {
            let n = (length_m / spacing_m).ceil().max(1.0) as usize;
            let h = length_m / n as f64;
            let nodes: Vec<[f64; 8]> = (0..=n)
                .map(|k| {
                    let fix = leg.direct(if k == n { length_m } else { k as f64 * h });
                    node(fix.0, fix.1.to_radians(), fix.2)
                })
                .collect();
            let top = nodes.iter().fold(0.0f64, |m, x| m.max(x[0].abs()));
            (h, nodes, top.to_degrees())
        };
        if length_m.is_finite() && length_m > 0.0 {
            let (mut h, mut nodes, top) = table(Self::NODE_SPACING_M);
            // The longitude's derivative grows as 1 / cos(phi): closer nodes at high latitude.
            if top > 80.0 {
                (h, nodes, _) = table(Self::NODE_SPACING_M / 4.0);
            }
            if top < 89.0 {
                leg.spacing_m = h;
                leg.per_spacing = 1.0 / h;
                leg.nodes = nodes;
            }
        }
        leg
    }

    /// The longest distance between the nodes of the interpolation table (m).
    pub const NODE_SPACING_M: f64 = 1000.0;

    /// Length (m).
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The point `s_m` metres from the start, from the interpolation table (within the leg;
    /// beyond its ends, and near a pole, by the direct problem: the geodesic goes on). The ends
    /// themselves are returned as given.
    pub fn at(&self, s_m: f64) -> GeoFix {
        let n = self.nodes.len();
        // Beyond the table (and at its ends, given exactly), the direct problem.
        if n < 2 || !(s_m > 0.0 && s_m < self.length_m) {
            return self.exact(s_m);
        }
        let h = self.spacing_m;
        let x = s_m * self.per_spacing;
        let k = (x as usize).min(n - 2);
        let t = x - k as f64;
        let (a, b) = (&self.nodes[k], &self.nodes[k + 1]);
        // Cubic Hermite basis.
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = (t3 - 2.0 * t2 + t) * h;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = (t3 - t2) * h;
        let f = |i: usize| h00 * a[i] + h10 * a[i + 4] + h01 * b[i] + h11 * b[i + 4];
        let (sa, ca) = (f(2), f(3));
        let norm = (sa * sa + ca * ca).sqrt();
        GeoFix {
            lat_deg: f(0).to_degrees(),
            lon_deg: f(1).to_degrees(),
            azimuth_sin_cos: (sa / norm, ca / norm),
        }
    }

    /// The point `s_m` metres from the start by Karney's direct problem (the ends as given).
    pub fn exact(&self, s_m: f64) -> GeoFix {
        let (lat, lon, azi) = self.direct(s_m);
        let (sa, ca) = azi.to_radians().sin_cos();
        GeoFix {
            lat_deg: lat,
            lon_deg: lon,
            azimuth_sin_cos: (sa, ca),
        }
    }

    /// Latitude, longitude (continuous from the start) and azimuth (deg) at `s_m`.
    fn direct(&self, s_m: f64) -> (f64, f64, f64) {
        if s_m == self.length_m {
            return (
                self.to.0,
                self.from.1 + wrap180(self.to.1 - self.from.1),
                self.azimuth_end_deg,
            );
        }
        let (_a12, lat, lon, azi, ..) = self.line._gen_position(false, s_m, OUT);
        if s_m == 0.0 {
            return (self.from.0, self.from.1, azi);
        }
        (lat, self.from.1 + wrap180(lon - self.from.1), azi)
    }
}

/// `x` (deg) in `[-180, 180)`.
fn wrap180(x: f64) -> f64 {
    (x + 180.0).rem_euclid(360.0) - 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_both_ways_and_ends_exact() {
        let a = GeodesicLeg::between(36.0, -123.0, 37.2, -121.1);
        let b = GeodesicLeg::between(37.2, -121.1, 36.0, -123.0);
        assert!((a.length_m() - b.length_m()).abs() < 1e-6);
        let end = a.at(a.length_m());
        assert_eq!((end.lat_deg, end.lon_deg), (37.2, -121.1));
        // A point along it is the same point from either end.
        let s = 0.3 * a.length_m();
        let (p, q) = (a.at(s), b.at(b.length_m() - s));
        assert!((p.lat_deg - q.lat_deg).abs() < 1e-10 && (p.lon_deg - q.lon_deg).abs() < 1e-10);
        let turn = (p.azimuth_deg() - (q.azimuth_deg() + 180.0)).rem_euclid(360.0);
        assert!(!(1e-8..=360.0 - 1e-8).contains(&turn), "{turn}");
    }

    /// The interpolation table gives the direct problem's points to 1 um and its azimuth to
    /// 1e-10 rad, on short and long legs, at high latitude and across the antimeridian.
    #[test]
    fn the_table_is_the_direct_problem() {
        let legs = [
            (36.0, -122.0, 36.5, -121.0),
            (35.95, -122.15, 36.1, -122.0),
            (-16.0, 179.5, -16.5, -179.5),
            (70.0, 10.0, 88.5, 60.0),
            (-60.0, -70.0, -33.0, 18.0),
            (0.0, 0.0, 0.0, 0.0015),
            (10.0, 20.0, 40.0, 140.0),
        ];
        for (la1, lo1, la2, lo2) in legs {
            let leg = GeodesicLeg::between(la1, lo1, la2, lo2);
            let l = leg.length_m();
            let mut worst = (0.0f64, 0.0f64);
            for i in 0..=997 {
                let s = l * i as f64 / 997.0;
                let (a, b) = (leg.at(s), leg.exact(s));
                let dn = (a.lat_deg - b.lat_deg).to_radians() * 6.4e6;
                let de =
                    (a.lon_deg - b.lon_deg).to_radians() * 6.4e6 * b.lat_deg.to_radians().cos();
                let da = (a.azimuth_sin_cos.0 - b.azimuth_sin_cos.0)
                    .hypot(a.azimuth_sin_cos.1 - b.azimuth_sin_cos.1);
                worst = (worst.0.max(dn.hypot(de)), worst.1.max(da));
            }
            assert!(
                worst.0 < 1e-6 && worst.1 < 1e-10,
                "{la1} {lo1} -> {la2} {lo2}: {worst:?}"
            );
        }
    }

    #[test]
    fn across_the_antimeridian_the_longitude_runs_on() {
        let leg = GeodesicLeg::between(-16.0, 179.5, -16.5, -179.5);
        assert!(leg.length_m() < 130e3, "{}", leg.length_m());
        let mid = leg.at(leg.length_m() / 2.0);
        assert!(mid.lon_deg > 179.9 && mid.lon_deg < 180.1, "{mid:?}");
        assert!((leg.at(leg.length_m()).lon_deg - 180.5).abs() < 1e-12);
    }
}
