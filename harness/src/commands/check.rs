//! `meshbench check`: every defect check of [`metrics::check`] on mesh files or a whole corpus.
//!
//! Output: with `--json` one JSON object per mesh (JSON Lines, corpus order; a single mesh gives a
//! single line) whose keys are `file`, `status`, the eleven report columns of
//! [`metrics::check::CheckReport`] and the extras listed on [`CheckRecord`]; without it a
//! Markdown table. A mesh that cannot be checked (unreadable file, point cloud) gets
//! `status: "error: …"` and only `file` and `status`; the batch goes on and the exit status is 1.
//!
//! What the preparation options mean (and why `--pymeshlab-compat` does not weld): PyMeshLab's OBJ
//! loader keeps vertices exactly as stored (no merge) and silently drops faces that repeat a vertex
//! index (measured: metrics.md §2.8.2 and `python-checks/`), so the compatible mode drops those
//! faces and does not weld. The default welds exact-equal positions first, which is what the
//! paper-style defect rates need (a triangle soup is otherwise all boundary).

use std::borrow::Cow;
use std::io::Write;
use std::process::ExitCode;

use metrics::check::{check_mesh_with, CheckOptions, CheckReport};
use metrics::intersection::SiMode;
use metrics::topology::WeldMode;
use serde::Serialize;

use crate::batch::{self, ItemOutcome};
use crate::cli::CheckArgs;
use crate::corpus::CorpusItem;
use crate::report::{markdown, Kind, Table, Value};
use crate::spec::{resolve, CorpusSpec};

/// The check options the command line asks for ([`WeldMode`] from `--weld`, `--no-weld`,
/// `--pymeshlab-compat`).
pub fn options_from_args(args: &CheckArgs) -> CheckOptions {
    CheckOptions { mode: args.si_mode, topology: args.weld.mode().topology(), max_pairs: args.max_pairs, pairs: args.pairs }
}

/// Loads `item` and checks it. Point clouds are an error (no faces to check).
pub fn check_item(item: &CorpusItem, opts: &CheckOptions) -> Result<CheckReport, String> {
    match item.load()?.geometry {
        mesh::Geometry::Mesh(m) => Ok(check_mesh_with(&m, opts)),
        mesh::Geometry::Points(p) => Err(format!("a point cloud ({} points) has no faces to check", p.points.len())),
    }
}

/// One line of `check --json`. Field order is the output order.
#[derive(Serialize)]
pub struct CheckRecord<'a> {
    pub file: &'a str,
    pub status: String,
    #[serde(flatten)]
    pub report: Option<ReportFields<'a>>,
}

/// The report of a mesh that was checked: [`CheckReport`]'s fields in its order (the eleven stable
/// columns, then the extras), then the preparation mode.
#[derive(Serialize)]
pub struct ReportFields<'a> {
    #[serde(flatten)]
    pub report: Cow<'a, CheckReport>,
    /// The `--weld` mode: `exact`, `none` or `pymeshlab-compat`.
    pub weld: &'static str,
}

/// The JSON record of one outcome; the intersecting pairs are included only when `with_pairs`
/// (and there are some).
pub fn record<'a>(o: &'a ItemOutcome<CheckReport>, weld: WeldMode, with_pairs: bool) -> CheckRecord<'a> {
    CheckRecord {
        file: &o.source,
        status: o.status(),
        report: o.result.as_ref().ok().map(|r| ReportFields {
            report: if with_pairs || r.self_intersecting_pairs.is_empty() {
                Cow::Borrowed(r)
            } else {
                Cow::Owned(CheckReport { self_intersecting_pairs: Vec::new(), ..r.clone() })
            },
            weld: weld.name(),
        }),
    }
}

/// The readable table: one row per mesh, counts blank for meshes that failed.
pub fn text_table(outcomes: &[ItemOutcome<CheckReport>]) -> Table {
    let schema: &[(&str, Kind)] = &[
        ("file", Kind::Str),
        ("status", Kind::Str),
        ("faces", Kind::I64),
        ("vertices", Kind::I64),
        ("boundary_edges", Kind::I64),
        ("holes", Kind::I64),
        ("nm_edges", Kind::I64),
        ("nm_vertices", Kind::I64),
        ("components", Kind::I64),
        ("degenerate", Kind::I64),
        ("duplicate", Kind::I64),
        ("si_faces", Kind::I64),
        ("two_manifold", Kind::Bool),
        ("closed_oriented", Kind::Bool),
    ];
    let mut t = Table::new(schema).expect("static schema is valid");
    for o in outcomes {
        let r = o.result.as_ref().ok();
        let c = |f: fn(&CheckReport) -> usize| Value::from(r.map(f));
        t.push_row(vec![
            o.source.clone().into(),
            match r {
                Some(r) if r.si_budget_exceeded => format!(
                    "{}; self-intersection budget exceeded ({} pairs tested, si_faces so far)",
                    o.status(),
                    r.si_candidate_pairs
                )
                .into(),
                _ => o.status().into(),
            },
            c(|r| r.faces),
            c(|r| r.vertices),
            c(|r| r.boundary_edges),
            c(|r| r.boundary_loops),
            c(|r| r.non_manifold_edges),
            c(|r| r.non_manifold_vertices),
            c(|r| r.components),
            c(|r| r.degenerate_faces),
            c(|r| r.duplicate_faces),
            c(|r| r.self_intersecting_faces),
            r.map(|r| r.two_manifold).into(),
            r.map(|r| r.closed_and_oriented).into(),
        ])
        .expect("row matches the schema");
    }
    t
}

pub fn check(args: &CheckArgs) -> anyhow::Result<ExitCode> {
    let mut items: Vec<CorpusItem> = Vec::new();
    if let Some(corpus) = &args.corpus {
        items.extend(resolve(&CorpusSpec::from_cli_arg(Some(corpus))?)?);
    }
    items.extend(args.meshes.iter().map(|p| CorpusItem::from_path(p)));
    if items.is_empty() {
        anyhow::bail!("nothing to check: give MESH files or --corpus SPEC|DIR|builtin");
    }
    let opts = options_from_args(args);
    let weld = args.weld.mode();
    let mut options = args.batch.options("check");
    options.progress &= items.len() > 1;
    let outcomes = batch::run(&items, &options, |item| check_item(item, &opts));
    let failed = outcomes.iter().filter(|o| !o.is_ok()).count();
    let mut out = std::io::stdout().lock();
    if args.json {
        for o in &outcomes {
            writeln!(out, "{}", serde_json::to_string(&record(o, weld, args.pairs))?)?;
        }
    } else {
        let mode = match opts.mode {
            SiMode::Meshlab => "meshlab",
            SiMode::Exact => "exact",
        };
        let prep = weld.describe();
        writeln!(out, "{} meshes ({} ok, {failed} failed); self-intersection mode {mode}; {prep}\n", outcomes.len(), outcomes.len() - failed)?;
        write!(out, "{}", markdown::render(&text_table(&outcomes)))?;
    }
    Ok(crate::exit::exit_for_failures(failed))
}
