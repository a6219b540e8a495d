//! Sine and cosine, exponential and arctangent written out in arithmetic, for the REMUS 100's
//! derivative (`crate::remus100`), which takes five of them a call.
//!
//! Why not the platform's `libm`: a call into it is one the compiler cannot see through, so
//! every value the derivative holds in a register across it is saved and restored (the vector
//! registers are all the caller's to save in the x86-64 and AArch64 calling conventions), and
//! nothing is scheduled around it; written out, the derivative is one piece of straight code
//! (measured: 95 -> 73 ns a derivative, `crates/auv-energy/benches/dynamics.rs`). And
//! reproducibility: these are IEEE-754 additions and multiplications in a fixed order (Rust
//! neither fuses nor reorders them), so they give the same bits on every processor and with
//! every `libm`, where the platform's functions may differ in the last bit between libraries,
//! and between a library's FMA and non-FMA builds.
//!
//! Each reduces its argument by a multiple of a constant found by the `1.5 * 2^52` rounding
//! trick and evaluates a polynomial on the reduced interval in Estrin's scheme (pairs of terms
//! first, so the chain of dependent operations is short). The coefficients are minimax fits of
//! the relative error (Remez exchange at 50 digits), made for this crate:
//!
//! | function | polynomial on | degree | fit's error | the platform's function for |
//! |---|---|---|---|---|
//! | `sin_cos` | `|r| <= pi/4`, `x = k pi/2 + r` (no reduction for `|x| <= pi/4`) | 13, 14 | 3e-18, 7e-20 | `|x| > 1e5`, not finite |
//! | `exp` | `|r| <= ln2/128`, `x = (64 m + j) ln2/64 + r`, times `2^(j/64)` from a table | 5 | 4e-18 | `|x| > 700`, NaN |
//! | `atan` | `|t| <= 1/4` (the angle of attack in forward flight) | 15 | 5e-18 | `|t| > 1/4`, NaN |
//!
//! With the rounding of the evaluation, each is within 2 units in the last place of the exact
//! value: the tests below hold them to that over 5 000 arguments whose exact values were
//! computed to 60 digits (`tests/data/elementary_reference.py`, which also writes the file),
//! and to within 3 (`exp` and `atan` 2) of the platform's functions at random arguments
//! (measured over 4 million: 2 for the sine and cosine, 1 for the others). Outside their
//! intervals the platform's functions answer, called out of line.

/// `1.5 * 2^52`: added to a number of magnitude below `2^51`, the sum is rounded to a whole
/// number, which is then held in the low bits of the sum's representation.
const ROUND: f64 = 6755399441055744.0;

/// `pi/2` in three parts: the first two of 33 significant bits (so `k * P1` and `k * P2` are
/// exact for `|k| < 2^20`), the third the rest, rounded.
const PIO2_1: f64 = 1.5707963267341256;
const PIO2_2: f64 = 6.077100506303966e-11;
const PIO2_3: f64 = 2.0222662487959506e-21;
/// The largest `|x|` reduced here (beyond it, the three parts' rounding would show).
const SIN_COS_MAX: f64 = 1e5;

/// `(sin(r) - r) / r^3 = SIN(r^2)` and `(cos(r) - 1 + r^2/2) / r^4 = COS(r^2)` on
/// `|r| <= pi/4`.
const SIN: [f64; 6] = [
    -0.16666666666666632,
    0.008333333333322425,
    -0.0001984126982981695,
    2.7557313695226595e-06,
    -2.505075865328765e-08,
    1.5896827930152048e-10,
];
const COS: [f64; 6] = [
    0.0416666666666666,
    -0.0013888888888874138,
    2.4801587289491837e-05,
    -2.7557314355245e-07,
    2.0875723684860718e-09,
    -1.1359669889814536e-11,
];

/// `ln2 / 64` in two parts, the first of 32 significant bits (so `k * LN2_64_HI` is exact for
/// the `|k| < 2^17` that `|x| <= 700` gives).
const LN2_64_HI: f64 = 0.01083042469326756;
const LN2_64_LO: f64 = 2.9815858269852933e-12;
/// `(exp(r) - 1 - r - r^2/2) / r^3` on `|r| <= ln2/128`.
const EXP: [f64; 3] = [
    0.16666666666727692,
    0.04166670308232324,
    0.008333314028205953,
];
/// `2^(j/64)`, `j = 0..63`, rounded to the nearest double (their bits, from a 50-digit
/// evaluation).
const EXP2_64THS: [u64; 64] = [
    0x3ff0000000000000,
    0x3ff02c9a3e778061,
    0x3ff059b0d3158574,
    0x3ff0874518759bc8,
    0x3ff0b5586cf9890f,
    0x3ff0e3ec32d3d1a2,
    0x3ff11301d0125b51,
    0x3ff1429aaea92de0,
    0x3ff172b83c7d517b,
    0x3ff1a35beb6fcb75,
    0x3ff1d4873168b9aa,
    0x3ff2063b88628cd6,
    0x3ff2387a6e756238,
    0x3ff26b4565e27cdd,
    0x3ff29e9df51fdee1,
    0x3ff2d285a6e4030b,
    0x3ff306fe0a31b715,
    0x3ff33c08b26416ff,
    0x3ff371a7373aa9cb,
    0x3ff3a7db34e59ff7,
    0x3ff3dea64c123422,
    0x3ff4160a21f72e2a,
    0x3ff44e086061892d,
    0x3ff486a2b5c13cd0,
    0x3ff4bfdad5362a27,
    0x3ff4f9b2769d2ca7,
    0x3ff5342b569d4f82,
    0x3ff56f4736b527da,
    0x3ff5ab07dd485429,
    0x3ff5e76f15ad2148,
    0x3ff6247eb03a5585,
    0x3ff6623882552225,
    0x3ff6a09e667f3bcd,
    0x3ff6dfb23c651a2f,
    0x3ff71f75e8ec5f74,
    0x3ff75feb564267c9,
    0x3ff7a11473eb0187,
    0x3ff7e2f336cf4e62,
    0x3ff82589994cce13,
    0x3ff868d99b4492ed,
    0x3ff8ace5422aa0db,
    0x3ff8f1ae99157736,
    0x3ff93737b0cdc5e5,
    0x3ff97d829fde4e50,
    0x3ff9c49182a3f090,
    0x3ffa0c667b5de565,
    0x3ffa5503b23e255d,
    0x3ffa9e6b5579fdbf,
    0x3ffae89f995ad3ad,
    0x3ffb33a2b84f15fb,
    0x3ffb7f76f2fb5e47,
    0x3ffbcc1e904bc1d2,
    0x3ffc199bdd85529c,
    0x3ffc67f12e57d14b,
    0x3ffcb720dcef9069,
    0x3ffd072d4a07897c,
    0x3ffd5818dcfba487,
    0x3ffda9e603db3285,
    0x3ffdfc97337b9b5f,
    0x3ffe502ee78b3ff6,
    0x3ffea4afa2a490da,
    0x3ffefa1bee615a27,
    0x3fff50765b6e4540,
    0x3fffa7c1819e90d8,
];

/// `(atan(t) - t) / t^3 = ATAN(t^2)` on `|t| <= 1/4`.
const ATAN: [f64; 8] = [
    -0.33333333333332543,
    0.19999999999588905,
    -0.14285714212325928,
    0.11111104766156756,
    -0.09090604830037022,
    0.07683764991911785,
    -0.06526171404791306,
    0.04609314856111983,
];

/// `c[0] + c[1] z + ... + c[5] z^5` by Estrin's scheme, `z2 = z^2`.
#[inline(always)]
fn estrin6(c: &[f64; 6], z: f64, z2: f64) -> f64 {
    let a = c[0] + c[1] * z;
    let b = c[2] + c[3] * z;
    let d = c[4] + c[5] * z;
    a + z2 * (b + z2 * d)
}

/// `c[0] + c[1] z + ... + c[7] z^7` by Estrin's scheme, `z2 = z^2`.
#[inline(always)]
fn estrin8(c: &[f64; 8], z: f64, z2: f64) -> f64 {
    let a = c[0] + c[1] * z;
    let b = c[2] + c[3] * z;
    let d = c[4] + c[5] * z;
    let e = c[6] + c[7] * z;
    let z4 = z2 * z2;
    (a + z2 * b) + z4 * (d + z2 * e)
}

/// The sine and cosine of `x` (rad).
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= std::f64::consts::FRAC_PI_4 {
        // Already reduced (the usual roll and pitch): no multiple of pi/2 to take away.
        sin_cos_reduced(x)
    } else if x.abs() <= SIN_COS_MAX {
        sin_cos_reducing(x)
    } else {
        // Far out, infinite or not a number.
        platform_sin_cos(x)
    }
}

/// [`sin_cos`] for `pi/4 < |x| <= SIN_COS_MAX`.
#[inline(always)]
fn sin_cos_reducing(x: f64) -> (f64, f64) {
    // `x = k pi/2 + r`, `k` the nearest whole number to `x 2/pi`, `|r| <= pi/4` (to rounding).
    let t = x * std::f64::consts::FRAC_2_PI + ROUND;
    let quadrant = t.to_bits();
    let k = t - ROUND;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let (s, c) = sin_cos_reduced(r);
    // sin(k pi/2 + r), cos(k pi/2 + r) for k mod 4 = 0, 1, 2, 3:
    // (s, c), (c, -s), (-s, -c), (-c, s).
    let (s, c) = if quadrant & 1 == 0 { (s, c) } else { (c, -s) };
    let sign = (quadrant & 2) << 62;
    (
        f64::from_bits(s.to_bits() ^ sign),
        f64::from_bits(c.to_bits() ^ sign),
    )
}

/// The sine and cosine of `r`, `|r| <= pi/4`, by the two polynomials.
#[inline(always)]
fn sin_cos_reduced(r: f64) -> (f64, f64) {
    let z = r * r;
    let z2 = z * z;
    let s = r + r * z * estrin6(&SIN, z, z2);
    let c = (1.0 - 0.5 * z) + z2 * estrin6(&COS, z, z2);
    (s, c)
}

/// The platform's `sin_cos`, out of the way of the code that calls it.
#[cold]
#[inline(never)]
fn platform_sin_cos(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// The platform's `exp`, out of the way.
#[cold]
#[inline(never)]
fn platform_exp(x: f64) -> f64 {
    x.exp()
}

/// The platform's `atan2(y, x)`, kept out of the way of the code that calls it (where it is
/// the rare case).
#[cold]
#[inline(never)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

/// The platform's `atan`, out of the way.
#[cold]
#[inline(never)]
fn platform_atan(x: f64) -> f64 {
    x.atan()
}

/// `e^x`.
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    if x.abs() <= 700.0 {
        exp_reducing(x)
    } else {
        // Beyond it the result overflows or is subnormal; or `x` is not a number.
        platform_exp(x)
    }
}

/// [`exp`] for `|x| <= 700`.
#[inline(always)]
fn exp_reducing(x: f64) -> f64 {
    // `x = (64 m + j) ln2/64 + r`, `|r| <= ln2/128`: `e^x = 2^m 2^(j/64) e^r`, the middle
    // factor from the table and `2^m` built from its exponent bits.
    let t = x * (64.0 * std::f64::consts::LOG2_E) + ROUND;
    let k = t - ROUND;
    // The low bits of `t` hold `k` (two's complement, offset by `2^51`, a multiple of 64).
    let k_int = t.to_bits().wrapping_sub(ROUND.to_bits()) as i64;
    let j = (k_int & 63) as usize;
    let m = k_int >> 6;
    let r = (x - k * LN2_64_HI) - k * LN2_64_LO;
    let r2 = r * r;
    let c = &EXP;
    // `e^r - 1`, the polynomial's terms added smallest first.
    let p = r + (r2 * 0.5 + r2 * r * (c[0] + r * c[1] + r2 * c[2]));
    let table = f64::from_bits(EXP2_64THS[j]);
    let scale = f64::from_bits(((m + 1023) as u64) << 52);
    (table + table * p) * scale
}

/// `atan(t)` (rad).
#[inline(always)]
pub(crate) fn atan(t: f64) -> f64 {
    if t.abs() <= 0.25 {
        let z = t * t;
        t + t * z * estrin8(&ATAN, z, z * z)
    } else {
        platform_atan(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The distance from `a` to `b` in units in the last place of `b` (of the smallest normal
    /// number when `b` is below it).
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let m = b.abs().max(f64::MIN_POSITIVE);
        let ulp = f64::from_bits(m.to_bits() + 1) - m;
        (a - b).abs() / ulp
    }

    /// `(function, argument, results)` of the many-digit references
    /// (`tests/data/elementary_reference.py`: mpmath at 60 digits, each rounded once).
    fn references() -> Vec<(String, f64, Vec<f64>)> {
        let bits = |s: &str| f64::from_bits(u64::from_str_radix(s, 16).unwrap());
        include_str!("../tests/data/elementary_reference.csv")
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| {
                let mut f = l.split(',');
                let name = f.next().unwrap().to_string();
                let x = bits(f.next().unwrap());
                (name, x, f.map(bits).collect())
            })
            .collect()
    }

    /// Against 5 000 exact values: random arguments over each function's range, the doubles
    /// next to multiples of pi/4 (the zeros of the sine and cosine, where the reduction's
    /// error would show, and the branch at pi/4) and of ln2/64 (the table's joints), tiny
    /// and signed-zero arguments.
    #[test]
    fn within_two_units_in_the_last_place_of_the_exact_values() {
        let mut worst = std::collections::BTreeMap::<&str, (f64, f64)>::new();
        for (name, x, want) in references() {
            let (got, labels) = match name.as_str() {
                "sin_cos" => {
                    let (s, c) = sin_cos(x);
                    (vec![s, c], ["sin", "cos"])
                }
                "exp" => (vec![exp(x)], ["exp", ""]),
                "atan" => (vec![atan(x)], ["atan", ""]),
                other => panic!("unknown function {other} in the references"),
            };
            assert_eq!(got.len(), want.len(), "{name} {x}");
            for ((g, w), label) in got.iter().zip(&want).zip(labels) {
                // The sign of a zero too (sin(-0) = -0, atan(-0) = -0).
                assert_eq!(g.is_sign_negative(), w.is_sign_negative(), "{label}({x})");
                let e = ulps(*g, *w);
                let entry = worst.entry(label).or_insert((0.0, x));
                if e > entry.0 {
                    *entry = (e, x);
                }
            }
        }
        assert_eq!(worst.len(), 4, "every function has references");
        for (label, (e, x)) in &worst {
            assert!(
                *e <= 2.0,
                "{label}({x:e}) is {e} units in the last place off"
            );
        }
    }

    /// Where the polynomials do not reach, the platform answers (its bits exactly), and what is
    /// not a number stays so.
    #[test]
    fn outside_their_intervals_they_are_the_platform_functions() {
        for x in [
            1.0000001e5,
            -2e5,
            1e300,
            f64::INFINITY,
            -f64::INFINITY,
            f64::NAN,
        ] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (s0.to_bits(), c0.to_bits()),
                "{x}"
            );
        }
        for x in [
            700.5,
            709.7,
            710.0,
            -708.0,
            -745.0,
            -746.0,
            f64::INFINITY,
            -f64::INFINITY,
        ] {
            assert_eq!(exp(x).to_bits(), x.exp().to_bits(), "{x}");
        }
        assert!(exp(f64::NAN).is_nan());
        for t in [0.2500001, -0.3, 1.0, -1e10, f64::INFINITY, -f64::INFINITY] {
            assert_eq!(atan(t).to_bits(), t.atan().to_bits(), "{t}");
        }
        assert!(atan(f64::NAN).is_nan());
        assert_eq!(atan2(-0.0, -1.0).to_bits(), (-0.0f64).atan2(-1.0).to_bits());
    }

    proptest! {
        /// Close to the platform's functions everywhere in their intervals (which are
        /// themselves within one unit of the exact values; the strict test is above).
        #[test]
        fn close_to_the_platform_functions(
            x in -1e5f64..1e5, small in -4.0f64..4.0, e in -700.0f64..700.0, t in -0.25f64..0.25
        ) {
            for x in [x, small] {
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                prop_assert!(ulps(s, s0) <= 3.0, "sin({x}) = {s}, platform {s0}");
                prop_assert!(ulps(c, c0) <= 3.0, "cos({x}) = {c}, platform {c0}");
            }
            prop_assert!(ulps(exp(e), e.exp()) <= 2.0, "exp({e})");
            prop_assert!(ulps(atan(t), t.atan()) <= 2.0, "atan({t})");
        }
    }
}
