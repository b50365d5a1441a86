//! `meshbench eval`: Tables 2, S1 and S2 from ground truth and predictions ([`crate::eval`]),
//! paired by stem (`--gt` + `--pred`) or by a pair list (`--pairs`).
//!
//! With neither `--gt` nor `--pred` it runs the embedded demo: the builtin corpus against its own
//! perturbations (`meshbench perturb`, one method per perturbation kind), generated into a
//! temporary folder that is removed afterwards.
//!
//! The pairs are scored as a suite run ([`crate::run::run_suite`] of the suite the command line
//! describes, the plan attached), so `--record` gives the record `meshbench run` would. The
//! `--protocol` presets (the peers' pipelines) run the same way, as a suite whose eval part
//! scores the plan under the presets only.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use mesh::perturb::Perturbation;
use metrics::parts::MissingPartsOptions;

use mesh::io::LoadOptions;

use crate::batch::BatchOptions;
use crate::cli::{EvalArgs, NormArg, ProtocolChoice};
use crate::eval::pairing::{plan, MethodInput, Source};
use crate::eval::pairlist::read_pairs;
use crate::eval::perturb::perturb_corpus;
use crate::eval::report::{json_doc, write_all, EvalOutput};
use crate::eval::rows::EvalOptions;
use crate::run_rows::read_part_rows;
use metrics::pair::{AlignMode, NormFrame, PairOptions, SCALE_RATIO_RANGE};
use crate::eval::summary::{noise_floor, read_user_study, summarize};
use crate::run::{plan_suite, run_folder, run_suite, RunOptions};
use crate::spec::{resolve, CorpusSpec};
use crate::suite::{EvalMethod, MethodSource};



/// The evaluation options the command line asks for (`demo`: the no-argument run).
pub fn options_from_args(args: &EvalArgs, demo: bool) -> anyhow::Result<EvalOptions> {
    if !(args.tau > 0.0 && args.tau.is_finite() && (0.0..1.0).contains(&args.missing_threshold)) {
        bail!("--tau must be positive and --missing-threshold in [0, 1)");
    }
    crate::budgets::check_samples(args.samples, args.repeats).map_err(anyhow::Error::msg)?;
    Ok(EvalOptions {
        pair: PairOptions {
            samples: args.samples as usize,
            repeats: args.repeats as usize,
            normalization: args.norm.normalization(),
            si_mode: args.si_mode,
            missing: MissingPartsOptions { tau_fraction: args.tau, threshold: args.missing_threshold },
            gt_samples: args.gt_samples.unwrap_or_default(),
            norm_frame: args.norm_frame,
            align: args.align,
            weld: args.weld.mode(),
        },
        seed: args.seed,
        dump_samples: args.dump_samples.clone(),
        load: LoadOptions { npz_key: args.npz_key.clone(), limits: None },
        paper_rows: args.paper_rows.as_deref().map_or(demo, |p| p == "nautilus"),
    })
}

/// A preset fixes frame and sample counts: options of the default pipeline that would be ignored
/// are refused, as are the preset options without a preset.
fn check_protocol_args(args: &EvalArgs) -> anyhow::Result<()> {
    match &args.protocol {
        ProtocolChoice::Nautilus => {
            if args.peer_failures || args.protocol_samples.is_some() {
                bail!("--peer-failures and --protocol-samples need --protocol NAME|all (a preset other than the default nautilus)");
            }
        }
        ProtocolChoice::Presets(_) => {
            let ignored: Vec<&str> = [
                (args.samples != 1024, "--samples (use --protocol-samples)"),
                (args.gt_samples.is_some(), "--gt-samples"),
                (args.repeats != 1, "--repeats"),
                (args.norm != NormArg::Paper, "--norm"),
                (args.norm_frame != NormFrame::Each, "--norm-frame"),
                (args.align != AlignMode::None, "--align"),
                (args.user_study.is_some(), "--user-study"),
                (args.paper_rows.is_some(), "--paper-rows"),
                (args.tau != 0.05, "--tau"),
                (args.missing_threshold != 0.02, "--missing-threshold"),
                (args.si_mode != metrics::intersection::SiMode::default(), "--si-mode"),
                (args.weld.weld.is_some() || args.weld.no_weld || args.weld.pymeshlab_compat, "--weld/--no-weld/--pymeshlab-compat"),
            ]
            .into_iter()
            .filter_map(|(set, name)| set.then_some(name))
            .collect();
            if !ignored.is_empty() {
                bail!("{} do(es) not apply to --protocol presets: each preset fixes its own frame, sampler and sample count", ignored.join(", "));
            }
        }
    }
    Ok(())
}

/// `eval --protocol NAME|all` (not `nautilus`): the presets of [`crate::eval::protocols`], scored
/// as a suite run of the plan.
#[allow(clippy::too_many_arguments)]
fn run_presets(
    args: &EvalArgs,
    protocols: &[metrics::protocol::Protocol],
    plan: &crate::eval::pairing::Plan,
    (corpus_name, corpus_arg, described): (&str, &str, Vec<EvalMethod>),
    opts: &EvalOptions,
    gt_source: &str,
    temp: Option<&std::path::Path>,
    out_dir: &std::path::Path,
) -> anyhow::Result<ExitCode> {
    use crate::eval::protocols::{write_reports, PresetOptions, PresetRun};
    use metrics::protocol::preset::Aggregation;
    let popts = PresetOptions {
        protocols: protocols.to_vec(),
        samples: args.protocol_samples.map(|n| n as usize),
        seed: args.seed,
        aggregation: if args.peer_failures { Aggregation::Peer } else { Aggregation::Counted },
        load: LoadOptions { npz_key: args.npz_key.clone(), limits: None },
        dump: args.dump_samples.clone(),
    };
    // The demo's temporary folder changes per run; reports must not.
    let prefix = temp.map(|d| format!("{}/", d.display()));
    let fix = move |s: &str| match &prefix {
        Some(p) => s.replace(p.as_str(), "perturb:"),
        None => s.to_string(),
    };
    let mut unpaired = plan.unpaired.clone();
    for u in &mut unpaired {
        u.file = fix(&u.file);
        u.reason = fix(&u.reason);
    }
    let suite = plan_suite(corpus_name, corpus_arg, described, plan.clone(), opts.clone(), Some(popts.clone()));
    let (record_dir, _scratch) = run_folder(args.record.as_deref(), "meshbench-eval-")?;
    let scored = run_suite(&suite, &RunOptions { shard: args.shard, progress: !args.no_progress }, &record_dir)?;
    let command = crate::provenance::command_line();
    let run = PresetRun { plan, opts: &popts, unpaired: &unpaired, gt_source, command: &command, fix: &fix };
    let failed = write_reports(&run, read_part_rows(&scored.dir)?.1.peer, out_dir, args.json.as_deref())?;
    if let Some(dir) = &args.record {
        eprintln!("run record in {} (compare, history add and dashboard read it)", dir.display());
    }
    for u in unpaired.iter().filter(|u| u.side != "gt") {
        eprintln!("error: {} prediction {}: {}", u.side, u.file, u.reason);
    }
    if plan.gt_without_prediction > 0 {
        eprintln!("{} ground truth(s) without a prediction of every method (listed under unpaired in the JSON, not scored)", plan.gt_without_prediction);
    }
    Ok(crate::exit::exit_for_failures(failed + plan.orphan_predictions))
}

pub fn eval(args: &EvalArgs) -> anyhow::Result<ExitCode> {
    let demo = args.gt.is_none() && args.preds.is_empty() && args.pairs.is_none();
    let opts = options_from_args(args, demo)?;
    if !demo && args.pairs.is_none() && (args.gt.is_none() || args.preds.is_empty()) {
        bail!("eval needs --pairs PAIRS.csv, or both --gt and at least one --pred (or none of them, for the builtin demo)");
    }
    check_protocol_args(args)?;
    let mut temp: Option<PathBuf> = None;
    let out_dir = args.out.clone().unwrap_or_else(|| PathBuf::from(if demo { "reports/eval-builtin" } else { "reports/eval" }));
    let result = (|| -> anyhow::Result<ExitCode> {
        // Each branch: the plan, how reports name the ground truth, the corpus name and argument
        // its record carries, and the methods as the record's options describe them.
        let (plan, gt_source, corpus_name, corpus_arg, described) = if demo {
            let gt = CorpusSpec::builtin();
            let dir = std::env::temp_dir().join(format!("meshbench-eval-demo-{}", std::process::id()));
            std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
            temp = Some(dir.clone());
            let items = resolve(&gt)?;
            let ledger = perturb_corpus(&items, &dir, args.seed, &BatchOptions { progress: false, ..Default::default() });
            for r in ledger.iter().filter(|r| r.status != "ok") {
                eprintln!("perturb {} {}: {}", r.stem, r.kind.name(), r.status);
            }
            let methods: Vec<MethodInput> =
                Perturbation::ALL.iter().map(|k| MethodInput { name: k.name().into(), dir: dir.join(k.name()), tokenizer: None }).collect();
            let described = Perturbation::ALL.iter().map(|k| EvalMethod { name: k.name().into(), source: MethodSource::Perturb { kind: *k, seed: args.seed } }).collect();
            let plan = plan(&Source::Corpus(gt), &methods, args.shard).map_err(anyhow::Error::msg)?;
            (plan, "builtin corpus (demo: predictions = its meshbench perturb outputs)".to_string(), "builtin".to_string(), "builtin".to_string(), described)
        } else if let Some(pairs) = &args.pairs {
            let plan = read_pairs(pairs, args.tokenizer.as_deref()).map_err(anyhow::Error::msg)?;
            let described = plan.methods.iter().map(|m| EvalMethod { name: m.name.clone(), source: MethodSource::Listed { tokenizer: m.tokenizer.clone() } }).collect();
            let name = pairs.file_name().map_or_else(|| "pairs".to_string(), |n| n.to_string_lossy().into_owned());
            (plan, format!("pair list {}", pairs.display()), name, pairs.display().to_string(), described)
        } else {
            let gt_arg = args.gt.as_deref().expect("checked above");
            let gt = Source::from_cli_arg(gt_arg).map_err(anyhow::Error::msg)?;
            let methods = args
                .preds
                .iter()
                .map(|p| MethodInput::parse(p, args.tokenizer.as_deref()))
                .collect::<Result<Vec<_>, _>>()
                .map_err(anyhow::Error::msg)?;
            let described = methods.iter().map(|m| EvalMethod { name: m.name.clone(), source: MethodSource::Dir { dir: m.dir.clone(), tokenizer: m.tokenizer.clone() } }).collect();
            let name = match &gt {
                Source::Corpus(spec) => spec.name.clone(),
                Source::File(p) => p.file_name().map_or_else(|| gt_arg.to_string(), |n| n.to_string_lossy().into_owned()),
            };
            let source = gt.display();
            (plan(&gt, &methods, args.shard).map_err(anyhow::Error::msg)?, source, name, gt_arg.to_string(), described)
        };
        if let ProtocolChoice::Presets(protocols) = &args.protocol {
            return run_presets(args, protocols, &plan, (&corpus_name, &corpus_arg, described), &opts, &gt_source, temp.as_deref(), &out_dir);
        }
        let user_study = args.user_study.as_deref().map(read_user_study).transpose().map_err(anyhow::Error::msg)?;
        // The pairs are scored as a suite run of the plan (one pipeline with `meshbench run`): its
        // record's rows are the rows the reports below are drawn from. Without --record the run
        // folder is scratch.
        let suite = plan_suite(&corpus_name, &corpus_arg, described, plan.clone(), opts.clone(), None);
        let (record_dir, _scratch) = run_folder(args.record.as_deref(), "meshbench-eval-")?;
        let run = run_suite(&suite, &RunOptions { shard: args.shard, progress: !args.no_progress }, &record_dir)?;
        let mut rows = read_part_rows(&run.dir)?.1.eval;
        let mut unpaired = plan.unpaired.clone();
        if let Some(dir) = &temp {
            // The temporary folder's name changes per run; reports must not.
            let prefix = format!("{}/", dir.display());
            let fix = |s: &mut String| *s = s.replace(&prefix, "perturb:");
            for r in &mut rows {
                fix(&mut r.pred_file);
                fix(&mut r.status);
            }
            for u in &mut unpaired {
                fix(&mut u.file);
                fix(&mut u.reason);
            }
        }
        let summaries = summarize(&rows, opts.seed, user_study.as_ref());
        let noise = noise_floor(&rows, opts.seed);
        let command = if demo { "meshbench eval".to_string() } else { crate::provenance::command_line() };
        let out = EvalOutput { rows: &rows, summaries: &summaries, noise: &noise, unpaired: &unpaired, opts: &opts, gt_source: &gt_source, command: &command };
        write_all(&out, &out_dir)?;
        if let Some(j) = &args.json {
            std::fs::write(j, json_doc(&out)).with_context(|| format!("writing {}", j.display()))?;
        }
        // Predictions without a ground truth are errors, one line each; ground truths nobody
        // predicted are only counted (they are listed in unpaired.csv).
        for u in unpaired.iter().filter(|u| u.side != "gt") {
            eprintln!("error: {} prediction {}: {}", u.side, u.file, u.reason);
        }
        if plan.gt_without_prediction > 0 {
            eprintln!(
                "{} ground truth(s) without a prediction of every method (listed in {}, not scored)",
                plan.gt_without_prediction,
                out_dir.join("unpaired.csv").display()
            );
        }
        for r in rows.iter().filter(|r| !r.is_ok()) {
            eprintln!("{} {}: {}", r.method, r.stem, r.status);
        }
        if let Some(dir) = &args.record {
            eprintln!("run record in {} (compare, history add and dashboard read it)", dir.display());
        }
        let axis = rows.iter().filter(|r| r.axis_mismatch == Some(true)).count();
        if axis > 0 {
            let hint = if opts.pair.align == AlignMode::None { "; rerun with --align search, or give a transform in a pair list" } else { "; --align search applied it" };
            eprintln!("{axis} pair(s) flagged axis_mismatch: a signed axis permutation scores a clearly lower CD than the file's own axes (align_best, cd_best_align in rows.csv){hint}");
        }
        let scale = rows.iter().filter(|r| r.scale_mismatch == Some(true)).count();
        if scale > 0 {
            eprintln!(
                "{scale} pair(s) flagged scale_mismatch: prediction/ground-truth box diagonal outside [{}, {}] (scale_ratio in rows.csv)",
                SCALE_RATIO_RANGE.0, SCALE_RATIO_RANGE.1
            );
        }
        println!("{:<20} {:>6} {:>6} {:>9} {:>9} {:>7} {:>7} {:>7} {:>8}", "method", "pairs", "failed", "CD", "HD", "holes", "inters", "missing", "manifold");
        let pc = |r: &crate::eval::summary::Rate| r.rate.map_or("—".into(), |p| format!("{:.1}%", 100.0 * p));
        for m in &summaries {
            println!(
                "{:<20} {:>6} {:>6} {:>9} {:>9} {:>7} {:>7} {:>7} {:>8}",
                m.name,
                m.pairs,
                m.failed,
                m.cd.mean.map_or("—".into(), |v| format!("{v:.4}")),
                m.hd.mean.map_or("—".into(), |v| format!("{v:.4}")),
                pc(&m.holes),
                pc(&m.intersect),
                pc(&m.missing),
                pc(&m.manifold)
            );
        }
        println!(
            "noise floor: CD {} HD {} ({} ground truths); unpaired files: {}; reports in {}",
            noise.cd.mean.map_or("—".into(), |v| format!("{v:.4}")),
            noise.hd.mean.map_or("—".into(), |v| format!("{v:.4}")),
            noise.cd.n,
            unpaired.len(),
            out_dir.display()
        );
        let failed = rows.iter().filter(|r| !r.is_ok()).count() + plan.orphan_predictions;
        Ok(crate::exit::exit_for_failures(failed))
    })();
    if let Some(dir) = temp {
        let _ = std::fs::remove_dir_all(dir);
    }
    result
}
