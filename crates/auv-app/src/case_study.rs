//! What `case-study` writes: `case_study.json`, `case_study.csv` and the table.

use auv_core::plan::optimal::PlanReport;
use serde::Serialize;
use std::fmt::Write;

/// One case, planned by the paper's rule (or the kept speed) and by the optimal planner.
#[derive(Clone, Debug, Serialize)]
pub struct CaseRow {
    /// Case number 1-9.
    pub case: u8,
    /// Description.
    pub label: String,
    /// Range by the paper's rule or the kept speed (m).
    pub range_m: f64,
    /// Endurance by the paper's rule or the kept speed (s).
    pub endurance_s: f64,
    /// Range of the optimal planner (m).
    pub optimal_range_m: f64,
    /// Endurance of the optimal planner (s).
    pub optimal_endurance_s: f64,
    /// Water speeds of the paper's schedule, in order (m/s).
    pub speeds_mps: Vec<f64>,
    /// Water speeds of the optimal schedule, in order (m/s).
    pub optimal_speeds_mps: Vec<f64>,
    /// Transients paid by the paper's schedule.
    pub transients: usize,
    /// Transients paid by the optimal schedule.
    pub optimal_transients: usize,
}

/// The distinct successive water speeds of a plan (zero-length transient rows left out).
pub fn speeds(r: &PlanReport) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for s in &r.outcome.segments {
        if s.end_s > s.start_s
            && v.last()
                .is_none_or(|l| (l - s.water_speed_mps).abs() > 1e-9)
        {
            v.push(s.water_speed_mps);
        }
    }
    v
}

impl CaseRow {
    /// A row from the two plans.
    pub fn new(case: u8, label: &str, paper: &PlanReport, optimal: &PlanReport) -> Self {
        Self {
            case,
            label: label.to_string(),
            range_m: paper.outcome.range_m,
            endurance_s: paper.outcome.endurance_s,
            optimal_range_m: optimal.outcome.range_m,
            optimal_endurance_s: optimal.outcome.endurance_s,
            speeds_mps: speeds(paper),
            optimal_speeds_mps: speeds(optimal),
            transients: paper.outcome.transients,
            optimal_transients: optimal.outcome.transients,
        }
    }

    /// Gain of the optimal planner over the paper's schedule (%).
    pub fn gain_percent(&self) -> f64 {
        100.0 * (self.optimal_range_m - self.range_m) / self.range_m
    }
}

fn join(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.4}"))
        .collect::<Vec<_>>()
        .join("/")
}

/// The readable table.
pub fn table(rows: &[CaseRow], period_h: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Case study (Section 4.1): E0 = 1728 kJ, p_ns = 20 W, c = 24 kg/m, v_c = 0.2 m/s, 50 kJ per change, reversal every {period_h} h"
    );
    let _ = writeln!(
        s,
        "{:>4}  {:<52} {:>22} {:>9} {:>10} {:>22} {:>9} {:>11} {:>7}",
        "case",
        "description",
        "speed_mps",
        "time_h",
        "range_km",
        "opt_speed_mps",
        "opt_h",
        "opt_km",
        "gain_%"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:>4}  {:<52} {:>22} {:>9.3} {:>10.3} {:>22} {:>9.3} {:>11.3} {:>7.2}",
            r.case,
            r.label,
            join(&r.speeds_mps),
            r.endurance_s / 3600.0,
            r.range_m / 1e3,
            join(&r.optimal_speeds_mps),
            r.optimal_endurance_s / 3600.0,
            r.optimal_range_m / 1e3,
            r.gain_percent()
        );
    }
    s
}

/// The CSV file (the `csv` crate quotes and escapes; numbers as Rust prints them, shortest
/// round-trip).
pub fn csv(rows: &[CaseRow]) -> String {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    let record = |w: &mut ::csv::Writer<Vec<u8>>, fields: [String; 10]| {
        w.write_record(&fields).expect("writing to memory");
    };
    record(
        &mut w,
        [
            "case",
            "label",
            "range_m",
            "endurance_s",
            "optimal_range_m",
            "optimal_endurance_s",
            "speeds_mps",
            "optimal_speeds_mps",
            "transients",
            "optimal_transients",
        ]
        .map(String::from),
    );
    for r in rows {
        record(
            &mut w,
            [
                r.case.to_string(),
                r.label.to_string(),
                r.range_m.to_string(),
                r.endurance_s.to_string(),
                r.optimal_range_m.to_string(),
                r.optimal_endurance_s.to_string(),
                join(&r.speeds_mps),
                join(&r.optimal_speeds_mps),
                r.transients.to_string(),
                r.optimal_transients.to_string(),
            ],
        );
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 fields")
}

/// The JSON file: `{"period_h": .., "cases": [..]}`.
pub fn json(rows: &[CaseRow], period_h: f64) -> String {
    #[derive(Serialize)]
    struct File<'a> {
        period_h: f64,
        cases: &'a [CaseRow],
    }
    serde_json::to_string_pretty(&File {
        period_h,
        cases: rows,
    })
    .expect("finite numbers serialize")
        + "\n"
}

/// The case study planned: a row per case, and each case's name, initial energy and the two
/// schedules (the paper's rule, optimal) for the figures.
pub struct CaseStudy {
    /// A row per case, in order.
    pub rows: Vec<CaseRow>,
    /// Per case: its title, initial energy (J), the paper's schedule, the optimal one.
    pub curves: Vec<(
        String,
        f64,
        Vec<auv_core::plan::Segment>,
        Vec<auv_core::plan::Segment>,
    )>,
}

/// Plans the paper's nine cases (Section 4.1) with reversals every `period_h` hours, by the
/// paper's rule and by the optimal planner, on every core (the results in case order).
/// A period outside one minute to about 32 years is refused, naming the argument `period_h`.
pub fn run(period_h: f64) -> Result<CaseStudy, crate::Error> {
    let (min_h, max_h) = (
        auv_io::scenario::MIN_CURRENT_PERIOD_S / 3600.0,
        1e9 / 3600.0,
    );
    if !(period_h.is_finite() && (min_h..=max_h).contains(&period_h)) {
        return Err(crate::Error::argument(
            "period_h",
            format!(
                "must be a finite number within [{}, {}] (a current does not reverse faster than once a minute), got {period_h}",
                auv_io::limits::num(min_h),
                auv_io::limits::num(max_h)
            ),
        ));
    }
    let all = auv_core::plan::case_study::plan_all(period_h * 3600.0)
        .map_err(|e| crate::Error::plan("case study", e))?;
    let mut out = CaseStudy {
        rows: Vec::with_capacity(all.len()),
        curves: Vec::with_capacity(all.len()),
    };
    for (c, paper, optimal) in all {
        out.rows
            .push(CaseRow::new(c.number, c.label, &paper, &optimal));
        out.curves.push((
            format!("{} {}", c.number, c.label),
            c.mission.initial_energy_j,
            paper.outcome.segments,
            optimal.outcome.segments,
        ));
    }
    Ok(out)
}
