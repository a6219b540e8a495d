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
