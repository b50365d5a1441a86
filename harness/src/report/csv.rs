//! CSV (RFC 4180, via the csv crate) with a header row.
//!
//! Machine-facing, so full precision: f64 cells use Rust's shortest round-trip form (`{:?}`:
//! `0.1`, `1.0`, `1e-7`), which pandas/polars/R parse back bit-exactly; NaN is `NaN`,
//! infinities `inf`/`-inf`; null is an empty field; bools are `true`/`false`. `decimals` is ignored.

use super::{Format, ReportError, Table, TableWriter, Value};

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
        let enc = |e: csv::Error| ReportError::Encode { format: "csv", message: e.to_string() };
        let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
        w.write_record(table.columns().iter().map(|c| c.name.as_str())).map_err(enc)?;
        for r in 0..table.n_rows() {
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
        w.into_inner().map_err(|e| ReportError::Encode { format: "csv", message: e.to_string() })
    }
}
