//! `[ensemble]`: the members of an uncertain forecast, for `sweep`.
//!
//! - `members = [{ kind = "tidal", ... }, { kind = "grid", file = "m1.nc", ... }]`: each member a
//!   current table of any kind (a list of files, one per member, is members of kind `grid`);
//! - `members = "all"`: every member of the `[current]` grid file's member dimension (CF
//!   `standard_name = "realization"`, or named `member`, `realization`, `ensemble`, `number`);
//! - `perturb = { members = 20, std_mps = 0.05, length_m = 10000.0, time_s = 43200.0, seed = 1 }`:
//!   members made from the scenario's `[current]` by adding a seeded random field of that
//!   standard deviation (m/s, each horizontal component) and correlation length and time
//!   (`auv_core::current::perturbed`).
//!
//! `robust` says what `plan` picks a robust schedule by ([`auv_core::plan::robust`]):
//! `"reach_probability"` (the default: the probability of reaching the end with the reserve
//! intact, then the least mean energy), `{ range_quantile = 0.1 }` (the 10 % quantile of the
//! range, 0 < q < 1), or `"off"`.

use super::current::{parse_current, Context};
use super::positive;
use crate::InputError;
use auv_core::current::perturbed::{Perturbation, Perturbed};
use auv_core::plan::along::{CurrentKind, PathCurrent};
use auv_core::plan::path::Path;
use serde::Deserialize;
use std::sync::Arc;

/// One member: a label and its current.
#[derive(Clone, Debug)]
pub struct Member {
    /// `member 3`.
    pub label: String,
    /// The member's current along the path.
    pub current: PathCurrent,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPerturb {
    members: i64,
    std_mps: f64,
    length_m: f64,
    time_s: f64,
    seed: Option<i64>,
}

/// Most members an ensemble may have.
pub const MAX_MEMBERS: usize = 1000;

/// Reads `[ensemble]`: `members`, or `perturb` applied to `base` (the scenario's current).
pub(crate) fn parse_ensemble(
    mut t: toml::Table,
    ctx: &Context,
    base: &CurrentKind,
    base_table: Option<&toml::Table>,
    path: &Path,
) -> Result<Vec<Member>, InputError> {
    let src = ctx.src;
    let (members, perturb) = (t.remove("members"), t.remove("perturb"));
    t.remove("robust");
    if let Some(k) = t.keys().next() {
        return Err(InputError::key(
            src,
            format!("ensemble.{k}"),
            "unknown key: expected members, perturb or robust",
        ));
    }
    match (members, perturb) {
        (Some(_), Some(_)) => Err(InputError::key(
            src,
            "ensemble",
            "give members or perturb, not both",
        )),
        (None, None) => Err(InputError::key(
            src,
            "ensemble",
            "needs members (a list of current tables, or \"all\") or perturb",
        )),
        (Some(toml::Value::String(all)), None) if all == "all" => {
            // Every member of the [current] file's member dimension.
            let table = base_table
                .filter(|t| t.get("kind").and_then(|k| k.as_str()) == Some("grid"))
                .ok_or_else(|| {
                    InputError::key(
                        src,
                        "ensemble.members",
                        "\"all\" takes the members of the [current] grid file: [current] must be kind = \"grid\"",
                    )
                })?;
            let file = match table.get("file") {
                Some(toml::Value::String(f)) => f.clone(),
                Some(toml::Value::Array(a)) => a
                    .first()
                    .and_then(|v| v.as_str())
                    .unwrap_or_default()
                    .to_string(),
                _ => String::new(),
            };
            let part = super::current::grid::Part::named(ctx, &file);
            let n = crate::current_file::member_count(part.source())?.ok_or_else(|| {
                InputError::key(
                    src,
                    "ensemble.members",
                    format!("{} has no member dimension", part.display()),
                )
            })?;
            let current = Context {
                table: "current",
                ..*ctx
            };
            (0..n.min(MAX_MEMBERS))
                .map(|k| {
                    let mut tab = table.clone();
                    tab.insert("member".into(), toml::Value::Integer(k as i64));
                    let (kind, _) = parse_current(tab, &current)?;
                    Ok(Member {
                        label: format!("member {k}"),
                        current: PathCurrent::new(kind),
                    })
                })
                .collect()
        }
        (Some(toml::Value::Array(list)), None) => {
            if list.is_empty() || list.len() > MAX_MEMBERS {
                return Err(InputError::key(
                    src,
                    "ensemble.members",
                    format!("1 to {MAX_MEMBERS} members, got {}", list.len()),
                ));
            }
            list.into_iter()
                .enumerate()
                .map(|(i, v)| {
                    let key = format!("ensemble.members[{i}]");
                    let toml::Value::Table(tab) = v else {
                        return Err(InputError::key(src, &key, "expected a current table"));
                    };
                    let c = Context {
                        table: &key,
                        ..*ctx
                    };
                    let (kind, _) = parse_current(tab, &c)?;
                    Ok(Member {
                        label: format!("member {i}"),
                        current: PathCurrent::new(kind),
                    })
                })
                .collect()
        }
        (Some(_), None) => Err(InputError::key(
            src,
            "ensemble.members",
            "expected a list of current tables",
        )),
        (None, Some(v)) => {
            let p: RawPerturb = v.try_into().map_err(|e: toml::de::Error| {
                InputError::key(src, "ensemble.perturb", e.message().to_string())
            })?;
            let n = usize::try_from(p.members)
                .ok()
                .filter(|n| (1..=MAX_MEMBERS).contains(n))
                .ok_or_else(|| {
                    InputError::key(
                        src,
                        "ensemble.perturb.members",
                        format!("1 to {MAX_MEMBERS}, got {}", p.members),
                    )
                })?;
            let std = super::non_negative(src, "ensemble.perturb.std_mps", p.std_mps)?;
            if std > 2.0 {
                return Err(InputError::key(
                    src,
                    "ensemble.perturb.std_mps",
                    format!("{std} m/s: a forecast's error is not larger than 2 m/s"),
                ));
            }
            let pert = Perturbation {
                std_mps: std,
                length_m: positive(src, "ensemble.perturb.length_m", p.length_m)?,
                time_s: positive(src, "ensemble.perturb.time_s", p.time_s)?,
                seed: u64::try_from(p.seed.unwrap_or(0))
                    .map_err(|_| InputError::key(src, "ensemble.perturb.seed", "must be >= 0"))?,
            };
            let base_field = PathCurrent::new(base.clone()).field(path);
            Ok((0..n)
                .map(|m| Member {
                    label: format!("member {m}"),
                    current: PathCurrent::new(CurrentKind::Field(Arc::new(Perturbed::new(
                        base_field.clone(),
                        &pert,
                        m as u64,
                    )))),
                })
                .collect())
        }
    }
}

/// Reads `[ensemble] robust` (see the module's documentation): `None` for `"off"`.
pub(crate) fn parse_robust(
    src: &str,
    t: &toml::Table,
) -> Result<Option<auv_core::plan::robust::Statistic>, InputError> {
    use auv_core::plan::robust::Statistic;
    let key = "ensemble.robust";
    let expected = "expected \"reach_probability\", { range_quantile = 0.1 } or \"off\"";
    match t.get("robust") {
        None => Ok(Some(Statistic::ReachProbability)),
        Some(toml::Value::String(s)) => match s.as_str() {
            "reach_probability" => Ok(Some(Statistic::ReachProbability)),
            "off" => Ok(None),
            other => Err(InputError::key(
                src,
                key,
                format!("unknown `{other}`: {expected}"),
            )),
        },
        Some(toml::Value::Table(q)) => {
            let v = match (q.get("range_quantile"), q.len()) {
                (Some(v), 1) => v,
                _ => return Err(InputError::key(src, key, expected)),
            };
            let k = "ensemble.robust.range_quantile";
            let q = crate::toml_util::number(src, k, v.clone())?;
            if !(q > 0.0 && q < 1.0) {
                return Err(InputError::key(
                    src,
                    k,
                    format!("a quantile between 0 and 1 (exclusive), got {q}"),
                ));
            }
            Ok(Some(Statistic::RangeQuantile(q)))
        }
        Some(_) => Err(InputError::key(src, key, expected)),
    }
}
