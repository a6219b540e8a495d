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

/// One Fourier mode: wave vector (rad/m, north and east), frequency (rad/s), phase (rad),
/// and its weight (1 for a member's own modes, `1 / n` in the mean of `n` members).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Mode {
    k_n: f64,
    k_e: f64,
    w: f64,
    phi: f64,
    weight: f64,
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
                    weight: 1.0,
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

    /// The forecast the member perturbs.
    pub fn base(&self) -> &Arc<dyn CurrentField> {
        &self.base
    }

    /// The ensemble mean of `members` made from one forecast (the same `base`, by pointer):
    /// the forecast plus the mean of their perturbations, itself a sum of Fourier modes (every
    /// member's, each weighted by `1 / n`); `None` for members of different forecasts.
    pub fn mean_of(members: &[&Perturbed]) -> Option<Perturbed> {
        let first = members.first()?;
        if !members.iter().all(|m| Arc::ptr_eq(&m.base, &first.base)) {
            return None;
        }
        let n = members.len() as f64;
        let mut modes: [Vec<Mode>; 2] = [Vec::new(), Vec::new()];
        for m in members {
            for (c, out) in modes.iter_mut().enumerate() {
                // A member's amplitude relative to the first's goes into its modes' weight.
                out.extend(m.modes[c].iter().map(|x| Mode {
                    weight: x.weight * m.amplitude / (first.amplitude * n),
                    ..*x
                }));
            }
        }
        Some(Self {
            base: first.base.clone(),
            amplitude: first.amplitude,
            modes,
        })
    }

    /// The perturbation's two components and their derivatives along the straight line
    /// `a + d x` at `x` (m) and time `t` (s): for each component `[f, df/dx, df/dt,
    /// d2f/dx dt]`, every mode's sine and cosine computed once.
    pub(crate) fn on_line(&self, a: &Vector3, d: &Vector3, x_m: f64, t_s: f64) -> [[f64; 4]; 2] {
        let mut out = [[0.0; 4]; 2];
        for (c, modes) in self.modes.iter().enumerate() {
            let o = &mut out[c];
            for m in modes {
                let beta = m.k_n * d.x + m.k_e * d.y;
                let arg = m.k_n * (a.x + d.x * x_m) + m.k_e * (a.y + d.y * x_m) + m.w * t_s + m.phi;
                let (s, co) = arg.sin_cos();
                let (s, co) = (m.weight * s, m.weight * co);
                o[0] += co;
                o[1] -= beta * s;
                o[2] -= m.w * s;
                o[3] -= beta * m.w * co;
            }
            for v in o.iter_mut() {
                *v *= self.amplitude;
            }
        }
        out
    }

    /// Bounds on the perturbation's fourth derivatives along the line of unit direction `d`
    /// (both components, the larger): `[|d4f/dx4|, |d4f/dt4|, |d5f/dx dt4|]`, from
    /// `|d^n cos(beta x + w t + phi)| <= |beta|^i |w|^j` summed over the modes.
    pub(crate) fn fourth_derivative_bounds(&self, d: &Vector3) -> [f64; 3] {
        let mut out = [0.0f64; 3];
        for modes in &self.modes {
            let mut b = [0.0; 3];
            for m in modes {
                let beta = (m.k_n * d.x + m.k_e * d.y).abs();
                let w4 = m.w.powi(4) * m.weight.abs();
                b[0] += beta.powi(4) * m.weight.abs();
                b[1] += w4;
                b[2] += beta * w4;
            }
            for (o, v) in out.iter_mut().zip(b) {
                *o = o.max(self.amplitude * v);
            }
        }
        out
    }

    /// The perturbation (north, east) and its rate along `motion` at `p`, `t`.
    fn perturbation(&self, p: &Vector3, t: f64, motion: &Vector3) -> (Vector3, Vector3) {
        let mut v = [0.0; 2];
        let mut r = [0.0; 2];
        for (c, modes) in self.modes.iter().enumerate() {
            for m in modes {
                let arg = m.k_n * p.x + m.k_e * p.y + m.w * t + m.phi;
                let (s, co) = arg.sin_cos();
                v[c] += m.weight * co;
                r[c] -= m.weight * s * (m.k_n * motion.x + m.k_e * motion.y + m.w);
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

    fn as_any(&self) -> Option<&dyn std::any::Any> {
        Some(self)
    }

    fn has_time_derivative(&self) -> bool {
        self.base().has_time_derivative()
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

    /// Over many members, at every lag in space and time, the perturbation's mean, standard
    /// deviation and correlation are the specified squared exponential's (zero, `sigma`,
    /// `exp(-r^2 / 2L^2 - tau^2 / 2T^2)`), each within 5 standard errors of its estimate
    /// (the standard error estimated from the samples, and itself asserted small, so the test
    /// has the power to see a wrong kernel); the two components are uncorrelated.
    #[test]
    fn the_ensemble_has_the_specified_mean_spread_and_correlation() {
        let (sigma, l, tt) = (0.05, 5000.0, 21_600.0);
        let base: Arc<dyn CurrentField> = Arc::new(Uniform::new(Vector3::zeros()));
        let p = Perturbation {
            std_mps: sigma,
            length_m: l,
            time_s: tt,
            seed: 2024,
        };
        let lags = [
            (0.0, 0.0),
            (0.5 * l, 0.0),
            (l, 0.0),
            (2.0 * l, 0.0),
            (0.0, 0.5 * tt),
            (0.0, tt),
            (0.7 * l, 0.7 * tt),
        ];
        // Origins far apart in space and time (many correlation lengths): nearly independent.
        let origins: Vec<(Vector3, f64)> = (0..6)
            .map(|k| {
                let k = k as f64;
                (
                    Vector3::new(60_000.0 * k, -35_000.0 * k, 0.0),
                    200_000.0 * k,
                )
            })
            .collect();
        let dir = Vector3::new(0.6, 0.8, 0.0);
        let n = 3000;
        // Per lag: the products of component c at the origin and at the lag, and the north-east
        // product at the origin.
        let mut prod: Vec<Vec<f64>> = vec![Vec::new(); lags.len()];
        let (mut at0, mut cross) = (Vec::new(), Vec::new());
        for k in 0..n {
            let m = Perturbed::new(base.clone(), &p, k);
            for (x0, t0) in &origins {
                let v0 = m
                    .sample(x0, *t0, &Vector3::zeros())
                    .unwrap()
                    .velocity_ned_mps;
                at0.extend([v0.x, v0.y]);
                cross.push(v0.x * v0.y);
                for (i, (r, tau)) in lags.iter().enumerate() {
                    let v = m
                        .sample(&(x0 + dir * *r), t0 + tau, &Vector3::zeros())
                        .unwrap()
                        .velocity_ned_mps;
                    prod[i].extend([v0.x * v.x, v0.y * v.y]);
                }
            }
        }
        let mean_se = |x: &[f64]| {
            let nf = x.len() as f64;
            let mean = x.iter().sum::<f64>() / nf;
            let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (nf - 1.0);
            (mean, (var / nf).sqrt())
        };
        let var = sigma * sigma;
        let (mean, se) = mean_se(&at0);
        assert!(
            mean.abs() <= 5.0 * se && se < 0.02 * sigma,
            "mean {mean} se {se}"
        );
        let (c, se) = mean_se(&cross);
        assert!(c.abs() <= 5.0 * se, "north-east covariance {c} se {se}");
        for (i, (r, tau)) in lags.iter().enumerate() {
            let (cov, se) = mean_se(&prod[i]);
            let want = var * (-(r * r) / (2.0 * l * l) - tau * tau / (2.0 * tt * tt)).exp();
            assert!(
                se < 0.03 * var,
                "lag {i}: standard error {se} too large to test"
            );
            assert!(
                (cov - want).abs() <= 5.0 * se,
                "lag ({r} m, {tau} s): covariance {cov:e}, kernel {want:e}, se {se:e}"
            );
            if i == 0 {
                // The standard deviation, by the delta method from the variance's error.
                let sd_se = se / (2.0 * cov.sqrt());
                assert!(
                    (cov.sqrt() - sigma).abs() <= 5.0 * sd_se,
                    "std {}",
                    cov.sqrt()
                );
            }
        }
    }
}
