//! Table 1 outputs: the per-mesh row table, the summary tables, `table1.md`, the machine summary
//! JSON, and [`write_all`] which puts them (and the plots) in a folder.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::anchors;
use super::summary::{Summary, LOCALITY_MAX};
use super::{Table1Run, BUDGETS};
use crate::metric_registry::{columns, ColumnDef, Part};
use crate::provenance::Provenance;
use crate::report::{self, markdown, Format, Kind, ReportError, Table, Value};

/// Names of the local-ratio variant columns, in [`Summary::local_variants`] order.
pub const VARIANT_COLUMNS: [&str; 5] = ["local_tok_first", "local_tok_uniq", "local_vtx_occ", "local_vtx_first", "local_vtx_uniq"];

/// The per-mesh rows as a report table (one row per mesh × tokenizer × protocol, corpus order).
pub fn rows_table(run: &Table1Run) -> Result<Table, ReportError> {
    let mut schema: Vec<(&str, Kind)> = vec![
        ("mesh", Kind::Str),
        ("tokenizer", Kind::Str),
        ("protocol", Kind::Str),
        ("status", Kind::Str),
        ("faces_input", Kind::I64),
        ("faces_encoded", Kind::I64),
        ("tokens", Kind::I64),
        ("levels", Kind::I64),
        ("compression_ratio", Kind::F64),
        ("compression_ratio_input", Kind::F64),
        ("local_ratio", Kind::F64),
        ("ptme", Kind::F64),
    ];
    schema.extend(VARIANT_COLUMNS.iter().map(|c| (*c, Kind::F64)));
    schema.extend([
        ("local_ratio_coord", Kind::F64),
        ("repo_ratio", Kind::F64),
        ("over_limit", Kind::Bool),
        ("round_trip", Kind::Bool),
        ("faces_recovered", Kind::Bool),
        ("decoded_faces", Kind::I64),
        ("decoded_invalid_tokens", Kind::I64),
        ("decoded_ignored_tokens", Kind::I64),
        ("fits_12000", Kind::Bool),
        ("fits_17200", Kind::Bool),
    ]);
    // Registered columns this fixed schema does not already hold (a plugin's, a test's dummy).
    let extra: Vec<ColumnDef> = columns(Part::Table1).into_iter().filter(|c| !schema.iter().any(|(n, _)| *n == c.name)).collect();
    schema.extend(extra.iter().map(|c| (c.name, Kind::F64)));
    let mut t = Table::new(&schema)?;
    for r in &run.rows {
        let m = r.figures();
        let local = m.and_then(|m| m.local);
        let mut row: Vec<Value> = vec![
            r.mesh.clone().into(),
            r.tokenizer.clone().into(),
            r.protocol.to_string().into(),
            r.status().into(),
            r.faces_input.into(),
            m.map(|m| m.faces_encoded).into(),
            m.map(|m| m.tokens).into(),
            m.map(|m| m.levels).into(),
            m.and_then(|m| m.compression_ratio).into(),
            m.and_then(|m| m.compression_ratio_input).into(),
            local.map(|v| v.tok_occ).into(),
            m.and_then(|m| m.ptme).into(),
        ];
        row.extend(
            [
                local.map(|v| v.tok_first),
                local.map(|v| v.tok_uniq),
                local.map(|v| v.vtx_occ),
                local.map(|v| v.vtx_first),
                local.map(|v| v.vtx_uniq),
            ]
            .map(Value::from),
        );
        row.extend([
            m.and_then(|m| m.local_ratio_coord).into(),
            m.and_then(|m| m.repo_ratio).into(),
            m.map(|m| m.over_limit).into(),
            m.map(|m| m.round_trip).into(),
            m.and_then(|m| m.faces_recovered).into(),
            m.map(|m| m.decoded_faces).into(),
            m.map(|m| m.decoded_invalid_tokens).into(),
            m.map(|m| m.decoded_ignored_tokens).into(),
            m.map(|m| m.fits[0]).into(),
            m.map(|m| m.fits[1]).into(),
        ]);
        row.extend(extra.iter().map(|c| Value::from(c.of_table1(r))));
        t.push_row(row)?;
    }
    Ok(t)
}

/// One summary row of `--json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JsonRow {
    pub tokenizer: String,
    pub protocol: String,
    pub compression_ratio: Option<f64>,
    pub compression_ratio_input: Option<f64>,
    pub local_ratio: Option<f64>,
    pub local_ratio_coord: Option<f64>,
    /// Mean per-mesh PTME (entropy × compression rate, FreeMesh's definition since 2025-04-01).
    pub ptme: Option<f64>,
    pub repo_ratio: Option<f64>,
    pub failed: usize,
    pub rejected: usize,
    pub over_limit: usize,
}

/// The `--json` document.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JsonSummary {
    pub corpus: String,
    pub meshes: usize,
    pub rows: Vec<JsonRow>,
}

/// The `--json` document of a run.
pub fn json_summary(corpus: &str, run: &Table1Run, summaries: &[Summary]) -> JsonSummary {
    JsonSummary {
        corpus: corpus.to_string(),
        meshes: run.meshes,
        rows: summaries
            .iter()
            .map(|s| JsonRow {
                tokenizer: s.tokenizer.clone(),
                protocol: s.protocol.to_string(),
                compression_ratio: s.compression_ratio,
                compression_ratio_input: s.compression_ratio_input,
                local_ratio: s.local_ratio,
                local_ratio_coord: s.local_ratio_coord,
                ptme: s.ptme,
                repo_ratio: s.repo_ratio,
                failed: s.failed,
                rejected: s.rejected,
                over_limit: s.over_limit,
            })
            .collect(),
    }
}

fn f3(x: Option<f64>) -> String {
    x.map_or_else(|| markdown::NULL_CELL.to_string(), |v| format!("{v:.3}"))
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn dist(q: Option<Option<usize>>) -> String {
    match q {
        None => markdown::NULL_CELL.into(),
        Some(None) => format!("> {LOCALITY_MAX}"),
        Some(Some(d)) => d.to_string(),
    }
}

fn grouped(n: usize) -> String {
    let s = n.to_string();
    let groups: Vec<&str> = s.as_bytes().rchunks(3).rev().map(|g| std::str::from_utf8(g).expect("ASCII digits")).collect();
    groups.join(",")
}

/// The whole `table1.md`.
pub fn markdown_document(run: &Table1Run, summaries: &[Summary], prov: &Provenance) -> String {
    let mut md = String::new();
    let failed_meshes = {
        let n = run.combos.len().max(1);
        run.rows.chunks(n).filter(|rows| rows.iter().any(|r| r.failed())).count()
    };
    let failed_rows = run.rows.iter().filter(|r| r.failed()).count();
    let rejected_rows = run.rows.iter().filter(|r| r.rejected()).count();
    let _ = writeln!(md, "# Table 1 — tokenization: corpus `{}`\n", prov.corpus);
    let _ = writeln!(
        md,
        "Corpus `{}` ({}): **{} meshes**, {} with at least one failed row; {} of {} rows (mesh × tokenizer × \
         protocol) failed, and the reference code refuses {} rows (`rejected`, a finding, not a failure). Every mesh          is in `rows.csv` with its status.\n",
        prov.corpus,
        prov.corpus_source,
        grouped(run.meshes),
        failed_meshes,
        failed_rows,
        run.rows.len(),
        rejected_rows
    );
    let _ = writeln!(md, "Made by: `{}` (meshbench {})\n", prov.command, env!("CARGO_PKG_VERSION"));

    let _ = writeln!(md, "## Compression and locality (means over meshes of per-mesh values)\n");
    let _ = writeln!(
        md,
        "| tokenizer | protocol | meshes ok | failed | rejected | over limit | compression_ratio | compression_ratio_input | \
         local_ratio | local_ratio_coord | PTME | paper comp. | paper local | original code | orig. comp. | orig. comp. input | orig. local |"
    );
    let _ = writeln!(md, "|:---|:---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---|---:|---:|---:|");
    for s in summaries {
        let paper = anchors::paper(&s.tokenizer);
        // The original code's figures are reference-protocol figures on the shared corpus only.
        let orig = (s.protocol == crate::spec::Protocol::Reference)
            .then(|| anchors::original_code_shared_corpus(&s.tokenizer))
            .flatten();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.tokenizer,
            s.protocol,
            s.ok,
            s.failed,
            s.rejected,
            s.over_limit,
            f3(s.compression_ratio),
            f3(s.compression_ratio_input),
            f3(s.local_ratio),
            f3(s.local_ratio_coord),
            f3(s.ptme),
            f3(paper.and_then(|p| p.compression_ratio)),
            f3(paper.and_then(|p| p.local_ratio)),
            orig.map_or(markdown::NULL_CELL, |o| o.pipeline),
            f3(orig.map(|o| o.compression_ratio)),
            f3(orig.map(|o| o.compression_ratio_input)),
            f3(orig.and_then(|o| o.local_ratio)),
        );
    }
    let _ = writeln!(
        md,
        "\n*paper*: the Nautilus paper's Table 1 (AMT, EdgeRunner, Nautilus = Algorithm 1, our `nautilus`) and its \
         Sec. 4.4 ablation compression ratios (Comp. only, Rep. only), on the authors' 311K Objaverse set — a \
         different corpus. *original code*: the authors' code run unchanged on the shared {}-mesh CC0 corpus \
         (tokenizers.md §5.1b); comparable with the `reference` rows only when this corpus is that one. Neither is \
         measured by this run. *rejected*: meshes the reference code refuses (status `rejected: <reason>`), counted \
         apart from *failed*; *over limit*: ok meshes the reference's training loader would skip for size (still in \
         the means). *local_ratio_coord*: `tok_occ` with vertices identified by their quantised coordinates instead \
         of their ids (Definitions). *PTME*: FreeMesh's per-token mesh entropy in the definition in force since \
         2025-04-01 (`intuition.py` `avg_entropy` after `a19440f`): the Shannon entropy in bits of the mesh's token \
         unigram frequencies × compression_ratio, the base sequence being the 9 coordinates of each encoded face; the \
         mean over meshes of the per-mesh values (FreeMesh publishes no corpus aggregation).\n",
        grouped(anchors::SHARED_CORPUS_MESHES)
    );
    md.push_str(&newer_schemes_section(summaries));

    let _ = writeln!(md, "## Local-ratio variants (means over meshes, window 100)\n");
    let _ = writeln!(md, "| tokenizer | protocol | tok_occ | {} | ok rows without a value |", VARIANT_COLUMNS.map(|c| c.trim_start_matches("local_")).join(" | "));
    let _ = writeln!(md, "|:---|:---|---:|---:|---:|---:|---:|---:|---:|");
    for s in summaries {
        let v: Vec<String> = s.local_variants.iter().map(|x| f3(*x)).collect();
        let _ = writeln!(md, "| {} | {} | {} | {} | {} |", s.tokenizer, s.protocol, f3(s.local_ratio), v.join(" | "), s.local_ratio_missing);
    }

    let _ = writeln!(md, "\n## Token budgets (ok meshes; faces = faces encoded)\n");
    let head: Vec<String> = BUDGETS.iter().map(|b| format!("fit {} | max faces fitting {}", grouped(*b), grouped(*b))).collect();
    let _ = writeln!(md, "| tokenizer | protocol | {} | tokens total |", head.join(" | "));
    let _ = writeln!(md, "|:---|:---|{}---:|", "---:|---:|".repeat(BUDGETS.len()));
    for s in summaries {
        let cells: Vec<String> = s
            .budgets
            .iter()
            .map(|b| {
                let max = b.max_faces_fitting.map_or_else(|| markdown::NULL_CELL.to_string(), grouped);
                format!("{} ({}/{}) | {}", pct(b.fraction_fitting), b.fitting, b.meshes, max)
            })
            .collect();
        let _ = writeln!(md, "| {} | {} | {} | {} |", s.tokenizer, s.protocol, cells.join(" | "), grouped(s.tokens_total));
    }

    let _ = writeln!(md, "\n## Locality profile (token distance back to the nearest earlier 1-ring neighbour occurrence)\n");
    let _ = writeln!(md, "| tokenizer | protocol | median | p90 | within 100 tokens | no earlier neighbour |");
    let _ = writeln!(md, "|:---|:---|---:|---:|---:|---:|");
    for s in summaries {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            s.tokenizer,
            s.protocol,
            dist(s.locality_median),
            dist(s.locality_p90),
            pct(s.locality_within_window),
            pct(s.locality_none_fraction)
        );
    }
    let _ = writeln!(md, "\nPooled over every vertex occurrence of the ok meshes; median and p90 over occurrences that have an earlier neighbour.\n");

    let _ = writeln!(md, "## Round trip and decoding\n");
    let _ = writeln!(md, "| tokenizer | protocol | round trips failed | faces input | faces encoded | decode invalid tokens | decode ignored tokens |");
    let _ = writeln!(md, "|:---|:---|---:|---:|---:|---:|---:|");
    for s in summaries {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            s.tokenizer,
            s.protocol,
            s.round_trip_failures,
            grouped(s.faces_input_total),
            grouped(s.faces_encoded_total),
            s.decoded_invalid_tokens,
            s.decoded_ignored_tokens
        );
    }

    let failures: Vec<&super::Row> = run.rows.iter().filter(|r| r.failed()).collect();
    if !failures.is_empty() {
        const LISTED: usize = 30;
        let _ = writeln!(md, "\n## Failures ({} rows{})\n", failures.len(), if failures.len() > LISTED { format!("; first {LISTED} listed, all in rows.csv") } else { String::new() });
        let _ = writeln!(md, "| mesh | tokenizer | protocol | status |\n|:---|:---|:---|:---|");
        for r in failures.iter().take(LISTED) {
            let _ = writeln!(md, "| {} | {} | {} | {} |", r.mesh, r.tokenizer, r.protocol, r.status().replace('|', "\\|"));
        }
    }

    let rejections: Vec<&super::Row> = run.rows.iter().filter(|r| r.rejected()).collect();
    if !rejections.is_empty() {
        // Per (tokenizer, protocol, reason): the reference's own wording, so causes can be counted.
        let mut causes: Vec<((String, String, String), usize)> = Vec::new();
        for r in &rejections {
            let key = (r.tokenizer.clone(), r.protocol.to_string(), r.status());
            match causes.iter_mut().find(|(k, _)| *k == key) {
                Some((_, n)) => *n += 1,
                None => causes.push((key, 1)),
            }
        }
        let _ = writeln!(md, "\n## Rejections by the reference code ({} rows; every one in rows.csv)\n", rejections.len());
        let _ = writeln!(md, "| tokenizer | protocol | status | meshes |\n|:---|:---|:---|---:|");
        for ((t, p, status), n) in &causes {
            let _ = writeln!(md, "| {t} | {p} | {} | {n} |", status.replace('|', "\\|"));
        }
    }

    let _ = writeln!(md, "\n## Definitions\n");
    md.push_str(DEFINITIONS);
    md
}

/// Whether the registered scheme `name` has the property `f` (false for unknown names).
fn scheme_has(name: &str, f: impl Fn(&dyn tokenizers::Tokenizer) -> bool) -> bool {
    tokenizers::by_name(name, &tokenizers::Options::default()).is_some_and(|t| f(t.as_ref()))
}

/// The columns only some schemes have (repo ratio, face recovery, vertex-once locality), and the
/// claimed figures of the schemes published after Nautilus beside the measured reference means.
fn newer_schemes_section(summaries: &[Summary]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "## Scheme-specific figures\n");
    let _ = writeln!(
        md,
        "| tokenizer | protocol | repo's own ratio | face recovery (lossy decoder) | vertex-once | claimed comp. | \
         orig. code comp. (shared corpus) | orig. code rejected |"
    );
    let _ = writeln!(md, "|:---|:---|---:|---:|:---|---:|---:|---:|");
    for s in summaries {
        let claimed = anchors::claimed_compression(&s.tokenizer);
        let orig = (s.protocol == crate::spec::Protocol::Reference)
            .then(|| anchors::original_code_shared_corpus(&s.tokenizer))
            .flatten();
        let recovery = s.faces_recovered.map_or_else(
            || markdown::NULL_CELL.to_string(),
            |(r, n)| format!("{} ({r}/{n})", pct(if n == 0 { 0.0 } else { r as f64 / n as f64 })),
        );
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            s.tokenizer,
            s.protocol,
            f3(s.repo_ratio),
            recovery,
            if scheme_has(&s.tokenizer, |t| t.vertex_once()) { "yes" } else { "no" },
            f3(claimed.map(|c| c.0)),
            f3(orig.map(|o| o.compression_ratio)),
            orig.and_then(|o| o.rejected).map_or_else(|| markdown::NULL_CELL.to_string(), |n| n.to_string()),
        );
    }
    let (er_coord, er_id) = anchors::EDGERUNNER_LOCAL_COORD_VS_ID;
    let _ = writeln!(
        md,
        "\n*claimed*: the authors' figures, measured on their own training data, which is much denser than the low-poly \
         CC0 meshes here; on this kind of corpus the authors' own code measures higher ratios: mean ratio over the 1,500 \
         shared meshes (N = faces tokenized) DeepMesh 0.388 (claimed ≈ 0.28), Mesh Silksong 0.263 with 75 rejected \
         (claimed ≈ 0.22), TreeMeshGPT 0.227 with 822 rejected at 7 bits (claimed 0.22), MeshXL 1.000 \
         (tokenizers-2.md). *repo's own ratio*: where a repository defines the ratio differently from tokens / \
         (9 · faces encoded) (TreeMeshGPT counts steps without the two start steps per segment; Silksong divides by \
         its faces after processing). *face recovery*: for a scheme whose reference decoder recovers faces lossily \
         (Silksong), its round trip compares the edge graph the tokens encode and this column is the share of ok \
         meshes whose faces also come back exactly. *vertex-once*: every vertex is emitted once, so `tok_occ` equals \
         `tok_first` (there are no revisits to reward) and measures how many of a vertex's neighbours are already in \
         the window when it is emitted; that is the locality variant that applies to these schemes.\n\n\
         *local_ratio vs local_ratio_coord*: EdgeRunner's original-code figure on the shared corpus, {er_coord:.4}, \
         identifies vertices by their quantised coordinates; meshbench's id reading of the same sequences gives \
         {er_id:.4} (its 512-bin grid puts distinct vertices on one grid point on 476 meshes). The paper's Table 1 most \
         likely used the coordinate reading: a locality measured from a token sequence sees only coordinates (AMT, \
         EdgeRunner and Nautilus emit no vertex ids), so coincident vertices are one vertex there.\n"
    );
    md
}

const DEFINITIONS: &str = "\
- **compression_ratio** = tokens / (9 · N_encoded), N_encoded = faces the tokenizer actually encoded (after its \
preprocessing); what the reference code computes. **compression_ratio_input** = tokens / (9 · N_input), N_input = \
faces of the mesh as loaded, before any cleanup; what the paper's Table 1 most likely used (tokenizers.md §5.1b). \
BOS/EOS/condition tokens are not counted; separators and op tokens are.
- **local_ratio** (`tok_occ`): for every vertex occurrence whose first token is at position p, the fraction of its \
mesh 1-ring neighbours (in the encoded mesh) with an occurrence starting in tokens [p−100, p); mean over all \
occurrences of a mesh. The variants change the unit of the window (`tok` tokens, `vtx` vertex slots) and the \
averaging (`occ` every occurrence, `first` first occurrence per vertex, `uniq` per vertex over the union of its \
occurrences).
- **Corpus figures** are means over meshes of per-mesh values, over the meshes whose row is `ok` for that \
tokenizer × protocol; failed rows are counted in *failed*, never dropped from `rows.csv`.
- **Protocols**: `reference` = each tokenizer's own authors' normalisation, quantisation (128 levels; 512 bins for \
EdgeRunner) and cleanup; `common` = one shared preprocessing for every tokenizer (AABB centre, longest side to \
2·0.95, 128 levels round-half-to-even, weld equal grid points, drop faces with a repeated index and duplicate faces \
in any orientation, drop unreferenced vertices), then each tokenizer applies only its own ordering rules.
- **local_ratio_coord**: `tok_occ` with every occurrence credited to the lowest vertex id at its grid point, the \
1-rings staying those of the true faces (the golden generator's reading of a sequence); equal to local_ratio unless \
distinct vertices share a grid point.
- **Round trip**: decode(encode(m)) must hold exactly the encoded faces (multiset of grid-coordinate triangles, with \
orientation where the scheme keeps it); for a lossy-face scheme the same undirected edge graph on the grid, with the \
exact-face result reported as *face recovery*; a failure makes the row an error. A mesh the reference code refuses \
(its encoder returns the reference's rejection) is `rejected: <reason>`, counted in *rejected*, not in *failed*.
- **DeepMesh** works on 512 levels: under `reference` its own 9-bit preprocessing; under `common` the common \
128-level mesh (the same faces as every other scheme) with each grid value moved to the 512-level bin holding the \
128-level bin centre (q → 4q + 2).
- **Token budget**: a mesh fits budget B when its token count is ≤ B; *max faces fitting* is the largest N_encoded \
among the fitting meshes.
- **Locality profile**: for each vertex occurrence, the token distance from its first token back to the first token \
of the nearest earlier occurrence of any of its 1-ring neighbours (the mesh-only counterpart of the paper's \
attention-map figure).
";

/// Writes `table1.md`, `rows.csv`, `rows.parquet`, `summary.csv`, `locality.csv` and the plots into
/// `dir`; returns the paths written.
pub fn write_all(run: &Table1Run, summaries: &[Summary], prov: &Provenance, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io { path: dir.to_path_buf(), source })?;
    let mut written = Vec::new();
    let md_path = dir.join("table1.md");
    std::fs::write(&md_path, markdown_document(run, summaries, prov)).map_err(|source| ReportError::Io { path: md_path.clone(), source })?;
    written.push(md_path);
    // The per-row files (the largest) are written beside the rest, on two cores: every file is
    // made from `run` alone, so none depends on another, and the list keeps its order.
    let (rows, rest) = rayon::join(
        || report::write_table(&rows_table(run)?, dir, "rows", &[Format::Csv, Format::Parquet]),
        || -> Result<Vec<PathBuf>, ReportError> {
            let mut rest = report::write_table(&summary_table(summaries)?, dir, "summary", &[Format::Csv])?;
            rest.extend(report::write_table(&locality_table(run)?, dir, "locality", &[Format::Csv])?);
            rest.extend(super::plots::write_plots(run, prov.corpus, dir)?);
            Ok(rest)
        },
    );
    written.extend(rows?);
    written.extend(rest?);
    Ok(written)
}

/// The summary as a table (`summary.csv`).
pub fn summary_table(summaries: &[Summary]) -> Result<Table, ReportError> {
    let mut schema: Vec<(&str, Kind)> = vec![
        ("tokenizer", Kind::Str),
        ("protocol", Kind::Str),
        ("meshes", Kind::I64),
        ("ok", Kind::I64),
        ("failed", Kind::I64),
        ("rejected", Kind::I64),
        ("over_limit", Kind::I64),
        ("round_trip_failures", Kind::I64),
        ("compression_ratio", Kind::F64),
        ("compression_ratio_input", Kind::F64),
        ("repo_ratio", Kind::F64),
        ("local_ratio", Kind::F64),
        ("local_ratio_coord", Kind::F64),
        ("faces_recovered", Kind::I64),
        ("faces_recovery_of", Kind::I64),
    ];
    schema.extend(VARIANT_COLUMNS.iter().map(|c| (*c, Kind::F64)));
    let budget_cols: Vec<(String, String)> =
        BUDGETS.iter().map(|b| (format!("fraction_fitting_{b}"), format!("max_faces_fitting_{b}"))).collect();
    for (a, b) in &budget_cols {
        schema.push((a.as_str(), Kind::F64));
        schema.push((b.as_str(), Kind::I64));
    }
    schema.extend([("faces_input_total", Kind::I64), ("faces_encoded_total", Kind::I64), ("tokens_total", Kind::I64)]);
    let mut t = Table::new(&schema)?;
    for s in summaries {
        let mut row: Vec<Value> = vec![
            s.tokenizer.clone().into(),
            s.protocol.to_string().into(),
            s.meshes.into(),
            s.ok.into(),
            s.failed.into(),
            s.rejected.into(),
            s.over_limit.into(),
            s.round_trip_failures.into(),
            s.compression_ratio.into(),
            s.compression_ratio_input.into(),
            s.repo_ratio.into(),
            s.local_ratio.into(),
            s.local_ratio_coord.into(),
            s.faces_recovered.map(|f| f.0).into(),
            s.faces_recovered.map(|f| f.1).into(),
        ];
        row.extend(s.local_variants.map(Value::from));
        for b in &s.budgets {
            row.push(b.fraction_fitting.into());
            row.push(b.max_faces_fitting.into());
        }
        row.extend([s.faces_input_total.into(), s.faces_encoded_total.into(), s.tokens_total.into()]);
        t.push_row(row)?;
    }
    Ok(t)
}

/// The pooled locality histograms (`locality.csv`): one row per tokenizer × protocol × distance with
/// a non-zero count; distance 0 = no earlier neighbour, `LOCALITY_MAX + 1` = beyond.
pub fn locality_table(run: &Table1Run) -> Result<Table, ReportError> {
    let mut t = Table::new(&[("tokenizer", Kind::Str), ("protocol", Kind::Str), ("distance", Kind::I64), ("occurrences", Kind::I64)])?;
    for (c, (name, protocol)) in run.combos.iter().enumerate() {
        for (d, &n) in run.locality[c].counts.iter().enumerate() {
            if n > 0 {
                t.push_row(vec![name.clone().into(), protocol.to_string().into(), d.into(), Value::I64(n as i64)])?;
            }
        }
    }
    Ok(t)
}
