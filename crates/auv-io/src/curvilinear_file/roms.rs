//! ROMS and CROCO history files on their C-grid: u and v from their staggered points to the
//! rho points, rotated by `angle` to east and north, at the depths of the s-levels
//! ([`auv_core::current::curvilinear::RomsTransform`]) at each time.

use super::*;

/// ROMS and CROCO native output.
pub(super) fn roms(
    nc: &NcFile,
    name: &str,
    start: &DateTime,
    grid_file: Option<&Path>,
    plane: LocalTangentPlane,
    window: Option<Window>,
) -> Result<(Gridded, GridInfo), InputError> {
    let what = "ROMS/CROCO file";
    let grid_nc;
    let (g, gname) = match grid_file {
        Some(p) => {
            grid_nc = NcFile::open(p).map_err(|e| {
                InputError::key(
                    name,
                    "current.grid_file",
                    format!("cannot read {} as NetCDF: {e}", p.display()),
                )
            })?;
            (&grid_nc, p.display().to_string())
        }
        None => (nc, name.to_string()),
    };
    let hint = if grid_file.is_none() {
        " (CROCO keeps the grid in its own file: name it with grid_file)"
    } else {
        ""
    };
    let missing = |v: &str, why: &str| err(&gname, format!("{what}: no `{v}` ({why}){hint}"));
    let need = |v: &str, why: &str| -> Result<Vec<f64>, InputError> {
        if g.variable(v).is_err() {
            return Err(missing(v, why));
        }
        read_all(g, &gname, v)
    };
    let lat_why = "the rho points' latitude";
    let lat_v = g
        .variable("lat_rho")
        .map_err(|_| missing("lat_rho", lat_why))?;
    let gd = dims(lat_v);
    if gd.len() != 2 {
        return Err(err(&gname, format!("{what}: `lat_rho` is not 2-D")));
    }
    let (ny, nx) = (gd[0].1, gd[1].1);
    if ny < 2 || nx < 2 {
        return Err(err(
            &gname,
            format!("{what}: a grid of {ny} x {nx} rho points is too small to interpolate"),
        ));
    }
    let lat = need("lat_rho", lat_why)?;
    let lon = need("lon_rho", "the rho points' longitude")?;
    let h = need("h", "the bathymetry, for the s-levels' depths")?;
    let angle = if g.variable("angle").is_ok() {
        read_all(g, &gname, "angle")?
    } else {
        vec![0.0; ny * nx]
    };
    let mask = if g.variable("mask_rho").is_ok() {
        read_all(g, &gname, "mask_rho")?
    } else {
        vec![1.0; ny * nx]
    };
    for (v, a) in [
        ("lon_rho", &lon),
        ("h", &h),
        ("angle", &angle),
        ("mask_rho", &mask),
    ] {
        if a.len() != ny * nx {
            return Err(err(
                &gname,
                format!("{what}: `{v}` is not on the rho points ({ny} x {nx})"),
            ));
        }
    }
    if lat.iter().chain(&lon).any(|x| !x.is_finite()) || lat.iter().any(|x| x.abs() > 90.0) {
        return Err(err(
            &gname,
            format!("{what}: `lat_rho`/`lon_rho` hold values that are not positions"),
        ));
    }
    // Velocities.
    let (uv, vv) = match (nc.variable("u"), nc.variable("v")) {
        (Ok(u), Ok(v)) => (u, v),
        _ => {
            return Err(err(
                name,
                format!("{what}: no `u` and `v` (3-D velocities on the u- and v-points)"),
            ))
        }
    };
    let (ud, vd) = (dims(uv), dims(vv));
    if ud.len() != 4 || vd.len() != 4 {
        return Err(err(
            name,
            format!(
                "{what}: `u` and `v` must be (time, s_rho, eta, xi); `u` has {:?}",
                ud.iter().map(|d| &d.0).collect::<Vec<_>>()
            ),
        ));
    }
    let n = ud[1].1;
    if ud[2].1 != ny || ud[3].1 != nx - 1 || vd[2].1 != ny - 1 || vd[3].1 != nx {
        return Err(err(
            name,
            format!(
                "{what}: `u` is {} x {} and `v` {} x {}, not on the u- and v-points of a {ny} x {nx} rho grid ({ny} x {}, {} x {nx})",
                ud[2].1, ud[3].1, vd[2].1, vd[3].1, nx - 1, ny - 1
            ),
        ));
    }
    // s-coordinates.
    let s = parameter(nc, &["s_rho", "sc_r"])
        .ok_or_else(|| err(name, format!("{what}: no `s_rho` (or CROCO's `sc_r`)")))?;
    let cs = parameter(nc, &["Cs_r"])
        .ok_or_else(|| err(name, format!("{what}: no `Cs_r` (the stretching curve)")))?;
    let hc = parameter(nc, &["hc"])
        .and_then(|v| v.first().copied())
        .ok_or_else(|| err(name, format!("{what}: no `hc` (the critical depth)")))?;
    let vt = match parameter(nc, &["Vtransform"]).and_then(|v| v.first().copied()) {
        Some(v) => v,
        None => match nc
            .global_attribute("VertCoordType")
            .ok()
            .and_then(|a| a.value.as_string())
        {
            Some(t) if t.trim().eq_ignore_ascii_case("NEW") => 2.0,
            _ => 1.0,
        },
    };
    if vt != 1.0 && vt != 2.0 {
        return Err(err(
            name,
            format!("{what}: Vtransform {vt} (1 and 2 are read)"),
        ));
    }
    let transform = if vt == 1.0 {
        auv_core::current::curvilinear::RomsTransform::One
    } else {
        auv_core::current::curvilinear::RomsTransform::Two
    };
    if s.len() != n || cs.len() != n {
        return Err(err(
            name,
            format!(
                "{what}: `s_rho`/`Cs_r` have {}/{} values for {n} levels",
                s.len(),
                cs.len()
            ),
        ));
    }
    if s.iter().chain(&cs).any(|x| !(-1.0..=0.0).contains(x)) || hc.is_nan() || hc < 0.0 {
        return Err(err(
            name,
            format!("{what}: s_rho and Cs_r must lie in [-1, 0] and hc be at least 0"),
        ));
    }
    // Time.
    let tname = ud[0].0.clone();
    let tvar = ["ocean_time", "time", "scrum_time", tname.as_str()]
        .iter()
        .filter_map(|t| nc.variable(t).ok())
        .find(|v| v.dimensions.len() == 1 && v.dimensions[0].name == tname)
        .ok_or_else(|| {
            err(
                name,
                format!("{what}: no time variable on dimension `{tname}` (ocean_time, time)"),
            )
        })?;
    let raw_t = read_all(nc, name, &tvar.name)?;
    let (t_all, time_units, calendar) = times(name, tvar, &raw_t, start)?;
    let (t0, t1) = match window {
        Some(w) if t_all.len() > 1 => cover(&t_all, w.time.0, w.time.1),
        _ => (0, t_all.len()),
    };
    let tsel = t_all[t0..t1].to_vec();
    let nt = tsel.len();
    // The part of the grid needed.
    let bx = crop(name, &lat, &lon, ny, nx, window)?;
    let (j0, j1, i0, i1) = bx;
    let (cy, cx) = (j1 - j0, i1 - i0);
    let (ui0, ui1) = (i0.saturating_sub(1), i1.min(nx - 1));
    let (vj0, vj1) = (j0.saturating_sub(1), j1.min(ny - 1));
    let u = read_slice(nc, name, "u", &[(t0, t1), (0, n), (j0, j1), (ui0, ui1)])?;
    let v = read_slice(nc, name, "v", &[(t0, t1), (0, n), (vj0, vj1), (i0, i1)])?;
    let zeta = if nc.variable("zeta").is_ok() {
        read_slice(nc, name, "zeta", &[(t0, t1), (j0, j1), (i0, i1)])?
    } else {
        vec![0.0; nt * cy * cx]
    };
    let (latc, lonc, hcrop, angc, maskc) = (
        cropped(&lat, nx, bx),
        cropped(&lon, nx, bx),
        cropped(&h, nx, bx),
        cropped(&angle, nx, bx),
        cropped(&mask, nx, bx),
    );
    let bound = crate::limits::limit_for("velocity_mps").max_abs;
    let nodes = cy * cx;
    let (uw, vw) = (ui1 - ui0, i1 - i0);
    let mut east = vec![f64::NAN; nt * n * nodes];
    let mut north = vec![f64::NAN; nt * n * nodes];
    let mut depth = vec![0.0; nt * n * nodes];
    for it in 0..nt {
        for k in 0..n {
            // Stored top level first (depth increasing).
            let kk = n - 1 - k;
            for j in 0..cy {
                for i in 0..cx {
                    let q = j * cx + i;
                    let (gj, gi) = (j0 + j, i0 + i);
                    let hh = hcrop[q];
                    let z_eta = zeta[(it * cy + j) * cx + i];
                    let z_eta = if z_eta.is_finite() { z_eta } else { 0.0 };
                    let z = transform.height_m(s[k], cs[k], hc, hh, z_eta);
                    let out = (it * n + kk) * nodes + q;
                    depth[out] = if hh > 0.0 { -z } else { 0.0 };
                    if maskc[q] == 0.0 || hh.is_nan() || hh <= 0.0 {
                        continue;
                    }
                    // u at xi_u = gi - 1 and gi (the rho point between them), copied at the edges.
                    let ul = if gi >= 1 { Some(gi - 1) } else { None };
                    let ur = if gi < nx - 1 { Some(gi) } else { None };
                    let uat = |x: usize| u[((it * n + k) * cy + j) * uw + (x - ui0)];
                    let uu = mean_of(ul.map(uat), ur.map(uat));
                    let vl = if gj >= 1 { Some(gj - 1) } else { None };
                    let vr = if gj < ny - 1 { Some(gj) } else { None };
                    let vat = |y: usize| v[((it * n + k) * (vj1 - vj0) + (y - vj0)) * vw + i];
                    let vv_ = mean_of(vl.map(vat), vr.map(vat));
                    if uu.abs() > bound || vv_.abs() > bound {
                        return Err(err(
                            name,
                            format!("{what}: a velocity of {} m/s at rho point ({gj}, {gi}): not one any ocean has (bound {bound} m/s)", crate::limits::num(uu.abs().max(vv_.abs()))),
                        ));
                    }
                    let (sa, ca) = angc[q].sin_cos();
                    east[out] = uu * ca - vv_ * sa;
                    north[out] = uu * sa + vv_ * ca;
                }
            }
        }
    }
    let ax = |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|e| err(name, e.to_string()));
    let masked_fraction =
        east.iter().filter(|x| x.is_nan()).count() as f64 / east.len().max(1) as f64;
    let levels = Levels::Columns {
        levels: n,
        depth_m: depth.clone(),
        floor_m: hcrop.clone(),
    };
    let mut grid = CurvilinearGrid::new(
        cy,
        cx,
        latc.clone(),
        lonc.clone(),
        ax("time", tsel.clone())?,
        levels,
        east,
        north,
        plane,
    )
    .map_err(|e| err(name, format!("{what}: {e}")))?;
    if ["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
        if let Some(s0) = start.unix_seconds() {
            grid = grid.with_mission_start_unix(s0);
        }
    }
    let shallowest = depth
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(f64::INFINITY, f64::min);
    let deepest = h
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let info = GridInfo {
        format: format_name(nc),
        variables: vec!["u".into(), "v".into()],
        lat: with_count(span(&lat), ny),
        lon: with_count(span(&lon), nx),
        depth: (shallowest, deepest, n),
        time: (t_all[0], t_all[t_all.len() - 1], t_all.len()),
        time_units,
        calendar,
        masked_fraction,
        time_in_file: true,
        depth_in_file: n > 1,
        members: 1,
        grid: Some(format!(
            "ROMS/CROCO C-grid, {ny} x {nx} rho points, {n} s-levels (Vtransform {vt}, hc {hc} m), u and v averaged to the rho points and rotated by `angle`{}",
            if grid_file.is_some() { ", the grid from grid_file" } else { "" }
        )),
    };
    Ok((Gridded::Curvilinear(grid), info))
}
