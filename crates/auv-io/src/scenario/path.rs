//! `[path]`: the fixed path, as a straight line (`straight_m`), NED waypoints
//! (`waypoints_ned_m`) or geographic waypoints (`waypoints_geo`, `[lat, lon, depth]`: legs that
//! are geodesics on WGS-84, their NED waypoints on the local tangent plane at `origin_geo` or
//! the first waypoint), optionally flown out and back (`return_to_start`).

use super::positive;
use super::vec3;
use crate::toml_util::fixed;
use crate::InputError;
use auv_core::current::grid::LocalTangentPlane;
use auv_core::plan::path::Path;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPath {
    straight_m: Option<f64>,
    waypoints_ned_m: Option<Vec<Vec<f64>>>,
    waypoints_geo: Option<Vec<Vec<f64>>>,
    origin_geo: Option<Vec<f64>>,
    pub(crate) return_to_start: Option<bool>,
}

/// A geographic point's latitude within +-89 deg (the local tangent plane's reach) and
/// longitude within +-360 deg, else an error naming `key`.
pub(crate) fn check_lat_lon(src: &str, key: &str, lat: f64, lon: f64) -> Result<(), InputError> {
    if lat.abs() > 89.0 || lon.abs() > 360.0 {
        return Err(InputError::key(
            src,
            key,
            "latitude within +-89 deg, longitude within +-360 deg",
        ));
    }
    Ok(())
}

/// The local tangent plane of the path: `origin_geo`, else the first geographic waypoint.
pub(crate) fn parse_plane(src: &str, p: &RawPath) -> Result<Option<LocalTangentPlane>, InputError> {
    if let Some(o) = &p.origin_geo {
        let [lat, lon] = fixed::<2>(src, "path.origin_geo", o)?;
        if lat.abs() > 89.0 {
            return Err(InputError::key(
                src,
                "path.origin_geo",
                "latitude must be within +-89 deg",
            ));
        }
        return Ok(Some(LocalTangentPlane::new(lat, lon)));
    }
    match &p.waypoints_geo {
        Some(w) if !w.is_empty() => {
            let a = fixed::<3>(src, "path.waypoints_geo[0]", &w[0])?;
            Ok(Some(LocalTangentPlane::new(a[0], a[1])))
        }
        _ => Ok(None),
    }
}

/// The path as given (before `return_to_start`).
pub(crate) fn parse_path(src: &str, p: &RawPath) -> Result<Path, InputError> {
    if let Some(w) = &p.waypoints_geo {
        if p.straight_m.is_some() || p.waypoints_ned_m.is_some() {
            return Err(InputError::key(
                src,
                "path",
                "give one of straight_m, waypoints_ned_m or waypoints_geo",
            ));
        }
        let plane = parse_plane(src, p)?.ok_or_else(|| {
            InputError::key(src, "path.waypoints_geo", "needs at least 2 waypoints")
        })?;
        let pts = w
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let k = format!("path.waypoints_geo[{i}]");
                let [lat, lon, depth] = fixed::<3>(src, &k, q)?;
                check_lat_lon(src, &k, lat, lon)?;
                below_surface(src, &k, depth)?;
                Ok([lat, lon, depth])
            })
            .collect::<Result<Vec<_>, _>>()?;
        return Path::geodesic(plane, pts)
            .map_err(|e| InputError::key(src, "path.waypoints_geo", e.to_string()));
    }
    match (p.straight_m, &p.waypoints_ned_m) {
        (Some(_), Some(_)) => Err(InputError::key(
            src,
            "path",
            "give either straight_m or waypoints_ned_m, not both",
        )),
        (Some(l), None) => {
            let l = positive(src, "path.straight_m", l)?;
            Path::straight(l).map_err(|e| InputError::key(src, "path.straight_m", e.to_string()))
        }
        (None, Some(w)) => {
            let pts = w
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let k = format!("path.waypoints_ned_m[{i}]");
                    let v = vec3(src, &k, p)?;
                    below_surface(src, &k, v.z)?;
                    Ok(v)
                })
                .collect::<Result<Vec<_>, InputError>>()?;
            Path::new(pts).map_err(|e| InputError::key(src, "path.waypoints_ned_m", e.to_string()))
        }
        (None, None) => Err(InputError::key(
            src,
            "path",
            "needs straight_m, waypoints_ned_m or waypoints_geo",
        )),
    }
}

/// An underwater vehicle's waypoint is at or below the surface: depth (down) not negative.
fn below_surface(src: &str, key: &str, depth_m: f64) -> Result<(), InputError> {
    if depth_m < 0.0 {
        return Err(InputError::key(
            src,
            key,
            format!(
                "depth {depth_m} m is above the surface (depth is positive down; 0 at the surface)"
            ),
        ));
    }
    Ok(())
}
