//! Mesh Silksong over the shared corpus (`../shared/corpus/obj`, 1,500 OBJ files), reference
//! protocol, to compare with the authors' own run (`../shared/reference/tokenizers-2.md` §Results:
//! 1425 ok of which 58 over the 10240-token limit, 75 rejected, mean ratio 0.2628 with N = faces
//! after processing, 0.2398 with N = input faces, edges round-trip on 1005/1425, faces on 133/1425).
//!
//!     cargo run --release -p tokenizers --example silksong_corpus [-- DIR]
//!
//! Measured here (05:50 UTC, 2026-12-15): files 1500, ok 1425 (58 over the limit), rejected 75 (36 NM_verts
//! exceed limit, 35 mobius, 3 max lv, 1 edge graph edges), mean ratio 0.2628 / 0.2398, edges 1005/1425,
//! faces 133/1425 — the authors' figures exactly; 131 s single-threaded (87 ms per mesh).
//!
//! Prints the counts, the rejection reasons, the two mean ratios, the edge round-trip count and the
//! face recovery rate of the reference decoder (decoded faces equal to the processed faces as a
//! multiset of grid triples), then one line per rejected file.

use std::collections::BTreeMap;

use tokenizers::silksong::{self, Silksong};
use tokenizers::{EncodeError, Tokenizer};

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/corpus/obj").into());
    let files = test_support::obj_files_in(std::path::Path::new(&dir));
    let tok = Silksong;
    let (mut ok, mut over, mut edges_ok, mut faces_ok) = (0usize, 0usize, 0usize, 0usize);
    let (mut sum_ratio, mut sum_ratio_input) = (0.0f64, 0.0f64);
    let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
    let mut rejected = Vec::new();
    let started = std::time::Instant::now();
    for path in &files {
        let mesh = test_support::load_mesh(path);
        let prepared = match tok.prepare_reference(&mesh) {
            Ok(p) => p,
            Err(e) => {
                rejected.push(format!("{}: prep: {e}", path.display()));
                *reasons.entry(format!("prep: {e}")).or_default() += 1;
                continue;
            }
        };
        match silksong::encode_with_trace(&prepared.mesh) {
            Ok((enc, _)) => {
                ok += 1;
                over += usize::from(tok.over_limit(&enc));
                let n = enc.tokens.len() as f64;
                sum_ratio += n / (9.0 * enc.faces_encoded() as f64);
                sum_ratio_input += n / (9.0 * mesh.faces.len() as f64);
                let dec = silksong::decode_full(&enc.tokens);
                if silksong::edge_multiset_decoded(&dec) == silksong::edge_multiset_mesh(&enc.mesh)
                {
                    edges_ok += 1;
                }
                let key = |v: &[[u32; 3]], f: &[usize; 3]| {
                    let mut t = f.map(|x| v[x]);
                    t.sort_unstable();
                    t
                };
                let mut got: Vec<_> = dec.faces.iter().map(|f| key(&dec.vertices, f)).collect();
                let verts = &enc.mesh.vertices;
                let mut want: Vec<_> = enc
                    .mesh
                    .faces
                    .iter()
                    .map(|f| key(verts, &f.map(|x| x as usize)))
                    .collect();
                got.sort_unstable();
                want.sort_unstable();
                faces_ok += usize::from(got == want);
            }
            Err(EncodeError::Rejected(r)) => {
                let cause = r
                    .split(':')
                    .next()
                    .unwrap_or(&r)
                    .split(" > ")
                    .next()
                    .unwrap()
                    .to_string();
                let cause = if cause.starts_with("[Encoder] max lv") {
                    "[Encoder] max lv".into()
                } else {
                    cause
                };
                *reasons.entry(cause).or_default() += 1;
                rejected.push(format!("{}: rejected: {r}", path.display()));
            }
            Err(e) => {
                *reasons.entry(format!("error: {e}")).or_default() += 1;
                rejected.push(format!("{}: error: {e}", path.display()));
            }
        }
    }
    println!(
        "files {}, ok {ok} (over the {}-token limit {over}), rejected {}",
        files.len(),
        silksong::MAX_SEQ_LENGTH,
        files.len() - ok
    );
    for (r, n) in &reasons {
        println!("  {n:5}  {r}");
    }
    println!(
        "mean ratio (N = faces after processing) {:.4}",
        sum_ratio / ok as f64
    );
    println!(
        "mean ratio (N = input faces)            {:.4}",
        sum_ratio_input / ok as f64
    );
    println!(
        "round trip: edges {edges_ok}/{ok}, faces (reference decoder) {faces_ok}/{ok} = {:.1} %",
        100.0 * faces_ok as f64 / ok as f64
    );
    println!("time {:.1} s", started.elapsed().as_secs_f64());
    for r in rejected {
        println!("{r}");
    }
}
