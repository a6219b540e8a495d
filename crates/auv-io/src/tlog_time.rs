//! The time of a telemetry log, checked against the autopilot's own clock.
//!
//! A `.tlog` stamps each packet with the ground station's time (8 bytes, microseconds since
//! 1970) *outside* the packet, so no CRC covers it: a damaged byte, a clock the station's NTP
//! stepped, a log concatenated with another or written out of order all move it. Many packets
//! carry the autopilot's clock inside their payload, under the CRC (`time_boot_ms` of
//! GLOBAL_POSITION_INT, LOCAL_POSITION_NED, ATTITUDE, SYSTEM_TIME, SCALED_PRESSURE, ...). So:
//!
//! - **Retiming.** While the autopilot's clock runs on (a *boot session*: it never goes back by
//!   more than [`BACK_TOLERANCE_MS`]), the log's time minus the autopilot's is one offset, up to
//!   the link's latency. A packet whose offset is more than [`TOLERANCE_US`] from the session's
//!   median offset has a wrong log time: it is retimed to the median offset plus its autopilot
//!   time; when a tenth or more of a session's stamps are wrong (a clock that was zero, stuck
//!   or stepped), every packet of it is. A packet without a clock of its own takes the time of the clocked packet before it
//!   when its log time lies outside the times of the clocked packets around it (by more than
//!   the tolerance). An undamaged log is left exactly as it is.
//! - **Flights.** Where the (retimed) time of the vehicle's packets goes back by more than the
//!   tolerance, a new flight starts (a log concatenated with another; a second copy). A log
//!   whose time goes back more than [`MAX_FLIGHTS`] times, or whose packets of the chosen flight
//!   are too few, is out of order: refused by the caller, naming why.

use crate::tlog::{Log, MissionItem, Vehicle};
use crate::InputError;
use auv_core::telemetry::Sample;
use mavlink::dialects::ardupilotmega::MavMessage;

/// A log time this far (us) from what the autopilot's clock says is wrong (1 s: above a
/// radio link's usual latency; a damaged byte of the stamp's upper five is further off). A
/// retimed packet takes the autopilot's time, which is the better one anyway.
pub const TOLERANCE_US: i128 = 1_000_000;
/// The autopilot's clock going back by more than this (ms) starts a new boot session (the
/// packets of different streams arrive slightly out of their own order).
pub const BACK_TOLERANCE_MS: i64 = 2_000;
/// More flights than this in one log: its packets are out of order, not flights.
pub const MAX_FLIGHTS: usize = 20;

/// What the check found and did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TimeCheck {
    /// Packets whose log time was replaced by the autopilot's clock (or their neighbours').
    pub retimed: usize,
    /// The vehicle's flights: ranges of packet indices (into the log) where its time runs
    /// forward; one for an ordinary log.
    pub flights: Vec<std::ops::Range<usize>>,
}

/// The autopilot's clock in a message (ms since boot), for the messages that carry one.
pub fn boot_ms(m: &MavMessage) -> Option<u32> {
    Some(match m {
        MavMessage::GLOBAL_POSITION_INT(g) => g.time_boot_ms,
        MavMessage::LOCAL_POSITION_NED(l) => l.time_boot_ms,
        MavMessage::ATTITUDE(a) => a.time_boot_ms,
        MavMessage::ATTITUDE_QUATERNION(a) => a.time_boot_ms,
        MavMessage::SYSTEM_TIME(s) => s.time_boot_ms,
        MavMessage::SCALED_PRESSURE(s) => s.time_boot_ms,
        MavMessage::SCALED_PRESSURE2(s) => s.time_boot_ms,
        MavMessage::NAMED_VALUE_FLOAT(n) => n.time_boot_ms,
        MavMessage::RC_CHANNELS(r) => r.time_boot_ms,
        _ => return None,
    })
}

fn median(v: &mut [i128]) -> i128 {
    v.sort_unstable();
    v[v.len() / 2]
}

/// Retimes the packets of `log` by the autopilot's clocks (see the module's doc) and finds
/// the flights of the vehicle `system_id`.
pub fn check(log: &mut Log, system_id: u8) -> TimeCheck {
    let mut out = TimeCheck::default();
    let n = log.packets.len();
    let mut t: Vec<i128> = log.packets.iter().map(|p| p.time_us as i128).collect();
    let mut clocked = vec![false; n];
    // Each sender (system, component) has its own clock.
    let mut senders: Vec<(u8, u8)> = log
        .packets
        .iter()
        .map(|p| (p.system_id, p.component_id))
        .collect();
    senders.sort_unstable();
    senders.dedup();
    for (sys, comp) in senders {
        let idx: Vec<usize> = (0..n)
            .filter(|&i| log.packets[i].system_id == sys && log.packets[i].component_id == comp)
            .collect();
        let clock: Vec<(usize, i64)> = idx
            .iter()
            .filter_map(|&i| boot_ms(&log.packets[i].message).map(|b| (i, b as i64)))
            .collect();
        // Boot sessions: runs where the clock does not go back.
        let mut start = 0;
        while start < clock.len() {
            let mut end = start + 1;
            let mut top = clock[start].1;
            while end < clock.len() && clock[end].1 >= top - BACK_TOLERANCE_MS {
                top = top.max(clock[end].1);
                end += 1;
            }
            let session = &clock[start..end];
            let mut offsets: Vec<i128> = session
                .iter()
                .map(|&(i, b)| t[i] - b as i128 * 1000)
                .collect();
            let reference = median(&mut offsets);
            let off = |t: &[i128], i: usize, b: i64| (t[i] - (reference + b as i128 * 1000)).abs();
            // When a tenth or more of the session's stamps are off, none of them is
            // trusted (a clock that was zero, stuck or stepped): all take the autopilot's.
            let wrong = session
                .iter()
                .filter(|&&(i, b)| off(&t, i, b) > TOLERANCE_US)
                .count();
            let all = wrong * 10 >= session.len();
            for &(i, b) in session {
                clocked[i] = true;
                let expected = reference + b as i128 * 1000;
                if t[i] != expected && (all || off(&t, i, b) > TOLERANCE_US) {
                    t[i] = expected;
                    out.retimed += 1;
                }
            }
            start = end;
        }
        // Packets without a clock: between the clocked packets around them.
        let clocked_idx: Vec<usize> = idx.iter().copied().filter(|&i| clocked[i]).collect();
        if clocked_idx.is_empty() {
            continue;
        }
        let mut k = 0; // clocked_idx[k] is the first clocked packet after i
        for &i in &idx {
            while k < clocked_idx.len() && clocked_idx[k] < i {
                k += 1;
            }
            if clocked[i] {
                continue;
            }
            let before = k.checked_sub(1).map(|j| t[clocked_idx[j]]);
            let after = clocked_idx.get(k).map(|&j| t[j]);
            let lo = before.or(after).expect("a clocked packet") - TOLERANCE_US;
            let hi = after.or(before).expect("a clocked packet") + TOLERANCE_US;
            if t[i] < lo.min(hi) || t[i] > hi.max(lo) {
                t[i] = before.or(after).expect("a clocked packet");
                out.retimed += 1;
            }
        }
    }
    // Into u64 again, shifted only if a retimed time fell outside it (times are relative).
    let (lo, hi) = t
        .iter()
        .fold((i128::MAX, i128::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let shift = if lo < 0 {
        -lo
    } else if hi > u64::MAX as i128 {
        u64::MAX as i128 - hi
    } else {
        0
    };
    for (p, x) in log.packets.iter_mut().zip(&t) {
        p.time_us = (x + shift) as u64;
    }
    // Flights: where the vehicle's time goes back, by its clocked packets (the others were
    // only held between them).
    let mut flight_start = 0;
    let mut last: Option<u64> = None;
    for (i, p) in log.packets.iter().enumerate() {
        if p.system_id != system_id || !clocked[i] {
            continue;
        }
        if last.is_some_and(|l| (p.time_us as i128) < l as i128 - TOLERANCE_US) {
            out.flights.push(flight_start..i);
            flight_start = i;
            last = None;
        }
        last = Some(last.map_or(p.time_us, |l| l.max(p.time_us)));
    }
    out.flights.push(flight_start..n);
    out
}

/// One flight of a log, checked: what `log` and `govern --replay` read.
#[derive(Clone, Debug)]
pub struct Flight {
    /// The whole log as read (its packet and damage counts), retimed.
    pub log: Log,
    /// What the time check found.
    pub time: TimeCheck,
    /// The flight read (1-based, of `time.flights`).
    pub chosen: usize,
    /// Its samples (each checked against [`crate::limits::TELEMETRY`]).
    pub samples: Vec<Sample>,
    /// What they say of the vehicle, with what was rejected.
    pub vehicle: Vehicle,
    /// Its mission (the flight's download, else the whole log's last one).
    pub mission: Vec<MissionItem>,
}

/// Reads the telemetry log `bytes` (named `name`), checks its time (see the module's doc),
/// and reads one flight: `flight` (1-based), else the one with the most position reports. A
/// log with no position reports, whose time goes back more than [`MAX_FLIGHTS`] times, or
/// whose flight has fewer than two samples is refused, naming why.
pub fn read_flight(name: &str, bytes: &[u8], flight: Option<usize>) -> Result<Flight, InputError> {
    let mut log = crate::tlog::read_tlog(name, bytes)?;
    let no_positions = || {
        InputError::file(
            name,
            "no position reports (GLOBAL_POSITION_INT or LOCAL_POSITION_NED) from any vehicle",
        )
    };
    let is_position = crate::tlog::is_position;
    let system_id = log
        .packets
        .iter()
        .find(|p| is_position(&p.message))
        .ok_or_else(no_positions)?
        .system_id;
    let time = check(&mut log, system_id);
    let n = time.flights.len();
    if n > MAX_FLIGHTS {
        return Err(InputError::file(
            name,
            format!(
                "its time goes back {} times by more than 1 s, by the autopilot's clock too: the packets are out of order, not flights",
                n - 1
            ),
        ));
    }
    let positions = |r: &std::ops::Range<usize>| {
        log.packets[r.clone()]
            .iter()
            .filter(|p| p.system_id == system_id && is_position(&p.message))
            .count()
    };
    let chosen = match flight {
        Some(k) if k == 0 || k > n => {
            return Err(InputError::file(
                name,
                format!("--flight {k}: the log holds {n} flight(s) (1 to {n})"),
            ))
        }
        Some(k) => k,
        // The most position reports; the first of equals.
        None => {
            let mut best = 0;
            for (i, r) in time.flights.iter().enumerate() {
                if positions(r) > positions(&time.flights[best]) {
                    best = i;
                }
            }
            best + 1
        }
    };
    let part = Log {
        packets: log.packets[time.flights[chosen - 1].clone()].to_vec(),
        ..Log::default()
    };
    let (samples, vehicle) = crate::tlog::samples(&part).ok_or_else(no_positions)?;
    if samples.len() < 2 {
        return Err(InputError::file(
            name,
            format!(
                "flight {chosen} of {n} has {} sample(s) that pass the checks: nothing to read",
                samples.len()
            ),
        ));
    }
    let mut mission = crate::tlog::mission(&part, vehicle.system_id);
    if mission.is_empty() {
        mission = crate::tlog::mission(&log, vehicle.system_id);
    }
    Ok(Flight {
        log,
        time,
        chosen,
        samples,
        vehicle,
        mission,
    })
}

impl Flight {
    /// What the checks did, one line (empty when they found nothing): packets retimed, the
    /// flight read, samples rejected by check.
    pub fn checks_line(&self) -> String {
        let mut parts = Vec::new();
        if self.time.retimed > 0 {
            parts.push(format!(
                "{} packets retimed by the autopilot's clock (their log time was off by more than 1 s)",
                self.time.retimed
            ));
        }
        if self.time.flights.len() > 1 {
            parts.push(format!(
                "time goes back: flight {} of {} read (--flight K for another)",
                self.chosen,
                self.time.flights.len()
            ));
        }
        let r = self.vehicle.rejected;
        if r.total() > 0 {
            let each: Vec<String> = r
                .by_check()
                .iter()
                .filter(|(_, k)| *k > 0)
                .map(|(c, k)| format!("{c} {k}"))
                .collect();
            parts.push(format!(
                "rejected as beyond what a vehicle can do: {}",
                each.join(", ")
            ));
        }
        if parts.is_empty() {
            String::new()
        } else {
            format!("checks: {}\n", parts.join("; "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tlog::Packet;
    use mavlink::dialects::ardupilotmega::{ATTITUDE_DATA, HEARTBEAT_DATA};

    fn attitude(t_us: u64, boot_ms: u32) -> Packet {
        Packet {
            time_us: t_us,
            system_id: 1,
            component_id: 1,
            message: MavMessage::ATTITUDE(ATTITUDE_DATA {
                time_boot_ms: boot_ms,
                ..Default::default()
            }),
        }
    }

    fn heartbeat(t_us: u64) -> Packet {
        Packet {
            time_us: t_us,
            system_id: 1,
            component_id: 1,
            message: MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()),
        }
    }

    /// 100 s at 2 Hz, a heartbeat after every attitude; the log's clock 1.7e15 us, the
    /// autopilot's from 5 s, 30 ms of latency.
    fn clean() -> Log {
        let mut packets = Vec::new();
        for k in 0..200u64 {
            let t = 1_700_000_000_000_000 + k * 500_000 + 30_000;
            packets.push(attitude(t, 5000 + k as u32 * 500));
            packets.push(heartbeat(t + 1000));
        }
        Log {
            packets,
            ..Log::default()
        }
    }

    fn times(l: &Log) -> Vec<u64> {
        l.packets.iter().map(|p| p.time_us).collect()
    }

    #[test]
    fn a_clean_log_is_left_as_it_is() {
        let mut l = clean();
        let before = times(&l);
        let c = check(&mut l, 1);
        assert_eq!((c.retimed, c.flights.len()), (0, 1));
        assert_eq!(times(&l), before);
    }

    /// Damaged stamps (clocked and not), a jump back of an hour, all zero: the times come
    /// back to those of the clean log (up to one offset for the whole log, and for a packet
    /// without a clock the time of the clocked packet before it).
    #[test]
    fn damaged_stamps_are_retimed_by_the_autopilot_clock() {
        let reference = times(&clean());
        let mut l = clean();
        l.packets[40].time_us ^= 0xff << 32; // an attitude, by 18 hours
        l.packets[41].time_us ^= 0x3 << 24; // a heartbeat, by 50 s
        for p in &mut l.packets[300..] {
            p.time_us -= 3_600_000_000; // the station's clock stepped back an hour
        }
        let c = check(&mut l, 1);
        assert_eq!(c.flights.len(), 1);
        assert_eq!(c.retimed, 2 + 100);
        // The attitudes exactly; a heartbeat retimed takes the attitude's before it (1 ms).
        for (k, (a, b)) in times(&l).iter().zip(&reference).enumerate() {
            if k % 2 == 0 {
                assert_eq!(a, b, "attitude {k}");
            } else {
                assert!(a.abs_diff(*b) <= 1000, "heartbeat {k}: {a} against {b}");
            }
        }
        // Every stamp zero: the autopilot's clock alone, one offset for all.
        let mut l = clean();
        for p in &mut l.packets {
            p.time_us = 0;
        }
        check(&mut l, 1);
        let t = times(&l);
        let d0 = reference[0] as i128 - t[0] as i128;
        for (a, b) in reference.iter().zip(&t).step_by(2) {
            assert_eq!(*a as i128 - *b as i128, d0);
        }
        // Every stamp at the maximum: the same, shifted to fit.
        let mut l = clean();
        for p in &mut l.packets {
            p.time_us = u64::MAX;
        }
        check(&mut l, 1);
        let t = times(&l);
        assert_eq!(t[2] - t[0], 500_000);
        assert_eq!(t[398] - t[0], 199 * 500_000);
    }

    /// A log followed by a copy of itself is two flights; one written backwards is hundreds.
    #[test]
    fn time_going_back_splits_flights() {
        let mut l = clean();
        let copy = l.packets.clone();
        l.packets.extend(copy);
        let c = check(&mut l, 1);
        assert_eq!(c.flights, vec![0..400, 400..800]);
        let mut l = clean();
        l.packets.reverse();
        assert!(check(&mut l, 1).flights.len() > MAX_FLIGHTS);
    }
}
