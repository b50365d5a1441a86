//! Picking a format's writer and putting a table into files.

use std::path::{Path, PathBuf};

use super::{csv, json, markdown, parquet, Format, ReportError, Table, TableWriter};

/// The writer for `format`.
pub fn writer(format: Format) -> Box<dyn TableWriter> {
    match format {
        Format::Markdown => Box::new(markdown::MarkdownWriter),
        Format::Csv => Box::new(csv::CsvWriter),
        Format::Json => Box::new(json::JsonWriter),
        Format::Parquet => Box::new(parquet::ParquetWriter),
    }
}

/// Writes `table` as `dir/stem.<ext>` for each format (creating `dir`) and returns the paths.
pub fn write_table(table: &Table, dir: &Path, stem: &str, formats: &[Format]) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io { path: dir.to_path_buf(), source })?;
    let mut written = Vec::with_capacity(formats.len());
    for f in formats {
        let bytes = writer(*f).serialize(table)?;
        let path = dir.join(format!("{stem}.{}", f.extension()));
        std::fs::write(&path, bytes).map_err(|source| ReportError::Io { path: path.clone(), source })?;
        written.push(path);
    }
    Ok(written)
}
