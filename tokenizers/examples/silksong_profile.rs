//! Times Mesh Silksong's own work over the shared corpus, phase by phase, for comparing two builds
//! (wall time) or for a profiler (callgrind, perf): the meshes are read and the `common` protocol
//! prepared before anything is timed, then every run does, per mesh and protocol, Silksong's
//! reference preprocessing (`prepare_reference`), `encode`, and `decode` of the tokens, each phase
//! over all meshes in its own `#[inline(never)]` function (`prep_all`, `encode_all`, `decode_all`),
//! so a callgrind profile gives each phase's instructions as that function's inclusive cost.
//!
//!     cargo run --release -p tokenizers --example silksong_profile -- [--stride K] [--runs R] [DIR]
//!     valgrind --tool=callgrind --callgrind-out-file=cg.out \
//!         $CARGO_TARGET_DIR/release/examples/silksong_profile --stride 10 --runs 1
//!     callgrind_annotate --inclusive=yes cg.out | grep -E '_all|PROGRAM'
//!
//! `--stride K` takes every K-th file of the sorted corpus (default 1: all 1,500), `--runs R` repeats
//! the timed phases (default 3; the per-phase minimum is printed). The last line is a fingerprint
//! (FNV-1a over every token, decoded vertex and face, and rejection message) that must not change
//! when only speed changed.

use std::hint::black_box;
use std::time::Instant;

use mesh::prep::Prepared;
use mesh::Mesh;
use tokenizers::silksong::Silksong;
use tokenizers::{Decoded, EncodeError, Encoding, Tokenizer};

// The meshbench binary's allocator, so allocation costs are the harness's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

struct Fnv(u64);

impl Fnv {
    fn add(&mut self, x: u64) {
        for b in x.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
}

#[inline(never)]
fn prep_all(meshes: &[Mesh]) -> Vec<Option<Prepared>> {
    meshes.iter().map(|m| Silksong.prepare_reference(m).ok()).collect()
}

#[inline(never)]
fn encode_all(inputs: &[&Prepared]) -> Vec<Result<Encoding, EncodeError>> {
    inputs.iter().map(|p| Silksong.encode(&p.mesh)).collect()
}

#[inline(never)]
fn decode_all(encodings: &[&Encoding]) -> Vec<Decoded> {
    encodings.iter().map(|e| Silksong.decode(&e.tokens, e.mesh.levels)).collect()
}

fn main() {
    let mut stride = 1usize;
    let mut runs = 3usize;
    let mut dir: String = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/corpus/obj").into();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut num = |what: &str| -> usize {
            args.next()
                .and_then(|v| v.parse().ok())
                .filter(|&n| n > 0)
                .unwrap_or_else(|| panic!("{what} needs a positive number"))
        };
        match a.as_str() {
            "--stride" => stride = num("--stride"),
            "--runs" => runs = num("--runs"),
            _ => dir = a,
        }
    }
    let files = test_support::obj_files_in(std::path::Path::new(&dir));
    let meshes: Vec<Mesh> = files.iter().step_by(stride).map(|p| test_support::load_mesh(p)).collect();
    let common: Vec<Option<Prepared>> = meshes.iter().map(|m| Silksong.prepare_common(m).ok()).collect();

    let mut best = [f64::INFINITY; 3];
    let mut fingerprint = 0u64;
    let (mut encoded, mut inputs_n) = (0usize, 0usize);
    for _ in 0..runs {
        let t = Instant::now();
        let reference = black_box(prep_all(&meshes));
        let prep_s = t.elapsed().as_secs_f64();
        let inputs: Vec<&Prepared> = reference.iter().chain(&common).flatten().collect();
        let t = Instant::now();
        let encodings = black_box(encode_all(&inputs));
        let encode_s = t.elapsed().as_secs_f64();
        let ok: Vec<&Encoding> = encodings.iter().flatten().collect();
        let t = Instant::now();
        let decoded = black_box(decode_all(&ok));
        let decode_s = t.elapsed().as_secs_f64();
        for (b, s) in best.iter_mut().zip([prep_s, encode_s, decode_s]) {
            *b = b.min(s);
        }
        let mut h = Fnv(0xcbf2_9ce4_8422_2325);
        for e in &encodings {
            match e {
                Ok(e) => e.tokens.iter().for_each(|&t| h.add(u64::from(t))),
                Err(err) => err.to_string().bytes().for_each(|b| h.add(u64::from(b))),
            }
        }
        for d in &decoded {
            d.mesh.vertices.iter().flatten().chain(d.mesh.faces.iter().flatten()).for_each(|&x| h.add(u64::from(x)));
            h.add(d.invalid_tokens as u64);
            h.add(d.ignored_tokens as u64);
        }
        fingerprint = h.0;
        (encoded, inputs_n) = (ok.len(), inputs.len());
    }
    let per = |s: f64, n: usize| 1e3 * s / n.max(1) as f64;
    println!("meshes {}, inputs (reference + common) {inputs_n}, encoded {encoded}, runs {runs} (minimum per phase)", meshes.len());
    println!("prepare_reference {:8.3} s  {:.3} ms/mesh", best[0], per(best[0], meshes.len()));
    println!("encode            {:8.3} s  {:.3} ms/input", best[1], per(best[1], inputs_n));
    println!("decode            {:8.3} s  {:.3} ms/encoding", best[2], per(best[2], encoded));
    println!("fingerprint {fingerprint:016x}");
}
