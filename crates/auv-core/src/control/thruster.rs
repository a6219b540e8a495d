//! The thrusters' electrical characteristic: the current (A) a thruster draws to give a thrust
//! (N) at a supply voltage (V), interpolated from bollard measurements (Blue Robotics T200,
//! 10-20 V): linearly in thrust along the forward and the reverse branch of each measured
//! voltage, then linearly between voltages. Zero thrust costs zero current (the dead band);
//! the largest forward and reverse thrusts at a voltage bound what the allocation may ask.
//! Bollard data ignore the inflow speed; at the BlueROV2's speeds (< 1 m/s) the error is small.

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
    forward: Vec<(f64, f64)>,
    reverse: Vec<(f64, f64)>,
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

fn interp(pts: &[(f64, f64)], x: f64) -> f64 {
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
    let i = pts.partition_point(|p| p.0 <= x);
    let (a, b) = (pts[i - 1], pts[i]);
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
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
                forward: fwd,
                reverse: rev,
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
        let f = |c: &Curve| (c.forward.last().unwrap().0, c.reverse.last().unwrap().0);
        let (a, b) = (f(&self.curves[i]), f(&self.curves[j]));
        (a.0 + w * (b.0 - a.0), a.1 + w * (b.1 - a.1))
    }

    /// Current (A) drawn for `thrust_n` (negative = reverse) at supply voltage `v`. Thrust
    /// beyond the largest measured gives the largest current.
    #[inline]
    pub fn current_a(&self, thrust_n: f64, v: f64) -> f64 {
        let (i, j, w) = self.bracket(v);
        let one = |c: &Curve| {
            if thrust_n >= 0.0 {
                interp(&c.forward, thrust_n)
            } else {
                interp(&c.reverse, -thrust_n)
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
