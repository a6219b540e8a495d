//! Ocean currents: an earth-fixed, irrotational water velocity `v_c^n(p, t)` in NED (m/s).
//!
//! The vehicle model needs the current at the vehicle's position and its rate of change seen
//! along the vehicle's motion, `dv_c^n/dt = d v_c/d t + (grad v_c) p_dot`, which enters
//! Fossen's `nu_c_dot` (vehicle-model spec, "For a current that varies in time or space").
//! Fields implement [`CurrentField`]; this module ships fields that are uniform in space:
//! constant ([`Uniform`]), taking turns ([`Alternating`], the paper's reversals of Section 4.1)
//! and tidal ([`Tidal`], mean plus harmonic constituents).

use crate::Vector3;
use std::f64::consts::PI;

pub use kind::{CurrentKind, Stretch};

pub mod analytic;
pub mod curvilinear;
pub mod grid;
pub mod kind;
pub mod perturbed;
pub mod plane;
pub mod scattered;
pub mod tabulated;

/// Current and its rate of change along the vehicle's motion, both in NED.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CurrentSample {
    /// Water velocity over ground `v_c^n` (m/s, NED).
    pub velocity_ned_mps: Vector3,
    /// `dv_c^n/dt` along the motion: `d v_c/d t + (grad v_c) p_dot` (m/s^2, NED).
    pub rate_ned_mps2: Vector3,
}

/// Why a current could not be given at a place and time.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CurrentError {
    /// The position is outside the data or on land (a masked cell).
    #[error("no current data at NED ({x_m:.1}, {y_m:.1}, {z_m:.1}) m, t = {t_s:.1} s: {reason}")]
    NoData {
        /// North (m).
        x_m: f64,
        /// East (m).
        y_m: f64,
        /// Down (m).
        z_m: f64,
        /// Time (s).
        t_s: f64,
        /// What is missing.
        reason: String,
    },
}

/// A water velocity field in NED, varying in space and time.
pub trait CurrentField: Send + Sync {
    /// The current at `position_ned_m` and time `t_s`, and its rate of change along a motion
    /// with velocity `motion_ned_mps` over ground.
    fn sample(
        &self,
        position_ned_m: &Vector3,
        t_s: f64,
        motion_ned_mps: &Vector3,
    ) -> Result<CurrentSample, CurrentError>;

    /// The field as [`std::any::Any`], for the kinds that have a faster form for the planner
    /// (an ensemble member: [`perturbed::Perturbed`] becomes a [`tabulated::Tabulated`]);
    /// `None` for the others.
    fn as_any(&self) -> Option<&dyn std::any::Any> {
        None
    }

    /// Whether [`Self::sample`]'s rate with no motion is the time derivative of a field
    /// continuously differentiable in time, which the planner then takes instead of a finite
    /// difference (ensemble members: a sum of Fourier modes); `false` for data interpolated
    /// in time, whose derivative jumps at the data's times.
    fn has_time_derivative(&self) -> bool {
        false
    }
}

impl<C: CurrentField + ?Sized> CurrentField for &C {
    fn sample(&self, p: &Vector3, t: f64, m: &Vector3) -> Result<CurrentSample, CurrentError> {
        (**self).sample(p, t, m)
    }
}

/// The same water velocity everywhere, always.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Uniform {
    /// Water velocity (m/s, NED).
    pub velocity_ned_mps: Vector3,
}

impl Uniform {
    /// A uniform current of `velocity_ned_mps`.
    pub fn new(velocity_ned_mps: Vector3) -> Self {
        Self { velocity_ned_mps }
    }
    /// Still water.
    pub fn still() -> Self {
        Self::default()
    }
}

impl CurrentField for Uniform {
    #[inline]
    fn sample(&self, _: &Vector3, _: f64, _: &Vector3) -> Result<CurrentSample, CurrentError> {
        Ok(CurrentSample {
            velocity_ned_mps: self.velocity_ned_mps,
            rate_ned_mps2: Vector3::zeros(),
        })
    }

    fn has_time_derivative(&self) -> bool {
        true
    }
}

/// Velocities that take turns, each lasting `period_s`, the first from `t = 0`; the change is
/// a step (the paper's reversing current, Section 4.1), so the rate is zero between changes.
#[derive(Clone, Debug, PartialEq)]
pub struct Alternating {
    /// The velocities in turn (m/s, NED); at least one.
    pub velocities_ned_mps: Vec<Vector3>,
    /// How long each lasts (s), > 0.
    pub period_s: f64,
}

impl Alternating {
    /// Index of the velocity in force at `t_s` (times before 0 count as the first).
    #[inline]
    pub fn index_at(&self, t_s: f64) -> usize {
        if t_s <= 0.0 {
            return 0;
        }
        ((t_s / self.period_s).floor() as usize) % self.velocities_ned_mps.len()
    }
    /// Velocity in force at `t_s`.
    #[inline]
    pub fn velocity_at(&self, t_s: f64) -> Vector3 {
        self.velocities_ned_mps[self.index_at(t_s)]
    }
}

impl CurrentField for Alternating {
    #[inline]
    fn sample(&self, _: &Vector3, t_s: f64, _: &Vector3) -> Result<CurrentSample, CurrentError> {
        Ok(CurrentSample {
            velocity_ned_mps: self.velocity_at(t_s),
            rate_ned_mps2: Vector3::zeros(),
        })
    }
}

/// One harmonic constituent of a tidal current: `a cos(2 pi t / T - phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constituent {
    /// Period `T` (s), > 0 (M2: 44714 s).
    pub period_s: f64,
    /// Amplitude vector `a` (m/s, NED).
    pub amplitude_ned_mps: Vector3,
    /// Phase (rad).
    pub phase_rad: f64,
}

/// Tidal current uniform in space: `v(t) = mean + sum_k a_k cos(2 pi t / T_k - phase_k)`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Tidal {
    /// Mean (residual) current (m/s, NED).
    pub mean_ned_mps: Vector3,
    /// Constituents.
    pub constituents: Vec<Constituent>,
}

impl Tidal {
    /// Velocity at `t_s`.
    pub fn velocity_at(&self, t_s: f64) -> Vector3 {
        self.constituents.iter().fold(self.mean_ned_mps, |acc, c| {
            acc + c.amplitude_ned_mps * (2.0 * PI * t_s / c.period_s - c.phase_rad).cos()
        })
    }
    /// Velocity and its time derivative at `t_s`, in one pass.
    pub fn velocity_and_rate(&self, t_s: f64) -> (Vector3, Vector3) {
        let mut v = self.mean_ned_mps;
        let mut dv = Vector3::zeros();
        for c in &self.constituents {
            let omega = 2.0 * PI / c.period_s;
            let (s, co) = (omega * t_s - c.phase_rad).sin_cos();
            v += c.amplitude_ned_mps * co;
            dv -= c.amplitude_ned_mps * (omega * s);
        }
        (v, dv)
    }
    /// The same tide with the constituents of one period summed into two (in phase and in
    /// quadrature: `sum_k a_k cos(w t - phi_k) = C cos(w t) + S sin(w t)`, `C = sum_k a_k
    /// cos(phi_k)`, `S = sum_k a_k sin(phi_k)`), so an ensemble's mean of `n` phases costs two
    /// cosines, not `n`. Periods with one constituent are kept as they are; the order is
    /// that of each period's first constituent.
    pub fn merged(&self) -> Tidal {
        let mut out = Tidal {
            mean_ned_mps: self.mean_ned_mps,
            constituents: Vec::new(),
        };
        let mut done: Vec<u64> = Vec::new();
        for c in &self.constituents {
            let key = c.period_s.to_bits();
            if done.contains(&key) {
                continue;
            }
            done.push(key);
            let same: Vec<&Constituent> = self
                .constituents
                .iter()
                .filter(|x| x.period_s.to_bits() == key)
                .collect();
            if same.len() == 1 {
                out.constituents.push(*c);
                continue;
            }
            let (mut cos_part, mut sin_part) = (Vector3::zeros(), Vector3::zeros());
            for x in same {
                let (s, co) = x.phase_rad.sin_cos();
                cos_part += x.amplitude_ned_mps * co;
                sin_part += x.amplitude_ned_mps * s;
            }
            for (amplitude_ned_mps, phase_rad) in [(cos_part, 0.0), (sin_part, 0.5 * PI)] {
                out.constituents.push(Constituent {
                    period_s: c.period_s,
                    amplitude_ned_mps,
                    phase_rad,
                });
            }
        }
        out
    }

    /// Time derivative of the velocity at `t_s`.
    pub fn rate_at(&self, t_s: f64) -> Vector3 {
        self.constituents.iter().fold(Vector3::zeros(), |acc, c| {
            let omega = 2.0 * PI / c.period_s;
            acc - c.amplitude_ned_mps * (omega * (omega * t_s - c.phase_rad).sin())
        })
    }
}

impl CurrentField for Tidal {
    #[inline]
    fn sample(&self, _: &Vector3, t_s: f64, _: &Vector3) -> Result<CurrentSample, CurrentError> {
        let (v, dv) = self.velocity_and_rate(t_s);
        Ok(CurrentSample {
            velocity_ned_mps: v,
            rate_ned_mps2: dv,
        })
    }

    fn has_time_derivative(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn alternating_takes_turns() {
        let a = Alternating {
            velocities_ned_mps: vec![Vector3::new(0.2, 0.0, 0.0), Vector3::new(-0.2, 0.0, 0.0)],
            period_s: 10.0,
        };
        assert_eq!(a.index_at(-1.0), 0);
        assert_eq!(a.index_at(9.99), 0);
        assert_eq!(a.index_at(10.0), 1);
        assert_eq!(a.index_at(25.0), 0);
    }

    #[test]
    fn tidal_rate_is_derivative_of_velocity() {
        let tide = Tidal {
            mean_ned_mps: Vector3::new(0.05, 0.0, 0.0),
            constituents: vec![
                Constituent {
                    period_s: 44714.0,
                    amplitude_ned_mps: Vector3::new(0.3, 0.1, 0.0),
                    phase_rad: 0.4,
                },
                Constituent {
                    period_s: 43200.0,
                    amplitude_ned_mps: Vector3::new(0.1, -0.05, 0.0),
                    phase_rad: 1.0,
                },
            ],
        };
        for &t in &[0.0, 1000.0, 20000.0, 77777.0] {
            let h = 1e-2;
            let fd = (tide.velocity_at(t + h) - tide.velocity_at(t - h)) / (2.0 * h);
            let rate = tide.rate_at(t);
            let (v, r2) = tide.velocity_and_rate(t);
            for i in 0..3 {
                assert_relative_eq!(rate[i], fd[i], epsilon = 1e-10);
                assert_relative_eq!(r2[i], rate[i], epsilon = 1e-15);
                assert_relative_eq!(v[i], tide.velocity_at(t)[i], epsilon = 1e-15);
            }
        }
        assert_relative_eq!(
            tide.velocity_at(0.0).x,
            0.05 + 0.3 * 0.4f64.cos() + 0.1 * 1f64.cos()
        );
    }

    /// Constituents of one period merged into two give the same tide and rate.
    #[test]
    fn merged_constituents_are_the_same_tide() {
        let tide = Tidal {
            mean_ned_mps: Vector3::new(0.02, -0.01, 0.0),
            constituents: (0..30)
                .map(|k| Constituent {
                    period_s: if k % 7 == 3 { 43_200.0 } else { 44_714.0 },
                    amplitude_ned_mps: Vector3::new(0.01 * k as f64, 0.002, 0.0),
                    phase_rad: 0.21 * k as f64,
                })
                .chain(std::iter::once(Constituent {
                    period_s: 86_400.0,
                    amplitude_ned_mps: Vector3::new(0.05, 0.0, 0.0),
                    phase_rad: 1.0,
                }))
                .collect(),
        };
        let m = tide.merged();
        assert_eq!(m.constituents.len(), 5);
        assert_eq!(m.constituents[4], tide.constituents[30]);
        for k in 0..500 {
            let t = 613.7 * k as f64;
            let (a, da) = tide.velocity_and_rate(t);
            let (b, db) = m.velocity_and_rate(t);
            assert!((a - b).norm() < 1e-12 && (da - db).norm() < 1e-15, "{t}");
        }
    }
}
