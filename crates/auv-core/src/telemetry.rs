//! What a real vehicle's telemetry says about its energy: energy and charge per mission leg
//! (J and mAh per metre), the hotel load (the power drawn at rest), the current it flew in,
//! and its power against speed through the water where it moved steadily: a table the planner
//! can use (`[power] table`).
//!
//! The current comes from the kinematics of steady flight, as a DVL-less estimator sees it: in
//! a steady stretch `k` the vehicle holds a water speed `u_k` along its heading `h_k`, so its
//! velocity over ground is `v_k = u_k h_k + v_c`. Across the heading, `n_k . v_c = n_k . v_k`
//! (`n_k` perpendicular to `h_k`) whatever `u_k`: stretches on two or more headings fix the
//! current by least squares, and then each stretch's water speed `u_k = h_k . (v_k - v_c)`.
//! A water-speed sensor, when the vehicle has one, gives `u_k` directly.

/// One moment of telemetry (fields the vehicle did not report are `None`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time since the log's start (s).
    pub t_s: f64,
    /// Position `(north, east)` on the plane at the first fix (m).
    pub position_ned_m: Option<[f64; 2]>,
    /// Velocity over ground `(north, east)` (m/s), the autopilot's navigation estimate.
    pub velocity_ned_mps: Option<[f64; 2]>,
    /// Velocity over ground `(north, east)` (m/s) measured by a DVL's bottom track (its body
    /// frame rotated by the attitude), when one reports.
    pub dvl_velocity_ned_mps: Option<[f64; 2]>,
    /// Heading (rad, from north, clockwise).
    pub heading_rad: Option<f64>,
    /// Speed through the water from a sensor (m/s).
    pub water_speed_mps: Option<f64>,
    /// Battery power `V I` (W).
    pub power_w: Option<f64>,
    /// Battery current (A).
    pub current_a: Option<f64>,
    /// Battery voltage (V).
    pub voltage_v: Option<f64>,
    /// The autopilot's servo outputs 1-8 (pulse widths, us; SERVO_OUTPUT_RAW), when fresh.
    pub servo_pwm_us: Option<[u16; 8]>,
    /// Energy the autopilot counts as consumed (J).
    pub consumed_j: Option<f64>,
    /// The mission item being flown to.
    pub mission_seq: Option<u16>,
    /// Whether the vehicle is armed.
    pub armed: Option<bool>,
}

impl Sample {
    /// The velocity over ground to estimate with: the DVL's, when it reports (a direct
    /// measurement), else the autopilot's navigation estimate.
    pub fn ground_velocity_ned_mps(&self) -> Option<[f64; 2]> {
        self.dvl_velocity_ned_mps.or(self.velocity_ned_mps)
    }
}

/// A mission leg as flown: the samples while the vehicle flew to one mission item.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// The mission item flown to.
    pub seq: u16,
    /// Start and end (s since the log's start).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// Distance over ground (m).
    pub distance_m: f64,
    /// Battery energy (J), the integral of `V I`.
    pub energy_j: f64,
    /// Charge (mAh), the integral of `I`.
    pub charge_mah: f64,
    /// Mean battery power (W).
    pub mean_power_w: f64,
    /// Mean speed over ground (m/s).
    pub mean_ground_speed_mps: f64,
}

impl Leg {
    /// Energy per metre (J/m).
    pub fn j_per_m(&self) -> f64 {
        self.energy_j / self.distance_m
    }
    /// Charge per metre (mAh/m).
    pub fn mah_per_m(&self) -> f64 {
        self.charge_mah / self.distance_m
    }
}

/// A steady stretch: power, heading and velocity held for long enough to read off a point of
/// the power curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steady {
    /// The mission item being flown to.
    pub seq: u16,
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// Mean heading (rad).
    pub heading_rad: f64,
    /// Mean velocity over ground `(north, east)` (m/s).
    pub velocity_ned_mps: [f64; 2],
    /// Mean battery power (W).
    pub power_w: f64,
    /// Speed through the water (m/s): the sensor's mean, else from the estimated current.
    pub water_speed_mps: Option<f64>,
}

/// What a log says.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// Samples read.
    pub samples: usize,
    /// Duration (s).
    pub duration_s: f64,
    /// Distance over ground (m).
    pub distance_m: f64,
    /// Battery energy over the log (J), the integral of `V I`.
    pub energy_j: f64,
    /// The autopilot's own count over the log (J), when it reports one.
    pub autopilot_energy_j: Option<f64>,
    /// The mission legs flown (armed, moving to one item).
    pub legs: Vec<Leg>,
    /// The hotel load: the median power while at rest for 10 s or more (W).
    pub hotel_w: Option<f64>,
    /// The steady stretches.
    pub steady: Vec<Steady>,
    /// The current `(north, east)` (m/s), when steady stretches on two headings (or a water
    /// speed sensor) make it observable.
    pub current_ned_mps: Option<[f64; 2]>,
    /// The root-mean-square of the cross-heading residuals of that fit (m/s).
    pub current_residual_mps: Option<f64>,
    /// Whether any sample has a battery power: without, `energy_j` and the legs' energy
    /// mean nothing (zero because nothing was measured).
    pub energy_measured: bool,
    /// Time across gaps between samples longer than [`crate::govern::MAX_GAP_S`] (s), over
    /// which power is not integrated: what the vehicle drew then is not known.
    pub gaps_s: f64,
}

impl Analysis {
    /// The power curve seen: `(water speed, power)` of each steady stretch, the hotel load at
    /// rest first when known, sorted by speed (the format of `[power] table`).
    pub fn power_table(&self) -> Vec<(f64, f64)> {
        let mut t: Vec<(f64, f64)> = self
            .steady
            .iter()
            .filter_map(|s| s.water_speed_mps.map(|u| (u, s.power_w)))
            .filter(|(u, _)| *u > 0.0)
            .collect();
        if let Some(h) = self.hotel_w {
            t.push((0.0, h));
        }
        t.sort_by(|a, b| a.0.total_cmp(&b.0));
        t
    }
}

/// Shortest steady stretch (s) and rest (s).
const MIN_STEADY_S: f64 = 20.0;
const MIN_REST_S: f64 = 10.0;
/// Speed over ground below which the vehicle is at rest (m/s).
const REST_MPS: f64 = 0.05;

/// The mean of a non-empty run of numbers.
fn mean(x: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = x.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n as f64
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Analyses samples in time order.
///
/// ```
/// use auv_core::telemetry::{analyze, Sample};
/// // 100 s at rest drawing 20 W, then 100 s north at 1 m/s over ground drawing 44 W.
/// let s: Vec<Sample> = (0..400)
///     .map(|k| {
///         let t = k as f64;
///         let moving = t >= 200.0;
///         Sample {
///             t_s: 0.5 * t,
///             position_ned_m: Some([if moving { 0.5 * t - 100.0 } else { 0.0 }, 0.0]),
///             velocity_ned_mps: Some([if moving { 1.0 } else { 0.0 }, 0.0]),
///             heading_rad: Some(0.0),
///             power_w: Some(if moving { 44.0 } else { 20.0 }),
///             mission_seq: Some(1),
///             armed: Some(moving),
///             ..Sample::default()
///         }
///     })
///     .collect();
/// let a = analyze(&s);
/// assert_eq!(a.hotel_w, Some(20.0));
/// assert_eq!(a.legs.len(), 1);
/// assert!((a.legs[0].j_per_m() - 44.0).abs() < 0.5);
/// ```
pub fn analyze(samples: &[Sample]) -> Analysis {
    let n = samples.len();
    let Totals {
        distance_m,
        energy_j,
        gaps_s,
        ..
    } = totals(samples);
    let autopilot_energy_j = {
        let first = samples.iter().find_map(|s| s.consumed_j);
        let last = samples.iter().rev().find_map(|s| s.consumed_j);
        first.zip(last).map(|(a, b)| b - a)
    };
    let legs = legs(samples);
    let hotel_w = hotel(samples);
    let mut steady = steady_stretches(samples, &legs);
    let (current_ned_mps, current_residual_mps) = current(&steady);
    for s in &mut steady {
        if s.water_speed_mps.is_none() {
            if let Some(c) = current_ned_mps {
                let h = [s.heading_rad.cos(), s.heading_rad.sin()];
                let v = s.velocity_ned_mps;
                s.water_speed_mps = Some(h[0] * (v[0] - c[0]) + h[1] * (v[1] - c[1]));
            }
        }
    }
    Analysis {
        samples: n,
        duration_s: match (samples.first(), samples.last()) {
            (Some(a), Some(b)) => b.t_s - a.t_s,
            _ => 0.0,
        },
        distance_m,
        energy_j,
        autopilot_energy_j,
        legs,
        hotel_w,
        steady,
        current_ned_mps,
        current_residual_mps,
        energy_measured: samples.iter().any(|s| s.power_w.is_some()),
        gaps_s,
    }
}

/// Distance over ground and the integrals (trapezoids) of battery power and current.
struct Totals {
    distance_m: f64,
    energy_j: f64,
    charge_mah: f64,
    /// Time across gaps, not integrated (s).
    gaps_s: f64,
}

/// The totals; power and current are not integrated across a gap longer than
/// [`crate::govern::MAX_GAP_S`] (nor where time goes back).
fn totals(samples: &[Sample]) -> Totals {
    let mut t = Totals {
        distance_m: 0.0,
        energy_j: 0.0,
        charge_mah: 0.0,
        gaps_s: 0.0,
    };
    for w in samples.windows(2) {
        let dt = w[1].t_s - w[0].t_s;
        if let (Some(a), Some(b)) = (w[0].position_ned_m, w[1].position_ned_m) {
            t.distance_m += (b[0] - a[0]).hypot(b[1] - a[1]);
        }
        if !(0.0..=crate::govern::MAX_GAP_S).contains(&dt) {
            t.gaps_s += dt.max(0.0);
            continue;
        }
        if let (Some(p), Some(q)) = (w[0].power_w, w[1].power_w) {
            t.energy_j += 0.5 * (p + q) * dt;
        }
        if let (Some(i0), Some(i1)) = (w[0].current_a, w[1].current_a) {
            t.charge_mah += 0.5 * (i0 + i1) * dt / 3.6;
        }
    }
    t
}

/// Runs of samples armed (or of unknown arming) with one mission item, that moved.
fn runs(samples: &[Sample]) -> Vec<(u16, std::ops::Range<usize>)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < samples.len() {
        let s = &samples[i];
        let (Some(seq), true) = (s.mission_seq, s.armed.unwrap_or(true)) else {
            i += 1;
            continue;
        };
        let mut j = i + 1;
        while j < samples.len()
            && samples[j].mission_seq == Some(seq)
            && samples[j].armed.unwrap_or(true)
        {
            j += 1;
        }
        out.push((seq, i..j));
        i = j;
    }
    out
}

fn legs(samples: &[Sample]) -> Vec<Leg> {
    runs(samples)
        .into_iter()
        .filter_map(|(seq, r)| {
            let s = &samples[r.clone()];
            let Totals {
                distance_m: d,
                energy_j: e,
                charge_mah: q,
                ..
            } = totals(s);
            let (t0, t1) = (s.first()?.t_s, s.last()?.t_s);
            (d > 1.0 && t1 > t0).then(|| Leg {
                seq,
                start_s: t0,
                end_s: t1,
                distance_m: d,
                energy_j: e,
                charge_mah: q,
                mean_power_w: e / (t1 - t0),
                mean_ground_speed_mps: d / (t1 - t0),
            })
        })
        .collect()
}

/// The median power over rests of at least 10 s: disarmed (the thrusters off), or at a speed
/// over ground below 5 cm/s.
fn hotel(samples: &[Sample]) -> Option<f64> {
    let still = |s: &Sample| {
        s.armed == Some(false)
            || s.ground_velocity_ned_mps()
                .is_some_and(|v| v[0].hypot(v[1]) < REST_MPS)
                && s.water_speed_mps.is_none_or(|u| u < REST_MPS)
    };
    let mut powers = Vec::new();
    let mut i = 0;
    while i < samples.len() {
        if !still(&samples[i]) {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < samples.len() && still(&samples[j]) {
            j += 1;
        }
        if samples[j - 1].t_s - samples[i].t_s >= MIN_REST_S {
            powers.extend(samples[i..j].iter().filter_map(|s| s.power_w));
        }
        i = j;
    }
    median(powers)
}

/// The steady middle of each leg: its first and last tenth (and at least 5 s) left out, kept
/// when it lasts 20 s or more with the power within 5 % and the heading within 5 deg of their
/// means.
fn steady_stretches(samples: &[Sample], legs: &[Leg]) -> Vec<Steady> {
    legs.iter()
        .filter_map(|leg| {
            let trim = (0.1 * (leg.end_s - leg.start_s)).max(5.0);
            let (t0, t1) = (leg.start_s + trim, leg.end_s - trim);
            if t1 - t0 < MIN_STEADY_S {
                return None;
            }
            let s: Vec<&Sample> = samples
                .iter()
                .filter(|s| s.t_s >= t0 && s.t_s <= t1 && s.mission_seq == Some(leg.seq))
                .collect();
            let p: Vec<f64> = s.iter().filter_map(|s| s.power_w).collect();
            let v: Vec<[f64; 2]> = s
                .iter()
                .filter_map(|s| s.ground_velocity_ned_mps())
                .collect();
            let h: Vec<f64> = s.iter().filter_map(|s| s.heading_rad).collect();
            if p.len() < 3 || v.len() < 3 || h.len() < 3 {
                return None;
            }
            let pm = mean(p.iter().copied());
            let (hs, hc) = (
                mean(h.iter().map(|a| a.sin())),
                mean(h.iter().map(|a| a.cos())),
            );
            let hm = hs.atan2(hc);
            let steady_power = p.iter().all(|x| (x - pm).abs() <= 0.05 * pm.abs());
            let steady_heading = h
                .iter()
                .all(|a| crate::control::tracking::wrap_angle(a - hm).abs() <= 5f64.to_radians());
            if !(steady_power && steady_heading) {
                return None;
            }
            let u: Vec<f64> = s.iter().filter_map(|s| s.water_speed_mps).collect();
            Some(Steady {
                seq: leg.seq,
                start_s: t0,
                end_s: t1,
                heading_rad: hm,
                velocity_ned_mps: [mean(v.iter().map(|x| x[0])), mean(v.iter().map(|x| x[1]))],
                power_w: pm,
                water_speed_mps: (u.len() * 2 > s.len()).then(|| mean(u.iter().copied())),
            })
        })
        .collect()
}

/// The current from steady stretches: with a water speed sensor, the mean of `v - u h`; else
/// the least-squares solution of `n_k . c = n_k . v_k` over the stretches, which needs two
/// headings at least 10 deg apart.
fn current(steady: &[Steady]) -> (Option<[f64; 2]>, Option<f64>) {
    let with_u: Vec<[f64; 2]> = steady
        .iter()
        .filter_map(|s| {
            let u = s.water_speed_mps?;
            let h = [s.heading_rad.cos(), s.heading_rad.sin()];
            Some([
                s.velocity_ned_mps[0] - u * h[0],
                s.velocity_ned_mps[1] - u * h[1],
            ])
        })
        .collect();
    if !with_u.is_empty() {
        let c = [
            mean(with_u.iter().map(|x| x[0])),
            mean(with_u.iter().map(|x| x[1])),
        ];
        let rms = mean(
            with_u
                .iter()
                .map(|x| (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2)),
        )
        .sqrt();
        return (Some(c), Some(rms));
    }
    // Normal equations of n_k . c = n_k . v_k.
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for s in steady {
        let nn = [-s.heading_rad.sin(), s.heading_rad.cos()];
        let r = nn[0] * s.velocity_ned_mps[0] + nn[1] * s.velocity_ned_mps[1];
        a11 += nn[0] * nn[0];
        a12 += nn[0] * nn[1];
        a22 += nn[1] * nn[1];
        b1 += nn[0] * r;
        b2 += nn[1] * r;
    }
    let det = a11 * a22 - a12 * a12;
    // Two headings 10 deg apart give det = sin^2(10 deg) = 0.03.
    if steady.len() < 2 || det < 0.03 {
        return (None, None);
    }
    let c = [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det];
    let rms = (steady
        .iter()
        .map(|s| {
            let nn = [-s.heading_rad.sin(), s.heading_rad.cos()];
            let r = nn[0] * (s.velocity_ned_mps[0] - c[0]) + nn[1] * (s.velocity_ned_mps[1] - c[1]);
            r * r
        })
        .sum::<f64>()
        / steady.len() as f64)
        .sqrt();
    (Some(c), Some(rms))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Disarmed, the thrusters are off: the power is the hotel load even where no position
    /// (and so no speed) is known, as on a bench or without a position source.
    #[test]
    fn disarmed_is_at_rest_without_a_position() {
        let s: Vec<Sample> = (0..60)
            .map(|k| Sample {
                t_s: 0.5 * k as f64,
                power_w: Some(if k < 40 { 6.5 } else { 80.0 }),
                armed: Some(k >= 40),
                ..Sample::default()
            })
            .collect();
        assert_eq!(analyze(&s).hotel_w, Some(6.5));
        // Armed without a speed known: not a rest.
        let armed: Vec<Sample> = s
            .iter()
            .map(|x| Sample {
                armed: Some(true),
                ..*x
            })
            .collect();
        assert_eq!(analyze(&armed).hotel_w, None);
    }
}
