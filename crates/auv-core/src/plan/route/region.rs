//! Where a route may go: the search box, polygons of land or exclusion, and the geometry
//! a candidate leg is checked against.

/// A box in the plane, `(north, east)` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// South-west corner `(north, east)` (m).
    pub min_ned_m: [f64; 2],
    /// North-east corner `(north, east)` (m).
    pub max_ned_m: [f64; 2],
}

impl Region {
    /// Whether `p` is inside (edges included).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= self.min_ned_m[0]
            && p[0] <= self.max_ned_m[0]
            && p[1] >= self.min_ned_m[1]
            && p[1] <= self.max_ned_m[1]
    }
}

/// A polygon to avoid, its vertices `(north, east)` (m) in order (closed implicitly).
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    /// At least three vertices.
    pub vertices_ned_m: Vec<[f64; 2]>,
}

impl Polygon {
    /// Whether `p` is inside (even-odd rule).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let v = &self.vertices_ned_m;
        let mut inside = false;
        let mut j = v.len() - 1;
        for i in 0..v.len() {
            let (a, b) = (v[i], v[j]);
            if (a[1] > p[1]) != (b[1] > p[1])
                && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
            {
                inside = !inside;
            }
            j = i;
        }
        inside
    }

    /// Whether the segment `a -> b` touches the polygon (crosses an edge or lies inside).
    pub fn meets(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        if self.contains(a) || self.contains(b) {
            return true;
        }
        let v = &self.vertices_ned_m;
        (0..v.len()).any(|i| segments_cross(a, b, v[i], v[(i + 1) % v.len()]))
    }
}

pub(super) fn segments_cross(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let orient = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    let (d1, d2) = (orient(q1, q2, p1), orient(q1, q2, p2));
    let (d3, d4) = (orient(p1, p2, q1), orient(p1, p2, q2));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && !(d1 == 0.0 && d2 == 0.0 && d3 == 0.0 && d4 == 0.0)
}

/// Where the route may go: a region and polygons to avoid.
#[derive(Clone, Debug, Default)]
pub(crate) struct Geometry {
    pub(super) region: Option<Region>,
    pub(super) avoid: Vec<Polygon>,
}

impl Geometry {
    pub(crate) fn allows_point(&self, p: [f64; 2]) -> bool {
        self.region.is_none_or(|r| r.contains(p)) && !self.avoid.iter().any(|g| g.contains(p))
    }
    pub(crate) fn allows_leg(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        !self.avoid.iter().any(|g| g.meets(a, b))
    }
}
