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

/// Parses one finite number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("must be a finite number >= 0, got {s}"))
    }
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
        assert_eq!(non_negative("0").unwrap(), 0.0);
    }
}
