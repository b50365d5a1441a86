//! Baseline vs run: every figure side by side with its delta and verdict, and the meshes whose
//! per-mesh figures changed most.
//!
//! Verdicts (direction-aware, [`crate::suite::Direction::worsening`]): a figure is `regressed`
//! when it got worse by more than the baseline's tolerance (`abs + rel · |baseline|`), or when the
//! baseline has it and the run does not (lost figure or lost value); `improved` when it got better
//! by more than the tolerance; `within` / `same` otherwise; `new` when only the run has it. Under a
//! strict tolerance (the suite's `strict = true` for that metric, in the baseline's or the run's
//! record, or `compare --strict` for all) a change beyond tolerance for the better is `CHANGED`
//! and counts like a regression. Any regression or strict change makes [`Comparison::regressed`]
//! true (`meshbench compare` exits 1).

use std::collections::HashMap;
use std::path::Path;

use serde::Serialize;

use crate::metric_registry::metric_column;
use crate::record::{read_rows, Layout, Record, RecordError};
use crate::suite::{Direction, Tolerance};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Same,
    Within,
    Improved,
    Regressed,
    /// Better by more than a strict tolerance allows: a deterministic figure moved.
    Changed,
    New,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Same => "same",
            Verdict::Within => "within",
            Verdict::Improved => "improved",
            Verdict::Regressed => "REGRESSED",
            Verdict::Changed => "CHANGED",
            Verdict::New => "new",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FigureDelta {
    pub name: String,
    pub group: String,
    pub metric: String,
    pub baseline: Option<f64>,
    pub current: Option<f64>,
    /// `current − baseline` when both exist.
    pub delta: Option<f64>,
    pub direction: Direction,
    pub tolerance: Tolerance,
    /// The largest worsening allowed (`None` without a baseline value).
    pub allowed: Option<f64>,
    pub verdict: Verdict,
}

/// One mesh whose per-mesh value (or status) changed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshChange {
    pub mesh: String,
    pub group: String,
    /// The metric the column feeds, or `status`.
    pub metric: String,
    pub baseline: String,
    pub current: String,
    /// `current − baseline` for numeric values.
    pub delta: Option<f64>,
    /// Positive = worse, in the metric's direction.
    pub worsening: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    pub baseline: String,
    pub run: String,
    /// Things a reader must know (different corpus, suite, revision, options).
    pub notes: Vec<String>,
    pub figures: Vec<FigureDelta>,
    /// Status changes first, then per metric the largest |worsening| first; at most `top` per metric.
    pub mesh_changes: Vec<MeshChange>,
    /// Figures that regressed, or changed beyond a strict tolerance.
    pub regressions: usize,
}

impl Verdict {
    /// Whether this verdict fails the gate.
    pub fn fails(self) -> bool {
        matches!(self, Verdict::Regressed | Verdict::Changed)
    }
}

impl Comparison {
    pub fn regressed(&self) -> bool {
        self.regressions > 0
    }
}

fn verdict(direction: Direction, tol: Tolerance, baseline: Option<f64>, current: Option<f64>) -> (Option<f64>, Verdict) {
    match (baseline, current) {
        (Some(b), Some(c)) => {
            let allowed = tol.allowed(b);
            let w = direction.worsening(b, c);
            let v = if b == c || (b.is_nan() && c.is_nan()) {
                Verdict::Same
            } else if w.is_nan() || w > allowed {
                Verdict::Regressed
            } else if -w > allowed && tol.strict {
                Verdict::Changed
            } else if -w > allowed {
                Verdict::Improved
            } else {
                Verdict::Within
            };
            (Some(allowed), v)
        }
        (Some(b), None) => (Some(tol.allowed(b)), Verdict::Regressed),
        (None, Some(_)) => (None, Verdict::New),
        (None, None) => (None, Verdict::Same),
    }
}

/// Compares the figures of two records (tolerances and directions of the baseline; a figure is
/// strict when either record or `strict` says so).
pub fn compare_records(baseline: &Record, run: &Record, strict: bool) -> Vec<FigureDelta> {
    let mut out = Vec::new();
    for b in &baseline.figures {
        let c = run.figure(&b.name);
        let current = c.and_then(|c| c.value);
        let tolerance = Tolerance { strict: strict || b.tolerance.strict || c.is_some_and(|c| c.tolerance.strict), ..b.tolerance };
        let (allowed, v) = match c {
            Some(_) => verdict(b.direction, tolerance, b.value, current),
            // The figure itself is gone (a tokenizer or method dropped from the run).
            None => (b.value.map(|x| b.tolerance.allowed(x)), Verdict::Regressed),
        };
        out.push(FigureDelta {
            name: b.name.clone(),
            group: b.group.clone(),
            metric: b.metric.clone(),
            baseline: b.value,
            current,
            delta: b.value.zip(current).map(|(b, c)| c - b),
            direction: b.direction,
            tolerance,
            allowed,
            verdict: v,
        });
    }
    for c in run.figures.iter().filter(|c| baseline.figure(&c.name).is_none()) {
        out.push(FigureDelta {
            name: c.name.clone(),
            group: c.group.clone(),
            metric: c.metric.clone(),
            baseline: None,
            current: c.value,
            delta: None,
            direction: c.direction,
            tolerance: c.tolerance,
            allowed: None,
            verdict: Verdict::New,
        });
    }
    out
}

/// Compares two run folders (each with record.json and rows.csv); `top` meshes per metric;
/// `strict` makes every figure's tolerance strict.
pub fn compare(baseline_dir: &Path, run_dir: &Path, top: usize, strict: bool) -> Result<Comparison, RecordError> {
    let baseline = Record::read_verified(baseline_dir)?;
    let run = Record::read_verified(run_dir)?;
    let mut notes = Vec::new();
    if baseline.suite.name != run.suite.name {
        notes.push(format!("different suites: baseline {:?}, run {:?}", baseline.suite.name, run.suite.name));
    }
    if baseline.corpus.content_sha256 != run.corpus.content_sha256 {
        notes.push(format!(
            "the corpus content differs (baseline {} meshes, sha256 {}…; run {} meshes, sha256 {}…)",
            baseline.corpus.meshes,
            &baseline.corpus.content_sha256[..12.min(baseline.corpus.content_sha256.len())],
            run.corpus.meshes,
            &run.corpus.content_sha256[..12.min(run.corpus.content_sha256.len())]
        ));
    }
    if baseline.options != run.options {
        notes.push("the suite options differ (tokenizers, protocols, metrics or eval settings)".into());
    }
    if baseline.shard != run.shard {
        notes.push(format!("shards differ: baseline {:?}, run {:?}", baseline.shard, run.shard));
    }
    if baseline.git_revision != run.git_revision {
        notes.push(format!("revision {} → {}", baseline.git_revision, run.git_revision));
    }
    let figures = compare_records(&baseline, &run, strict);
    let regressions = figures.iter().filter(|f| f.verdict.fails()).count();
    let mesh_changes = mesh_changes(baseline_dir, &baseline, run_dir, &run, top)?;
    Ok(Comparison {
        baseline: baseline_dir.display().to_string(),
        run: run_dir.display().to_string(),
        notes,
        figures,
        mesh_changes,
        regressions,
    })
}

/// A baseline row by (mesh, group): its status and numeric values.
type BaselineRow = (String, Vec<Option<f64>>);

/// Per-mesh differences between two runs, joined on (mesh, group).
pub fn mesh_changes(baseline_dir: &Path, baseline: &Record, run_dir: &Path, run: &Record, top: usize) -> Result<Vec<MeshChange>, RecordError> {
    let bl = Layout { text: baseline.rows.text_columns.clone(), numeric: baseline.rows.numeric_columns.clone() };
    let rl = Layout { text: run.rows.text_columns.clone(), numeric: run.rows.numeric_columns.clone() };
    let mut base: HashMap<(String, String), BaselineRow> = HashMap::new();
    for row in read_rows(baseline_dir, &bl)? {
        let row = row?;
        base.insert((row.mesh, row.group), (row.status, row.values));
    }
    // Metric → (direction, column in baseline, column in run).
    let mut cols: Vec<(String, Direction, usize, usize)> = Vec::new();
    for (metric, direction) in baseline.figures.iter().map(|f| (f.metric.clone(), f.direction)) {
        if cols.iter().any(|c| c.0 == metric) {
            continue;
        }
        if let Some(col) = metric_column(&metric) {
            if let (Some(b), Some(r)) = (bl.numeric.iter().position(|c| c == col), rl.numeric.iter().position(|c| c == col)) {
                cols.push((metric, direction, b, r));
            }
        }
    }
    let mut status_changes = Vec::new();
    let mut per_metric: Vec<Vec<MeshChange>> = vec![Vec::new(); cols.len()];
    let fmt = |x: Option<f64>| x.map_or_else(|| "—".to_string(), |v| format!("{v:.6}"));
    for row in read_rows(run_dir, &rl)? {
        let row = row?;
        let Some((bstatus, bvalues)) = base.get(&(row.mesh.clone(), row.group.clone())) else { continue };
        if *bstatus != row.status {
            status_changes.push(MeshChange {
                mesh: row.mesh.clone(),
                group: row.group.clone(),
                metric: "status".into(),
                baseline: bstatus.clone(),
                current: row.status.clone(),
                delta: None,
                worsening: None,
            });
        }
        for (k, (metric, direction, bc, rc)) in cols.iter().enumerate() {
            let (b, c) = (bvalues[*bc], row.values[*rc]);
            if b == c {
                continue;
            }
            let delta = b.zip(c).map(|(b, c)| c - b);
            if delta == Some(0.0) {
                continue;
            }
            per_metric[k].push(MeshChange {
                mesh: row.mesh.clone(),
                group: row.group.clone(),
                metric: metric.clone(),
                baseline: fmt(b),
                current: fmt(c),
                delta,
                worsening: b.zip(c).map(|(b, c)| direction.worsening(b, c)),
            });
        }
    }
    let mut out = status_changes;
    out.truncate(top.max(1) * 4);
    for mut list in per_metric {
        // Largest |change| first; ties in a stable (mesh, group) order.
        list.sort_by(|a, b| {
            let key = |m: &MeshChange| m.worsening.map_or(f64::INFINITY, f64::abs);
            key(b).total_cmp(&key(a)).then_with(|| (&a.mesh, &a.group).cmp(&(&b.mesh, &b.group)))
        });
        list.truncate(top);
        out.extend(list);
    }
    Ok(out)
}

fn num(x: Option<f64>) -> String {
    x.map_or_else(|| "—".to_string(), |v| format!("{v:.6}"))
}

/// The comparison as Markdown: notes, the figure table, the mesh changes, the verdict line.
pub fn to_markdown(c: &Comparison) -> String {
    let mut s = String::new();
    s.push_str(&format!("# Comparison\n\nbaseline: `{}`  \nrun: `{}`\n\n", c.baseline, c.run));
    for n in &c.notes {
        s.push_str(&format!("- note: {n}\n"));
    }
    if !c.notes.is_empty() {
        s.push('\n');
    }
    s.push_str("| figure | better | baseline | run | delta | allowed worsening | verdict |\n|:---|:---|---:|---:|---:|---:|:---|\n");
    for f in &c.figures {
        let better = match f.direction {
            Direction::Lower => "lower",
            Direction::Higher => "higher",
        };
        let delta = f.delta.map_or_else(|| "—".to_string(), |d| format!("{d:+.6}"));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            f.name,
            better,
            num(f.baseline),
            num(f.current),
            delta,
            num(f.allowed),
            f.verdict.label()
        ));
    }
    s.push_str("\n## Meshes that changed most\n\n");
    if c.mesh_changes.is_empty() {
        s.push_str("No per-mesh figure changed.\n");
    } else {
        s.push_str("| metric | group | mesh | baseline | run | delta |\n|:---|:---|:---|---:|---:|---:|\n");
        for m in &c.mesh_changes {
            let delta = m.delta.map_or_else(|| "—".to_string(), |d| format!("{d:+.6}"));
            s.push_str(&format!("| {} | {} | {} | {} | {} | {} |\n", m.metric, m.group, m.mesh, m.baseline, m.current, delta));
        }
    }
    s.push_str(&format!(
        "\n**{}**: {} of {} figures regressed (or, under a strict tolerance, changed) beyond their tolerance.\n",
        if c.regressed() { "REGRESSION" } else { "OK" },
        c.regressions,
        c.figures.len()
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_are_direction_aware() {
        let tol = Tolerance { abs: 0.01, rel: 0.0, strict: false };
        // local ratio (higher is better) dropping from 0.53 to 0.49 regresses.
        assert_eq!(verdict(Direction::Higher, tol, Some(0.53), Some(0.49)).1, Verdict::Regressed);
        assert_eq!(verdict(Direction::Higher, tol, Some(0.53), Some(0.525)).1, Verdict::Within);
        assert_eq!(verdict(Direction::Higher, tol, Some(0.49), Some(0.53)).1, Verdict::Improved);
        // compression ratio (lower is better) rising regresses.
        assert_eq!(verdict(Direction::Lower, tol, Some(0.20), Some(0.25)).1, Verdict::Regressed);
        assert_eq!(verdict(Direction::Lower, tol, Some(0.25), Some(0.20)).1, Verdict::Improved);
        assert_eq!(verdict(Direction::Lower, tol, Some(0.25), Some(0.25)).1, Verdict::Same);
        assert_eq!(verdict(Direction::Lower, tol, Some(0.25), None).1, Verdict::Regressed);
        assert_eq!(verdict(Direction::Lower, tol, None, Some(0.25)).1, Verdict::New);
        assert_eq!(verdict(Direction::Lower, tol, Some(0.25), Some(f64::NAN)).1, Verdict::Regressed);
        // the relative part scales with the baseline.
        let rel = Tolerance { abs: 0.0, rel: 0.1, strict: false };
        assert_eq!(verdict(Direction::Lower, rel, Some(10.0), Some(10.9)).1, Verdict::Within);
        assert_eq!(verdict(Direction::Lower, rel, Some(10.0), Some(11.1)).1, Verdict::Regressed);
    }

    #[test]
    fn strict_tolerances_fail_on_changes_for_the_better() {
        let strict = Tolerance { abs: 0.01, rel: 0.0, strict: true };
        // hole rate (lower is better) falling to 0: the detector may have stopped finding holes.
        assert_eq!(verdict(Direction::Lower, strict, Some(0.30), Some(0.0)).1, Verdict::Changed);
        assert!(Verdict::Changed.fails());
        // a drop in compression ratio (fewer tokens, perhaps dropped faces) fails too.
        assert_eq!(verdict(Direction::Lower, strict, Some(0.30), Some(0.25)).1, Verdict::Changed);
        assert_eq!(verdict(Direction::Lower, strict, Some(0.30), Some(0.295)).1, Verdict::Within);
        assert_eq!(verdict(Direction::Lower, strict, Some(0.30), Some(0.35)).1, Verdict::Regressed);
        assert!(!Verdict::Improved.fails() && !Verdict::Within.fails());
    }
}
