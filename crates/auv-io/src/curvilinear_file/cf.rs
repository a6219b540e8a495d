//! CF curvilinear and projected grids: 2-D latitude and longitude, or projected x/y with a
//! `grid_mapping` (unprojected with proj4rs), the velocity rotated to east and north.

use super::*;

/// What a CF file on a curvilinear grid holds: the velocity variables and their 2-D
/// coordinates.
pub(super) struct CfCurvilinear {
    east: String,
    north: String,
    grid_relative: bool,
    coords: Coords,
}

/// Where a CF curvilinear grid's positions come from.
enum Coords {
    /// 2-D latitude and longitude variables.
    TwoD { lat: String, lon: String },
    /// 1-D projected `x`, `y` coordinates and the `grid_mapping` variable that says how.
    Projected {
        y: String,
        x: String,
        mapping: String,
    },
}

/// The velocity and 2-D coordinates of a CF curvilinear file, if it is one.
pub(super) fn cf_curvilinear(
    vars: &[NcVariable],
    names: Option<&[String]>,
) -> Option<CfCurvilinear> {
    let std_of = |v: &NcVariable| attr_str(v, "standard_name").unwrap_or_default();
    let by_std = |s: &str| vars.iter().find(|v| std_of(v) == s).map(|v| v.name.clone());
    let by_name = |ns: &[&str]| {
        ns.iter()
            .find_map(|n| vars.iter().find(|v| v.name == *n).map(|v| v.name.clone()))
    };
    let (e, n) = match names {
        Some(l) if l.len() >= 2 => (l[0].clone(), l[1].clone()),
        _ => (
            by_std("eastward_sea_water_velocity")
                .or_else(|| by_std("x_sea_water_velocity"))
                .or_else(|| by_std("sea_water_x_velocity"))
                .or_else(|| by_name(&["water_u", "uo", "u"]))?,
            by_std("northward_sea_water_velocity")
                .or_else(|| by_std("y_sea_water_velocity"))
                .or_else(|| by_std("sea_water_y_velocity"))
                .or_else(|| by_name(&["water_v", "vo", "v"]))?,
        ),
    };
    let ev = vars.iter().find(|v| v.name == e)?;
    let d = dims(ev);
    if d.len() < 2 {
        return None;
    }
    let grid_dims = [d[d.len() - 2].0.clone(), d[d.len() - 1].0.clone()];
    let two_d = |v: &NcVariable| {
        v.dimensions.len() == 2
            && v.dimensions[0].name == grid_dims[0]
            && v.dimensions[1].name == grid_dims[1]
    };
    let find = |std: &str, unit: &str| {
        let listed: Vec<String> = attr_str(ev, "coordinates")
            .map(|c| c.split_whitespace().map(String::from).collect())
            .unwrap_or_default();
        vars.iter()
            .filter(|v| two_d(v))
            .find(|v| {
                let u = attr_str(v, "units")
                    .unwrap_or_default()
                    .to_ascii_lowercase();
                (listed.contains(&v.name) || listed.is_empty())
                    && (std_of(v) == std || u.starts_with(unit))
            })
            .map(|v| v.name.clone())
    };
    let coords = match (
        find("latitude", "degrees_n"),
        find("longitude", "degrees_e"),
    ) {
        (Some(lat), Some(lon)) => Coords::TwoD { lat, lon },
        _ => {
            // Projected x/y with a grid mapping (and no 2-D coordinates).
            let mapping = attr_str(ev, "grid_mapping")?;
            let projected = |dim: &str, std: &str| {
                vars.iter()
                    .find(|v| v.name == dim && v.dimensions.len() == 1 && std_of(v) == std)
            };
            let y = projected(&grid_dims[0], "projection_y_coordinate")?;
            let x = projected(&grid_dims[1], "projection_x_coordinate")?;
            Coords::Projected {
                y: y.name.clone(),
                x: x.name.clone(),
                mapping,
            }
        }
    };
    let rel = |name: &str| {
        let s = vars
            .iter()
            .find(|v| v.name == name)
            .map(std_of)
            .unwrap_or_default();
        s.contains("x_sea_water_velocity")
            || s.contains("y_sea_water_velocity")
            || s.starts_with("sea_water_x_velocity")
            || s.starts_with("sea_water_y_velocity")
    };
    Some(CfCurvilinear {
        grid_relative: rel(&e) || rel(&n),
        east: e,
        north: n,
        coords,
    })
}

/// The PROJ string of a CF `grid_mapping` variable: the projections of CF Appendix F that
/// ocean models use, on the ellipsoid the variable gives (WGS-84 by default).
fn proj_string(file: &str, g: &NcVariable) -> Result<String, InputError> {
    let num = |k: &str| -> Option<Vec<f64>> {
        g.attributes
            .iter()
            .find(|a| a.name == k)
            .and_then(|a| a.value.as_f64_vec())
    };
    let one = |k: &str| num(k).and_then(|v| v.first().copied());
    let kind = attr_str(g, "grid_mapping_name").unwrap_or_default();
    // Where the scale is true: a standard parallel, or a scale factor at the origin.
    let true_scale = || match (
        one("standard_parallel"),
        one("scale_factor_at_projection_origin"),
    ) {
        (Some(ts), _) => format!(" +lat_ts={ts}"),
        (None, Some(k)) => format!(" +k_0={k}"),
        _ => String::new(),
    };
    let mut p = match kind.as_str() {
        "polar_stereographic" => {
            let lat0 = one("latitude_of_projection_origin").unwrap_or(90.0);
            let lon0 = one("straight_vertical_longitude_from_pole")
                .or_else(|| one("longitude_of_projection_origin"))
                .unwrap_or(0.0);
            format!("+proj=stere +lat_0={lat0} +lon_0={lon0}{}", true_scale())
        }
        "stereographic" => format!(
            "+proj=stere +lat_0={} +lon_0={} +k_0={}",
            one("latitude_of_projection_origin").unwrap_or(0.0),
            one("longitude_of_projection_origin").unwrap_or(0.0),
            one("scale_factor_at_projection_origin").unwrap_or(1.0)
        ),
        "lambert_conformal_conic" | "albers_conical_equal_area" => {
            let sp = num("standard_parallel").unwrap_or_default();
            let (l1, l2) = match sp.as_slice() {
                [a] => (*a, *a),
                [a, b, ..] => (*a, *b),
                [] => return Err(err(file, format!("grid mapping `{}`: no standard_parallel", g.name))),
            };
            format!(
                "+proj={} +lat_1={l1} +lat_2={l2} +lat_0={} +lon_0={}",
                if kind.starts_with("lambert") { "lcc" } else { "aea" },
                one("latitude_of_projection_origin").unwrap_or(l1),
                one("longitude_of_central_meridian").unwrap_or(0.0)
            )
        }
        "transverse_mercator" => format!(
            "+proj=tmerc +lat_0={} +lon_0={} +k_0={}",
            one("latitude_of_projection_origin").unwrap_or(0.0),
            one("longitude_of_central_meridian").unwrap_or(0.0),
            one("scale_factor_at_central_meridian").unwrap_or(1.0)
        ),
        "mercator" => format!(
            "+proj=merc +lon_0={}{}",
            one("longitude_of_projection_origin").unwrap_or(0.0),
            true_scale()
        ),
        "lambert_azimuthal_equal_area" => format!(
            "+proj=laea +lat_0={} +lon_0={}",
            one("latitude_of_projection_origin").unwrap_or(0.0),
            one("longitude_of_projection_origin").unwrap_or(0.0)
        ),
        other => {
            return Err(err(
                file,
                format!(
                    "grid mapping `{}` is `{other}`: without 2-D latitude/longitude in the file, the projections read are polar_stereographic, stereographic, lambert_conformal_conic, albers_conical_equal_area, transverse_mercator, mercator and lambert_azimuthal_equal_area",
                    g.name
                ),
            ))
        }
    };
    p += &format!(
        " +x_0={} +y_0={}",
        one("false_easting").unwrap_or(0.0),
        one("false_northing").unwrap_or(0.0)
    );
    match (
        one("earth_radius"),
        one("semi_major_axis"),
        one("inverse_flattening"),
        one("semi_minor_axis"),
    ) {
        (Some(r), ..) => p += &format!(" +R={r}"),
        (None, Some(a), Some(rf), _) if rf > 0.0 => p += &format!(" +a={a} +rf={rf}"),
        (None, Some(a), _, Some(b)) => p += &format!(" +a={a} +b={b}"),
        (None, Some(a), None, None) => p += &format!(" +R={a}"),
        _ => p += " +ellps=WGS84",
    }
    Ok(p + " +units=m +no_defs")
}

/// Latitude and longitude (deg) of every node of a projected grid, by the inverse of its
/// CF grid mapping (`proj4rs`), and the PROJ string used.
fn unproject(
    nc: &NcFile,
    file: &str,
    y: &str,
    x: &str,
    mapping: &str,
) -> Result<(Vec<f64>, Vec<f64>, String), InputError> {
    let g = nc.variable(mapping).map_err(|_| {
        err(
            file,
            format!("the grid mapping variable `{mapping}` is not in the file"),
        )
    })?;
    let p = proj_string(file, g)?;
    let from = proj4rs::proj::Proj::from_proj_string(&p)
        .map_err(|e| err(file, format!("grid mapping `{mapping}` ({p}): {e}")))?;
    let to = proj4rs::proj::Proj::from_proj_string("+proj=longlat +ellps=WGS84 +no_defs")
        .map_err(|e| err(file, format!("the geographic frame: {e}")))?;
    let scale = |v: &str| -> Result<f64, InputError> {
        let u = nc
            .variable(v)
            .ok()
            .and_then(|c| attr_str(c, "units"))
            .unwrap_or_else(|| "m".into())
            .to_ascii_lowercase();
        match u.as_str() {
            "m" | "meter" | "meters" | "metre" | "metres" => Ok(1.0),
            "km" | "kilometer" | "kilometers" | "kilometre" | "kilometres" => Ok(1000.0),
            other => Err(err(
                file,
                format!("projected coordinate `{v}` in `{other}` (m or km are read)"),
            )),
        }
    };
    let (sy, sx) = (scale(y)?, scale(x)?);
    let (ys, xs) = (read_all(nc, file, y)?, read_all(nc, file, x)?);
    let (mut lat, mut lon) = (
        Vec::with_capacity(ys.len() * xs.len()),
        Vec::with_capacity(ys.len() * xs.len()),
    );
    for yv in &ys {
        for xv in &xs {
            let mut pt = (xv * sx, yv * sy, 0.0);
            proj4rs::transform::transform(&from, &to, &mut pt).map_err(|e| {
                err(file, format!("grid mapping `{mapping}`: the point x = {xv}, y = {yv} has no latitude/longitude ({e})"))
            })?;
            lon.push(pt.0.to_degrees());
            lat.push(pt.1.to_degrees());
        }
    }
    Ok((lat, lon, p))
}

/// A CF file on a curvilinear grid: `(time, depth, y, x)` (time and depth optional).
pub(super) fn cf_grid(
    nc: &NcFile,
    name: &str,
    start: &DateTime,
    cf: CfCurvilinear,
    plane: LocalTangentPlane,
    window: Option<Window>,
) -> Result<(Gridded, GridInfo), InputError> {
    let ev = nc
        .variable(&cf.east)
        .map_err(|e| err(name, e.to_string()))?;
    let nv = nc
        .variable(&cf.north)
        .map_err(|e| err(name, e.to_string()))?;
    let d = dims(ev);
    if dims(nv) != d {
        return Err(err(
            name,
            format!("`{}` and `{}` have different dimensions", cf.east, cf.north),
        ));
    }
    let (ny, nx) = (d[d.len() - 2].1, d[d.len() - 1].1);
    if ny < 2 || nx < 2 {
        return Err(err(
            name,
            format!("a curvilinear grid of {ny} x {nx} nodes is too small to interpolate"),
        ));
    }
    let (lat, lon, coord_names, proj) = match &cf.coords {
        Coords::TwoD { lat, lon } => (
            read_all(nc, name, lat)?,
            read_all(nc, name, lon)?,
            format!("`{lat}`, `{lon}`"),
            None,
        ),
        Coords::Projected { y, x, mapping } => {
            let (la, lo, how) = unproject(nc, name, y, x, mapping)?;
            (la, lo, format!("from `{x}`, `{y}` by {how}"), Some(how))
        }
    };
    if lat.len() != ny * nx || lon.len() != ny * nx {
        return Err(err(
            name,
            format!("the coordinates are not on the velocity's {ny} x {nx} grid"),
        ));
    }
    if lat.iter().chain(&lon).any(|x| !x.is_finite()) || lat.iter().any(|x| x.abs() > 90.0) {
        return Err(err(
            name,
            format!("the coordinates ({coord_names}) hold values that are not positions"),
        ));
    }
    // The leading dimensions: time and depth, in that order.
    let lead = &d[..d.len() - 2];
    let mut t_dim: Option<usize> = None;
    let mut z_dim: Option<usize> = None;
    for (k, (dn, _)) in lead.iter().enumerate() {
        let c = nc.variable(dn).ok();
        let units = c
            .and_then(|c| attr_str(c, "units"))
            .unwrap_or_default()
            .to_ascii_lowercase();
        let std = c
            .and_then(|c| attr_str(c, "standard_name"))
            .unwrap_or_default();
        let axis = c
            .and_then(|c| attr_str(c, "axis"))
            .unwrap_or_default()
            .to_ascii_lowercase();
        if units.contains(" since ") || std == "time" || axis == "t" {
            t_dim = Some(k);
        } else if std == "depth"
            || std == "altitude"
            || axis == "z"
            || ["depth", "lev", "level", "z", "deptht"].contains(&dn.to_ascii_lowercase().as_str())
        {
            z_dim = Some(k);
        } else {
            return Err(err(
                name,
                format!("dimension `{dn}` of `{}` is not time or depth", cf.east),
            ));
        }
    }
    if matches!((t_dim, z_dim), (Some(a), Some(b)) if a > b) {
        return Err(err(
            name,
            format!(
                "`{}` has depth before time: (time, depth, y, x) is read",
                cf.east
            ),
        ));
    }
    let (t_all, time_units, calendar) = match t_dim {
        Some(k) => {
            let tv = nc.variable(&lead[k].0).map_err(|_| {
                err(
                    name,
                    format!("dimension `{}` has no coordinate variable", lead[k].0),
                )
            })?;
            let raw = read_all(nc, name, &lead[k].0)?;
            times(name, tv, &raw, start)?
        }
        None => (vec![0.0], "none".into(), "standard".into()),
    };
    let depths = match z_dim {
        Some(k) => {
            let zv = nc.variable(&lead[k].0).map_err(|_| {
                err(
                    name,
                    format!("dimension `{}` has no coordinate variable", lead[k].0),
                )
            })?;
            let up = attr_str(zv, "positive").is_some_and(|p| p.eq_ignore_ascii_case("up"))
                || attr_str(zv, "standard_name").as_deref() == Some("altitude");
            let raw = read_all(nc, name, &lead[k].0)?;
            raw.iter()
                .map(|z| if up { -z } else { *z })
                .collect::<Vec<f64>>()
        }
        None => vec![0.0],
    };
    let reversed = depths.len() > 1 && depths[0] > depths[depths.len() - 1];
    let (t0, t1) = match window {
        Some(w) if t_all.len() > 1 => cover(&t_all, w.time.0, w.time.1),
        _ => (0, t_all.len()),
    };
    let bx = crop(name, &lat, &lon, ny, nx, window)?;
    let (j0, j1, i0, i1) = bx;
    let (cy, cx) = (j1 - j0, i1 - i0);
    let mut ranges = Vec::new();
    if t_dim.is_some() {
        ranges.push((t0, t1));
    }
    if z_dim.is_some() {
        ranges.push((0, depths.len()));
    }
    ranges.push((j0, j1));
    ranges.push((i0, i1));
    let ue = read_slice(nc, name, &cf.east, &ranges)?;
    let vn = read_slice(nc, name, &cf.north, &ranges)?;
    let (latc, lonc) = (cropped(&lat, nx, bx), cropped(&lon, nx, bx));
    // The angle of the grid's x direction from east, from the coordinates.
    let angle: Vec<f64> = if cf.grid_relative {
        (0..cy * cx)
            .map(|q| {
                let i = q % cx;
                let (a, b) = (
                    if i > 0 { q - 1 } else { q },
                    if i + 1 < cx { q + 1 } else { q },
                );
                let dlat = latc[b] - latc[a];
                let dlon = (lonc[b] - lonc[a] + 180.0).rem_euclid(360.0) - 180.0;
                // Metres per degree on WGS-84 at the node.
                let (m_lat, m_lon) = LocalTangentPlane::new(latc[q], lonc[q]).metres_per_degree();
                (dlat * m_lat).atan2(dlon * m_lon)
            })
            .collect()
    } else {
        vec![0.0; cy * cx]
    };
    let nt = t1 - t0;
    let nk = depths.len();
    let nodes = cy * cx;
    let bound = crate::limits::limit_for("velocity_mps").max_abs;
    let mut east = vec![f64::NAN; nt * nk * nodes];
    let mut north = vec![f64::NAN; nt * nk * nodes];
    for it in 0..nt {
        for k in 0..nk {
            let kk = if reversed { nk - 1 - k } else { k };
            for (q, ang) in angle.iter().enumerate() {
                let src = (it * nk + k) * nodes + q;
                let (u, v) = (ue[src], vn[src]);
                if u.abs() > bound || v.abs() > bound {
                    return Err(err(
                        name,
                        format!(
                            "a velocity of {} m/s: not one any ocean has (bound {bound} m/s)",
                            crate::limits::num(u.abs().max(v.abs()))
                        ),
                    ));
                }
                let (sa, ca) = ang.sin_cos();
                let out = (it * nk + kk) * nodes + q;
                east[out] = u * ca - v * sa;
                north[out] = u * sa + v * ca;
            }
        }
    }
    let mut zs = depths.clone();
    if reversed {
        zs.reverse();
    }
    let ax = |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|e| err(name, e.to_string()));
    let masked_fraction =
        east.iter().filter(|x| x.is_nan()).count() as f64 / east.len().max(1) as f64;
    let mut grid = CurvilinearGrid::new(
        cy,
        cx,
        latc,
        lonc,
        ax("time", t_all[t0..t1].to_vec())?,
        Levels::Fixed(ax("depth", zs.clone())?),
        east,
        north,
        plane,
    )
    .map_err(|e| err(name, e.to_string()))?;
    if ["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
        if let Some(s0) = start.unix_seconds() {
            grid = grid.with_mission_start_unix(s0);
        }
    }
    let mapping = attr_str(ev, "grid_mapping")
        .and_then(|m| {
            nc.variable(&m)
                .ok()
                .and_then(|v| attr_str(v, "grid_mapping_name"))
        })
        .map(|m| format!(" on a {m} projection"))
        .unwrap_or_default();
    let info = GridInfo {
        format: format_name(nc),
        variables: vec![cf.east, cf.north],
        lat: with_count(span(&lat), ny),
        lon: with_count(span(&lon), nx),
        depth: (zs[0], zs[zs.len() - 1], zs.len()),
        time: (t_all[0], t_all[t_all.len() - 1], t_all.len()),
        time_units,
        calendar,
        masked_fraction,
        time_in_file: t_dim.is_some(),
        depth_in_file: z_dim.is_some(),
        members: 1,
        grid: Some(format!(
            "curvilinear{mapping}, {ny} x {nx} nodes, {} ({coord_names}){}",
            if proj.is_some() {
                "latitude/longitude computed"
            } else {
                "2-D latitude/longitude"
            },
            if cf.grid_relative {
                "; velocities along the grid's axes rotated to east/north"
            } else {
                ""
            }
        )),
    };
    Ok((Gridded::Curvilinear(grid), info))
}
