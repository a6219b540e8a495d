//! `simulate SCENARIO --mavlink ADDR`: the flag's parsing; the vehicle itself is
//! `auv_app::simulate_mavlink`.

/// `--link-outage START_S,DURATION_S`: two non-negative numbers of seconds.
pub fn parse_outage(text: &str) -> std::result::Result<(f64, f64), String> {
    match crate::args::numbers::<2>(text)? {
        [a, d] if a >= 0.0 && d >= 0.0 => Ok((a, d)),
        _ => Err(format!(
            "`{text}`: the start and the duration must be >= 0 s"
        )),
    }
}
