//! What `sweep` writes, and `sweep-merge` reads back: `sweep.csv` (a row per combination, in
//! the combinations' order; the same rows in `sweep.parquet`, [`crate::sweep_parquet`]), `summary.csv` (per launch time, direction and hotel load, over the
//! members) and `summary.json` (the counts and the best launches). A shard also writes
//! `shard.json` (which shard of how many, of how many combinations), which the merge checks
//! and does not copy: merged shards are byte for byte what one process writes.
//!
//! Numbers are written in Rust's shortest form that reads back to the same `f64`, so the merge
//! recomputes the summary from exactly the values one process had.

use crate::output::write_atomic;
use crate::InputError;
use auv_core::plan::sweep::{best_launches, summarize, Combination, Direction, Row, Summary};
use auv_core::plan::StopReason;
use std::path::Path;

/// The columns of `sweep.csv`.
pub const COLUMNS: &str = "combo,launch_s,member,direction,hotel_w,vehicle,mode,range_m,endurance_s,energy_used_j,energy_left_j,reached_end,stop_reason,error";

/// The columns of `summary.csv`.
pub const SUMMARY_COLUMNS: &str = "launch_s,direction,hotel_w,members,failed,p_reach_end,range_q10_m,range_q50_m,range_q90_m,energy_left_q10_j,energy_left_q50_j,energy_left_q90_j,vehicle";

/// Which shard a directory holds.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ShardInfo {
    /// 1-based shard number.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
    /// Combinations in the whole sweep.
    pub total: usize,
    /// What sweep it is a shard of ([`sweep_digest`]): the merge refuses shards of different
    /// sweeps. Absent in shards written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<String>,
}

/// 64-bit FNV-1a, for [`sweep_digest`].
fn fnv1a(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= u64::from(*b);
        *h = h.wrapping_mul(0x100_0000_01b3);
    }
    // A separator, so that the parts cannot run into each other.
    *h ^= 0xff;
    *h = h.wrapping_mul(0x100_0000_01b3);
}

/// What identifies a sweep, for its shards: the scenario (its TOML as parsed, so comments and
/// layout do not count), the contents of every file it names (`file`, `grid_file`, `table`,
/// ..., relative to the scenario), and every axis of the request (`axes`: launch window,
/// members, hotel loads, directions, vehicles) and the number of combinations, as 16 hex digits.
pub fn sweep_digest(scenario: &Path, axes: &str, total: usize) -> Result<String, InputError> {
    let name = scenario.display().to_string();
    let text = std::fs::read_to_string(scenario)
        .map_err(|e| InputError::file(&name, format!("cannot read: {e}")))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| InputError::file(&name, e.to_string()))?;
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    fnv1a(&mut h, table.to_string().as_bytes());
    let dir = scenario.parent().unwrap_or(Path::new("."));
    let mut files = Vec::new();
    fn named_files(v: &toml::Value, key: &str, out: &mut Vec<String>) {
        match v {
            toml::Value::String(s) if key.ends_with("file") || key == "table" => {
                out.push(s.clone())
            }
            toml::Value::Array(a) => a.iter().for_each(|x| named_files(x, key, out)),
            toml::Value::Table(t) => t.iter().for_each(|(k, x)| named_files(x, k, out)),
            _ => {}
        }
    }
    table
        .iter()
        .for_each(|(k, v)| named_files(v, k, &mut files));
    for f in files {
        // A file that cannot be read here failed the scenario's loading already.
        if let Ok(bytes) = std::fs::read(dir.join(&f)) {
            fnv1a(&mut h, &bytes);
        }
    }
    fnv1a(&mut h, axes.as_bytes());
    fnv1a(&mut h, &total.to_le_bytes());
    Ok(format!("{h:016x}"))
}

/// A number as the tables hold it: Rust's shortest form that reads back to the same `f64`
/// (empty for not a number). Not [`crate::limits::num`], which writes bounds for people to read.
fn exact(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        format!("{v}")
    }
}

/// CSV lines of `records` (no header): fields quoted by the csv crate where they need it
/// (a delimiter, a quote, a line break), each line ended by `\n`.
fn csv_lines<T: serde::Serialize>(records: impl IntoIterator<Item = T>) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    for r in records {
        w.serialize(r)
            .expect("a CSV record of plain values into memory");
    }
    String::from_utf8(w.into_inner().expect("a CSV buffer in memory")).expect("CSV of UTF-8 fields")
}

/// One line of `sweep.csv` as written, in its columns' order ([`COLUMNS`]); numbers in
/// Rust's shortest form that reads back to the same `f64` (empty: not a number).
#[derive(serde::Serialize)]
struct RowOut<'a> {
    combo: usize,
    launch_s: String,
    member: usize,
    direction: &'a str,
    hotel_w: String,
    vehicle: &'a str,
    mode: &'a str,
    range_m: String,
    endurance_s: String,
    energy_used_j: String,
    energy_left_j: String,
    reached_end: bool,
    stop_reason: &'a str,
    error: &'a str,
}

impl<'a> RowOut<'a> {
    fn new(r: &'a Row, vehicle: &'a str) -> Self {
        let c = &r.combination;
        Self {
            combo: c.index,
            launch_s: exact(c.launch_s),
            member: c.member,
            direction: c.direction.as_str(),
            hotel_w: exact(r.hotel_w),
            vehicle,
            mode: r.mode,
            range_m: exact(r.range_m),
            endurance_s: exact(r.endurance_s),
            energy_used_j: exact(r.energy_used_j),
            energy_left_j: exact(r.energy_left_j),
            reached_end: r.reached_end,
            stop_reason: auv_core::plan::StopReason::name_or_error(r.stop_reason),
            error: r.error.as_deref().unwrap_or(""),
        }
    }
}

/// One line of `sweep.csv` as read back, by column name: text, parsed and checked by
/// [`RowReader::next`] so that an error names the row and the column.
#[derive(serde::Deserialize)]
struct RowIn {
    combo: String,
    launch_s: String,
    member: String,
    direction: String,
    hotel_w: String,
    vehicle: String,
    mode: String,
    range_m: String,
    endurance_s: String,
    energy_used_j: String,
    energy_left_j: String,
    reached_end: String,
    stop_reason: String,
    error: String,
}

/// One line of `summary.csv`, in its columns' order ([`SUMMARY_COLUMNS`]).
#[derive(serde::Serialize)]
struct SummaryOut<'a> {
    launch_s: String,
    direction: &'a str,
    hotel_w: String,
    members: usize,
    failed: usize,
    p_reach_end: String,
    range_q10_m: String,
    range_q50_m: String,
    range_q90_m: String,
    energy_left_q10_j: String,
    energy_left_q50_j: String,
    energy_left_q90_j: String,
    vehicle: &'a str,
}

impl<'a> SummaryOut<'a> {
    fn new(s: &'a Summary, vehicles: &'a [String]) -> Self {
        Self {
            launch_s: exact(s.launch_s),
            direction: s.direction.as_str(),
            hotel_w: exact(s.hotel_w),
            members: s.members,
            failed: s.failed,
            p_reach_end: exact(s.p_reach_end),
            range_q10_m: exact(s.range_q_m[0]),
            range_q50_m: exact(s.range_q_m[1]),
            range_q90_m: exact(s.range_q_m[2]),
            energy_left_q10_j: exact(s.energy_left_q_j[0]),
            energy_left_q50_j: exact(s.energy_left_q_j[1]),
            energy_left_q90_j: exact(s.energy_left_q_j[2]),
            vehicle: vehicle_name(vehicles, s.vehicle),
        }
    }
}

/// The lines of `sweep.csv` for `rows` (without the header, [`COLUMNS`]), `vehicles` the
/// vehicles' names by index.
pub fn rows_csv(rows: &[Row], vehicles: &[String]) -> String {
    csv_lines(
        rows.iter()
            .map(|r| RowOut::new(r, vehicle_name(vehicles, r.combination.vehicle))),
    )
}

fn vehicle_name(vehicles: &[String], k: usize) -> &str {
    vehicles.get(k).map_or("", |s| s.as_str())
}

/// Vehicle names to indices, in the order first seen (rows read back carry names).
#[derive(Default)]
struct VehicleNames(Vec<String>);

impl VehicleNames {
    fn index(&mut self, name: &str) -> usize {
        match self.0.iter().position(|n| n == name) {
            Some(k) => k,
            None => {
                self.0.push(name.to_string());
                self.0.len() - 1
            }
        }
    }
}

/// The summaries of a sweep's blocks of rows as they come, and its counts: what
/// `summary.csv` and `summary.json` are made of, for [`SweepWriter`] and [`summaries_of`].
#[derive(Default)]
struct Tally {
    summaries: Vec<Summary>,
    count: usize,
    failed: usize,
}

impl Tally {
    /// Adds a block (whole groups); its summaries' `summary.csv` lines.
    fn add(&mut self, rows: &[Row], vehicles: &[String]) -> String {
        let block = summarize(rows);
        let text = csv_lines(block.iter().map(|s| SummaryOut::new(s, vehicles)));
        self.count += rows.len();
        self.failed += rows.iter().filter(|r| r.error.is_some()).count();
        self.summaries.extend(block);
        text
    }

    /// `summary.json`.
    fn json(&self, name: &str, vehicles: &[String]) -> String {
        summary_json(name, self.count, self.failed, &self.summaries, vehicles)
    }
}

/// Rows read back in order, their vehicles numbered by name, cut into blocks of whole
/// vehicle and launch time groups, as `sweep` writes them.
#[derive(Default)]
struct ReadBlocks {
    names: VehicleNames,
    block: Vec<Row>,
}

impl ReadBlocks {
    /// Takes the next row and its vehicle's name; returns the block it closes, if any.
    fn push(&mut self, mut row: Row, vehicle: &str) -> Option<Vec<Row>> {
        row.combination.vehicle = self.names.index(vehicle);
        let key = |r: &Row| (r.combination.vehicle, r.combination.launch_s);
        let closed = self
            .block
            .last()
            .is_some_and(|b| key(b) != key(&row))
            .then(|| std::mem::take(&mut self.block));
        self.block.push(row);
        closed
    }

    /// The last block, if any.
    fn finish(&mut self) -> Option<Vec<Row>> {
        (!self.block.is_empty()).then(|| std::mem::take(&mut self.block))
    }
}

/// `summary.json`: the sweep's size and the best launch per vehicle, direction and hotel
/// load.
pub fn summary_json(
    name: &str,
    rows: usize,
    failed: usize,
    summaries: &[Summary],
    vehicles: &[String],
) -> String {
    let best: Vec<serde_json::Value> = best_launches(summaries)
        .into_iter()
        .map(|s| {
            serde_json::json!({
                "vehicle": vehicle_name(vehicles, s.vehicle),
                "direction": s.direction.as_str(),
                "hotel_w": s.hotel_w,
                "launch_s": s.launch_s,
                "p_reach_end": s.p_reach_end,
                "range_q50_m": if s.range_q_m[1].is_nan() { serde_json::Value::Null } else { s.range_q_m[1].into() },
            })
        })
        .collect();
    let members = summaries.iter().map(|s| s.members).max().unwrap_or(0);
    let j = serde_json::json!({
        "name": name,
        "combinations": rows,
        "members": members,
        "failed": failed,
        "best_launches": best,
    });
    format!(
        "{}\n",
        serde_json::to_string_pretty(&j).expect("JSON of plain values")
    )
}

/// A sweep's (or a shard's) files being written to `dir`, block by block: rows are not kept,
/// only the summaries (one per launch time, direction and hotel load). Each block must hold
/// whole groups (all the members of a launch time, direction and hotel load), which blocks of
/// whole launch times do.
pub struct SweepWriter {
    dir: std::path::PathBuf,
    vehicles: Vec<String>,
    rows: crate::output::AtomicFile,
    parquet: crate::sweep_parquet::ParquetRows,
    summary: crate::output::AtomicFile,
    book: Tally,
    /// Last, so that it is dropped after the files: the directory removed when this writer
    /// created it and did not finish.
    dir_guard: DirGuard,
}

/// Removes a directory a writer created, when the writer did not finish (and it is empty:
/// its unfinished files remove themselves first).
struct DirGuard {
    dir: std::path::PathBuf,
    created: bool,
}

impl Drop for DirGuard {
    fn drop(&mut self) {
        if self.created {
            let _ = std::fs::remove_dir(&self.dir);
        }
        crate::output::unregister_unfinished(&self.dir);
    }
}

impl SweepWriter {
    /// Starts writing to `dir` (created if needed), `vehicles` the vehicles' names by index.
    pub fn create(dir: &Path, vehicles: &[String]) -> Result<Self, InputError> {
        let d = dir.display().to_string();
        let created = !dir.exists();
        std::fs::create_dir_all(dir)
            .map_err(|e| InputError::file(&d, format!("cannot create: {e}")))?;
        if created {
            crate::output::register_unfinished(dir, true);
        }
        let dir_guard = DirGuard {
            dir: dir.to_path_buf(),
            created,
        };
        let open = |f: &str, header: &str| -> Result<crate::output::AtomicFile, InputError> {
            let p = dir.join(f);
            let mut a = crate::output::AtomicFile::create(&p).map_err(|e| {
                InputError::file(&p.display().to_string(), format!("cannot write: {e}"))
            })?;
            std::io::Write::write_all(&mut a, format!("{header}\n").as_bytes()).map_err(|e| {
                InputError::file(&p.display().to_string(), format!("cannot write: {e}"))
            })?;
            Ok(a)
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            vehicles: vehicles.to_vec(),
            rows: open("sweep.csv", COLUMNS)?,
            parquet: crate::sweep_parquet::ParquetRows::create(&dir.join("sweep.parquet"))?,
            summary: open("summary.csv", SUMMARY_COLUMNS)?,
            book: Tally::default(),
            dir_guard,
        })
    }

    /// Appends a block of rows (whole groups, in the combinations' order).
    pub fn push(&mut self, rows: &[Row]) -> Result<(), InputError> {
        let io = |e: std::io::Error| {
            InputError::file(
                &self.dir.display().to_string(),
                format!("cannot write: {e}"),
            )
        };
        let text = rows_csv(rows, &self.vehicles);
        std::io::Write::write_all(&mut self.rows, text.as_bytes()).map_err(io)?;
        self.parquet.push(rows, &self.vehicles)?;
        let text = self.book.add(rows, &self.vehicles);
        std::io::Write::write_all(&mut self.summary, text.as_bytes()).map_err(io)?;
        Ok(())
    }

    /// The summaries so far.
    pub fn summaries(&self) -> &[Summary] {
        &self.book.summaries
    }

    /// Finishes the files (`summary.json`, and `shard.json` for a shard).
    pub fn finish(mut self, name: &str, shard: Option<ShardInfo>) -> Result<(), InputError> {
        let d = self.dir.display().to_string();
        let io = |e: std::io::Error| InputError::file(&d, format!("cannot write: {e}"));
        self.rows.commit().map_err(io)?;
        self.parquet.finish()?;
        self.summary.commit().map_err(io)?;
        let put = |f: &str, text: String| {
            let p = self.dir.join(f);
            write_atomic(&p, text).map_err(|e| {
                InputError::file(&p.display().to_string(), format!("cannot write: {e}"))
            })
        };
        put("summary.json", self.book.json(name, &self.vehicles))?;
        match shard {
            Some(s) => put(
                "shard.json",
                format!("{}\n", serde_json::to_string_pretty(&s).expect("JSON")),
            )?,
            // A whole sweep: a shard's record left from an earlier run would make it one.
            None => match std::fs::remove_file(self.dir.join("shard.json")) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(InputError::file(
                        &self.dir.display().to_string(),
                        format!("cannot remove the stale shard.json: {e}"),
                    ))
                }
                _ => {}
            },
        }
        self.dir_guard.created = false;
        Ok(())
    }
}

/// The rows of a `sweep.csv`, read back exactly, one at a time.
pub struct RowReader<R: std::io::Read = std::fs::File> {
    name: String,
    records: csv::DeserializeRecordsIntoIter<R, RowIn>,
    line: usize,
}

impl RowReader {
    /// Opens a `sweep.csv`, checking its columns.
    pub fn open(path: &Path) -> Result<Self, InputError> {
        let name = path.display().to_string();
        let rdr = csv::ReaderBuilder::new()
            .from_path(path)
            .map_err(|e| InputError::file(&name, format!("cannot read: {e}")))?;
        Self::checked(name, rdr)
    }
}

impl<R: std::io::Read> RowReader<R> {
    /// Reads a sweep's rows from `reader` (`sweep.csv`'s text: its header, then the rows;
    /// booleans in any case, as a table written back by a program), `name` naming it in
    /// errors.
    pub fn from_reader(name: &str, reader: R) -> Result<Self, InputError> {
        Self::checked(
            name.to_string(),
            csv::ReaderBuilder::new().from_reader(reader),
        )
    }

    fn checked(name: String, mut rdr: csv::Reader<R>) -> Result<Self, InputError> {
        let headers = rdr
            .headers()
            .map_err(|e| InputError::file(&name, e.to_string()))?
            .iter()
            .collect::<Vec<_>>()
            .join(",");
        if headers != COLUMNS {
            return Err(InputError::file(
                &name,
                format!("not a sweep table: columns {headers}, expected {COLUMNS}"),
            ));
        }
        Ok(Self {
            name,
            records: rdr.into_deserialize(),
            line: 0,
        })
    }

    /// The next row and its vehicle column, or `None` at the end.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> Result<Option<(Row, String)>, InputError> {
        let Some(rec) = self.records.next() else {
            return Ok(None);
        };
        self.line += 1;
        let name = &self.name;
        let i = self.line;
        let rec = rec.map_err(|e| match e.kind() {
            csv::ErrorKind::Deserialize { .. } | csv::ErrorKind::UnequalLengths { .. } => {
                InputError::file(name, format!("row {i}: bad number of columns"))
            }
            _ => InputError::file(name, e.to_string()),
        })?;
        let bad = |what: &str| InputError::file(name, format!("row {i}: bad {what}"));
        let f = |v: &str, what: &str| -> Result<f64, InputError> {
            if v.is_empty() {
                Ok(f64::NAN)
            } else {
                v.parse().map_err(|_| bad(what))
            }
        };
        let u =
            |v: &str, what: &str| -> Result<usize, InputError> { v.parse().map_err(|_| bad(what)) };
        let direction = match rec.direction.as_str() {
            "forward" => Direction::Forward,
            "reverse" => Direction::Reverse,
            _ => return Err(bad("direction")),
        };
        let stop_reason = match rec.stop_reason.as_str() {
            "error" => None,
            other => Some(StopReason::parse(other).ok_or_else(|| bad("stop_reason"))?),
        };
        let mode: &'static str = auv_core::plan::planner::REGISTRY
            .iter()
            .map(|p| p.name)
            .find(|n| *n == rec.mode)
            .ok_or_else(|| bad("mode"))?;
        let row = Row {
            combination: Combination {
                index: u(&rec.combo, "combo")?,
                // The vehicle is its name (returned beside the row): the caller numbers it.
                vehicle: 0,
                launch_s: f(&rec.launch_s, "launch_s")?,
                member: u(&rec.member, "member")?,
                direction,
                hotel_w: None,
            },
            hotel_w: f(&rec.hotel_w, "hotel_w")?,
            mode,
            range_m: f(&rec.range_m, "range_m")?,
            endurance_s: f(&rec.endurance_s, "endurance_s")?,
            energy_used_j: f(&rec.energy_used_j, "energy_used_j")?,
            energy_left_j: f(&rec.energy_left_j, "energy_left_j")?,
            reached_end: rec.reached_end.eq_ignore_ascii_case("true"),
            stop_reason,
            error: (!rec.error.is_empty()).then_some(rec.error),
        };
        Ok(Some((row, rec.vehicle)))
    }
}

/// What `sweep` writes beside `sweep.csv` (`summary.csv`, and `summary.json` for the sweep
/// `sweep_name`), from its rows read back (`text`: `sweep.csv`'s, as a program hands them
/// back; `name` names it in errors). Rows are summarized by whole launch times, as `sweep`
/// does.
pub fn summaries_of(
    name: &str,
    text: &str,
    sweep_name: &str,
) -> Result<(String, String), InputError> {
    let mut reader = RowReader::from_reader(name, text.as_bytes())?;
    let (mut blocks, mut book) = (ReadBlocks::default(), Tally::default());
    let mut csv_text = format!("{SUMMARY_COLUMNS}\n");
    while let Some((row, vehicle)) = reader.next()? {
        if let Some(b) = blocks.push(row, &vehicle) {
            csv_text += &book.add(&b, &blocks.names.0);
        }
    }
    if let Some(b) = blocks.finish() {
        csv_text += &book.add(&b, &blocks.names.0);
    }
    Ok((csv_text, book.json(sweep_name, &blocks.names.0)))
}

/// Joins shard directories into what one process would have written to `out`, reading the
/// shards' rows in turn (row `i` is in shard `i mod n + 1`) and writing them block by block:
/// memory does not grow with the sweep.
pub fn merge(shards: &[&Path], out: &Path) -> Result<(), InputError> {
    let name = match shards.first() {
        Some(d) => {
            let p = d.join("summary.json");
            let text = std::fs::read_to_string(&p).map_err(|e| {
                InputError::file(&p.display().to_string(), format!("cannot read: {e}"))
            })?;
            let j: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| InputError::file(&p.display().to_string(), e.to_string()))?;
            j["name"].as_str().unwrap_or_default().to_string()
        }
        None => {
            return Err(InputError::file(
                "sweep-merge",
                "no shard directories given",
            ))
        }
    };
    let mut plan: Option<ShardInfo> = None;
    let mut by_k: Vec<Option<&Path>> = Vec::new();
    for d in shards {
        let p = d.join("shard.json");
        let text = std::fs::read_to_string(&p).map_err(|e| {
            InputError::file(
                &p.display().to_string(),
                format!("not a shard directory: {e}"),
            )
        })?;
        let s: ShardInfo = serde_json::from_str(&text)
            .map_err(|e| InputError::file(&p.display().to_string(), e.to_string()))?;
        if s.n == 0 || s.k == 0 || s.k > s.n {
            return Err(InputError::file(
                &p.display().to_string(),
                format!("shard {}/{}: a shard is K/N with 1 <= K <= N", s.k, s.n),
            ));
        }
        if let Some(first) = &plan {
            if first.sweep != s.sweep {
                return Err(InputError::file(
                    &p.display().to_string(),
                    format!(
                        "shard {}/{} is of another sweep than shard {}/{} (a different scenario, data file or axis: launch window, members, hotel loads, directions or vehicles; digests {} and {})",
                        s.k,
                        s.n,
                        first.k,
                        first.n,
                        s.sweep.as_deref().unwrap_or("none"),
                        first.sweep.as_deref().unwrap_or("none")
                    ),
                ));
            }
        }
        if let Some(first) = &plan {
            if (first.n, first.total) != (s.n, s.total) {
                return Err(InputError::file(
                    &p.display().to_string(),
                    format!(
                        "shard {}/{} of {} combinations does not belong with shard {}/{} of {}",
                        s.k, s.n, s.total, first.k, first.n, first.total
                    ),
                ));
            }
        }
        if by_k.is_empty() {
            by_k = vec![None; s.n];
        }
        if s.k > by_k.len() || by_k[s.k - 1].is_some() {
            return Err(InputError::file(
                &p.display().to_string(),
                format!("shard {}/{} given twice", s.k, s.n),
            ));
        }
        by_k[s.k - 1] = Some(d);
        plan = Some(s);
    }
    let p = plan.expect("at least one shard");
    // The output may not be one of the inputs (it would be overwritten while read).
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    };
    if let Some(d) = shards.iter().find(|d| same(d, out)) {
        return Err(InputError::file(
            &out.display().to_string(),
            format!(
                "--out is the shard {}: the output must be a directory of its own",
                d.display()
            ),
        ));
    }
    let mut missing: Vec<usize> = (1..=p.n).filter(|k| by_k[k - 1].is_none()).collect();
    if !missing.is_empty() {
        let given = p.n - missing.len();
        missing.truncate(10);
        return Err(InputError::file(
            "sweep-merge",
            format!("{given} of {} shards given; missing {missing:?}", p.n),
        ));
    }
    let mut readers = Vec::with_capacity(p.n);
    for d in by_k.iter().flatten() {
        readers.push(RowReader::open(&d.join("sweep.csv"))?);
    }
    let mut blocks = ReadBlocks::default();
    let mut writer = SweepWriter::create(out, &[])?;
    let short = |i: usize| {
        InputError::file(
            "sweep-merge",
            format!(
                "the shards do not hold the {} combinations numbered 0 to {} (row {i} is missing or out of place)",
                p.total,
                p.total.saturating_sub(1)
            ),
        )
    };
    for i in 0..p.total {
        let (row, vehicle) = readers[i % p.n].next()?.ok_or_else(|| short(i))?;
        if row.combination.index != i {
            return Err(short(i));
        }
        // A plan that did not fail has a range, an endurance and energies.
        let numbers = [
            row.range_m,
            row.endurance_s,
            row.energy_used_j,
            row.energy_left_j,
        ];
        if row.error.is_none() && !numbers.iter().all(|x| x.is_finite()) {
            return Err(InputError::file(
                "sweep-merge",
                format!(
                    "combination {i}: a plan without an error but with a range, endurance or energy that is not a number (a damaged shard?)"
                ),
            ));
        }
        if let Some(b) = blocks.push(row, &vehicle) {
            writer.vehicles.clone_from(&blocks.names.0);
            writer.push(&b)?;
        }
    }
    for r in &mut readers {
        if r.next()?.is_some() {
            return Err(short(p.total));
        }
    }
    if let Some(b) = blocks.finish() {
        writer.vehicles.clone_from(&blocks.names.0);
        writer.push(&b)?;
    }
    writer.finish(&name, None)
}

/// The sweep's figures: the probability of reaching the end against launch time, and the
/// range's 10, 50 and 90 % quantiles against launch time, a line per hotel load and direction.
pub fn sweep_figures(summaries: &[Summary]) -> Vec<crate::plots::Chart> {
    use crate::plots::{Chart, Series};
    let mut groups: Vec<(Direction, f64)> = Vec::new();
    for s in summaries {
        if !groups.contains(&(s.direction, s.hotel_w)) {
            groups.push((s.direction, s.hotel_w));
        }
    }
    let label = |d: Direction, h: f64| format!("{} W, {}", crate::limits::num(h), d.as_str());
    let of = |d: Direction, h: f64| {
        summaries
            .iter()
            .filter(move |s| s.direction == d && s.hotel_w == h)
    };
    let p = groups
        .iter()
        .map(|&(d, h)| {
            Series::new(
                label(d, h),
                of(d, h)
                    .map(|s| (s.launch_s / 3600.0, s.p_reach_end))
                    .collect(),
            )
        })
        .collect();
    let mut range = Vec::new();
    for &(d, h) in &groups {
        for (q, name) in [(0, "q10"), (1, "q50"), (2, "q90")] {
            range.push(Series::new(
                format!("{} {name}", label(d, h)),
                of(d, h)
                    .filter(|s| s.range_q_m[q].is_finite())
                    .map(|s| (s.launch_s / 3600.0, s.range_q_m[q] / 1e3))
                    .collect(),
            ));
        }
    }
    vec![
        Chart {
            name: "sweep_probability".into(),
            title: "Probability of reaching the end with the reserve, over the members".into(),
            x_label: "launch time (h)".into(),
            y_label: "probability".into(),
            series: p,
            equal_axes: false,
        },
        Chart {
            name: "sweep_range".into(),
            title: "Range over the members: 10, 50 and 90 % quantiles".into(),
            x_label: "launch time (h)".into(),
            y_label: "range (km)".into(),
            series: range,
            equal_axes: false,
        },
    ]
}

/// The probability of reaching the end as a heat map over launch time and hotel load, one per
/// direction (`sweep_probability_map`, `..._reverse`).
pub fn sweep_heatmaps(summaries: &[Summary]) -> Vec<crate::plots::Heatmap> {
    let mut dirs: Vec<Direction> = summaries.iter().map(|s| s.direction).collect();
    dirs.sort();
    dirs.dedup();
    let sorted = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    dirs.into_iter()
        .map(|d| {
            let of: Vec<&Summary> = summaries.iter().filter(|s| s.direction == d).collect();
            let x = sorted(of.iter().map(|s| s.launch_s / 3600.0).collect());
            let y = sorted(of.iter().map(|s| s.hotel_w).collect());
            let mut values = vec![f64::NAN; x.len() * y.len()];
            for s in &of {
                let i = x.partition_point(|v| *v < s.launch_s / 3600.0);
                let j = y.partition_point(|v| *v < s.hotel_w);
                values[j * x.len() + i] = s.p_reach_end;
            }
            crate::plots::Heatmap {
                name: match d {
                    Direction::Forward => "sweep_probability_map".into(),
                    Direction::Reverse => "sweep_probability_map_reverse".into(),
                },
                title: format!(
                    "Probability of reaching the end with the reserve ({})",
                    d.as_str()
                ),
                x_label: "launch time (h)".into(),
                y_label: "hotel load (W)".into(),
                x,
                y,
                values,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row written and read back is the same row, whatever its text holds: a vehicle's
    /// name or an error with commas, quotes and line breaks (which used to become spaces).
    #[test]
    fn rows_read_back_exactly_whatever_their_text_holds() {
        let combination = Combination {
            index: 7,
            vehicle: 0,
            launch_s: 1800.5,
            member: 2,
            direction: Direction::Reverse,
            hotel_w: None,
        };
        let ok = Row {
            combination,
            hotel_w: 20.0,
            mode: "optimal",
            range_m: 12_345.678_901_234_5,
            endurance_s: 0.1 + 0.2,
            energy_used_j: 1e-300,
            energy_left_j: 3.0e5,
            reached_end: true,
            stop_reason: Some(StopReason::EndOfPath),
            error: None,
        };
        let failed = Row {
            range_m: f64::NAN,
            reached_end: false,
            stop_reason: None,
            error: Some("the current, \"out of the data\",\r\nat 3 km".into()),
            ..ok.clone()
        };
        let vehicle = "BlueROV2, \"heavy\"\nsecond line".to_string();
        let text = format!(
            "{COLUMNS}\n{}",
            rows_csv(
                &[ok.clone(), failed.clone()],
                std::slice::from_ref(&vehicle)
            )
        );
        let mut r = RowReader::from_reader("t.csv", text.as_bytes()).unwrap();
        for want in [ok, failed] {
            let (got, v) = r.next().unwrap().unwrap();
            assert_eq!(v, vehicle);
            assert_eq!(got.error, want.error);
            assert_eq!(got.stop_reason, want.stop_reason);
            assert_eq!(got.combination, want.combination);
            for (a, b) in [
                (got.range_m, want.range_m),
                (got.endurance_s, want.endurance_s),
            ] {
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "{a} {b}"
                );
            }
            assert_eq!(got.energy_used_j.to_bits(), want.energy_used_j.to_bits());
        }
        assert!(r.next().unwrap().is_none());
        // A row with a column missing names its row.
        let short = format!("{COLUMNS}\n1,0,0,forward,20\n");
        let mut r = RowReader::from_reader("t.csv", short.as_bytes()).unwrap();
        let e = r.next().expect_err("refused").to_string();
        assert!(e.contains("row 1: bad number of columns"), "{e}");
    }
}
