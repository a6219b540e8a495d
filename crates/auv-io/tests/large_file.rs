//! A 100 MB forecast is read only where the mission needs it: a NetCDF classic file written
//! here (10 times x 1000 x 1250 points, two float variables), of which a small window is
//! loaded.

use auv_core::current::grid::LocalTangentPlane;
use auv_core::current::CurrentField;
use auv_core::Vector3;
use auv_io::current_file::{load_grid, DateTime, Window};

/// Appends a NetCDF classic name (length, bytes, padding to 4).
fn name(h: &mut Vec<u8>, s: &str) {
    h.extend((s.len() as i32).to_be_bytes());
    h.extend(s.as_bytes());
    h.resize(h.len().div_ceil(4) * 4, 0);
}

fn text_attr(h: &mut Vec<u8>, key: &str, value: &str) {
    name(h, key);
    h.extend(2i32.to_be_bytes()); // NC_CHAR
    h.extend((value.len() as i32).to_be_bytes());
    h.extend(value.as_bytes());
    h.resize(h.len().div_ceil(4) * 4, 0);
}

/// Writes a CDF-1 file: coordinate variables time, lat, lon (double) and water_u, water_v
/// (float, time x lat x lon) with u = 0.1 + 0.01 * lat_index, v = -0.05.
fn write_classic(
    path: &std::path::Path,
    nt: usize,
    ny: usize,
    nx: usize,
    poison: Option<(usize, usize, usize, f32)>,
) {
    let dims = [("time", nt), ("lat", ny), ("lon", nx)];
    let coords: [(&str, usize, &str, Vec<f64>); 3] = [
        (
            "time",
            0,
            "hours since 2000-01-01 00:00:00",
            (0..nt).map(|k| k as f64).collect(),
        ),
        (
            "lat",
            1,
            "degrees_north",
            (0..ny).map(|k| 30.0 + 0.01 * k as f64).collect(),
        ),
        (
            "lon",
            2,
            "degrees_east",
            (0..nx).map(|k| -130.0 + 0.01 * k as f64).collect(),
        ),
    ];
    let field = nt * ny * nx * 4;
    let header = |begins: &[i32]| {
        let mut h = b"CDF\x01".to_vec();
        h.extend(0i32.to_be_bytes());
        h.extend(10i32.to_be_bytes());
        h.extend(3i32.to_be_bytes());
        for (n, len) in dims {
            name(&mut h, n);
            h.extend((len as i32).to_be_bytes());
        }
        h.extend([0u8; 8]); // no global attributes
        h.extend(11i32.to_be_bytes());
        h.extend(5i32.to_be_bytes());
        for (k, (n, dim, units, values)) in coords.iter().enumerate() {
            name(&mut h, n);
            h.extend(1i32.to_be_bytes());
            h.extend((*dim as i32).to_be_bytes());
            h.extend(12i32.to_be_bytes());
            h.extend(1i32.to_be_bytes());
            text_attr(&mut h, "units", units);
            h.extend(6i32.to_be_bytes()); // NC_DOUBLE
            h.extend(((values.len() * 8) as i32).to_be_bytes());
            h.extend(begins[k].to_be_bytes());
        }
        for (k, n) in ["water_u", "water_v"].iter().enumerate() {
            name(&mut h, n);
            h.extend(3i32.to_be_bytes());
            for d in 0..3i32 {
                h.extend(d.to_be_bytes());
            }
            h.extend([0u8; 8]);
            h.extend(5i32.to_be_bytes()); // NC_FLOAT
            h.extend((field as i32).to_be_bytes());
            h.extend(begins[3 + k].to_be_bytes());
        }
        h
    };
    let len = header(&[0; 5]).len();
    let mut begins = vec![];
    let mut at = len;
    for (_, _, _, v) in &coords {
        begins.push(at as i32);
        at += v.len() * 8;
    }
    begins.push(at as i32);
    begins.push((at + field) as i32);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    use std::io::Write;
    out.write_all(&header(&begins)).unwrap();
    for (_, _, _, v) in &coords {
        for x in v {
            out.write_all(&x.to_be_bytes()).unwrap();
        }
    }
    for var in 0..2 {
        for t in 0..nt {
            for y in 0..ny {
                let val: f32 = if var == 0 {
                    0.1 + 0.01 * y as f32
                } else {
                    -0.05
                };
                let row: Vec<u8> = (0..nx)
                    .flat_map(|x| match poison {
                        Some((pt, py, px, p)) if var == 0 && (pt, py, px) == (t, y, x) => {
                            p.to_be_bytes()
                        }
                        _ => val.to_be_bytes(),
                    })
                    .collect();
                out.write_all(&row).unwrap();
            }
        }
    }
}

#[test]
fn a_100_mb_file_is_read_only_where_needed() {
    let dir = std::env::temp_dir().join(format!("auv-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("big.nc");
    write_classic(&f, 10, 1000, 1250, None);
    let size = std::fs::metadata(&f).unwrap().len();
    assert!(size > 100_000_000, "{size}");
    let plane = LocalTangentPlane::new(35.0, -125.0);
    let w = Window {
        lat: (34.95, 35.05),
        lon: (-125.05, -124.95),
        time: (0.0, 7200.0),
    };
    let (g, info) = load_grid(
        &f,
        &DateTime::parse("2000-01-01T00:00:00Z").unwrap(),
        None,
        plane,
        Some(w),
    )
    .unwrap();
    // What is held: a few cells around the window, not the file.
    let held = info.time.2 * info.lat.2 * info.lon.2;
    assert!(held < 10 * 20 * 20, "{info:?}");
    assert!((held * 2 * 8) < (size as usize) / 1000);
    // And it is the right data: u = 0.1 + 0.01 * (index of latitude 35.0) = 0.1 + 0.01 * 500.
    let s = g
        .sample(&Vector3::new(0.0, 0.0, 0.0), 3600.0, &Vector3::zeros())
        .unwrap();
    assert!(
        (s.velocity_ned_mps.y - 5.1).abs() < 1e-5 && (s.velocity_ned_mps.x + 0.05).abs() < 1e-6,
        "{:?}",
        s.velocity_ned_mps
    );
    std::fs::remove_file(&f).unwrap();
}

/// A velocity that is not a number, or faster than any ocean current, is bad data naming the
/// variable, its index and its value (fill values would be a mask; these are not).
#[test]
fn impossible_velocities_are_bad_data() {
    let dir = std::env::temp_dir().join(format!("auv-io-poison-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plane = LocalTangentPlane::new(30.05, -129.95);
    let start = DateTime::parse_mission("2000-01-01T00:00:00Z").unwrap();
    let window = Window {
        lat: (30.0, 30.1),
        lon: (-130.0, -129.9),
        time: (0.0, 3600.0),
    };
    for (k, bad) in [f32::INFINITY, 1e30, -12.0].into_iter().enumerate() {
        let f = dir.join(format!("poison{k}.nc"));
        write_classic(&f, 3, 10, 12, Some((1, 4, 5, bad)));
        let e = load_grid(&f, &start, None, plane, Some(window))
            .map(|_| ())
            .expect_err("bad data rejected")
            .to_string();
        assert!(
            e.contains("water_u") && e.contains("[1, 4, 5]") && e.contains("not a velocity"),
            "{e}"
        );
    }
    // A sane file of the same shape loads.
    let f = dir.join("sane.nc");
    write_classic(&f, 3, 10, 12, None);
    assert!(load_grid(&f, &start, None, plane, Some(window)).is_ok());
}
