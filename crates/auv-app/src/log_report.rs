//! What `log` prints: the analysis of a telemetry log ([`auv_core::telemetry`]) as the JSON of
//! the contract (`docs/scenario.md`, "log"), a readable table, and the power table CSV
//! (`speed_mps,power_w`, what `[power] table` reads).

use auv_core::telemetry::Analysis;
use auv_io::tlog_time::Flight;
use serde::Serialize;
use std::fmt::Write;

#[derive(Serialize)]
struct LegJson {
    seq: u16,
    start_s: f64,
    end_s: f64,
    distance_m: f64,
    energy_j: Option<f64>,
    charge_mah: Option<f64>,
    j_per_m: Option<f64>,
    mah_per_m: Option<f64>,
    mean_power_w: Option<f64>,
    mean_ground_speed_mps: f64,
}

#[derive(Serialize)]
struct SteadyJson {
    seq: u16,
    start_s: f64,
    end_s: f64,
    heading_deg: f64,
    ground_velocity_ned_mps: [f64; 2],
    power_w: f64,
    water_speed_mps: Option<f64>,
}

#[derive(Serialize)]
struct RowJson {
    speed_mps: f64,
    power_w: f64,
}

#[derive(Serialize)]
struct VehicleJson {
    system_id: u8,
    submarine: bool,
    origin_geo: Option<[f64; 2]>,
}

/// The `log --json` object.
#[derive(Serialize)]
pub struct LogJson {
    file: String,
    packets: usize,
    bad_crc: usize,
    unknown: usize,
    skipped_bytes: usize,
    vehicle: VehicleJson,
    samples: usize,
    duration_s: f64,
    distance_m: f64,
    energy_j: Option<f64>,
    energy_measured: bool,
    gaps_s: f64,
    retimed: usize,
    flights: usize,
    flight: usize,
    rejected: std::collections::BTreeMap<&'static str, usize>,
    autopilot_energy_j: Option<f64>,
    hotel_w: Option<f64>,
    current_ned_mps: Option<[f64; 2]>,
    current_residual_mps: Option<f64>,
    legs: Vec<LegJson>,
    steady: Vec<SteadyJson>,
    power_table: Vec<RowJson>,
}

impl LogJson {
    /// The JSON view of the analysis of `log` (read from `file`).
    pub fn new(file: &str, flight: &Flight, a: &Analysis) -> Self {
        let (log, vehicle) = (&flight.log, &flight.vehicle);
        let m = |x: f64| a.energy_measured.then_some(x);
        Self {
            file: file.to_string(),
            packets: log.packets.len(),
            bad_crc: log.bad_crc,
            unknown: log.unknown,
            skipped_bytes: log.skipped_bytes,
            vehicle: VehicleJson {
                system_id: vehicle.system_id,
                submarine: vehicle.submarine,
                origin_geo: vehicle.origin_geo.map(|(a, b)| [a, b]),
            },
            samples: a.samples,
            duration_s: a.duration_s,
            distance_m: a.distance_m,
            energy_j: m(a.energy_j),
            energy_measured: a.energy_measured,
            gaps_s: a.gaps_s,
            retimed: flight.time.retimed,
            flights: flight.time.flights.len(),
            flight: flight.chosen,
            rejected: vehicle.rejected.nonzero(),
            autopilot_energy_j: a.autopilot_energy_j,
            hotel_w: a.hotel_w,
            current_ned_mps: a.current_ned_mps,
            current_residual_mps: a.current_residual_mps,
            legs: a
                .legs
                .iter()
                .map(|l| LegJson {
                    seq: l.seq,
                    start_s: l.start_s,
                    end_s: l.end_s,
                    distance_m: l.distance_m,
                    energy_j: m(l.energy_j),
                    charge_mah: m(l.charge_mah),
                    j_per_m: m(l.j_per_m()),
                    mah_per_m: m(l.mah_per_m()),
                    mean_power_w: m(l.mean_power_w),
                    mean_ground_speed_mps: l.mean_ground_speed_mps,
                })
                .collect(),
            steady: a
                .steady
                .iter()
                .map(|s| SteadyJson {
                    seq: s.seq,
                    start_s: s.start_s,
                    end_s: s.end_s,
                    heading_deg: s.heading_rad.to_degrees(),
                    ground_velocity_ned_mps: s.velocity_ned_mps,
                    power_w: s.power_w,
                    water_speed_mps: s.water_speed_mps,
                })
                .collect(),
            power_table: a
                .power_table()
                .into_iter()
                .map(|(speed_mps, power_w)| RowJson { speed_mps, power_w })
                .collect(),
        }
    }
}

/// The readable table.
pub fn log_table(file: &str, flight: &Flight, a: &Analysis) -> String {
    let (log, vehicle) = (&flight.log, &flight.vehicle);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{file}: {} packets ({} with a bad CRC, {} unknown, {} bytes skipped), system {}{}",
        log.packets.len(),
        log.bad_crc,
        log.unknown,
        log.skipped_bytes,
        vehicle.system_id,
        if vehicle.submarine {
            ", a submarine"
        } else {
            ""
        }
    );
    let energy = if a.energy_measured {
        format!("{:.1} kJ", a.energy_j / 1e3)
    } else {
        "energy unknown (no battery voltage and current: SYS_STATUS, BATTERY_STATUS)".into()
    };
    let _ = writeln!(
        t,
        "{:<22}{:.1} s, {:.1} m over ground, {} ({})",
        "log",
        a.duration_s,
        a.distance_m,
        energy,
        match a.autopilot_energy_j {
            Some(e) => format!("the autopilot counts {:.1} kJ", e / 1e3),
            None => "the autopilot counts no energy".to_string(),
        }
    );
    if a.gaps_s > 0.0 {
        let _ = writeln!(
            t,
            "{:<22}{:.1} s of gaps longer than {} s between samples: power not integrated over them",
            "gaps",
            a.gaps_s,
            auv_core::govern::MAX_GAP_S
        );
    }
    t.push_str(&flight.checks_line());
    let _ = writeln!(
        t,
        "{:<22}{}",
        "hotel load",
        a.hotel_w
            .map_or("no rest of 10 s or more".to_string(), |h| format!(
                "{h:.2} W at rest"
            ))
    );
    let _ = writeln!(
        t,
        "{:<22}{}",
        "current",
        match (a.current_ned_mps, a.current_residual_mps) {
            (Some(c), Some(r)) => format!(
                "{:.3} m/s north, {:.3} m/s east (residual {:.3} m/s)",
                c[0], c[1], r
            ),
            _ => "not observable (steady legs on two headings needed)".to_string(),
        }
    );
    let _ = writeln!(
        t,
        "\n  item    start_s      end_s  distance_m    energy_kJ    J/m     mAh/m   power_W  speed_m/s"
    );
    for l in &a.legs {
        // Without battery telemetry the energy columns are unknown, not zero.
        let (e, jm, mm, p) = if a.energy_measured {
            (
                format!("{:.3}", l.energy_j / 1e3),
                format!("{:.2}", l.j_per_m()),
                format!("{:.5}", l.mah_per_m()),
                format!("{:.2}", l.mean_power_w),
            )
        } else {
            ("-".into(), "-".into(), "-".into(), "-".into())
        };
        let _ = writeln!(
            t,
            "{:>6} {:>10.1} {:>10.1} {:>11.1} {:>12} {:>6} {:>9} {:>9} {:>10.3}",
            l.seq, l.start_s, l.end_s, l.distance_m, e, jm, mm, p, l.mean_ground_speed_mps
        );
    }
    let table = a.power_table();
    if !table.is_empty() {
        let _ = writeln!(t, "\npower against speed through the water:");
        for (u, p) in table {
            let _ = writeln!(t, "  {u:>8.3} m/s {p:>9.2} W");
        }
    }
    t
}

/// The power table as CSV (`speed_mps,power_w`), or `None` with fewer than two rows.
pub fn power_table_csv(a: &Analysis) -> Option<String> {
    let rows = a.power_table();
    if rows.len() < 2 {
        return None;
    }
    let mut s = String::from("speed_mps,power_w\n");
    for (u, p) in rows {
        let _ = writeln!(s, "{u},{p}");
    }
    Some(s)
}
