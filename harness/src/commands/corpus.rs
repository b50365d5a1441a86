//! `meshbench corpus builtin`, `meshbench corpus stats` and `meshbench corpus jitter`.

use std::io::Write;
use std::process::ExitCode;

use anyhow::Context;

use crate::batch;
use crate::cli::{CorpusBuiltinArgs, CorpusJitterArgs, CorpusStatsArgs};
use crate::mesh_stats::{counts, items_table, summary_table};
use crate::report::{self, markdown, plot, Format};
use crate::spec::{resolve, CorpusSpec};

pub fn builtin(args: &CorpusBuiltinArgs) -> anyhow::Result<ExitCode> {
    let written = mesh::builtin::write_corpus(&args.out).with_context(|| format!("writing the builtin corpus to {}", args.out.display()))?;
    println!("wrote {} meshes to {}", written.len(), args.out.display());
    Ok(ExitCode::from(crate::exit::EXIT_OK))
}

pub fn stats(args: &CorpusStatsArgs) -> anyhow::Result<ExitCode> {
    let spec = CorpusSpec::from_cli_arg(args.corpus.corpus.as_deref())?;
    let items = resolve(&spec)?;
    let options = args.batch.options("corpus stats");
    let outcomes = batch::run(&items, &options, |item| item.load().map(|l| counts(&l.geometry)));
    let failed = outcomes.iter().filter(|o| !o.is_ok()).count();
    let items_t = items_table(&outcomes);
    let summary_t = summary_table(&outcomes);
    let heading = format!(
        "{} meshes ({} ok, {failed} failed){}",
        outcomes.len(),
        outcomes.len() - failed,
        args.batch.shard.map(|s| format!(", shard {s} of the {} in the corpus", items.len())).unwrap_or_default()
    );

    let document = format!(
        "# Corpus stats: {}\n\n{heading}\n\n## Summary\n\n{}\n## Items\n\n{}",
        spec.name,
        markdown::render(&summary_t),
        markdown::render(&items_t)
    );
    let mut stdout = std::io::stdout().lock();
    if args.json {
        #[derive(serde::Serialize)]
        struct StatsDocument<'a> {
            corpus: &'a str,
            shard: Option<String>,
            summary: report::json::TableRows<'a>,
            items: report::json::TableRows<'a>,
        }
        let doc = StatsDocument {
            corpus: &spec.name,
            shard: args.batch.shard.map(|s| s.to_string()),
            summary: report::json::rows(&summary_t),
            items: report::json::rows(&items_t),
        };
        writeln!(stdout, "{}", serde_json::to_string_pretty(&doc)?)?;
    } else {
        write!(stdout, "{document}")?;
    }

    if let Some(out) = &args.out {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        std::fs::write(out.join("stats.md"), &document).with_context(|| format!("writing {}", out.join("stats.md").display()))?;
        report::write_table(&items_t, out, "stats", &[Format::Csv, Format::Json, Format::Parquet])?;
        report::write_table(&summary_t, out, "stats-summary", &[Format::Csv])?;
        let faces: Vec<f64> = outcomes.iter().filter_map(|o| o.result.as_ref().ok()).map(|c| c.faces as f64).collect();
        let spec_plot = plot::PlotSpec::new(&format!("Faces per mesh: {} ({} meshes)", spec.name, faces.len()), "faces", "meshes");
        for ext in ["png", "svg"] {
            plot::histogram(&out.join(format!("faces-histogram.{ext}")), &spec_plot, &faces, 30)?;
        }
        eprintln!("wrote stats.{{md,csv,json,parquet}}, stats-summary.csv, faces-histogram.{{png,svg}} to {}", out.display());
    }
    Ok(crate::exit::exit_for_failures(failed))
}

pub fn jitter(args: &CorpusJitterArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(args.copies > 0, "--copies must be positive");
    anyhow::ensure!(args.amplitude.is_finite() && args.amplitude >= 0.0, "--amplitude must be finite and >= 0");
    let spec = CorpusSpec::from_cli_arg(Some(&args.from))?;
    let items = resolve(&spec)?;
    let options = args.batch.options("corpus jitter");
    let outcomes = crate::jitter::jitter_corpus(&items, &args.out, args.copies, args.amplitude, args.seed, &options);
    let mut written = 0;
    let mut failed = 0;
    for o in &outcomes {
        match &o.result {
            Ok(n) => written += n,
            Err(e) => {
                failed += 1;
                eprintln!("{}: error: {e}", o.name);
            }
        }
    }
    println!("wrote {written} meshes ({} sources x {} copies, {failed} sources failed) to {}", outcomes.len(), args.copies, args.out.display());
    Ok(crate::exit::exit_for_failures(failed))
}
