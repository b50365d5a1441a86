//! `meshbench perturb`: for each input mesh and each [`Perturbation`], a prediction with that
//! injected defect, written to `OUT/<kind>/<stem>.obj`, and the ledger `OUT/injected.csv`.
//!
//! The seed of a mesh is `metrics::sampling::seed_for(seed, stem)` (independent of order and
//! thread count); [`mesh::perturb::apply`] mixes in the kind. Every input appears in the ledger:
//! once per kind, with `ok` or the error (unreadable file, point cloud, mesh too small).

use std::path::{Path, PathBuf};

use mesh::perturb::{apply, Injected, Perturbation};
use mesh::Geometry;
use metrics::sampling::seed_for;

use crate::batch::{self, BatchOptions};
use crate::corpus::CorpusItem;
use crate::eval::pairing::stem_of;
use crate::report::{Kind, Table, TableError};

/// One ledger line.
#[derive(Clone, Debug, PartialEq)]
pub struct LedgerRow {
    pub stem: String,
    pub kind: Perturbation,
    pub status: String,
    pub seed: u64,
    pub injected: Option<Injected>,
}

/// Writes the perturbed predictions of `items` under `out` and returns the ledger (corpus order,
/// then [`Perturbation::ALL`] order). Stems with `/` (nested corpora) become sub-folders.
pub fn perturb_corpus(items: &[CorpusItem], out: &Path, seed: u64, batch: &BatchOptions) -> Vec<LedgerRow> {
    perturb_items(items, &Perturbation::ALL, seed, batch, |kind, stem| out.join(kind.name()).join(format!("{stem}.obj")))
}

/// The one place perturbed predictions are made and written (`meshbench perturb`, the eval demo,
/// suites' perturbation methods): each item × kind of `kinds` to `path(kind, stem)`, seeded per
/// stem; the ledger in item order, then `kinds` order.
pub fn perturb_items(
    items: &[CorpusItem],
    kinds: &[Perturbation],
    seed: u64,
    batch: &BatchOptions,
    path: impl Fn(Perturbation, &str) -> PathBuf + Sync,
) -> Vec<LedgerRow> {
    let outcomes = batch::run(items, batch, |item| {
        let stem = stem_of(&item.name);
        let mesh = match item.load()?.geometry {
            Geometry::Mesh(m) => m,
            Geometry::Points(p) => return Err(format!("a point cloud ({} points) cannot be perturbed", p.points.len())),
        };
        mesh.validate()?;
        let s = seed_for(seed, &stem);
        let mut rows = Vec::new();
        for &kind in kinds {
            let row = match apply(&mesh, kind, s) {
                Ok((m, inj)) => {
                    let path = path(kind, &stem);
                    let written = path
                        .parent()
                        .map_or(Ok(()), std::fs::create_dir_all)
                        .and_then(|_| mesh::io::write_obj(&path, &m))
                        .map_err(|e| format!("{}: {e}", path.display()));
                    match written {
                        Ok(()) => LedgerRow { stem: stem.clone(), kind, status: "ok".into(), seed: s, injected: Some(inj) },
                        Err(e) => LedgerRow { stem: stem.clone(), kind, status: format!("error: {e}"), seed: s, injected: None },
                    }
                }
                Err(e) => LedgerRow { stem: stem.clone(), kind, status: format!("error: {e}"), seed: s, injected: None },
            };
            rows.push(row);
        }
        Ok(rows)
    });
    outcomes
        .into_iter()
        .flat_map(|o| match o.result {
            Ok(rows) => rows,
            Err(e) => {
                let stem = stem_of(&o.name);
                kinds
                    .iter()
                    .map(|&kind| LedgerRow { stem: stem.clone(), kind, status: format!("error: {e}"), seed: seed_for(seed, &stem), injected: None })
                    .collect()
            }
        })
        .collect()
}

/// The ledger as a table (the columns of `injected.csv`).
pub fn ledger_table(rows: &[LedgerRow]) -> Result<Table, TableError> {
    let mut t = Table::new(&[
        ("stem", Kind::Str),
        ("kind", Kind::Str),
        ("status", Kind::Str),
        ("seed", Kind::Str),
        ("faces_removed", Kind::I64),
        ("faces_added", Kind::I64),
        ("magnitude", Kind::F64),
        ("expect_new_boundary", Kind::Bool),
        ("expect_new_self_intersection", Kind::Bool),
        ("expect_missing_part", Kind::Bool),
    ])?;
    for r in rows {
        let i = r.injected.as_ref();
        t.push_row(vec![
            r.stem.clone().into(),
            r.kind.name().into(),
            r.status.clone().into(),
            r.seed.to_string().into(),
            i.map(|i| i.faces_removed).into(),
            i.map(|i| i.faces_added).into(),
            i.map(|i| i.magnitude).into(),
            i.map(|i| i.expect_new_boundary).into(),
            i.map(|i| i.expect_new_self_intersection).into(),
            i.map(|i| i.expect_missing_part).into(),
        ])?;
    }
    Ok(t)
}
