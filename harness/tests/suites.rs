//! End-to-end tests of suites, run records, baselines, compare, merge and the dashboard.
//!
//! Every test runs the `meshbench` binary on the builtin corpus (no data needed) in a temporary
//! folder; the regression tests change a figure on purpose and require exit code 1.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn meshbench(args: &[&str]) -> Output {
    // Run from the repository root so suite paths and `git rev-parse` behave as in CI.
    Command::new(env!("CARGO_BIN_EXE_meshbench"))
        .current_dir(repo())
        .args(args)
        .output()
        .expect("run meshbench")
}

fn repo() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small combined suite: two tokenizers (nautilus with the quirk flag as given) and one
/// perturbation method on the first 6 builtin meshes.
fn small_suite(dir: &Path, name: &str, fix_quirk: bool) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    let text = format!(
        r#"name = "small"
corpus = "builtin"
limit = 10
metrics = ["compression_ratio", "local_ratio", "cd", "hole_rate", "manifold_rate", "failed"]
[table1]
protocols = ["reference"]
tokenizers = ["amt"]
[[table1.tokenizer]]
name = "nautilus"
fix_centre_u_quirk = {fix_quirk}
[eval]
limit = 6
samples = 256
[[eval.method]]
name = "hole"
perturb = "punched_hole"
[tolerance.compression_ratio]
abs = 0.0005
[tolerance.local_ratio]
abs = 0.001
[tolerance.failed]
abs = 0
"#
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn run(suite: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", s(suite), "--out", s(out), "--no-progress"];
    args.extend_from_slice(extra);
    let o = meshbench(&args);
    assert_eq!(code(&o), 0, "{}", text(&o));
    o
}

#[test]
fn run_writes_a_deterministic_record_with_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = small_suite(tmp.path(), "small", false);
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    run(&suite, &a, &[]);
    // A different thread count must not change a byte of what is compared.
    let o = meshbench(&["--threads", "1", "run", s(&suite), "--out", s(&b), "--no-progress"]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    for f in ["record.json", "rows.csv", "rows.parquet", "locality.csv"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs between runs");
    }
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("record.json")).unwrap()).unwrap();
    assert_eq!(record["suite"]["kind"], "table1+eval");
    assert_eq!(record["corpus"]["meshes"], 10);
    assert_eq!(record["corpus"]["content_sha256"].as_str().unwrap().len(), 64);
    assert!(!record["git_revision"].as_str().unwrap().is_empty());
    // 10 meshes × 2 tokenizers + 6 eval pairs.
    assert_eq!(record["rows"]["count"], 26);
    let figures = record["figures"].as_array().unwrap();
    let fig = |name: &str| figures.iter().find(|f| f["name"] == name).unwrap_or_else(|| panic!("no figure {name}")).clone();
    assert_eq!(fig("nautilus/reference/local_ratio")["direction"], "higher");
    assert_eq!(fig("amt/reference/compression_ratio")["direction"], "lower");
    assert_eq!(fig("hole/hole_rate")["value"], 1.0, "every punched hole is detected");
    assert_eq!(fig("hole/manifold_rate")["value"], 0.0);
    assert!(figures.iter().all(|f| f["name"] != "amt/reference/cd"), "eval metrics only on eval groups");
    let timing = std::fs::read_to_string(a.join("timing.json")).unwrap();
    assert!(timing.contains("wall_seconds"));
    assert!(!std::fs::read_to_string(a.join("record.json")).unwrap().contains("wall_seconds"));
    let csv = std::fs::read_to_string(a.join("rows.csv")).unwrap();
    assert!(csv.starts_with("index,mesh,group,status,gt_file,pred_file,stem,gt_kind,seed,transform,align,align_best,faces_input"), "{}", &csv[..200]);
    assert_eq!(csv.lines().count(), 27);
}

#[test]
fn compare_flags_a_deliberately_changed_tokenizer_and_exits_1() {
    let tmp = tempfile::tempdir().unwrap();
    let fixed = small_suite(tmp.path(), "fixed", true);
    let quirk = small_suite(tmp.path(), "quirk", false);
    let (base_run, cur) = (tmp.path().join("fixed-run"), tmp.path().join("quirk-run"));
    run(&fixed, &base_run, &[]);
    run(&quirk, &cur, &[]);
    let baselines = tmp.path().join("baselines");
    let o = meshbench(&["baseline", "save", s(&base_run), "--as", "small", "--dir", s(&baselines)]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    let base = baselines.join("small");
    assert!(base.join("record.json").is_file() && base.join("rows.csv").is_file() && base.join("rows.parquet").is_file());

    // Same run: exit 0.
    let o = meshbench(&["compare", s(&base), s(&base_run)]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    assert!(text(&o).contains("**OK**"));

    // The reference quirk re-emits a u token after every shell centre: more tokens, so the
    // compression ratio worsens beyond its tolerance (lower is better).
    let md = tmp.path().join("cmp.md");
    let o = meshbench(&["compare", s(&base), s(&cur), "--markdown", s(&md)]);
    let out = text(&o);
    assert_eq!(code(&o), 1, "{out}");
    let line = out.lines().find(|l| l.starts_with("| nautilus/reference/compression_ratio ")).expect("figure listed");
    assert!(line.contains("REGRESSED"), "{line}");
    assert!(out.lines().any(|l| l.starts_with("| amt/reference/compression_ratio ") && l.ends_with("| same |")), "{out}");
    assert!(out.contains("the suite options differ"), "{out}");
    // The per-mesh list names meshes whose compression ratio changed.
    assert!(out.contains("| compression_ratio | nautilus/reference |"), "{out}");
    let md = std::fs::read_to_string(&md).unwrap();
    assert!(md.contains(line) && md.contains("**REGRESSION**"), "{md}");
}

#[test]
fn compare_is_direction_aware_on_an_edited_record() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = small_suite(tmp.path(), "small", false);
    let base = tmp.path().join("base");
    run(&suite, &base, &[]);
    let edit = |name: &str, delta: f64| edited_copy(&base, &tmp.path().join(format!("edit-{}-{delta}", name.replace('/', "_"))), name, delta);
    // local ratio (higher is better): a drop beyond 0.001 regresses, a rise improves.
    let o = meshbench(&["compare", s(&base), s(&edit("nautilus/reference/local_ratio", -0.04))]);
    assert_eq!(code(&o), 1, "{}", text(&o));
    let o = meshbench(&["compare", s(&base), s(&edit("nautilus/reference/local_ratio", 0.04))]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    assert!(text(&o).contains("improved"));
    // within tolerance: not a regression.
    let o = meshbench(&["compare", s(&base), s(&edit("nautilus/reference/local_ratio", -0.0005))]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    // compression ratio (lower is better): a rise regresses.
    let o = meshbench(&["compare", s(&base), s(&edit("amt/reference/compression_ratio", 0.01))]);
    assert_eq!(code(&o), 1, "{}", text(&o));
    // one more failed row regresses (tolerance 0).
    let o = meshbench(&["compare", s(&base), s(&edit("hole/failed", 1.0))]);
    assert_eq!(code(&o), 1, "{}", text(&o));
    // a missing run folder is an invalid invocation, not a verdict.
    let o = meshbench(&["compare", s(&base), s(&tmp.path().join("nope"))]);
    assert_eq!(code(&o), 2, "{}", text(&o));
}

#[test]
fn a_corrupted_corpus_copy_fails_the_comparison() {
    let tmp = tempfile::tempdir().unwrap();
    let corpus = tmp.path().join("corpus");
    let o = meshbench(&["corpus", "builtin", "--out", s(&corpus)]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    let suite = tmp.path().join("dir.toml");
    let write_suite = |path: &Path| {
        std::fs::write(
            &suite,
            format!(
                "corpus = \"{}\"\nlimit = 8\nmetrics = [\"compression_ratio\", \"failed\"]\n[table1]\nprotocols = [\"reference\"]\ntokenizers = [\"nautilus\"]\n[tolerance.failed]\nabs = 0\n",
                path.display()
            ),
        )
        .unwrap();
    };
    let spec = tmp.path().join("corpus.toml");
    std::fs::write(&spec, format!("kind = \"dir\"\npath = \"{}\"\nglob = \"*.obj\"\n", corpus.display())).unwrap();
    write_suite(&spec);
    let base = tmp.path().join("base");
    run(&suite, &base, &[]);
    // Truncate one mesh file: its row becomes an error, `failed` rises, the corpus hash changes.
    let mut files: Vec<PathBuf> = std::fs::read_dir(&corpus).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    std::fs::write(&files[0], "v 0 0 0\nf 1 2 3\n").unwrap();
    let cur = tmp.path().join("cur");
    let o = meshbench(&["run", s(&suite), "--out", s(&cur), "--no-progress"]);
    assert_eq!(code(&o), 1, "a failed item makes the run exit 1: {}", text(&o));
    let o = meshbench(&["compare", s(&base), s(&cur)]);
    let out = text(&o);
    assert_eq!(code(&o), 1, "{out}");
    assert!(out.contains("corpus content differs"), "{out}");
    assert!(out.lines().any(|l| l.starts_with("| nautilus/reference/failed ") && l.contains("REGRESSED")), "{out}");
    assert!(out.contains("| status | nautilus/reference |"), "{out}");
}

#[test]
fn shards_merge_into_the_single_run_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = repo().join("datasets-spec/suites/ci.toml");
    let single = tmp.path().join("single");
    run(&suite, &single, &[]);
    let mut shards = Vec::new();
    for k in 1..=3 {
        let d = tmp.path().join(format!("shard{k}"));
        run(&suite, &d, &["--shard", &format!("{k}/3")]);
        shards.push(d);
    }
    // Shards are disjoint and cover the corpus.
    let rows = |d: &Path| std::fs::read_to_string(d.join("rows.csv")).unwrap().lines().count() - 1;
    assert_eq!(shards.iter().map(|d| rows(d)).sum::<usize>(), rows(&single));
    let merged = tmp.path().join("merged");
    // Any order of the shard folders.
    let o = meshbench(&["merge", s(&shards[2]), s(&shards[0]), s(&shards[1]), "--out", s(&merged)]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    for f in ["record.json", "rows.csv", "rows.parquet", "locality.csv"] {
        assert_eq!(std::fs::read(single.join(f)).unwrap(), std::fs::read(merged.join(f)).unwrap(), "merged {f} differs");
    }
    // Incomplete or repeated shard sets are refused.
    let o = meshbench(&["merge", s(&shards[0]), s(&shards[1]), "--out", s(&tmp.path().join("m2"))]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    assert!(text(&o).contains("missing shards [3]"), "{}", text(&o));
    let o = meshbench(&["merge", s(&shards[0]), s(&shards[0]), s(&shards[1]), "--out", s(&tmp.path().join("m3"))]);
    assert_eq!(code(&o), 2, "{}", text(&o));
}

#[test]
fn committed_ci_baseline_matches_the_current_code() {
    // The same gate as .ci/run: run ci.toml and compare it with reports/baselines/ci.
    let base = repo().join("reports/baselines/ci");
    assert!(base.join("record.json").is_file(), "no committed baseline at {}", base.display());
    let tmp = tempfile::tempdir().unwrap();
    let cur = tmp.path().join("ci");
    run(&repo().join("datasets-spec/suites/ci.toml"), &cur, &[]);
    let o = meshbench(&["compare", s(&base), s(&cur)]);
    assert_eq!(code(&o), 0, "the ci suite regressed against the committed baseline:\n{}", text(&o));
}

/// Runs the two-run dashboard and returns the page.
fn dashboard(tmp: &Path) -> PathBuf {
    let fixed = small_suite(tmp, "fixed", true);
    let quirk = small_suite(tmp, "quirk", false);
    let (a, b) = (tmp.join("r1"), tmp.join("r2"));
    run(&fixed, &a, &[]);
    run(&quirk, &b, &[]);
    let out = tmp.join("dash");
    let o = meshbench(&["dashboard", s(&a), s(&b), "--out", s(&out)]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    out.join("index.html")
}

#[test]
fn dashboard_is_one_self_contained_page() {
    let tmp = tempfile::tempdir().unwrap();
    let page = dashboard(tmp.path());
    let html = std::fs::read_to_string(&page).unwrap();
    assert_eq!(std::fs::read_dir(page.parent().unwrap()).unwrap().count(), 1, "only index.html is written");
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(!html.contains("<script"), "no JavaScript");
    for external in ["http://", "https://", "src=\"file", "href=\"http", "<link"] {
        // plotters' SVG carries an xmlns attribute, which is not a fetch.
        let fetches = html.matches(external).count() - if external == "http://" { html.matches("xmlns=\"http://").count() } else { 0 };
        assert_eq!(fetches, 0, "page references {external}");
    }
    assert!(html.matches("<svg").count() >= 6, "inline SVG plots");
    assert!(html.contains("history over 2 runs"));
    assert!(html.contains("class=\"n regressed\""), "the changed compression ratio is marked");
    assert!(html.contains("Meshes that changed most"));
    // Thumbnails of the worst and the median pair, ground truth beside prediction, as PNG data.
    assert!(html.matches("src=\"data:image/png;base64,").count() >= 4, "thumbnails");
}

/// Headless Chromium's screenshot of `page` (window `width`×`height`) as decoded RGB(A) pixels
/// and samples per pixel; `None` (after [`test_support::skip`]) when Chromium is not installed.
fn chromium_screenshot(page: &Path, tmp: &Path, width: u32, height: u32) -> Option<(Vec<u8>, usize)> {
    let Some(chromium) = ["chromium", "chromium-browser"].into_iter().find(|c| Command::new(c).arg("--version").output().is_ok_and(|o| o.status.success())) else {
        test_support::skip(test_support::REQUIRE_CHROMIUM, "chromium is not installed (Debian: apt-get install chromium)");
        return None;
    };
    let shot = tmp.join("shot.png");
    let profile = tmp.join("profile");
    let o = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            &format!("--user-data-dir={}", profile.display()),
            &format!("--screenshot={}", shot.display()),
            &format!("--window-size={width},{height}"),
            &format!("file://{}", page.display()),
        ])
        .output()
        .unwrap();
    assert!(shot.is_file(), "no screenshot: {}", text(&o));
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    Some((buf, info.color_type.samples()))
}

#[test]
fn dashboard_renders_in_headless_chromium() {
    let tmp = tempfile::tempdir().unwrap();
    let page = dashboard(tmp.path());
    let Some((data, px)) = chromium_screenshot(&page, tmp.path(), 1280, 2000) else { return };
    // Non-blank: decode the PNG and require many distinct colours and non-white pixels.
    let mut colours = std::collections::HashSet::new();
    let mut non_white = 0usize;
    for p in data.chunks(px) {
        colours.insert((p[0], p[1], p[2]));
        non_white += usize::from(p[0] < 240 || p[1] < 240 || p[2] < 240);
    }
    let total = data.len() / px;
    assert!(colours.len() > 50, "screenshot has only {} colours", colours.len());
    assert!(non_white * 50 > total, "screenshot is nearly blank: {non_white} of {total} pixels non-white");
}

/// A copy of the run folder `base` whose figure `name` is moved by `delta` (rows unchanged).
fn edited_copy(base: &Path, to: &Path, name: &str, delta: f64) -> PathBuf {
    std::fs::create_dir_all(to).unwrap();
    for f in ["rows.csv", "rows.parquet"] {
        std::fs::copy(base.join(f), to.join(f)).unwrap();
    }
    let mut r: serde_json::Value = serde_json::from_slice(&std::fs::read(base.join("record.json")).unwrap()).unwrap();
    let f = r["figures"].as_array_mut().unwrap().iter_mut().find(|f| f["name"] == name).unwrap();
    let v = f["value"].as_f64().unwrap();
    f["value"] = serde_json::json!(v + delta);
    std::fs::write(to.join("record.json"), serde_json::to_string_pretty(&r).unwrap()).unwrap();
    to.to_path_buf()
}

#[test]
fn strict_compare_fails_on_changes_for_the_better() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = small_suite(tmp.path(), "small", false);
    let base = tmp.path().join("base");
    run(&suite, &base, &[]);
    // A lower compression ratio "improves" (fewer tokens): direction-aware compare passes it ...
    let better = edited_copy(&base, &tmp.path().join("better"), "amt/reference/compression_ratio", -0.01);
    let o = meshbench(&["compare", s(&base), s(&better)]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    // ... `--strict` fails it (a tokenizer that drops faces also lowers the ratio).
    let o = meshbench(&["compare", s(&base), s(&better), "--strict"]);
    assert_eq!(code(&o), 1, "{}", text(&o));
    assert!(text(&o).contains("CHANGED"), "{}", text(&o));
    // A change within tolerance stays within under --strict too.
    let tiny = edited_copy(&base, &tmp.path().join("tiny"), "amt/reference/compression_ratio", -0.0001);
    let o = meshbench(&["compare", s(&base), s(&tiny), "--strict"]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    // A suite can make a metric strict on its own: `strict = true` in its tolerance.
    let strict_suite = tmp.path().join("strict.toml");
    let text_suite = std::fs::read_to_string(&suite).unwrap().replace("[tolerance.hole_rate]\n", "").replace(
        "[tolerance.failed]\nabs = 0\n",
        "[tolerance.failed]\nabs = 0\n[tolerance.hole_rate]\nabs = 0.001\nstrict = true\n",
    );
    std::fs::write(&strict_suite, text_suite).unwrap();
    let sbase = tmp.path().join("sbase");
    run(&strict_suite, &sbase, &[]);
    let fewer_holes = edited_copy(&sbase, &tmp.path().join("fewer-holes"), "hole/hole_rate", -0.5);
    let o = meshbench(&["compare", s(&sbase), s(&fewer_holes)]);
    assert_eq!(code(&o), 1, "a hole detector that stops finding holes must fail the gate: {}", text(&o));
}

/// A history of three entries of the small suite (the middle one with the nautilus quirk, so its
/// compression ratio worsens, then recovers), and its dashboard page.
fn history_dashboard(tmp: &Path) -> (PathBuf, PathBuf) {
    let fixed = small_suite(tmp, "fixed", true);
    let quirk = small_suite(tmp, "quirk", false);
    let (a, b) = (tmp.join("r1"), tmp.join("r2"));
    run(&fixed, &a, &[]);
    run(&quirk, &b, &[]);
    let hist = tmp.join("hist");
    for (run_dir, date) in [(&a, "2026-12-01T10:00:00Z"), (&b, "2026-12-02T10:00:00Z"), (&a, "2026-12-03T10:00:00+02:00")] {
        let o = meshbench(&["history", "add", s(run_dir), "--history", s(&hist), "--date", date]);
        assert_eq!(code(&o), 0, "{}", text(&o));
    }
    let out = tmp.join("dash");
    let o = meshbench(&["dashboard", "--history", s(&hist), "--out", s(&out)]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    (hist, out.join("index.html"))
}

#[test]
fn history_keeps_every_entry_and_the_dashboard_draws_series_across_revisions() {
    let tmp = tempfile::tempdir().unwrap();
    let (hist, page) = history_dashboard(tmp.path());
    // Same revision three times: three entries, ordered by date (the third date is 08:00 UTC).
    let mut entries: Vec<String> = std::fs::read_dir(hist.join("small")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    entries.sort();
    assert_eq!(entries.len(), 3, "{entries:?}");
    assert!(entries[2].starts_with("20261203T080000Z_"), "{entries:?}");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(!html.contains("<script"), "no JavaScript");
    assert!(html.contains("series across revisions"));
    // The quirk entry worsens nautilus' compression ratio: compare fails there (red point);
    // the third entry improves it back, which is not a failure of the direction-aware gate.
    let failed = html.matches("class=\"failed\"").count();
    assert!(failed >= 1, "points where compare would have failed are marked");
    assert!(html.contains("nautilus/reference = "), "points carry tooltips");
    // Every point links to its entry's record, and the links resolve from the page's folder.
    let dir = page.parent().unwrap();
    let mut links = 0;
    for href in html.split("<a href=\"").skip(1).map(|h| &h[..h.find('"').unwrap()]).filter(|h| !h.starts_with('#')) {
        assert!(href.ends_with("record.json"), "{href}");
        assert!(dir.join(href).is_file(), "{href} does not resolve from {}", dir.display());
        links += 1;
    }
    assert!(links >= 9, "{links} links");
    // The meshes that changed most between the last two entries are drawn.
    assert!(html.contains("changed most between the last two entries"));
    assert!(html.contains("src=\"data:image/png;base64,"), "thumbnails of changed meshes");
}

#[test]
fn history_add_refuses_a_folder_without_a_record() {
    let tmp = tempfile::tempdir().unwrap();
    let o = meshbench(&["history", "add", s(tmp.path()), "--history", s(&tmp.path().join("h"))]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    let o = meshbench(&["dashboard", "--history", s(&tmp.path().join("none")), "--out", s(&tmp.path().join("d"))]);
    assert_eq!(code(&o), 2, "{}", text(&o));
}

#[test]
fn history_dashboard_renders_in_headless_chromium() {
    let tmp = tempfile::tempdir().unwrap();
    let (_, page) = history_dashboard(tmp.path());
    let Some((data, px)) = chromium_screenshot(&page, tmp.path(), 1280, 2400) else { return };
    // The failure marker's red (#d62728) is on screen.
    let red = data.chunks(px).filter(|p| p[0] > 200 && p[1] < 60 && p[2] < 60).count();
    assert!(red > 20, "the red failure markers are drawn ({red} red pixels)");
}

/// `reproduce` renders its paper-style tables from the run folder read back
/// (`run_rows::read_part_rows`), so the paper tables' means are the record's figures to the last
/// bit, and nothing is computed twice.
#[test]
fn paper_tables_are_rendered_from_the_run_rows_and_equal_the_record() {
    let tmp = tempfile::tempdir().unwrap();
    let path = small_suite(tmp.path(), "plain", false);
    let suite = harness::suite::Suite::load(&path, None).unwrap();
    let out = tmp.path().join("run");
    let output = harness::run::run_suite(&suite, &harness::run::RunOptions::default(), &out).unwrap();
    let (record, rows) = harness::run_rows::read_part_rows(&out).unwrap();
    let rows = &rows;
    let ctx = harness::paper_reports::ReportContext { command: "test", corpus_source: "builtin" };
    harness::paper_reports::write_paper_reports(&record, rows, &out, &ctx, &out).unwrap();
    for f in ["paper-table1/table1.md", "paper-eval/table2.md", "paper-eval/tableS1.md"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let fig = |name: &str| output.record.figure(name).unwrap_or_else(|| panic!("no figure {name}")).value.unwrap().to_bits();
    assert_eq!(rows.table1.len(), 1);
    let t1 = rows.table1[0].summaries();
    assert_eq!(t1.len(), 2);
    for s in &t1 {
        assert_eq!(s.meshes, 10);
        assert_eq!(fig(&format!("{}/{}/compression_ratio", s.tokenizer, s.protocol)), s.compression_ratio.unwrap().to_bits());
        assert_eq!(fig(&format!("{}/{}/local_ratio", s.tokenizer, s.protocol)), s.local_ratio.unwrap().to_bits());
    }
    let ev = harness::eval::summary::summarize(&rows.eval, 0, None);
    assert_eq!((ev.len(), ev[0].pairs), (1, 6));
    assert_eq!(fig("hole/cd"), ev[0].cd.mean.unwrap().to_bits());
    assert_eq!(fig("hole/hole_rate"), ev[0].holes.rate.unwrap().to_bits());
    // The rows name the run folder's files as the record's rows do.
    assert!(rows.eval.iter().all(|r| r.pred_file.starts_with("predictions/hole/")), "{:?}", rows.eval[0].pred_file);
    let table2 = std::fs::read_to_string(out.join("paper-eval/table2.md")).unwrap();
    assert!(table2.contains("| hole |"), "{table2}");
}

#[test]
fn a_suite_scores_its_pairs_under_peer_protocols_as_eval_does() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = tmp.path().join("peers.toml");
    std::fs::write(
        &suite,
        "corpus = \"builtin\"\n[eval]\nseed = 3\npeer_protocols = [\"bpt\", \"freemesh\"]\n[[eval.method]]\nname = \"noise\"\nperturb = \"vertex_noise\"\nseed = 3\n",
    )
    .unwrap();
    let rec = tmp.path().join("run");
    let o = run(&suite, &rec, &[]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(rec.join("record.json")).unwrap()).unwrap();
    assert_eq!(record["groups"], serde_json::json!(["noise", "noise/bpt", "noise/freemesh"]));
    assert_eq!(record["rows"]["count"], 72 * 3, "the pair metrics' rows, then one per pair and protocol");
    // The same predictions through `eval --protocol`: every peer figure is the report's mean.
    let pert = tmp.path().join("pert");
    let o = meshbench(&["perturb", "--in", "builtin", "--out", s(&pert), "--seed", "3"]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    for protocol in ["bpt", "freemesh"] {
        let json = tmp.path().join(format!("{protocol}.json"));
        let pred = format!("noise={}", pert.join("vertex_noise").display());
        let o = meshbench(&["eval", "--gt", "builtin", "--pred", &pred, "--protocol", protocol, "--seed", "3", "--out", s(&tmp.path().join(protocol)), "--json", s(&json)]);
        assert_eq!(code(&o), 0, "{}", text(&o));
        let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let means = doc["protocols"][0]["methods"][0]["metrics"].as_array().unwrap().clone();
        assert!(means.len() >= 2);
        for x in means {
            let name = format!("noise/{protocol}/{protocol}.{}", x["name"].as_str().unwrap());
            let fig = record["figures"].as_array().unwrap().iter().find(|f| f["name"] == name.as_str()).unwrap_or_else(|| panic!("no figure {name}"));
            assert_eq!(fig["value"].as_f64().map(f64::to_bits), x["mean"].as_f64().map(f64::to_bits), "{name}");
        }
    }
}
