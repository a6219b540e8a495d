//! Power tables: CSV with the columns `speed_mps,power_w` (total electrical power against
//! speed through the water), the format `auv-energy calibrate` writes.

use crate::InputError;
use auv_core::plan::power::Table;
use std::path::Path;

/// Reads and checks a power table (monotone, finite, speeds increasing); the planner uses its
/// lower convex hull.
pub fn load_power_table(path: &Path) -> Result<Table, InputError> {
    let name = path.display().to_string();
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| InputError::file(&name, format!("cannot read: {e}")))?;
    let headers = rdr
        .headers()
        .map_err(|e| InputError::file(&name, e.to_string()))?
        .clone();
    let col = |c: &str| {
        headers
            .iter()
            .position(|h| h == c)
            .ok_or_else(|| InputError::key(&name, c, "missing column (need speed_mps,power_w)"))
    };
    let (iu, ip) = (col("speed_mps")?, col("power_w")?);
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| InputError::file(&name, e.to_string()))?;
        let get = |k: usize, c: &str| -> Result<f64, InputError> {
            rec.get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| InputError::key(&name, c, format!("row {}: not a number", i + 1)))
        };
        let row = |c: &str, v: f64| {
            crate::limits::check(&name, c, v).map_err(|e| InputError {
                reason: format!("row {}: {}", i + 1, e.reason),
                ..e
            })
        };
        rows.push((
            row("speed_mps", get(iu, "speed_mps")?)?,
            row("power_w", get(ip, "power_w")?)?,
        ));
    }
    Table::new(&rows).map_err(|e| InputError::file(&name, e.to_string()))
}
