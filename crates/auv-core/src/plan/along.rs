//! The current as the planner sees it: at arc length `s` and mission time `t`, its
//! components along the path (positive = favourable) and across it, and where and when it
//! changes abruptly (the events at which eq. 22's transient energy is paid).
//!
//! Kinds: `Uniform`, `Alternating` (velocities taking turns in time, the case study's
//! reversals), `Tidal` (mean plus harmonic constituents), `Stretches` (piecewise constant by
//! distance run; still water outside the stretches) and any [`CurrentField`] (gridded data).
//! A corner of the path is also a change of the current for the vehicle when the current is
//! not zero there: the drag comes from another direction (Section 3.2).

use super::best_speed::PathComponents;
use super::path::Path;
use crate::current::{CurrentError, CurrentField};
use crate::Vector3;
use std::sync::Arc;

pub use crate::current::kind::{CurrentKind, Stretch};

/// A current seen along a path, its clock started at `launch_time_s` of the current's own
/// time axis.
#[derive(Clone, Debug)]
pub struct PathCurrent {
    /// What the current is.
    pub kind: CurrentKind,
    /// Mission time 0 is this time of the current (s).
    pub launch_time_s: f64,
}

impl PathCurrent {
    /// A current starting at its own time 0.
    pub fn new(kind: CurrentKind) -> Self {
        Self {
            kind,
            launch_time_s: 0.0,
        }
    }

    /// Whether the current is constant between events (exact propagation, no integration).
    pub fn is_piecewise_constant(&self) -> bool {
        matches!(
            self.kind,
            CurrentKind::Uniform(_) | CurrentKind::Alternating(_) | CurrentKind::Stretches(_)
        )
    }

    /// Water velocity (NED) at arc length `s` on leg `leg`, mission time `t`.
    #[inline]
    pub fn velocity(
        &self,
        path: &Path,
        leg: usize,
        s_m: f64,
        t_s: f64,
    ) -> Result<Vector3, CurrentError> {
        match &self.kind {
            CurrentKind::Field(_) => self.velocity_at(&path.position_on(leg, s_m), s_m, t_s),
            _ => self.velocity_at(&Vector3::zeros(), s_m, t_s),
        }
    }

    /// [`Self::velocity`] at arc length `s`, the path's position there `p` known.
    #[inline]
    pub(crate) fn velocity_at(
        &self,
        p: &Vector3,
        s_m: f64,
        t_s: f64,
    ) -> Result<Vector3, CurrentError> {
        let t = t_s + self.launch_time_s;
        Ok(match &self.kind {
            CurrentKind::Uniform(v) => *v,
            CurrentKind::Alternating(a) => a.velocity_at(t),
            CurrentKind::Tidal(tide) => tide.velocity_at(t),
            CurrentKind::Stretches(st) => st
                .iter()
                .find(|x| s_m >= x.from_m && s_m < x.to_m)
                .map_or(Vector3::zeros(), |x| x.velocity_ned_mps),
            CurrentKind::Field(f) => f.sample(p, t, &Vector3::zeros())?.velocity_ned_mps,
        })
    }

    /// Along- and cross-path components at `(s, t)` on leg `leg`.
    #[inline]
    pub fn components(
        &self,
        path: &Path,
        leg: usize,
        s_m: f64,
        t_s: f64,
    ) -> Result<PathComponents, CurrentError> {
        let (p, dir) = path.frame_at(leg, s_m);
        let v = self.velocity_at(&p, s_m, t_s)?;
        Ok(split(&v, &dir))
    }

    /// The components at `(s, t)` and their time derivative: analytic for tides and for fields
    /// that give it ([`CurrentField::has_time_derivative`]: ensemble members), a central
    /// difference of 1 s for other fields (one-sided at the ends of their data), zero for
    /// piecewise-constant kinds.
    pub fn components_with_rate(
        &self,
        path: &Path,
        leg: usize,
        s_m: f64,
        t_s: f64,
    ) -> Result<(PathComponents, PathComponents), CurrentError> {
        match &self.kind {
            CurrentKind::Tidal(tide) => {
                let (v, dv) = tide.velocity_and_rate(t_s + self.launch_time_s);
                Ok(split_with_rate(&v, &dv, &path.direction_at(leg, s_m)))
            }
            CurrentKind::Field(f) if f.has_time_derivative() => {
                let (p, dir) = path.frame_at(leg, s_m);
                let c = f.sample(&p, t_s + self.launch_time_s, &Vector3::zeros())?;
                Ok(split_with_rate(&c.velocity_ned_mps, &c.rate_ned_mps2, &dir))
            }
            CurrentKind::Field(_) => {
                // Central difference of 1 s, one-sided at the ends of the data.
                let (p, dir) = path.frame_at(leg, s_m);
                let at = |t: f64| self.velocity_at(&p, s_m, t).map(|v| split(&v, &dir));
                let now = at(t_s)?;
                let a = at(t_s - 0.5).ok();
                let b = at(t_s + 0.5).ok();
                let (lo, hi, h) = match (a, b) {
                    (Some(a), Some(b)) => (a, b, 1.0),
                    (None, Some(b)) => (now, b, 0.5),
                    (Some(a), None) => (a, now, 0.5),
                    (None, None) => (now, now, 1.0),
                };
                Ok((
                    now,
                    PathComponents {
                        along_mps: (hi.along_mps - lo.along_mps) / h,
                        cross_mps: (hi.cross_mps - lo.cross_mps) / h,
                    },
                ))
            }
            _ => Ok((
                self.components(path, leg, s_m, t_s)?,
                PathComponents::default(),
            )),
        }
    }

    /// The first abrupt change in time strictly after mission time `t`, if any.
    pub fn next_time_event(&self, t_s: f64) -> Option<f64> {
        match &self.kind {
            CurrentKind::Alternating(a) if a.velocities_ned_mps.len() > 1 => {
                let t = t_s + self.launch_time_s;
                let k = (t / a.period_s).floor() + 1.0;
                let mut next = k * a.period_s - self.launch_time_s;
                if next <= t_s {
                    next = (k + 1.0) * a.period_s - self.launch_time_s;
                }
                Some(next.max(0.0))
            }
            _ => None,
        }
    }

    /// Arc lengths in `(0, L)` where the current may change abruptly along `path`: the
    /// corners and the ends of stretches, sorted, without repeats.
    pub fn space_events(&self, path: &Path) -> Vec<f64> {
        let l = path.length_m();
        let mut ev: Vec<f64> = path.corners_m().to_vec();
        if let CurrentKind::Stretches(st) = &self.kind {
            for x in st {
                ev.push(x.from_m);
                ev.push(x.to_m);
            }
        }
        ev.retain(|s| *s > 0.0 && *s < l);
        ev.sort_by(|a, b| a.total_cmp(b));
        ev.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        ev
    }
}

impl PathCurrent {
    /// The same water for the path run backwards (`s -> L - s`): stretches move with the
    /// geography, everything else is unchanged.
    pub fn for_reversed_path(&self, length_m: f64) -> Self {
        let mut out = self.clone();
        if let CurrentKind::Stretches(st) = &mut out.kind {
            for x in st.iter_mut() {
                (x.from_m, x.to_m) = (length_m - x.to_m, length_m - x.from_m);
            }
            st.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
        }
        out
    }

    /// The same water for what is left of the path from `offset_m` on, `offset_s` later:
    /// stretches move back by `offset_m` (those behind are dropped), the clock moves on.
    pub fn for_suffix(&self, offset_m: f64, offset_s: f64) -> Self {
        let mut out = self.clone();
        out.launch_time_s += offset_s;
        if let CurrentKind::Stretches(st) = &mut out.kind {
            *st = st
                .iter()
                .filter(|x| x.to_m > offset_m)
                .map(|x| Stretch {
                    from_m: (x.from_m - offset_m).max(0.0),
                    to_m: x.to_m - offset_m,
                    ..*x
                })
                .collect();
        }
        out
    }

    /// The same current plus a constant `bias` (NED): a forecast corrected by an estimate.
    pub fn with_bias(&self, bias: Vector3) -> Self {
        let mut out = self.clone();
        match &mut out.kind {
            CurrentKind::Uniform(v) => *v += bias,
            CurrentKind::Alternating(a) => a.velocities_ned_mps.iter_mut().for_each(|v| *v += bias),
            CurrentKind::Tidal(t) => t.mean_ned_mps += bias,
            CurrentKind::Stretches(st) => st.iter_mut().for_each(|x| x.velocity_ned_mps += bias),
            CurrentKind::Field(f) => {
                out.kind = CurrentKind::Field(Arc::new(Biased {
                    inner: f.clone(),
                    bias,
                }));
            }
        }
        out
    }

    /// The same water for a closed loop of length `length_m` started `offset_m` further on
    /// (`s -> (s - offset) mod L`); a stretch that wraps around is split in two.
    pub fn for_rotated_loop(&self, offset_m: f64, length_m: f64) -> Self {
        let mut out = self.clone();
        if let CurrentKind::Stretches(st) = &mut out.kind {
            let mut moved = Vec::with_capacity(st.len() + 1);
            for x in st.iter() {
                let a = (x.from_m - offset_m).rem_euclid(length_m);
                let len = (x.to_m - x.from_m).min(length_m);
                let b = a + len;
                if b <= length_m + 1e-9 {
                    moved.push(Stretch {
                        from_m: a,
                        to_m: b.min(length_m),
                        ..*x
                    });
                } else {
                    moved.push(Stretch {
                        from_m: a,
                        to_m: length_m,
                        ..*x
                    });
                    moved.push(Stretch {
                        from_m: 0.0,
                        to_m: b - length_m,
                        ..*x
                    });
                }
            }
            moved.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
            *st = moved;
        }
        out
    }
}

/// Stretches as a field in space: the current of the stretch holding the point of the path
/// nearest to the position (still water outside every stretch).
#[derive(Clone, Debug)]
pub struct StretchField {
    /// The path the stretches are measured along.
    pub path: Path,
    /// The stretches.
    pub stretches: Vec<Stretch>,
}

impl StretchField {
    /// Arc length of the point of the path nearest to `p`.
    pub fn project(&self, p: &Vector3) -> f64 {
        let pts = self.path.points();
        let mut best = (f64::INFINITY, 0.0);
        let mut s0 = 0.0;
        for w in pts.windows(2) {
            let d = w[1] - w[0];
            let len = d.norm();
            let x = ((p - w[0]).dot(&d) / (len * len)).clamp(0.0, 1.0);
            let dist = (w[0] + d * x - p).norm();
            if dist < best.0 {
                best = (dist, s0 + x * len);
            }
            s0 += len;
        }
        best.1
    }
}

impl CurrentField for StretchField {
    fn sample(
        &self,
        p: &Vector3,
        _: f64,
        _: &Vector3,
    ) -> Result<crate::current::CurrentSample, CurrentError> {
        let s = self.project(p);
        let v = self
            .stretches
            .iter()
            .find(|x| s >= x.from_m && s < x.to_m)
            .map_or(Vector3::zeros(), |x| x.velocity_ned_mps);
        Ok(crate::current::CurrentSample {
            velocity_ned_mps: v,
            rate_ned_mps2: Vector3::zeros(),
        })
    }
}

/// A field plus a constant bias.
#[derive(Clone)]
struct Biased {
    inner: Arc<dyn CurrentField>,
    bias: Vector3,
}

impl CurrentField for Biased {
    fn sample(
        &self,
        p: &Vector3,
        t: f64,
        m: &Vector3,
    ) -> Result<crate::current::CurrentSample, CurrentError> {
        let mut s = self.inner.sample(p, t, m)?;
        s.velocity_ned_mps += self.bias;
        Ok(s)
    }

    fn has_time_derivative(&self) -> bool {
        self.inner.has_time_derivative()
    }
}

/// A field read `offset_s` later in its own time axis.
#[derive(Clone)]
pub struct Shifted {
    /// The field.
    pub inner: Arc<dyn CurrentField>,
    /// Mission time 0 is this time of the field (s).
    pub offset_s: f64,
}

impl CurrentField for Shifted {
    fn sample(
        &self,
        p: &Vector3,
        t: f64,
        m: &Vector3,
    ) -> Result<crate::current::CurrentSample, CurrentError> {
        self.inner.sample(p, t + self.offset_s, m)
    }

    fn has_time_derivative(&self) -> bool {
        self.inner.has_time_derivative()
    }
}

impl PathCurrent {
    /// The current as a field in space and time for the 6-DOF simulation along `path`
    /// (mission time 0 at the launch time).
    pub fn field(&self, path: &Path) -> Arc<dyn CurrentField> {
        let inner: Arc<dyn CurrentField> = match &self.kind {
            CurrentKind::Uniform(v) => Arc::new(crate::current::Uniform::new(*v)),
            CurrentKind::Alternating(a) => Arc::new(a.clone()),
            CurrentKind::Tidal(t) => Arc::new(t.clone()),
            CurrentKind::Stretches(st) => Arc::new(StretchField {
                path: path.clone(),
                stretches: st.clone(),
            }),
            CurrentKind::Field(f) => f.clone(),
        };
        if self.launch_time_s == 0.0 {
            inner
        } else {
            Arc::new(Shifted {
                inner,
                offset_s: self.launch_time_s,
            })
        }
    }
}

/// Components of `v` along and across the unit tangent `tan`, and their rates for a rate `dv`
/// of `v` (the cross component's by the chain rule, `|dv_perp|` where it vanishes).
fn split_with_rate(v: &Vector3, dv: &Vector3, tan: &Vector3) -> (PathComponents, PathComponents) {
    let along = v.dot(tan);
    let cross_v = v - tan * along;
    let cross = cross_v.norm();
    let d_along = dv.dot(tan);
    let d_cross_v = dv - tan * d_along;
    let d_cross = if cross > 1e-12 {
        cross_v.dot(&d_cross_v) / cross
    } else {
        d_cross_v.norm()
    };
    (
        PathComponents {
            along_mps: along,
            cross_mps: cross,
        },
        PathComponents {
            along_mps: d_along,
            cross_mps: d_cross,
        },
    )
}

/// Components of `v` along and across the unit tangent `tan`.
#[inline]
pub fn split(v: &Vector3, tan: &Vector3) -> PathComponents {
    let along = v.dot(tan);
    PathComponents {
        along_mps: along,
        cross_mps: (v - tan * along).norm(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::Alternating;

    #[test]
    fn components_and_events() {
        let path = Path::new(vec![
            Vector3::zeros(),
            Vector3::new(1000.0, 0.0, 0.0),
            Vector3::new(1000.0, 1000.0, 0.0),
        ])
        .unwrap();
        let c = PathCurrent::new(CurrentKind::Uniform(Vector3::new(0.3, 0.4, 0.0)));
        let a = c.components(&path, 0, 10.0, 0.0).unwrap();
        assert!((a.along_mps - 0.3).abs() < 1e-15 && (a.cross_mps - 0.4).abs() < 1e-15);
        let b = c.components(&path, 1, 1500.0, 0.0).unwrap();
        assert!((b.along_mps - 0.4).abs() < 1e-15 && (b.cross_mps - 0.3).abs() < 1e-15);
        assert_eq!(c.space_events(&path), vec![1000.0]);

        let alt = PathCurrent {
            kind: CurrentKind::Alternating(Alternating {
                velocities_ned_mps: vec![Vector3::x(), -Vector3::x()],
                period_s: 100.0,
            }),
            launch_time_s: 30.0,
        };
        assert_eq!(alt.next_time_event(0.0), Some(70.0));
        assert_eq!(alt.next_time_event(70.0), Some(170.0));
        assert_eq!(alt.components(&path, 0, 0.0, 69.0).unwrap().along_mps, 1.0);
        assert_eq!(alt.components(&path, 0, 0.0, 70.0).unwrap().along_mps, -1.0);
    }

    #[test]
    fn stretches_follow_the_geography() {
        let v = |x: f64| Vector3::new(x, 0.0, 0.0);
        let c = PathCurrent::new(CurrentKind::Stretches(vec![
            Stretch {
                from_m: 0.0,
                to_m: 30.0,
                velocity_ned_mps: v(1.0),
            },
            Stretch {
                from_m: 60.0,
                to_m: 100.0,
                velocity_ned_mps: v(2.0),
            },
        ]));
        let r = c.for_reversed_path(100.0);
        let CurrentKind::Stretches(st) = &r.kind else {
            panic!()
        };
        assert_eq!(
            (st[0].from_m, st[0].to_m, st[0].velocity_ned_mps.x),
            (0.0, 40.0, 2.0)
        );
        assert_eq!(
            (st[1].from_m, st[1].to_m, st[1].velocity_ned_mps.x),
            (70.0, 100.0, 1.0)
        );
        let q = c.for_rotated_loop(80.0, 100.0);
        let CurrentKind::Stretches(st) = &q.kind else {
            panic!()
        };
        let got: Vec<(f64, f64, f64)> = st
            .iter()
            .map(|x| (x.from_m, x.to_m, x.velocity_ned_mps.x))
            .collect();
        assert_eq!(
            got,
            vec![(0.0, 20.0, 2.0), (20.0, 50.0, 1.0), (80.0, 100.0, 2.0)]
        );
    }
}
