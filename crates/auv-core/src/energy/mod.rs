//! The battery and the energy ledger (the paper's eq. 10-14 as corrected in the notes,
//! errata 1 and 3, and eq. 22).
//!
//! The battery is a charge store: open-circuit voltage `V_oc(SoC)` (piecewise linear, 4S
//! Li-ion by default: 12.0 V empty, 14.8 V nominal, 16.8 V full), internal resistance `R`,
//! terminal voltage `V_b = V_oc - i_b R`. The battery current is the sum of the thruster
//! currents and the hotel load's `p_ns / V_b`; leakage `alpha_b` drains the cells directly.
//! Stored energy falls as `dE_b/dt = -(V_oc i_b + alpha_b)`, and the ledger splits it so the
//! parts add up to `E_0 - E_b` exactly:
//!
//! - propulsion, mechanical: `int tau^T nu_r dt` (eq. 11 with the relative velocity, eq. 18);
//! - thruster and motor losses: thruster electrical energy `int V_b sum_i i_i dt` minus the
//!   mechanical part (the paper's `E_t`, eq. 14, and more: propeller and motor losses);
//! - hotel: `int p_ns dt` (eq. 12); leakage: `alpha_b t` (eq. 13 corrected);
//! - battery internal losses: `int i_b^2 R dt`.
//!
//! [`TransientDetector`] finds the abrupt rises of propulsion power (a change of current, a
//! turn) and books each one's energy above the steady level before it (eq. 22).

/// Battery parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct BatteryParams {
    /// Capacity (A h), > 0.
    pub capacity_ah: f64,
    /// Internal resistance (ohm), >= 0.
    pub internal_resistance_ohm: f64,
    /// Open-circuit voltage against state of charge: `(soc, volts)`, soc from 0 to 1,
    /// increasing in both.
    pub ocv_table: Vec<(f64, f64)>,
}

impl BatteryParams {
    /// The BlueROV2 battery: 4S Li-ion, 18 A h, 20 milliohm.
    pub fn bluerov2() -> Self {
        Self {
            capacity_ah: 18.0,
            internal_resistance_ohm: 0.02,
            ocv_table: default_ocv(),
        }
    }

    /// Open-circuit voltage at state of charge `soc` (clamped to 0..1).
    #[inline]
    pub fn ocv_v(&self, soc: f64) -> f64 {
        let t = &self.ocv_table;
        let x = soc.clamp(0.0, 1.0);
        let i = t.partition_point(|p| p.0 <= x).clamp(1, t.len() - 1);
        let (a, b) = (t[i - 1], t[i]);
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    }

    /// Energy stored at state of charge `soc`: `Q int_0^soc V_oc` (J, exact for the
    /// piecewise-linear curve).
    pub fn energy_at_soc_j(&self, soc: f64) -> f64 {
        let q = self.capacity_ah * 3600.0;
        let x = soc.clamp(0.0, 1.0);
        let mut e = 0.0;
        for w in self.ocv_table.windows(2) {
            let (a, b) = (w[0], w[1]);
            if x <= a.0 {
                break;
            }
            let hi = x.min(b.0);
            let vh = a.1 + (b.1 - a.1) * (hi - a.0) / (b.0 - a.0);
            e += 0.5 * (a.1 + vh) * (hi - a.0);
        }
        q * e
    }

    /// Energy when full (J).
    pub fn full_energy_j(&self) -> f64 {
        self.energy_at_soc_j(1.0)
    }

    /// State of charge holding `energy_j` (bisection on [`Self::energy_at_soc_j`]).
    pub fn soc_for_energy(&self, energy_j: f64) -> f64 {
        crate::numeric::bisect((0.0, 1.0), 60, |s| self.energy_at_soc_j(s) < energy_j)
    }

    /// Checks the numbers, naming the offending field.
    pub fn validate(&self) -> Result<(), crate::vehicle::ParamError> {
        use crate::vehicle::ParamError;
        if !(self.capacity_ah.is_finite() && self.capacity_ah > 0.0) {
            return Err(ParamError::new(
                "battery.capacity_ah",
                "must be a finite number > 0",
            ));
        }
        if !(self.internal_resistance_ohm.is_finite() && self.internal_resistance_ohm >= 0.0) {
            return Err(ParamError::new(
                "battery.internal_resistance_ohm",
                "must be a finite number >= 0",
            ));
        }
        let t = &self.ocv_table;
        if t.len() < 2 || t[0].0 != 0.0 || t[t.len() - 1].0 != 1.0 {
            return Err(ParamError::new(
                "battery.ocv_v",
                "needs at least 2 points [soc, volts] from soc 0 to soc 1",
            ));
        }
        if t.windows(2).any(|w| !(w[1].0 > w[0].0 && w[1].1 >= w[0].1))
            || t.iter().any(|p| !(p.1.is_finite() && p.1 > 0.0))
        {
            return Err(ParamError::new(
                "battery.ocv_v",
                "soc must increase, volts must be > 0 and not fall",
            ));
        }
        Ok(())
    }
}

/// 4S Li-ion open-circuit voltage (12.0 V empty, 14.8 V nominal, 16.8 V full).
pub fn default_ocv() -> Vec<(f64, f64)> {
    vec![
        (0.0, 12.0),
        (0.05, 13.2),
        (0.2, 14.2),
        (0.5, 14.8),
        (0.8, 15.6),
        (0.95, 16.4),
        (1.0, 16.8),
    ]
}

/// A running sum with Kahan compensation, so millions of small parts add up to 1e-15.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sum {
    total: f64,
    carry: f64,
}

impl Sum {
    /// Adds `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let y = x - self.carry;
        let t = self.total + y;
        self.carry = (t - self.total) - y;
        self.total = t;
    }
    /// The sum.
    #[inline]
    pub fn value(&self) -> f64 {
        self.total
    }
}

/// Where the energy went (J), since launch.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ledger {
    /// `int tau^T nu_r dt`.
    pub propulsion_mechanical: Sum,
    /// Thruster electrical minus mechanical.
    pub thruster_losses: Sum,
    /// `int p_ns dt`.
    pub hotel: Sum,
    /// `alpha_b t`.
    pub leakage: Sum,
    /// `int i_b^2 R dt`.
    pub battery_losses: Sum,
    /// `int (V_oc i_b + alpha_b) dt`, the drop of stored energy.
    pub total: Sum,
}

impl Ledger {
    /// The sum of the five parts.
    pub fn parts_sum_j(&self) -> f64 {
        self.propulsion_mechanical.value()
            + self.thruster_losses.value()
            + self.hotel.value()
            + self.leakage.value()
            + self.battery_losses.value()
    }
}

/// The battery in use.
#[derive(Clone, Debug, PartialEq)]
pub struct Battery {
    /// Parameters.
    pub params: BatteryParams,
    /// Stored energy `E_b` (J).
    pub energy_j: f64,
    /// Charge drawn since full (C).
    charge_used_c: f64,
    /// Terminal voltage of the last solve (V).
    pub terminal_v: f64,
}

/// The electrical state over one control period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Electrical {
    /// Terminal voltage `V_b` (V).
    pub terminal_v: f64,
    /// Open-circuit voltage (V).
    pub ocv_v: f64,
    /// Battery current `i_b` (A).
    pub battery_a: f64,
    /// Sum of thruster currents (A).
    pub thrusters_a: f64,
}

impl Battery {
    /// A battery holding `energy_j` (at most full).
    pub fn with_energy(params: BatteryParams, energy_j: f64) -> Self {
        let soc = params.soc_for_energy(energy_j);
        let q = params.capacity_ah * 3600.0;
        let v = params.ocv_v(soc);
        Self {
            charge_used_c: (1.0 - soc) * q,
            energy_j,
            terminal_v: v,
            params,
        }
    }

    /// State of charge by charge.
    pub fn soc(&self) -> f64 {
        1.0 - self.charge_used_c / (self.params.capacity_ah * 3600.0)
    }

    /// Solves `V_b = V_oc - R (i_thr(V_b) + p_ns / V_b)` for the terminal voltage, given the
    /// thrusters' current as a function of voltage: fixed-point iteration from the last
    /// solution (it contracts by `R di/dV`, about 1e-3 here, so two passes reach 1e-6 V).
    pub fn solve(&mut self, hotel_w: f64, thrusters_a: impl Fn(f64) -> f64) -> Electrical {
        let ocv = self.params.ocv_v(self.soc());
        let r = self.params.internal_resistance_ohm;
        let mut v = self.terminal_v.clamp(0.5 * ocv, ocv);
        let mut it = thrusters_a(v);
        for _ in 0..2 {
            let ib = it + hotel_w / v;
            let next = (ocv - r * ib).max(0.3 * ocv);
            if (next - v).abs() < 1e-9 {
                break;
            }
            v = next;
            it = thrusters_a(v);
        }
        self.terminal_v = v;
        Electrical {
            terminal_v: v,
            ocv_v: ocv,
            battery_a: it + hotel_w / v,
            thrusters_a: it,
        }
    }

    /// Books `dt_s` of drain at the electrical state `el`, with `mechanical_j` of it delivered
    /// as propulsion work, into `ledger`.
    pub fn drain(
        &mut self,
        el: &Electrical,
        hotel_w: f64,
        leakage_w: f64,
        mechanical_j: f64,
        dt_s: f64,
        ledger: &mut Ledger,
    ) {
        let r = self.params.internal_resistance_ohm;
        let thr_elec = el.terminal_v * el.thrusters_a * dt_s;
        let hotel = hotel_w * dt_s;
        let internal = el.battery_a * el.battery_a * r * dt_s;
        let leak = leakage_w * dt_s;
        ledger.propulsion_mechanical.add(mechanical_j);
        ledger.thruster_losses.add(thr_elec - mechanical_j);
        ledger.hotel.add(hotel);
        ledger.battery_losses.add(internal);
        ledger.leakage.add(leak);
        let total = thr_elec + hotel + internal + leak;
        ledger.total.add(total);
        self.energy_j -= total;
        self.charge_used_c += (el.battery_a + leakage_w / el.ocv_v.max(1e-9)) * dt_s;
    }
}

/// A detected transient (eq. 22).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transient {
    /// When it began (s).
    pub t_s: f64,
    /// Energy above the steady level before it (J).
    pub energy_j: f64,
}

/// Finds abrupt rises of propulsion power: a fast average (1 s) rising above a slow one
/// (`steady_s`, default 30 s) by more than `threshold_w` and 30 % starts an event with the slow
/// average as its base; the event books `int (P - base) dt` until the fast average settles back
/// within 10 % of the slow one.
#[derive(Clone, Debug, PartialEq)]
pub struct TransientDetector {
    fast: f64,
    slow: f64,
    /// Slow averaging time (s).
    pub steady_s: f64,
    /// Least rise that counts (W).
    pub threshold_w: f64,
    active: Option<(f64, f64, f64)>, // (start, base, energy)
    started: bool,
}

impl TransientDetector {
    /// A detector with a 30 s steady level and a 5 W threshold.
    pub fn new() -> Self {
        Self {
            fast: 0.0,
            slow: 0.0,
            steady_s: 30.0,
            threshold_w: 5.0,
            active: None,
            started: false,
        }
    }

    /// Feeds propulsion power `p_w` over `dt_s` at time `t_s`; returns a finished event.
    pub fn update(&mut self, t_s: f64, p_w: f64, dt_s: f64) -> Option<Transient> {
        if !self.started {
            self.fast = p_w;
            self.slow = p_w;
            self.started = true;
            return None;
        }
        let af = (dt_s / 1.0).min(1.0);
        let asl = (dt_s / self.steady_s).min(1.0);
        self.fast += af * (p_w - self.fast);
        let mut done = None;
        match &mut self.active {
            None => {
                if self.fast > self.slow + self.threshold_w && self.fast > 1.3 * self.slow {
                    self.active = Some((t_s, self.slow, 0.0));
                }
            }
            Some((start, base, e)) => {
                *e += (p_w - *base) * dt_s;
                if (self.fast - self.slow).abs() <= 0.1 * self.slow.max(self.threshold_w) {
                    done = Some(Transient {
                        t_s: *start,
                        energy_j: *e,
                    });
                }
            }
        }
        if done.is_some() {
            self.active = None;
        }
        self.slow += asl * (p_w - self.slow);
        done
    }
}

impl Default for TransientDetector {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn battery_energy_and_voltage() {
        let b = BatteryParams::bluerov2();
        b.validate().unwrap();
        assert_eq!(b.ocv_v(1.0), 16.8);
        assert_eq!(b.ocv_v(0.0), 12.0);
        assert_eq!(b.ocv_v(0.5), 14.8);
        // About 18 Ah x 14.8 V = 266 Wh.
        let wh = b.full_energy_j() / 3600.0;
        assert!((wh - 266.0).abs() < 10.0, "{wh}");
        let e = 0.37 * b.full_energy_j();
        assert!((b.energy_at_soc_j(b.soc_for_energy(e)) - e).abs() < 1e-6);
    }

    #[test]
    fn ledger_adds_up() {
        let mut bat = Battery::with_energy(BatteryParams::bluerov2(), 5e5);
        let mut l = Ledger::default();
        let e0 = bat.energy_j;
        for k in 0..100_000 {
            let el = bat.solve(20.0, |v| 3.0 + 0.1 * v + (k % 7) as f64);
            bat.drain(
                &el,
                20.0,
                0.5,
                0.3 * el.terminal_v * el.thrusters_a * 0.02,
                0.02,
                &mut l,
            );
        }
        let used = e0 - bat.energy_j;
        assert!(
            (l.parts_sum_j() - used).abs() <= 1e-9 * used,
            "{} vs {used}",
            l.parts_sum_j()
        );
        assert!(l.battery_losses.value() > 0.0 && l.thruster_losses.value() > 0.0);
    }

    #[test]
    fn detects_a_step_in_power() {
        let mut d = TransientDetector::new();
        let mut events = Vec::new();
        for k in 0..20_000 {
            let t = k as f64 * 0.02;
            // 20 W, then at 100 s a 5 s burst to 80 W, then back to 30 W.
            let p = if t < 100.0 {
                20.0
            } else if t < 105.0 {
                80.0
            } else {
                30.0
            };
            if let Some(e) = d.update(t, p, 0.02) {
                events.push(e);
            }
        }
        assert_eq!(events.len(), 1, "{events:?}");
        assert!((events[0].t_s - 100.0).abs() < 1.0);
        assert!(events[0].energy_j > 5.0 * 50.0);
    }
}
