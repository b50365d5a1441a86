//! `meshbench perturb`: known-defect predictions ([`crate::eval::perturb`]).

use std::process::ExitCode;

use anyhow::Context;

use crate::cli::{PerturbArgs};
use crate::eval::perturb::{ledger_table, perturb_corpus};
use crate::report::{self, Format};
use crate::spec::{resolve, CorpusSpec};

pub fn perturb(args: &PerturbArgs) -> anyhow::Result<ExitCode> {
    let spec = CorpusSpec::from_cli_arg(Some(&args.input))?;
    let items = resolve(&spec)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let rows = perturb_corpus(&items, &args.out, args.seed, &args.batch.options("perturb"));
    report::write_table(&ledger_table(&rows)?, &args.out, "injected", &[Format::Csv])?;
    let failed: Vec<_> = rows.iter().filter(|r| r.status != "ok").collect();
    for r in &failed {
        eprintln!("{} {}: {}", r.stem, r.kind.name(), r.status);
    }
    println!(
        "perturbed {} meshes × {} kinds into {} ({} ok, {} failed); ledger {}",
        rows.len() / mesh::perturb::Perturbation::ALL.len(),
        mesh::perturb::Perturbation::ALL.len(),
        args.out.display(),
        rows.len() - failed.len(),
        failed.len(),
        args.out.join("injected.csv").display()
    );
    Ok(crate::exit::exit_for_failures(failed.len()))
}
