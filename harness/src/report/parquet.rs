//! Parquet via polars: one polars column per table column (Float64 / Int64 / String / Boolean,
//! nulls kept), zstd-compressed.

use polars::prelude::{Column as PlColumn, DataFrame, ParquetCompression, ParquetWriter as PlParquetWriter};

use super::{ColumnData, Format, ReportError, Table, TableWriter};

pub struct ParquetWriter;

impl TableWriter for ParquetWriter {
    fn format(&self) -> Format {
        Format::Parquet
    }
    fn serialize(&self, table: &Table) -> Result<Vec<u8>, ReportError> {
        let enc = |e: polars::error::PolarsError| ReportError::Encode { format: "parquet", message: e.to_string() };
        let mut df = to_dataframe(table).map_err(enc)?;
        let mut buf = Vec::new();
        PlParquetWriter::new(&mut buf).with_compression(ParquetCompression::Zstd(None)).finish(&mut df).map_err(enc)?;
        Ok(buf)
    }
}

/// The table as a polars DataFrame.
pub fn to_dataframe(table: &Table) -> polars::error::PolarsResult<DataFrame> {
    let columns = table
        .columns()
        .iter()
        .map(|c| {
            let name = c.name.as_str().into();
            match &c.data {
                ColumnData::F64(v) => PlColumn::new(name, v),
                ColumnData::I64(v) => PlColumn::new(name, v),
                ColumnData::Str(v) => PlColumn::new(name, v),
                ColumnData::Bool(v) => PlColumn::new(name, v),
            }
        })
        .collect();
    DataFrame::new(table.n_rows(), columns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{Kind, Value};
    use polars::prelude::{ParquetReader, SerReader};

    #[test]
    fn round_trips_through_polars() {
        let mut t = Table::new(&[("name", Kind::Str), ("x", Kind::F64), ("n", Kind::I64), ("ok", Kind::Bool)]).unwrap();
        t.push_row(vec!["a".into(), 0.1.into(), 7usize.into(), true.into()]).unwrap();
        t.push_row(vec![Value::Null, f64::NAN.into(), Value::Null, false.into()]).unwrap();
        t.push_row(vec!["c|d".into(), Value::Null, (-3i64).into(), Value::Null]).unwrap();
        let bytes = ParquetWriter.serialize(&t).unwrap();
        assert_eq!(&bytes[..4], b"PAR1");
        let df = ParquetReader::new(std::io::Cursor::new(bytes)).finish().unwrap();
        assert_eq!(df.shape(), (3, 4));
        let x = df.column("x").unwrap().f64().unwrap();
        assert_eq!(x.get(0), Some(0.1));
        assert!(x.get(1).unwrap().is_nan());
        assert_eq!(x.get(2), None);
        let n = df.column("n").unwrap().i64().unwrap();
        assert_eq!((n.get(0), n.get(1), n.get(2)), (Some(7), None, Some(-3)));
        let name = df.column("name").unwrap().str().unwrap();
        assert_eq!((name.get(0), name.get(1), name.get(2)), (Some("a"), None, Some("c|d")));
        let ok = df.column("ok").unwrap().bool().unwrap();
        assert_eq!((ok.get(0), ok.get(1), ok.get(2)), (Some(true), Some(false), None));
    }
}
