//! Pair lists: `meshbench eval --pairs PAIRS.csv`.
//!
//! A CSV file with a header row and the columns `method`, `pred`, `gt` (required) and
//! `transform`, `stem` (optional), in any order; `#` lines are comments. One line is one pair:
//! any number of predictions per ground truth, per-method ground truths and arbitrary file names
//! work in one run. Paths are relative to the CSV file's folder (absolute paths are kept).
//!
//! * `transform`: applied to the prediction before anything else ([`Mat3::parse`]: nine numbers
//!   row-major, or signed axis letters such as `xzy`, `-x`); empty = identity.
//! * `stem`: the row's name in the reports; default the `pred` path as written, without its
//!   extension. A (method, stem) used twice is refused for the second line.
//!
//! Ground truths are grouped by path (each is loaded and sampled once, and every prediction of
//! it is scored against the same samples); groups keep the order of first appearance, methods
//! too. Files that do not exist are not refused here: their pairs get an error row (a failure of
//! that method), so one bad line never stops the batch.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::corpus::{CorpusItem, ItemSource};
use metrics::align::Mat3;
use crate::eval::pairing::{stem_of, GtGroup, Method, PairSpec, Plan, Unpaired};

const COLUMNS: [&str; 5] = ["method", "pred", "gt", "transform", "stem"];

fn item(base: &Path, written: &str) -> CorpusItem {
    let p = Path::new(written);
    let path: PathBuf = if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    };
    CorpusItem {
        name: written.replace('\\', "/"),
        source: ItemSource::File(path),
        faces_hint: None,
    }
}

/// Reads a pair list into a [`Plan`]. `tokenizer` applies to every method (token-file
/// predictions). Errors (unreadable file, missing column, bad transform, empty list) name the file
/// and the line.
pub fn read_pairs(path: &Path, tokenizer: Option<&str>) -> Result<Plan, String> {
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| format!("{}: {}", path.display(), csv_reason(&e)))?;
    let headers = rdr
        .headers()
        .map_err(|e| format!("{}: {}", path.display(), csv_reason(&e)))?
        .clone();
    let col = |name: &str| headers.iter().position(|h| h.eq_ignore_ascii_case(name));
    for h in headers.iter() {
        if !COLUMNS.iter().any(|c| c.eq_ignore_ascii_case(h)) {
            return Err(format!("{}: line 1: unknown column {h:?} (columns: method, pred, gt, and optionally transform, stem)", path.display()));
        }
    }
    let (Some(cm), Some(cp), Some(cg)) = (col("method"), col("pred"), col("gt")) else {
        return Err(format!(
            "{}: line 1: the header needs the columns method, pred and gt (found: {})",
            path.display(),
            headers.iter().collect::<Vec<_>>().join(", ")
        ));
    };
    let (ct, cs) = (col("transform"), col("stem"));
    let mut plan = Plan::default();
    let mut group_of: BTreeMap<String, usize> = BTreeMap::new();
    let mut used: BTreeMap<(usize, String), u64> = BTreeMap::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| format!("{}: {}", path.display(), csv_reason(&e)))?;
        let line = rec.position().map_or(0, |p| p.line());
        let at = |msg: String| format!("{}: line {line}: {msg}", path.display());
        let get = |c: usize| rec.get(c).unwrap_or("");
        let (method, pred, gt) = (get(cm), get(cp), get(cg));
        if method.is_empty() || pred.is_empty() || gt.is_empty() {
            return Err(at("method, pred and gt must not be empty".into()));
        }
        let transform = match ct.map(get).filter(|t| !t.is_empty()) {
            Some(t) => Some(Mat3::parse(t).map_err(at)?),
            None => None,
        };
        let stem = cs
            .map(get)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .unwrap_or_else(|| stem_of(&pred.replace('\\', "/")));
        let mi = match plan.methods.iter().position(|m| m.name == method) {
            Some(i) => i,
            None => {
                plan.methods.push(Method {
                    name: method.to_string(),
                    tokenizer: tokenizer.map(String::from),
                });
                plan.methods.len() - 1
            }
        };
        let pred_item = item(base, pred);
        if let Some(first) = used.get(&(mi, stem.clone())) {
            plan.unpaired.push(Unpaired {
                side: method.to_string(),
                file: pred_item.source_display(),
                reason: format!(
                    "line {line}: stem {stem:?} of method {method} already used on line {first}"
                ),
            });
            plan.orphan_predictions += 1;
            continue;
        }
        used.insert((mi, stem.clone()), line);
        let gt_item = item(base, gt);
        let g = *group_of.entry(gt_item.source_display()).or_insert_with(|| {
            plan.groups.push(GtGroup {
                key: stem_of(&gt_item.name),
                gt: gt_item.clone(),
                pairs: Vec::new(),
            });
            plan.groups.len() - 1
        });
        plan.groups[g].pairs.push(PairSpec {
            method: mi,
            stem,
            pred: pred_item,
            transform,
        });
    }
    if plan.groups.is_empty() {
        return Err(format!("{}: the pair list has no pairs", path.display()));
    }
    Ok(plan)
}

/// The csv crate's message without a second copy of the path (it names none) but with its line.
fn csv_reason(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::Io(io) => format!("cannot read: {io}"),
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => {
            format!(
                "line {}: {len} fields, the header has {expected_len}",
                pos.as_ref().map_or(0, |p| p.line())
            )
        }
        csv::ErrorKind::Utf8 { pos, .. } => format!(
            "line {}: not UTF-8 text",
            pos.as_ref().map_or(0, |p| p.line())
        ),
        _ => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, text: &str) -> PathBuf {
        let p = dir.join("pairs.csv");
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn many_to_one_per_method_gt_and_order() {
        let d = tempfile::tempdir().unwrap();
        let p = write(
            d.path(),
            "method,pred,gt,transform\n# comment\nbpt,bpt/pc_cond_003.ply,bpt/003.ply,xzy\nbpt,bpt/pc_cond_003b.ply,bpt/003.ply,\nfast,fast/a.obj,fast/cond/003.ply,-x\n",
        );
        let plan = read_pairs(&p, None).unwrap();
        assert_eq!(
            plan.methods
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>(),
            ["bpt", "fast"]
        );
        assert_eq!(plan.groups.len(), 2);
        assert_eq!(plan.groups[0].pairs.len(), 2);
        assert_eq!(plan.groups[0].key, "bpt/003");
        assert_eq!(plan.groups[0].pairs[0].stem, "bpt/pc_cond_003");
        assert_eq!(
            plan.groups[0].pairs[0].transform.unwrap().to_string(),
            "xzy"
        );
        assert!(plan.groups[0].pairs[1].transform.is_none());
        assert_eq!(
            plan.groups[1].pairs[0].transform.unwrap().to_string(),
            "-xyz"
        );
        assert_eq!(
            plan.groups[0].gt.source,
            ItemSource::File(d.path().join("bpt/003.ply"))
        );
    }

    #[test]
    fn refusals_name_file_and_line_once() {
        let d = tempfile::tempdir().unwrap();
        let p = write(d.path(), "method,pred\na,b\n");
        let e = read_pairs(&p, None).unwrap_err();
        assert!(
            e.ends_with(
                "line 1: the header needs the columns method, pred and gt (found: method, pred)"
            ),
            "{e}"
        );
        let p = write(d.path(), "method,pred,gt,transfrom\na,b,c,x\n");
        assert!(read_pairs(&p, None)
            .unwrap_err()
            .contains("line 1: unknown column \"transfrom\""));
        let p = write(d.path(), "method,pred,gt,transform\na,b,c,xq\n");
        let e = read_pairs(&p, None).unwrap_err();
        assert!(e.contains("pairs.csv: line 2: transform \"xq\""), "{e}");
        assert_eq!(e.matches("pairs.csv").count(), 1);
        let p = write(d.path(), "method,pred,gt\na,b,c\nd,e\n");
        let e = read_pairs(&p, None).unwrap_err();
        assert!(
            e.ends_with("pairs.csv: line 3: 2 fields, the header has 3"),
            "{e}"
        );
        let p = write(d.path(), "method,pred,gt\n");
        assert!(read_pairs(&p, None)
            .unwrap_err()
            .ends_with("the pair list has no pairs"));
        let e = read_pairs(&d.path().join("nope.csv"), None).unwrap_err();
        assert_eq!(e.matches("nope.csv").count(), 1, "{e}");
    }

    #[test]
    fn duplicate_stems_are_listed_not_scored() {
        let d = tempfile::tempdir().unwrap();
        let p = write(
            d.path(),
            "method,pred,gt,stem\na,x.obj,g.ply,s\na,y.obj,g.ply,s\nb,y.obj,g.ply,s\n",
        );
        let plan = read_pairs(&p, None).unwrap();
        assert_eq!(plan.pairs(), 2);
        assert_eq!(plan.orphan_predictions, 1);
        assert!(
            plan.unpaired[0]
                .reason
                .contains("line 3: stem \"s\" of method a already used on line 2"),
            "{:?}",
            plan.unpaired
        );
    }
}
