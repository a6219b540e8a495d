//! CF time: dates (ISO 8601 and CF reference dates), time units (`hours since 2000-01-01`)
//! and the CF calendars (standard/Gregorian, proleptic Gregorian, Julian, 365-day, 366-day,
//! 360-day), each an [`Calendar`].

/// A calendar of the CF conventions (a time variable's `calendar` attribute).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Calendar {
    /// `standard`, `gregorian`, `proleptic_gregorian` (or no attribute): the Gregorian
    /// calendar, extended before 1582 (CF's `standard` switches to the Julian calendar before
    /// 1582-10-15; no ocean model output reaches back that far).
    Gregorian,
    /// `julian`: a leap year every 4 years.
    Julian,
    /// `noleap`, `365_day`.
    NoLeap,
    /// `all_leap`, `366_day`.
    AllLeap,
    /// `360_day`: twelve months of 30 days.
    Day360,
}

impl Calendar {
    /// The calendar a CF `calendar` attribute names (case as CF writes it; empty: the
    /// default, Gregorian), or `None` for a name CF does not define.
    pub fn from_cf(name: &str) -> Option<Self> {
        Some(match name {
            "standard" | "gregorian" | "proleptic_gregorian" | "" => Self::Gregorian,
            "julian" => Self::Julian,
            "noleap" | "365_day" => Self::NoLeap,
            "all_leap" | "366_day" => Self::AllLeap,
            "360_day" => Self::Day360,
            _ => return None,
        })
    }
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

    /// Days since 0000-03-01-ish in the CF calendar named `calendar` (only differences
    /// matter); `None` if the day does not exist in it, or the calendar is unknown.
    pub(crate) fn days(&self, calendar: &str) -> Option<i64> {
        self.days_in(Calendar::from_cf(calendar)?)
    }

    fn days_in(&self, calendar: Calendar) -> Option<i64> {
        use Calendar::*;
        let (y, m, d) = (self.year, self.month, self.day);
        const CUM: [i64; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
        const LEN: [i64; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
        // The day must exist in the calendar.
        let leap = match calendar {
            Gregorian => (y % 4 == 0 && y % 100 != 0) || y % 400 == 0,
            Julian => y % 4 == 0,
            AllLeap => true,
            NoLeap | Day360 => false,
        };
        let month_len = if calendar == Day360 {
            30
        } else {
            LEN[(m - 1) as usize] + i64::from(m == 2 && leap)
        };
        if d > month_len {
            return None;
        }
        match calendar {
            Gregorian => {
                let y2 = if m <= 2 { y - 1 } else { y };
                let era = y2.div_euclid(400);
                let yoe = y2 - era * 400;
                let mp = (m + 9) % 12;
                let doy = (153 * mp + 2) / 5 + d - 1;
                let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
                Some(era * 146_097 + doe)
            }
            Julian => {
                let y2 = if m <= 2 { y - 1 } else { y };
                let mp = (m + 9) % 12;
                Some(365 * y2 + y2.div_euclid(4) + (153 * mp + 2) / 5 + d - 1)
            }
            NoLeap => Some(365 * y + CUM[(m - 1) as usize] + d - 1),
            AllLeap => Some(366 * y + CUM[(m - 1) as usize] + i64::from(m > 2) + d - 1),
            Day360 => Some(360 * y + 30 * (m - 1) + d - 1),
        }
    }

    /// The date `n` days after 0000-03-01-ish in `calendar`: the inverse of [`Self::days`].
    fn from_days(n: i64, calendar: Calendar) -> Option<(i64, i64, i64)> {
        use Calendar::*;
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
            Gregorian => {
                let era = n.div_euclid(146_097);
                let doe = n - era * 146_097;
                let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
                let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
                Some(march(yoe + era * 400, doy))
            }
            Julian => {
                let y2 = (4 * n + 3).div_euclid(1461);
                Some(march(y2, n - (365 * y2 + y2.div_euclid(4))))
            }
            NoLeap => {
                let (m, d) = in_year(n.rem_euclid(365), false);
                Some((n.div_euclid(365), m, d))
            }
            AllLeap => {
                let (m, d) = in_year(n.rem_euclid(366), true);
                Some((n.div_euclid(366), m, d))
            }
            Day360 => {
                let r = n.rem_euclid(360);
                Some((n.div_euclid(360), r / 30 + 1, r % 30 + 1))
            }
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
        let cal = Calendar::from_cf(calendar)?;
        let (y, m, d) = Self::from_days(self.days_in(cal)? + shift, cal)?;
        let time = format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}",
            sod / 3600,
            sod % 3600 / 60,
            sod % 60
        );
        Some(if cal == Calendar::Gregorian {
            time + "Z"
        } else {
            format!("{time} ({calendar})")
        })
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

/// An explicit UTC offset (`+hh:mm`, `-hhmm`, `+hh`) must be one RFC 3339 allows: hours 00 to
/// 23, minutes 00 to 59 (a parser that takes `+25:00` would shift the start by a day).
pub(super) fn rfc3339_offset(s: &str) -> Result<(), String> {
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
        use super::{Calendar, DateTime};
        for name in ["standard", "julian", "noleap", "all_leap", "360_day"] {
            let cal = Calendar::from_cf(name).unwrap();
            let d0 = DateTime::parse("1899-12-30").unwrap().days(name).unwrap();
            let mut last = None;
            for n in d0 - 400..d0 + 146_097 {
                let (y, m, d) = DateTime::from_days(n, cal).unwrap();
                let back = DateTime {
                    year: y,
                    month: m,
                    day: d,
                    seconds: 0.0,
                };
                assert_eq!(back.days(name), Some(n), "{name} {y}-{m}-{d}");
                assert_ne!(last, Some((y, m, d)));
                last = Some((y, m, d));
            }
        }
        // Aliases name the same calendar; a name CF does not define is none.
        assert_eq!(Calendar::from_cf("365_day"), Calendar::from_cf("noleap"));
        assert_eq!(Calendar::from_cf(""), Some(Calendar::Gregorian));
        assert_eq!(Calendar::from_cf("lunar"), None);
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
