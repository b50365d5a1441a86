//! One file per subcommand; each is a few calls into the library modules (`spec`, `batch`,
//! `report`, `mesh_stats`, ... and the mesh / tokenizers / metrics crates). Nothing here computes
//! a figure itself, and none imports another. A new command is one file here, one arm in [`run`]
//! and one variant (with its argument struct) in [`crate::cli::Command`]. Corpus-wide commands take a [`crate::cli::CorpusArg`] (default
//! builtin) and a flattened [`crate::cli::BatchArgs`], resolve with [`crate::spec::resolve`], run
//! with [`crate::batch::run`] and write with [`crate::report::write_table`] / [`crate::report::plot`].

pub mod baseline;
pub mod bench;
pub mod bench_eval;
pub mod check;
pub mod compare;
pub mod corpus;
pub mod dashboard;
pub mod eval;
pub mod eval_points;
pub mod eval_set;
pub mod history;
pub mod merge;
pub mod mesh;
pub mod perturb;
pub mod render;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod table1;
pub mod tokenize;

use std::process::ExitCode;

use crate::cli::{BenchCommand, Cli, Command, CorpusCommand, MeshCommand};

/// Runs the parsed command line. `Err` means invalid invocation ([`EXIT_INVALID`]).
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Corpus(CorpusCommand::Builtin(args)) => corpus::builtin(&args),
        Command::Corpus(CorpusCommand::Stats(args)) => corpus::stats(&args),
        Command::Mesh(MeshCommand::Info(args)) => mesh::info(&args),
        Command::Render(args) => render::render(&args),
        Command::Tokenize(args) => tokenize::tokenize(&args),
        Command::Detokenize(args) => tokenize::detokenize(&args),
        Command::Table1(args) => table1::table1(&args),
        Command::Bench(BenchCommand::Tokenize(args)) => bench::tokenize(&args),
        Command::Check(args) => check::check(&args),
        Command::Eval(args) => eval::eval(&args),
        Command::EvalPoints(args) => eval_points::eval_points(&args),
        Command::EvalSet(args) => eval_set::eval_set(&args),
        Command::Perturb(args) => perturb::perturb(&args),
        Command::Bench(BenchCommand::Eval(args)) => bench_eval::bench_eval(&args),
        Command::Corpus(CorpusCommand::Jitter(args)) => corpus::jitter(&args),
        Command::Run(args) => run::run(&args),
        Command::Reproduce(args) => reproduce::reproduce(&args),
        Command::Report(args) => report::report(&args),
        Command::Baseline(cmd) => baseline::baseline(&cmd),
        Command::Compare(args) => compare::compare(&args),
        Command::Dashboard(args) => dashboard::dashboard(&args),
        Command::History(cmd) => history::history(&cmd),
        Command::Merge(args) => merge::merge(&args),
    }
}
