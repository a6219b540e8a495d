//! The bounds a telemetry sample is checked against as it is read ([`crate::limits::TELEMETRY`]):
//! what is rejected, counted by check, and the checks of single readings the tracker
//! ([`crate::tlog::SampleAssembler`]) makes.

use crate::limits::{TELEMETRY_CURRENT_A, TELEMETRY_MAX_SPEED_MPS, TELEMETRY_VOLTAGE_V};

/// Samples (or their fields) rejected for being outside what a vehicle can do
/// ([`crate::limits::TELEMETRY`]), by check.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rejected {
    /// A latitude, longitude or local position out of range: no sample.
    pub position: usize,
    /// A fix farther from the last than the vehicle can go: no sample.
    pub position_jump: usize,
    /// A velocity over ground out of range: none in the sample.
    pub velocity: usize,
    /// A roll, pitch or heading not finite or beyond 2 pi: the last one kept.
    pub attitude: usize,
    /// A battery voltage out of range: that message's battery figures unused.
    pub voltage: usize,
    /// A battery current out of range: that message's battery figures unused.
    pub current: usize,
    /// An energy count negative, rising too fast or falling unconfirmed: unused.
    pub energy_count: usize,
    /// A DVL velocity not finite or beyond the speed bound: unused.
    pub dvl: usize,
    /// A mission item beyond the mission (MISSION_CURRENT): the last one kept.
    pub mission_seq: usize,
}

impl Rejected {
    /// Each check's name (as in [`crate::limits::TELEMETRY`]) and its count.
    pub fn by_check(&self) -> [(&'static str, usize); 9] {
        [
            ("position", self.position),
            ("position_jump", self.position_jump),
            ("velocity", self.velocity),
            ("attitude", self.attitude),
            ("voltage", self.voltage),
            ("current", self.current),
            ("energy_count", self.energy_count),
            ("dvl", self.dvl),
            ("mission_seq", self.mission_seq),
        ]
    }

    /// The checks that rejected something and how many, by name (`rejected` in the JSON of
    /// `log` and `govern`).
    pub fn nonzero(&self) -> std::collections::BTreeMap<&'static str, usize> {
        self.by_check()
            .into_iter()
            .filter(|(_, n)| *n > 0)
            .collect()
    }

    /// All rejections.
    pub fn total(&self) -> usize {
        self.by_check().iter().map(|(_, n)| n).sum()
    }
}

pub(crate) fn within(x: f64, (lo, hi): (f64, f64)) -> bool {
    x >= lo && x <= hi
}

/// A velocity `(north, east)` within the speed bound.
pub(crate) fn speed_ok(v: [f64; 2]) -> bool {
    v.iter()
        .all(|x| x.is_finite() && x.abs() <= TELEMETRY_MAX_SPEED_MPS)
}

/// A battery's voltage (mV) and current (cA) as MAVLink sends them: `Ok(Some((V, A)))` to use,
/// `Ok(None)` when not sent (or a negative current, not a draw), `Err(())` out of bounds,
/// counted in `rejected`.
pub(crate) fn battery_reading(mv: u16, ca: i16, rejected: &mut Rejected) -> Option<(f64, f64)> {
    if mv == u16::MAX || ca == -1 {
        return None;
    }
    // A reading at its type's limit is a saturated (or damaged) sensor, not a measurement.
    if ca == i16::MAX || ca == i16::MIN || mv == u16::MAX - 1 {
        rejected.current += 1;
        return None;
    }
    let (v, a) = (mv as f64 * 1e-3, ca as f64 * 1e-2);
    if !within(v, TELEMETRY_VOLTAGE_V) {
        rejected.voltage += 1;
        return None;
    }
    if !within(a, TELEMETRY_CURRENT_A) {
        rejected.current += 1;
        return None;
    }
    (a >= 0.0).then_some((v, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Battery readings: the "not sent" values are no reading and no rejection; out of range
    /// and saturated values are rejections; a small negative current is no draw.
    #[test]
    fn battery_readings_are_bounded() {
        let mut r = Rejected::default();
        assert_eq!(battery_reading(16_000, 250, &mut r), Some((16.0, 2.5)));
        assert_eq!(battery_reading(u16::MAX, 250, &mut r), None);
        assert_eq!(battery_reading(16_000, -1, &mut r), None);
        assert_eq!(r, Rejected::default());
        assert_eq!(battery_reading(16_000, -5, &mut r), None);
        assert_eq!(r.total(), 0);
        assert_eq!(battery_reading(0, 250, &mut r), None);
        assert_eq!(r.voltage, 1);
        assert_eq!(battery_reading(16_000, i16::MAX, &mut r), None);
        assert_eq!(battery_reading(16_000, -2000, &mut r), None);
        assert_eq!(r.current, 2);
        assert!(speed_ok([19.9, -19.9]) && !speed_ok([20.1, 0.0]) && !speed_ok([f64::NAN, 0.0]));
    }

    use crate::tlog::SampleAssembler;
    use mavlink::dialects::ardupilotmega::{
        MavMessage, BATTERY_STATUS_DATA, GLOBAL_POSITION_INT_DATA,
    };

    fn fix(lat_deg: f64) -> MavMessage {
        MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            lat: (lat_deg * 1e7) as i32,
            lon: -1_220_000_000,
            hdg: u16::MAX,
            ..Default::default()
        })
    }

    fn count(hj: i32) -> MavMessage {
        MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
            energy_consumed: hj,
            current_consumed: -1,
            voltages: [u16::MAX; 10],
            current_battery: -1,
            ..Default::default()
        })
    }

    /// A fix 1000 km off is rejected; five in a row that agree are a new place (a reset).
    #[test]
    fn a_position_jump_is_rejected_until_it_is_confirmed() {
        let mut t = SampleAssembler::default();
        assert!(t.update(0.0, &fix(36.0)).is_some());
        assert!(t.update(1.0, &fix(45.0)).is_none());
        assert!(t.update(2.0, &fix(36.00001)).is_some());
        assert!(t.update(3.0, &fix(214.0)).is_none());
        assert_eq!((t.rejected().position_jump, t.rejected().position), (1, 1));
        for k in 0..4 {
            assert!(t.update(4.0 + k as f64, &fix(36.5)).is_none(), "{k}");
        }
        assert!(t.update(8.0, &fix(36.5)).is_some());
        assert_eq!(t.rejected().position_jump, 5);
    }

    /// The energy count: one that jumps faster than 100 kW or falls once is rejected; one
    /// that falls and carries on from there is a restart (a reboot), added to what came before.
    #[test]
    fn energy_counts_are_checked_and_restarts_confirmed() {
        let mut t = SampleAssembler::default();
        let consumed = |t: &mut SampleAssembler, s: f64, hj: i32| {
            t.update(s, &count(hj));
            t.update(s, &fix(36.0)).and_then(|x| x.consumed_j)
        };
        assert_eq!(consumed(&mut t, 0.0, 100), Some(10_000.0));
        assert_eq!(consumed(&mut t, 1.0, 2_000_000_000), Some(10_000.0));
        assert_eq!(consumed(&mut t, 2.0, 0), Some(10_000.0));
        assert_eq!(consumed(&mut t, 3.0, 101), Some(10_100.0));
        assert_eq!(t.rejected().energy_count, 2);
        // A reboot: the count starts again and carries on.
        assert_eq!(consumed(&mut t, 4.0, 1), Some(10_100.0));
        assert_eq!(consumed(&mut t, 5.0, 2), Some(10_300.0));
        assert_eq!(t.rejected().energy_count, 3);
    }
}
