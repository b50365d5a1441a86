//! Output dump for byte comparisons between two builds: `si_dump DIR_OR_FILES...` prints, per
//! mesh (welded as `check` does), the meshlab- and exact-mode per-face verdicts of
//! `intersecting_faces` (count, tests, a hash of the face set), the meshlab-mode pairs of
//! `self_intersections` (count, hash), and every topology figure (default options and
//! PyMeshLab's). Diff the outputs of the old and the new binary. `si_dump --x16 …` dumps each
//! mesh subdivided twice (16× the faces, as `bench eval`'s large meshes; topology left out),
//! e.g. to compare runs with `RAYON_NUM_THREADS=1` and `2`.

#[path = "common/obj_files.rs"]
mod common;
use common::obj_files;
#[path = "common/subdivide.rs"]
mod subdivide;
use metrics::intersection::{intersecting_faces, self_intersections, BroadPhase, SiMode, DEFAULT_MAX_PAIRS};
use metrics::topology::{analyze, weld_exact, TopologyOptions};

fn hash(xs: impl Iterator<Item = u64>) -> u64 {
    xs.fold(0x9e37_79b9_7f4a_7c15, |h, x| metrics::sampling::mix64(h ^ x).wrapping_add(x))
}

fn main() {
    let x16 = std::env::args().nth(1).is_some_and(|a| a == "--x16");
    let files = obj_files(std::env::args().skip(1 + x16 as usize));
    for p in &files {
        let name = p.file_name().unwrap().to_string_lossy();
        let raw = match mesh::io::load(p).ok().map(|l| l.geometry) {
            Some(mesh::Geometry::Mesh(m)) if m.validate().is_ok() => m,
            _ => {
                println!("{name}: unloadable");
                continue;
            }
        };
        let m = weld_exact(&raw).0;
        let m = if x16 { subdivide::subdivide(&subdivide::subdivide(&m)) } else { m };
        let mut line = format!("{name}: nf {}", m.faces.len());
        for mode in [SiMode::Meshlab, SiMode::Exact] {
            let h = intersecting_faces(&m, mode, BroadPhase::default(), DEFAULT_MAX_PAIRS);
            let fh = hash(h.hit.iter().enumerate().filter(|x| *x.1).map(|x| x.0 as u64));
            line += &format!(" | {mode:?} faces {} tests {} ex {} hash {fh:016x}", h.faces, h.candidate_pairs, h.budget_exceeded);
        }
        let s = self_intersections(&m, SiMode::Meshlab);
        let ph = hash(s.pairs.iter().map(|&(a, b)| (a as u64) << 32 | b as u64));
        line += &format!(" | pairs {} faces {} tests {} hash {ph:016x}", s.pairs.len(), s.faces, s.candidate_pairs);
        if !x16 {
            line += &format!(" | topo {:?}", analyze(&raw, &TopologyOptions::default()));
            line += &format!(" | topo-pml {:?}", analyze(&raw, &TopologyOptions::PYMESHLAB));
        }
        println!("{line}");
    }
}
