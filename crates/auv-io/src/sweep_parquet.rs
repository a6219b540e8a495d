//! `sweep.parquet`: the rows of `sweep.csv` as an Apache Parquet file (the `parquet` crate,
//! uncompressed), for tools that read columns (pandas, Polars, DuckDB, Spark, R's arrow).
//! The same columns and values as the CSV, at full precision; an empty CSV field (no value:
//! a failed plan's range) is a null. Rows are written in row groups of [`GROUP_ROWS`],
//! whatever the blocks they are pushed in, so that a merged sweep is byte for byte one
//! process's.

use crate::InputError;
use auv_core::plan::sweep::Row;
use auv_core::plan::StopReason;
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Rows per row group.
pub const GROUP_ROWS: usize = 8192;

/// The file's schema: `sweep.csv`'s columns.
const SCHEMA: &str = "message sweep {
  REQUIRED INT64 combo;
  REQUIRED DOUBLE launch_s;
  REQUIRED INT64 member;
  REQUIRED BYTE_ARRAY direction (UTF8);
  REQUIRED DOUBLE hotel_w;
  REQUIRED BYTE_ARRAY vehicle (UTF8);
  REQUIRED BYTE_ARRAY mode (UTF8);
  OPTIONAL DOUBLE range_m;
  OPTIONAL DOUBLE endurance_s;
  OPTIONAL DOUBLE energy_used_j;
  OPTIONAL DOUBLE energy_left_j;
  REQUIRED BOOLEAN reached_end;
  REQUIRED BYTE_ARRAY stop_reason (UTF8);
  OPTIONAL BYTE_ARRAY error (UTF8);
}";

/// `sweep.parquet` being written (to a temporary name, renamed by [`ParquetRows::finish`]).
pub struct ParquetRows {
    /// `None` once finished.
    writer: Option<SerializedFileWriter<std::fs::File>>,
    pending: Vec<(Row, String)>,
    tmp: PathBuf,
    path: PathBuf,
}

fn err(path: &Path, e: impl std::fmt::Display) -> InputError {
    InputError::file(&path.display().to_string(), format!("cannot write: {e}"))
}

impl ParquetRows {
    /// Starts `path`.
    pub fn create(path: &Path) -> Result<Self, InputError> {
        let schema = Arc::new(parse_message_type(SCHEMA).map_err(|e| err(path, e))?);
        let props = Arc::new(
            WriterProperties::builder()
                .set_created_by(format!("auv-energy {}", env!("CARGO_PKG_VERSION")))
                .build(),
        );
        let tmp = path.with_extension("parquet.partial");
        let file = std::fs::File::create(&tmp).map_err(|e| err(path, e))?;
        crate::output::register_unfinished(&tmp, false);
        let writer = SerializedFileWriter::new(file, schema, props).map_err(|e| err(path, e))?;
        Ok(Self {
            writer: Some(writer),
            pending: Vec::new(),
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// Appends rows, `vehicles` naming their vehicles by index.
    pub fn push(&mut self, rows: &[Row], vehicles: &[String]) -> Result<(), InputError> {
        for r in rows {
            let v = vehicles
                .get(r.combination.vehicle)
                .cloned()
                .unwrap_or_default();
            self.pending.push((r.clone(), v));
            if self.pending.len() == GROUP_ROWS {
                self.flush()?;
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), InputError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let rows = std::mem::take(&mut self.pending);
        let path = self.path.clone();
        let e = |x: parquet::errors::ParquetError| err(&path, x);
        let mut group = self
            .writer
            .as_mut()
            .expect("not finished")
            .next_row_group()
            .map_err(e)?;
        let text = |s: &str| ByteArray::from(s.as_bytes().to_vec());
        let mut k = 0;
        while let Some(mut col) = group.next_column().map_err(e)? {
            let ints = |f: fn(&Row) -> usize| -> Vec<i64> {
                rows.iter().map(|(r, _)| f(r) as i64).collect()
            };
            let doubles =
                |f: fn(&Row) -> f64| -> Vec<f64> { rows.iter().map(|(r, _)| f(r)).collect() };
            let strings = |f: &dyn Fn(&(Row, String)) -> String| -> Vec<ByteArray> {
                rows.iter().map(|x| text(&f(x))).collect()
            };
            // A NaN is no value: a null.
            let optional = |f: fn(&Row) -> f64| -> (Vec<f64>, Vec<i16>) {
                let all: Vec<f64> = rows.iter().map(|(r, _)| f(r)).collect();
                (
                    all.iter().copied().filter(|v| !v.is_nan()).collect(),
                    all.iter().map(|v| i16::from(!v.is_nan())).collect(),
                )
            };
            match k {
                0 => {
                    col.typed::<Int64Type>()
                        .write_batch(&ints(|r| r.combination.index), None, None)
                }
                1 => col.typed::<DoubleType>().write_batch(
                    &doubles(|r| r.combination.launch_s),
                    None,
                    None,
                ),
                2 => col.typed::<Int64Type>().write_batch(
                    &ints(|r| r.combination.member),
                    None,
                    None,
                ),
                3 => col.typed::<ByteArrayType>().write_batch(
                    &strings(&|(r, _)| r.combination.direction.as_str().to_string()),
                    None,
                    None,
                ),
                4 => col
                    .typed::<DoubleType>()
                    .write_batch(&doubles(|r| r.hotel_w), None, None),
                5 => col.typed::<ByteArrayType>().write_batch(
                    &strings(&|(_, v)| v.clone()),
                    None,
                    None,
                ),
                6 => col.typed::<ByteArrayType>().write_batch(
                    &strings(&|(r, _)| r.mode.to_string()),
                    None,
                    None,
                ),
                7..=10 => {
                    let f: fn(&Row) -> f64 = match k {
                        7 => |r| r.range_m,
                        8 => |r| r.endurance_s,
                        9 => |r| r.energy_used_j,
                        _ => |r| r.energy_left_j,
                    };
                    let (values, defs) = optional(f);
                    col.typed::<DoubleType>()
                        .write_batch(&values, Some(&defs), None)
                }
                11 => {
                    let b: Vec<bool> = rows.iter().map(|(r, _)| r.reached_end).collect();
                    col.typed::<BoolType>().write_batch(&b, None, None)
                }
                12 => col.typed::<ByteArrayType>().write_batch(
                    &strings(&|(r, _)| StopReason::name_or_error(r.stop_reason).to_string()),
                    None,
                    None,
                ),
                _ => {
                    let values: Vec<ByteArray> = rows
                        .iter()
                        .filter_map(|(r, _)| r.error.as_deref().map(text))
                        .collect();
                    let defs: Vec<i16> = rows
                        .iter()
                        .map(|(r, _)| i16::from(r.error.is_some()))
                        .collect();
                    col.typed::<ByteArrayType>()
                        .write_batch(&values, Some(&defs), None)
                }
            }
            .map_err(e)?;
            col.close().map_err(e)?;
            k += 1;
        }
        group.close().map_err(e)?;
        Ok(())
    }

    /// Writes the last row group and the footer, and puts the file in place.
    pub fn finish(mut self) -> Result<(), InputError> {
        self.flush()?;
        let path = self.path.clone();
        let writer = self.writer.take().expect("finished once");
        writer.close().map_err(|e| err(&path, e))?;
        crate::output::unregister_unfinished(&self.tmp);
        std::fs::rename(&self.tmp, &path).map_err(|e| err(&path, e))
    }
}

impl Drop for ParquetRows {
    /// An unfinished file (a failed or interrupted sweep) leaves nothing behind.
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
            crate::output::unregister_unfinished(&self.tmp);
        }
    }
}
