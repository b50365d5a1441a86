//! `meshbench eval-points`: every point metric of one evaluation protocol
//! ([`metrics::protocol`]) on fixed point sets, with no sampling: each NPZ holds `gt_p`, `gt_n`,
//! `pred_p`, `pred_n` ((N, 3), raw mesh coordinates) and `gt_bounds`, `pred_bounds` ((2, 3)), as
//! the golden files of `shared/golden/protocols/points/` do.

use std::process::ExitCode;

use crate::cli::EvalPointsArgs;
use anyhow::Context;
use metrics::protocol::PairPoints;
use serde_json::{json, Map, Value};

fn stem(p: &std::path::Path) -> String {
    p.file_stem().map_or_else(
        || p.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

pub fn eval_points(args: &EvalPointsArgs) -> anyhow::Result<ExitCode> {
    let mut rows = vec![];
    let mut failed = vec![];
    for f in &args.files {
        let id = stem(f);
        let result = mesh::io::npz::Npz::open(f)
            .and_then(|z| PairPoints::from_npz(&z))
            .map_err(|e| e.to_string())
            .and_then(|pair| {
                args.protocol
                    .point_metrics(&pair)
                    .map_err(|e| format!("{}: {e}", f.display()))
            });
        match result {
            Ok(m) => {
                let metrics: Map<String, Value> =
                    m.into_iter().map(|(k, v)| (k, json!(v))).collect();
                rows.push(json!({"id": id, "protocol": args.protocol.name(), "metrics": metrics}));
            }
            Err(e) => {
                eprintln!("error: {e}");
                failed.push(json!({"id": id, "error": e}));
            }
        }
    }
    if !args.protocol.verified() {
        eprintln!("note: protocol {} is unverified (the peer publishes no metric code; read from the paper text)", args.protocol);
    }
    for r in &rows {
        let m = r["metrics"].as_object().expect("object");
        let cells: Vec<String> = m
            .iter()
            .map(|(k, v)| {
                format!(
                    "{k}={}",
                    v.as_f64().map_or("NaN".into(), |x| format!("{x:.6}"))
                )
            })
            .collect();
        println!("{} {}", r["id"].as_str().unwrap_or(""), cells.join(" "));
    }
    if let Some(out) = &args.json {
        let mut doc = json!({ "rows": rows });
        if !failed.is_empty() {
            doc["failed"] = Value::Array(failed.clone());
        }
        if !args.protocol.verified() {
            doc["unverified"] = json!(true);
        }
        let text = serde_json::to_string_pretty(&doc)? + "\n";
        std::fs::write(out, text).with_context(|| format!("writing {}", out.display()))?;
    }
    Ok(crate::exit::exit_for_failures(failed.len()))
}
