//! The CSV layout of MBARI's LRAUV simulator: scattered points (time, latitude, longitude,
//! depth, u, v) gridded by moving least squares.

use super::*;

/// The LRAUV simulator's CSV (`elapsed_time_second, latitude_degree, longitude_degree,
/// depth_meter, eastward_sea_water_velocity_meter_per_sec,
/// northward_sea_water_velocity_meter_per_sec`), on a full grid or scattered; times are
/// mission seconds.
pub(super) fn load_lrauv_csv(
    path: &Path,
    plane: LocalTangentPlane,
) -> Result<(GridCurrent, GridInfo), InputError> {
    let name = path.display().to_string();
    // A file cut off in the middle of a row (a copy interrupted) would read its last number
    // short (`-0.` for `-0.12`): a CSV must end with its line.
    let bytes = std::fs::read(path).map_err(|e| err(&name, format!("cannot read: {e}")))?;
    if bytes.last().is_some_and(|b| *b != b'\n') {
        let line = bytes.iter().filter(|b| **b == b'\n').count() + 1;
        return Err(err(
            &name,
            format!(
                "line {line}: the file ends in the middle of a row (no final newline): truncated?"
            ),
        ));
    }
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| err(&name, format!("cannot read: {e}")))?;
    let headers = rdr
        .headers()
        .map_err(|e| err(&name, e.to_string()))?
        .clone();
    let cols = [
        "elapsed_time_second",
        "latitude_degree",
        "longitude_degree",
        "depth_meter",
        "eastward_sea_water_velocity_meter_per_sec",
        "northward_sea_water_velocity_meter_per_sec",
    ];
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| {
            headers
                .iter()
                .position(|h| h == *c)
                .ok_or_else(|| InputError::key(&name, *c, "missing column"))
        })
        .collect::<Result<_, _>>()?;
    let mut rows: Vec<[f64; 6]> = Vec::new();
    for (r, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| err(&name, e.to_string()))?;
        let mut row = [0.0; 6];
        for (k, &i) in idx.iter().enumerate() {
            row[k] = rec
                .get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| {
                    InputError::key(&name, cols[k], format!("row {}: not a number", r + 1))
                })?;
            // Coordinates must be numbers; a velocity may be NaN (no data: the mask) but
            // otherwise one an ocean has.
            let bad = if k < 4 {
                !row[k].is_finite()
            } else {
                !row[k].is_nan() && row[k].abs() > crate::limits::limit_for("velocity_mps").max_abs
            };
            if bad {
                return Err(InputError::key(
                    &name,
                    cols[k],
                    format!(
                        "row {}: {} is not {}",
                        r + 1,
                        crate::limits::num(row[k]),
                        if k < 4 {
                            "a finite coordinate"
                        } else {
                            "a velocity any ocean has (bound 10 m/s; NaN marks no data)"
                        }
                    ),
                ));
            }
        }
        rows.push(row);
    }
    let uniq = |k: usize| {
        let mut v: Vec<f64> = rows.iter().map(|r| r[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (t, la, lo, z) = (uniq(0), uniq(1), uniq(2), uniq(3));
    let n = t.len() * z.len() * la.len() * lo.len();
    if rows.len() != n || n == 0 {
        return scattered(&name, &rows, &t, plane);
    }
    let pos = |v: &[f64], x: f64| v.binary_search_by(|a| a.total_cmp(&x)).unwrap();
    let mut e = vec![f64::NAN; n];
    let mut nn = vec![f64::NAN; n];
    for r in &rows {
        let k = ((pos(&t, r[0]) * z.len() + pos(&z, r[3])) * la.len() + pos(&la, r[1])) * lo.len()
            + pos(&lo, r[2]);
        e[k] = r[4];
        nn[k] = r[5];
    }
    lrauv_grid(&name, "LRAUV CSV".into(), (t, z, la, lo), e, nn, plane)
}

/// Scattered LRAUV points onto a regular grid: at each of the file's times, every node gets
/// the value at the node of a least-squares linear fit to its 12 nearest points (moving least
/// squares, `auv_core::current::scattered`, which reproduces linear fields exactly), in metres
/// and with depth weighted as much as the horizontal extent.
fn scattered(
    name: &str,
    rows: &[[f64; 6]],
    times: &[f64],
    plane: LocalTangentPlane,
) -> Result<(GridCurrent, GridInfo), InputError> {
    const K: usize = auv_core::current::scattered::NEAREST;
    let (m_lat, m_lon) = plane.metres_per_degree();
    let ext = |k: usize| {
        rows.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
                (a.0.min(r[k]), a.1.max(r[k]))
            })
    };
    let ((la0, la1), (lo0, lo1), (z0, z1)) = (ext(1), ext(2), ext(3));
    let per_time = rows.len() / times.len().max(1);
    if per_time < K {
        return Err(err(name, format!("scattered data need at least {K} points at each time, got {per_time} on average ({} times)", times.len())));
    }
    let nh = ((per_time as f64).sqrt().ceil() as usize).clamp(4, 40);
    let nz = if z1 > z0 { 5 } else { 1 };
    let lin = |a: f64, b: f64, n: usize| {
        (0..n)
            .map(|i| {
                if n > 1 {
                    a + (b - a) * i as f64 / (n - 1) as f64
                } else {
                    a
                }
            })
            .collect::<Vec<f64>>()
    };
    let (lat, lon, dep) = (lin(la0, la1, nh), lin(lo0, lo1, nh), lin(z0, z1, nz));
    let horiz = ((la1 - la0) * m_lat).max((lo1 - lo0) * m_lon).max(1.0);
    let zscale = if z1 > z0 { horiz / (z1 - z0) } else { 1.0 };
    let coords = |r: &[f64; 6]| [r[1] * m_lat, r[2] * m_lon, r[3] * zscale];
    let mut e = Vec::with_capacity(times.len() * nz * nh * nh);
    let mut nn = Vec::with_capacity(e.capacity());
    for &t in times {
        let at_t: Vec<&[f64; 6]> = rows.iter().filter(|r| r[0] == t).collect();
        // NaN velocities mark no data (land): they mask the nodes nearest to them, and the fits
        // use the points with data.
        let pts: Vec<&[f64; 6]> = at_t
            .iter()
            .copied()
            .filter(|r| !r[4].is_nan() && !r[5].is_nan())
            .collect();
        // The points with data, in metres, for the fits.
        let samples: Vec<auv_core::current::scattered::Sample2> =
            pts.iter().map(|r| (coords(r), [r[4], r[5]])).collect();
        if pts.len() < K {
            return Err(err(
                name,
                format!(
                    "time {t} s has {} points; scattered data need at least {K} at each time",
                    pts.len()
                ),
            ));
        }
        for &z in &dep {
            for &la in &lat {
                for &lo in &lon {
                    let q = [la * m_lat, lo * m_lon, z * zscale];
                    let d2 = |r: &[f64; 6]| {
                        let c = coords(r);
                        (c[0] - q[0]).powi(2) + (c[1] - q[1]).powi(2) + (c[2] - q[2]).powi(2)
                    };
                    let nearest = at_t
                        .iter()
                        .min_by(|a, b| d2(a).total_cmp(&d2(b)))
                        .expect("points at this time");
                    if nearest[4].is_nan() || nearest[5].is_nan() {
                        e.push(f64::NAN);
                        nn.push(f64::NAN);
                        continue;
                    }
                    let v = auv_core::current::scattered::fit_at(&samples, q, horiz)
                        .expect("at least NEAREST points with data, checked above");
                    e.push(v[0]);
                    nn.push(v[1]);
                }
            }
        }
    }
    lrauv_grid(
        name,
        format!(
            "LRAUV CSV, scattered ({} points) gridded to {nh} x {nh} x {nz}",
            rows.len()
        ),
        (times.to_vec(), dep, lat, lon),
        e,
        nn,
        plane,
    )
}

/// The grid of an LRAUV file's velocities `e`, `n` on the axes `(time, depth, latitude,
/// longitude)`, and what `current-info` says of it (`format`).
fn lrauv_grid(
    name: &str,
    format: String,
    (t, z, la, lo): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>),
    e: Vec<f64>,
    n: Vec<f64>,
    plane: LocalTangentPlane,
) -> Result<(GridCurrent, GridInfo), InputError> {
    let ax =
        |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|er| err(name, er.to_string()));
    let span = |v: &[f64]| (v[0], v[v.len() - 1], v.len());
    let mut info = GridInfo {
        format,
        variables: vec![
            "eastward_sea_water_velocity_meter_per_sec".into(),
            "northward_sea_water_velocity_meter_per_sec".into(),
        ],
        time: span(&t),
        depth: span(&z),
        lat: span(&la),
        lon: span(&lo),
        time_units: "seconds since the mission start".into(),
        calendar: "none".into(),
        masked_fraction: 0.0,
        time_in_file: true,
        depth_in_file: true,
        grid: None,
        members: 1,
    };
    let g = GridCurrent::new(
        ax("time", t)?,
        ax("depth", z)?,
        ax("latitude", la)?,
        ax("longitude", lo)?,
        e,
        n,
        None,
        plane,
    )
    .map_err(|er| err(name, er.to_string()))?;
    info.masked_fraction = g.masked_fraction();
    Ok((g, info))
}
