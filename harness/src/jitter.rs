//! Synthetic large corpora for scale tests: every mesh of a corpus copied N times with a small
//! deterministic jitter of its vertex positions (`meshbench corpus jitter`). Face lists are kept,
//! so per-mesh work is that of the original; positions move by up to `amplitude` × the longest
//! side of the mesh's box, so no two copies are byte-identical files.

use std::path::{Path, PathBuf};

use mesh::{Aabb, Geometry};
use metrics::sampling::seed_for;

use crate::batch::{self, BatchOptions, ItemOutcome};
use crate::corpus::CorpusItem;
use rand::{RngCore, SeedableRng};
use rand_pcg::Pcg64;
use crate::eval::pairing::stem_of;

/// Where copy `c` of the item named `name` goes below the output folder.
pub fn copy_path(out: &Path, name: &str, c: usize) -> PathBuf {
    out.join(format!("copy-{c:03}")).join(format!("{}.obj", stem_of(name)))
}

/// Writes `copies` jittered OBJ copies of every item (seeded by `seed_for(seed, "name#c")`, so
/// any thread count writes the same bytes). Per item: `Ok(files written)` or its error.
pub fn jitter_corpus(items: &[CorpusItem], out: &Path, copies: usize, amplitude: f64, seed: u64, batch: &BatchOptions) -> Vec<ItemOutcome<usize>> {
    batch::run(items, batch, |item| {
        let mesh = match item.load()?.geometry {
            Geometry::Mesh(m) => m,
            Geometry::Points(_) => return Err("a point cloud is not copied".into()),
        };
        let side = Aabb::of_points(&mesh.positions).map_or(1.0, |b| b.longest_side());
        let a = amplitude * if side > 0.0 { side } else { 1.0 };
        for c in 0..copies {
            let mut rng = Pcg64::seed_from_u64(seed_for(seed, &format!("{}#{c}", item.name)));
            let mut m = mesh.clone();
            for p in &mut m.positions {
                for x in p.iter_mut() {
                    // Uniform in [-a, a) from the top 53 bits.
                    let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                    *x += a * (2.0 * u - 1.0);
                }
            }
            let path = copy_path(out, &item.name, c);
            std::fs::create_dir_all(path.parent().expect("has a parent")).map_err(|e| format!("{}: {e}", path.display()))?;
            mesh::io::write_obj(&path, &m).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok(copies)
    })
}
