//! The local tangent plane: NED metres about an origin to and from latitude and longitude
//! on the WGS-84 ellipsoid, as gridded and curvilinear currents and geographic paths need.

/// The WGS-84 ellipsoid's semi-major axis (m).
pub const WGS84_A: f64 = 6_378_137.0;
/// The WGS-84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;

/// A local tangent plane at a geodetic origin on the WGS-84 ellipsoid, in the flat-Earth
/// approximation (Fossen 2021, "flat-Earth navigation"): north and east are the latitude and
/// longitude offsets times the meridional and prime-vertical radii of curvature at the
/// origin. Good to about 1e-4 relative within tens of kilometres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalTangentPlane {
    /// Origin latitude (deg).
    pub lat0_deg: f64,
    /// Origin longitude (deg).
    pub lon0_deg: f64,
    m_per_deg_lat: f64,
    m_per_deg_lon: f64,
    deg_per_m_lat: f64,
    deg_per_m_lon: f64,
}

impl LocalTangentPlane {
    /// The plane at `(lat0, lon0)` (deg).
    pub fn new(lat0_deg: f64, lon0_deg: f64) -> Self {
        let e2 = WGS84_F * (2.0 - WGS84_F);
        let s = lat0_deg.to_radians().sin();
        let w = 1.0 - e2 * s * s;
        let rn = WGS84_A / w.sqrt();
        let rm = rn * (1.0 - e2) / w;
        let k = std::f64::consts::PI / 180.0;
        let (m_lat, m_lon) = (rm * k, rn * lat0_deg.to_radians().cos() * k);
        Self {
            lat0_deg,
            lon0_deg,
            m_per_deg_lat: m_lat,
            m_per_deg_lon: m_lon,
            deg_per_m_lat: 1.0 / m_lat,
            deg_per_m_lon: 1.0 / m_lon,
        }
    }
    /// NED north and east (m) of `(lat, lon)` (deg).
    #[inline]
    pub fn to_ned(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let mut dlon = lon_deg - self.lon0_deg;
        dlon = (dlon + 180.0).rem_euclid(360.0) - 180.0;
        (
            (lat_deg - self.lat0_deg) * self.m_per_deg_lat,
            dlon * self.m_per_deg_lon,
        )
    }
    /// Latitude and longitude (deg) of NED `(north, east)` (m).
    #[inline]
    pub fn to_geo(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        (
            self.lat0_deg + north_m * self.deg_per_m_lat,
            self.lon0_deg + east_m * self.deg_per_m_lon,
        )
    }
    /// Metres per degree of latitude and of longitude at the origin.
    pub fn metres_per_degree(&self) -> (f64, f64) {
        (self.m_per_deg_lat, self.m_per_deg_lon)
    }
}
