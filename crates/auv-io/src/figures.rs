//! The figures `plan`, `simulate` and `case-study` draw: battery energy against distance and
//! time (the paper's Fig. 5), the speed schedule, the current along the path, and for a
//! simulation the track in plan view, the tracking error, the ledger parts and the estimate.

use crate::plots::{Chart, Series};
use auv_core::plan::{Mission, Segment};
use auv_core::sim::closed_loop::Sample;

fn chart(name: &str, title: &str, x: &str, y: &str, series: Vec<Series>) -> Chart {
    Chart {
        name: name.into(),
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series,
        equal_axes: false,
    }
}

/// Battery energy (kJ) of a schedule against `x` of each segment's start and end, transients
/// as drops.
fn energy_curve(
    label: &str,
    initial_energy_j: f64,
    segments: &[Segment],
    x: fn(&Segment) -> (f64, f64),
) -> Series {
    let mut pts = vec![(0.0, initial_energy_j / 1e3)];
    let mut e = initial_energy_j;
    for s in segments {
        let (x0, x1) = x(s);
        e -= s.transient_j;
        pts.push((x0, e / 1e3));
        e = s.energy_end_j;
        pts.push((x1, e / 1e3));
    }
    Series::new(label, pts)
}

/// Battery energy (kJ) against distance (km) of a schedule, transients as drops.
pub fn energy_distance(label: &str, initial_energy_j: f64, segments: &[Segment]) -> Series {
    energy_curve(label, initial_energy_j, segments, |s| {
        (s.start_m / 1e3, s.end_m / 1e3)
    })
}

/// Battery energy (kJ) against time (h).
pub fn energy_time(label: &str, initial_energy_j: f64, segments: &[Segment]) -> Series {
    energy_curve(label, initial_energy_j, segments, |s| {
        (s.start_s / 3600.0, s.end_s / 3600.0)
    })
}

/// Water speed (m/s) against time (h), as steps.
pub fn speed_time(label: &str, segments: &[Segment]) -> Series {
    let pts = segments
        .iter()
        .filter(|s| s.end_s > s.start_s)
        .flat_map(|s| {
            [
                (s.start_s / 3600.0, s.water_speed_mps),
                (s.end_s / 3600.0, s.water_speed_mps),
            ]
        })
        .collect();
    Series::new(label, pts)
}

/// The figures of a plan.
pub fn plan_figures(m: &Mission, segments: &[Segment]) -> Vec<Chart> {
    let seg = || segments.iter().filter(|s| s.end_s > s.start_s);
    let water: Vec<(f64, f64)> = seg()
        .flat_map(|s| {
            [
                (s.start_m / 1e3, s.water_speed_mps),
                (s.end_m / 1e3, s.water_speed_mps),
            ]
        })
        .collect();
    let ground: Vec<(f64, f64)> = seg()
        .flat_map(|s| {
            [
                (s.start_m / 1e3, s.ground_speed_mps),
                (s.end_m / 1e3, s.ground_speed_mps),
            ]
        })
        .collect();
    // The current the vehicle meets, where and when it is there (segment ends and middles).
    let (mut along, mut cross) = (Vec::new(), Vec::new());
    for s in seg() {
        for f in [0.0, 0.5, 1.0] {
            let (d, t) = (
                s.start_m + f * (s.end_m - s.start_m),
                s.start_s + f * (s.end_s - s.start_s),
            );
            let leg = m.path.leg_at(d.min(m.path.length_m()));
            let probe = if f == 1.0 { t - 1e-6 } else { t + 1e-6 };
            if let Ok(c) = m.current.components(&m.path, leg, d, probe) {
                along.push((d / 1e3, c.along_mps));
                cross.push((d / 1e3, c.cross_mps));
            }
        }
    }
    vec![
        chart(
            "energy_distance",
            "Battery energy along the path",
            "distance (km)",
            "battery energy (kJ)",
            vec![energy_distance("", m.initial_energy_j, segments)],
        ),
        chart(
            "energy_time",
            "Battery energy over time",
            "time (h)",
            "battery energy (kJ)",
            vec![energy_time("", m.initial_energy_j, segments)],
        ),
        chart(
            "speed_schedule",
            "Speed schedule",
            "distance (km)",
            "speed (m/s)",
            vec![
                Series::new("through the water", water),
                Series::new("over ground", ground),
            ],
        ),
        chart(
            "current_along_path",
            "Current the vehicle meets",
            "distance (km)",
            "current (m/s)",
            vec![
                Series::new("along the path (+ favourable)", along),
                Series::new("across the path", cross),
            ],
        ),
    ]
}

/// The case study's figures: energy against distance for the nine cases (the paper's Fig. 5),
/// the same with the optimal planner, and water speed against time.
pub fn case_study_figures(cases: &[(String, f64, Vec<Segment>, Vec<Segment>)]) -> Vec<Chart> {
    let paper: Vec<Series> = cases
        .iter()
        .map(|(l, e0, p, _)| energy_distance(l, *e0, p))
        .collect();
    let optimal: Vec<Series> = cases
        .iter()
        .map(|(l, e0, _, o)| energy_distance(l, *e0, o))
        .collect();
    let speed: Vec<Series> = cases.iter().map(|(l, _, p, _)| speed_time(l, p)).collect();
    vec![
        chart(
            "case_study_energy",
            "Case study: battery energy along the path (paper's rule, Fig. 5)",
            "distance (km)",
            "battery energy (kJ)",
            paper,
        ),
        chart(
            "case_study_energy_optimal",
            "Case study: battery energy along the path (optimal planner)",
            "distance (km)",
            "battery energy (kJ)",
            optimal,
        ),
        chart(
            "case_study_speed",
            "Case study: water speed over time (paper's rule)",
            "time (h)",
            "water speed (m/s)",
            speed,
        ),
    ]
}

/// Simulation samples kept for figures: at most `cap` of them, thinned by halves as the run
/// grows, so memory stays bounded however long the mission.
#[derive(Clone, Debug)]
pub struct SampleStore {
    cap: usize,
    stride: usize,
    seen: usize,
    /// The kept samples.
    pub samples: Vec<Sample>,
}

impl SampleStore {
    /// A store of at most `cap` samples (at least 16).
    pub fn new(cap: usize) -> Self {
        let cap = cap.max(16);
        Self {
            cap,
            stride: 1,
            seen: 0,
            samples: Vec::with_capacity(cap),
        }
    }
    /// Offers a sample.
    pub fn push(&mut self, s: &Sample) {
        if self.seen % self.stride == 0 {
            if self.samples.len() == self.cap {
                let kept: Vec<Sample> = self.samples.iter().step_by(2).copied().collect();
                self.samples = kept;
                self.stride *= 2;
            }
            if self.seen % self.stride == 0 {
                self.samples.push(*s);
            }
        }
        self.seen += 1;
    }
}

/// The figures of a simulation: track in plan view with the path, tracking error, the ledger
/// parts over time, energy against distance, and the current estimate.
pub fn simulate_figures(path_points: &[auv_core::Vector3], store: &SampleStore) -> Vec<Chart> {
    let s = &store.samples;
    let h = |x: &Sample| x.t_s / 3600.0;
    let path: Vec<(f64, f64)> = path_points.iter().map(|p| (p.y, p.x)).collect();
    let track: Vec<(f64, f64)> = s.iter().map(|x| (x.x[1], x.x[0])).collect();
    let mut plan_view = chart(
        "track",
        "Track in plan view",
        "east (m)",
        "north (m)",
        vec![Series::new("path", path), Series::new("vehicle", track)],
    );
    plan_view.equal_axes = true;
    let l = |f: fn(&Sample) -> f64| s.iter().map(|x| (h(x), f(x) / 1e3)).collect::<Vec<_>>();
    let mut figs = vec![
        plan_view,
        chart(
            "tracking_error",
            "Tracking error",
            "time (h)",
            "error (m)",
            vec![
                Series::new(
                    "cross-track",
                    s.iter().map(|x| (h(x), x.cross_track_m)).collect(),
                ),
                Series::new(
                    "along-track",
                    s.iter().map(|x| (h(x), x.along_track_m)).collect(),
                ),
            ],
        ),
        chart(
            "ledger",
            "Where the energy went",
            "time (h)",
            "energy (kJ)",
            vec![
                Series::new(
                    "propulsion, mechanical",
                    l(|x| x.ledger.propulsion_mechanical.value()),
                ),
                Series::new("thruster losses", l(|x| x.ledger.thruster_losses.value())),
                Series::new("hotel", l(|x| x.ledger.hotel.value())),
                Series::new("battery losses", l(|x| x.ledger.battery_losses.value())),
                Series::new("leakage", l(|x| x.ledger.leakage.value())),
            ],
        ),
        chart(
            "energy_distance",
            "Battery energy along the path",
            "distance (km)",
            "battery energy (kJ)",
            vec![Series::new(
                "",
                s.iter()
                    .map(|x| (x.s_ref_m / 1e3, x.energy_j / 1e3))
                    .collect(),
            )],
        ),
        chart(
            "speed",
            "Speed",
            "time (h)",
            "speed (m/s)",
            vec![
                Series::new(
                    "scheduled, through the water",
                    s.iter().map(|x| (h(x), x.water_speed_mps)).collect(),
                ),
                Series::new(
                    "reference, over ground",
                    s.iter().map(|x| (h(x), x.speed_ref_mps)).collect(),
                ),
            ],
        ),
    ];
    if s.iter().any(|x| x.estimate.is_some()) {
        let est = |i: usize| {
            s.iter()
                .filter_map(|x| x.estimate.map(|(e, _)| (h(x), e[i])))
                .collect::<Vec<_>>()
        };
        figs.push(chart(
            "current_estimate",
            "Current estimate",
            "time (h)",
            "current (m/s)",
            vec![
                Series::new("north", est(0)),
                Series::new("east", est(1)),
                Series::new("down", est(2)),
            ],
        ));
    }
    figs
}
