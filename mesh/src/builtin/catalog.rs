//! The builtin procedural corpus: every shape module's meshes, in one fixed order.

use std::path::{Path, PathBuf};
use super::*;

/// All builtin meshes, in a fixed order (family by family).
///
/// Contract: deterministic, at least 48 meshes, unique names, 100–8,000 faces each, open and
/// closed shapes, genus 0 and > 0, multi-component assemblies and noisy blobs. Closed meshes are
/// consistently oriented with outward normals (positive signed volume).
pub fn corpus() -> Vec<BuiltinMesh> {
    let mut all = Vec::new();
    all.extend(sphere::meshes());
    all.extend(torus::meshes());
    all.extend(capsule::meshes());
    all.extend(cylinder::meshes());
    all.extend(cone::meshes());
    all.extend(bevel_box::meshes());
    all.extend(lathe::meshes());
    all.extend(extrusion::meshes());
    all.extend(heightfield::meshes());
    all.extend(assembly::meshes());
    all.extend(blob::meshes());
    all.extend(voxel::meshes());
    all
}

/// Writes every corpus mesh to `dir/NAME.obj` (creating `dir`) and returns the paths in corpus order.
pub fn write_corpus(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    corpus()
        .iter()
        .map(|b| {
            let p = dir.join(format!("{}.obj", b.name));
            crate::io::write_obj(&p, &b.mesh)?;
            Ok(p)
        })
        .collect()
}
