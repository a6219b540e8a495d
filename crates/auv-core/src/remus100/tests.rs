//! The REMUS 100 model against Fossen's reference values and its own invariants.

use super::*;

/// The Coriolis-centripetal matrix of a mass matrix at `nu` (Fossen 2021, eq. 3.46).
fn coriolis(m: &Matrix6, nu: &Vector6) -> Matrix6 {
    let m = 0.5 * (m + m.transpose());
    let m11 = m.fixed_view::<3, 3>(0, 0);
    let m12 = m.fixed_view::<3, 3>(0, 3);
    let m21 = m12.transpose();
    let m22 = m.fixed_view::<3, 3>(3, 3);
    let nu1 = nu.fixed_rows::<3>(0);
    let nu2 = nu.fixed_rows::<3>(3);
    let d1 = m11 * nu1 + m12 * nu2;
    let d2 = m21 * nu1 + m22 * nu2;
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&d1)));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-skew(&d1)));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-skew(&d2)));
    c
}

/// The closed-form cross-flow drag is the reference's sum over its 21 stations, whatever
/// the sway and yaw rate (signs, a sign change at a station, zero rate).
#[test]
fn cross_flow_in_closed_form_is_the_strip_sum() {
    let v = Remus100::new();
    let direct = |nu_r: &Vector6| {
        let (l, dx) = (v.length_m, v.length_m / 20.0);
        let k = 0.5 * RHO_KGPM3 * v.diameter_m * v.cy_2d * dx;
        let (mut y, mut n) = (0.0, 0.0);
        for i in 0..=20 {
            let x = -l / 2.0 + i as f64 * dx;
            let w = nu_r[1] + x * nu_r[5];
            y += w.abs() * w;
            n += x * w.abs() * w;
        }
        (-k * y, -k * n)
    };
    let mut cases = vec![(0.0, 0.0), (0.3, 0.0), (-0.2, 0.0), (0.0, 0.4), (0.08, 0.1)];
    for i in 0..400 {
        let f = |j: usize| ((i * 37 + j * 101) % 199) as f64 / 99.0 - 1.0;
        cases.push((0.5 * f(1), 0.8 * f(2)));
    }
    // A sign change exactly at a station: v + x_3 r = 0.
    cases.push((0.56 * 0.2, 0.2));
    for (a, b) in cases {
        let mut nu_r = Vector6::zeros();
        nu_r[1] = a;
        nu_r[5] = b;
        let got = v.cross_flow(&nu_r);
        let (y, n) = direct(&nu_r);
        let scale = 1e-12 * (1.0 + y.abs() + n.abs());
        assert!(
            (got.0 - y).abs() <= scale && (got.1 - n).abs() <= scale,
            "{a} {b}: {got:?} vs {y} {n}"
        );
    }
}

/// States over the whole envelope and beyond it: any attitude (headings of several turns),
/// forward and reverse flow, fins and propeller past their limits.
#[cfg(all(target_arch = "x86_64", feature = "elementary"))]
fn wide_states() -> impl Iterator<Item = (Vector15, (f64, f64))> {
    (0..400u64).map(|k| {
        let f = |i: u64| {
            let h = (k * 2_654_435_761 + i * 40_503).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let scale = [
            100.0, 100.0, 50.0, 3.0, 1.4, 20.0, 3.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.4, 0.4, 2000.0,
        ];
        let x = Vector15::from_fn(|i, _| f(i as u64) * scale[i]);
        (x, (f(15) * 0.8, f(16) * 0.8))
    })
}

/// Needs a processor with AVX: ignored by default (a machine without it could not check it,
/// and a pass there would be no check); CI runs it with `--features elementary -- --ignored`,
/// where a processor without AVX fails it.
#[test]
#[cfg(all(target_arch = "x86_64", feature = "elementary"))]
#[ignore = "needs AVX and the `elementary` feature: cargo test -p auv-core --features elementary -- --ignored"]
fn avx_and_baseline_derivatives_are_the_same_bits() {
    assert!(
        std::arch::is_x86_feature_detected!("avx"),
        "this processor has no AVX: the AVX path cannot be checked here"
    );
    let v = Remus100::new();
    let cmd = Actuators {
        rudder_rad: 0.2,
        stern_rad: -0.1,
        propeller_rpm: 1300.0,
    };
    for (x, c) in wide_states() {
        // SAFETY: the processor has AVX (checked above).
        let avx = unsafe { v.state_derivative_avx(&x, &cmd, c) };
        let base = v.state_derivative_baseline(&x, &cmd, c);
        match (avx, base) {
            (Ok(a), Ok(b)) => {
                for i in 0..15 {
                    assert_eq!(a[i].to_bits(), b[i].to_bits(), "element {i} at {x:?}");
                }
            }
            (Err(a), Err(b)) => assert_eq!(a.theta_deg.to_bits(), b.theta_deg.to_bits()),
            (a, b) => panic!("{a:?} against {b:?} at {x:?}"),
        }
    }
}

#[test]
fn an_attitude_that_is_not_a_number_is_an_error() {
    let v = Remus100::new();
    let cmd = Actuators::default();
    for i in 3..6 {
        for bad in [f64::NAN, f64::INFINITY] {
            let mut x = Vector15::zeros();
            x[6] = 1.0;
            x[i] = bad;
            let err = v.state_derivative(&x, &cmd, (0.1, 0.2)).unwrap_err();
            assert!(err.theta_deg.is_nan(), "angle {i} = {bad}: {err:?}");
        }
    }
}

/// The vector form of `C_RB nu + C_A nu` is the reference's matrices (`m2c`, the Munk
/// entries of `C_A` zeroed) times `nu`, at any velocity.
#[test]
fn coriolis_vectors_are_the_matrices() {
    let v = Remus100::new();
    for k in 0..50 {
        let f = |i: usize| ((k * 7 + i * 13) % 17) as f64 / 8.0 - 1.0;
        let nu = Vector6::from_fn(|i, _| f(i));
        let crb = coriolis(&v.m_rb, &nu) * nu;
        let mut ca = coriolis(&v.m_a, &nu);
        for (i, j) in [
            (4, 0),
            (0, 4),
            (4, 2),
            (2, 4),
            (5, 0),
            (0, 5),
            (5, 1),
            (1, 5),
        ] {
            ca[(i, j)] = 0.0;
        }
        let ca = ca * nu;
        let both = crb + ca;
        assert!((v.coriolis(&nu) - both).norm() <= 1e-12 * (1.0 + both.norm()));
    }
}
