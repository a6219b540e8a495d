//! Parsers for flag values shared by the subcommands.

/// Parses `N` comma-separated finite numbers, e.g. `30,5,-2,0,0,0.3`.
pub fn numbers<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated numbers, got {}",
            parts.len()
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p.parse().map_err(|_| format!("`{p}` is not a number"))?;
        if !v.is_finite() {
            return Err(format!("`{p}` is not a finite number"));
        }
        *o = v;
    }
    Ok(out)
}

/// Parses one finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a finite number > 0, got {s}"))
    }
}

/// Parses one finite number within `[min, max]`, saying the bound and why when it is not.
pub fn within(s: &str, min: f64, max: f64, why: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v >= min && v <= max {
        Ok(v)
    } else {
        Err(format!(
            "must be a finite number within [{}, {}] ({why}), got {s}",
            auv_io::limits::num(min),
            auv_io::limits::num(max)
        ))
    }
}

/// `N` comma-separated numbers, each of magnitude at most `max`.
pub fn numbers_within<const N: usize>(s: &str, max: f64, what: &str) -> Result<[f64; N], String> {
    let v = numbers::<N>(s)?;
    match v.iter().position(|x| x.abs() > max) {
        Some(i) => Err(format!(
            "element {i} = {} is beyond {} ({what})",
            auv_io::limits::num(v[i]),
            auv_io::limits::num(max)
        )),
        None => Ok(v),
    }
}

/// The period of the case study's reversals (h): from one minute to about 32 years.
pub fn period_h(s: &str) -> Result<f64, String> {
    within(
        s,
        auv_io::scenario::MIN_CURRENT_PERIOD_S / 3600.0,
        1e9 / 3600.0,
        "a current does not reverse faster than once a minute",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lists() {
        assert_eq!(numbers::<3>("1, 2,-3.5").unwrap(), [1.0, 2.0, -3.5]);
        assert!(numbers::<3>("1,2").unwrap_err().contains("expected 3"));
        assert!(numbers::<2>("1,x").unwrap_err().contains("`x`"));
        assert!(numbers::<1>("nan").is_err());
        assert!(positive("0").is_err());
        assert_eq!(within("0", 0.0, 1.0, "").unwrap(), 0.0);
        assert!(within("2", 0.0, 1.0, "why").unwrap_err().contains("why"));
    }
}
