//! Gridded current files: NetCDF (NetCDF-4/HDF5 and classic, read by the pure-Rust
//! `netcdf-reader`) following the CF conventions, and the CSV layout of MBARI's LRAUV
//! simulator. The velocity is found by `standard_name` (`eastward_sea_water_velocity`, ...)
//! or by the common names (HYCOM `water_u`/`water_v`, Copernicus Marine `uo`/`vo`, `u`/`v`);
//! `scale_factor`/`add_offset` are applied and `_FillValue`/`missing_value` become the land
//! mask; CF time units (`hours since 2000-01-01 00:00:00`) on the standard, proleptic
//! Gregorian, Julian, 365-day, 366-day and 360-day calendars; longitudes 0..360 or -180..180;
//! depth positive down or altitude positive up; axes in any order and either direction. Only
//! the part of the file the mission needs (its area and time window) is read.

use crate::InputError;
use auv_core::current::grid::{Axis, GridCurrent, LocalTangentPlane};
use netcdf_reader::{NcFile, NcSliceInfo, NcSliceInfoElem};
use std::path::Path;

/// Where a current file's bytes are: a file on disk, or a NetCDF image in memory (a dataset
/// handed over by a program without writing a file, as the Python package's
/// `GridCurrent.from_xarray` does). Both are read by the same code.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// A file (NetCDF, or an LRAUV CSV by its `.csv` extension).
    File(&'a Path),
    /// A NetCDF file's bytes, and the name errors call it by.
    Memory {
        /// What errors call it (for example `<xarray dataset 1>`).
        name: &'a str,
        /// The bytes of a NetCDF file (classic or NetCDF-4).
        bytes: &'a [u8],
    },
}

impl<'a> From<&'a Path> for Source<'a> {
    fn from(p: &'a Path) -> Self {
        Self::File(p)
    }
}

impl Source<'_> {
    /// The name errors give.
    pub fn name(&self) -> String {
        match self {
            Self::File(p) => p.display().to_string(),
            Self::Memory { name, .. } => name.to_string(),
        }
    }

    /// An LRAUV CSV file (by its extension).
    pub fn is_csv(&self) -> bool {
        match self {
            Self::File(p) => p.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")),
            Self::Memory { .. } => false,
        }
    }

    /// Opens it as NetCDF.
    pub fn open(&self) -> Result<NcFile, InputError> {
        match self {
            Self::File(p) => NcFile::open(p),
            Self::Memory { bytes, .. } => NcFile::from_bytes(bytes),
        }
        .map_err(|e| err(&self.name(), format!("cannot read as NetCDF: {e}")))
    }
}

/// What a current file holds, for `current-info` and error messages.
#[derive(Clone, Debug, PartialEq)]
pub struct GridInfo {
    /// `NetCDF-4`, `NetCDF classic` or `LRAUV CSV`.
    pub format: String,
    /// The velocity variables used (east, north, optional up).
    pub variables: Vec<String>,
    /// Latitude range (deg) and number of points.
    pub lat: (f64, f64, usize),
    /// Longitude range (deg) and number of points.
    pub lon: (f64, f64, usize),
    /// Depth range (m, positive down) and number of levels.
    pub depth: (f64, f64, usize),
    /// Time range (s relative to the reference time) and number of times.
    pub time: (f64, f64, usize),
    /// The time units as written (or `none`).
    pub time_units: String,
    /// The calendar.
    pub calendar: String,
    /// Fraction of masked values.
    pub masked_fraction: f64,
    /// Whether the file has a time axis (a file without one holds a steady field).
    pub time_in_file: bool,
    /// Whether the file has a depth axis (a file without one holds a depth-independent field).
    pub depth_in_file: bool,
    /// What kind of grid, when it is not a regular latitude/longitude one (curvilinear, ROMS).
    pub grid: Option<String>,
    /// Ensemble members in the file (1 without a member dimension).
    pub members: usize,
}

/// The part of a file a mission needs: an area (deg) and a time window (s after the mission
/// start), each with some margin added by the reader.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Latitude range (deg).
    pub lat: (f64, f64),
    /// Longitude range (deg, -180..180).
    pub lon: (f64, f64),
    /// Mission time range (s).
    pub time: (f64, f64),
}

impl Window {
    /// Margin around the points (deg).
    pub const MARGIN_DEG: f64 = 0.05;

    /// The area around the geographic points `geo` (latitude, longitude in deg), with a margin
    /// of [`Self::MARGIN_DEG`], over the mission times `time` (s).
    pub fn around(geo: impl IntoIterator<Item = (f64, f64)>, time: (f64, f64)) -> Self {
        let (mut la0, mut la1, mut lo0, mut lo1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (la, lo) in geo {
            la0 = la0.min(la);
            la1 = la1.max(la);
            lo0 = lo0.min(lo);
            lo1 = lo1.max(lo);
        }
        let m = Self::MARGIN_DEG;
        Self {
            lat: (la0 - m, la1 + m),
            lon: (lo0 - m, lo1 + m),
            time,
        }
    }
}

pub(crate) fn err(file: &str, reason: impl Into<String>) -> InputError {
    InputError::file(file, reason)
}

/// A date and time (UTC) parsed from ISO 8601 or CF (`2026-01-01T00:00:00Z`,
/// `2000-01-01 00:00:00`, `1950-01-01`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DateTime {
    /// Year.
    pub year: i64,
    /// Month 1-12.
    pub month: i64,
    /// Day 1-31.
    pub day: i64,
    /// Seconds into the day.
    pub seconds: f64,
}

impl DateTime {
    /// Seconds since 1970-01-01T00:00:00Z (Gregorian calendar), if the date exists.
    pub fn unix_seconds(&self) -> Option<f64> {
        Some(self.midnight_utc()?.as_second() as f64 + self.seconds)
    }

    /// The start of this date, UTC (Gregorian calendar), if the date exists.
    fn midnight_utc(&self) -> Option<jiff::Timestamp> {
        let date = jiff::civil::Date::new(
            i16::try_from(self.year).ok()?,
            i8::try_from(self.month).ok()?,
            i8::try_from(self.day).ok()?,
        )
        .ok()?;
        Some(date.to_zoned(jiff::tz::TimeZone::UTC).ok()?.timestamp())
    }

    /// The ISO 8601 form (UTC, to the second) of `seconds` after this time, on the Gregorian
    /// calendar (`standard`, `gregorian`, `proleptic_gregorian`); `None` on another calendar
    /// (a 360-day date has no ISO form) or out of range.
    ///
    /// ```
    /// use auv_io::current_file::DateTime;
    /// let t = DateTime::parse("2000-01-01").unwrap();
    /// assert_eq!(t.iso_after(90000.0, "standard").as_deref(), Some("2000-01-02T01:00:00Z"));
    /// assert_eq!(t.iso_after(0.0, "360_day"), None);
    /// ```
    pub fn iso_after(&self, seconds: f64, calendar: &str) -> Option<String> {
        if !["standard", "gregorian", "proleptic_gregorian"].contains(&calendar) {
            return None;
        }
        let base = self.midnight_utc()?;
        let total = (self.seconds + seconds).round();
        if !total.is_finite() || total.abs() > 1e12 {
            return None;
        }
        let t = base
            .checked_add(jiff::SignedDuration::from_secs(total as i64))
            .ok()?;
        Some(t.strftime("%Y-%m-%dT%H:%M:%SZ").to_string())
    }

    /// Parses a mission time as a user writes it, strictly, with a date library (`jiff`):
    /// RFC 3339 / ISO 8601 with an offset (`2026-01-01T00:00:00Z`, `...+02:00`) or a civil
    /// date and time taken as UTC (`2026-01-01T00:00:00`, `2026-01-01`). The day must exist
    /// in the Gregorian calendar and the time of day must be one (`2000-02-30`, `25:61` are
    /// refused). The error says why.
    ///
    /// ```
    /// use auv_io::current_file::DateTime;
    /// let t = DateTime::parse_mission("2026-01-01T02:30:00+02:00").unwrap();
    /// assert_eq!((t.year, t.month, t.day, t.seconds), (2026, 1, 1, 1800.0));
    /// assert!(DateTime::parse_mission("2000-02-30T00:00:00Z").is_err());
    /// assert!(DateTime::parse_mission("2026-01-01T25:61:00Z").is_err());
    /// assert!(DateTime::parse_mission("2026-01-01T00:00:00+25:00").is_err());
    /// ```
    pub fn parse_mission(s: &str) -> Result<Self, String> {
        let s = s.trim();
        let ts: jiff::Timestamp = match s.parse::<jiff::Timestamp>() {
            Ok(t) => {
                rfc3339_offset(s)?;
                t
            }
            Err(with_offset) => match s.parse::<jiff::civil::DateTime>() {
                Ok(dt) => dt
                    .to_zoned(jiff::tz::TimeZone::UTC)
                    .map_err(|e| e.to_string())?
                    .timestamp(),
                Err(_) => match s.parse::<jiff::civil::Date>() {
                    Ok(d) => d
                        .to_zoned(jiff::tz::TimeZone::UTC)
                        .map_err(|e| e.to_string())?
                        .timestamp(),
                    Err(_) => return Err(with_offset.to_string()),
                },
            },
        };
        let z = ts.to_zoned(jiff::tz::TimeZone::UTC);
        Ok(Self {
            year: i64::from(z.year()),
            month: i64::from(z.month()),
            day: i64::from(z.day()),
            seconds: f64::from(z.hour()) * 3600.0
                + f64::from(z.minute()) * 60.0
                + f64::from(z.second())
                + f64::from(z.subsec_nanosecond()) * 1e-9,
        })
    }

    /// Parses `YYYY-MM-DD[(T| )hh:mm[:ss[.f]]][Z|+hh:mm|-hh:mm| GMT| UTC]`, the reference date
    /// of CF time units, in any calendar (the day of month is checked against the file's calendar
    /// when it is used): hours 0-23, minutes 0-59, seconds 0-60 (a leap second).
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.trim();
        // A zone named after the time (`... 00:00:00 GMT`, as some ROMS files write it).
        let s = ["GMT", "UTC"]
            .iter()
            .find_map(|z| s.strip_suffix(z))
            .map_or(s, str::trim_end);
        let (date, rest) = match s.find(['T', ' ']) {
            Some(i) => (&s[..i], s[i + 1..].trim()),
            None => (s, ""),
        };
        let mut d = date.split('-');
        let year: i64 = d.next()?.parse().ok()?;
        let month: i64 = d.next()?.parse().ok()?;
        let day: i64 = d.next()?.parse().ok()?;
        if d.next().is_some() || !(1..=12).contains(&month) || !(1..=31).contains(&day) {
            return None;
        }
        let mut seconds = 0.0;
        if !rest.is_empty() {
            let (time, offset) = match rest.find(['Z', '+']).or_else(|| rest.rfind('-')) {
                Some(i) => (&rest[..i], &rest[i..]),
                None => (rest, ""),
            };
            let mut t = time.trim().split(':');
            let h: u32 = t.next()?.trim().parse().ok()?;
            let m: u32 = t.next().unwrap_or("0").trim().parse().ok()?;
            let sec: f64 = t.next().unwrap_or("0").trim().parse().ok()?;
            if h > 23 || m > 59 || !(0.0..61.0).contains(&sec) || t.next().is_some() {
                return None;
            }
            seconds = f64::from(h) * 3600.0 + f64::from(m) * 60.0 + sec;
            let off = offset.trim();
            if !off.is_empty() && off != "Z" && off != "UTC" {
                let sign = if off.starts_with('-') { -1.0 } else { 1.0 };
                let mut o = off[1..].split(':');
                let oh: f64 = o.next()?.parse().ok()?;
                let om: f64 = o.next().unwrap_or("0").parse().ok()?;
                seconds -= sign * (oh * 3600.0 + om * 60.0);
            }
        }
        Some(Self {
            year,
            month,
            day,
            seconds,
        })
    }

    /// Days since 0000-03-01-ish in `calendar` (only differences matter).
    fn days(&self, calendar: &str) -> Option<i64> {
        let (y, m, d) = (self.year, self.month, self.day);
        const CUM: [i64; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
        const LEN: [i64; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
        // The day must exist in the calendar.
        let leap = match calendar {
            "standard" | "gregorian" | "proleptic_gregorian" | "" => {
                (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
            }
            "julian" => y % 4 == 0,
            "all_leap" | "366_day" => true,
            _ => false,
        };
        let month_len = if calendar == "360_day" {
            30
        } else {
            LEN[(m - 1) as usize] + i64::from(m == 2 && leap)
        };
        if d > month_len {
            return None;
        }
        match calendar {
            "standard" | "gregorian" | "proleptic_gregorian" | "" => {
                let y2 = if m <= 2 { y - 1 } else { y };
                let era = y2.div_euclid(400);
                let yoe = y2 - era * 400;
                let mp = (m + 9) % 12;
                let doy = (153 * mp + 2) / 5 + d - 1;
                let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
                Some(era * 146_097 + doe)
            }
            "julian" => {
                let y2 = if m <= 2 { y - 1 } else { y };
                let mp = (m + 9) % 12;
                Some(365 * y2 + y2.div_euclid(4) + (153 * mp + 2) / 5 + d - 1)
            }
            "noleap" | "365_day" => Some(365 * y + CUM[(m - 1) as usize] + d - 1),
            "all_leap" | "366_day" => {
                Some(366 * y + CUM[(m - 1) as usize] + i64::from(m > 2) + d - 1)
            }
            "360_day" => Some(360 * y + 30 * (m - 1) + d - 1),
            _ => None,
        }
    }

    /// The date `n` days after 0000-03-01-ish in `calendar`: the inverse of [`Self::days`].
    fn from_days(n: i64, calendar: &str) -> Option<(i64, i64, i64)> {
        const CUM: [i64; 13] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334, 365];
        // From a day of a year counted from March 1 (`doy`) and that year (`y2`).
        let march = |y2: i64, doy: i64| {
            let mp = (5 * doy + 2) / 153;
            let d = doy - (153 * mp + 2) / 5 + 1;
            let m = if mp < 10 { mp + 3 } else { mp - 9 };
            (y2 + i64::from(m <= 2), m, d)
        };
        let in_year = |r: i64, leap: bool| {
            let cum = |m: usize| CUM[m] + i64::from(leap && m >= 2);
            let m = (1..=12).find(|&m| r < cum(m)).unwrap_or(12);
            (m as i64, r - cum(m - 1) + 1)
        };
        match calendar {
            "standard" | "gregorian" | "proleptic_gregorian" | "" => {
                let era = n.div_euclid(146_097);
                let doe = n - era * 146_097;
                let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
                let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
                Some(march(yoe + era * 400, doy))
            }
            "julian" => {
                let y2 = (4 * n + 3).div_euclid(1461);
                Some(march(y2, n - (365 * y2 + y2.div_euclid(4))))
            }
            "noleap" | "365_day" => {
                let (m, d) = in_year(n.rem_euclid(365), false);
                Some((n.div_euclid(365), m, d))
            }
            "all_leap" | "366_day" => {
                let (m, d) = in_year(n.rem_euclid(366), true);
                Some((n.div_euclid(366), m, d))
            }
            "360_day" => {
                let r = n.rem_euclid(360);
                Some((n.div_euclid(360), r / 30 + 1, r % 30 + 1))
            }
            _ => None,
        }
    }

    /// The date and time `seconds` after this one in the file's `calendar`, to the second, in
    /// ISO 8601's form: `2000-01-02T01:00:00Z` on the Gregorian calendars, and on the others
    /// the same form with the calendar named (`2000-02-30T00:00:00 (360_day)`), since such a
    /// date has no place on a real clock.
    ///
    /// ```
    /// use auv_io::current_file::DateTime;
    /// let t = DateTime::parse("2000-02-29").unwrap();
    /// assert_eq!(t.date_after(86400.0, "360_day").as_deref(), Some("2000-02-30T00:00:00 (360_day)"));
    /// assert_eq!(t.date_after(86400.0, "standard").as_deref(), Some("2000-03-01T00:00:00Z"));
    /// ```
    pub fn date_after(&self, seconds: f64, calendar: &str) -> Option<String> {
        let total = (self.seconds + seconds).round();
        if !total.is_finite() || total.abs() > 1e13 {
            return None;
        }
        let total = total as i64;
        let (shift, sod) = (total.div_euclid(86400), total.rem_euclid(86400));
        let (y, m, d) = Self::from_days(self.days(calendar)? + shift, calendar)?;
        let time = format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}",
            sod / 3600,
            sod % 3600 / 60,
            sod % 60
        );
        Some(
            if ["standard", "gregorian", "proleptic_gregorian", ""].contains(&calendar) {
                time + "Z"
            } else {
                format!("{time} ({calendar})")
            },
        )
    }

    /// Seconds from `other` to `self` in `calendar`.
    pub fn seconds_since(&self, other: &DateTime, calendar: &str) -> Option<f64> {
        Some(
            (self.days(calendar)? - other.days(calendar)?) as f64 * 86400.0 + self.seconds
                - other.seconds,
        )
    }
}

/// Parses CF time units `<unit> since <date>` into seconds per unit and the reference date.
pub fn parse_time_units(units: &str) -> Option<(f64, DateTime)> {
    let (unit, date) = units.split_once(" since ")?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "seconds" | "second" | "secs" | "sec" | "s" => 1.0,
        "minutes" | "minute" | "mins" | "min" => 60.0,
        "hours" | "hour" | "hrs" | "hr" | "h" => 3600.0,
        "days" | "day" | "d" => 86400.0,
        _ => return None,
    };
    Some((scale, DateTime::parse(date)?))
}

/// A variable's `scale_factor` and `add_offset`, when it has them, are finite numbers.
pub(crate) fn packing_is_finite(
    file: &str,
    v: &netcdf_reader::NcVariable,
) -> Result<(), InputError> {
    for key in ["scale_factor", "add_offset"] {
        let bad = v.attributes.iter().find(|a| a.name == key).and_then(|a| {
            let values: Vec<f64> = match &a.value {
                netcdf_reader::NcAttrValue::Floats(x) => x.iter().map(|f| f64::from(*f)).collect(),
                netcdf_reader::NcAttrValue::Doubles(x) => x.clone(),
                _ => Vec::new(),
            };
            values.into_iter().find(|x| !x.is_finite())
        });
        if let Some(x) = bad {
            return Err(err(
                file,
                format!(
                    "variable `{}`: its {key} is {x}, not a number its packed values can be unpacked by (the file's metadata is damaged)",
                    v.name
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn attr_str(v: &netcdf_reader::NcVariable, name: &str) -> Option<String> {
    v.attributes
        .iter()
        .find(|a| a.name == name)
        .and_then(|a| match &a.value {
            netcdf_reader::NcAttrValue::Chars(s) => Some(s.trim_end_matches('\0').to_string()),
            netcdf_reader::NcAttrValue::Strings(s) => s.first().cloned(),
            _ => None,
        })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Time,
    Depth,
    Lat,
    Lon,
    /// An ensemble's member (CF `standard_name = "realization"`).
    Member,
}

fn role(name: &str, coord: Option<&netcdf_reader::NcVariable>) -> Option<Role> {
    let get = |k: &str| {
        coord
            .and_then(|c| attr_str(c, k))
            .unwrap_or_default()
            .to_ascii_lowercase()
    };
    let (std, units, axis, n) = (
        get("standard_name"),
        get("units"),
        get("axis"),
        name.to_ascii_lowercase(),
    );
    // A projected coordinate (x/y in metres or kilometres on a map projection) is never a
    // latitude or a longitude, whatever its `axis` says.
    let projected = std.starts_with("projection_")
        || std.starts_with("grid_")
        || [
            "m",
            "km",
            "meter",
            "meters",
            "metre",
            "metres",
            "kilometer",
            "kilometers",
        ]
        .contains(&units.as_str());
    if std == "realization" || ["member", "realization", "ensemble", "number"].contains(&n.as_str())
    {
        Some(Role::Member)
    } else if std == "time" || axis == "t" || units.contains(" since ") || n == "time" || n == "t" {
        Some(Role::Time)
    } else if projected && (axis == "x" || axis == "y" || std.starts_with("projection_")) {
        None
    } else if std == "latitude"
        || axis == "y"
        || units.starts_with("degrees_n")
        || units == "degree_north"
        || n == "lat"
        || n == "latitude"
    {
        Some(Role::Lat)
    } else if std == "longitude"
        || axis == "x"
        || units.starts_with("degrees_e")
        || units == "degree_east"
        || n == "lon"
        || n == "longitude"
    {
        Some(Role::Lon)
    } else if std == "depth"
        || std == "altitude"
        || axis == "z"
        || ["depth", "lev", "level", "z", "altitude", "deptht"].contains(&n.as_str())
    {
        Some(Role::Depth)
    } else {
        None
    }
}

/// The depth (m, positive down) of a scalar depth coordinate of velocity `ue`: a 0-D variable
/// named in its `coordinates` attribute, or any 0-D variable that is a depth (by
/// `standard_name` `depth`/`altitude`, `axis = "Z"`, or the name `depth`).
fn scalar_depth(nc: &NcFile, vars: &[netcdf_reader::NcVariable], ue: &str) -> Option<f64> {
    let listed: Vec<String> = vars
        .iter()
        .find(|v| v.name == ue)
        .and_then(|v| attr_str(v, "coordinates"))
        .map(|c| c.split_whitespace().map(String::from).collect())
        .unwrap_or_default();
    let v = vars.iter().find(|v| {
        let std = attr_str(v, "standard_name").unwrap_or_default();
        let axis = attr_str(v, "axis").unwrap_or_default();
        v.dimensions.is_empty()
            && (listed.is_empty() || listed.contains(&v.name))
            && (std == "depth"
                || std == "altitude"
                || axis.eq_ignore_ascii_case("z")
                || v.name.eq_ignore_ascii_case("depth"))
    })?;
    let d = *nc.read_variable_as_f64(&v.name).ok()?.iter().next()?;
    let up = attr_str(v, "positive").is_some_and(|p| p.eq_ignore_ascii_case("up"))
        || attr_str(v, "standard_name").as_deref() == Some("altitude");
    d.is_finite().then_some(if up { -d } else { d })
}

/// The selection of the index ranges `[a, b)`, one per dimension.
pub(crate) fn slice_of(ranges: &[(usize, usize)]) -> NcSliceInfo {
    NcSliceInfo {
        selections: ranges
            .iter()
            .map(|&(a, b)| NcSliceInfoElem::Slice {
                start: a as u64,
                end: b as u64,
                step: 1,
            })
            .collect(),
    }
}

/// Index range `[a, b)` of sorted-or-reversed `values` that covers `[lo, hi]` plus one cell.
pub(crate) fn cover(values: &[f64], lo: f64, hi: f64) -> (usize, usize) {
    let n = values.len();
    if n <= 2 {
        return (0, n);
    }
    let inside = |v: f64| v >= lo && v <= hi;
    let idx: Vec<usize> = (0..n).filter(|&i| inside(values[i])).collect();
    let (mut a, mut b) = match (idx.first(), idx.last()) {
        (Some(&a), Some(&b)) => (a, b + 1),
        _ => {
            // The window falls between two values: take the pair around it.
            let mid = 0.5 * (lo + hi);
            let i = (0..n - 1)
                .find(|&i| (values[i] - mid) * (values[i + 1] - mid) <= 0.0)
                .unwrap_or(0);
            (i, i + 2)
        }
    };
    a = a.saturating_sub(1);
    b = (b + 1).min(n);
    (a, b)
}

/// Reads a NetCDF or LRAUV CSV current file into a grid in the mission's NED frame. `start`
/// is the mission start in the file's time axis, `variables` overrides the detection,
/// `window` (when known) limits what is read.
pub fn load_grid(
    path: &Path,
    start: &DateTime,
    variables: Option<&[String]>,
    plane: LocalTangentPlane,
    window: Option<Window>,
) -> Result<(GridCurrent, GridInfo), InputError> {
    load_grid_member(Source::File(path), start, variables, plane, window, None)
}

/// The number of ensemble members of a current file: the size of its member dimension (CF
/// `standard_name = "realization"`, or named `member`, `realization`, `ensemble`, `number`);
/// `None` for a file without one (or a CSV).
pub fn member_count<'a>(source: impl Into<Source<'a>>) -> Result<Option<usize>, InputError> {
    let source = source.into();
    let name = source.name();
    if source.is_csv() {
        return Ok(None);
    }
    let nc = source.open()?;
    let dims = nc
        .dimensions()
        .map_err(|e| err(&name, format!("cannot list dimensions: {e}")))?;
    let vars = nc
        .variables()
        .map_err(|e| err(&name, format!("cannot list variables: {e}")))?;
    Ok(dims
        .iter()
        .find(|d| role(&d.name, vars.iter().find(|v| v.name == d.name)) == Some(Role::Member))
        .map(|d| d.size as usize))
}

/// [`load_grid`] of ensemble member `member` (0-based, along the file's member dimension); a
/// file with several members needs one named, a file without a member dimension none.
pub fn load_grid_member(
    source: Source<'_>,
    start: &DateTime,
    variables: Option<&[String]>,
    plane: LocalTangentPlane,
    window: Option<Window>,
    member: Option<usize>,
) -> Result<(GridCurrent, GridInfo), InputError> {
    let name = source.name();
    if let Source::File(path) = source {
        if source.is_csv() {
            return load_lrauv_csv(path, plane);
        }
    }
    let nc = source.open()?;
    let vars = nc
        .variables()
        .map_err(|e| err(&name, format!("cannot list variables: {e}")))?;
    let by_std = |s: &str| {
        vars.iter()
            .find(|v| attr_str(v, "standard_name").as_deref() == Some(s))
            .map(|v| v.name.clone())
    };
    let by_name = |ns: &[&str]| {
        ns.iter()
            .find_map(|n| vars.iter().find(|v| v.name == *n).map(|v| v.name.clone()))
    };
    // ROMS and CROCO native files (C-grid, terrain-following s-coordinates) are recognized and
    // refused plainly.
    if vars
        .iter()
        .any(|v| ["lat_rho", "mask_rho", "s_rho", "Cs_r"].contains(&v.name.as_str()))
    {
        return Err(err(
            &name,
            "a ROMS/CROCO native file (C-grid with s-coordinates: lat_rho, mask_rho, s_rho): read it with curvilinear_file::load_field (as scenarios and current-info do); load_grid reads regular latitude/longitude grids",
        ));
    }
    let (ue, vn, wu) = match variables {
        Some(list) => {
            if !(2..=3).contains(&list.len()) {
                return Err(InputError::key(
                    &name,
                    "current.variables",
                    "give 2 (east, north) or 3 (east, north, up) variable names",
                ));
            }
            for v in list {
                if !vars.iter().any(|x| &x.name == v) {
                    return Err(InputError::key(
                        &name,
                        "current.variables",
                        format!("no variable `{v}` in the file"),
                    ));
                }
            }
            (list[0].clone(), list[1].clone(), list.get(2).cloned())
        }
        None => {
            let e =
                by_std("eastward_sea_water_velocity").or_else(|| by_name(&["water_u", "uo", "u"]));
            let n =
                by_std("northward_sea_water_velocity").or_else(|| by_name(&["water_v", "vo", "v"]));
            let u =
                by_std("upward_sea_water_velocity").or_else(|| by_name(&["water_w", "wo", "w"]));
            match (e, n) {
                (Some(e), Some(n)) => (e, n, u),
                _ => {
                    return Err(err(
                        &name,
                        "no eastward/northward sea water velocity found (standard_name eastward_sea_water_velocity, or water_u/water_v, uo/vo, u/v); name them with current.variables",
                    ))
                }
            }
        }
    };
    // Velocities relative to a grid's axes are not eastward and northward.
    for v in [&ue, &vn] {
        let std = vars
            .iter()
            .find(|x| &x.name == v)
            .and_then(|x| attr_str(x, "standard_name"))
            .unwrap_or_default();
        if std.contains("x_sea_water_velocity")
            || std.contains("y_sea_water_velocity")
            || std.starts_with("sea_water_x_velocity")
            || std.starts_with("sea_water_y_velocity")
        {
            return Err(err(
                &name,
                format!(
                    "`{v}` is `{std}`: velocity along the grid's axes, not eastward/northward, and this file gives no grid to rotate it by (2-D latitude/longitude or a grid mapping)"
                ),
            ));
        }
    }
    let uvar = nc.variable(&ue).map_err(|e| err(&name, e.to_string()))?;
    let dims: Vec<String> = uvar.dimensions.iter().map(|d| d.name.clone()).collect();
    for other in std::iter::once(&vn).chain(wu.iter()) {
        let o = nc.variable(other).map_err(|e| err(&name, e.to_string()))?;
        let od: Vec<&str> = o.dimensions.iter().map(|d| d.name.as_str()).collect();
        if od != dims.iter().map(|s| s.as_str()).collect::<Vec<_>>() {
            return Err(err(
                &name,
                format!("`{other}` has dimensions {od:?}, `{ue}` has {dims:?}"),
            ));
        }
    }
    // Each dimension's role and coordinate values.
    let mut roles = Vec::with_capacity(dims.len());
    let mut coords: Vec<Vec<f64>> = Vec::with_capacity(dims.len());
    let (mut time_units, mut calendar) = ("none".to_string(), "standard".to_string());
    let mut time_scale_ref: Option<(f64, DateTime)> = None;
    let mut depth_sign = 1.0;
    for d in &dims {
        let coord = vars.iter().find(|v| &v.name == d);
        let r = role(d, coord).ok_or_else(|| {
            let std = coord.and_then(|c| attr_str(c, "standard_name")).unwrap_or_default();
            let units = coord.and_then(|c| attr_str(c, "units")).unwrap_or_default();
            if std.starts_with("projection_") || ["m", "km"].contains(&units.as_str()) {
                err(
                    &name,
                    format!(
                        "dimension `{d}` of `{ue}` is a projected coordinate ({}{units}), not latitude or longitude, and the file gives neither 2-D latitude/longitude variables nor a grid mapping (CF `grid_mapping`) to place it by",
                        if std.is_empty() { String::new() } else { format!("{std}, ") }
                    ),
                )
            } else {
                err(
                    &name,
                    format!("dimension `{d}` of `{ue}` is not time, depth, latitude or longitude"),
                )
            }
        })?;
        if roles.contains(&r) {
            return Err(err(&name, format!("two dimensions of `{ue}` are {r:?}")));
        }
        let values: Vec<f64> = match coord {
            Some(_) => nc
                .read_variable_as_f64(d)
                .map_err(|e| err(&name, format!("cannot read `{d}`: {e}")))?
                .iter()
                .copied()
                .collect(),
            None => {
                return Err(err(
                    &name,
                    format!("dimension `{d}` has no coordinate variable"),
                ))
            }
        };
        if r == Role::Time {
            let c = coord.unwrap();
            time_units = attr_str(c, "units")
                .ok_or_else(|| err(&name, format!("time coordinate `{d}` has no units")))?;
            calendar = attr_str(c, "calendar")
                .unwrap_or_else(|| "standard".into())
                .to_ascii_lowercase();
            let parsed = parse_time_units(&time_units).ok_or_else(|| {
                err(
                    &name,
                    format!("time units `{time_units}` are not `<unit> since <date>`"),
                )
            })?;
            if DateTime::parse("2000-01-01")
                .and_then(|x| x.days(&calendar))
                .is_none()
            {
                return Err(err(&name, format!("unknown calendar `{calendar}`")));
            }
            time_scale_ref = Some(parsed);
        }
        if r == Role::Depth {
            let c = coord.unwrap();
            let up = attr_str(c, "positive").is_some_and(|p| p.eq_ignore_ascii_case("up"))
                || attr_str(c, "standard_name").as_deref() == Some("altitude");
            depth_sign = if up { -1.0 } else { 1.0 };
        }
        roles.push(r);
        coords.push(values);
    }
    let members = roles
        .iter()
        .position(|r| *r == Role::Member)
        .map(|k| coords[k].len());
    match (members, member) {
        (Some(0), _) => {
            return Err(err(
                &name,
                "its member dimension is empty: the file holds no ensemble member",
            ))
        }
        (Some(n), None) if n > 1 => {
            return Err(InputError::key(
                &name,
                "current.member",
                format!("the file holds {n} ensemble members: set member = k (0 to {}) to plan one, or [ensemble] members = \"all\" to sweep them", n - 1),
            ))
        }
        (Some(n), Some(k)) if k >= n => {
            return Err(InputError::key(
                &name,
                "current.member",
                format!("member {k}: the file holds {n} (0 to {})", n - 1),
            ))
        }
        (None, Some(k)) if k > 0 => {
            return Err(InputError::key(
                &name,
                "current.member",
                "the file has no member dimension",
            ))
        }
        _ => {}
    }
    if !roles.contains(&Role::Lat) || !roles.contains(&Role::Lon) {
        return Err(err(
            &name,
            format!("`{ue}` needs latitude and longitude dimensions, has {dims:?}"),
        ));
    }
    // Mission-relative times.
    for (k, r) in roles.iter().enumerate() {
        if *r == Role::Time {
            let (scale, reference) = time_scale_ref.unwrap();
            let offset = reference.seconds_since(start, &calendar).ok_or_else(|| {
                err(
                    &name,
                    format!(
                        "the mission start {:04}-{:02}-{:02} or the time units' reference date does not exist in the file's calendar `{calendar}`",
                        start.year, start.month, start.day
                    ),
                )
            })?;
            coords[k] = coords[k].iter().map(|v| v * scale + offset).collect();
        }
        if *r == Role::Depth {
            coords[k] = coords[k].iter().map(|v| v * depth_sign).collect();
        }
    }
    // The part needed.
    let lon_360 = roles
        .iter()
        .zip(&coords)
        .any(|(r, c)| *r == Role::Lon && c.iter().any(|v| *v > 180.0));
    let ranges: Vec<(usize, usize)> = roles
        .iter()
        .zip(&coords)
        .map(|(r, c)| match (window, r) {
            (Some(w), Role::Lat) => cover(c, w.lat.0, w.lat.1),
            // A global longitude axis is read whole: the cell that closes it across the
            // antimeridian needs both of its ends.
            (Some(_), Role::Lon) if auv_core::current::grid::spans_the_globe(c) => (0, c.len()),
            (Some(w), Role::Lon) => {
                let (a, b) = if lon_360 {
                    (w.lon.0.rem_euclid(360.0), w.lon.1.rem_euclid(360.0))
                } else {
                    w.lon
                };
                if a <= b {
                    cover(c, a, b)
                } else {
                    (0, c.len())
                }
            }
            (Some(w), Role::Time) => cover(c, w.time.0, w.time.1),
            (_, Role::Member) => {
                let k = member.unwrap_or(0);
                (k, k + 1)
            }
            _ => (0, c.len()),
        })
        .collect();
    let sel = slice_of(&ranges);
    // Packing that is not a number would unpack every value to NaN, which reads as land.
    for v in [Some(&ue), Some(&vn), wu.as_ref()].into_iter().flatten() {
        if let Some(var) = vars.iter().find(|x| &x.name == v) {
            packing_is_finite(&name, var)?;
        }
    }
    let read = |v: &str| {
        nc.read_variable_slice_unpacked_masked(v, &sel)
            .map_err(|e| err(&name, format!("cannot read `{v}`: {e}")))
    };
    // Fill values are the mask (NaN); any other value must be a velocity an ocean has.
    let check = |v: &str, a: &ndarray::ArrayD<f64>| -> Result<(), InputError> {
        let bound = crate::limits::limit_for("velocity_mps").max_abs;
        match a
            .indexed_iter()
            .find(|(_, x)| !x.is_nan() && x.abs() > bound)
        {
            Some((ix, x)) => {
                let at: Vec<usize> = ndarray::Dimension::slice(&ix)
                    .iter()
                    .zip(&ranges)
                    .map(|(i, r)| i + r.0)
                    .collect();
                Err(err(
                    &name,
                    format!(
                        "variable `{v}` at index {at:?} is {} m/s: not a velocity any ocean has (bound {bound} m/s); fill values are a mask, but this value is not the variable's fill value",
                        crate::limits::num(*x)
                    ),
                ))
            }
            None => Ok(()),
        }
    };
    let (du, dv) = (read(&ue)?, read(&vn)?);
    check(&ue, &du)?;
    check(&vn, &dv)?;
    let dw = match &wu {
        Some(w) => {
            let a = read(w)?;
            check(w, &a)?;
            Some(a)
        }
        None => None,
    };
    // No depth dimension: a scalar depth coordinate (CF: a 0-D variable such as Copernicus
    // Marine's surface `depth = 0.494`) makes the file one level at that depth.
    let scalar_depth = if roles.contains(&Role::Depth) {
        None
    } else {
        scalar_depth(&nc, vars, &ue)
    };
    // A file one point wide in latitude or longitude has no extent to interpolate over.
    for (r, what) in [(Role::Lat, "latitude"), (Role::Lon, "longitude")] {
        if let Some(k) = roles.iter().position(|x| *x == r) {
            if coords[k].len() < 2 {
                return Err(err(
                    &name,
                    format!(
                        "its grid has a single {what} ({}): a current file needs two or more latitudes and longitudes around the mission to interpolate between",
                        coords[k].first().map_or("none".into(), |x| crate::limits::num(*x))
                    ),
                ));
            }
        }
    }
    // Axes in our order (time, depth, lat, lon), increasing.
    let order = [Role::Time, Role::Depth, Role::Lat, Role::Lon];
    let mut axes: Vec<Vec<f64>> = Vec::new();
    let mut src_axis: Vec<Option<usize>> = Vec::new();
    let mut reversed: Vec<bool> = Vec::new();
    for r in order {
        match roles.iter().position(|x| *x == r) {
            Some(k) => {
                let (a, b) = ranges[k];
                let mut v = coords[k][a..b].to_vec();
                let rev = v.len() > 1 && v[0] > v[v.len() - 1];
                if rev {
                    v.reverse();
                }
                axes.push(v);
                src_axis.push(Some(k));
                reversed.push(rev);
            }
            None => {
                axes.push(vec![match (r, scalar_depth) {
                    (Role::Depth, Some(d)) => d,
                    _ => 0.0,
                }]);
                src_axis.push(None);
                reversed.push(false);
            }
        }
    }
    let shape: Vec<usize> = axes.iter().map(|a| a.len()).collect();
    let flatten = |a: &ndarray::ArrayD<f64>| -> Vec<f64> {
        let mut out = Vec::with_capacity(shape.iter().product());
        let mut idx = vec![0usize; roles.len()];
        for it in 0..shape[0] {
            for iz in 0..shape[1] {
                for iy in 0..shape[2] {
                    for ix in 0..shape[3] {
                        for (o, &i) in [it, iz, iy, ix].iter().enumerate() {
                            if let Some(k) = src_axis[o] {
                                idx[k] = if reversed[o] { shape[o] - 1 - i } else { i };
                            }
                        }
                        out.push(a[idx.as_slice()]);
                    }
                }
            }
        }
        out
    };
    let (e, n, w) = (flatten(&du), flatten(&dv), dw.as_ref().map(flatten));
    let ax =
        |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|e| err(&name, e.to_string()));
    let [t, z, la, lo]: [Vec<f64>; 4] = axes.try_into().expect("four axes");
    let info_axes = (t.clone(), z.clone(), la.clone(), lo.clone());
    let g = GridCurrent::new(
        ax("time", t)?,
        ax("depth", z)?,
        ax("latitude", la)?,
        ax("longitude", lo)?,
        e,
        n,
        w,
        plane,
    )
    .map_err(|e| err(&name, e.to_string()))?;
    // The whole file's extent per axis (ours: time, depth, lat, lon), for messages.
    let full = |r: Role| {
        if let (Role::Depth, Some(d)) = (r, scalar_depth) {
            return (d, d);
        }
        roles.iter().position(|x| *x == r).map_or((0.0, 0.0), |k| {
            let c = &coords[k];
            let (a, b) = (c[0], c[c.len() - 1]);
            (a.min(b), a.max(b))
        })
    };
    let mut g = g.with_file_extent([
        full(Role::Time),
        full(Role::Depth),
        full(Role::Lat),
        full(Role::Lon),
    ]);
    if ["standard", "gregorian", "proleptic_gregorian"].contains(&calendar.as_str()) {
        if let Some(s0) = start.unix_seconds() {
            g = g.with_mission_start_unix(s0);
        }
    }
    let span = |v: &[f64]| (v[0], v[v.len() - 1], v.len());
    let info = GridInfo {
        format: match format!("{:?}", nc.format()).as_str() {
            "Nc4" => "NetCDF-4 (HDF5)".to_string(),
            "Nc4Classic" => "NetCDF-4 classic model (HDF5)".to_string(),
            "Classic" => "NetCDF-3 classic".to_string(),
            "Offset64" => "NetCDF-3 64-bit offset".to_string(),
            other => format!("NetCDF ({other})"),
        },
        variables: std::iter::once(ue)
            .chain(std::iter::once(vn))
            .chain(wu)
            .collect(),
        time: span(&info_axes.0),
        depth: span(&info_axes.1),
        lat: span(&info_axes.2),
        lon: span(&info_axes.3),
        time_units,
        calendar,
        masked_fraction: g.masked_fraction(),
        time_in_file: roles.contains(&Role::Time),
        depth_in_file: roles.contains(&Role::Depth) || scalar_depth.is_some(),
        grid: None,
        members: members.unwrap_or(1),
    };
    Ok((g, info))
}

/// The LRAUV simulator's CSV (`elapsed_time_second, latitude_degree, longitude_degree,
/// depth_meter, eastward_sea_water_velocity_meter_per_sec,
/// northward_sea_water_velocity_meter_per_sec`), on a full grid or scattered; times are
/// mission seconds.
fn load_lrauv_csv(
    path: &Path,
    plane: LocalTangentPlane,
) -> Result<(GridCurrent, GridInfo), InputError> {
    let name = path.display().to_string();
    // A file cut off in the middle of a row (a copy interrupted) would read its last number
    // short (`-0.` for `-0.12`): a CSV must end with its line.
    let bytes = std::fs::read(path).map_err(|e| err(&name, format!("cannot read: {e}")))?;
    if bytes.last().is_some_and(|b| *b != b'\n') {
        let line = bytes.iter().filter(|b| **b == b'\n').count() + 1;
        return Err(err(
            &name,
            format!(
                "line {line}: the file ends in the middle of a row (no final newline): truncated?"
            ),
        ));
    }
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| err(&name, format!("cannot read: {e}")))?;
    let headers = rdr
        .headers()
        .map_err(|e| err(&name, e.to_string()))?
        .clone();
    let cols = [
        "elapsed_time_second",
        "latitude_degree",
        "longitude_degree",
        "depth_meter",
        "eastward_sea_water_velocity_meter_per_sec",
        "northward_sea_water_velocity_meter_per_sec",
    ];
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| {
            headers
                .iter()
                .position(|h| h == *c)
                .ok_or_else(|| InputError::key(&name, *c, "missing column"))
        })
        .collect::<Result<_, _>>()?;
    let mut rows: Vec<[f64; 6]> = Vec::new();
    for (r, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| err(&name, e.to_string()))?;
        let mut row = [0.0; 6];
        for (k, &i) in idx.iter().enumerate() {
            row[k] = rec
                .get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| {
                    InputError::key(&name, cols[k], format!("row {}: not a number", r + 1))
                })?;
            // Coordinates must be numbers; a velocity may be NaN (no data: the mask) but
            // otherwise one an ocean has.
            let bad = if k < 4 {
                !row[k].is_finite()
            } else {
                !row[k].is_nan() && row[k].abs() > crate::limits::limit_for("velocity_mps").max_abs
            };
            if bad {
                return Err(InputError::key(
                    &name,
                    cols[k],
                    format!(
                        "row {}: {} is not {}",
                        r + 1,
                        crate::limits::num(row[k]),
                        if k < 4 {
                            "a finite coordinate"
                        } else {
                            "a velocity any ocean has (bound 10 m/s; NaN marks no data)"
                        }
                    ),
                ));
            }
        }
        rows.push(row);
    }
    let uniq = |k: usize| {
        let mut v: Vec<f64> = rows.iter().map(|r| r[k]).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (t, la, lo, z) = (uniq(0), uniq(1), uniq(2), uniq(3));
    let n = t.len() * z.len() * la.len() * lo.len();
    if rows.len() != n || n == 0 {
        return scattered(&name, &rows, &t, plane);
    }
    let pos = |v: &[f64], x: f64| v.binary_search_by(|a| a.total_cmp(&x)).unwrap();
    let mut e = vec![f64::NAN; n];
    let mut nn = vec![f64::NAN; n];
    for r in &rows {
        let k = ((pos(&t, r[0]) * z.len() + pos(&z, r[3])) * la.len() + pos(&la, r[1])) * lo.len()
            + pos(&lo, r[2]);
        e[k] = r[4];
        nn[k] = r[5];
    }
    let ax =
        |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|er| err(&name, er.to_string()));
    let span = |v: &[f64]| (v[0], v[v.len() - 1], v.len());
    let mut info = GridInfo {
        format: "LRAUV CSV".into(),
        variables: cols[4..].iter().map(|s| s.to_string()).collect(),
        time: span(&t),
        depth: span(&z),
        lat: span(&la),
        lon: span(&lo),
        time_units: "seconds since the mission start".into(),
        calendar: "none".into(),
        masked_fraction: 0.0,
        time_in_file: true,
        depth_in_file: true,
        grid: None,
        members: 1,
    };
    let g = GridCurrent::new(
        ax("time", t)?,
        ax("depth", z)?,
        ax("latitude", la)?,
        ax("longitude", lo)?,
        e,
        nn,
        None,
        plane,
    )
    .map_err(|er| err(&name, er.to_string()))?;
    info.masked_fraction = g.masked_fraction();
    Ok((g, info))
}

/// Scattered LRAUV points onto a regular grid: at each of the file's times, every node gets
/// the value at the node of a least-squares linear fit to its 12 nearest points (moving least
/// squares, which reproduces linear fields exactly), in metres and with depth weighted as
/// much as the horizontal extent.
fn scattered(
    name: &str,
    rows: &[[f64; 6]],
    times: &[f64],
    plane: LocalTangentPlane,
) -> Result<(GridCurrent, GridInfo), InputError> {
    const K: usize = 12;
    let (m_lat, m_lon) = plane.metres_per_degree();
    let ext = |k: usize| {
        rows.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| {
                (a.0.min(r[k]), a.1.max(r[k]))
            })
    };
    let ((la0, la1), (lo0, lo1), (z0, z1)) = (ext(1), ext(2), ext(3));
    let per_time = rows.len() / times.len().max(1);
    if per_time < K {
        return Err(err(name, format!("scattered data need at least {K} points at each time, got {per_time} on average ({} times)", times.len())));
    }
    let nh = ((per_time as f64).sqrt().ceil() as usize).clamp(4, 40);
    let nz = if z1 > z0 { 5 } else { 1 };
    let lin = |a: f64, b: f64, n: usize| {
        (0..n)
            .map(|i| {
                if n > 1 {
                    a + (b - a) * i as f64 / (n - 1) as f64
                } else {
                    a
                }
            })
            .collect::<Vec<f64>>()
    };
    let (lat, lon, dep) = (lin(la0, la1, nh), lin(lo0, lo1, nh), lin(z0, z1, nz));
    let horiz = ((la1 - la0) * m_lat).max((lo1 - lo0) * m_lon).max(1.0);
    let zscale = if z1 > z0 { horiz / (z1 - z0) } else { 1.0 };
    let coords = |r: &[f64; 6]| [r[1] * m_lat, r[2] * m_lon, r[3] * zscale];
    let mut e = Vec::with_capacity(times.len() * nz * nh * nh);
    let mut nn = Vec::with_capacity(e.capacity());
    for &t in times {
        let at_t: Vec<&[f64; 6]> = rows.iter().filter(|r| r[0] == t).collect();
        // NaN velocities mark no data (land): they mask the nodes nearest to them, and the fits
        // use the points with data.
        let pts: Vec<&[f64; 6]> = at_t
            .iter()
            .copied()
            .filter(|r| !r[4].is_nan() && !r[5].is_nan())
            .collect();
        if pts.len() < K {
            return Err(err(
                name,
                format!(
                    "time {t} s has {} points; scattered data need at least {K} at each time",
                    pts.len()
                ),
            ));
        }
        for &z in &dep {
            for &la in &lat {
                for &lo in &lon {
                    let q = [la * m_lat, lo * m_lon, z * zscale];
                    let d2 = |r: &[f64; 6]| {
                        let c = coords(r);
                        (c[0] - q[0]).powi(2) + (c[1] - q[1]).powi(2) + (c[2] - q[2]).powi(2)
                    };
                    let nearest = at_t
                        .iter()
                        .min_by(|a, b| d2(a).total_cmp(&d2(b)))
                        .expect("points at this time");
                    if nearest[4].is_nan() || nearest[5].is_nan() {
                        e.push(f64::NAN);
                        nn.push(f64::NAN);
                        continue;
                    }
                    let mut near: Vec<(f64, &[f64; 6])> = pts
                        .iter()
                        .map(|r| {
                            let c = coords(r);
                            (
                                (c[0] - q[0]).powi(2)
                                    + (c[1] - q[1]).powi(2)
                                    + (c[2] - q[2]).powi(2),
                                *r,
                            )
                        })
                        .collect();
                    near.select_nth_unstable_by(K - 1, |a, b| a.0.total_cmp(&b.0));
                    near.truncate(K);
                    let fit = |col: usize| -> f64 {
                        // Normal equations of v = a + b dx + c dy + d dz about the node.
                        let mut ata = solve4::M4::zeros();
                        let mut atb = [0.0; 4];
                        for (_, r) in &near {
                            let c = coords(r);
                            let row = [
                                1.0,
                                (c[0] - q[0]) / horiz,
                                (c[1] - q[1]) / horiz,
                                (c[2] - q[2]) / horiz,
                            ];
                            for i in 0..4 {
                                atb[i] += row[i] * r[col];
                                for j in 0..4 {
                                    ata.0[i][j] += row[i] * row[j];
                                }
                            }
                        }
                        ata.solve_first(atb).unwrap_or_else(|| {
                            near.iter().map(|(_, r)| r[col]).sum::<f64>() / K as f64
                        })
                    };
                    e.push(fit(4));
                    nn.push(fit(5));
                }
            }
        }
    }
    let ax =
        |nm: &'static str, v: Vec<f64>| Axis::new(nm, v).map_err(|er| err(name, er.to_string()));
    let span = |v: &[f64]| (v[0], v[v.len() - 1], v.len());
    let mut info = GridInfo {
        format: format!(
            "LRAUV CSV, scattered ({} points) gridded to {nh} x {nh} x {nz}",
            rows.len()
        ),
        variables: vec![
            "eastward_sea_water_velocity_meter_per_sec".into(),
            "northward_sea_water_velocity_meter_per_sec".into(),
        ],
        time: span(times),
        depth: span(&dep),
        lat: span(&lat),
        lon: span(&lon),
        time_units: "seconds since the mission start".into(),
        calendar: "none".into(),
        masked_fraction: 0.0,
        time_in_file: true,
        depth_in_file: true,
        grid: None,
        members: 1,
    };
    let g = GridCurrent::new(
        ax("time", times.to_vec())?,
        ax("depth", dep)?,
        ax("latitude", lat)?,
        ax("longitude", lon)?,
        e,
        nn,
        None,
        plane,
    )
    .map_err(|er| err(name, er.to_string()))?;
    info.masked_fraction = g.masked_fraction();
    Ok((g, info))
}

/// The 4 x 4 normal equations of the moving least squares, solved by nalgebra's LU with
/// partial pivoting.
mod solve4 {
    /// A 4 x 4 matrix.
    pub struct M4(pub [[f64; 4]; 4]);
    impl M4 {
        pub fn zeros() -> Self {
            Self([[0.0; 4]; 4])
        }
        /// The first unknown of `self x = b`, or `None` if (nearly) singular: a pivot below
        /// 1e-12.
        pub fn solve_first(self, b: [f64; 4]) -> Option<f64> {
            let a = nalgebra::Matrix4::from_fn(|i, j| self.0[i][j]);
            let lu = a.lu();
            if lu.u().diagonal().iter().any(|d| d.abs() < 1e-12) {
                return None;
            }
            lu.solve(&nalgebra::Vector4::from(b)).map(|x| x[0])
        }
    }
}

/// An explicit UTC offset (`+hh:mm`, `-hhmm`, `+hh`) must be one RFC 3339 allows: hours 00 to
/// 23, minutes 00 to 59 (a parser that takes `+25:00` would shift the start by a day).
fn rfc3339_offset(s: &str) -> Result<(), String> {
    let Some(t) = s.find(['T', 't', ' ']) else {
        return Ok(());
    };
    let time = &s[t..];
    let Some(p) = time.rfind(['+', '-']) else {
        return Ok(());
    };
    let digits: Vec<u32> = time[p + 1..]
        .chars()
        .filter_map(|c| c.to_digit(10))
        .collect();
    let two = |i: usize| digits.get(i..i + 2).map(|d| d[0] * 10 + d[1]);
    match (two(0), two(2)) {
        (Some(h), _) if h > 23 => Err(format!(
            "the offset {} is not an RFC 3339 offset: its hours are 00 to 23",
            &time[p..]
        )),
        (_, Some(m)) if m > 59 => Err(format!(
            "the offset {} is not an RFC 3339 offset: its minutes are 00 to 59",
            &time[p..]
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    /// `from_days` inverts `days` on every calendar, over four centuries of dates.
    #[test]
    fn dates_from_day_numbers_in_every_calendar() {
        use super::DateTime;
        for cal in ["standard", "julian", "noleap", "all_leap", "360_day"] {
            let d0 = DateTime::parse("1899-12-30").unwrap().days(cal).unwrap();
            let mut last = None;
            for n in d0 - 400..d0 + 146_097 {
                let (y, m, d) = DateTime::from_days(n, cal).unwrap();
                let back = DateTime {
                    year: y,
                    month: m,
                    day: d,
                    seconds: 0.0,
                };
                assert_eq!(back.days(cal), Some(n), "{cal} {y}-{m}-{d}");
                assert_ne!(last, Some((y, m, d)));
                last = Some((y, m, d));
            }
        }
    }

    use super::*;

    #[test]
    fn dates_and_calendars() {
        let a = DateTime::parse("2026-01-01T00:00:00Z").unwrap();
        let b = DateTime::parse("2000-01-01 00:00:00").unwrap();
        // 26 years with 7 leap days (2000, 04, 08, 12, 16, 20, 24).
        assert_eq!(
            a.seconds_since(&b, "standard").unwrap(),
            (26.0 * 365.0 + 7.0) * 86400.0
        );
        assert_eq!(
            a.seconds_since(&b, "noleap").unwrap(),
            26.0 * 365.0 * 86400.0
        );
        assert_eq!(
            a.seconds_since(&b, "360_day").unwrap(),
            26.0 * 360.0 * 86400.0
        );
        let c = DateTime::parse("2026-01-01T02:30:00+02:00").unwrap();
        assert_eq!(c.seconds_since(&a, "standard").unwrap(), 0.5 * 3600.0);
        let (s, r) = parse_time_units("hours since 2000-01-01 00:00:00").unwrap();
        assert_eq!((s, r), (3600.0, b));
        assert!(parse_time_units("fortnights since 2000-01-01").is_none());
        assert!(DateTime::parse("2026-13-01").is_none());
        // A zone named after the time, as some ROMS files write it.
        let (_, g) = parse_time_units("seconds since 1968-05-23 00:00:00 GMT").unwrap();
        assert_eq!(g, DateTime::parse("1968-05-23T00:00:00Z").unwrap());
    }
}
