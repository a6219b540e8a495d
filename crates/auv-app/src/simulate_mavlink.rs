//! `simulate SCENARIO --mavlink ADDR [--speedup X]`: the 6-DOF closed loop behaves as an
//! ArduSub vehicle on a MAVLink link ([`crate::mavlink_vehicle`]), X times faster than real
//! time, so that `govern --connect` can be tested end to end without a vehicle.
//!
//! The vehicle flies the scenario's path holding a speed over the ground, as ArduSub does (the
//! launch plan's first, until a DO_CHANGE_SPEED changes it: the water speed that holds it in
//! the simulation's current); GUIDED (DO_SET_MODE) leaves the path for the launch point (or
//! the position target sent), the closed loop carrying on from where it was.

use crate::mavlink_link::{Incoming, Link};
use crate::mavlink_vehicle::{SimVehicle, State, GUIDED};
use crate::Error;
use auv_core::control::reference::SmoothPath;
use auv_core::current::grid::LocalTangentPlane;
use auv_core::current::CurrentField;
use auv_core::sim::closed_loop::{ConstantSpeed, EnergySetup, Loop, LoopStop, Simulation};
use auv_core::sim::mission::Prepared;
use auv_core::Vector3;
use std::time::{Duration, Instant};

/// The plane's origin when the scenario's path is not geographic (Monterey Bay).
pub const DEFAULT_ORIGIN_GEO: (f64, f64) = (36.8, -121.9);

/// How a phase (the mission, the return) ended.
enum Phase {
    Stopped(LoopStop),
    Return,
    LinkClosed,
}

struct Run<'l> {
    link: &'l Link,
    vehicle: SimVehicle,
    speedup: f64,
    wall0: Instant,
    t0_s: f64,
    initial_j: f64,
    consumed_mah: f64,
    voltage_v: f64,
    /// The mission's path, whose legs give the item flown to.
    mission_path: &'l auv_core::plan::path::Path,
    /// The water the vehicle is in (the simulation's current).
    current: &'l dyn CurrentField,
    /// The water speeds it can fly (m/s).
    limits_mps: (f64, f64),
    outage: Option<(f64, f64)>,
}

impl Run<'_> {
    /// Steps `sim` (started at vehicle time `t0_s`) until it stops or GUIDED is asked for.
    fn fly(
        &mut self,
        sim: &mut Simulation<'_, dyn CurrentField, dyn CurrentField, ConstantSpeed>,
        mission: bool,
    ) -> Phase {
        let mut last_j = sim.energy_j();
        loop {
            let now_s = self.t0_s + sim.time_s();
            let cut = self
                .outage
                .is_some_and(|(a, d)| now_s >= a && now_s < a + d);
            loop {
                match self.link.incoming().try_recv() {
                    Ok(Incoming::Message(_, m)) if !cut => self.vehicle.receive(&m),
                    Ok(_) => {}
                    Err(std::sync::mpsc::TryRecvError::Empty) => break,
                    Err(std::sync::mpsc::TryRecvError::Disconnected) => return Phase::LinkClosed,
                }
            }
            if mission && self.vehicle.mode == GUIDED {
                return Phase::Return;
            }
            // The water speed that holds the ground speed commanded, toward the item flown to
            // (or home), in the water here.
            let x = *sim.state();
            let here = Vector3::new(x[0], x[1], x[2]);
            let d = if mission {
                self.mission_path
                    .tangent(self.mission_path.leg_at(sim.reference_m()))
            } else {
                let h = self.vehicle.guided_target_ned_m;
                Vector3::new(h[0] - x[0], h[1] - x[1], 0.0)
            };
            let dn = d.x.hypot(d.y);
            let w = self
                .current
                .sample(&here, sim.time_s(), &Vector3::zeros())
                .map_or([0.0; 2], |c| [c.velocity_ned_mps.x, c.velocity_ned_mps.y]);
            let u = if dn > 1e-9 {
                self.vehicle.water_speed_for([d.x / dn, d.y / dn], w)
            } else {
                self.vehicle.speed_mps
            };
            sim.schedule_mut().0 = u.clamp(self.limits_mps.0, self.limits_mps.1);
            let voltage = &mut self.voltage_v;
            let before_s = sim.time_s();
            let stop = sim.step(&mut |s: &auv_core::sim::closed_loop::Sample| {
                *voltage = s.electrical.terminal_v;
            });
            let t_s = self.t0_s + sim.time_s();
            let tick_s = sim.time_s() - before_s;
            // The battery's current from the energy drawn over the tick.
            let e = sim.energy_j();
            let drawn_j = (last_j - e).max(0.0);
            last_j = e;
            let current_a = if self.voltage_v > 0.0 && tick_s > 0.0 {
                drawn_j / tick_s / self.voltage_v
            } else {
                0.0
            };
            self.consumed_mah += current_a * tick_s / 3.6;
            // Item k + 1 ends leg k (item 0 is home, the path's start).
            let seq = if mission {
                (self.mission_path.leg_at(sim.reference_m()) + 1) as u16
            } else {
                0
            };
            self.vehicle.telemetry(&State {
                t_s,
                x: *sim.state(),
                voltage_v: self.voltage_v,
                current_a,
                consumed_j: self.initial_j - e,
                consumed_mah: self.consumed_mah,
                seq,
                armed: stop.is_none(),
            });
            for m in self.vehicle.take_outgoing() {
                if !cut {
                    self.link.send(&m);
                }
            }
            if let Some(stop) = stop {
                return Phase::Stopped(stop);
            }
            // Pace: vehicle time runs `speedup` times the wall clock.
            let ahead = t_s / self.speedup - self.wall0.elapsed().as_secs_f64();
            if ahead > 0.002 {
                std::thread::sleep(Duration::from_secs_f64(ahead));
            }
        }
    }
}

/// Runs the closed loop of `prepared` (the scenario `sc`) as a MAVLink vehicle at `addr`
/// (named `flag` in errors), `speedup` times faster than real time, the link cut during
/// `outage` (start, duration, s), holding the speeds it is sent over the ground as ArduSub
/// does (or, `holds_ground_speed` false, through the water); `waiting` is called before the
/// link is opened (which, on `tcpin`, waits for a ground station). Its summary: the mission
/// flown, the speeds commanded, and the return when GUIDED was asked for.
pub fn run(
    sc: &auv_io::Scenario,
    prepared: &Prepared,
    (flag, addr): (&str, &str),
    (speedup, outage): (f64, Option<(f64, f64)>),
    holds_ground_speed: bool,
    waiting: impl FnOnce(),
) -> Result<serde_json::Value, Error> {
    let address = crate::mavlink_link::parse_address(flag, addr)?;
    let (lat0, lon0) = sc.origin_geo.unwrap_or(DEFAULT_ORIGIN_GEO);
    let plane = LocalTangentPlane::new(lat0, lon0);
    let pts = sc.mission.path.points();
    let power = &sc.mission.power;
    // The cruise speed (ArduSub's WPNAV_SPEED is over the ground): the launch plan's first.
    let u0 = prepared
        .launch
        .outcome
        .segments
        .first()
        .map_or(power.max_speed_mps() * 0.5, |s| {
            if holds_ground_speed {
                s.ground_speed_mps
            } else {
                s.water_speed_mps
            }
        })
        .max(prepared.vehicle().kind.min_water_speed_mps());
    let limits = (
        power
            .min_speed_mps()
            .max(prepared.vehicle().kind.min_water_speed_mps()),
        power.max_speed_mps(),
    );
    waiting();
    let link = Link::connect(&address, 1, 1)
        .map_err(|e| Error::Failed(format!("{flag} {addr}: cannot open: {e}")))?;
    let mut vehicle = SimVehicle::new(plane, pts, u0, limits);
    vehicle.holds_ground_speed = holds_ground_speed;
    let mut run = Run {
        link: &link,
        vehicle,
        speedup,
        wall0: Instant::now(),
        t0_s: 0.0,
        initial_j: sc.mission.initial_energy_j,
        consumed_mah: 0.0,
        voltage_v: 0.0,
        mission_path: &sc.mission.path,
        current: prepared.current(),
        limits_mps: limits,
        outage,
    };
    let mut schedule = ConstantSpeed(u0);
    let mut sim = prepared.simulation_with(&mut schedule);
    let phase = run.fly(&mut sim, true);
    let mission = sim.summary();
    let mut returned = None;
    if let Phase::Return = phase {
        let x = *sim.state();
        let actuators = *sim.actuators();
        let energy_j = sim.energy_j();
        run.t0_s += sim.time_s();
        drop(sim);
        let home = run.vehicle.guided_target_ned_m;
        let here = Vector3::new(x[0], x[1], x[2]);
        let target = Vector3::new(home[0], home[1], x[2]);
        if (target - here).norm() > 1.0 {
            let config = prepared.config();
            let path = SmoothPath::new(&[here, target], config.corner_blend_m)
                .map_err(|e| Error::Failed(format!("the return path: {e}")))?;
            let mut back = ConstantSpeed(run.vehicle.speed_mps);
            let mut sim = Simulation::new(
                Loop {
                    vehicle: prepared.vehicle(),
                    current: prepared.current(),
                    forecast: prepared.current(),
                    path: &path,
                    energy: EnergySetup {
                        initial_energy_j: energy_j,
                        ..prepared.energy()
                    },
                    config,
                },
                &mut back,
            )
            .from_state(x, actuators);
            let end = run.fly(&mut sim, false);
            returned = Some((sim.summary(), end));
        }
    }
    // A few heartbeats more, disarmed, for the ground station to see the end.
    let t_end = Instant::now();
    while t_end.elapsed() < Duration::from_secs(2) {
        std::thread::sleep(Duration::from_millis(250));
    }
    let stop = match &phase {
        Phase::Stopped(s) => s.as_str().to_string(),
        Phase::Return => "return".into(),
        Phase::LinkClosed => "link closed".into(),
    };
    let speeds: Vec<serde_json::Value> = run
        .vehicle
        .speeds
        .iter()
        .map(|(t, u)| serde_json::json!({"t_s": t, "speed_mps": u}))
        .collect();
    Ok(serde_json::json!({
        "name": sc.name,
        "mavlink": addr,
        "speedup": speedup,
        "distance_m": mission.distance_m,
        "duration_s": mission.duration_s,
        "energy_used_j": mission.energy_used_j,
        "stop_reason": stop,
        "speeds": speeds,
        "returned": returned.as_ref().map(|(s, _)| serde_json::json!({
            "distance_m": s.distance_m,
            "duration_s": s.duration_s,
            "energy_used_j": s.energy_used_j,
        })),
    }))
}
