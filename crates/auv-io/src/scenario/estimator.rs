//! `[estimator]`: the outer loop's current estimators (`estimators`: `power`, the paper's
//! eq. 18-21; `thrust`; `dvl`), their rate and tuning, the change detector's thresholds, the
//! sensors' noise and seed, and whether the controller takes the estimate as feed-forward.

use super::{non_negative, positive};
use crate::InputError;
use auv_core::sim::closed_loop::SensorNoise;
use auv_core::sim::outer_loop::EstimatorSettings;
use serde::Deserialize;

/// The estimators' names in the file.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum EstimatorName {
    Power,
    Thrust,
    Dvl,
}

/// The estimators' settings, the sensors, and the feed-forward switch.
pub(crate) type EstimatorSpec = (EstimatorSettings, SensorNoise, bool);

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEstimator {
    estimators: Option<Vec<EstimatorName>>,
    rate_hz: Option<f64>,
    seed: Option<u64>,
    dvl: Option<bool>,
    feed_forward: Option<bool>,
    voltage_sigma_v: Option<f64>,
    current_sigma_a: Option<f64>,
    position_sigma_m: Option<f64>,
    velocity_sigma_mps: Option<f64>,
    dvl_sigma_mps: Option<f64>,
    process_noise_m2ps3: Option<f64>,
    /// In standard deviations of the innovation; `cusum_drift` is the earlier name.
    #[serde(alias = "cusum_drift")]
    cusum_drift_sigma: Option<f64>,
    /// In standard deviations of the innovation; `cusum_threshold` is the earlier name.
    #[serde(alias = "cusum_threshold")]
    cusum_threshold_sigma: Option<f64>,
}

pub(crate) fn parse_estimator(
    src: &str,
    raw: Option<&RawEstimator>,
) -> Result<EstimatorSpec, InputError> {
    let mut est = EstimatorSettings::default();
    let mut sen = SensorNoise::default();
    let Some(r) = raw else {
        return Ok((est, sen, true));
    };
    if let Some(list) = &r.estimators {
        if list.is_empty() {
            return Err(InputError::key(
                src,
                "estimator.estimators",
                "needs at least one of power, thrust, dvl",
            ));
        }
        est.use_power = false;
        est.use_thrust = false;
        est.use_dvl = false;
        for name in list {
            match name {
                EstimatorName::Power => est.use_power = true,
                EstimatorName::Thrust => est.use_thrust = true,
                EstimatorName::Dvl => est.use_dvl = true,
            }
        }
    }
    let pos = |v: Option<f64>, key: &str, d: f64| -> Result<f64, InputError> {
        v.map_or(Ok(d), |x| positive(src, &format!("estimator.{key}"), x))
    };
    let nonneg = |v: Option<f64>, key: &str, d: f64| -> Result<f64, InputError> {
        v.map_or(Ok(d), |x| non_negative(src, &format!("estimator.{key}"), x))
    };
    est.rate_hz = pos(r.rate_hz, "rate_hz", est.rate_hz)?;
    est.process_noise = pos(
        r.process_noise_m2ps3,
        "process_noise_m2ps3",
        est.process_noise,
    )?;
    est.cusum_drift_sigma = nonneg(
        r.cusum_drift_sigma,
        "cusum_drift_sigma",
        est.cusum_drift_sigma,
    )?;
    est.cusum_threshold_sigma = pos(
        r.cusum_threshold_sigma,
        "cusum_threshold_sigma",
        est.cusum_threshold_sigma,
    )?;
    sen.seed = r.seed.unwrap_or(sen.seed);
    sen.voltage_sigma_v = nonneg(r.voltage_sigma_v, "voltage_sigma_v", sen.voltage_sigma_v)?;
    sen.current_sigma_a = nonneg(r.current_sigma_a, "current_sigma_a", sen.current_sigma_a)?;
    sen.position_sigma_m = nonneg(r.position_sigma_m, "position_sigma_m", sen.position_sigma_m)?;
    sen.velocity_sigma_mps = nonneg(
        r.velocity_sigma_mps,
        "velocity_sigma_mps",
        sen.velocity_sigma_mps,
    )?;
    let dvl_sigma = nonneg(
        r.dvl_sigma_mps,
        "dvl_sigma_mps",
        sen.dvl_sigma_mps.unwrap_or(0.01),
    )?;
    sen.dvl_sigma_mps = r.dvl.unwrap_or(true).then_some(dvl_sigma);
    if sen.dvl_sigma_mps.is_none() && est.use_dvl && r.estimators.is_some() {
        return Err(InputError::key(
            src,
            "estimator.dvl",
            "the dvl estimator needs dvl = true",
        ));
    }
    est.use_dvl &= sen.dvl_sigma_mps.is_some();
    Ok((est, sen, r.feed_forward.unwrap_or(true)))
}
