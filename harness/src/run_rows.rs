//! A run folder read back into the parts' own rows ([`read_part_rows`]): the Table 1 rows with
//! their pooled locality histograms, the eval pair rows and the peer-protocol rows, as the
//! paper-style reports take them. Every report of `table1`, `eval`, `reproduce` and `report` is
//! rendered from these, so a report says exactly what its record's rows say.
//!
//! The rows carry every field the reports read (the registry's columns and text columns,
//! [`crate::metric_registry`]); numbers go through `rows.csv` as shortest round-trip decimals, so
//! a row read back holds the same bits it was written with. The one thing rows cannot hold, the
//! per-mesh locality profiles, is pooled per group into `locality.csv` beside them
//! ([`write_locality`]).

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use metrics::protocol::Protocol as PeerProtocol;
use metrics::sequence::LocalRatioVariants;
use tokenizers::Options;

use crate::eval::protocols::ProtocolRow;
use crate::eval::rows::PairRow;
use crate::metric_registry::{columns, peer_protocol, ColumnDef, Extract, PeerValue, Part};
use crate::record::{is_rejected, peer_group, read_rows, Layout, MeshRow, Record, RecordError};
use crate::spec::Protocol;
use crate::table1::measure::Measured;
use crate::table1::summary::LocalityHistogram;
use crate::table1::{OptionSets, Row as Table1Row, RowError, Table1Run};

pub use crate::record::LOCALITY_FILE;

/// The parts' own rows of a run, as the `table1` and `eval` reports take them.
#[derive(Debug, Default)]
pub struct PartRows {
    /// One Table 1 run per distinct option set of the variants (the order of first appearance);
    /// a plain part (every variant named after its tokenizer, one option set) has one.
    pub table1: Vec<Table1Run>,
    /// Eval pair rows, method by method (suite order), meshes in corpus order within a method;
    /// `pred_file` and `status` name files relative to the run folder, as the record's rows do.
    pub eval: Vec<PairRow>,
    /// Per peer protocol of the part (its order): the rows method by method, meshes in corpus
    /// order within a method, as [`crate::eval::protocols::write_reports`] takes them.
    pub peer: Vec<(PeerProtocol, Vec<ProtocolRow>)>,
}

/// A Table 1 variant as the record's options name it.
struct Variant {
    label: String,
    tokenizer: String,
    options: Options,
}

/// The Table 1 part of a record: variants, protocols, and per variant its option set and
/// position within it (as [`crate::run`] groups variants into configs).
struct Table1Part {
    variants: Vec<Variant>,
    protocols: Vec<Protocol>,
    where_: Vec<(usize, usize)>,
    configs: Vec<Vec<String>>,
}

fn invalid(record: &Path, message: String) -> RecordError {
    RecordError::Invalid { path: record.to_path_buf(), message }
}

fn table1_part(record: &Record, path: &Path) -> Result<Option<Table1Part>, RecordError> {
    let Some(t) = record.options.get("table1").filter(|v| !v.is_null()) else { return Ok(None) };
    let bad = |m: &str| invalid(path, format!("options.table1: {m}"));
    let variants: Vec<Variant> = t["tokenizers"]
        .as_array()
        .ok_or_else(|| bad("no tokenizers"))?
        .iter()
        .map(|v| {
            Ok(Variant {
                label: v["label"].as_str().ok_or_else(|| bad("a tokenizer without a label"))?.to_string(),
                tokenizer: v["tokenizer"].as_str().ok_or_else(|| bad("a tokenizer without a name"))?.to_string(),
                options: Options { fix_centre_u_quirk: v["fix_centre_u_quirk"].as_bool().unwrap_or(false) },
            })
        })
        .collect::<Result<_, RecordError>>()?;
    let protocols: Vec<Protocol> = t["protocols"]
        .as_array()
        .ok_or_else(|| bad("no protocols"))?
        .iter()
        .map(|p| match p.as_str() {
            Some("reference") => Ok(Protocol::Reference),
            Some("common") => Ok(Protocol::Common),
            other => Err(bad(&format!("unknown protocol {other:?}"))),
        })
        .collect::<Result<_, _>>()?;
    let sets = OptionSets::of(variants.iter().map(|v| (v.tokenizer.as_str(), &v.options)));
    Ok(Some(Table1Part { variants, protocols, where_: sets.where_, configs: sets.names }))
}

/// Writes the pooled locality histograms of a run's Table 1 part: `group,distance,occurrences`,
/// one line per variant × protocol × distance with a non-zero count (distance 0 = no earlier
/// neighbour occurrence, `LOCALITY_MAX + 1` = beyond the histogram). `histograms[g]` belongs to
/// `groups[g]`.
pub fn write_locality(dir: &Path, groups: &[String], histograms: &[LocalityHistogram]) -> Result<(), RecordError> {
    let path = dir.join(LOCALITY_FILE);
    let io = |source| RecordError::Io { path: path.clone(), source };
    let mut f = BufWriter::new(File::create(&path).map_err(io)?);
    writeln!(f, "group,distance,occurrences").map_err(io)?;
    for (g, h) in groups.iter().zip(histograms) {
        for (d, &n) in h.counts.iter().enumerate() {
            if n > 0 {
                writeln!(f, "{},{d},{n}", csv_field(g)).map_err(io)?;
            }
        }
    }
    f.flush().map_err(io)
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Reads `locality.csv` of a run folder: per group, its histogram (groups absent from the file
/// have an empty one).
pub fn read_locality(dir: &Path) -> Result<Vec<(String, LocalityHistogram)>, RecordError> {
    let path = dir.join(LOCALITY_FILE);
    let mut reader = csv::Reader::from_path(&path).map_err(|e| RecordError::Other(format!("{}: {e}", path.display())))?;
    let mut out: Vec<(String, LocalityHistogram)> = Vec::new();
    for (line, r) in reader.records().enumerate() {
        let bad = |m: String| invalid(&path, format!("line {}: {m}", line + 2));
        let r = r.map_err(|e| bad(e.to_string()))?;
        if r.len() != 3 {
            return Err(bad(format!("{} fields, expected 3", r.len())));
        }
        let d: usize = r[1].parse().map_err(|_| bad(format!("distance {:?}", &r[1])))?;
        let n: u64 = r[2].parse().map_err(|_| bad(format!("occurrences {:?}", &r[2])))?;
        let i = match out.iter().position(|(g, _)| g == &r[0]) {
            Some(i) => i,
            None => {
                out.push((r[0].to_string(), LocalityHistogram::default()));
                out.len() - 1
            }
        };
        let counts = &mut out[i].1.counts;
        let bins = counts.len();
        let slot = counts.get_mut(d).ok_or_else(|| bad(format!("distance {d} beyond the histogram ({bins} bins)")))?;
        *slot += n;
    }
    Ok(out)
}

/// Sums the `locality.csv` of several run folders (the shards of one run) into `out`, groups in
/// the order of `groups` (the record's; any other after them, in first-appearance order), so the
/// file is the one a single run writes whatever the order of the shards. Folders without the
/// file contribute nothing; none with it, no file.
pub fn merge_locality(dirs: &[&Path], groups: &[String], out: &Path) -> Result<(), RecordError> {
    let mut all: Vec<(String, LocalityHistogram)> = Vec::new();
    let mut any = false;
    for dir in dirs {
        if !dir.join(LOCALITY_FILE).exists() {
            continue;
        }
        any = true;
        for (g, h) in read_locality(dir)? {
            match all.iter_mut().find(|(a, _)| *a == g) {
                Some((_, a)) => a.merge(&h),
                None => all.push((g, h)),
            }
        }
    }
    if any {
        all.sort_by_key(|(g, _)| groups.iter().position(|x| x == g).unwrap_or(usize::MAX));
        let (groups, hists): (Vec<String>, Vec<LocalityHistogram>) = all.into_iter().unzip();
        write_locality(out, &groups, &hists)?;
    }
    Ok(())
}

/// Where each column of a layout sits in a row, looked up once per run folder.
struct ColumnIndex {
    numeric: HashMap<String, usize>,
    text: HashMap<String, usize>,
}

impl ColumnIndex {
    fn of(layout: &Layout) -> ColumnIndex {
        let index = |names: &[String]| names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect();
        ColumnIndex { numeric: index(&layout.numeric), text: index(&layout.text) }
    }
}

/// The values of a row by column name.
struct Cells<'a> {
    index: &'a ColumnIndex,
    row: &'a MeshRow,
}

impl Cells<'_> {
    fn num(&self, name: &str) -> Option<f64> {
        self.row.values[*self.index.numeric.get(name)?]
    }
    fn count(&self, name: &str) -> Option<usize> {
        self.num(name).map(|v| v as usize)
    }
    fn flag(&self, name: &str) -> Option<bool> {
        self.num(name).map(|v| v != 0.0)
    }
    fn text(&self, name: &str) -> String {
        self.index.text.get(name).map(|&i| self.row.text[i].clone()).unwrap_or_default()
    }
}

fn table1_row(c: &Cells, tokenizer: &str, protocol: Protocol) -> Table1Row {
    let faces_input = c.count("faces_input");
    // A row has figures when something was encoded (a failed round trip keeps them all).
    let measured = c.count("tokens").map(|tokens| Measured {
        faces_input: faces_input.unwrap_or(0),
        faces_encoded: c.count("faces_encoded").unwrap_or(0),
        tokens,
        levels: c.num("levels").map_or(0, |v| v as u32),
        compression_ratio: c.num("compression_ratio"),
        compression_ratio_input: c.num("compression_ratio_input"),
        ptme: c.num("ptme"),
        local: c.num("local_ratio").map(|tok_occ| LocalRatioVariants {
            tok_occ,
            tok_first: c.num("local_tok_first").unwrap_or(f64::NAN),
            tok_uniq: c.num("local_tok_uniq").unwrap_or(f64::NAN),
            vtx_occ: c.num("local_vtx_occ").unwrap_or(f64::NAN),
            vtx_first: c.num("local_vtx_first").unwrap_or(f64::NAN),
            vtx_uniq: c.num("local_vtx_uniq").unwrap_or(f64::NAN),
        }),
        local_ratio_coord: c.num("local_ratio_coord"),
        round_trip: c.flag("round_trip").unwrap_or(false),
        faces_recovered: c.flag("faces_recovered"),
        over_limit: c.flag("over_limit").unwrap_or(false),
        repo_ratio: c.num("repo_ratio"),
        decoded_faces: c.count("decoded_faces").unwrap_or(0),
        decoded_invalid_tokens: c.count("decoded_invalid_tokens").unwrap_or(0),
        decoded_ignored_tokens: c.count("decoded_ignored_tokens").unwrap_or(0),
        fits: [c.flag("fits_12000").unwrap_or(false), c.flag("fits_17200").unwrap_or(false)],
        locality: Vec::new(),
    });
    let status = &c.row.status;
    let result = if status == "ok" {
        measured.ok_or_else(|| RowError::failed("an ok row without figures in rows.csv".into()))
    } else if is_rejected(status) {
        let message = status.trim_start_matches("rejected:").trim_start().to_string();
        Err(RowError { message, measured: None, rejected: true })
    } else {
        let message = status.strip_prefix("error: ").unwrap_or(status).to_string();
        Err(RowError { message, measured, rejected: false })
    };
    Table1Row { mesh: c.row.mesh.clone(), tokenizer: tokenizer.to_string(), protocol, faces_input, result }
}

fn pair_row(c: &Cells) -> PairRow {
    PairRow {
        method: c.row.group.clone(),
        stem: c.text("stem"),
        status: c.row.status.clone(),
        gt_file: c.text("gt_file"),
        pred_file: c.text("pred_file"),
        gt_kind: c.text("gt_kind"),
        seed: c.text("seed").parse().unwrap_or(0),
        gt_points: c.count("gt_points"),
        gt_samples: c.count("gt_samples"),
        pred_faces: c.count("pred_faces"),
        invalid_tokens: c.count("invalid_tokens"),
        transform: c.text("transform"),
        cd: c.num("cd"),
        hd: c.num("hd"),
        cd_gt_to_pred: c.num("cd_gt_to_pred"),
        cd_pred_to_gt: c.num("cd_pred_to_gt"),
        hd_gt_to_pred: c.num("hd_gt_to_pred"),
        hd_pred_to_gt: c.num("hd_pred_to_gt"),
        cd_std: c.num("cd_std"),
        hd_std: c.num("hd_std"),
        noise_cd: c.num("noise_cd"),
        noise_hd: c.num("noise_hd"),
        align: c.text("align"),
        align_best: c.text("align_best"),
        cd_best_align: c.num("cd_best_align"),
        axis_mismatch: c.flag("axis_mismatch"),
        scale_ratio: c.num("scale_ratio"),
        scale_mismatch: c.flag("scale_mismatch"),
        boundary_edges: c.count("boundary_edges"),
        boundary_loops: c.count("boundary_loops"),
        non_manifold_edges: c.count("non_manifold_edges"),
        non_manifold_vertices: c.count("non_manifold_vertices"),
        self_intersecting_faces: c.count("self_intersecting_faces"),
        missing_fraction: c.num("missing_fraction"),
        missing_part: c.flag("missing_part"),
        has_holes: c.flag("has_holes"),
        has_self_intersections: c.flag("has_self_intersections"),
        manifold: c.flag("manifold"),
        two_manifold: c.flag("two_manifold"),
        gt_boundary_edges: c.count("gt_boundary_edges"),
        gt_self_intersecting_faces: c.count("gt_self_intersecting_faces"),
        tau: c.num("tau"),
    }
}

/// The registry's columns of `protocol`, in declaration order.
fn protocol_columns(protocol: PeerProtocol) -> Vec<ColumnDef> {
    columns(Part::Peer).into_iter().filter(|d| peer_protocol(d.name) == Some(protocol)).collect()
}

/// A peer row; `own` = [`protocol_columns`] of `protocol`.
fn peer_row(c: &Cells, protocol: PeerProtocol, own: &[ColumnDef], method: usize) -> ProtocolRow {
    let status = &c.row.status;
    let result = if status == "ok" {
        // The protocol's metrics in its declared order; one it did not compute (TS without an
        // OBJ file) has an empty cell.
        Ok(own
            .iter()
            .filter_map(|d| match d.value {
                Extract::Peer(_, PeerValue::Metric(name)) => c.num(d.name).map(|v| (name.to_string(), v)),
                _ => None,
            })
            .collect())
    } else {
        Err(status.strip_prefix("error: ").unwrap_or(status).to_string())
    };
    let frame = c.text("frame_mismatch");
    ProtocolRow {
        protocol,
        method,
        stem: c.text("stem"),
        gt_file: c.text("gt_file"),
        pred_file: c.text("pred_file"),
        result,
        decode_failed: !c.text("decode_failed").is_empty(),
        frame_mismatch: (!frame.is_empty()).then_some(frame),
    }
}

/// Reads the run folder `dir` (record.json, rows.csv, and locality.csv for a Table 1 part) back
/// into the parts' rows, in the orders [`PartRows`] documents. The record is checked against its
/// rows first ([`Record::read_verified`]).
pub fn read_part_rows(dir: &Path) -> Result<(Record, PartRows), RecordError> {
    let record = Record::read_verified(dir)?;
    let record_path = dir.join("record.json");
    let layout = Layout { text: record.rows.text_columns.clone(), numeric: record.rows.numeric_columns.clone() };
    let t1 = table1_part(&record, &record_path)?;
    let np = t1.as_ref().map_or(0, |t| t.protocols.len());
    // Per Table 1 group (`label/protocol`): its config and combo within that config's run.
    let t1_groups: Vec<(String, usize, usize)> = t1.as_ref().map_or(Vec::new(), |t| {
        t.variants
            .iter()
            .zip(&t.where_)
            .flat_map(|(var, &(c, pos))| t.protocols.iter().enumerate().map(move |(p, proto)| (format!("{}/{proto}", var.label), c, pos * np + p)))
            .collect()
    });
    let mut table1: Vec<Table1Run> = t1.as_ref().map_or(Vec::new(), |t| {
        t.configs
            .iter()
            .map(|names| Table1Run {
                meshes: record.meshes_run,
                combos: names.iter().flat_map(|n| t.protocols.iter().map(move |p| (n.clone(), *p))).collect(),
                rows: Vec::new(),
                locality: vec![LocalityHistogram::default(); names.len() * np],
            })
            .collect()
    });
    let eval = record.options.get("eval").filter(|v| !v.is_null());
    let methods: Vec<String> = eval
        .and_then(|e| e["methods"].as_array())
        .map(|ms| ms.iter().filter_map(|m| m["name"].as_str().map(str::to_string)).collect())
        .unwrap_or_default();
    let pair_metrics = eval.is_some_and(|e| e.get("pair_metrics").and_then(|v| v.as_bool()).unwrap_or(true));
    let peer_protocols: Vec<PeerProtocol> = eval
        .and_then(|e| e.get("peer_protocols"))
        .and_then(|v| v.as_array())
        .map(|ps| ps.iter().filter_map(|p| p.as_str()?.parse().ok()).collect())
        .unwrap_or_default();
    let peer_groups: Vec<(String, usize, usize)> = methods
        .iter()
        .enumerate()
        .flat_map(|(m, name)| peer_protocols.iter().enumerate().map(move |(p, proto)| (peer_group(name, *proto), p, m)))
        .collect();
    let mut eval_rows: Vec<Vec<PairRow>> = vec![Vec::new(); methods.len()];
    let mut peer_rows: Vec<Vec<Vec<ProtocolRow>>> = vec![vec![Vec::new(); methods.len()]; peer_protocols.len()];
    let peer_columns: Vec<Vec<ColumnDef>> = peer_protocols.iter().map(|p| protocol_columns(*p)).collect();
    let index = ColumnIndex::of(&layout);
    for row in read_rows(dir, &layout)? {
        let row = row?;
        let cells = Cells { index: &index, row: &row };
        if let Some((_, c, combo)) = t1_groups.iter().find(|g| g.0 == row.group) {
            let (name, protocol) = table1[*c].combos[*combo].clone();
            table1[*c].rows.push(table1_row(&cells, &name, protocol));
        } else if let Some((_, p, m)) = peer_groups.iter().find(|g| g.0 == row.group) {
            peer_rows[*p][*m].push(peer_row(&cells, peer_protocols[*p], &peer_columns[*p], *m));
        } else if let Some(m) = methods.iter().position(|m| *m == row.group).filter(|_| pair_metrics) {
            eval_rows[m].push(pair_row(&cells));
        } else {
            return Err(invalid(&dir.join("rows.csv"), format!("row {} of mesh {:?}: group {:?} is not one of the record's", row.index, row.mesh, row.group)));
        }
    }
    if t1.is_some() {
        if !dir.join(LOCALITY_FILE).is_file() && record.rows.locality_sha256.is_some() {
            return Err(invalid(&dir.join(LOCALITY_FILE), "missing: the record's Table 1 part pools its locality histograms there (copy it with the record)".into()));
        }
        // Records older than locality.csv have none: their histograms stay empty.
        let pooled = if dir.join(LOCALITY_FILE).is_file() { read_locality(dir)? } else { Vec::new() };
        for (group, hist) in pooled {
            let (_, c, combo) = t1_groups
                .iter()
                .find(|g| g.0 == group)
                .ok_or_else(|| invalid(&dir.join(LOCALITY_FILE), format!("group {group:?} is not one of the record's Table 1 groups")))?;
            table1[*c].locality[*combo] = hist;
        }
    }
    let rows = PartRows {
        table1,
        eval: eval_rows.into_iter().flatten().collect(),
        peer: peer_protocols.into_iter().zip(peer_rows).map(|(p, per_method)| (p, per_method.into_iter().flatten().collect())).collect(),
    };
    Ok((record, rows))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metric_registry::text_columns;
    use crate::record::RowSink;

    /// Writes `rows` through the record's row files and reads them back.
    fn through_rows_csv(layout: &Layout, rows: Vec<MeshRow>) -> Vec<MeshRow> {
        let dir = tempfile::tempdir().unwrap();
        let mut sink = RowSink::create(dir.path(), layout).unwrap();
        for r in rows {
            sink.push(r).unwrap();
        }
        sink.finish().unwrap();
        read_rows(dir.path(), layout).unwrap().map(Result::unwrap).collect()
    }

    // Every field set, each to a value no other field has, with awkward bits: a field the
    // registry forgot would come back as its default. (A struct literal, so a new field fails
    // to compile here until the test sets it.)
    fn pair_row() -> PairRow {
        PairRow {
            method: "m".into(),
            stem: "a, \"stem\"".into(),
            status: "ok".into(),
            gt_file: "gt/a.obj".into(),
            pred_file: "predictions/m/a.obj".into(),
            gt_kind: "mesh".into(),
            seed: u64::MAX - 7,
            gt_points: Some(1),
            gt_samples: Some(2),
            pred_faces: Some(3),
            invalid_tokens: Some(4),
            transform: "rotate_x_90".into(),
            cd: Some(0.1 + 0.2),
            hd: Some(1e-300),
            cd_gt_to_pred: Some(f64::MIN_POSITIVE),
            cd_pred_to_gt: Some(1.0 / 3.0),
            hd_gt_to_pred: Some(2.0f64.sqrt()),
            hd_pred_to_gt: Some(5e-324),
            cd_std: Some(0.0),
            hd_std: Some(-0.0),
            noise_cd: Some(7.5),
            noise_hd: Some(8.25),
            align: "x-zy".into(),
            align_best: "-xzy".into(),
            cd_best_align: Some(9.125),
            axis_mismatch: Some(true),
            scale_ratio: Some(1.0e10),
            scale_mismatch: Some(false),
            boundary_edges: Some(5),
            boundary_loops: Some(6),
            non_manifold_edges: Some(7),
            non_manifold_vertices: Some(8),
            self_intersecting_faces: Some(9),
            missing_fraction: Some(0.0625),
            missing_part: Some(true),
            has_holes: Some(true),
            has_self_intersections: Some(false),
            manifold: Some(false),
            two_manifold: Some(true),
            gt_boundary_edges: Some(10),
            gt_self_intersecting_faces: Some(11),
            tau: Some(0.03125),
        }
    }

    #[test]
    fn a_pair_row_survives_the_record_rows_bit_for_bit() {
        let layout = Layout {
            text: text_columns(Part::Eval).iter().map(|c| c.name.to_string()).collect(),
            numeric: columns(Part::Eval).iter().map(|c| c.name.to_string()).collect(),
        };
        let failed = PairRow { status: "error: predictions/m/b.obj: line 3: bad face".into(), pred_faces: None, cd: None, ..pair_row() };
        let rows: Vec<PairRow> = vec![pair_row(), failed];
        let written = rows
            .iter()
            .map(|r| {
                let text: Vec<(&str, String)> = text_columns(Part::Eval).iter().map(|c| (c.name, c.of_pair(r))).collect();
                let values: Vec<(&str, Option<f64>)> = columns(Part::Eval).iter().map(|c| (c.name, c.of_pair(r))).collect();
                layout.row(0, "a.obj", &r.method, r.status.clone(), &text, &values)
            })
            .collect();
        let back: Vec<PairRow> = through_rows_csv(&layout, written).iter().map(|row| super::pair_row(&Cells { index: &ColumnIndex::of(&layout), row })).collect();
        assert_eq!(back.len(), 2);
        for (a, b) in rows.iter().zip(&back) {
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
            assert_eq!(a.hd_std.map(f64::to_bits), b.hd_std.map(f64::to_bits), "−0 keeps its sign");
        }
    }

    fn measured() -> Measured {
        Measured {
            faces_input: 100,
            faces_encoded: 98,
            tokens: 777,
            levels: 128,
            compression_ratio: Some(777.0 / 882.0),
            compression_ratio_input: Some(777.0 / 900.0),
            ptme: Some(3.3),
            local: Some(LocalRatioVariants { tok_occ: 0.11, tok_first: 0.12, tok_uniq: 0.13, vtx_occ: 0.14, vtx_first: 0.15, vtx_uniq: 0.16 }),
            local_ratio_coord: Some(0.17),
            round_trip: true,
            faces_recovered: Some(false),
            over_limit: true,
            repo_ratio: Some(0.18),
            decoded_faces: 97,
            decoded_invalid_tokens: 2,
            decoded_ignored_tokens: 3,
            fits: [false, true],
            locality: Vec::new(),
        }
    }

    #[test]
    fn table1_rows_survive_the_record_rows() {
        let layout = Layout { text: Vec::new(), numeric: columns(Part::Table1).iter().map(|c| c.name.to_string()).collect() };
        let row = |result| Table1Row { mesh: "a.obj".into(), tokenizer: "amt".into(), protocol: Protocol::Common, faces_input: Some(100), result };
        let rows = vec![
            row(Ok(measured())),
            row(Err(RowError { message: "round trip: 2 faces differ".into(), measured: Some(Measured { round_trip: false, ..measured() }), rejected: false })),
            row(Err(RowError { message: "non-manifold input".into(), measured: None, rejected: true })),
            Table1Row { faces_input: None, ..row(Err(RowError::failed("a.obj: line 1: not a number".into()))) },
        ];
        let written = rows
            .iter()
            .map(|r| {
                let values: Vec<(&str, Option<f64>)> = columns(Part::Table1).iter().map(|c| (c.name, c.of_table1(r))).collect();
                layout.row(0, &r.mesh, "amt/common", r.status(), &[], &values)
            })
            .collect();
        let back: Vec<Table1Row> =
            through_rows_csv(&layout, written).iter().map(|row| table1_row(&Cells { index: &ColumnIndex::of(&layout), row }, "amt", Protocol::Common)).collect();
        assert_eq!(back, rows);
    }

    #[test]
    fn peer_rows_survive_the_record_rows() {
        let p = PeerProtocol::FreeMesh;
        let own = protocol_columns(p);
        let layout = Layout {
            text: text_columns(Part::Peer).iter().map(|c| c.name.to_string()).collect(),
            numeric: own.iter().map(|c| c.name.to_string()).collect(),
        };
        let base = ProtocolRow {
            protocol: p,
            method: 1,
            stem: "a".into(),
            gt_file: "gt/a.obj".into(),
            pred_file: "pred/a.obj".into(),
            result: Ok(vec![("CD".into(), 0.1 + 0.2), ("HD".into(), 1.0 / 3.0), ("TS".into(), 0.75)]),
            decode_failed: true,
            frame_mismatch: Some("box diagonal ratio 3.1".into()),
        };
        let rows = vec![
            base.clone(),
            ProtocolRow { result: Ok(vec![("CD".into(), 2.0), ("HD".into(), 3.0)]), decode_failed: false, frame_mismatch: None, ..base.clone() },
            ProtocolRow { result: Err("pred/a.obj: empty mesh".into()), ..base.clone() },
        ];
        let written = rows
            .iter()
            .map(|r| {
                let text: Vec<(&str, String)> = text_columns(Part::Peer).iter().map(|c| (c.name, c.of_peer(r))).collect();
                let values: Vec<(&str, Option<f64>)> = own.iter().map(|c| (c.name, c.of_peer(r))).collect();
                let status = match &r.result {
                    Ok(_) => "ok".to_string(),
                    Err(e) => format!("error: {e}"),
                };
                layout.row(0, "a.obj", "m/freemesh", status, &text, &values)
            })
            .collect();
        let back: Vec<ProtocolRow> = through_rows_csv(&layout, written).iter().map(|row| peer_row(&Cells { index: &ColumnIndex::of(&layout), row }, p, &protocol_columns(p), 1)).collect();
        assert_eq!(format!("{back:?}"), format!("{rows:?}"));
    }

    #[test]
    fn locality_histograms_round_trip_and_shards_add_up() {
        let mut a = LocalityHistogram::default();
        a.add(&[(0, 3), (1, 5), (7, 1), (u32::MAX, 2)]);
        let mut b = LocalityHistogram::default();
        b.add(&[(1, 1), (2, 4)]);
        let groups = vec!["amt/reference".to_string(), "odd, \"label\"/common".to_string()];
        let (d1, d2, out) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        write_locality(d1.path(), &groups, &[a.clone(), b.clone()]).unwrap();
        let back = read_locality(d1.path()).unwrap();
        assert_eq!(back, vec![(groups[0].clone(), a.clone()), (groups[1].clone(), b.clone())]);
        write_locality(d2.path(), &groups[..1], &[b.clone()]).unwrap();
        merge_locality(&[d2.path(), d1.path()], &groups, out.path()).unwrap();
        let mut ab = a.clone();
        ab.merge(&b);
        assert_eq!(read_locality(out.path()).unwrap(), vec![(groups[0].clone(), ab), (groups[1].clone(), b)]);
    }
}
