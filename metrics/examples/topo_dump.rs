//! Output guard for changes to `topology`: `topo_dump PATH...` prints, for every mesh (a
//! directory PATH means every `.obj` in it), `{:?}` of the `Topology` under every combination
//! of `TopologyOptions` (the four `WeldMode`s the command line offers among them) on the mesh as
//! loaded, `analyze_indexed` of the mesh as loaded, a hash of `weld_exact`'s mesh, and the
//! default analysis of the welded mesh subdivided twice (×16 faces, as `si_bench topo16` runs
//! it). Diff the output of two builds: it must be byte-identical.

#[path = "common/obj_files.rs"]
mod common;
use common::obj_files;
#[path = "common/subdivide.rs"]
mod subdivide;
use subdivide::subdivide;
use metrics::topology::{analyze, analyze_indexed, weld_exact, TopologyOptions};

/// FNV-1a over the welded positions' bits and face indices (and the merge count).
fn mesh_hash(m: &mesh::Mesh, merged: usize) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    };
    eat(merged as u64);
    eat(m.positions.len() as u64);
    for p in &m.positions {
        p.iter().for_each(|c| eat(c.to_bits()));
    }
    for f in &m.faces {
        f.iter().for_each(|&v| eat(v as u64));
    }
    h
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    assert!(args.len() > 1, "usage: topo_dump PATH...");
    for p in obj_files(args[1..].iter().cloned()) {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let m = match mesh::io::load(&p).map(|l| l.geometry) {
            Ok(mesh::Geometry::Mesh(m)) if m.validate().is_ok() => m,
            Ok(mesh::Geometry::Mesh(_)) => {
                println!("{name}: invalid indices");
                continue;
            }
            Ok(mesh::Geometry::Points(_)) => {
                println!("{name}: points");
                continue;
            }
            Err(e) => {
                println!("{name}: load error {e}");
                continue;
            }
        };
        for bits in 0..8u32 {
            let opts = TopologyOptions {
                weld: bits & 1 != 0,
                drop_repeated_index_faces: bits & 2 != 0,
                merge_close: bits & 4 != 0,
            };
            println!("{name} {opts:?}: {:?}", analyze(&m, &opts));
        }
        println!("{name} indexed: {:?}", analyze_indexed(&m));
        let (w, merged) = weld_exact(&m);
        println!("{name} weld: {:016x}", mesh_hash(&w, merged));
        let s = subdivide(&subdivide(&w));
        println!("{name} x16: {:?}", analyze(&s, &TopologyOptions::default()));
    }
}
