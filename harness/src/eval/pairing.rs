//! Pairing ground truth with predictions: by stem (`--gt` + `--pred`) or by a pair list
//! (`--pairs PAIRS.csv`, [`crate::eval::pairlist`]).
//!
//! A file's stem is its corpus name (path relative to the corpus root, `/` separators) without
//! the last extension, so `chairs/a.obj` pairs with `chairs/a.ply`; a token file's stem also
//! loses a `.<tokenizer>[.<protocol>]` suffix (`a.nautilus.reference.json` → `a`), the names
//! `meshbench tokenize --out` writes. Builtin meshes have no extension: their name is the stem.
//! A single file after `--gt` is a one-item corpus; a single file after `--pred` pairs with a
//! one-item ground truth whatever the names, else by stem.
//!
//! Nothing is dropped silently, and nothing is counted twice: a ground truth that no method
//! predicted, or that some methods did not, is listed once in [`Plan::unpaired`] (side `gt`, the
//! methods named) and counted in [`Plan::gt_without_prediction`], not scored as a failure; every
//! prediction without a ground truth, and every second file with an already-used stem, is listed
//! too and counted in [`Plan::orphan_predictions`] (the command prints one error line each).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::batch::Shard;
use crate::corpus::{CorpusItem, ItemSource};
use metrics::align::Mat3;
use crate::spec::{resolve, CorpusSpec};

/// One `--pred NAME=DIR` (or `NAME=FILE`).
#[derive(Clone, Debug, PartialEq)]
pub struct MethodInput {
    pub name: String,
    /// A folder of predictions, or a single prediction file.
    pub dir: PathBuf,
    /// Set for token-file predictions: the tokenizer whose decoder reads them.
    pub tokenizer: Option<String>,
}

impl MethodInput {
    /// Parses `NAME=DIR`. Contract: NAME is non-empty, has no `/`, and DIR is non-empty.
    pub fn parse(arg: &str, tokenizer: Option<&str>) -> Result<MethodInput, String> {
        let (name, dir) = arg.split_once('=').ok_or_else(|| format!("--pred {arg:?}: expected NAME=DIR"))?;
        if name.is_empty() || dir.is_empty() || name.contains(['/', '\\']) {
            return Err(format!("--pred {arg:?}: expected NAME=DIR with a non-empty NAME without '/'"));
        }
        Ok(MethodInput { name: name.to_string(), dir: PathBuf::from(dir), tokenizer: tokenizer.map(String::from) })
    }
}

/// A file that takes part in no pair.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Unpaired {
    /// `gt` or the method name.
    pub side: String,
    pub file: String,
    pub reason: String,
}

/// The predictions of one method, keyed by stem (the form suites build for [`crate::eval::rows::evaluate_stem`]).
#[derive(Clone, Debug)]
pub struct MethodPlan {
    pub input: MethodInput,
    pub preds: BTreeMap<String, CorpusItem>,
}

/// A method as the reports name it.
#[derive(Clone, Debug, PartialEq)]
pub struct Method {
    pub name: String,
    /// Token-file predictions: the tokenizer whose decoder reads them.
    pub tokenizer: Option<String>,
}

/// One prediction to score against its group's ground truth.
#[derive(Clone, Debug, PartialEq)]
pub struct PairSpec {
    /// Index into [`Plan::methods`].
    pub method: usize,
    /// The row's name (`stem` column of rows.csv).
    pub stem: String,
    pub pred: CorpusItem,
    /// Applied to the prediction's coordinates before anything else (pair-list `transform`).
    pub transform: Option<Mat3>,
}

/// One ground truth (loaded once) and every prediction scored against it.
#[derive(Clone, Debug, PartialEq)]
pub struct GtGroup {
    /// What the pair seed is derived from (`seed_for(seed, key)`): the ground truth's stem, so
    /// every prediction of this ground truth is scored against the same ground-truth samples.
    pub key: String,
    pub gt: CorpusItem,
    pub pairs: Vec<PairSpec>,
}

/// What `eval` will compute.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plan {
    pub methods: Vec<Method>,
    /// Ground truths in corpus (or pair-list) order.
    pub groups: Vec<GtGroup>,
    pub unpaired: Vec<Unpaired>,
    /// Ground truths listed in `unpaired` because a method has no prediction for them.
    pub gt_without_prediction: usize,
    /// Predictions listed in `unpaired` (no ground truth, or a duplicate stem).
    pub orphan_predictions: usize,
}

impl Plan {
    /// Keeps the first `n` ground truths (suites' `limit`).
    pub fn truncate(&mut self, n: usize) {
        self.groups.truncate(n);
    }
    /// Number of pairs to score.
    pub fn pairs(&self) -> usize {
        self.groups.iter().map(|g| g.pairs.len()).sum()
    }
}

/// `--gt` / `--pred` after the command line: a corpus, or a single file.
#[derive(Clone, Debug)]
pub enum Source {
    Corpus(CorpusSpec),
    File(PathBuf),
}

impl Source {
    /// A `.toml` file is a corpus spec; any other file a one-item corpus; a folder or `builtin`
    /// as [`CorpusSpec::from_cli_arg`].
    pub fn from_cli_arg(arg: &str) -> Result<Source, String> {
        let p = Path::new(arg);
        let is_toml = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        if p.is_file() && !is_toml {
            return Ok(Source::File(p.to_path_buf()));
        }
        CorpusSpec::from_cli_arg(Some(arg)).map(Source::Corpus).map_err(|e| e.to_string())
    }

    fn items(&self) -> Result<Vec<CorpusItem>, String> {
        match self {
            Source::Corpus(spec) => resolve(spec).map_err(|e| e.to_string()),
            Source::File(p) => Ok(vec![single_file_item(p)]),
        }
    }

    /// How reports name the ground truth.
    pub fn display(&self) -> String {
        match self {
            Source::Corpus(spec) => spec.origin_display(),
            Source::File(p) => p.display().to_string(),
        }
    }
}

/// A file given alone: its name (hence its stem) is its file name.
fn single_file_item(p: &Path) -> CorpusItem {
    let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string());
    CorpusItem { name, source: ItemSource::File(p.to_path_buf()), faces_hint: None }
}

/// `name` without its last extension (only in the last path component).
pub fn stem_of(name: &str) -> String {
    let cut = name.rfind('/').map_or(0, |i| i + 1);
    match name[cut..].rfind('.') {
        Some(dot) if dot > 0 => name[..cut + dot].to_string(),
        _ => name.to_string(),
    }
}

/// Stem of a token file: [`stem_of`], then a trailing `.<tokenizer>.<protocol>` or `.<tokenizer>`.
pub fn token_stem_of(name: &str, tokenizer: &str) -> String {
    let s = stem_of(name);
    for protocol in ["reference", "common"] {
        if let Some(base) = s.strip_suffix(&format!(".{tokenizer}.{protocol}")) {
            return base.to_string();
        }
    }
    s.strip_suffix(&format!(".{tokenizer}")).map(String::from).unwrap_or(s)
}

fn index(items: Vec<CorpusItem>, side: &str, stem: impl Fn(&str) -> String, unpaired: &mut Vec<Unpaired>) -> BTreeMap<String, CorpusItem> {
    let mut map: BTreeMap<String, CorpusItem> = BTreeMap::new();
    for item in items {
        let s = stem(&item.name);
        if let Some(first) = map.get(&s) {
            unpaired.push(Unpaired {
                side: side.to_string(),
                file: item.source_display(),
                reason: format!("duplicate stem {s:?} (already paired: {})", first.source_display()),
            });
        } else {
            map.insert(s, item);
        }
    }
    map
}

/// The ground truths in order, duplicates of a stem listed in `unpaired`, shard applied.
fn gt_list(items: Vec<CorpusItem>, shard: Option<Shard>, unpaired: &mut Vec<Unpaired>) -> (Vec<(String, CorpusItem)>, BTreeMap<String, String>) {
    let mut seen = BTreeMap::new();
    let mut list = Vec::new();
    for item in items {
        let s = stem_of(&item.name);
        if let Some(first) = seen.get(&s) {
            unpaired.push(Unpaired { side: "gt".into(), file: item.source_display(), reason: format!("duplicate stem {s:?} (already paired: {first})") });
            continue;
        }
        seen.insert(s.clone(), item.source_display());
        if shard.is_none_or(|sh| sh.contains(&s)) {
            list.push((s, item));
        }
    }
    (list, seen)
}

/// Resolves each method's predictions (a folder, or a single file) and indexes them by stem.
/// `single_gt` is the stem of a one-item ground truth: a single-file prediction pairs with it.
pub fn method_plans(methods: &[MethodInput], single_gt: Option<&str>, unpaired: &mut Vec<Unpaired>) -> Result<Vec<MethodPlan>, String> {
    let mut plans: Vec<MethodPlan> = Vec::new();
    for m in methods {
        if plans.iter().any(|p| p.input.name == m.name) {
            return Err(format!("--pred {}: the method name is used twice", m.name));
        }
        let preds = if m.dir.is_file() {
            let item = single_file_item(&m.dir);
            let s = match (single_gt, &m.tokenizer) {
                (Some(g), _) => g.to_string(),
                (None, Some(t)) => token_stem_of(&item.name, t),
                (None, None) => stem_of(&item.name),
            };
            BTreeMap::from([(s, item)])
        } else {
            if !m.dir.is_dir() {
                return Err(format!("--pred {}={}: no such file or directory", m.name, m.dir.display()));
            }
            let items = resolve(&CorpusSpec::dir(&m.dir)).map_err(|e| format!("--pred {}: {e}", m.name))?;
            match &m.tokenizer {
                Some(t) => index(items, &m.name, |n| token_stem_of(n, t), unpaired),
                None => index(items, &m.name, stem_of, unpaired),
            }
        };
        plans.push(MethodPlan { input: m.clone(), preds });
    }
    Ok(plans)
}

/// Builds the stem-paired plan: resolves the ground truth and each prediction folder, pairs by
/// stem, keeps the ground truths of `shard` only (by stem, [`Shard::contains`]). Errors when a
/// corpus cannot be resolved (missing folder, empty folder) or two methods share a name.
pub fn plan(gt: &Source, methods: &[MethodInput], shard: Option<Shard>) -> Result<Plan, String> {
    let mut unpaired = Vec::new();
    let (gt_list, seen) = gt_list(gt.items()?, shard, &mut unpaired);
    let single_gt = match (gt, gt_list.as_slice()) {
        (Source::File(_), [(s, _)]) => Some(s.as_str()),
        _ => None,
    };
    let plans = method_plans(methods, single_gt, &mut unpaired)?;
    let mut orphans = unpaired.iter().filter(|u| u.side != "gt").count();
    for p in &plans {
        for (s, item) in &p.preds {
            if !seen.contains_key(s) {
                unpaired.push(Unpaired { side: p.input.name.clone(), file: item.source_display(), reason: format!("no ground truth with stem {s:?}") });
                orphans += 1;
            }
        }
    }
    let methods_out: Vec<Method> = plans.iter().map(|p| Method { name: p.input.name.clone(), tokenizer: p.input.tokenizer.clone() }).collect();
    let mut groups = Vec::new();
    let mut gt_missing = 0;
    for (s, item) in gt_list {
        let pairs: Vec<PairSpec> = plans
            .iter()
            .enumerate()
            .filter_map(|(mi, p)| p.preds.get(&s).map(|pred| PairSpec { method: mi, stem: s.clone(), pred: pred.clone(), transform: None }))
            .collect();
        let absent: Vec<&str> = plans.iter().filter(|p| !p.preds.contains_key(&s)).map(|p| p.input.name.as_str()).collect();
        if !absent.is_empty() {
            gt_missing += 1;
            unpaired.push(Unpaired { side: "gt".into(), file: item.source_display(), reason: format!("no prediction with stem {s:?} from {}", absent.join(", ")) });
        }
        if !pairs.is_empty() {
            groups.push(GtGroup { key: s, gt: item, pairs });
        }
    }
    Ok(Plan { methods: methods_out, groups, unpaired, gt_without_prediction: gt_missing, orphan_predictions: orphans })
}

/// What [`method_plans_for_suite`] returns: the ground truths by stem (corpus order), each
/// method's predictions, the unpaired files.
pub type SuitePlan = (Vec<(String, CorpusItem)>, Vec<MethodPlan>, Vec<Unpaired>);

/// The suites' form: the ground truths of `spec` (corpus order) and each method's predictions by
/// stem; a ground truth a method did not predict is that method's failure there (suites gate on
/// a fixed set of pairs).
pub fn method_plans_for_suite(spec: &CorpusSpec, methods: &[MethodInput]) -> Result<SuitePlan, String> {
    let mut unpaired = Vec::new();
    let items = resolve(spec).map_err(|e| e.to_string())?;
    let (gts, seen) = gt_list(items, None, &mut unpaired);
    let plans = method_plans(methods, None, &mut unpaired)?;
    for p in &plans {
        for (s, item) in &p.preds {
            if !seen.contains_key(s) {
                unpaired.push(Unpaired { side: p.input.name.clone(), file: item.source_display(), reason: format!("no ground truth with stem {s:?}") });
            }
        }
    }
    Ok((gts, plans, unpaired))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems() {
        assert_eq!(stem_of("a/b.c/mesh.obj"), "a/b.c/mesh");
        assert_eq!(stem_of("cube_3"), "cube_3");
        assert_eq!(stem_of(".hidden"), ".hidden");
        assert_eq!(stem_of("x.tar.gz"), "x.tar");
        assert_eq!(token_stem_of("a.nautilus.reference.json", "nautilus"), "a");
        assert_eq!(token_stem_of("a.nautilus.json", "nautilus"), "a");
        assert_eq!(token_stem_of("a.json", "nautilus"), "a");
    }

    #[test]
    fn method_args() {
        let m = MethodInput::parse("ours=/tmp/x", None).unwrap();
        assert_eq!((m.name.as_str(), m.dir.to_str().unwrap()), ("ours", "/tmp/x"));
        assert!(MethodInput::parse("ours", None).is_err());
        assert!(MethodInput::parse("=x", None).is_err());
        assert!(MethodInput::parse("a/b=x", None).is_err());
    }
}
