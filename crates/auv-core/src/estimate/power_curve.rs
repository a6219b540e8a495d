//! The vehicle's power curve learnt from its own telemetry as it runs (the energy governor's
//! `--power-curve live`).
//!
//! The scenario's curve `P(u)` (a calibration of the model, or the paper's `p_ns + c u^3`,
//! eq. 24) keeps its shape; its level is estimated: `P'(u) = H + K (P(u) - P(0))`
//! ([`crate::plan::power::Rescaled`]), the hotel load `H` and the factor `K` on propulsion. A
//! heavier payload, a fouled hull or another motor efficiency move these two; a curve of
//! another shape is `log --power-table`'s business, offline, where every speed flown is seen.
//!
//! What the telemetry gives:
//! - **rest** (disarmed, the thrusters off): the battery power is the hotel load (the first
//!   `rest_min_s` of each rest left out);
//! - **steady blocks**: `block_s` of flight with the power within `power_tolerance` and the
//!   heading within `heading_tolerance_rad` of where they started, on one mission item. A block
//!   at heading `h` (normal `n`), mean velocity over ground `v` and mean power `p` says, through
//!   the kinematics of flight along the heading (the DVL-less estimator of
//!   [`crate::telemetry`]):
//!   - across the heading, `n . (v - c) = 0` (noise `sigma_cross_mps`),
//!   - along it, `p = H + K Q(u)` with `u = h . (v - c)` and `Q = P - P(0)` (noise
//!     `sigma_power_fraction p + sigma_power_w`),
//!
//!   `c` being the current, assumed constant over the blocks of the last `window_s` (and since
//!   the last change the governor detected). A water speed sensor's mean, when the vehicle has
//!   one, is `u` itself.
//!
//! The blocks of the window, the rest, a prior (`H` at the scenario's `P(0)` within
//! `hotel_prior_fraction` of it plus `hotel_prior_w`, `K` at 1 within `scale_prior_sigma`) and
//! what older blocks said are fitted together by Gauss-Newton on `(c_n, c_e, H, K)`: a maximum a
//! posteriori estimate, which stays at the prior where the telemetry says nothing (one heading
//! at one speed cannot tell the hotel load from the propulsion: the fit then moves both by
//! their prior weights, and the curve is right at the speed flown). Blocks that leave the
//! window are folded into a Gaussian on `(H, K)` at the current the fit gave them, so the
//! vehicle's constants keep what every block said while the current is free to change; memory
//! is fixed (at most [`MAX_BLOCKS`] blocks), and a sample allocates nothing.

use crate::control::tracking::wrap_angle;
use crate::plan::power::PowerModel;
use crate::telemetry::Sample;
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

/// How the curve is learnt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// A steady block's length (s).
    pub block_s: f64,
    /// A steady block's power stays within this fraction of its mean.
    pub power_tolerance: f64,
    /// A steady block's heading stays within this of its first (rad).
    pub heading_tolerance_rad: f64,
    /// Slowest speed over ground of a steady block (m/s).
    pub min_ground_speed_mps: f64,
    /// Slowest water speed a block may say (m/s): below it, it says nothing about propulsion.
    pub min_water_speed_mps: f64,
    /// The blocks fitted with one current: the last this long (s).
    pub window_s: f64,
    /// A gap in the telemetry longer than this ends a block or a rest (s).
    pub max_gap_s: f64,
    /// The start of a rest left out (s).
    pub rest_min_s: f64,
    /// Noise of the across-heading kinematics (m/s).
    pub sigma_cross_mps: f64,
    /// Noise of a block's power: this fraction of it, plus `sigma_power_w`.
    pub sigma_power_fraction: f64,
    /// See `sigma_power_fraction` (W).
    pub sigma_power_w: f64,
    /// The prior on the hotel load: the scenario's `P(0)` within this fraction of it ...
    pub hotel_prior_fraction: f64,
    /// ... plus this (W, one sigma).
    pub hotel_prior_w: f64,
    /// The prior on the propulsion factor: 1 within this (one sigma).
    pub scale_prior_sigma: f64,
    /// The prior on the current (m/s, one sigma per axis).
    pub current_prior_mps: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            block_s: 60.0,
            power_tolerance: 0.05,
            heading_tolerance_rad: 5f64.to_radians(),
            min_ground_speed_mps: 0.1,
            min_water_speed_mps: 0.1,
            window_s: 1800.0,
            max_gap_s: 5.0,
            rest_min_s: 10.0,
            sigma_cross_mps: 0.03,
            sigma_power_fraction: 0.02,
            sigma_power_w: 1.0,
            hotel_prior_fraction: 0.3,
            hotel_prior_w: 5.0,
            scale_prior_sigma: 0.5,
            current_prior_mps: 1.0,
        }
    }
}

/// The curve learnt so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// Hotel load `H` (W).
    pub hotel_w: f64,
    /// Its one-sigma uncertainty (W).
    pub hotel_sigma_w: f64,
    /// The factor `K` on the scenario's propulsion power.
    pub scale: f64,
    /// Its one-sigma uncertainty.
    pub scale_sigma: f64,
    /// The current fitted with the window's blocks `(north, east)` (m/s), when there are any.
    pub current_ned_mps: Option<[f64; 2]>,
    /// Steady blocks seen (in the window and before).
    pub blocks: usize,
    /// Rest seen (s), its first `rest_min_s` left out.
    pub rest_s: f64,
}

/// A block whose normalized innovation squared passes this (one degree of freedom: a chance of
/// 5 in 10 000 under the model) says the current changed.
pub const SURPRISE_NIS: f64 = 12.0;

/// The noise of the mean power at rest as a measurement of the hotel load: this fraction of it
/// plus this (W); the thrusters' idle draw once armed is within it.
pub const REST_SIGMA: (f64, f64) = (0.01, 0.3);

/// The most steady blocks kept in the window (at the default 60 s, 64 minutes).
pub const MAX_BLOCKS: usize = 64;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Block {
    t_end_s: f64,
    heading: [f64; 2],
    velocity: [f64; 2],
    power_w: f64,
    water_speed_mps: Option<f64>,
    weight: f64,
}

/// A block being gathered.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Gathering {
    t0_s: f64,
    t_last_s: f64,
    seq: Option<u16>,
    heading0_rad: f64,
    n: usize,
    sum_p: f64,
    min_p: f64,
    max_p: f64,
    sum_sin: f64,
    sum_cos: f64,
    sum_v: [f64; 2],
    sum_u: f64,
    n_u: usize,
}

/// The learner; feed it every sample ([`Self::update`]).
#[derive(Clone, Debug)]
pub struct PowerCalibrator {
    settings: Settings,
    /// Information on `(H, K)` from the prior and the blocks that left the window, and its
    /// vector (`I theta = b` at its own optimum).
    info: Matrix2<f64>,
    info_b: Vector2<f64>,
    blocks: [Block; MAX_BLOCKS],
    len: usize,
    retired: usize,
    gathering: Option<Gathering>,
    /// The rest now: its start and last time.
    rest: Option<(f64, f64)>,
    rest_sum_w: f64,
    rest_n: usize,
    rest_s: f64,
    fit: Fit,
    /// The fitted current's one-sigma uncertainty along a heading (m/s).
    current_sigma_mps: f64,
    /// The fit's covariance on `(c_n, c_e, H, K)`.
    cov: Matrix4<f64>,
}

impl PowerCalibrator {
    /// A learner of the level of `curve` (the scenario's, leakage not included).
    pub fn new(curve: &dyn PowerModel, settings: Settings) -> Self {
        let h0 = curve.hotel_w();
        let sh = settings.hotel_prior_fraction * h0.abs() + settings.hotel_prior_w;
        let sk = settings.scale_prior_sigma;
        let info = Matrix2::new(1.0 / (sh * sh), 0.0, 0.0, 1.0 / (sk * sk));
        let info_b = Vector2::new(h0 / (sh * sh), 1.0 / (sk * sk));
        Self {
            settings,
            info,
            info_b,
            blocks: [Block::default(); MAX_BLOCKS],
            len: 0,
            retired: 0,
            gathering: None,
            rest: None,
            rest_sum_w: 0.0,
            rest_n: 0,
            rest_s: 0.0,
            fit: Fit {
                hotel_w: h0,
                hotel_sigma_w: sh,
                scale: 1.0,
                scale_sigma: sk,
                current_ned_mps: None,
                blocks: 0,
                rest_s: 0.0,
            },
            current_sigma_mps: settings.current_prior_mps,
            cov: Matrix4::from_diagonal(&Vector4::new(
                settings.current_prior_mps.powi(2),
                settings.current_prior_mps.powi(2),
                sh * sh,
                sk * sk,
            )),
        }
    }

    /// The curve learnt so far (the prior before any telemetry).
    pub fn fit(&self) -> Fit {
        self.fit
    }

    /// One sample, its battery power less `leakage_w` (the scenario's self-discharge, not the
    /// vehicle's); true when the fit changed (a steady block ended, or more rest was seen).
    pub fn update(&mut self, s: &Sample, leakage_w: f64, curve: &dyn PowerModel) -> bool {
        let Some(p) = s.power_w.map(|p| p - leakage_w).filter(|p| p.is_finite()) else {
            return false;
        };
        let changed = self.rest_sample(s, p) | self.block_sample(s, p, curve);
        if changed {
            self.refit(curve);
        }
        changed
    }

    /// The current changed (a caller that knows it): the window's blocks are folded into what
    /// is known of `H` and `K`, and the next blocks fit a current of their own. The learner
    /// also sees it itself: a block the window's current does not explain starts a new window.
    pub fn current_changed(&mut self, curve: &dyn PowerModel) {
        while self.len > 0 {
            self.retire_oldest(curve);
        }
        self.gathering = None;
        self.refit(curve);
    }

    fn rest_sample(&mut self, s: &Sample, p: f64) -> bool {
        if s.armed != Some(false) {
            self.rest = None;
            return false;
        }
        let (t0, last) = match self.rest {
            Some((t0, last)) if s.t_s - last <= self.settings.max_gap_s && s.t_s >= last => {
                (t0, last)
            }
            _ => (s.t_s, s.t_s),
        };
        self.rest = Some((t0, s.t_s));
        let counted_from = t0 + self.settings.rest_min_s;
        if s.t_s < counted_from {
            return false;
        }
        let before = self.rest_s;
        self.rest_s += s.t_s - last.max(counted_from);
        self.rest_sum_w += p;
        self.rest_n += 1;
        // Refit on the first rest sample counted, then every 10 s of rest.
        self.rest_n == 1 || (self.rest_s / 10.0).floor() > (before / 10.0).floor()
    }

    fn block_sample(&mut self, s: &Sample, p: f64, curve: &dyn PowerModel) -> bool {
        let st = self.settings;
        let (Some(h), Some(v)) = (s.heading_rad, s.ground_velocity_ned_mps()) else {
            self.gathering = None;
            return false;
        };
        let moving = s.armed != Some(false) && v[0].hypot(v[1]) >= st.min_ground_speed_mps;
        if !(moving && h.is_finite() && v[0].is_finite() && v[1].is_finite()) {
            self.gathering = None;
            return false;
        }
        let fresh = Gathering {
            t0_s: s.t_s,
            t_last_s: s.t_s,
            seq: s.mission_seq,
            heading0_rad: h,
            n: 0,
            sum_p: 0.0,
            min_p: p,
            max_p: p,
            sum_sin: 0.0,
            sum_cos: 0.0,
            sum_v: [0.0; 2],
            sum_u: 0.0,
            n_u: 0,
        };
        let mut g = match self.gathering {
            Some(g)
                if g.seq == s.mission_seq
                    && s.t_s >= g.t_last_s
                    && s.t_s - g.t_last_s <= st.max_gap_s
                    && wrap_angle(h - g.heading0_rad).abs() <= st.heading_tolerance_rad =>
            {
                g
            }
            _ => fresh,
        };
        g.t_last_s = s.t_s;
        g.n += 1;
        g.sum_p += p;
        g.min_p = g.min_p.min(p);
        g.max_p = g.max_p.max(p);
        let (sh, ch) = h.sin_cos();
        g.sum_sin += sh;
        g.sum_cos += ch;
        g.sum_v[0] += v[0];
        g.sum_v[1] += v[1];
        if let Some(u) = s.water_speed_mps.filter(|u| u.is_finite()) {
            g.sum_u += u;
            g.n_u += 1;
        }
        if g.t_last_s - g.t0_s < st.block_s {
            self.gathering = Some(g);
            return false;
        }
        // The block is long enough: kept when its power held, and a new one starts.
        self.gathering = None;
        let n = g.n as f64;
        let mean_p = g.sum_p / n;
        let held = g.max_p - mean_p <= st.power_tolerance * mean_p.abs()
            && mean_p - g.min_p <= st.power_tolerance * mean_p.abs()
            && g.n >= 3;
        if !held {
            return false;
        }
        let norm = g.sum_sin.hypot(g.sum_cos);
        if norm == 0.0 {
            return false;
        }
        let block = Block {
            t_end_s: g.t_last_s,
            heading: [g.sum_cos / norm, g.sum_sin / norm],
            velocity: [g.sum_v[0] / n, g.sum_v[1] / n],
            power_w: mean_p,
            water_speed_mps: (2 * g.n_u > g.n).then(|| g.sum_u / g.n_u as f64),
            weight: (g.t_last_s - g.t0_s) / st.block_s,
        };
        // A block the window's current does not explain (its innovations beyond what the
        // fit's uncertainty allows): the current changed, and the window starts again.
        if self.len > 0 && self.surprising(&block, curve) {
            while self.len > 0 {
                self.retire_oldest(curve);
            }
            self.fit.current_ned_mps = None;
        }
        // The window: the oldest blocks leave it by age, or when it is full.
        while self.len > 0 && block.t_end_s - self.blocks[0].t_end_s > st.window_s {
            self.retire_oldest(curve);
        }
        if self.len == MAX_BLOCKS {
            self.retire_oldest(curve);
        }
        self.blocks[self.len] = block;
        self.len += 1;
        true
    }

    /// Whether `b`'s normalized innovations (across the heading, and through the power) at
    /// the last fit pass [`SURPRISE_NIS`]: their variances are the noise's plus what the fit's
    /// covariance gives.
    fn surprising(&self, b: &Block, curve: &dyn PowerModel) -> bool {
        let Some(c) = self.fit.current_ned_mps else {
            return false;
        };
        let st = self.settings;
        let (h, n) = (b.heading, [-b.heading[1], b.heading[0]]);
        let rel = [b.velocity[0] - c[0], b.velocity[1] - c[1]];
        let j = Vector4::new(-n[0], -n[1], 0.0, 0.0);
        let r = n[0] * rel[0] + n[1] * rel[1];
        let var = st.sigma_cross_mps.powi(2) + (j.transpose() * self.cov * j)[0];
        if r * r / var > SURPRISE_NIS {
            return true;
        }
        let (u, du) = match b.water_speed_mps {
            Some(u) => (u, 0.0),
            None => (h[0] * rel[0] + h[1] * rel[1], 1.0),
        };
        if u < st.min_water_speed_mps {
            return false;
        }
        let (q, dq) = Self::q(curve, u);
        let k = self.fit.scale * dq * du;
        let j = Vector4::new(k * h[0], k * h[1], -1.0, -q);
        let r = b.power_w - self.fit.hotel_w - self.fit.scale * q;
        let var = self.sigma_power(b.power_w).powi(2) + (j.transpose() * self.cov * j)[0];
        r * r / var > SURPRISE_NIS
    }

    /// `Q(u) = P(u) - P(0)` and its slope, extended linearly beyond the fastest speed.
    fn q(curve: &dyn PowerModel, u: f64) -> (f64, f64) {
        let u_max = curve.max_speed_mps();
        let p0 = curve.hotel_w();
        if u <= 0.0 {
            (0.0, 0.0)
        } else if u >= u_max {
            let slope = curve.slope_w_per_mps((u_max - 1e-6).max(0.0));
            (curve.power_w(u_max) - p0 + slope * (u - u_max), slope)
        } else {
            (curve.power_w(u) - p0, curve.slope_w_per_mps(u))
        }
    }

    fn sigma_power(&self, p: f64) -> f64 {
        self.settings.sigma_power_fraction * p.abs() + self.settings.sigma_power_w
    }

    /// Folds the oldest block into the information on `(H, K)`, at the fit's current.
    fn retire_oldest(&mut self, curve: &dyn PowerModel) {
        if self.len == 0 {
            return;
        }
        let b = self.blocks[0];
        self.blocks.copy_within(1..self.len, 0);
        self.len -= 1;
        self.retired += 1;
        let (u, sigma_u) = match (b.water_speed_mps, self.fit.current_ned_mps) {
            (Some(u), _) => (u, 0.0),
            (None, Some(c)) => (
                b.heading[0] * (b.velocity[0] - c[0]) + b.heading[1] * (b.velocity[1] - c[1]),
                self.current_sigma_mps,
            ),
            // No current was fitted with it: it says nothing alone.
            (None, None) => return,
        };
        if u < self.settings.min_water_speed_mps {
            return;
        }
        let (q, dq) = Self::q(curve, u);
        let sp = self.sigma_power(b.power_w);
        let var = sp * sp + (self.fit.scale * dq * sigma_u).powi(2);
        let a = Vector2::new(1.0, q);
        self.info += a * a.transpose() * (b.weight / var);
        self.info_b += a * (b.weight * b.power_w / var);
    }

    /// The maximum a posteriori `(c_n, c_e, H, K)` by Gauss-Newton from the last fit.
    fn refit(&mut self, curve: &dyn PowerModel) {
        let st = self.settings;
        let c0 = self.fit.current_ned_mps.unwrap_or([0.0, 0.0]);
        let mut theta = Vector4::new(c0[0], c0[1], self.fit.hotel_w, self.fit.scale);
        // The rest as a measurement of H (the battery power itself, without the model error
        // of a block: [`REST_SIGMA`]).
        let rest = (self.rest_n > 0).then(|| {
            let mean = self.rest_sum_w / self.rest_n as f64;
            let s = REST_SIGMA.0 * mean.abs() + REST_SIGMA.1;
            (mean, 1.0 / (s * s))
        });
        let sc = st.current_prior_mps;
        let mut a = Matrix4::zeros();
        for _ in 0..20 {
            a = Matrix4::zeros();
            let mut g = Vector4::zeros();
            // Priors on the current.
            for i in 0..2 {
                a[(i, i)] += 1.0 / (sc * sc);
                g[i] += theta[i] / (sc * sc);
            }
            // What is known of (H, K): 1/2 x' I x - b' x.
            let hk = Vector2::new(theta[2], theta[3]);
            let grad = self.info * hk - self.info_b;
            for i in 0..2 {
                g[2 + i] += grad[i];
                for j in 0..2 {
                    a[(2 + i, 2 + j)] += self.info[(i, j)];
                }
            }
            if let Some((mean, w)) = rest {
                a[(2, 2)] += w;
                g[2] += w * (theta[2] - mean);
            }
            for b in &self.blocks[..self.len] {
                let sw = b.weight.sqrt();
                let (h, n) = (b.heading, [-b.heading[1], b.heading[0]]);
                let rel = [b.velocity[0] - theta[0], b.velocity[1] - theta[1]];
                // Across the heading.
                let r = sw * (n[0] * rel[0] + n[1] * rel[1]) / st.sigma_cross_mps;
                let j = Vector4::new(-n[0], -n[1], 0.0, 0.0) * (sw / st.sigma_cross_mps);
                a += j * j.transpose();
                g += j * r;
                // Along it, through the power.
                let (u, du) = match b.water_speed_mps {
                    Some(u) => (u, 0.0),
                    None => (h[0] * rel[0] + h[1] * rel[1], 1.0),
                };
                if u < st.min_water_speed_mps {
                    continue;
                }
                let (q, dq) = Self::q(curve, u);
                let sp = self.sigma_power(b.power_w);
                let r = sw * (b.power_w - theta[2] - theta[3] * q) / sp;
                let k = theta[3] * dq * du;
                let j = Vector4::new(k * h[0], k * h[1], -1.0, -q) * (sw / sp);
                a += j * j.transpose();
                g += j * r;
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-g))) else {
                break;
            };
            theta += step;
            theta[2] = theta[2].max(0.0);
            theta[3] = theta[3].max(0.05);
            if step.abs().max() < 1e-9 * (1.0 + theta.abs().max()) {
                break;
            }
        }
        let cov = a.try_inverse().unwrap_or_else(Matrix4::zeros);
        self.cov = cov;
        self.current_sigma_mps = (0.5 * (cov[(0, 0)] + cov[(1, 1)])).max(0.0).sqrt();
        self.fit = Fit {
            hotel_w: theta[2],
            hotel_sigma_w: cov[(2, 2)].max(0.0).sqrt(),
            scale: theta[3],
            scale_sigma: cov[(3, 3)].max(0.0).sqrt(),
            current_ned_mps: (self.len > 0).then(|| [theta[0], theta[1]]),
            blocks: self.len + self.retired,
            rest_s: self.rest_s,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::power::{Cubic, Rescaled};

    const CURVE: Cubic = Cubic {
        hotel_w: 20.0,
        coefficient: 24.0,
        max_speed_mps: 2.0,
    };

    /// A vehicle drawing `hotel + coefficient u^3` flying legs `(heading, water speed,
    /// duration)` in the current `c`, after `rest_s` disarmed; samples at 2 Hz.
    fn fly(
        cal: &mut PowerCalibrator,
        truth: Cubic,
        c: [f64; 2],
        rest_s: f64,
        legs: &[(f64, f64, f64)],
    ) {
        let mut t = 0.0;
        while t < rest_s {
            let s = Sample {
                t_s: t,
                velocity_ned_mps: Some([0.0, 0.0]),
                heading_rad: Some(0.0),
                power_w: Some(truth.hotel_w),
                armed: Some(false),
                ..Sample::default()
            };
            cal.update(&s, 0.0, &CURVE);
            t += 0.5;
        }
        for (i, &(yaw, u, dur)) in legs.iter().enumerate() {
            let end = t + dur;
            while t < end {
                let s = Sample {
                    t_s: t,
                    velocity_ned_mps: Some([u * yaw.cos() + c[0], u * yaw.sin() + c[1]]),
                    heading_rad: Some(yaw),
                    power_w: Some(truth.power_w(u)),
                    mission_seq: Some(i as u16 + 1),
                    armed: Some(true),
                    ..Sample::default()
                };
                cal.update(&s, 0.0, &CURVE);
                t += 0.5;
            }
        }
    }

    /// The vehicle of the tests that learn: 35 + 36 u^3 W (the scenario says 20 + 24 u^3).
    const SURVEYOR: Cubic = Cubic {
        hotel_w: 35.0,
        coefficient: 36.0,
        max_speed_mps: 2.0,
    };

    /// Two minutes at rest, then 10 minutes at 0.9 m/s on each of two headings in the current
    /// (0.15, -0.1) m/s.
    fn survey(cal: &mut PowerCalibrator) {
        fly(
            cal,
            SURVEYOR,
            [0.15, -0.1],
            120.0,
            &[(0.3, 0.9, 600.0), (2.0, 0.9, 600.0)],
        );
    }

    #[test]
    fn without_telemetry_the_fit_is_the_scenarios_curve() {
        let cal = PowerCalibrator::new(&CURVE, Settings::default());
        let f = cal.fit();
        assert_eq!((f.hotel_w, f.scale, f.blocks), (20.0, 1.0, 0));
        assert_eq!(f.current_ned_mps, None);
    }

    /// Rest gives the hotel load; two headings give the current, and then the propulsion.
    #[test]
    fn rest_and_two_headings_give_the_hotel_the_scale_and_the_current() {
        let truth = SURVEYOR;
        let mut cal = PowerCalibrator::new(&CURVE, Settings::default());
        survey(&mut cal);
        let f = cal.fit();
        assert!((f.hotel_w - 35.0).abs() < 0.5, "{f:?}");
        assert!((f.scale - 1.5).abs() < 0.02, "{f:?}");
        let c = f.current_ned_mps.unwrap();
        assert!(
            (c[0] - 0.15).abs() < 0.01 && (c[1] + 0.1).abs() < 0.01,
            "{f:?}"
        );
        assert!(f.blocks >= 18 && f.rest_s > 100.0, "{f:?}");
        // The curve it gives is the vehicle's at the speed flown.
        let p = Rescaled {
            inner: CURVE,
            hotel_w: f.hotel_w,
            scale: f.scale,
        };
        assert!((p.power_w(0.9) - truth.power_w(0.9)).abs() < 0.01 * truth.power_w(0.9));
    }

    /// Out and back on one line (reciprocal headings, the current along them) at two speeds,
    /// no rest: the double runs of speed trials separate the current from the water speed, and
    /// the two speeds the hotel load from the propulsion.
    #[test]
    fn reciprocal_runs_at_two_speeds_give_the_curve_without_rest() {
        let truth = Cubic {
            hotel_w: 28.0,
            coefficient: 18.0,
            max_speed_mps: 2.0,
        };
        let mut cal = PowerCalibrator::new(&CURVE, Settings::default());
        let pi = std::f64::consts::PI;
        fly(
            &mut cal,
            truth,
            [0.2, 0.0],
            0.0,
            &[
                (0.0, 0.6, 600.0),
                (pi, 0.6, 600.0),
                (0.0, 1.3, 600.0),
                (pi, 1.3, 600.0),
            ],
        );
        let f = cal.fit();
        assert!((f.hotel_w - 28.0).abs() < 1.0, "{f:?}");
        assert!((f.scale - 0.75).abs() < 0.03, "{f:?}");
        let c = f.current_ned_mps.unwrap();
        assert!((c[0] - 0.2).abs() < 0.01 && c[1].abs() < 0.01, "{f:?}");
    }

    /// One heading, one speed, no rest: nothing tells the hotel load from the propulsion, the
    /// fit stays within the prior, and the curve is right where the vehicle flies (the
    /// current along the heading is what the curve says it is).
    #[test]
    fn one_heading_at_one_speed_stays_near_the_prior() {
        let mut cal = PowerCalibrator::new(&CURVE, Settings::default());
        fly(&mut cal, CURVE, [0.0, 0.0], 0.0, &[(0.5, 1.0, 900.0)]);
        let f = cal.fit();
        assert!(
            (f.hotel_w - 20.0).abs() < 1.0 && (f.scale - 1.0).abs() < 0.05,
            "{f:?}"
        );
    }

    /// The current reverses between two survey patterns: the block after the reversal is
    /// not explained by the first window's current, a new window fits the new current, and
    /// the hotel load and scale keep what the first said.
    #[test]
    fn a_reversal_of_the_current_starts_a_new_window() {
        let truth = Cubic {
            hotel_w: 35.0,
            coefficient: 36.0,
            max_speed_mps: 2.0,
        };
        let mut cal = PowerCalibrator::new(&CURVE, Settings::default());
        let legs = [(0.3, 0.9, 600.0), (2.0, 0.9, 600.0)];
        fly(&mut cal, truth, [0.15, -0.1], 120.0, &legs);
        let first = cal.fit();
        // The second pattern, flown after the first (times carry on from 1320 s).
        let mut late = PowerCalibrator::new(&CURVE, Settings::default());
        std::mem::swap(&mut late, &mut cal);
        let mut t = 1320.0;
        for &(yaw, u, dur) in &legs {
            let end = t + dur;
            while t < end {
                let s = Sample {
                    t_s: t,
                    velocity_ned_mps: Some([u * f64::cos(yaw) - 0.15, u * f64::sin(yaw) + 0.1]),
                    heading_rad: Some(yaw),
                    power_w: Some(truth.power_w(u)),
                    mission_seq: Some(if yaw < 1.0 { 3 } else { 4 }),
                    armed: Some(true),
                    ..Sample::default()
                };
                late.update(&s, 0.0, &CURVE);
                t += 0.5;
            }
        }
        let f = late.fit();
        let c = f.current_ned_mps.unwrap();
        assert!(
            (c[0] + 0.15).abs() < 0.01 && (c[1] - 0.1).abs() < 0.01,
            "{f:?}"
        );
        assert!(
            (f.hotel_w - 35.0).abs() < 0.5 && (f.scale - 1.5).abs() < 0.02,
            "{f:?}"
        );
        assert!(f.blocks > first.blocks, "{first:?} {f:?}");
    }

    /// Unsteady flight (the power swinging by 20 %) makes no block; neither does rest while
    /// armed (holding station may draw thrust).
    #[test]
    fn unsteady_flight_and_armed_rest_say_nothing() {
        let mut cal = PowerCalibrator::new(&CURVE, Settings::default());
        for k in 0..2400 {
            let t = k as f64 * 0.5;
            let s = Sample {
                t_s: t,
                velocity_ned_mps: Some([1.0, 0.0]),
                heading_rad: Some(0.0),
                power_w: Some(50.0 * (1.0 + 0.2 * (t / 7.0).sin())),
                mission_seq: Some(1),
                armed: Some(true),
                ..Sample::default()
            };
            assert!(!cal.update(&s, 0.0, &CURVE));
            let s = Sample {
                velocity_ned_mps: Some([0.0, 0.0]),
                power_w: Some(90.0),
                t_s: 2000.0 + t,
                ..s
            };
            assert!(!cal.update(&s, 0.0, &CURVE));
        }
        assert_eq!(cal.fit().blocks, 0);
    }

    /// A change of the current keeps what the blocks said of the vehicle: after it, the fit
    /// of the new current starts over, the hotel load and scale do not.
    #[test]
    fn a_change_of_current_keeps_the_vehicles_constants() {
        let mut cal = PowerCalibrator::new(&CURVE, Settings::default());
        survey(&mut cal);
        let before = cal.fit();
        cal.current_changed(&CURVE);
        let after = cal.fit();
        assert_eq!(after.current_ned_mps, None);
        assert!(
            (after.hotel_w - before.hotel_w).abs() < 0.5,
            "{before:?} {after:?}"
        );
        assert!(
            (after.scale - before.scale).abs() < 0.03,
            "{before:?} {after:?}"
        );
        assert_eq!(after.blocks, before.blocks);
    }
}
