//! `meshbench tokenize` and `meshbench detokenize`.

use std::collections::HashSet;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use mesh::Geometry;
use tokenizers::Options;

use crate::batch::{self, BatchOptions};
use crate::cli::{DetokenizeArgs, ProtocolArg, TokenizeArgs};
use crate::corpus::CorpusItem;
use crate::spec::Protocol;
use crate::table1::dump::{parse_tokens, TokenDump, TokenizeJson};
use crate::table1::{by_name_or_err, measure};

/// The library protocol of a CLI protocol.
pub fn protocol_of(p: ProtocolArg) -> Protocol {
    match p {
        ProtocolArg::Reference => Protocol::Reference,
        ProtocolArg::Common => Protocol::Common,
    }
}

pub fn tokenize(args: &TokenizeArgs) -> anyhow::Result<ExitCode> {
    let options = Options { fix_centre_u_quirk: args.fix_centre_u_quirk };
    let tok = by_name_or_err(&args.tokenizer, &options).map_err(anyhow::Error::msg)?;
    let protocol = protocol_of(args.protocol);
    if args.dump.is_some() && args.meshes.len() != 1 {
        bail!("--dump FILE takes exactly one MESH ({} given); use --out DIR for several", args.meshes.len());
    }
    let dump_names: Vec<PathBuf> = args
        .meshes
        .iter()
        .map(|m| {
            let stem = m.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "mesh".into());
            PathBuf::from(format!("{stem}.{}.{protocol}.json", tok.name()))
        })
        .collect();
    if args.out.is_some() {
        let mut seen = HashSet::new();
        for (name, mesh) in dump_names.iter().zip(&args.meshes) {
            if !seen.insert(name) {
                bail!("two meshes would share the dump file {} (second: {}); tokenize them separately", name.display(), mesh.display());
            }
        }
    }

    let items: Vec<CorpusItem> = args.meshes.iter().map(|p| CorpusItem::from_path(p)).collect();
    let options_batch = BatchOptions { shard: None, progress: items.len() > 1, label: "tokenize".into() };
    let tok_ref = tok.as_ref();
    let outcomes = batch::run(&items, &options_batch, |item| {
        let mesh = match item.load()?.geometry {
            Geometry::Mesh(m) => m,
            Geometry::Points(_) => return Err("file holds points, not a mesh".into()),
        };
        let prepared = measure::prepare(tok_ref, &mesh, protocol)?;
        let enc = measure::encode(tok_ref, &prepared)?;
        let (m, decoded) = measure::measure_with_decoded(tok_ref, &enc, mesh.faces.len());
        Ok((enc, m, decoded))
    });

    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut failed = 0usize;
    let mut stdout = std::io::stdout().lock();
    for (k, o) in outcomes.iter().enumerate() {
        let (enc, m, decoded) = match &o.result {
            Ok(v) => v,
            Err(e) => {
                failed += 1;
                eprintln!("error: {e}");
                if args.json {
                    let rec = serde_json::json!({"tokenizer": tok.name(), "protocol": protocol.to_string(), "error": e});
                    writeln!(stdout, "{rec}")?;
                }
                continue;
            }
        };
        if !m.round_trip {
            failed += 1;
            eprintln!("error: {}: {}", o.source, measure::round_trip_error(m));
        }
        if args.json {
            writeln!(stdout, "{}", serde_json::to_string(&TokenizeJson::new(tok_ref, protocol, enc, m))?)?;
        } else {
            let f = |x: Option<f64>| x.map_or_else(|| "—".to_string(), |v| format!("{v:.6}"));
            writeln!(
                stdout,
                "# {}: tokenizer {}, protocol {protocol}: faces {} (input {}), tokens {}, compression_ratio {}, \
                 compression_ratio_input {}, local_ratio {}",
                o.source,
                tok.name(),
                m.faces_encoded,
                m.faces_input,
                m.tokens,
                f(m.compression_ratio),
                f(m.compression_ratio_input),
                f(m.local.map(|l| l.tok_occ))
            )?;
            let text: Vec<String> = tok.reference_ids(&enc.tokens).iter().map(i64::to_string).collect();
            writeln!(stdout, "{}", text.join(" "))?;
        }
        let target = match (&args.dump, &args.out) {
            (Some(file), _) => Some(file.clone()),
            (None, Some(dir)) => Some(dir.join(&dump_names[k])),
            (None, None) => None,
        };
        if let Some(path) = target {
            let dump = TokenDump::new(&o.source, tok.name(), tok.keeps_orientation(), tok.lossy_faces(), protocol, enc, m, decoded);
            let text = serde_json::to_string(&dump)?;
            std::fs::write(&path, text + "\n").with_context(|| format!("writing {}", path.display()))?;
        }
    }
    Ok(crate::exit::exit_for_failures(failed))
}

pub fn detokenize(args: &DetokenizeArgs) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&args.tokens).with_context(|| format!("reading {}", args.tokens.display()))?;
    let input = parse_tokens(&text).map_err(|e| anyhow::anyhow!("{}: {e}", args.tokens.display()))?;
    let name = match (&args.tokenizer, &input.tokenizer) {
        (Some(n), _) | (None, Some(n)) => n.clone(),
        (None, None) => bail!("{}: the file names no tokenizer; pass --tokenizer NAME", args.tokens.display()),
    };
    let tok = by_name_or_err(&name, &Options::default()).map_err(anyhow::Error::msg)?;
    let protocol = args.protocol.map(protocol_of).or(input.protocol).unwrap_or(Protocol::Reference);
    let levels = match args.levels.or(input.levels) {
        Some(l) => l,
        None => measure::protocol_levels(tok.as_ref(), protocol)
            .with_context(|| format!("cannot tell the grid levels of {name}; pass --levels"))?,
    };
    let decoded = tok.decode(&input.tokens, levels);
    let out_mesh = decoded.mesh.dequantize(-1.0, 1.0);
    mesh::io::write_obj(&args.out, &out_mesh).with_context(|| format!("writing {}", args.out.display()))?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "tokenizer: {name}")?;
    writeln!(stdout, "levels: {levels}")?;
    writeln!(stdout, "tokens: {}", input.tokens.len())?;
    writeln!(stdout, "faces: {}", decoded.mesh.faces.len())?;
    writeln!(stdout, "vertices: {}", decoded.mesh.vertices.len())?;
    writeln!(stdout, "invalid_tokens: {}", decoded.invalid_tokens)?;
    writeln!(stdout, "ignored_tokens: {}", decoded.ignored_tokens)?;
    writeln!(stdout, "non_u32_entries: {} (read as id 4294967295, outside every vocabulary)", input.not_u32)?;
    writeln!(stdout, "wrote {}", args.out.display())?;
    Ok(ExitCode::from(crate::exit::EXIT_OK))
}
