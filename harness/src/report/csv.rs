//! CSV (RFC 4180, via the csv crate) with a header row.
//!
//! Machine-facing, so full precision: f64 cells use Rust's shortest round-trip form (`{:?}`:
//! `0.1`, `1.0`, `1e-7`), which pandas/polars/R parse back bit-exactly; NaN is `NaN`,
//! infinities `inf`/`-inf`; null is an empty field; bools are `true`/`false`. `decimals` is ignored.

use rayon::prelude::*;

use super::{Format, ReportError, Table, TableWriter, Value};

/// Rows per block of [`CsvWriter`]'s parallel formatting.
const ROWS_PER_BLOCK: usize = 2048;

/// The CSV bytes of `table`'s header (`rows` `None`) or of its rows in `rows`.
fn records(table: &Table, rows: Option<std::ops::Range<usize>>) -> Result<Vec<u8>, ReportError> {
    let enc = |e: csv::Error| ReportError::Encode { format: "csv", message: e.to_string() };
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    match rows {
        None => w.write_record(table.columns().iter().map(|c| c.name.as_str())).map_err(enc)?,
        Some(rows) => {
            for r in rows {
                let row: Vec<String> = (0..table.columns().len())
                    .map(|i| match table.cell(r, i) {
                        Value::Null => String::new(),
                        Value::F64(x) => f64_cell(x),
                        Value::I64(x) => x.to_string(),
                        Value::Bool(b) => b.to_string(),
                        Value::Str(s) => s,
                    })
                    .collect();
                w.write_record(&row).map_err(enc)?;
            }
        }
    }
    w.into_inner().map_err(|e| ReportError::Encode { format: "csv", message: e.to_string() })
}

pub struct CsvWriter;

/// An f64 as every CSV meshbench writes it (report tables and run rows alike): shortest
/// round-trip form, `NaN`, `inf`, `-inf`.
pub fn f64_cell(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:?}")
    }
}

impl TableWriter for CsvWriter {
    fn format(&self) -> Format {
        Format::Csv
    }
    fn serialize(&self, table: &Table) -> Result<Vec<u8>, ReportError> {
        let mut out = records(table, None)?;
        // Blocks of rows are formatted on every core and joined in order: a record's bytes depend
        // on that record alone, so the file is the one a single writer makes.
        let blocks: Vec<Result<Vec<u8>, ReportError>> = (0..table.n_rows())
            .step_by(ROWS_PER_BLOCK)
            .collect::<Vec<usize>>()
            .into_par_iter()
            .map(|start| records(table, Some(start..(start + ROWS_PER_BLOCK).min(table.n_rows()))))
            .collect();
        for b in blocks {
            out.extend(b?);
        }
        Ok(out)
    }
}
