//! A torpedo-shaped AUV: the REMUS 100 of Fossen (2021), *Handbook of Marine Craft
//! Hydrodynamics and Motion Control*, 2nd ed., Section 8.4.2, term by term as in the field's
//! reference implementation (PythonVehicleSimulator's `vehicles/remus100.py`): one propeller,
//! a tail rudder and stern planes, each actuator a first-order lag toward its command.
//!
//! With `nu_r = nu - nu_c` (the current enters in the body frame,
//! `nu_c = V_c [cos(beta_c - psi), sin(beta_c - psi), 0, 0, 0, 0]`):
//!
//! ```text
//! M (nu_dot - nu_c_dot) = tau(delta_r, delta_s, n; nu_r) + tau_liftdrag + tau_crossflow
//!                         - (C_RB(nu_r) + C_A(nu_r) + D(U_r)) nu_r - g(eta)
//! ```
//!
//! - `M = M_RB + M_A`: the spheroid's rigid body about its CG (`r_bg = (0, 0, 0.02)` m) moved
//!   to the CO, `H(r_bg)^T M_CG H(r_bg)` (Fossen eq. 3.42); added mass from Lamb's k-factors,
//!   roll `0.3 I_x`.
//! - `C_RB`, `C_A` from the mass matrices at `nu_r` (Fossen eq. 3.46), the `C_A` Munk terms in
//!   pitch and yaw set to zero as the reference does.
//! - `D`: linear damping from time constants (surge, sway, heave 20 s; yaw 1 s) and damping
//!   ratios (roll 0.3, pitch 0.8 of the restoring frequencies), surge and sway scaled by
//!   `exp(-3 U_r)`.
//! - Hull lift and drag (a wing of span `D`, area `0.7 L D`, `CD_0` from `Cd = 0.42`) at the
//!   angle of attack `atan2(w_r, u_r)`; Hoerner's cross-flow drag by 20 strips.
//! - Fins: lift `-1/2 rho U^2 A CL delta` at the horizontal (rudder) and vertical (stern
//!   planes) relative speeds, induced drag `-1/2 rho U^2 A CL delta^2`, moments at `x = -L/2`.
//! - Propeller (D = 0.14 m, Allen et al. 2000): `K_T`, `K_Q` linear in the advance number with
//!   `V_a = 0.944 U`, thrust deduction 0.1; in reverse the `J_a` term is dropped. The
//!   propeller torque, divided by 10, is the roll moment.

use crate::frames::{EulerSingularity, EulerTrig, EULER_SINGULARITY_COS};
use crate::integrate::Dynamics;
use crate::math;
use crate::{Matrix6, Vector3, Vector6};
use nalgebra::SVector;

/// Density of sea water in the model (kg/m^3).
pub const RHO_KGPM3: f64 = 1026.0;
/// Gravity (m/s^2).
pub const G_MPS2: f64 = 9.81;
/// Propeller diameter (m), and its thrust and torque coefficients at zero and at the largest
/// advance number (Allen et al. 2000, as the reference has them).
const PROPELLER_D_M: f64 = 0.14;
const JA_MAX: f64 = 0.6632;
const KT_0: f64 = 0.4566;
const KQ_0: f64 = 0.0700;
const KT_MAX: f64 = 0.1798;
const KQ_MAX: f64 = 0.0312;
/// Thrust deduction: the hull keeps this part of the propeller's thrust.
const THRUST_DEDUCTION: f64 = 0.1;
/// Area of the two fins of a pair (m^2) and the lift slopes of the rudder and the stern planes.
const FIN_AREA_M2: f64 = 2.0 * 0.00665;
const CL_RUDDER: f64 = 0.5;
const CL_STERN: f64 = 0.7;
/// The fins' and the propeller's time constants (s), and their reciprocals (1/s), which the
/// derivative multiplies by.
const FIN_TIME_CONSTANT_S: f64 = 0.1;
const PROPELLER_TIME_CONSTANT_S: f64 = 1.0;
const FIN_RATE_PER_S: f64 = 1.0 / FIN_TIME_CONSTANT_S;
const PROPELLER_RATE_PER_S: f64 = 1.0 / PROPELLER_TIME_CONSTANT_S;

/// The actuators: tail rudder and stern-plane angles (rad; a positive rudder turns to
/// starboard, a positive stern plane dives) and propeller speed (rpm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Actuators {
    /// Tail rudder (rad).
    pub rudder_rad: f64,
    /// Stern planes (rad).
    pub stern_rad: f64,
    /// Propeller (rpm).
    pub propeller_rpm: f64,
}

impl Actuators {
    /// The actuators' states in a torpedo's 15-element state `[eta; nu; rudder, stern, rpm]`.
    #[inline]
    pub fn of_state(x: &Vector15) -> Self {
        Self {
            rudder_rad: x[12],
            stern_rad: x[13],
            propeller_rpm: x[14],
        }
    }
}

/// A uniform current as the reference takes it: speed and the direction it flows toward.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HorizontalCurrent {
    /// Speed (m/s).
    pub speed_mps: f64,
    /// Direction the water flows toward, from north (rad).
    pub direction_rad: f64,
}

impl HorizontalCurrent {
    /// The current's north and east components (m/s), `V_c (cos beta, sin beta)`.
    pub fn north_east_mps(&self) -> (f64, f64) {
        let (s, c) = self.direction_rad.sin_cos();
        (self.speed_mps * c, self.speed_mps * s)
    }
}

/// The REMUS 100 model, its matrices computed once.
#[derive(Clone, Debug, PartialEq)]
pub struct Remus100 {
    length_m: f64,
    diameter_m: f64,
    mass_kg: f64,
    m_rb: Matrix6,
    m_a: Matrix6,
    m: Matrix6,
    m_inv: Matrix6,
    buoyancy_n: f64,
    r_bg_m: Vector3,
    r_bb_m: Vector3,
    area_m2: f64,
    cd_0: f64,
    w_roll_rad_s: f64,
    w_pitch_rad_s: f64,
    cy_2d: f64,
    /// Hull lift slope `CL_alpha = pi AR / (1 + sqrt(1 + (AR/2)^2))` and induced-drag factor
    /// `1 / (pi e AR)` (Oswald efficiency 0.7) of the hull as a wing of span `D`.
    cl_alpha: f64,
    induced_drag: f64,
    /// The entries of `M_RB` and `M_RB + M_A` that [`Self::coriolis`] multiplies.
    coriolis_k: [f64; 12],
    /// Linear damping at zero speed (surge and sway then scaled by `exp(-3 U_r)`).
    damping0: Vector6,
    /// Over the cross-flow stations, the sums of `x_i^j` (`j = 0..3`) above station `m` less
    /// those below, times the strips' drag factor: `[m][j] = -k (S_21 - 2 S_m)` with `S_m` the
    /// prefix sums of the first `m` stations and `k = 1/2 rho D C_y,2D (L / 20)`.
    strip_signed: [[f64; 4]; 22],
    /// Stations per metre of hull (`20 / L`).
    strips_per_m: f64,
    /// `1/2 rho A` of the hull as a wing: its lift and drag per squared speed and coefficient.
    hull_q: f64,
    /// The restoring terms' constants `[W - B, y, z, x]` of `r_g W - r_b B` (N, N m).
    restoring_k: [f64; 4],
    /// Largest rudder and stern-plane angle (rad).
    pub max_fin_rad: f64,
    /// Largest propeller speed (rpm).
    pub max_rpm: f64,
}

/// Whether `a`'s only off-diagonal entries couple surge with pitch (0, 4) and sway with roll
/// (1, 3), as the mass matrices of a body whose centre of gravity lies below its origin
/// (`r_g = (0, 0, z_g)`) do: the products of [`Remus100::coriolis`] and the derivative skip
/// the other entries.
fn is_coupled(a: &Matrix6) -> bool {
    (0..6).all(|i| {
        (0..6).all(|j| {
            i == j || matches!((i, j), (0, 4) | (4, 0) | (1, 3) | (3, 1)) || a[(i, j)] == 0.0
        })
    })
}

/// `S(a)`, with `S(a) b = a x b`.
fn skew(a: &Vector3) -> crate::Matrix3 {
    crate::frames::skew(a)
}

/// Hoerner's 2-D cross-flow drag coefficient against beam over twice the draft (digitized
/// curve, linear between points, constant beyond).
fn hoerner(ratio: f64) -> f64 {
    const X: [f64; 20] = [
        0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336, 0.9880,
        1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031,
    ];
    const Y: [f64; 20] = [
        1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796, 0.8284,
        0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593,
    ];
    if ratio <= X[0] {
        return Y[0];
    }
    if ratio >= X[19] {
        return Y[19];
    }
    let i = X.partition_point(|x| *x <= ratio);
    Y[i - 1] + (Y[i] - Y[i - 1]) * (ratio - X[i - 1]) / (X[i] - X[i - 1])
}

impl Default for Remus100 {
    fn default() -> Self {
        Self::new()
    }
}

impl Remus100 {
    /// The published REMUS 100.
    pub fn new() -> Self {
        let (length, diameter) = (1.6, 0.19);
        let (a, b) = (length / 2.0, diameter / 2.0);
        let area = 0.7 * length * diameter;
        let r_bg = Vector3::new(0.0, 0.0, 0.02);
        let r_bb = Vector3::zeros();
        let cd_0 = 0.42 * std::f64::consts::PI * b * b / area;
        let m = 4.0 / 3.0 * std::f64::consts::PI * RHO_KGPM3 * a * b * b;
        let ix = 0.4 * m * b * b;
        let iy = 0.2 * m * (a * a + b * b);
        let m_cg = Matrix6::from_diagonal(&Vector6::from([m, m, m, ix, iy, iy]));
        let mut h = Matrix6::identity();
        h.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&skew(&r_bg).transpose());
        let m_rb = h.transpose() * m_cg * h;
        let weight = m * G_MPS2;
        // Lamb's k-factors of a prolate spheroid.
        let e = (1.0 - (b / a).powi(2)).sqrt();
        let log = ((1.0 + e) / (1.0 - e)).ln();
        let alpha_0 = 2.0 * (1.0 - e * e) / e.powi(3) * (0.5 * log - e);
        let beta_0 = 1.0 / (e * e) - (1.0 - e * e) / (2.0 * e.powi(3)) * log;
        let k1 = alpha_0 / (2.0 - alpha_0);
        let k2 = beta_0 / (2.0 - beta_0);
        let k_prime = e.powi(4) * (beta_0 - alpha_0)
            / ((2.0 - e * e) * (2.0 * e * e - (2.0 - e * e) * (beta_0 - alpha_0)));
        let m_a = Matrix6::from_diagonal(&Vector6::from([
            m * k1,
            m * k2,
            m * k2,
            0.3 * ix,
            k_prime * iy,
            k_prime * iy,
        ]));
        let mm = m_rb + m_a;
        let m_inv = mm
            .try_inverse()
            .expect("the REMUS 100 mass matrix is invertible");
        // The products below skip the zero entries of this pattern.
        assert!(is_coupled(&m_rb) && is_coupled(&m_inv));
        let bg = r_bg.z - r_bb.z;
        let ar = diameter * diameter / area;
        let (w_roll, w_pitch) = (
            (weight * bg / mm[(3, 3)]).sqrt(),
            (weight * bg / mm[(4, 4)]).sqrt(),
        );
        let damping0 = Vector6::from([
            mm[(0, 0)] / 20.0,
            mm[(1, 1)] / 20.0,
            mm[(2, 2)] / 20.0,
            mm[(3, 3)] * 2.0 * 0.3 * w_roll,
            mm[(4, 4)] * 2.0 * 0.8 * w_pitch,
            mm[(5, 5)] / 1.0,
        ]);
        let mut strip_sums = [[0.0f64; 4]; 22];
        for i in 0..21 {
            let x = -length / 2.0 + i as f64 * (length / 20.0);
            strip_sums[i + 1] = std::array::from_fn(|j| strip_sums[i][j] + x.powi(j as i32));
        }
        let cy_2d = hoerner(diameter / (2.0 * diameter));
        let cross_flow_k = 0.5 * RHO_KGPM3 * diameter * cy_2d * (length / 20.0);
        let strip_signed = strip_sums.map(|below| {
            std::array::from_fn(|j| -cross_flow_k * (strip_sums[21][j] - 2.0 * below[j]))
        });
        let (weight, buoyancy) = (weight, weight);
        let (rb, ma) = (&m_rb, &m_a);
        let coriolis_k = [
            rb[(0, 0)],
            rb[(0, 4)],
            rb[(1, 1)],
            rb[(1, 3)],
            rb[(2, 2)],
            rb[(1, 1)] + ma[(1, 1)],
            rb[(2, 2)] + ma[(2, 2)],
            rb[(3, 1)],
            rb[(3, 3)] + ma[(3, 3)],
            rb[(4, 0)],
            rb[(4, 4)] + ma[(4, 4)],
            rb[(5, 5)] + ma[(5, 5)],
        ];
        Self {
            coriolis_k,
            strip_signed,
            strips_per_m: 20.0 / length,
            hull_q: 0.5 * RHO_KGPM3 * area,
            restoring_k: [
                weight - buoyancy,
                r_bg.y * weight - r_bb.y * buoyancy,
                r_bg.z * weight - r_bb.z * buoyancy,
                r_bg.x * weight - r_bb.x * buoyancy,
            ],
            cl_alpha: std::f64::consts::PI * ar / (1.0 + (1.0 + (ar / 2.0).powi(2)).sqrt()),
            induced_drag: 1.0 / (std::f64::consts::PI * 0.7 * ar),
            damping0,
            length_m: length,
            diameter_m: diameter,
            mass_kg: m,
            m_rb,
            m_a,
            w_roll_rad_s: w_roll,
            w_pitch_rad_s: w_pitch,
            m: mm,
            m_inv,
            buoyancy_n: buoyancy,
            r_bg_m: r_bg,
            r_bb_m: r_bb,
            area_m2: area,
            cd_0,
            cy_2d,
            max_fin_rad: 15f64.to_radians(),
            max_rpm: 1525.0,
        }
    }

    /// Length (m).
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Hull diameter (m).
    pub fn diameter_m(&self) -> f64 {
        self.diameter_m
    }

    /// Mass (kg).
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// The fins' time constant (s): each fin is a first-order lag toward its command.
    pub fn fin_time_constant_s(&self) -> f64 {
        FIN_TIME_CONSTANT_S
    }

    /// The propeller's time constant (s).
    pub fn propeller_time_constant_s(&self) -> f64 {
        PROPELLER_TIME_CONSTANT_S
    }

    /// Total mass matrix `M = M_RB + M_A` about the CO.
    pub fn mass_matrix(&self) -> &Matrix6 {
        &self.m
    }

    /// The actuators' states within their limits (amplitude saturation).
    pub(crate) fn saturated(&self, a: &Actuators) -> Actuators {
        let clamp = |x: f64, max: f64| if x.abs() >= max { max.copysign(x) } else { x };
        Actuators {
            rudder_rad: clamp(a.rudder_rad, self.max_fin_rad),
            stern_rad: clamp(a.stern_rad, self.max_fin_rad),
            propeller_rpm: clamp(a.propeller_rpm, self.max_rpm),
        }
    }

    /// Propeller thrust (N) and torque (N m) at `n_rpm` and speed over ground `speed_mps`:
    /// `rho D^4 (K_T0 |n| n + (K_Tmax - K_T0) / J_max (V_a / D) |n|)`, and the torque's with
    /// `D^5` and `K_Q`; in reverse (`n <= 0`) without the advance term.
    #[inline]
    pub fn propeller(&self, n_rpm: f64, speed_mps: f64) -> (f64, f64) {
        const D4: f64 = RHO_KGPM3 * PROPELLER_D_M * PROPELLER_D_M * PROPELLER_D_M * PROPELLER_D_M;
        const D5: f64 = D4 * PROPELLER_D_M;
        // The advance term's coefficient per (m/s) of speed over ground: `V_a = 0.944 U`.
        const JT: f64 = D4 * (KT_MAX - KT_0) / JA_MAX * 0.944 / PROPELLER_D_M;
        const JQ: f64 = D5 * (KQ_MAX - KQ_0) / JA_MAX * 0.944 / PROPELLER_D_M;
        let n = n_rpm * (1.0 / 60.0);
        let n2 = n.abs() * n;
        if n > 0.0 {
            let j = speed_mps * n;
            (D4 * KT_0 * n2 + JT * j, D5 * KQ_0 * n2 + JQ * j)
        } else {
            (D4 * KT_0 * n2, D5 * KQ_0 * n2)
        }
    }

    /// The propeller's shaft power `2 pi n Q` (W) at the actuators `a` and the velocity `nu`.
    pub fn shaft_power_w(&self, nu: &Vector6, a: &Actuators) -> f64 {
        let a = self.saturated(a);
        let speed = Vector3::new(nu[0], nu[1], nu[2]).norm();
        let (_, q) = self.propeller(a.propeller_rpm, speed);
        2.0 * std::f64::consts::PI * (a.propeller_rpm / 60.0) * q
    }

    /// `nu_dot` at pose `eta`, velocity over ground `nu`, actuator states `a`, in `current`,
    /// and the actuators' rates toward the commands `cmd`.
    pub fn acceleration(
        &self,
        eta: &Vector6,
        nu: &Vector6,
        a: &Actuators,
        cmd: &Actuators,
        current: &HorizontalCurrent,
    ) -> (Vector6, Actuators) {
        let e = EulerTrig::from_sin_cos(
            math::sin_cos(eta[3]),
            math::sin_cos(eta[4]),
            math::sin_cos(eta[5]),
        );
        self.acceleration_with(&e, nu, a, cmd, current.north_east_mps())
    }

    /// [`Self::acceleration`] with the attitude's sines and cosines `e` and the current's
    /// north and east components `(c_n, c_e)` (m/s) known. The terms are the functions
    /// below, written out in scalars (what the hot path costs is the arithmetic, so the zero
    /// entries of the matrices are skipped and the constants folded once in [`Self::new`]).
    #[inline(always)]
    fn acceleration_with(
        &self,
        e: &EulerTrig,
        nu: &Vector6,
        a: &Actuators,
        cmd: &Actuators,
        (c_n, c_e): (f64, f64),
    ) -> (Vector6, Actuators) {
        let (u_c, v_c) = current_in_body_mps((c_n, c_e), (e.spsi, e.cpsi));
        let mut nu_r = *nu;
        nu_r[0] -= u_c;
        nu_r[1] -= v_c;
        let (ur, vr, wr) = (nu_r[0], nu_r[1], nu_r[2]);
        // The angle of attack: `atan(w_r / u_r)` forward (the same angle as the reference's
        // `atan2`, to rounding, and cheaper), `atan2` otherwise. The sines, cosines,
        // arctangent and exponential of this derivative are `crate::math`'s: the platform's,
        // or with the `elementary` feature written out in arithmetic.
        let alpha = if ur > 0.0 {
            math::atan(wr / ur)
        } else {
            math::atan2(wr, ur)
        };
        let speed = (nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2]).sqrt();
        let u_rh2 = ur * ur + vr * vr;
        let u_rv2 = ur * ur + wr * wr;
        let u_r2 = u_rh2 + wr * wr;
        let u_r = u_r2.sqrt();
        let s = self.saturated(a);
        // The angle of attack's cosine and sine from the velocity (atan2's own angle).
        let u_rv = u_rv2.sqrt();
        let (sa, ca) = if u_rv > 0.0 {
            let inv = 1.0 / u_rv;
            (wr * inv, ur * inv)
        } else {
            (0.0, 1.0)
        };
        let lift_drag = self.lift_drag_at(alpha, (sa, ca), u_r2);
        let cross_flow = self.cross_flow(&nu_r);
        let tau = self.actuator_force_at(u_rh2, u_rv2, speed, &s);
        let decay = math::exp(-3.0 * u_r);
        let d = &self.damping0;
        let c = self.coriolis(&nu_r);
        let r = &self.restoring_k;
        let (sth, cth, sphi, cphi) = (e.sth, e.cth, e.sphi, e.cphi);
        let (csp, ccp) = (cth * sphi, cth * cphi);
        // `tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g`.
        let sum = [
            tau[0] + lift_drag.0 - c[0] - d[0] * decay * ur - r[0] * sth,
            tau[1] + cross_flow.0 - c[1] - d[1] * decay * vr + r[0] * csp,
            tau[2] + lift_drag.1 - c[2] - d[2] * wr + r[0] * ccp,
            tau[3] - c[3] - d[3] * nu_r[3] + r[1] * ccp - r[2] * csp,
            tau[4] - c[4] - d[4] * nu_r[4] - r[2] * sth - r[3] * ccp,
            tau[5] + cross_flow.1 - c[5] - d[5] * nu_r[5] + r[3] * csp + r[1] * sth,
        ];
        let mi = &self.m_inv;
        let nu_dot = Vector6::new(
            nu[5] * v_c + mi[(0, 0)] * sum[0] + mi[(0, 4)] * sum[4],
            -nu[5] * u_c + mi[(1, 1)] * sum[1] + mi[(1, 3)] * sum[3],
            mi[(2, 2)] * sum[2],
            mi[(3, 1)] * sum[1] + mi[(3, 3)] * sum[3],
            mi[(4, 0)] * sum[0] + mi[(4, 4)] * sum[4],
            mi[(5, 5)] * sum[5],
        );
        let fin = FIN_RATE_PER_S;
        let rates = Actuators {
            rudder_rad: (cmd.rudder_rad - s.rudder_rad) * fin,
            stern_rad: (cmd.stern_rad - s.stern_rad) * fin,
            propeller_rpm: (cmd.propeller_rpm - s.propeller_rpm) * PROPELLER_RATE_PER_S,
        };
        (nu_dot, rates)
    }

    /// The force and moment of the actuators in states `a` (within their limits) at relative
    /// velocity `nu_r` and speed over ground `speed_mps` (the propeller's advance speed is
    /// taken over ground, as the reference does).
    pub fn actuator_force(&self, nu_r: &Vector6, speed_mps: f64, a: &Actuators) -> Vector6 {
        let u_rh2 = nu_r[0] * nu_r[0] + nu_r[1] * nu_r[1];
        let u_rv2 = nu_r[0] * nu_r[0] + nu_r[2] * nu_r[2];
        self.actuator_force_at(u_rh2, u_rv2, speed_mps, &self.saturated(a))
    }

    /// [`Self::actuator_force`] from the squared horizontal and vertical relative speeds, the
    /// states `s` already within limits.
    #[inline]
    fn actuator_force_at(&self, u_rh2: f64, u_rv2: f64, speed: f64, s: &Actuators) -> Vector6 {
        let (x_prop, k_prop) = self.propeller(s.propeller_rpm, speed);
        // Fins: lift `-1/2 rho U^2 A CL delta`, induced drag `-1/2 rho U^2 A CL delta^2`.
        const RUDDER: f64 = -0.5 * RHO_KGPM3 * FIN_AREA_M2 * CL_RUDDER;
        const STERN: f64 = -0.5 * RHO_KGPM3 * FIN_AREA_M2 * CL_STERN;
        let x_fin = -self.length_m / 2.0;
        let (dr, ds) = (s.rudder_rad, s.stern_rad);
        let y_r = RUDDER * u_rh2 * dr;
        let z_s = STERN * u_rv2 * ds;
        // The roll moment is the propeller torque divided by 10: the reference's scaling "to
        // match experimental results", kept (as a product by 0.1, the same to rounding).
        Vector6::from([
            (1.0 - THRUST_DEDUCTION) * x_prop + y_r * dr + z_s * ds,
            y_r,
            z_s,
            k_prop * 0.1,
            -x_fin * z_s,
            x_fin * y_r,
        ])
    }

    /// The hull's resistance (N) in steady, straight and level surge at water speed `u_mps`:
    /// the linear damping (scaled by `exp(-3 u)`) and the hull's drag at zero angle of attack,
    /// `1/2 rho u^2 A CD_0`. The propeller must give `R / (1 - t)` (thrust deduction `t`).
    pub fn resistance_n(&self, u_mps: f64) -> f64 {
        self.damping0[0] * (-3.0 * u_mps.abs()).exp() * u_mps
            + 0.5 * RHO_KGPM3 * self.area_m2 * self.cd_0 * u_mps.abs() * u_mps
    }

    /// The propeller speed (rpm, signed, not limited) whose thrust is `thrust_n` at speed over
    /// ground `speed_mps`: the inverse of [`Self::propeller`]'s thrust.
    pub fn rpm_for_thrust(&self, thrust_n: f64, speed_mps: f64) -> f64 {
        let a = RHO_KGPM3 * PROPELLER_D_M.powi(4) * KT_0;
        if thrust_n >= 0.0 {
            // T = a n^2 + b n, n > 0 (b < 0: the thrust falls with the advance number).
            let b = RHO_KGPM3 * PROPELLER_D_M.powi(4) * (KT_MAX - KT_0) / JA_MAX
                * (0.944 * speed_mps / PROPELLER_D_M);
            let n = (-b + (b * b + 4.0 * a * thrust_n).sqrt()) / (2.0 * a);
            60.0 * n.max(0.0)
        } else {
            -60.0 * (-thrust_n / a).sqrt()
        }
    }

    /// The largest fin moment per radian at relative speed `u_mps`: the rudder's yaw moment
    /// and the stern planes' pitch moment (N m/rad); a positive rudder gives a positive yaw
    /// moment, a positive stern plane a negative pitch moment.
    pub fn fin_moment_per_rad(&self, u_mps: f64) -> (f64, f64) {
        let q = 0.5 * RHO_KGPM3 * u_mps * u_mps * FIN_AREA_M2 * self.length_m / 2.0;
        (q * CL_RUDDER, q * CL_STERN)
    }

    /// Diagonal 6-DOF parameters equivalent to this model (`crate::vehicle`'s form): the mass
    /// and inertia, Lamb's added mass, the linear damping at 1 m/s, and quadratic damping from
    /// the hull drag (surge) and Hoerner's cross-flow drag (sway and heave alike; yaw and pitch
    /// from the same strips). What the outer loop's estimators and the step checks use; the
    /// simulated vehicle itself is this model, term by term.
    pub fn equivalent_params(&self) -> crate::vehicle::VehicleParams {
        let m = self.mass_kg;
        let b = self.diameter_m / 2.0;
        let a = self.length_m / 2.0;
        let ix = 0.4 * m * b * b;
        let iy = 0.2 * m * (a * a + b * b);
        let decay = (-3.0f64).exp();
        let mut lin = self.damping0;
        lin[0] *= decay;
        lin[1] *= decay;
        let k = 0.5 * RHO_KGPM3 * self.diameter_m * self.cy_2d;
        let sway = k * self.length_m * 21.0 / 20.0;
        let yaw = k * 2.0 * a.powi(4) / 4.0;
        crate::vehicle::VehicleParams {
            name: "remus100".into(),
            mass_kg: m,
            gravity_mps2: G_MPS2,
            water_density_kgpm3: RHO_KGPM3,
            displaced_volume_m3: self.buoyancy_n / (RHO_KGPM3 * G_MPS2),
            r_g_m: self.r_bg_m,
            r_b_m: self.r_bb_m,
            inertia_kgm2: crate::Matrix3::from_diagonal(&Vector3::new(ix, iy, iy)),
            added_mass: Vector6::from_fn(|i, _| self.m_a[(i, i)]),
            linear_damping: lin,
            quadratic_damping: Vector6::from([
                0.5 * RHO_KGPM3 * self.area_m2 * self.cd_0,
                sway,
                sway,
                0.0,
                yaw,
                yaw,
            ]),
        }
    }

    /// `C_RB(nu) nu + C_A(nu) nu`, the rigid body's from `M_RB` and the added mass's with the
    /// entries the reference zeroes (the pitch and yaw Munk terms:
    /// `C_A[4][0], [0][4], [4][2], [2][4], [5][0], [0][5], [5][1], [1][5]`) left out.
    ///
    /// Fossen (2021) eq. 3.46 times `nu`: with `[d1; d2] = M nu`, `C(nu) nu` is
    /// `[-(d1 x nu2); -(d1 x nu1) - (d2 x nu2)]`. `M_RB` couples surge with pitch and sway
    /// with roll only (`r_g = (0, 0, z_g)`) and `M_A` is diagonal, so the two sums are written
    /// out together and the entries of `M_RB + M_A` that meet the same velocity are added
    /// once (in [`Self::new`]): `e` are rows of `M_RB nu`, `f` rows of `(M_RB + M_A) nu`
    /// where both terms are kept.
    #[inline]
    fn coriolis(&self, nu: &Vector6) -> Vector6 {
        let (u, v, w, p, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
        let k = &self.coriolis_k;
        let e0 = k[0] * u + k[1] * q;
        let e1 = k[2] * v + k[3] * p;
        let e2 = k[4] * w;
        let f1 = k[5] * v + k[3] * p;
        let f2 = k[6] * w;
        let f3 = k[7] * v + k[8] * p;
        let f4 = k[9] * u + k[10] * q;
        let f5 = k[11] * r;
        Vector6::new(
            e2 * q - e1 * r,
            e0 * r - f2 * p,
            f1 * p - e0 * q,
            f2 * v - f1 * w + f5 * q - f4 * r,
            e0 * w - e2 * u + f3 * r - f5 * p,
            e1 * u - e0 * v + f4 * p - f3 * q,
        )
    }

    /// Hull lift and drag at angle of attack `alpha` (its sine and cosine `sa`, `ca`) and
    /// squared relative speed `u_r2`: a wing of span the diameter and area `0.7 L D`, Oswald
    /// efficiency 0.7, linear lift. The surge and heave forces (the other four are zero).
    #[inline]
    fn lift_drag_at(&self, alpha: f64, (sa, ca): (f64, f64), u_r2: f64) -> (f64, f64) {
        let cl = self.cl_alpha * alpha;
        let cd = self.cd_0 + cl * cl * self.induced_drag;
        let q = self.hull_q * u_r2;
        let (drag, lift) = (q * cd, q * cl);
        (sa * lift - ca * drag, -(sa * drag + ca * lift))
    }

    /// Cross-flow drag in sway and yaw by strip theory: 21 stations `x_i = -L/2 + i L/20`
    /// from the tail to the nose, each `-k |v + x_i r| (v + x_i r)` in sway and `x_i` times
    /// it in yaw. The sum is taken in closed form: `|y| y` is `+-y^2` on either side of the
    /// station where `y = v + x r` changes sign, and the sums of `1, x, x^2, x^3` over the
    /// stations on each side are kept (the reference adds the 21 terms one by one; the
    /// difference is rounding).
    ///
    /// With `y_i = a + x_i b` (`a = v_r`, `b = r`), the stations below `k` (where `x_i < -a/b`)
    /// have the sign `-sgn(b)`, those above `sgn(b)`: the sum is `sgn(b) (S_all - 2 S_k)` in
    /// the prefix sums `S`, kept for every `k` with the drag factor in `strip_signed`. Returns
    /// the sway force and the yaw moment.
    #[inline]
    fn cross_flow(&self, nu_r: &Vector6) -> (f64, f64) {
        let (a, b) = (nu_r[1], nu_r[5]);
        let (k, negative) = if b == 0.0 {
            (0, a < 0.0)
        } else {
            let at = (-a / b + self.length_m / 2.0) * self.strips_per_m;
            // The stations `i < at`: `floor(at) + 1` of them within 0..=21 (NaN to 0). When
            // `at` is a whole number, station `at` has `y = 0` and either side is right.
            let k = if at > 0.0 {
                at.min(20.0) as usize + 1
            } else {
                0
            };
            (k, b < 0.0)
        };
        let s = &self.strip_signed[k.min(21)];
        let (aa, ab2, bb) = (a * a, 2.0 * a * b, b * b);
        let y = aa * s[0] + ab2 * s[1] + bb * s[2];
        let n = aa * s[1] + ab2 * s[2] + bb * s[3];
        if negative {
            (-y, -n)
        } else {
            (y, n)
        }
    }
}

/// The current's surge and sway components in the body frame (m/s) from its north and east
/// components `(c_n, c_e)` and the heading's sine and cosine `(sin psi, cos psi)`: the
/// reference's `V_c (cos(beta_c - psi), sin(beta_c - psi))`, the north and east components
/// turned by `-psi`. By the heading only, as the reference applies the current (it leaves roll
/// and pitch out, an approximation for small angles, kept): the model's relative velocity and
/// everything computed from it (the actuators' force that the closed loop reports) use this.
#[inline(always)]
pub fn current_in_body_mps((c_n, c_e): (f64, f64), (spsi, cpsi): (f64, f64)) -> (f64, f64) {
    (c_n * cpsi + c_e * spsi, c_e * cpsi - c_n * spsi)
}

impl Remus100 {
    /// The derivative of the 15-element state `x` under the actuator commands `command`, in a
    /// horizontal current of north and east components `current_ne_mps` (m/s): the
    /// kinematics, [`Self::acceleration`]'s `nu_dot`, the actuators' rates. An error when the
    /// pitch is at the Euler singularity or the attitude is not a number.
    ///
    /// With the `elementary` feature, on x86-64 processors with AVX (the 2011 generation and
    /// later) the same arithmetic runs compiled for AVX, chosen once at run time: the VEX
    /// encoding's three-operand instructions spare the register copies of the SSE2 baseline
    /// (measured: 11 % of this call). Only the instruction encoding differs, never an
    /// operation or its order, so the numbers are the same bits either way (a test holds the
    /// two paths to bit equality, and `.ci/arm.sh` a torpedo mission on x86-64 to its bytes on
    /// aarch64). Without the feature the platform's `libm` answers, whose calls the encoding
    /// does not speed up.
    #[inline]
    pub(crate) fn state_derivative(
        &self,
        x: &Vector15,
        command: &Actuators,
        current_ne_mps: (f64, f64),
    ) -> Result<Vector15, EulerSingularity> {
        #[cfg(all(target_arch = "x86_64", feature = "elementary"))]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has just been found to have AVX.
            return unsafe { self.state_derivative_avx(x, command, current_ne_mps) };
        }
        self.state_derivative_baseline(x, command, current_ne_mps)
    }

    /// [`Self::state_derivative_baseline`] compiled with AVX enabled.
    #[cfg(all(target_arch = "x86_64", feature = "elementary"))]
    #[target_feature(enable = "avx")]
    fn state_derivative_avx(
        &self,
        x: &Vector15,
        command: &Actuators,
        current_ne_mps: (f64, f64),
    ) -> Result<Vector15, EulerSingularity> {
        self.state_derivative_baseline(x, command, current_ne_mps)
    }

    /// [`Self::state_derivative`] as the target's baseline instruction set compiles it.
    #[inline(always)]
    fn state_derivative_baseline(
        &self,
        x: &Vector15,
        command: &Actuators,
        current_ne_mps: (f64, f64),
    ) -> Result<Vector15, EulerSingularity> {
        let nu = Vector6::from_fn(|i, _| x[6 + i]);
        let a = Actuators::of_state(x);
        // The heading's first: every force waits for it (the current in the body frame), and
        // the compiler keeps the order written (measured: 6 ns of 69 when it came last).
        let (spsi, cpsi) = math::sin_cos(x[5]);
        let (sphi, cphi) = math::sin_cos(x[3]);
        let (sth, cth) = math::sin_cos(x[4]);
        // A pitch at the singularity, or an attitude that is not a number.
        if cth.is_nan() || cth < EULER_SINGULARITY_COS || cphi.is_nan() || spsi.is_nan() {
            let theta_deg = if cphi.is_nan() || spsi.is_nan() {
                f64::NAN
            } else {
                sth.atan2(cth).to_degrees()
            };
            return Err(EulerSingularity { theta_deg });
        }
        let e = EulerTrig::from_sin_cos((sphi, cphi), (sth, cth), (spsi, cpsi));
        let (nu_dot, rates) = self.acceleration_with(&e, &nu, &a, command, current_ne_mps);
        // Fossen (2021) eq. 2.40 and 2.41: `p_dot = R(Theta) v`, `Theta_dot = T(Theta) w`,
        // written out (one division by `cos(theta)`).
        let (u, v, w, p, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
        let inv_cth = 1.0 / cth;
        let (qs, rc) = (q * sphi, r * cphi);
        let (vs, wc) = (v * sphi, w * cphi);
        let (vc, ws) = (v * cphi, w * sphi);
        // Body velocity in the level frame (rotated by roll, then pitch), then by heading.
        let (h_u, h_v) = (u * cth + (vs + wc) * sth, vc - ws);
        let mut dx = Vector15::zeros();
        dx[0] = cpsi * h_u - spsi * h_v;
        dx[1] = spsi * h_u + cpsi * h_v;
        dx[2] = -u * sth + (vs + wc) * cth;
        dx[3] = p + (qs + rc) * sth * inv_cth;
        dx[4] = q * cphi - r * sphi;
        dx[5] = (qs + rc) * inv_cth;
        for i in 0..6 {
            dx[6 + i] = nu_dot[i];
        }
        dx[12] = rates.rudder_rad;
        dx[13] = rates.stern_rad;
        dx[14] = rates.propeller_rpm;
        Ok(dx)
    }
}

mod plant;
pub use plant::{Remus100Plant, Vector15};

#[cfg(test)]
mod tests;
