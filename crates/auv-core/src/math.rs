//! The elementary functions of the REMUS 100's derivative (`crate::remus100`), which takes
//! five of them a call: the platform's (`std`, hence the system's `libm`) by default; with the
//! cargo feature `elementary`, the hand-written ones of `crate::elementary` (minimax
//! polynomials within 2 units in the last place).
//!
//! What the feature buys, measured on this project's 2-core x86-64 machine
//! (`cargo bench -p auv-energy --bench dynamics`, `derivative_remus100*`): about 22 ns of a
//! 0.53 us closed-loop step of one torpedo (the calls into `libm` are calls the compiler cannot
//! see through); and the torpedo's outputs in the same bits on every processor and `libm`,
//! since its functions are additions and multiplications in a fixed order. Without it the
//! torpedo's numbers may differ in the last bits between platforms' `libm`s (the BlueROV2's
//! never go through these functions' differences: its model is the same on both, see
//! `.ci/arm.sh`). Every other model uses `std` either way.

#[cfg(feature = "elementary")]
pub(crate) use crate::elementary::{atan, atan2, exp, sin_cos};

#[cfg(not(feature = "elementary"))]
pub(crate) use platform::{atan, atan2, exp, sin_cos};

#[cfg(not(feature = "elementary"))]
mod platform {
    /// The sine and cosine of `x` (rad).
    #[inline]
    pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
        x.sin_cos()
    }

    /// `e^x`.
    #[inline]
    pub(crate) fn exp(x: f64) -> f64 {
        x.exp()
    }

    /// The arctangent of `x` (rad).
    #[inline]
    pub(crate) fn atan(x: f64) -> f64 {
        x.atan()
    }

    /// The angle of `(x, y)` (rad).
    #[inline]
    pub(crate) fn atan2(y: f64, x: f64) -> f64 {
        y.atan2(x)
    }
}
