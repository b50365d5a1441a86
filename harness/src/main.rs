use std::process::ExitCode;

use clap::Parser;

use harness::cli::Cli;
use harness::commands;
use harness::exit::EXIT_INVALID;

// mimalloc instead of glibc's malloc: Table 1's tokenizers allocate many small per-mesh and
// per-vertex lists (about a tenth of its CPU time went to malloc/free). No figure depends on the
// allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let cli = Cli::parse();
    harness::budgets::set(harness::budgets::Budgets {
        max_file_bytes: cli.max_file_bytes,
        max_instanced_faces: cli.max_instanced_faces,
        max_sample_points: cli.max_sample_points,
    });
    if let Some(n) = cli.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n as usize).build_global() {
            eprintln!("error: cannot start {n} worker threads: {e}");
            return ExitCode::from(EXIT_INVALID);
        }
    }
    match commands::run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(EXIT_INVALID)
        }
    }
}
