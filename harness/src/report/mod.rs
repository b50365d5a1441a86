//! Report writers, one per format behind one trait (the shape of hyperfine's `export`): every
//! writer takes the same [`Table`] and returns bytes; [`write_table`] puts them in files ([`writer`] picks the writer of a format).
//!
//! * [`markdown`] — GitHub-flavoured table for humans (respects per-column decimals).
//! * [`csv`] — RFC 4180 via the csv crate, full precision.
//! * [`json`] — an array of row objects.
//! * [`parquet`] — via polars (run rows are streamed to Parquet by [`crate::record`], also with polars).
//! * [`plot`] — charts via plotters (PNG and SVG, embedded DejaVu Sans); not a table writer.

pub mod csv;
pub mod json;
pub mod markdown;
pub mod parquet;
pub mod plot;
pub mod table;
mod write;

use std::path::PathBuf;

pub use table::{Column, ColumnData, Kind, Table, TableError, Value};
pub use write::{write_table, writer};

/// A table file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    Markdown,
    Csv,
    Json,
    Parquet,
}

impl Format {
    pub const ALL: [Format; 4] = [Format::Markdown, Format::Csv, Format::Json, Format::Parquet];

    /// File extension without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Markdown => "md",
            Format::Csv => "csv",
            Format::Json => "json",
            Format::Parquet => "parquet",
        }
    }
}

/// Why a report could not be produced.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{format} writer: {message}")]
    Encode { format: &'static str, message: String },
    #[error("plot {path}: {message}")]
    Plot { path: PathBuf, message: String },
    #[error(transparent)]
    Table(#[from] TableError),
}

/// One output format for tables.
pub trait TableWriter {
    fn format(&self) -> Format;
    /// The complete file contents for `table`. Contract: deterministic (same table, same bytes).
    fn serialize(&self, table: &Table) -> Result<Vec<u8>, ReportError>;
}
