//! Bit-identity guard for the speed work: per-face self-intersection verdicts (both modes, as
//! FNV-1a hashes of the sorted pair list and of the per-face hit flags) and every topology figure
//! (default weld and PyMeshLab preparation) on every third mesh of the shared corpus (500 meshes),
//! with `intersecting_faces` asserted to give the same per-face flags as the pair search,
//! compared line by line with `tests/data/corpus_snapshot.tsv`, which was written by the code
//! *before* the optimisations. Regenerate only when a change of results is intended:
//! `MESHBENCH_WRITE_SNAPSHOT=1 cargo test --release -p metrics --test corpus_snapshot`.
//! Skips without ../shared.

use metrics::intersection::{intersecting_faces, self_intersections, BroadPhase, SiMode};
use metrics::topology::{analyze, TopologyOptions};

const SNAPSHOT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/corpus_snapshot.tsv"
);

fn fnv(bytes: impl IntoIterator<Item = u8>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// One line: file, then per mode faces / pair-hash / per-face-flag hash, then topology figures.
fn line(name: &str, m: &mesh::Mesh) -> String {
    let welded = metrics::topology::weld_exact(m).0;
    let mut cols = vec![name.to_string()];
    for mode in [SiMode::Meshlab, SiMode::Exact] {
        let si = self_intersections(&welded, mode);
        let mut hit = vec![false; welded.faces.len()];
        for &(i, j) in &si.pairs {
            hit[i as usize] = true;
            hit[j as usize] = true;
        }
        // the output-sensitive per-face search must give the same flags
        let faces = intersecting_faces(&welded, mode, BroadPhase::default(), u64::MAX);
        assert_eq!(
            faces.hit, hit,
            "{name} {mode:?}: intersecting_faces differs from the pair search"
        );
        cols.push(format!(
            "{}:{}:{:016x}:{:016x}",
            mode_name(mode),
            si.faces,
            fnv(si
                .pairs
                .iter()
                .flat_map(|&(i, j)| i.to_le_bytes().into_iter().chain(j.to_le_bytes()))),
            fnv(hit.iter().map(|&h| h as u8))
        ));
    }
    for (label, opts) in [
        ("weld", TopologyOptions::default()),
        ("pymeshlab", TopologyOptions::PYMESHLAB),
    ] {
        cols.push(format!("{label}:{:?}", analyze(m, &opts)));
    }
    cols.join("\t")
}

fn mode_name(m: SiMode) -> &'static str {
    match m {
        SiMode::Meshlab => "meshlab",
        SiMode::Exact => "exact",
    }
}

#[test]
fn si_and_topology_unchanged_on_500_corpus_meshes() {
    let Some(dir) = test_support::shared("corpus/obj") else {
        return;
    };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let lines: Vec<String> = files
        .iter()
        .step_by(3)
        .map(|p| {
            line(
                &p.file_name().unwrap().to_string_lossy(),
                &test_support::load_mesh(p),
            )
        })
        .collect();
    let got = lines.join("\n") + "\n";
    if std::env::var_os("MESHBENCH_WRITE_SNAPSHOT").is_some() {
        std::fs::write(SNAPSHOT, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(SNAPSHOT).expect("tests/data/corpus_snapshot.tsv");
    let mut diffs = 0;
    for (g, w) in got.lines().zip(want.lines()) {
        if g != w {
            diffs += 1;
            if diffs <= 5 {
                eprintln!("changed:\n  now  {g}\n  was  {w}");
            }
        }
    }
    assert_eq!(
        got.lines().count(),
        want.lines().count(),
        "mesh count differs"
    );
    assert_eq!(diffs, 0, "{diffs} meshes changed");
}
