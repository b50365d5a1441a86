//! `meshbench table1`: the command line as a suite, run by [`crate::run::run_suite`]; the reports
//! are drawn from the run folder read back ([`crate::run_rows::read_part_rows`]; `--record` keeps
//! the folder).

use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use tokenizers::Options;

use crate::cli::{ProtocolsArg, Table1Args};
use crate::provenance::{command_line, corpus_source, Provenance};
use crate::run::{run_folder, run_suite, RunOptions};
use crate::run_rows::read_part_rows;
use crate::spec::{CorpusSpec, Protocol};
use crate::suite::{Suite, SuiteKind, Table1Suite};
use crate::table1::report::{json_summary, write_all};

/// The protocols a `--protocol` value selects, in report order.
pub fn protocols_of(p: ProtocolsArg) -> Vec<Protocol> {
    match p {
        ProtocolsArg::Reference => vec![Protocol::Reference],
        ProtocolsArg::Common => vec![Protocol::Common],
        ProtocolsArg::Both => vec![Protocol::Reference, Protocol::Common],
    }
}

pub fn table1(args: &Table1Args) -> anyhow::Result<ExitCode> {
    let spec = CorpusSpec::from_cli_arg(Some(&args.corpus))?;
    let options = Options { fix_centre_u_quirk: args.fix_centre_u_quirk };
    let part = Table1Suite::of_tokenizers(&args.tokenizers, protocols_of(args.protocol), options).map_err(anyhow::Error::msg)?;
    let suite = Suite::from_command("table1", &args.corpus, spec.clone(), SuiteKind { table1: Some(part), eval: None });
    // The figures are the run's (record.json beside rows.csv); the reports are drawn from the
    // run folder read back (its rows and locality.csv). Without --record the folder is scratch.
    let (record_dir, _scratch) = run_folder(args.record.as_deref(), "meshbench-table1-")?;
    let opts = RunOptions { shard: args.batch.shard, progress: !args.batch.no_progress };
    let output = run_suite(&suite, &opts, &record_dir)?;
    let corpus_meshes = output.record.corpus.meshes;
    let (_, rows) = read_part_rows(&output.dir)?;
    let run = rows.table1.into_iter().next().expect("a table1 part with one option set has one Table 1 run");
    let summaries = run.summaries();

    let mut source = corpus_source(&spec);
    if let Some(s) = args.batch.shard {
        source.push_str(&format!(", shard {s} of its {corpus_meshes} meshes"));
    }
    let command = command_line();
    let prov = Provenance { corpus: &spec.name, corpus_source: &source, command: &command };
    let written = write_all(&run, &summaries, &prov, &args.out)?;
    if let Some(path) = &args.json {
        let doc = json_summary(&spec.name, &run, &summaries);
        std::fs::write(path, serde_json::to_string_pretty(&doc)? + "\n").with_context(|| format!("writing {}", path.display()))?;
    }

    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "Table 1 on {} ({} meshes), means over meshes:\n", spec.name, run.meshes)?;
    writeln!(stdout, "| tokenizer | protocol | ok | failed | rejected | over limit | compression_ratio | compression_ratio_input | local_ratio | local_ratio_coord | PTME |")?;
    writeln!(stdout, "|:---|:---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")?;
    let f = |x: Option<f64>| x.map_or_else(|| "—".to_string(), |v| format!("{v:.3}"));
    for s in &summaries {
        writeln!(
            stdout,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.tokenizer,
            s.protocol,
            s.ok,
            s.failed,
            s.rejected,
            s.over_limit,
            f(s.compression_ratio),
            f(s.compression_ratio_input),
            f(s.local_ratio),
            f(s.local_ratio_coord),
            f(s.ptme)
        )?;
    }
    eprintln!("wrote {} files to {} (table1.md has the paper's figures beside these)", written.len(), args.out.display());
    if let Some(dir) = &args.record {
        eprintln!("run record in {} (compare, history add and dashboard read it)", dir.display());
    }
    let failed: usize = summaries.iter().map(|s| s.failed).sum();
    Ok(crate::exit::exit_for_failures(failed))
}
