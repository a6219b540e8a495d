//! Fixed-step integration of `x_dot = f(t, x)`: the classical 4th-order Runge-Kutta method
//! over a [`Dynamics`] trait, on fixed-size vectors, with no allocation per step. Every step
//! checks the new state for non-finite values, so a diverging integration is an error and never
//! a silent NaN.

use nalgebra::SVector;

/// A system `x_dot = f(t, x)` of `N` states.
pub trait Dynamics<const N: usize> {
    /// Why the derivative cannot be evaluated (e.g. a singularity).
    type Error;
    /// `f(t, x)`.
    fn derivative(&self, t_s: f64, x: &SVector<f64, N>) -> Result<SVector<f64, N>, Self::Error>;
}

/// Why an integration step failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError<E> {
    /// The derivative could not be evaluated.
    // The model's error is the source, printed by whoever prints the chain: not repeated here.
    #[error("at t = {t_s} s")]
    Model {
        /// Time of the step (s).
        t_s: f64,
        /// The model's error.
        source: E,
    },
    /// The state became infinite or NaN: the step is too large or the system diverges.
    #[error("state became non-finite at t = {t_s} s (element {index}); the time step is too large or the motion diverges")]
    NonFinite {
        /// Time of the step (s).
        t_s: f64,
        /// First non-finite element.
        index: usize,
    },
}

/// One classical RK4 step of size `dt_s` from `(t_s, x)`, writing the new state into `x`.
/// On error `x` is left as it was.
#[inline]
pub fn rk4_step<D: Dynamics<N>, const N: usize>(
    dynamics: &D,
    t_s: f64,
    x: &mut SVector<f64, N>,
    dt_s: f64,
) -> Result<(), StepError<D::Error>> {
    let wrap = |source| StepError::Model { t_s, source };
    let h2 = 0.5 * dt_s;
    let k1 = dynamics.derivative(t_s, x).map_err(wrap)?;
    let k2 = dynamics
        .derivative(t_s + h2, &(*x + k1 * h2))
        .map_err(wrap)?;
    let k3 = dynamics
        .derivative(t_s + h2, &(*x + k2 * h2))
        .map_err(wrap)?;
    let k4 = dynamics
        .derivative(t_s + dt_s, &(*x + k3 * dt_s))
        .map_err(wrap)?;
    let next = *x + (k1 + (k2 + k3) * 2.0 + k4) * (dt_s / 6.0);
    if let Some(index) = next.iter().position(|v| !v.is_finite()) {
        return Err(StepError::NonFinite {
            t_s: t_s + dt_s,
            index,
        });
    }
    *x = next;
    Ok(())
}

/// A scalar equation `x_dot = f(t, x)` as a one-state [`Dynamics`], so that it steps with the
/// same [`rk4_step`] (the planners' position along the path, `ds/dt = g(s, t)`).
pub struct Scalar<F>(pub F);

impl<F, E> Dynamics<1> for Scalar<F>
where
    F: Fn(f64, f64) -> Result<f64, E>,
{
    type Error = E;
    #[inline]
    fn derivative(&self, t_s: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, E> {
        Ok(SVector::<f64, 1>::new((self.0)(t_s, x[0])?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    struct Oscillator;
    impl Dynamics<2> for Oscillator {
        type Error = std::convert::Infallible;
        fn derivative(&self, _: f64, x: &Vector2<f64>) -> Result<Vector2<f64>, Self::Error> {
            Ok(Vector2::new(x[1], -x[0]))
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |dt: f64| {
            let mut x = Vector2::new(1.0, 0.0);
            let n = (1.0 / dt).round() as usize;
            for k in 0..n {
                rk4_step(&Oscillator, k as f64 * dt, &mut x, dt).unwrap();
            }
            (x[0] - 1f64.cos()).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!((ratio - 16.0).abs() < 0.5, "error ratio {ratio}");
    }

    struct Blowup;
    impl Dynamics<1> for Blowup {
        type Error = std::convert::Infallible;
        fn derivative(
            &self,
            _: f64,
            x: &nalgebra::Vector1<f64>,
        ) -> Result<nalgebra::Vector1<f64>, Self::Error> {
            Ok(nalgebra::Vector1::new(x[0] * x[0] * x[0]))
        }
    }

    #[test]
    fn divergence_is_an_error_and_keeps_the_state() {
        let mut x = nalgebra::Vector1::new(1e100);
        let err = rk4_step(&Blowup, 0.0, &mut x, 1.0).unwrap_err();
        assert!(matches!(err, StepError::NonFinite { .. }));
        assert_eq!(x[0], 1e100);
    }
}
