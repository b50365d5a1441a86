//! Corpus-level figures of one tokenizer × protocol: means over meshes, budgets, locality.

use metrics::sequence::{budget_summary, BudgetSummary};

use super::{Row, BUDGETS};
use crate::aggregate::mean;
use crate::spec::Protocol;

/// Largest token distance the locality histogram resolves exactly; larger ones share one bin.
pub const LOCALITY_MAX: usize = 4096;

/// Counts of "token distance back to the nearest earlier neighbour occurrence" over a corpus.
/// `counts[d]` for `1 <= d <= LOCALITY_MAX`, `counts[0]` = occurrences with no earlier neighbour,
/// `counts[LOCALITY_MAX + 1]` = distances beyond `LOCALITY_MAX`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LocalityHistogram {
    pub counts: Vec<u64>,
}

impl Default for LocalityHistogram {
    fn default() -> Self {
        LocalityHistogram { counts: vec![0; LOCALITY_MAX + 2] }
    }
}

impl LocalityHistogram {
    /// Adds a run-length profile (`(distance, n)`, distance 0 = none), see [`super::Measured::locality`].
    pub fn add(&mut self, profile: &[(u32, u32)]) {
        for &(d, n) in profile {
            let i = (d as usize).min(LOCALITY_MAX + 1);
            self.counts[i] += n as u64;
        }
    }
    /// Adds another histogram's counts.
    pub fn merge(&mut self, other: &LocalityHistogram) {
        for (c, o) in self.counts.iter_mut().zip(&other.counts) {
            *c += o;
        }
    }
    /// Every occurrence counted.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
    /// Occurrences with no earlier neighbour occurrence.
    pub fn none(&self) -> u64 {
        self.counts[0]
    }
    /// Fraction of all occurrences whose nearest earlier neighbour is at most `d` tokens back.
    pub fn fraction_within(&self, d: usize) -> f64 {
        let total = self.total();
        if total == 0 {
            return 0.0;
        }
        let upto = d.min(LOCALITY_MAX);
        self.counts[1..=upto].iter().sum::<u64>() as f64 / total as f64
    }
    /// The `q`-quantile (0..1) of the distance among occurrences that have an earlier neighbour:
    /// the smallest `d` with at least `q` of them at distance ≤ `d`. `Some(None)` means it lies
    /// beyond [`LOCALITY_MAX`]; `None` when no occurrence has an earlier neighbour.
    pub fn quantile(&self, q: f64) -> Option<Option<usize>> {
        let with = self.total() - self.none();
        if with == 0 {
            return None;
        }
        let need = (q * with as f64).ceil().max(1.0) as u64;
        let mut acc = 0u64;
        for d in 1..=LOCALITY_MAX {
            acc += self.counts[d];
            if acc >= need {
                return Some(Some(d));
            }
        }
        Some(None)
    }
}

/// Means are over the `ok` rows; `None` when no row has the figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub tokenizer: String,
    pub protocol: Protocol,
    /// Rows (= meshes) of this combo.
    pub meshes: usize,
    pub ok: usize,
    /// Rows that failed (rejections not included).
    pub failed: usize,
    /// Rows the reference code refuses (`rejected: <reason>`), a finding of the table.
    pub rejected: usize,
    /// Ok rows the reference's training loader would skip for size.
    pub over_limit: usize,
    /// Mean of the repository's own ratio over the ok rows that have one.
    pub repo_ratio: Option<f64>,
    /// Lossy-face schemes: ok rows whose decoder recovered exactly the encoded faces, of the ok rows.
    pub faces_recovered: Option<(usize, usize)>,
    /// Mean `tok_occ` with vertices identified by grid coordinates.
    pub local_ratio_coord: Option<f64>,
    /// Failed rows whose failure is the round trip.
    pub round_trip_failures: usize,
    pub compression_ratio: Option<f64>,
    pub compression_ratio_input: Option<f64>,
    /// Mean per-mesh PTME ([`super::Measured::ptme`]; FreeMesh gives no corpus aggregation).
    pub ptme: Option<f64>,
    /// Mean `tok_occ` (Table 1's local ratio).
    pub local_ratio: Option<f64>,
    /// Means of `[tok_first, tok_uniq, vtx_occ, vtx_first, vtx_uniq]`.
    pub local_variants: [Option<f64>; 5],
    /// Ok rows without a local ratio (no vertex with a neighbour).
    pub local_ratio_missing: usize,
    pub faces_input_total: usize,
    pub faces_encoded_total: usize,
    pub tokens_total: usize,
    /// One per [`BUDGETS`]; faces are N_encoded, over the ok rows.
    pub budgets: Vec<BudgetSummary>,
    pub decoded_invalid_tokens: usize,
    pub decoded_ignored_tokens: usize,
    pub locality_within_window: f64,
    pub locality_median: Option<Option<usize>>,
    pub locality_p90: Option<Option<usize>>,
    pub locality_none_fraction: f64,
}

/// Summarises the rows of one combo (corpus order) and its folded locality histogram.
pub fn summarise<'a>(
    tokenizer: &str,
    protocol: Protocol,
    rows: impl Iterator<Item = &'a Row>,
    locality: &LocalityHistogram,
) -> Summary {
    let all: Vec<&Row> = rows.collect();
    let ok: Vec<&super::Measured> = all.iter().filter_map(|r| r.ok()).collect();
    let round_trip_failures = all.iter().filter(|r| r.result.is_err() && r.figures().is_some_and(|m| !m.round_trip)).count();
    let local = |f: fn(&metrics::sequence::LocalRatioVariants) -> f64| mean(ok.iter().filter_map(|m| m.local.as_ref().map(f)));
    let pairs: Vec<(usize, usize)> = ok.iter().map(|m| (m.tokens, m.faces_encoded)).collect();
    let total = locality.total();
    Summary {
        tokenizer: tokenizer.to_string(),
        protocol,
        meshes: all.len(),
        ok: ok.len(),
        failed: all.iter().filter(|r| r.failed()).count(),
        rejected: all.iter().filter(|r| r.rejected()).count(),
        over_limit: ok.iter().filter(|m| m.over_limit).count(),
        repo_ratio: mean(ok.iter().filter_map(|m| m.repo_ratio)),
        faces_recovered: {
            let lossy: Vec<bool> = ok.iter().filter_map(|m| m.faces_recovered).collect();
            (!lossy.is_empty()).then(|| (lossy.iter().filter(|&&r| r).count(), lossy.len()))
        },
        local_ratio_coord: mean(ok.iter().filter_map(|m| m.local_ratio_coord)),
        round_trip_failures,
        compression_ratio: mean(ok.iter().filter_map(|m| m.compression_ratio)),
        compression_ratio_input: mean(ok.iter().filter_map(|m| m.compression_ratio_input)),
        ptme: mean(ok.iter().filter_map(|m| m.ptme)),
        local_ratio: local(|v| v.tok_occ),
        local_variants: [
            local(|v| v.tok_first),
            local(|v| v.tok_uniq),
            local(|v| v.vtx_occ),
            local(|v| v.vtx_first),
            local(|v| v.vtx_uniq),
        ],
        local_ratio_missing: ok.iter().filter(|m| m.local.is_none()).count(),
        faces_input_total: ok.iter().map(|m| m.faces_input).sum(),
        faces_encoded_total: ok.iter().map(|m| m.faces_encoded).sum(),
        tokens_total: ok.iter().map(|m| m.tokens).sum(),
        budgets: BUDGETS.iter().map(|&b| budget_summary(&pairs, b)).collect(),
        decoded_invalid_tokens: ok.iter().map(|m| m.decoded_invalid_tokens).sum(),
        decoded_ignored_tokens: ok.iter().map(|m| m.decoded_ignored_tokens).sum(),
        locality_within_window: locality.fraction_within(metrics::sequence::DEFAULT_WINDOW as usize),
        locality_median: locality.quantile(0.5),
        locality_p90: locality.quantile(0.9),
        locality_none_fraction: if total == 0 { 0.0 } else { locality.none() as f64 / total as f64 },
    }
}

impl super::Table1Run {
    /// Summary of every combo, in combo order.
    pub fn summaries(&self) -> Vec<Summary> {
        (0..self.combos.len())
            .map(|c| summarise(&self.combos[c].0, self.combos[c].1, self.combo_rows(c), &self.locality[c]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_quantiles_and_fractions() {
        let mut h = LocalityHistogram::default();
        h.add(&[(0, 2), (1, 3), (5, 1), (10_000, 4)]);
        assert_eq!(h.total(), 10);
        assert_eq!(h.none(), 2);
        assert_eq!(h.counts[LOCALITY_MAX + 1], 4);
        assert_eq!(h.fraction_within(1), 0.3);
        assert_eq!(h.fraction_within(100), 0.4);
        // 8 with a neighbour: 3 at 1, 1 at 5, 4 beyond the exact range.
        assert_eq!(h.quantile(0.25), Some(Some(1)));
        assert_eq!(h.quantile(0.5), Some(Some(5)));
        assert_eq!(h.quantile(0.9), Some(None));
        assert_eq!(LocalityHistogram::default().quantile(0.5), None);
    }

}
