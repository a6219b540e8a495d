//! The thrusters' electrical characteristic: the current (A) a thruster draws to give a thrust
//! (N) at a supply voltage (V), interpolated from bollard measurements (Blue Robotics T200,
//! 10-20 V): linearly in thrust along the forward and the reverse branch of each measured
//! voltage, then linearly between voltages. Zero thrust costs zero current (the dead band);
//! the largest forward and reverse thrusts at a voltage bound what the allocation may ask.
//! Bollard data ignore the inflow speed; at the BlueROV2's speeds (< 1 m/s) the error is small.

use super::actuators::{Commands, Memo, MAX_ACTUATORS};

/// One bollard measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BollardPoint {
    /// Supply voltage (V).
    pub supply_voltage_v: f64,
    /// Thrust (N), negative in reverse.
    pub thrust_n: f64,
    /// Current drawn (A).
    pub current_a: f64,
}

/// One voltage's two branches: `(|thrust| N, current A)` increasing, starting at `(0, 0)`.
#[derive(Clone, Debug, PartialEq)]
struct Curve {
    voltage_v: f64,
    forward: Branch,
    reverse: Branch,
}

/// Why bollard data cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ThrusterError {
    /// A measured voltage has no forward or no reverse thrust.
    #[error("supply voltage {0} V has no forward or no reverse thrust points")]
    OneSided(f64),
    /// No data at all.
    #[error("no bollard data")]
    Empty,
    /// A value is not finite or a current is negative.
    #[error("bollard point {0} has a non-finite value or a negative current")]
    Value(usize),
}

/// Thrust to current and power, from bollard data.
#[derive(Clone, Debug, PartialEq)]
pub struct ThrusterModel {
    curves: Vec<Curve>,
}

fn branch(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut out = vec![(0.0, 0.0)];
    for (f, i) in pts {
        let (lf, li) = *out.last().unwrap();
        // Keep thrust strictly increasing and current non-decreasing (measurement noise
        // near the dead band can break either).
        if f > lf + 1e-9 {
            out.push((f, i.max(li)));
        } else if i > li && f >= lf {
            out.last_mut().unwrap().1 = i;
        }
    }
    out
}

/// Buckets of the uniform index over a branch's thrusts.
const BUCKETS: usize = 64;

/// One branch of a curve: `(thrust, current)` points from `(0, 0)`, thrust strictly
/// increasing, with a uniform index over thrust so that a lookup is a couple of comparisons
/// rather than a binary search (the same segment, so the same numbers, as a binary search).
#[derive(Clone, Debug, PartialEq)]
struct Branch {
    pts: Vec<(f64, f64)>,
    /// Buckets per newton.
    inv_width: f64,
    /// For each bucket `k`, the first point whose thrust exceeds `k / inv_width`.
    first_above: Vec<usize>,
}

impl Branch {
    fn new(pts: Vec<(f64, f64)>) -> Self {
        let top = pts[pts.len() - 1].0;
        let inv_width = BUCKETS as f64 / top;
        let first_above = (0..=BUCKETS)
            .map(|k| {
                let x = k as f64 / inv_width;
                pts.partition_point(|p| p.0 <= x)
            })
            .collect();
        Self {
            pts,
            inv_width,
            first_above,
        }
    }

    fn last_thrust_n(&self) -> f64 {
        self.pts[self.pts.len() - 1].0
    }

    /// Current at thrust `x`, linear between points, constant beyond the ends.
    #[inline]
    fn interp(&self, x: f64) -> f64 {
        let pts = &self.pts;
        let n = pts.len();
        if x.is_nan() {
            // Never an index from a NaN: the caller's check reports it.
            return f64::NAN;
        }
        if x <= pts[0].0 {
            return pts[0].1;
        }
        if x >= pts[n - 1].0 {
            return pts[n - 1].1;
        }
        // The first point above `x` (as `partition_point` finds it): start from the bucket's,
        // and step to it (one or two steps; rounding of the bucket's edge either way).
        let k = ((x * self.inv_width) as usize).min(BUCKETS);
        let mut i = self.first_above[k].clamp(1, n - 1);
        while i > 1 && pts[i - 1].0 > x {
            i -= 1;
        }
        while pts[i].0 <= x {
            i += 1;
        }
        let (a, b) = (pts[i - 1], pts[i]);
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    }
}

impl ThrusterModel {
    /// Builds the model from bollard points (any order).
    pub fn from_bollard(points: &[BollardPoint]) -> Result<Self, ThrusterError> {
        if points.is_empty() {
            return Err(ThrusterError::Empty);
        }
        if let Some(i) = points.iter().position(|p| {
            !(p.supply_voltage_v.is_finite()
                && p.thrust_n.is_finite()
                && p.current_a.is_finite()
                && p.current_a >= 0.0)
        }) {
            return Err(ThrusterError::Value(i));
        }
        let mut volts: Vec<f64> = points.iter().map(|p| p.supply_voltage_v).collect();
        volts.sort_by(f64::total_cmp);
        volts.dedup();
        let mut curves = Vec::with_capacity(volts.len());
        for v in volts {
            let at: Vec<&BollardPoint> =
                points.iter().filter(|p| p.supply_voltage_v == v).collect();
            let fwd = branch(
                at.iter()
                    .filter(|p| p.thrust_n > 0.0)
                    .map(|p| (p.thrust_n, p.current_a))
                    .collect(),
            );
            let rev = branch(
                at.iter()
                    .filter(|p| p.thrust_n < 0.0)
                    .map(|p| (-p.thrust_n, p.current_a))
                    .collect(),
            );
            if fwd.len() < 2 || rev.len() < 2 {
                return Err(ThrusterError::OneSided(v));
            }
            curves.push(Curve {
                voltage_v: v,
                forward: Branch::new(fwd),
                reverse: Branch::new(rev),
            });
        }
        Ok(Self { curves })
    }

    /// The two measured voltages around `v` and the weight of the upper one (clamped to the
    /// measured range).
    #[inline]
    fn bracket(&self, v: f64) -> (usize, usize, f64) {
        let c = &self.curves;
        let n = c.len();
        if n == 1 || v <= c[0].voltage_v {
            return (0, 0, 0.0);
        }
        if v >= c[n - 1].voltage_v {
            return (n - 1, n - 1, 0.0);
        }
        let i = c.partition_point(|x| x.voltage_v <= v);
        let (a, b) = (c[i - 1].voltage_v, c[i].voltage_v);
        (i - 1, i, (v - a) / (b - a))
    }

    /// Largest forward and reverse thrust (N, both >= 0) at supply voltage `v`.
    pub fn max_thrust_n(&self, v: f64) -> (f64, f64) {
        let (i, j, w) = self.bracket(v);
        let f = |c: &Curve| (c.forward.last_thrust_n(), c.reverse.last_thrust_n());
        let (a, b) = (f(&self.curves[i]), f(&self.curves[j]));
        (a.0 + w * (b.0 - a.0), a.1 + w * (b.1 - a.1))
    }

    /// Total current (A) of thrusters giving `thrusts_n` at supply voltage `v`: the sum of
    /// [`Self::current_a`] in order, the voltage bracketed once, for a battery solve that
    /// evaluates it at a few nearby voltages: each measured curve's currents are interpolated
    /// once and kept in `memo` (by the curve's index; the same numbers, without repeating the
    /// lookups). Allocation-free.
    pub fn total_current_kept<const N: usize>(
        &self,
        thrusts_n: &[f64; N],
        v: f64,
        memo: &Memo,
    ) -> f64 {
        const { assert!(N <= MAX_ACTUATORS) };
        let on = |c: usize| {
            memo.get_or(c, || {
                let curve = &self.curves[c];
                let mut out = Commands::zeros();
                for (k, &f) in thrusts_n.iter().enumerate() {
                    out[k] = if f >= 0.0 {
                        curve.forward.interp(f)
                    } else {
                        curve.reverse.interp(-f)
                    };
                }
                out
            })
        };
        let (i, j, w) = self.bracket(v);
        let a = on(i);
        if w == 0.0 {
            return (0..N).map(|k| a[k]).sum();
        }
        let b = on(j);
        (0..N).map(|k| a[k] + w * (b[k] - a[k])).sum()
    }

    /// Current (A) drawn for `thrust_n` (negative = reverse) at supply voltage `v`. Thrust
    /// beyond the largest measured gives the largest current.
    #[inline]
    pub fn current_a(&self, thrust_n: f64, v: f64) -> f64 {
        let (i, j, w) = self.bracket(v);
        let one = |c: &Curve| {
            if thrust_n >= 0.0 {
                c.forward.interp(thrust_n)
            } else {
                c.reverse.interp(-thrust_n)
            }
        };
        let a = one(&self.curves[i]);
        if w == 0.0 {
            a
        } else {
            a + w * (one(&self.curves[j]) - a)
        }
    }
}

/// The T200 bollard data (Blue Robotics, 2019), 10-20 V, as published (CSV, thrust in kgf).
pub const T200_CSV: &str = include_str!("../../data/t200_performance_2019.csv");

/// The T200 thruster model from the published bollard data ([`T200_CSV`]).
pub fn t200() -> ThrusterModel {
    let mut pts = Vec::new();
    for line in T200_CSV.lines().skip(1) {
        let f: Vec<f64> = line
            .split(',')
            .filter_map(|x| x.trim().parse().ok())
            .collect();
        if f.len() == 8 {
            pts.push(BollardPoint {
                supply_voltage_v: f[0],
                thrust_n: f[6] * 9.80665,
                current_a: f[3],
            });
        }
    }
    ThrusterModel::from_bollard(&pts).expect("the shipped T200 data are valid")
}

/// Thrust (N) against the PWM pulse width (us) a thruster's ESC is given, at the supply
/// voltage: the published T200 data ([`T200_CSV`]), linear in the pulse width along each
/// measured voltage (1100-1900 us, 1500 stopped, the dead band as measured), then linear
/// between voltages (clamped to the measured 10-20 V). What an autopilot's SERVO_OUTPUT_RAW
/// says of each thruster's force.
#[derive(Clone, Debug, PartialEq)]
pub struct PwmCurve {
    /// Per supply voltage (increasing): pulse widths (increasing) and thrusts (N).
    curves: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

impl PwmCurve {
    /// The T200's.
    pub fn t200() -> Self {
        let mut curves: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
        for line in T200_CSV.lines().skip(1) {
            let f: Vec<f64> = line
                .split(',')
                .filter_map(|x| x.trim().parse().ok())
                .collect();
            if f.len() != 8 {
                continue;
            }
            let (v, pwm, thrust) = (f[0], f[1], f[6] * 9.80665);
            match curves.iter_mut().find(|c| c.0 == v) {
                Some(c) => {
                    c.1.push(pwm);
                    c.2.push(thrust);
                }
                None => curves.push((v, vec![pwm], vec![thrust])),
            }
        }
        for c in &mut curves {
            let mut rows: Vec<(f64, f64)> = c.1.iter().copied().zip(c.2.iter().copied()).collect();
            rows.sort_by(|a, b| a.0.total_cmp(&b.0));
            rows.dedup_by(|a, b| a.0 == b.0);
            c.1 = rows.iter().map(|r| r.0).collect();
            c.2 = rows.iter().map(|r| r.1).collect();
        }
        curves.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { curves }
    }

    fn at_voltage(pwm: &[f64], thrust: &[f64], us: f64) -> f64 {
        let n = pwm.len();
        if us <= pwm[0] {
            return thrust[0];
        }
        if us >= pwm[n - 1] {
            return thrust[n - 1];
        }
        let i = pwm.partition_point(|p| *p <= us).clamp(1, n - 1);
        let w = (us - pwm[i - 1]) / (pwm[i] - pwm[i - 1]);
        thrust[i - 1] + w * (thrust[i] - thrust[i - 1])
    }

    /// The thrust (N, negative in reverse) at pulse width `pwm_us` and supply `voltage_v`.
    pub fn thrust_n(&self, pwm_us: f64, voltage_v: f64) -> f64 {
        let c = &self.curves;
        let v = voltage_v.clamp(c[0].0, c[c.len() - 1].0);
        let j = c.partition_point(|x| x.0 <= v).clamp(1, c.len() - 1);
        let (a, b) = (&c[j - 1], &c[j]);
        let fa = Self::at_voltage(&a.1, &a.2, pwm_us);
        let fb = Self::at_voltage(&b.1, &b.2, pwm_us);
        fa + (v - a.0) / (b.0 - a.0) * (fb - fa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published figures: stopped at 1500 us, about 5.25 kgf forward and 4.1 kgf in
    /// reverse at 16 V, more at 20 V; between voltages, between their thrusts.
    #[test]
    fn the_t200_pwm_curve_is_the_published_one() {
        let c = PwmCurve::t200();
        assert_eq!(c.thrust_n(1500.0, 16.0), 0.0);
        let fwd = c.thrust_n(1900.0, 16.0) / 9.80665;
        let rev = c.thrust_n(1100.0, 16.0) / 9.80665;
        assert!(
            (fwd - 5.25).abs() < 0.2 && (rev + 4.1).abs() < 0.2,
            "{fwd} {rev}"
        );
        assert!(c.thrust_n(1900.0, 20.0) > c.thrust_n(1900.0, 16.0));
        let mid = c.thrust_n(1700.0, 15.0);
        let (lo, hi) = (c.thrust_n(1700.0, 14.0), c.thrust_n(1700.0, 16.0));
        assert!(lo.min(hi) <= mid && mid <= lo.max(hi));
        // Monotone in the pulse width.
        let mut last = f64::NEG_INFINITY;
        for us in (1100..=1900).step_by(10) {
            let f = c.thrust_n(us as f64, 16.0);
            assert!(f >= last - 0.3, "{us}: {f} after {last}");
            last = f;
        }
    }

    fn pts() -> Vec<BollardPoint> {
        let mut v = Vec::new();
        for (volt, scale) in [(12.0, 0.8), (16.0, 1.0)] {
            for k in -10..=10 {
                let f = k as f64 * 5.0 * scale;
                v.push(BollardPoint {
                    supply_voltage_v: volt,
                    thrust_n: f,
                    current_a: 0.01 * f * f / scale,
                });
            }
        }
        v
    }

    #[test]
    fn interpolates_in_thrust_and_voltage() {
        let m = ThrusterModel::from_bollard(&pts()).unwrap();
        assert_eq!(m.current_a(0.0, 16.0), 0.0);
        assert!((m.current_a(10.0, 16.0) - 1.0).abs() < 1e-12);
        assert!((m.current_a(-10.0, 16.0) - 1.0).abs() < 1e-12);
        assert!((m.current_a(12.5, 16.0) - 0.5 * (1.0 + 2.25)).abs() < 1e-12);
        let (f, r) = m.max_thrust_n(14.0);
        assert!((f - 45.0).abs() < 1e-12 && (r - 45.0).abs() < 1e-12);
        // Between voltages: the mean of the two curves' values.
        let mid = m.current_a(20.0, 14.0);
        assert!((mid - 0.5 * (m.current_a(20.0, 12.0) + m.current_a(20.0, 16.0))).abs() < 1e-12);
        // Beyond the table: clamped.
        assert_eq!(m.current_a(20.0, 30.0), m.current_a(20.0, 16.0));
        assert_eq!(m.current_a(1e6, 16.0), m.current_a(50.0, 16.0));
    }

    /// The indexed lookup finds the same segment as a binary search, so the same numbers,
    /// at every thrust (dense sweep including the points themselves), and the kept totals
    /// are the sums of the single lookups.
    #[test]
    fn indexed_lookup_is_the_binary_search() {
        let m = t200();
        let reference = |pts: &[(f64, f64)], x: f64| {
            let n = pts.len();
            if x <= pts[0].0 {
                return pts[0].1;
            }
            if x >= pts[n - 1].0 {
                return pts[n - 1].1;
            }
            let i = pts.partition_point(|p| p.0 <= x);
            let (a, b) = (pts[i - 1], pts[i]);
            a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
        };
        for c in &m.curves {
            for b in [&c.forward, &c.reverse] {
                let top = b.last_thrust_n();
                let mut xs: Vec<f64> = (0..=20_000)
                    .map(|k| top * 1.01 * k as f64 / 20_000.0)
                    .collect();
                xs.extend(b.pts.iter().map(|p| p.0));
                xs.extend(b.pts.iter().map(|p| p.0.next_up()));
                for x in xs {
                    assert_eq!(
                        b.interp(x).to_bits(),
                        reference(&b.pts, x).to_bits(),
                        "x = {x}"
                    );
                }
            }
        }
        let thrusts = [12.0, -3.5, 0.0, 40.0, -40.0, 0.25, 7.0, -0.1];
        let memo = Memo::default();
        for v in [9.0, 12.3, 14.8, 15.9, 16.0, 16.1, 21.0] {
            let direct: f64 = thrusts.iter().map(|&f| m.current_a(f, v)).sum();
            let kept = m.total_current_kept(&thrusts, v, &memo);
            assert_eq!(kept.to_bits(), direct.to_bits(), "v = {v}");
        }
    }
}
