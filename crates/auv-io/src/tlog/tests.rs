//! The telemetry reader on messages built here: VFR_HUD's airspeed, a position at (0, 0), a
//! DVL's bottom track.

use super::*;
use mavlink::dialects::ardupilotmega::{
    ATTITUDE_DATA, GLOBAL_POSITION_INT_DATA, VISION_POSITION_DELTA_DATA,
};

fn position(ms: u32) -> MavMessage {
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: ms,
        lat: 360_000_000,
        lon: -1_220_000_000,
        vx: 50,
        vy: 0,
        hdg: u16::MAX,
        ..Default::default()
    })
}

fn delta(forward_m: f32, right_m: f32, confidence: f32) -> MavMessage {
    MavMessage::VISION_POSITION_DELTA(VISION_POSITION_DELTA_DATA {
        time_delta_usec: 500_000,
        position_delta: [forward_m, right_m, 0.0],
        confidence,
        ..Default::default()
    })
}

/// VFR_HUD `airspeed` is not a speed through the water (ArduSub's is its AHRS estimate,
/// equal to the speed over the ground): a sample never takes it as one, however plausible.
#[test]
fn the_hud_airspeed_is_not_a_water_speed() {
    let mut t = SampleAssembler::default();
    for (k, airspeed) in [0.5f32, 1.0, 0.0].into_iter().enumerate() {
        t.update(
            k as f64,
            &MavMessage::VFR_HUD(mavlink::dialects::ardupilotmega::VFR_HUD_DATA {
                airspeed,
                groundspeed: airspeed,
                ..Default::default()
            }),
        );
        let s = t
            .update(k as f64 + 0.5, &position(1000 * k as u32 + 500))
            .expect("a sample per position");
        assert_eq!(s.water_speed_mps, None, "airspeed {airspeed}");
    }
}

/// The motor configuration from PARAM_VALUE: none until the frame and the eight
/// directions are heard; servo functions and reversal default to ArduSub's.
#[test]
fn motor_parameters_are_heard_by_name() {
    let param = |name: &str, value: f32| {
        MavMessage::PARAM_VALUE(mavlink::dialects::ardupilotmega::PARAM_VALUE_DATA {
            param_value: value,
            param_id: name.into(),
            ..Default::default()
        })
    };
    let mut t = SampleAssembler::default();
    assert_eq!(t.missing_motor_params().len(), 25);
    t.update(0.0, &param("FRAME_CONFIG", 2.0));
    t.update(0.0, &param("SERVO3_REVERSED", 1.0));
    t.update(0.0, &param("MOT_9_DIRECTION", -1.0)); // not one of the eight
    for n in 1..=7 {
        t.update(0.0, &param(&format!("MOT_{n}_DIRECTION"), -1.0));
    }
    assert_eq!(t.motor_params(), None);
    t.update(0.0, &param("MOT_8_DIRECTION", 1.0));
    let p = t.motor_params().unwrap();
    assert_eq!(p.frame, 2);
    assert_eq!(p.direction, [-1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, 1.0]);
    assert_eq!(p.servo_function, std::array::from_fn(|k| 33 + k as u16));
    assert_eq!(p.servo_reversed, std::array::from_fn(|k| k == 2));
    let missing = t.missing_motor_params();
    assert_eq!(missing.len(), 15);
    assert!(missing.contains(&"SERVO1_FUNCTION") && !missing.contains(&"SERVO3_REVERSED"));
}

/// ArduSub without a position source reports GLOBAL_POSITION_INT at (0, 0): a sample
/// without a position (its power still counts), and no plane there; local positions, when
/// the vehicle sends them, make the samples instead.
#[test]
fn a_position_at_zero_zero_is_no_fix() {
    let no_fix = MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: 100,
        hdg: u16::MAX,
        ..Default::default()
    });
    let mut t = SampleAssembler::default();
    let s = t.update(0.1, &no_fix).unwrap();
    assert_eq!((s.position_ned_m, s.velocity_ned_mps), (None, None));
    assert_eq!(t.plane(), None);
    // A fix later: positions from it.
    let s = t.update(0.2, &position(200)).unwrap();
    assert_eq!(s.position_ned_m, Some([0.0, 0.0]));
    // With local positions driving the samples, a global report without a fix makes none.
    let mut t = SampleAssembler::default();
    let local =
        MavMessage::LOCAL_POSITION_NED(mavlink::dialects::ardupilotmega::LOCAL_POSITION_NED_DATA {
            x: 3.0,
            y: 4.0,
            ..Default::default()
        });
    assert_eq!(
        t.update(0.1, &local).unwrap().position_ned_m,
        Some([3.0, 4.0])
    );
    assert!(t.update(0.2, &no_fix).is_none());
}

/// A DVL's body-frame position change over its time, rotated by the attitude, is the
/// sample's velocity over ground; one below 50 % confidence, or older than 2 s, is not.
#[test]
fn a_dvl_bottom_track_is_the_velocity_over_ground() {
    let mut t = SampleAssembler::default();
    let yaw = std::f32::consts::FRAC_PI_2; // heading east
    t.update(
        0.0,
        &MavMessage::ATTITUDE(ATTITUDE_DATA {
            yaw,
            ..Default::default()
        }),
    );
    // 0.5 m forward and 0.1 m to the right in 0.5 s: 1 m/s east, 0.2 m/s south.
    t.update(0.1, &delta(0.5, 0.1, 100.0));
    let s = t.update(0.2, &position(200)).unwrap();
    let v = s.dvl_velocity_ned_mps.unwrap();
    assert!(
        (v[0] + 0.2).abs() < 1e-6 && (v[1] - 1.0).abs() < 1e-6,
        "{v:?}"
    );
    assert_eq!(s.ground_velocity_ned_mps(), Some(v));
    assert_eq!(s.velocity_ned_mps, Some([0.5, 0.0]));
    // No bottom lock: the last good one until it is 2 s old, then none.
    t.update(0.3, &delta(9.0, 9.0, 0.0));
    let s = t.update(1.5, &position(1500)).unwrap();
    assert_eq!(s.dvl_velocity_ned_mps, Some(v));
    let s = t.update(2.5, &position(2500)).unwrap();
    assert_eq!(s.dvl_velocity_ned_mps, None);
    assert_eq!(s.ground_velocity_ned_mps(), Some([0.5, 0.0]));
}
