//! Ensemble members made from one forecast: the forecast plus a seeded random field of zero
//! mean, standard deviation `sigma` in each horizontal component, and squared-exponential
//! correlation `exp(-r^2 / (2 L^2) - tau^2 / (2 T^2))` over distance `r` and time lag `tau`.
//!
//! The field is a sum of `M` random Fourier features (Rahimi and Recht, 2007) per component:
//! `sigma sqrt(2 / M) sum_k cos(k_k . x + w_k t + phi_k)`, wave vectors `k_k` drawn from
//! `N(0, I / L^2)`, frequencies `w_k` from `N(0, 1 / T^2)`, phases uniform on `[0, 2 pi)`.
//! Its covariance tends to the kernel as `M` grows (`M = 32` here); it is smooth in space and
//! time, so the dynamics' `nu_c_dot` is its analytic derivative. Member `m` of seed `s` draws
//! from the stream `s + m` of a SplitMix64 generator: the same seed gives the same members on
//! every machine.

use super::{CurrentError, CurrentField, CurrentSample};
use crate::Vector3;
use std::sync::Arc;

/// Modes per horizontal component.
pub const MODES: usize = 32;

/// How members are made from a forecast.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation {
    /// Standard deviation of each horizontal component (m/s).
    pub std_mps: f64,
    /// Correlation length `L` (m).
    pub length_m: f64,
    /// Correlation time `T` (s).
    pub time_s: f64,
    /// Seed.
    pub seed: u64,
}

/// SplitMix64 (Steele, Lea and Flood, 2014): a small generator with good statistics.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform on `(0, 1)`.
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal (Box-Muller).
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// One Fourier mode: wave vector (rad/m, north and east), frequency (rad/s), phase (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Mode {
    k_n: f64,
    k_e: f64,
    w: f64,
    phi: f64,
}

/// A forecast plus member `member`'s perturbation.
#[derive(Clone)]
pub struct Perturbed {
    base: Arc<dyn CurrentField>,
    amplitude: f64,
    modes: [Vec<Mode>; 2],
}

impl Perturbed {
    /// Member `member` of the ensemble `p` made from `base`.
    pub fn new(base: Arc<dyn CurrentField>, p: &Perturbation, member: u64) -> Self {
        let mut g = SplitMix(
            p.seed
                .wrapping_add(member.wrapping_mul(0xD1B5_4A32_D192_ED03)),
        );
        let mut draw = || {
            (0..MODES)
                .map(|_| Mode {
                    k_n: g.normal() / p.length_m,
                    k_e: g.normal() / p.length_m,
                    w: g.normal() / p.time_s,
                    phi: 2.0 * std::f64::consts::PI * g.uniform(),
                })
                .collect::<Vec<_>>()
        };
        let modes = [draw(), draw()];
        Self {
            base,
            amplitude: p.std_mps * (2.0 / MODES as f64).sqrt(),
            modes,
        }
    }

    /// The perturbation (north, east) and its rate along `motion` at `p`, `t`.
    fn perturbation(&self, p: &Vector3, t: f64, motion: &Vector3) -> (Vector3, Vector3) {
        let mut v = [0.0; 2];
        let mut r = [0.0; 2];
        for (c, modes) in self.modes.iter().enumerate() {
            for m in modes {
                let arg = m.k_n * p.x + m.k_e * p.y + m.w * t + m.phi;
                let (s, co) = arg.sin_cos();
                v[c] += co;
                r[c] -= s * (m.k_n * motion.x + m.k_e * motion.y + m.w);
            }
        }
        let a = self.amplitude;
        (
            Vector3::new(a * v[0], a * v[1], 0.0),
            Vector3::new(a * r[0], a * r[1], 0.0),
        )
    }
}

impl CurrentField for Perturbed {
    fn sample(&self, p: &Vector3, t: f64, m: &Vector3) -> Result<CurrentSample, CurrentError> {
        let mut s = self.base.sample(p, t, m)?;
        let (v, r) = self.perturbation(p, t, m);
        s.velocity_ned_mps += v;
        s.rate_ned_mps2 += r;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::Uniform;

    fn member(k: u64) -> Perturbed {
        Perturbed::new(
            Arc::new(Uniform::new(Vector3::new(0.1, 0.0, 0.0))),
            &Perturbation {
                std_mps: 0.05,
                length_m: 5000.0,
                time_s: 6.0 * 3600.0,
                seed: 7,
            },
            k,
        )
    }

    /// Over many members, the perturbation has zero mean and the given standard deviation, is
    /// correlated at short distance and not at long, and the rate is the derivative.
    #[test]
    fn statistics_and_rate() {
        let n = 400;
        let (mut sum, mut sq, mut near, mut far) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..n {
            let m = member(k);
            let at = |x: f64| {
                m.sample(&Vector3::new(x, 0.0, 0.0), 1000.0, &Vector3::zeros())
                    .unwrap()
                    .velocity_ned_mps
                    .x
                    - 0.1
            };
            let (a, b, c) = (at(0.0), at(500.0), at(50_000.0));
            sum += a;
            sq += a * a;
            near += a * b;
            far += a * c;
        }
        let nf = n as f64;
        let var = sq / nf;
        assert!((sum / nf).abs() < 0.01, "mean {}", sum / nf);
        assert!((var.sqrt() - 0.05).abs() < 0.008, "std {}", var.sqrt());
        // exp(-0.5 (500/5000)^2) = 0.995; at 10 L, about 0.
        assert!(near / nf / var > 0.9, "near {}", near / nf / var);
        assert!((far / nf / var).abs() < 0.25, "far {}", far / nf / var);
        // The rate along a motion is the derivative.
        let m = member(3);
        let (p, mo) = (
            Vector3::new(100.0, 200.0, 0.0),
            Vector3::new(0.7, -0.4, 0.0),
        );
        let s = m.sample(&p, 50.0, &mo).unwrap();
        let h = 0.5;
        let a = m
            .sample(&(p + mo * h), 50.0 + h, &mo)
            .unwrap()
            .velocity_ned_mps;
        let b = m
            .sample(&(p - mo * h), 50.0 - h, &mo)
            .unwrap()
            .velocity_ned_mps;
        assert!((s.rate_ned_mps2 - (a - b) / (2.0 * h)).norm() < 1e-9);
        // Same seed, same member: the same field.
        assert_eq!(
            member(5).sample(&p, 9.0, &mo).unwrap(),
            member(5).sample(&p, 9.0, &mo).unwrap()
        );
    }
}
