//! Point-cloud text reader for `.xyz`, `.txt` and `.pts`: one point per line, columns separated
//! by whitespace or commas (or both), the first three columns are x y z and every further column
//! (normals, colours, intensities) is ignored and counted in
//! [`LoadReport::ignored_columns`](super::LoadReport). Blank lines and `#` comments (whole-line or
//! trailing) are skipped, as is a UTF-8 byte-order mark at the start of the file.
//!
//! The `.pts` variant of laser scanners starts with a single count line (`12345`); a first data
//! line that holds exactly one integer is taken as that count, checked against the number of
//! points read (a mismatch is a warning, not an error: files are often cut by hand).
//!
//! Every line must have the same number of columns as the first data line, so a file whose
//! columns shift (a stray field, a truncated last line) is refused at the line where it happens.

use std::path::Path;

use super::{read_all, Format, LoadError, LoadReport, Loaded, Location};
use crate::{Geometry, PointCloud};

pub(crate) fn load(path: &Path) -> Result<Loaded, LoadError> {
    let data = read_all(path)?;
    parse(path, &data)
}

fn fields(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
}

pub(crate) fn parse(path: &Path, data: &[u8]) -> Result<Loaded, LoadError> {
    let data = data.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(data);
    let text = std::str::from_utf8(data).map_err(|e| {
        // Report the line of the first invalid byte.
        let line = 1 + data[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64;
        LoadError::Parse {
            path: path.to_path_buf(),
            at: Location::Line(line),
            message: "not UTF-8 text".into(),
        }
    })?;
    let perr = |line: usize, message: String| LoadError::Parse {
        path: path.to_path_buf(),
        at: Location::Line(line as u64 + 1),
        message,
    };
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut columns: Option<usize> = None;
    let mut declared: Option<(usize, u64)> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("");
        let cols: Vec<&str> = fields(line).collect();
        if cols.is_empty() {
            continue;
        }
        if columns.is_none() && declared.is_none() && points.is_empty() && cols.len() == 1 {
            let n = cols[0].parse::<u64>().map_err(|_| {
                perr(
                    i,
                    format!(
                        "expected at least 3 columns (x y z), found 1 ({:?})",
                        cols[0]
                    ),
                )
            })?;
            declared = Some((i, n));
            continue;
        }
        match columns {
            None => {
                if cols.len() < 3 {
                    return Err(perr(
                        i,
                        format!("expected at least 3 columns (x y z), found {}", cols.len()),
                    ));
                }
                columns = Some(cols.len());
            }
            Some(c) if c != cols.len() => {
                return Err(perr(
                    i,
                    format!("{} columns, but the first point has {c}", cols.len()),
                ));
            }
            Some(_) => {}
        }
        let mut p = [0.0f64; 3];
        for (k, pk) in p.iter_mut().enumerate() {
            let v: f64 = cols[k].parse().map_err(|_| {
                perr(
                    i,
                    format!("column {}: {:?} is not a number", k + 1, cols[k]),
                )
            })?;
            if !v.is_finite() {
                return Err(LoadError::NonFinite {
                    path: path.to_path_buf(),
                    at: Location::Line(i as u64 + 1),
                    value: cols[k].to_string(),
                });
            }
            *pk = v;
        }
        points.push(p);
    }
    if points.is_empty() {
        return Err(LoadError::NoGeometry {
            path: path.to_path_buf(),
            reason: "no point lines (x y z ...)".into(),
        });
    }
    let mut report = LoadReport::new(Format::Xyz);
    report.vertices_read = points.len();
    report.ignored_columns = columns.unwrap_or(3) - 3;
    if let Some((line, n)) = declared {
        if n != points.len() as u64 {
            report.warnings.push(format!(
                "line {}: count line says {n} points, the file has {}",
                line + 1,
                points.len()
            ));
        }
    }
    Ok(Loaded {
        geometry: Geometry::Points(PointCloud { points }),
        report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(text: &str) -> Result<Loaded, LoadError> {
        parse(Path::new("c.xyz"), text.as_bytes())
    }

    #[test]
    fn columns_comments_bom_and_separators() {
        let l = p("\u{feff}# header\n1 2 3 0 0 1\n\n4,5,6, 0,1,0 # trailing\n  7\t8  9 1 0 0\n")
            .unwrap();
        assert_eq!(
            l.geometry.positions(),
            &[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]
        );
        assert_eq!(l.report.ignored_columns, 3);
        assert_eq!(l.report.format, Format::Xyz);
        let l = p("1 2 3\r\n4 5 6\r\n").unwrap();
        assert_eq!(l.report.ignored_columns, 0);
        assert_eq!(l.geometry.positions().len(), 2);
    }

    #[test]
    fn pts_count_line() {
        let l = p("2\n1 2 3 9\n4 5 6 9\n").unwrap();
        assert_eq!(l.geometry.positions().len(), 2);
        assert!(l.report.warnings.is_empty());
        let l = p("3\n1 2 3\n4 5 6\n").unwrap();
        assert_eq!(
            l.report.warnings,
            vec!["line 1: count line says 3 points, the file has 2".to_string()]
        );
    }

    #[test]
    fn malformed_files_name_the_line_once() {
        let e = p("1 2 3\n4 5\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.xyz: line 2: 2 columns, but the first point has 3"
        );
        let e = p("1 2\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.xyz: line 1: expected at least 3 columns (x y z), found 2"
        );
        let e = p("1 2 3\n1 x 3\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.xyz: line 2: column 2: \"x\" is not a number"
        );
        let e = p("1 2 nan\n").unwrap_err();
        assert_eq!(e.to_string(), "c.xyz: line 1: non-finite coordinate nan");
        let e = p("# only a comment\n\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "c.xyz: no geometry: no point lines (x y z ...)"
        );
        let e = parse(Path::new("c.xyz"), b"1 2 3\n\xff\xfe 1 2\n").unwrap_err();
        assert_eq!(e.to_string(), "c.xyz: line 2: not UTF-8 text");
        let e = p("abc\n").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("c.xyz: line 1: expected at least 3 columns"),
            "{e}"
        );
        // The path appears exactly once.
        assert_eq!(e.to_string().matches("c.xyz").count(), 1);
    }
}
