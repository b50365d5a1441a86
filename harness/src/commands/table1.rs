//! `meshbench table1`.

use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;
use tokenizers::Options;

use crate::cli::{ProtocolsArg, Table1Args};
use crate::provenance::{command_line, corpus_source, Provenance};
use crate::spec::{resolve, CorpusSpec, Protocol};
use crate::table1::report::{json_summary, write_all};
use crate::table1::{self, Config};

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
    let items = resolve(&spec)?;
    let options = Options { fix_centre_u_quirk: args.fix_centre_u_quirk };
    let config = Config::new(&args.tokenizers, protocols_of(args.protocol), options).map_err(anyhow::Error::msg)?;
    let batch = args.batch.options("table1");
    let run = table1::run(&items, &config, &batch);
    let summaries = run.summaries();

    let mut source = corpus_source(&spec);
    if let Some(s) = args.batch.shard {
        source.push_str(&format!(", shard {s} of its {} meshes", items.len()));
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
    let failed: usize = summaries.iter().map(|s| s.failed).sum();
    Ok(crate::exit::exit_for_failures(failed))
}
