//! The inner loop of the paper's Fig. 1: reference generation along a smooth path
//! ([`reference`](mod@reference)), the backstepping tracking controller of eq. (5)-(8) ([`tracking`]), thrust
//! allocation to the thrusters ([`allocation`], `tau = B f`) and the thrusters' electrical
//! characteristic from bollard data ([`thruster`], the paper's eq. 9 read backwards: the
//! current a thrust costs).

pub mod actuators;
pub mod allocation;
pub mod reference;
pub mod thruster;
pub mod tracking;

use crate::frames::EulerTrig;
use crate::vehicle::VehicleModel;
use crate::Vector6;
use reference::{PathPoint, Reference};

/// What a controller is given at a control tick: the vehicle's model, its pose `eta` (the
/// attitude's sines and cosines already computed) and velocity over ground `nu`, the reference
/// to follow and the path's point it lies at, the tick `dt_s`, and whether the integral may
/// grow (`false` while the actuators saturate: anti-windup).
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a> {
    /// The vehicle's rigid-body and hydrodynamic model.
    pub model: &'a VehicleModel,
    /// The sines and cosines of `eta`'s attitude.
    pub attitude: &'a EulerTrig,
    /// Pose `[n, e, d, phi, theta, psi]` (m, rad).
    pub eta: &'a Vector6,
    /// Body velocity over ground `[u, v, w, p, q, r]` (m/s, rad/s).
    pub nu: &'a Vector6,
    /// The reference pose and its derivatives.
    pub reference: &'a Reference,
    /// The path's point the reference lies at (its heading and curvature).
    pub path_point: &'a PathPoint,
    /// The control tick (s).
    pub dt_s: f64,
    /// Whether the integral term may grow.
    pub integrate: bool,
}
