//! `kind = "torpedo"`: an underactuated, torpedo-shaped AUV (the REMUS 100 of
//! [`crate::remus100`]): one propeller, a tail rudder and stern planes, each a first-order lag
//! toward its command. It cannot hold station or move sideways: it follows the path by
//! line-of-sight guidance and holds its water speed with the propeller.
//!
//! - **Guidance**: integral line-of-sight (ILOS, Fossen 2021, Chapter 12, path following for
//!   straight lines; Borhaug, Pavlov and Pettersen 2008) in the horizontal plane gives the
//!   course `chi_d = pi_p - atan((y_e + sigma y_int) / Delta)`,
//!   `y_int_dot = Delta y_e / (Delta^2 + (y_e + sigma y_int)^2)`, with `pi_p` the path's
//!   direction and `y_e` the cross-track error at the reference point. The heading that flies
//!   it is `psi_d = chi_d - beta`, `beta = atan2(v, u)` the sideslip over ground (low-passed,
//!   `crab_filter_s`): it takes in the crab angle a cross current needs, and the integral the
//!   rest. The same law in the vertical plane gives the pitch command from the depth error
//!   (`theta_d = atan((z - z_d + sigma z_int) / Delta_z)`, nose down when too shallow), limited
//!   to `max_pitch_rad`.
//! - **Autopilots** (successive loop closure, as in Fossen's REMUS 100 examples): heading
//!   through the rudder, `N = m66 (-w^2 e_psi - 2 zeta w (r - r_d)) + d66 r`, `r_d` the rate of
//!   `psi_d`, the model's linear yaw damping cancelled; pitch through the stern planes,
//!   `M = m55 (-w^2 (theta - theta_d) - 2 zeta w q) + d55 q`; speed through the propeller,
//!   `X = R(u_d) / 0.9 + m11 (k_u e_u + int k_i e_u)`: the steady map between water speed and
//!   thrust ([`crate::remus100::Remus100::resistance_n`], the hull's resistance over one less the
//!   thrust deduction) with a PI correction on the speed over ground along the path. The desired
//!   speed `u_d` is the reference's, less `k_a` times the along-track error, so the vehicle keeps
//!   pace with the scheduled reference as the thruster vehicle does.
//! - **Allocation** ([`Torpedo`]'s [`VehicleKind::allocate`]): the demanded yaw and pitch
//!   moments become fin angles through the fins' lift at the present speed
//!   ([`crate::remus100::Remus100::fin_moment_per_rad`]), the surge force a propeller speed
//!   through the inverse of its thrust ([`crate::remus100::Remus100::rpm_for_thrust`]); each is
//!   limited (15 deg, 1525 rpm), and a limited command is saturation.
//! - **Power**: the propeller's shaft power `2 pi n Q` through a motor and controller efficiency
//!   `drive_efficiency`, drawn from the battery with the hotel load by the same ledger as the
//!   thrusters (propulsion mechanical = shaft energy, losses = the drive's).
//! - **The current** acts as the reference applies it: its horizontal components where the
//!   vehicle is, turned into the body frame by the heading, with their rate from the yaw rate;
//!   the vertical component is left out, as the reference does.
//!
//! Commands (a [`Commands`] vector): `[rudder_rad, stern_rad, propeller_rpm, shaft_w]`, the last
//! the shaft power the demanded thrust takes at the speed it was computed for, the propeller
//! speed not limited (what [`VehicleKind::current_a`] books: a curve that keeps rising beyond
//! the limit, for the estimators that invert it); the actuators' states in the closed loop are
//! the first three.

use super::{
    ActuatedBody, Allocation, BodyTick, Commands, Controller, Memo, VehicleKind, Water,
    MAX_ACTUATORS,
};
use crate::control::tracking::Gains;
use crate::control::ControlInput;
use crate::frames::{rotation_body_to_ned, EulerSingularity};
use crate::integrate::{rk4_step, Dynamics, StepError};
use crate::remus100::{current_in_body_mps, Actuators, Remus100, Vector15};
use crate::sim::stability::StabilityError;
use crate::sim::PlantError;
use crate::vehicle::VehicleModel;
use crate::{Vector12, Vector3, Vector6};

/// Gains of the torpedo's guidance and autopilots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PilotGains {
    /// ILOS lookahead distance `Delta` in the horizontal plane (m).
    pub lookahead_m: f64,
    /// ILOS integral gain `sigma` (horizontal and vertical).
    pub integral: f64,
    /// Lookahead distance in the vertical plane `Delta_z` (m).
    pub depth_lookahead_m: f64,
    /// Largest pitch the depth loop asks for (rad).
    pub max_pitch_rad: f64,
    /// Heading loop natural frequency (rad/s).
    pub heading_rad_s: f64,
    /// Pitch loop natural frequency (rad/s).
    pub pitch_rad_s: f64,
    /// Damping ratio of both.
    pub damping_ratio: f64,
    /// Speed loop proportional gain (1/s).
    pub speed_gain_per_s: f64,
    /// Speed loop integral gain (1/s^2).
    pub speed_integral_per_s2: f64,
    /// Along-track correction of the desired speed (1/s).
    pub along_gain_per_s: f64,
    /// Time constant of the sideslip's low-pass filter (s).
    pub crab_filter_s: f64,
}

impl Default for PilotGains {
    fn default() -> Self {
        Self {
            lookahead_m: 15.0,
            integral: 0.3,
            depth_lookahead_m: 10.0,
            max_pitch_rad: 20f64.to_radians(),
            heading_rad_s: 1.5,
            pitch_rad_s: 0.8,
            damping_ratio: 1.0,
            speed_gain_per_s: 0.5,
            speed_integral_per_s2: 0.05,
            along_gain_per_s: 0.05,
            crab_filter_s: 3.0,
        }
    }
}

/// A torpedo AUV: its hull and actuators, the drive's efficiency and the slowest water speed
/// its fins steer at.
#[derive(Clone, Debug, PartialEq)]
pub struct Torpedo {
    /// The hydrodynamic model.
    pub hull: Remus100,
    /// Motor and controller efficiency from battery to shaft, in (0, 1].
    pub drive_efficiency: f64,
    /// The slowest water speed the vehicle is flown at (m/s).
    pub min_speed_mps: f64,
    /// Guidance and autopilot gains.
    pub gains: PilotGains,
}

impl Torpedo {
    /// The fin angles and the propeller speed for the demanded surge force `x_n`, pitch
    /// moment `m_nm` and yaw moment `n_nm` at speed `speed_mps`, unlimited.
    fn commands_for(&self, x_n: f64, m_nm: f64, n_nm: f64, speed_mps: f64) -> Actuators {
        // Below a third of the slowest speed, the fins are taken to steer as at that speed (they
        // saturate there rather than divide by nothing).
        let u = speed_mps.max(self.min_speed_mps / 3.0).max(0.05);
        let (k_yaw, k_pitch) = self.hull.fin_moment_per_rad(u);
        Actuators {
            rudder_rad: n_nm / k_yaw,
            stern_rad: -m_nm / k_pitch,
            propeller_rpm: self.hull.rpm_for_thrust(x_n / 0.9, speed_mps),
        }
    }
}

impl VehicleKind for Torpedo {
    fn name(&self) -> &'static str {
        "torpedo"
    }

    /// The torpedo's own guidance and autopilots ([`PilotGains`]); the thruster vehicle's
    /// tracking gains do not apply.
    fn controller(&self, _gains: &Gains) -> Box<dyn Controller> {
        Box::new(Autopilot::new(self.clone()))
    }

    fn allocate(&self, tau: &Vector6, nu: &Vector6, _battery_v: f64) -> Allocation {
        let speed = Vector3::new(nu[0], nu[1], nu[2]).norm();
        let want = self.commands_for(tau[0], tau[4], tau[5], speed);
        let got = self.hull.saturated(&want);
        let saturated = got != want;
        let mut nu_r = Vector6::zeros();
        nu_r[0] = speed;
        // The power booked is the demand's, the propeller speed unlimited: beyond the limit
        // the curve keeps rising (the estimators invert it), where the limited propeller's
        // would fall with the advance speed.
        let (_, q) = self.hull.propeller(want.propeller_rpm, speed);
        let shaft_w = std::f64::consts::TAU * (want.propeller_rpm / 60.0) * q;
        let mut commands = Commands::zeros();
        const { assert!(MAX_ACTUATORS >= 4) };
        commands[0] = got.rudder_rad;
        commands[1] = got.stern_rad;
        commands[2] = got.propeller_rpm;
        commands[3] = shaft_w;
        Allocation {
            commands,
            tau: self.hull.actuator_force(&nu_r, speed, &got),
            saturated,
        }
    }

    fn current_a(&self, a: &Allocation, v: f64, _memo: &Memo) -> f64 {
        self.drive_current_a(a.commands[3], v)
    }

    fn body(&self) -> Option<&dyn ActuatedBody> {
        Some(self)
    }

    fn min_water_speed_mps(&self) -> f64 {
        self.min_speed_mps
    }

    /// A torpedo points where the line of sight takes it.
    fn holds_any_heading(&self) -> bool {
        false
    }

    /// Three lookahead distances: the line-of-sight's convergence after a turn.
    fn settling_m(&self) -> f64 {
        3.0 * self.gains.lookahead_m
    }

    /// Fins centred, the propeller at the rpm whose thrust holds `speed_mps` through the water.
    fn launch_actuators(&self, speed_mps: f64) -> Option<Commands> {
        let h = &self.hull;
        let u = speed_mps.max(self.min_speed_mps);
        let mut a = Commands::zeros();
        a[2] = h.rpm_for_thrust(h.resistance_n(u) / 0.9, u).min(h.max_rpm);
        Some(a)
    }

    /// From the model itself: 90 s in still water with the propeller at the steady speed's
    /// rpm and the rudder hard over; the radius is the speed over the yaw rate at the end.
    fn turn_radius_m(&self, speed_mps: f64) -> Option<f64> {
        let h = &self.hull;
        let u = speed_mps.max(self.min_speed_mps).max(0.05);
        let rpm = h.rpm_for_thrust(h.resistance_n(u) / 0.9, u).min(h.max_rpm);
        let command = Actuators {
            rudder_rad: h.max_fin_rad,
            stern_rad: 0.0,
            propeller_rpm: rpm,
        };
        let plant = crate::remus100::Remus100Plant::new(h, command, Default::default());
        let mut x = Vector15::zeros();
        x[6] = u;
        x[14] = rpm;
        let dt = 0.02;
        for k in 0..4500 {
            rk4_step(&plant, k as f64 * dt, &mut x, dt).ok()?;
        }
        let speed = Vector3::new(x[6], x[7], x[8]).norm();
        (x[11].abs() > 0.0).then(|| speed / x[11].abs())
    }

    /// The fins' lag (0.1 s) is the fastest dynamics: RK4 needs `dt_s` at most twice it; the
    /// autopilots' loops are slow beside the control rate when `period_s` is at most a tenth
    /// of the fastest loop's period.
    fn check_steps(
        &self,
        model: &VehicleModel,
        _gains: &Gains,
        dt_s: f64,
        period_s: f64,
    ) -> Result<(), StabilityError> {
        let lag_rate = 1.0 / self.hull.fin_time_constant_s();
        let ((plant_rate, dof), _) = super::super::stability::rates(model, &Gains::default());
        let plant = if lag_rate > plant_rate {
            (lag_rate, 6)
        } else {
            (plant_rate, dof)
        };
        let g = &self.gains;
        let c_rate = 2.0 * g.damping_ratio * g.heading_rad_s.max(g.pitch_rad_s) * 10.0;
        super::super::stability::check_rates(plant, (c_rate, 5), dt_s, period_s)
    }
}

/// The REMUS 100 with its actuators under held commands, in a current sampled where it is.
struct Flying<'a, 'w> {
    hull: &'a Remus100,
    command: Actuators,
    water: &'a Water<'w>,
}

impl Dynamics<15> for Flying<'_, '_> {
    type Error = PlantError;

    fn derivative(&self, t_s: f64, x: &Vector15) -> Result<Vector15, PlantError> {
        let c = (self.water)(&Vector3::new(x[0], x[1], x[2]), t_s)?;
        Ok(self.hull.state_derivative(x, &self.command, (c.x, c.y))?)
    }
}

/// `[eta; nu; actuators]` from the loop's state and actuator states.
fn stack15(x: &Vector12, a: &Commands) -> Vector15 {
    Vector15::from_fn(|i, _| if i < 12 { x[i] } else { a[i - 12] })
}

impl Torpedo {
    /// Shaft power (W) and the actuators' force in state `y` in `water` at `t_s`.
    fn shaft_and_force(&self, y: &Vector15, water: &Water<'_>, t_s: f64) -> (f64, Vector6) {
        let nu = Vector6::from_fn(|i, _| y[6 + i]);
        let a = Actuators::of_state(y);
        let c = water(&Vector3::new(y[0], y[1], y[2]), t_s).unwrap_or_else(|_| Vector3::zeros());
        // The relative velocity as the model flew it: the current turned by the heading only.
        let (u_c, v_c) = current_in_body_mps((c.x, c.y), crate::math::sin_cos(y[5]));
        let mut nu_r = nu;
        nu_r[0] -= u_c;
        nu_r[1] -= v_c;
        let speed = Vector3::new(nu[0], nu[1], nu[2]).norm();
        (
            self.hull.shaft_power_w(&nu, &a),
            self.hull.actuator_force(&nu_r, speed, &a),
        )
    }
}

impl ActuatedBody for Torpedo {
    fn integrate(
        &self,
        x: &mut Vector12,
        actuators: &mut Commands,
        commands: &Commands,
        water: &Water<'_>,
        t_s: f64,
        dt_s: f64,
        steps: usize,
    ) -> Result<BodyTick, StepError<PlantError>> {
        let flying = Flying {
            hull: &self.hull,
            command: Actuators {
                rudder_rad: commands[0],
                stern_rad: commands[1],
                propeller_rpm: commands[2],
            },
            water,
        };
        let mut y = stack15(x, actuators);
        let (mut p_prev, mut tau) = self.shaft_and_force(&y, water, t_s);
        let mut mech = 0.0;
        let mut result = Ok(());
        for k in 0..steps {
            let ts = t_s + k as f64 * dt_s;
            if let Err(e) = rk4_step(&flying, ts, &mut y, dt_s) {
                result = Err(e);
                break;
            }
            let (p_next, f) = self.shaft_and_force(&y, water, ts + dt_s);
            mech += 0.5 * (p_prev + p_next) * dt_s;
            p_prev = p_next;
            tau = f;
        }
        for i in 0..12 {
            x[i] = y[i];
        }
        for i in 0..3 {
            actuators[i] = y[12 + i];
        }
        result.map(|()| BodyTick {
            mechanical_j: mech,
            tau,
        })
    }

    fn drive_current_a(&self, shaft_w: f64, v: f64) -> f64 {
        if v > 0.0 {
            shaft_w / self.drive_efficiency / v
        } else {
            0.0
        }
    }
}

/// The torpedo's guidance and autopilots (see the module's documentation), with their
/// integrators.
#[derive(Debug)]
pub struct Autopilot {
    vehicle: Torpedo,
    /// ILOS integral state, horizontal (m).
    pub y_int_m: f64,
    /// ILOS integral state, vertical (m).
    pub z_int_m: f64,
    /// Speed loop integral (m/s^2 of acceleration demand).
    pub u_int: f64,
    /// The heading the last tick asked for (rad).
    last_psi_d: Option<f64>,
    /// The low-passed sideslip over ground (rad).
    crab_rad: Option<f64>,
}

impl Autopilot {
    /// The autopilot of `vehicle`, its integrators at zero.
    pub fn new(vehicle: Torpedo) -> Self {
        Self {
            vehicle,
            y_int_m: 0.0,
            z_int_m: 0.0,
            u_int: 0.0,
            last_psi_d: None,
            crab_rad: None,
        }
    }
}

/// `a` wrapped into `(-pi, pi]`.
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI {
        w + t
    } else {
        w
    }
}

impl Controller for Autopilot {
    fn update(&mut self, input: &ControlInput<'_>) -> Result<Vector6, EulerSingularity> {
        let ControlInput {
            model,
            attitude: e,
            eta,
            nu,
            reference: r,
            path_point: pt,
            dt_s,
            integrate,
        } = *input;
        let g = self.vehicle.gains;
        let m = model.mass_matrix();
        let p = model.params();
        // Errors at the reference point, in the path's frame.
        let (sp, cp) = pt.heading_rad.sin_cos();
        let (en, ee) = (eta[0] - r.eta[0], eta[1] - r.eta[1]);
        let along = cp * en + sp * ee;
        let cross = -sp * en + cp * ee;
        // ILOS in the horizontal plane.
        let delta = g.lookahead_m;
        let yk = cross + g.integral * self.y_int_m;
        // Course, not heading: the line of sight gives the course over ground; the heading
        // that flies it is less the crab (the sideslip over ground, current included).
        // The sideslip is low-passed (time constant `crab_filter_s`): the rudder's own side
        // force moves it at once, and fed back raw it would close a fast loop of its own.
        let beta = if nu[0].abs() + nu[1].abs() > 0.05 {
            nu[1].atan2(nu[0])
        } else {
            0.0
        };
        let beta_f = match self.crab_rad {
            Some(b0) => b0 + (beta - b0) * dt_s / (g.crab_filter_s + dt_s),
            None => beta,
        };
        self.crab_rad = Some(beta_f);
        let psi_d = pt.heading_rad - (yk / delta).atan() - beta_f;
        // In the vertical plane: nose down (negative pitch) when shallower than the path.
        let dz = g.depth_lookahead_m;
        let ez = eta[2] - r.eta[2];
        let zk = ez + g.integral * self.z_int_m;
        let theta_d = (zk / dz).atan().clamp(-g.max_pitch_rad, g.max_pitch_rad);
        // Heading: PD toward the line of sight, its rate fed forward (the path's turn rate
        // at the first tick).
        let r_d = match self.last_psi_d {
            Some(prev) if dt_s > 0.0 => wrap(psi_d - prev) / dt_s,
            _ => r.eta_dot[5],
        };
        self.last_psi_d = Some(psi_d);
        let (w_psi, w_th, z) = (g.heading_rad_s, g.pitch_rad_s, g.damping_ratio);
        let e_psi = wrap(eta[5] - psi_d);
        let n_nm = m[(5, 5)] * (-w_psi * w_psi * e_psi - 2.0 * z * w_psi * (nu[5] - r_d))
            + p.linear_damping[5] * nu[5];
        let m_nm = m[(4, 4)] * (-w_th * w_th * (eta[4] - theta_d) - 2.0 * z * w_th * nu[4])
            + p.linear_damping[4] * nu[4];
        // Speed over ground along the path toward the reference's, corrected by the gap.
        let v_ref = Vector3::new(r.eta_dot[0], r.eta_dot[1], r.eta_dot[2]).norm();
        let u_d = (v_ref - g.along_gain_per_s * along).max(0.0);
        let ground = rotation_body_to_ned(e) * Vector3::new(nu[0], nu[1], nu[2]);
        let e_u = u_d - ground.dot(&pt.tangent);
        let x_n = self.vehicle.hull.resistance_n(u_d) / 0.9
            + m[(0, 0)] * (g.speed_gain_per_s * e_u + self.u_int);
        if integrate {
            self.y_int_m += dt_s * delta * cross / (delta * delta + yk * yk);
            self.z_int_m += dt_s * dz * ez / (dz * dz + zk * zk);
            self.u_int += dt_s * g.speed_integral_per_s2 * e_u;
        }
        Ok(Vector6::new(x_n, 0.0, 0.0, 0.0, m_nm, n_nm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn remus() -> Torpedo {
        Torpedo {
            hull: Remus100::new(),
            drive_efficiency: 0.8,
            min_speed_mps: 0.5,
            gains: PilotGains::default(),
        }
    }

    #[test]
    fn allocation_inverts_the_actuators_within_their_limits() {
        let t = remus();
        let mut nu = Vector6::zeros();
        nu[0] = 1.5;
        let demand = Vector6::new(15.0, 0.0, 0.0, 0.0, -0.3, 0.4);
        let a = t.allocate(&demand, &nu, 28.0);
        assert!(!a.saturated);
        // The force delivered is the demand (surge less the fins' induced drag).
        assert!((a.tau[4] - demand[4]).abs() < 1e-9, "{:?}", a.tau);
        assert!((a.tau[5] - demand[5]).abs() < 1e-9);
        let drag = a.tau[0] - demand[0];
        assert!(drag < 0.0 && drag > -0.2, "{drag}");
        // Beyond the fins' and the propeller's limits: saturated, at the limits.
        let big = t.allocate(&Vector6::new(500.0, 0.0, 0.0, 0.0, 0.0, 50.0), &nu, 28.0);
        assert!(big.saturated);
        assert_eq!(big.commands[2], 1525.0);
        assert!((big.commands[0] - 15f64.to_radians()).abs() < 1e-15);
        // The power booked is the shaft power through the drive.
        let i = t.current_a(&a, 28.0, &Memo::default());
        assert!((i * 28.0 * 0.8 - a.commands[3]).abs() < 1e-9 && a.commands[3] > 0.0);
    }

    #[test]
    fn the_thrust_inverse_is_the_propeller() {
        let h = Remus100::new();
        for &(t, u) in &[(16.0, 1.5), (0.5, 0.0), (40.0, 2.4), (-3.0, 1.0)] {
            let n = h.rpm_for_thrust(t, u);
            let (back, _) = h.propeller(n, u);
            assert!((back - t).abs() < 1e-9, "{t} {u}: {n} rpm gives {back}");
        }
    }

    /// The force handed to the estimators is the one the model flew: at roll and pitch in a
    /// current, the relative velocity turns the current by the heading only (as the model and
    /// its reference do), so the heave relative speed that the stern planes see is `w` itself.
    #[test]
    fn the_reported_force_is_at_the_models_relative_velocity() {
        let t = remus();
        let y = Vector15::from_column_slice(&[
            0.0, 0.0, 10.0, 0.3, 0.25, 2.0, 1.4, 0.1, 0.08, 0.0, 0.0, 0.0, 0.1, -0.2, 1200.0,
        ]);
        let water = |_: &Vector3, _: f64| Ok(Vector3::new(0.3, -0.2, 0.0));
        let (_, tau) = t.shaft_and_force(&y, &water, 0.0);
        let nu = Vector6::from_fn(|i, _| y[6 + i]);
        let (u_c, v_c) = current_in_body_mps((0.3, -0.2), y[5].sin_cos());
        let mut nu_r = nu;
        nu_r[0] -= u_c;
        nu_r[1] -= v_c;
        let speed = Vector3::new(nu[0], nu[1], nu[2]).norm();
        let want = t
            .hull
            .actuator_force(&nu_r, speed, &Actuators::of_state(&y));
        for i in 0..6 {
            assert!(
                (tau[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
                "{tau} {want}"
            );
        }
        // The stern planes' force at `u_r^2 + w^2`: the full rotation would have put a part of
        // the current into heave (sin(theta) of it), and a different force.
        let z_s = -0.5 * 1026.0 * 2.0 * 0.00665 * 0.7 * (nu_r[0] * nu_r[0] + nu[2] * nu[2]) * -0.2;
        assert!((tau[2] - z_s).abs() < 1e-12, "{} {z_s}", tau[2]);
    }

    #[test]
    fn wrap_is_into_minus_pi_pi() {
        for a in [-7.0, -3.2, 0.0, 3.1, 3.2, 9.0] {
            let w = wrap(a);
            assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI);
            assert!((w.sin() - a.sin()).abs() < 1e-12 && (w.cos() - a.cos()).abs() < 1e-12);
        }
    }
}
