//! `meshbench eval-set`: set metrics for unconditional generation (MeshGPT, PivotMesh) with
//! PivotMesh's definitions ([`metrics::protocol::pivotmesh`]): MMD-CD, COV-CD, 1-NNA-CD and JSD.
//!
//! From meshes: every file of `--gen` is a sample, the first |S| files of `--ref` (sorted by name)
//! the references; each mesh gets 1,024 seeded surface samples, normalised per cloud to the unit
//! ball; both sets are shuffled with the seed and cut to min(|S|, |R|, 1000). A mesh that cannot
//! be loaded or sampled is listed and left out (the peer prints and skips it). From
//! `--cd-matrices NPZ` (`M_rs`, `M_rr`, `M_ss`, rows of `M_rs` = references): the figures of those
//! matrices, without sampling (JSD needs the clouds, so it is absent).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::cli::EvalSetArgs;
use anyhow::{bail, Context};
use mesh::Geometry;
use metrics::protocol::pivotmesh::{self, Matrix};
use metrics::sampling::{sample_surface, seed_for};
use serde_json::{json, Value};

fn matrix(z: &mesh::io::npz::Npz, name: &str) -> anyhow::Result<Matrix> {
    let a = z.array(name)?;
    if a.shape.len() != 2 {
        bail!(
            "{}: member {name}.npy: shape {:?} is not a matrix",
            z.path().display(),
            a.shape
        );
    }
    Ok(Matrix {
        rows: a.shape[0],
        cols: a.shape[1],
        data: a.data,
    })
}

/// The mesh files of `dir`, sorted by name.
fn mesh_files(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|e| {
                mesh::io::SUPPORTED_EXTENSIONS
                    .contains(&e.to_string_lossy().to_ascii_lowercase().as_str())
                    && e != "npy"
            })
        })
        .collect();
    v.sort();
    Ok(v)
}

/// Normalised samples of one mesh, or the reason it was left out.
fn cloud(path: &Path, samples: usize, seed: u64, tag: &str) -> Result<Vec<[f64; 3]>, String> {
    let loaded = mesh::io::load(path).map_err(|e| e.to_string())?;
    let Geometry::Mesh(m) = loaded.geometry else {
        return Err(format!("{}: no faces", path.display()));
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let pts = sample_surface(&m, samples, seed_for(seed, &format!("{tag}/{name}")))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    pivotmesh::pc_norm(&pts).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn eval_set(args: &EvalSetArgs) -> anyhow::Result<ExitCode> {
    if !args.protocol.eq_ignore_ascii_case("pivotmesh") {
        bail!(
            "--protocol {:?}: eval-set implements pivotmesh only",
            args.protocol
        );
    }
    let mut doc = json!({"protocol": "pivotmesh"});
    let mut failed: Vec<Value> = vec![];
    let figures = if let Some(npz) = &args.cd_matrices {
        let z = mesh::io::npz::Npz::open(npz)?;
        doc["source"] = json!(npz.display().to_string());
        pivotmesh::set_metrics(
            &matrix(&z, "M_rs")?,
            &matrix(&z, "M_rr")?,
            &matrix(&z, "M_ss")?,
        )?
    } else {
        let (Some(rdir), Some(gdir)) = (&args.refs, &args.generated) else {
            bail!("eval-set needs --ref DIR and --gen DIR (or --cd-matrices NPZ)");
        };
        let mut sets = vec![];
        for (dir, tag) in [(gdir, "gen"), (rdir, "ref")] {
            let mut clouds = vec![];
            for f in mesh_files(dir)? {
                match cloud(&f, args.samples, args.seed, tag) {
                    Ok(c) => clouds.push(c),
                    Err(e) => {
                        eprintln!("error: {e}");
                        failed.push(json!({"file": f.display().to_string(), "error": e}));
                    }
                }
            }
            sets.push(clouds);
        }
        let refs = sets.pop().expect("two sets");
        let gen = sets.pop().expect("two sets");
        let (gen, refs) = pivotmesh::peer_pairing(gen, refs, args.seed);
        if gen.is_empty() {
            bail!("no reference or no generated mesh could be sampled");
        }
        let (m_rs, m_rr, m_ss) = pivotmesh::cd_matrices(&refs, &gen)?;
        let half = |s: &[Vec<[f64; 3]>]| -> Vec<Vec<[f64; 3]>> {
            s.iter()
                .map(|c| c.iter().map(|p| p.map(|x| x * 0.5)).collect())
                .collect()
        };
        doc["JSD_pc_norm_radius1"] = json!(pivotmesh::jsd(&gen, &refs, pivotmesh::JSD_RESOLUTION)?);
        doc["JSD_scaled_radius0.5"] = json!(pivotmesh::jsd(
            &half(&gen),
            &half(&refs),
            pivotmesh::JSD_RESOLUTION
        )?);
        doc["samples"] = json!(args.samples);
        doc["seed"] = json!(args.seed);
        pivotmesh::set_metrics(&m_rs, &m_rr, &m_ss)?
    };
    let v = serde_json::to_value(&figures)?;
    for (k, x) in v.as_object().expect("object") {
        doc[k] = x.clone();
    }
    if !failed.is_empty() {
        doc["failed"] = Value::Array(failed.clone());
    }
    for (k, x) in doc.as_object().expect("object") {
        if k != "failed" {
            println!("{k:<22} {x}");
        }
    }
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| format!("writing {}", out.display()))?;
    }
    Ok(crate::exit::exit_for_failures(failed.len()))
}
