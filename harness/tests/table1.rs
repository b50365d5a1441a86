//! End-to-end tests of `meshbench tokenize`, `detokenize` and `table1`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn meshbench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meshbench")).args(args).output().expect("run meshbench")
}

fn ok(o: &Output, what: &str) -> String {
    assert_eq!(o.status.code(), Some(0), "{what}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

const GOLDEN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/golden");

/// Golden JSON suffix → (tokenizer, field holding the sequence).
const SUFFIXES: [(&str, &str, &str); 7] = [
    (".nautilus_v1_continuous.json", "nautilus", "codes"),
    (".nautilus.json", "nautilus-release", "codes"),
    (".amt.json", "amt", "tokens"),
    (".edgerunner.json", "edgerunner", "tokens"),
    (".bpt.json", "bpt", "codes"),
    (".deepmesh.json", "deepmesh", "tokens"),
    (".meshxl.json", "meshxl", "tokens"),
];

/// Every registered tokenizer, so new schemes are covered without an edit here.
fn registered() -> Vec<&'static str> {
    tokenizers::names()
}

/// Every golden, grouped by tokenizer, as (golden JSON, its OBJ).
fn goldens() -> Option<BTreeMap<&'static str, Vec<(PathBuf, PathBuf)>>> {
    let root = Path::new(GOLDEN);
    if !root.is_dir() {
        test_support::skip(test_support::REQUIRE_SHARED, &format!("tokenize parity: {} is absent", root.display()));
        return None;
    }
    let mut out: BTreeMap<&'static str, Vec<(PathBuf, PathBuf)>> = BTreeMap::new();
    for sub in ["synthetic", "corpus"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(sub)).unwrap().map(|e| e.unwrap().path()).collect();
        files.sort();
        for f in files {
            let name = f.file_name().unwrap().to_string_lossy().to_string();
            // The longer suffix first, so `x.nautilus_v1_continuous.json` is not taken for `.json` of another.
            if let Some((suffix, tok, _)) = SUFFIXES.iter().find(|(s, _, _)| name.ends_with(s)) {
                let obj = f.with_file_name(format!("{}.obj", name.trim_end_matches(suffix)));
                out.entry(tok).or_default().push((f, obj));
            }
        }
    }
    Some(out)
}

#[test]
fn tokenize_matches_every_golden_token_for_token() {
    let Some(groups) = goldens() else { return };
    let mut checked = 0;
    let mut failures = Vec::new();
    for (tok, files) in &groups {
        let field = SUFFIXES.iter().find(|s| s.1 == *tok).unwrap().2;
        // One process per tokenizer over all its meshes (JSON Lines in argument order).
        let mut args = vec!["tokenize", "--tokenizer", tok, "--protocol", "reference", "--json"];
        let objs: Vec<String> = files.iter().map(|(_, o)| o.to_string_lossy().into_owned()).collect();
        args.extend(objs.iter().map(String::as_str));
        let out = ok(&meshbench(&args), tok);
        let lines: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        assert_eq!(lines.len(), files.len(), "{tok}: one JSON line per mesh");
        for ((golden, _), got) in files.iter().zip(&lines) {
            let g: Value = serde_json::from_str(&std::fs::read_to_string(golden).unwrap()).unwrap();
            let keys: Vec<&str> = got.as_object().unwrap().keys().map(String::as_str).collect();
            let mut sorted = keys.clone();
            sorted.sort_unstable();
            // `model_input_ids` is printed exactly where the reference adds BOS/EOS/offsets, which
            // is where its golden records them.
            // The Nautilus goldens record only the codes; its model reads them followed by EOS
            // 4096 (tokenizers.md: no BOS id, a learned start embedding), which is checked here.
            let mut want_keys = vec!["compression_ratio", "compression_ratio_input", "faces", "faces_input", "local_ratio"];
            if g.get("model_input_ids").is_some() || tok.starts_with("nautilus") {
                want_keys.push("model_input_ids");
            }
            if g.get("model_input_ids").is_none() && tok.starts_with("nautilus") {
                let mut want = got["tokens"].as_array().unwrap().clone();
                want.push(Value::from(4096));
                assert_eq!(got["model_input_ids"].as_array().unwrap(), &want, "{tok}: model ids = codes + EOS 4096");
            }
            want_keys.extend(["protocol", "tokenizer", "tokens"]);
            assert_eq!(sorted, want_keys, "tokenize --json keys ({tok})");
            let name = golden.file_name().unwrap().to_string_lossy().to_string();
            if let Some(want) = g.get("model_input_ids") {
                if got["model_input_ids"] != *want {
                    failures.push(format!("{name} [{tok}]: model_input_ids differ"));
                }
            }
            if got["tokens"] != g[field] {
                let a = got["tokens"].as_array().unwrap();
                let b = g[field].as_array().unwrap();
                let at = a.iter().zip(b).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()));
                failures.push(format!("{name} [{tok}]: first difference at token {at} (lengths {} vs {})", a.len(), b.len()));
            }
            if got["faces"] != g["n_faces"] {
                failures.push(format!("{name} [{tok}]: faces {} vs golden n_faces {}", got["faces"], g["n_faces"]));
            }
            let ratio = got["compression_ratio"].as_f64().unwrap();
            let want = g["ratio"].as_f64().unwrap();
            if (ratio - want).abs() > 1e-12 {
                failures.push(format!("{name} [{tok}]: ratio {ratio} vs golden {want}"));
            }
            checked += 1;
        }
    }
    assert!(checked >= 160, "only {checked} goldens found");
    assert!(failures.is_empty(), "{} of {checked} goldens differ:\n{}", failures.len(), failures.join("\n"));
    eprintln!("tokenize parity: {checked} goldens equal element for element");
}

fn write_obj(dir: &Path, name: &str) -> PathBuf {
    // A closed octahedron plus a separate triangle.
    let text = "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\nv 3 3 3\nv 4 3 3\nv 3 4 3\n\
                f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\nf 7 8 9\n";
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Quantises a dequantised bin centre in [-1, 1] back to its grid index.
fn requantise(x: f64, levels: u32) -> u32 {
    (((x + 1.0) / 2.0 * levels as f64).floor() as i64).clamp(0, levels as i64 - 1) as u32
}

/// Multiset of faces as sorted grid-coordinate corner triples.
fn face_set(vertices: &[[u32; 3]], faces: &[[u32; 3]]) -> Vec<[[u32; 3]; 3]> {
    let mut out: Vec<[[u32; 3]; 3]> = faces
        .iter()
        .map(|f| {
            let mut c = f.map(|i| vertices[i as usize]);
            c.sort_unstable();
            c
        })
        .collect();
    out.sort_unstable();
    out
}

fn triples(v: &Value) -> Vec<[u32; 3]> {
    v.as_array().unwrap().iter().map(|t| {
        let t: Vec<u32> = t.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as u32).collect();
        [t[0], t[1], t[2]]
    }).collect()
}

fn read_obj(path: &Path, levels: u32) -> (Vec<[u32; 3]>, Vec<[u32; 3]>) {
    let text = std::fs::read_to_string(path).unwrap();
    let (mut v, mut f) = (Vec::new(), Vec::new());
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.map(|s| s.parse().unwrap()).collect();
                v.push([requantise(c[0], levels), requantise(c[1], levels), requantise(c[2], levels)]);
            }
            Some("f") => {
                let i: Vec<u32> = it.map(|s| s.split('/').next().unwrap().parse::<u32>().unwrap() - 1).collect();
                f.push([i[0], i[1], i[2]]);
            }
            _ => {}
        }
    }
    (v, f)
}

#[test]
fn dump_then_detokenize_gives_the_encoded_faces_back() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write_obj(dir.path(), "octa.obj");
    for tok in registered() {
        for protocol in ["reference", "common"] {
            let dump = dir.path().join(format!("{tok}.{protocol}.dump.json"));
            ok(
                &meshbench(&["tokenize", "--tokenizer", tok, "--protocol", protocol, "--dump", dump.to_str().unwrap(), obj.to_str().unwrap()]),
                tok,
            );
            let d: Value = serde_json::from_str(&std::fs::read_to_string(&dump).unwrap()).unwrap();
            assert_eq!(d["format"], "meshbench-token-dump/1");
            assert_eq!(d["round_trip"], true, "{tok} {protocol}");
            assert_eq!(d["faces_input"], 9);
            let levels = d["levels"].as_u64().unwrap() as u32;
            let t = tokenizers::by_name(tok, &tokenizers::Options::default()).unwrap();
            let p = if protocol == "reference" { harness::spec::Protocol::Reference } else { harness::spec::Protocol::Common };
            assert_eq!(Some(levels), harness::table1::measure::protocol_levels(t.as_ref(), p), "{tok} {protocol}");
            let n_tokens = d["tokens"].as_array().unwrap().len();
            assert_eq!(d["n_tokens"].as_u64().unwrap() as usize, n_tokens);
            let faces = d["faces_encoded"].as_u64().unwrap() as f64;
            // serde_json's default float parser is not always correctly rounded: compare to 1 ulp-ish.
            let cr = d["compression_ratio"].as_f64().unwrap();
            assert!((cr - n_tokens as f64 / (9.0 * faces)).abs() < 1e-15, "{tok} {protocol}: {cr}");
            let enc = face_set(&triples(&d["encoded_mesh"]["vertices"]), &triples(&d["encoded_mesh"]["faces"]));
            let dec = face_set(&triples(&d["decoded_mesh"]["vertices"]), &triples(&d["decoded_mesh"]["faces"]));
            assert_eq!(enc, dec, "{tok} {protocol}: the dump's decoded mesh");

            // The dump itself is a detokenize input (levels read from it).
            let out = dir.path().join(format!("{tok}.{protocol}.obj"));
            let text = ok(&meshbench(&["detokenize", dump.to_str().unwrap(), "-o", out.to_str().unwrap()]), tok);
            assert!(text.contains("invalid_tokens: 0") && text.contains("ignored_tokens: 0"), "{text}");
            let (v, f) = read_obj(&out, levels);
            assert_eq!(face_set(&v, &f), enc, "{tok} {protocol}: detokenized OBJ");

            // `tokenize --json` output and a bare array decode the same (levels from protocol / --levels).
            // TreeMeshGPT's `tokens` there are the reference's own ids (vertex ranks, STOP -1,
            // EOS -2), not the coordinate steps the decoder reads: only the dump and the bare
            // array are decoder inputs for it.
            let json = dir.path().join(format!("{tok}.{protocol}.tokens.json"));
            let reference_ids_are_tokens = tok != "treemeshgpt";
            let line = ok(&meshbench(&["tokenize", "--tokenizer", tok, "--protocol", protocol, "--json", obj.to_str().unwrap()]), tok);
            std::fs::write(&json, &line).unwrap();
            let out2 = dir.path().join(format!("{tok}.{protocol}.2.obj"));
            if reference_ids_are_tokens {
                ok(&meshbench(&["detokenize", "--tokenizer", tok, json.to_str().unwrap(), "-o", out2.to_str().unwrap()]), tok);
                assert!(std::fs::read(&out).unwrap() == std::fs::read(&out2).unwrap(), "{tok} {protocol}: detokenize of the dump and of tokenize --json differ");
            }
            let bare = dir.path().join(format!("{tok}.{protocol}.bare.json"));
            std::fs::write(&bare, serde_json::to_string(&d["tokens"]).unwrap()).unwrap();
            let out3 = dir.path().join(format!("{tok}.{protocol}.3.obj"));
            let lv = levels.to_string();
            ok(&meshbench(&["detokenize", "--tokenizer", tok, "--levels", &lv, bare.to_str().unwrap(), "-o", out3.to_str().unwrap()]), tok);
            assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&out3).unwrap());
        }
    }
}

#[test]
fn garbage_token_files_give_counts_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let garbage = dir.path().join("garbage.json");
    let mut state = 0x9e3779b97f4a7c15u64;
    let mut values: Vec<String> = Vec::new();
    for _ in 0..3000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        values.push(match state % 11 {
            0 => "-5".into(),
            1 => "1e12".into(),
            2 => "4294967296".into(),
            _ => (state % 5000).to_string(),
        });
    }
    std::fs::write(&garbage, format!("[{}]", values.join(","))).unwrap();
    for tok in registered() {
        let out = dir.path().join(format!("{tok}.obj"));
        let o = meshbench(&["detokenize", "--tokenizer", tok, garbage.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        let text = ok(&o, tok);
        let count = |key: &str| -> usize {
            let line = text.lines().find(|l| l.starts_with(key)).unwrap_or_else(|| panic!("{tok}: no {key} in {text}"));
            line[key.len()..].split_whitespace().next().unwrap().parse().unwrap()
        };
        assert_eq!(count("tokens: "), 3000);
        assert!(count("non_u32_entries: ") > 0);
        assert!(count("invalid_tokens: ") + count("ignored_tokens: ") > 0, "{tok}: garbage must be counted: {text}");
        assert!(out.is_file());
    }
    // Not JSON at all, or no tokenizer to decode with: an error message, exit 2, no panic.
    std::fs::write(&garbage, "\u{1}\u{2} not json").unwrap();
    let o = meshbench(&["detokenize", "--tokenizer", "amt", garbage.to_str().unwrap(), "-o", dir.path().join("x.obj").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not JSON"));
    std::fs::write(&garbage, "[1,2,3]").unwrap();
    let o = meshbench(&["detokenize", garbage.to_str().unwrap(), "-o", dir.path().join("x.obj").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--tokenizer"));
}

const TABLE1_FILES: [&str; 21] = [
    "table1.md",
    "rows.csv",
    "rows.parquet",
    "summary.csv",
    "locality.csv",
    "compression-vs-faces-reference.png",
    "compression-vs-faces-reference.svg",
    "compression-vs-faces-common.png",
    "compression-vs-faces-common.svg",
    "local-ratio-histogram-reference.png",
    "local-ratio-histogram-reference.svg",
    "local-ratio-histogram-common.png",
    "local-ratio-histogram-common.svg",
    "token-budget-reference.png",
    "token-budget-reference.svg",
    "token-budget-common.png",
    "token-budget-common.svg",
    "locality-profile-reference.png",
    "locality-profile-reference.svg",
    "locality-profile-common.png",
    "locality-profile-common.svg",
];

#[test]
fn table1_on_builtin_writes_every_file_and_is_thread_independent() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t1");
    let json = dir.path().join("t1.json");
    let args = |threads: &'static str| {
        vec!["--threads", threads, "table1", "--out", out.to_str().unwrap().to_string().leak(), "--json", json.to_str().unwrap().to_string().leak()]
    };
    let text = ok(&meshbench(&args("1")), "table1 --threads 1");
    assert!(text.contains("| nautilus | reference |"), "{text}");
    let first: Vec<Vec<u8>> = TABLE1_FILES.iter().map(|f| std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))).collect();
    let first_json = std::fs::read(&json).unwrap();
    for (f, bytes) in TABLE1_FILES.iter().zip(&first) {
        assert!(bytes.len() > 100, "{f} is nearly empty");
    }
    ok(&meshbench(&args("2")), "table1 --threads 2");
    for (f, bytes) in TABLE1_FILES.iter().zip(&first) {
        assert!(std::fs::read(out.join(f)).unwrap() == *bytes, "{f} differs between --threads 1 and 2");
    }
    assert_eq!(std::fs::read(&json).unwrap(), first_json);

    // Every builtin mesh has one row per tokenizer × protocol, with a status.
    let stats: Value = serde_json::from_str(&ok(&meshbench(&["corpus", "stats", "--json", "builtin"]), "stats")).unwrap();
    let meshes: Vec<String> = stats["items"].as_array().unwrap().iter().map(|i| i["name"].as_str().unwrap().to_string()).collect();
    let mut reader = csv::Reader::from_path(out.join("rows.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |n: &str| headers.iter().position(|h| h == n).unwrap_or_else(|| panic!("no column {n}"));
    let (c_mesh, c_status, c_tok, c_rt) = (col("mesh"), col("status"), col("tokenizer"), col("round_trip"));
    for c in [
        "faces_input",
        "faces_encoded",
        "tokens",
        "compression_ratio",
        "compression_ratio_input",
        "local_ratio",
        "local_vtx_uniq",
        "local_ratio_coord",
        "repo_ratio",
        "over_limit",
        "faces_recovered",
        "decoded_invalid_tokens",
        "fits_12000",
        "fits_17200",
    ] {
        col(c);
    }
    let mut per_mesh: BTreeMap<String, usize> = BTreeMap::new();
    let mut rows = 0;
    for r in reader.records() {
        let r = r.unwrap();
        // A reference rejection is a finding (its own status), never an error.
        if r[c_status].starts_with("rejected: ") {
            assert!(r[c_rt].is_empty(), "{:?}", r);
        } else {
            assert_eq!(&r[c_status], "ok", "{:?}", r);
            // Silksong's reference decoder is lossy: its edge graph need not come back either.
            let lossy = tokenizers::by_name(&r[c_tok], &tokenizers::Options::default()).is_some_and(|t| t.lossy_faces());
            if !lossy {
                assert_eq!(&r[c_rt], "true", "{:?}", r);
            }
        }
        assert!(!r[c_tok].is_empty());
        *per_mesh.entry(r[c_mesh].to_string()).or_default() += 1;
        rows += 1;
    }
    let n_tok = registered().len();
    assert_eq!(rows, meshes.len() * n_tok * 2);
    assert_eq!(per_mesh.len(), meshes.len());
    assert!(per_mesh.values().all(|&n| n == n_tok * 2));

    let doc: Value = serde_json::from_slice(&first_json).unwrap();
    assert_eq!(doc["corpus"], "builtin");
    assert_eq!(doc["meshes"].as_u64().unwrap() as usize, meshes.len());
    let jrows = doc["rows"].as_array().unwrap();
    assert_eq!(jrows.len(), n_tok * 2);
    for r in jrows {
        let mut keys: Vec<&str> = r.as_object().unwrap().keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(
            keys,
            [
                "compression_ratio",
                "compression_ratio_input",
                "failed",
                "local_ratio",
                "local_ratio_coord",
                "over_limit",
                "protocol",
                "ptme",
                "rejected",
                "repo_ratio",
                "tokenizer"
            ]
        );
        assert_eq!(r["failed"], 0);
        // PTME (entropy in bits × compression rate) for every tokenizer: positive, at most
        // log2(vocabulary) × compression
        let (ptme, cr) = (r["ptme"].as_f64().unwrap(), r["compression_ratio"].as_f64().unwrap());
        assert!(ptme > 0.0 && ptme < 32.0 * cr, "{r}");
    }
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    for needle in ["**72 meshes**", "Made by: `meshbench table1 --out", "| amt | reference |", "0.462", "Token budgets", "fit 12,000", "fit 17,200", "Locality profile", "## Definitions", "| PTME |", "*PTME*: FreeMesh's per-token mesh entropy"] {
        assert!(md.contains(needle), "table1.md lacks {needle:?}");
    }
    assert!(!md.contains("--threads"));
}

#[test]
fn table1_counts_failures_and_keeps_every_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let corpus = dir.path().join("corpus");
    std::fs::create_dir(&corpus).unwrap();
    write_obj(&corpus, "a_good.obj");
    std::fs::write(corpus.join("b_broken.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    // Loads, but every face collapses: preprocessing fails.
    std::fs::write(corpus.join("c_flat.obj"), "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n").unwrap();
    let out = dir.path().join("out");
    let json = dir.path().join("s.json");
    let o = meshbench(&["table1", "--corpus", corpus.to_str().unwrap(), "--tokenizers", "amt,nautilus", "--protocol", "common", "--out", out.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "failures exit 1: {}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("rows.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(lines.len(), 3 * 2);
    assert!(lines[0].starts_with("a_good.obj,amt,common,ok,9,"), "{}", lines[0]);
    assert!(lines[2].starts_with("b_broken.obj,amt,common,error: ") && lines[2].contains("b_broken.obj"), "{}", lines[2]);
    assert!(lines[4].starts_with("c_flat.obj,amt,common,error: ") && lines[4].contains("preprocessing"), "{}", lines[4]);
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["meshes"], 3);
    assert!(doc["rows"].as_array().unwrap().iter().all(|r| r["failed"] == 2));
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    assert!(md.contains("**3 meshes**, 2 with at least one failed row; 4 of 6 rows"), "{md}");
    assert!(md.contains("## Failures (4 rows)"), "{md}");
}

#[test]
fn unknown_tokenizer_is_an_invalid_invocation() {
    let o = meshbench(&["tokenize", "--tokenizer", "nope", "x.obj"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("registered: naive"));
    let o = meshbench(&["table1", "--tokenizers", "amt,nope", "--out", "/nonexistent/never"]);
    assert_eq!(o.status.code(), Some(2));
}

/// `table1` is a front end over the suite run: with `--record` its run folder is a record that
/// `compare` reads, and the report's means are the record's figures, bit for bit.
#[test]
fn table1_record_is_the_run_behind_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let (out, json, record) = (dir.path().join("t1"), dir.path().join("t1.json"), dir.path().join("run"));
    let p = |p: &Path| p.to_str().unwrap().to_string();
    let args = ["table1", "--tokenizers", "nautilus,amt", "--out", &p(&out), "--json", &p(&json), "--record", &p(&record)];
    ok(&meshbench(&args), "table1 --record");
    for f in ["record.json", "rows.csv", "rows.parquet", "timing.json"] {
        assert!(record.join(f).is_file(), "{f} missing from the run folder");
    }
    let rec: Value = serde_json::from_str(&std::fs::read_to_string(record.join("record.json")).unwrap()).unwrap();
    assert_eq!(rec["suite"]["kind"], "table1");
    assert_eq!(rec["meshes_run"], 72);
    let figure = |name: &str| -> f64 {
        rec["figures"].as_array().unwrap().iter().find(|f| f["name"] == name).unwrap_or_else(|| panic!("no figure {name}"))["value"].as_f64().unwrap()
    };
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = summary["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for r in rows {
        let group = format!("{}/{}", r["tokenizer"].as_str().unwrap(), r["protocol"].as_str().unwrap());
        for m in ["compression_ratio", "local_ratio"] {
            assert_eq!(r[m].as_f64().unwrap().to_bits(), figure(&format!("{group}/{m}")).to_bits(), "{group}/{m}");
        }
    }
    // Without --record the run folder is scratch; the report is the same.
    let out2 = dir.path().join("t1b");
    ok(&meshbench(&["table1", "--tokenizers", "nautilus,amt", "--out", &p(&out2)]), "table1");
    assert_eq!(std::fs::read(out.join("rows.csv")).unwrap(), std::fs::read(out2.join("rows.csv")).unwrap());
    let compare = meshbench(&["compare", &p(&record), &p(&record), "--strict"]);
    ok(&compare, "compare RUN RUN --strict");
}

/// `meshbench report RUN` renders a stored run's Table 1 from its rows (record.json, rows.csv,
/// locality.csv): every file `table1` wrote is the same bytes, table1.md up to the line naming
/// the command that made it.
#[test]
fn report_renders_a_stored_table1_run_as_table1_did() {
    let dir = tempfile::tempdir().unwrap();
    let (out, record, rep) = (dir.path().join("t1"), dir.path().join("run"), dir.path().join("rep"));
    let p = |p: &Path| p.to_str().unwrap().to_string();
    ok(&meshbench(&["table1", "--tokenizers", "nautilus,amt,silksong", "--out", &p(&out), "--record", &p(&record)]), "table1 --record");
    assert!(record.join("locality.csv").is_file());
    ok(&meshbench(&["report", &p(&record), "--out", &p(&rep)]), "report");
    let rendered = rep.join("paper-table1");
    let mut files: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    let drop_made_by = |b: Vec<u8>| String::from_utf8(b).unwrap().lines().filter(|l| !l.starts_with("Made by:")).collect::<Vec<_>>().join("\n");
    for f in &files {
        let (a, b) = (std::fs::read(out.join(f)).unwrap(), std::fs::read(rendered.join(f)).unwrap_or_else(|_| panic!("report did not write {f:?}")));
        if f == "table1.md" {
            assert_eq!(drop_made_by(a), drop_made_by(b), "{f:?}");
        } else {
            assert!(a == b, "{f:?} differs between table1 and report");
        }
    }
    // An edited locality.csv is refused, naming the file: the record's hash covers it.
    let loc = record.join("locality.csv");
    let text = std::fs::read_to_string(&loc).unwrap();
    std::fs::write(&loc, text.replacen(",1,", ",1,9", 1)).unwrap();
    let o = meshbench(&["report", &p(&record), "--out", &p(&rep)]);
    assert_ne!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr).contains("locality.csv"), "{}", String::from_utf8_lossy(&o.stderr));
}
