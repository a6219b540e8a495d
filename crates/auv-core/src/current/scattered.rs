//! Moving least squares for scattered samples of a field (the LRAUV simulator's currents, given
//! at points rather than on a grid): the value at a node is that, at the node, of the
//! least-squares linear fit `v = a + b dx + c dy + d dz` to the [`NEAREST`] samples nearest to
//! it, which reproduces a linear field exactly. The normal equations are 4 x 4, solved by LU
//! with partial pivoting; where they are (nearly) singular (the samples on a plane or a line),
//! the mean of the samples answers.

/// How many nearest samples each fit takes.
pub const NEAREST: usize = 12;

/// One sample: its position (m, any Cartesian frame; depth scaled as the caller wishes) and
/// the two values fitted (for currents: east and north, m/s).
pub type Sample2 = ([f64; 3], [f64; 2]);

/// The two values at `q` of the linear fits to the [`NEAREST`] of `samples` nearest to `q`,
/// offsets divided by `scale_m` (the extent of the data, so that the normal equations are
/// well scaled). `None` with fewer than [`NEAREST`] samples.
///
/// ```
/// use auv_core::current::scattered::{fit_at, Sample2};
/// // A linear field v = 0.1 + 0.01 x - 0.02 z, sampled on a 4 x 4 x 2 lattice: reproduced.
/// let mut s: Vec<Sample2> = Vec::new();
/// for i in 0..4 {
///     for j in 0..4 {
///         for k in 0..2 {
///             let (x, y, z) = (i as f64 * 10.0, j as f64 * 10.0, k as f64 * 5.0);
///             s.push(([x, y, z], [0.1 + 0.01 * x - 0.02 * z, 0.3]));
///         }
///     }
/// }
/// let v = fit_at(&s, [12.0, 17.0, 2.0], 30.0).unwrap();
/// assert!((v[0] - (0.1 + 0.12 - 0.04)).abs() < 1e-12 && (v[1] - 0.3).abs() < 1e-12);
/// ```
pub fn fit_at(samples: &[Sample2], q: [f64; 3], scale_m: f64) -> Option<[f64; 2]> {
    if samples.len() < NEAREST {
        return None;
    }
    let d2 = |c: &[f64; 3]| (c[0] - q[0]).powi(2) + (c[1] - q[1]).powi(2) + (c[2] - q[2]).powi(2);
    let mut near: Vec<(f64, &Sample2)> = samples.iter().map(|s| (d2(&s.0), s)).collect();
    near.select_nth_unstable_by(NEAREST - 1, |a, b| a.0.total_cmp(&b.0));
    near.truncate(NEAREST);
    let fit = |col: usize| -> f64 {
        let mut ata = [[0.0; 4]; 4];
        let mut atb = [0.0; 4];
        for (_, (c, v)) in &near {
            let row = [
                1.0,
                (c[0] - q[0]) / scale_m,
                (c[1] - q[1]) / scale_m,
                (c[2] - q[2]) / scale_m,
            ];
            for i in 0..4 {
                atb[i] += row[i] * v[col];
                for j in 0..4 {
                    ata[i][j] += row[i] * row[j];
                }
            }
        }
        solve_first(ata, atb)
            .unwrap_or_else(|| near.iter().map(|(_, (_, v))| v[col]).sum::<f64>() / NEAREST as f64)
    };
    Some([fit(0), fit(1)])
}

/// The first unknown of `a x = b`, or `None` if `a` is (nearly) singular: a pivot of its LU
/// factors below 1e-12.
fn solve_first(a: [[f64; 4]; 4], b: [f64; 4]) -> Option<f64> {
    let lu = nalgebra::Matrix4::from_fn(|i, j| a[i][j]).lu();
    if lu.u().diagonal().iter().any(|d| d.abs() < 1e-12) {
        return None;
    }
    lu.solve(&nalgebra::Vector4::from(b)).map(|x| x[0])
}
