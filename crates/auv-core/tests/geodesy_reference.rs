//! Geodesics against GeographicLib (Karney's Python implementation, 2.1): the distances,
//! azimuths and a point 37 % of the way of 94 pairs of points from 100 m to 15 000 km apart,
//! across the antimeridian, near the poles, on the equator and along meridians
//! (`tests/fixtures/geodesics.csv`, written by `tests/fixtures/make_geodesics.py`). The
//! tolerance is the issue's: 1 mm per 100 km (1e-8 of the distance), and 1 um at least.

use auv_core::current::grid::LocalTangentPlane;
use auv_core::geodesy::GeodesicLeg;
use auv_core::plan::path::Path;

fn rows() -> Vec<[f64; 10]> {
    let text = include_str!("../../../tests/fixtures/geodesics.csv");
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            v.try_into().unwrap()
        })
        .collect()
}

/// Distance (m) between two nearby points, for comparing positions.
fn apart_m(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let dlon = ((lon2 - lon1 + 180.0).rem_euclid(360.0) - 180.0).to_radians();
    let dn = (lat2 - lat1).to_radians() * 6.4e6;
    let de = dlon * 6.4e6 * lat1.to_radians().cos();
    dn.hypot(de)
}

fn angle_apart_deg(a: f64, b: f64) -> f64 {
    ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs()
}

#[test]
fn lengths_azimuths_and_points_match_geographiclib() {
    let rows = rows();
    assert!(rows.len() >= 90);
    for r in rows {
        let [lat1, lon1, lat2, lon2, s12, azi1, azi2, lat_f, lon_f, azi_f] = r;
        let tol_m = (1e-8 * s12).max(1e-6);
        let leg = GeodesicLeg::between(lat1, lon1, lat2, lon2);
        assert!(
            (leg.length_m() - s12).abs() <= tol_m,
            "{r:?}: {} m",
            leg.length_m()
        );
        // The same in both directions.
        let back = GeodesicLeg::between(lat2, lon2, lat1, lon1);
        assert!((back.length_m() - leg.length_m()).abs() <= tol_m, "{r:?}");
        // Azimuths at both ends (undefined at a pole: none of the pairs has one there).
        let start = leg.at(0.0);
        let end = leg.at(leg.length_m());
        assert!(angle_apart_deg(start.azimuth_deg(), azi1) < 1e-9, "{r:?}");
        assert!(angle_apart_deg(end.azimuth_deg(), azi2) < 1e-9, "{r:?}");
        // A point along it, from the interpolation table where the leg has one.
        let f = leg.at(0.37 * leg.length_m());
        let off = apart_m(f.lat_deg, f.lon_deg, lat_f, lon_f);
        assert!(off <= tol_m, "{r:?}: {off} m off");
        assert!(angle_apart_deg(f.azimuth_deg(), azi_f) < 1e-8, "{r:?}");
    }
}

/// A geographic path's length is the geodesics', whatever its plane's origin (the flat-Earth
/// path distorted it by 0.46 % on a 212 km leg, and more with a distant origin), the same
/// run backwards, and its points map back to the geodesic's latitude and longitude.
#[test]
fn geographic_paths_are_geodesics_whatever_the_origin() {
    for r in rows().into_iter().filter(|r| r[4] < 2.0e6) {
        let [lat1, lon1, lat2, lon2, s12, _, _, lat_f, lon_f, _] = r;
        let wp = vec![[lat1, lon1, 0.0], [lat2, lon2, 0.0]];
        let tol_m = (1e-8 * s12).max(1e-6);
        for (la0, lo0) in [(lat1, lon1), (0.5 * (lat1 + lat2), lon2), (0.0, 0.0)] {
            if la0.abs() > 89.0 {
                continue;
            }
            let plane = LocalTangentPlane::new(la0, lo0);
            let p = Path::geodesic(plane, wp.clone()).unwrap();
            assert!((p.length_m() - s12).abs() <= tol_m, "{r:?} at {la0} {lo0}");
            assert!((p.reversed().length_m() - s12).abs() <= tol_m, "{r:?}");
            // The position handed to a current field maps back to the geodesic's point.
            let q = p.position(0.37 * p.length_m());
            let (la, lo) = plane.to_geo(q.x, q.y);
            assert!(
                apart_m(la, lo, lat_f, lon_f) <= tol_m.max(1e-5),
                "{r:?}: {la} {lo}"
            );
        }
    }
}
