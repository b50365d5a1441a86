//! The batch runner shared by every command that works on a corpus.
//!
//! Contract of [`run`]:
//! * the per-item closure runs in parallel on the current rayon pool (the global one, sized by
//!   `--threads`), and the results come back **in corpus order** whatever the thread count, so every
//!   report is byte-identical between a 1-thread and an N-thread run (the items are started
//!   largest first, one at a time, so that no core is left with the last large mesh alone);
//! * every selected item appears exactly once in the output, with `ok` or `error: <message>`; an
//!   error (or a panic inside the closure) never stops the batch;
//! * with `--shard K/N` only the items of shard K are run (see [`Shard`]);
//! * a progress bar is drawn on stderr only when stderr is a terminal, so piped output stays clean.

use std::fmt;
use std::io::IsTerminal;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::str::FromStr;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use sha2::{Digest, Sha256};

use crate::corpus::CorpusItem;

/// One of N deterministic, disjoint slices of a corpus; `index` is 1-based (`--shard 1/4` … `4/4`).
///
/// An item belongs to shard K of N when `u64::from_be_bytes(sha256(name)[0..8]) % N == K - 1`,
/// where `name` is the item's stable corpus name (UTF-8). The hash of the *name* rather than the
/// position keeps an item in the same shard when other files are added to or removed from the
/// corpus; the price is that shard sizes are only approximately equal. Python equivalent:
/// `int(hashlib.sha256(name.encode()).hexdigest()[:16], 16) % N == K - 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// Whether the item called `name` belongs to this shard.
    pub fn contains(&self, name: &str) -> bool {
        shard_of(name, self.count) == self.index - 1
    }
}

/// The 0-based shard (of `count`) that `name` falls into; see [`Shard`].
pub fn shard_of(name: &str, count: u32) -> u32 {
    let digest = Sha256::digest(name.as_bytes());
    let mut head = [0u8; 8];
    head.copy_from_slice(&digest[..8]);
    (u64::from_be_bytes(head) % count as u64) as u32
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("expected K/N (e.g. 1/4), got {s:?}"))?;
        let index: u32 = k.trim().parse().map_err(|_| format!("shard index {k:?} is not a positive integer"))?;
        let count: u32 = n.trim().parse().map_err(|_| format!("shard count {n:?} is not a positive integer"))?;
        if count == 0 || index == 0 || index > count {
            return Err(format!("shard {index}/{count}: need 1 <= K <= N"));
        }
        Ok(Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How a batch is run (apart from the closure).
#[derive(Clone, Debug, Default)]
pub struct BatchOptions {
    pub shard: Option<Shard>,
    /// Draw a progress bar if stderr is a terminal (never otherwise).
    pub progress: bool,
    /// Shown before the progress bar, e.g. `"corpus stats"`.
    pub label: String,
}

/// What happened to one item.
#[derive(Clone, Debug, PartialEq)]
pub struct ItemOutcome<T> {
    /// The item's stable corpus name.
    pub name: String,
    /// Where it came from (a path, or `builtin:<name>`).
    pub source: String,
    /// The closure's value, or an error message that names the item's source.
    pub result: Result<T, String>,
}

impl<T> ItemOutcome<T> {
    /// `"ok"` or `"error: <message>"`, the status column of every report.
    pub fn status(&self) -> String {
        match &self.result {
            Ok(_) => "ok".to_string(),
            Err(e) => format!("error: {e}"),
        }
    }
    pub fn is_ok(&self) -> bool {
        self.result.is_ok()
    }
}

/// Runs `work` on the items of `items` selected by `options.shard` (module docs for the contract).
///
/// An error message that does not already mention the item's source gets it prefixed
/// (`<source>: <message>`), so every error line names its file. A panic in `work` becomes an
/// error `panic: <payload>` for that item.
pub fn run<T, F>(items: &[CorpusItem], options: &BatchOptions, work: F) -> Vec<ItemOutcome<T>>
where
    T: Send,
    F: Fn(&CorpusItem) -> Result<T, String> + Sync,
{
    let selected: Vec<&CorpusItem> = match options.shard {
        Some(shard) => items.iter().filter(|i| shard.contains(&i.name)).collect(),
        None => items.iter().collect(),
    };
    let bar = progress_bar(selected.len(), options);
    let mut outcomes: Vec<(usize, ItemOutcome<T>)> = largest_first(&selected)
        .into_par_iter()
        .with_max_len(1)
        .map(|at| {
            let item = selected[at];
            let source = item.source_display();
            let result = match catch_unwind(AssertUnwindSafe(|| work(item))) {
                Ok(r) => r,
                Err(payload) => Err(format!("panic: {}", panic_message(&*payload))),
            };
            let result = result.map_err(|e| if e.contains(&source) { e } else { format!("{source}: {e}") });
            bar.inc(1);
            (at, ItemOutcome { name: item.name.clone(), source, result })
        })
        .collect();
    bar.finish_and_clear();
    outcomes.sort_unstable_by_key(|&(at, _)| at);
    outcomes.into_iter().map(|(_, o)| o).collect()
}

/// The order in which [`run`] starts the items: largest first by [`CorpusItem::size_estimate`]
/// (ties in corpus order), handed out one at a time. In corpus order, a few large meshes near
/// the end of a batch kept one core busy while the others had nothing left (about 0.7 s of
/// Table 1's 10 s on two cores). Only the schedule changes: each item's result depends on the
/// item alone and the results are put back in corpus order.
fn largest_first(items: &[&CorpusItem]) -> Vec<usize> {
    let sizes: Vec<u64> = items.par_iter().map(|it| it.size_estimate()).collect();
    let mut order: Vec<usize> = (0..items.len()).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(sizes[i]), i));
    order
}

pub(crate) fn progress_bar(len: usize, options: &BatchOptions) -> ProgressBar {
    if !options.progress || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}")
        .expect("static template is valid")
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(options.label.clone());
    bar
}

/// `f()`, with a panic turned into `Err("panic: <message>")` (a per-item failure, not an abort).
pub fn catch<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => Err(format!("panic: {}", panic_message(p.as_ref()))),
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::corpus::ItemSource;

    fn items(n: usize) -> Vec<CorpusItem> {
        (0..n)
            .map(|i| CorpusItem {
                name: format!("item{i:03}.obj"),
                source: ItemSource::File(format!("/data/item{i:03}.obj").into()),
                faces_hint: None,
            })
            .collect()
    }

    fn work(item: &CorpusItem) -> Result<usize, String> {
        let n: usize = item.name[4..7].parse().unwrap();
        // Uneven work so that completion order differs from corpus order.
        let mut acc = 0u64;
        for k in 0..((n % 7) * 20_000) as u64 {
            acc = acc.wrapping_add(k * k);
        }
        std::hint::black_box(acc);
        if n % 10 == 3 {
            Err(format!("line {n}: bad"))
        } else if n == 42 {
            panic!("boom at {n}")
        } else {
            Ok(n * 2)
        }
    }

    #[test]
    fn results_are_in_corpus_order_for_any_thread_count() {
        let items = items(200);
        let opts = BatchOptions::default();
        let runs: Vec<Vec<ItemOutcome<usize>>> = [1, 2, 5]
            .iter()
            .map(|&t| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap();
                pool.install(|| run(&items, &opts, work))
            })
            .collect();
        assert_eq!(runs[0], runs[1]);
        assert_eq!(runs[0], runs[2]);
        let names: Vec<_> = runs[0].iter().map(|o| o.name.clone()).collect();
        let expected: Vec<_> = items.iter().map(|i| i.name.clone()).collect();
        assert_eq!(names, expected);
    }

    /// Items of known sizes (face counts) that are not in size order.
    fn sized_items(n: usize) -> Vec<CorpusItem> {
        (0..n)
            .map(|i| CorpusItem {
                name: format!("item{i:03}.obj"),
                source: ItemSource::Refused { path: format!("/data/item{i:03}.obj").into(), reason: "test".into() },
                faces_hint: Some((i * 37) % 11),
            })
            .collect()
    }

    #[test]
    fn largest_items_start_first_ties_in_corpus_order() {
        let items = sized_items(12);
        let refs: Vec<&CorpusItem> = items.iter().collect();
        let order = largest_first(&refs);
        let sizes: Vec<usize> = order.iter().map(|&i| items[i].faces_hint.unwrap()).collect();
        assert!(sizes.windows(2).all(|w| w[0] >= w[1]), "{sizes:?}");
        // 0 and 11 both have 0 faces: corpus order among equals
        assert_eq!(&order[10..], &[0, 11]);
        let mut all = order.clone();
        all.sort_unstable();
        assert_eq!(all, (0..12).collect::<Vec<_>>(), "every item once");
    }

    #[test]
    fn results_of_reordered_items_come_back_in_corpus_order() {
        let items = sized_items(120);
        let runs: Vec<Vec<ItemOutcome<usize>>> = [1, 2, 5]
            .iter()
            .map(|&t| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap();
                pool.install(|| run(&items, &BatchOptions::default(), work))
            })
            .collect();
        assert_eq!(runs[0], runs[1]);
        assert_eq!(runs[0], runs[2]);
        let names: Vec<_> = runs[0].iter().map(|o| o.name.clone()).collect();
        assert_eq!(names, items.iter().map(|i| i.name.clone()).collect::<Vec<_>>());
        assert_eq!(runs[0][2].result, Ok(4));
    }

    #[test]
    fn errors_and_panics_become_statuses_naming_the_file() {
        let out = run(&items(50), &BatchOptions::default(), work);
        assert_eq!(out.len(), 50);
        assert_eq!(out[2].status(), "ok");
        assert_eq!(out[2].result, Ok(4));
        assert_eq!(out[13].status(), "error: /data/item013.obj: line 13: bad");
        assert!(out[42].status().starts_with("error: /data/item042.obj: panic: boom at 42"), "{}", out[42].status());
        assert_eq!(out.iter().filter(|o| o.is_ok()).count(), 50 - 5 - 1);
    }

    #[test]
    fn shards_partition_the_corpus() {
        let items = items(300);
        let n = 4;
        let mut seen = Vec::new();
        for k in 1..=n {
            let opts = BatchOptions { shard: Some(Shard { index: k, count: n }), ..Default::default() };
            let out = run(&items, &opts, |i| Ok::<_, String>(i.name.clone()));
            // Not wildly unbalanced: a hash shard of 300 over 4 should hold roughly 75.
            assert!((40..=110).contains(&out.len()), "shard {k} has {}", out.len());
            // Within a shard, corpus order is kept.
            let mut sorted = out.iter().map(|o| o.name.clone()).collect::<Vec<_>>();
            sorted.sort();
            assert_eq!(sorted, out.iter().map(|o| o.name.clone()).collect::<Vec<_>>());
            seen.extend(out.into_iter().map(|o| o.name));
        }
        seen.sort();
        let mut all: Vec<_> = items.iter().map(|i| i.name.clone()).collect();
        all.sort();
        assert_eq!(seen, all);
    }

    #[test]
    fn shard_assignment_is_the_documented_hash() {
        // sha256("a") = ca978112ca1bbdca…; 0xca978112ca1bbdca % 7 computed independently.
        assert_eq!(shard_of("a", 7), (0xca978112ca1bbdcau64 % 7) as u32);
        assert_eq!(shard_of("anything", 1), 0);
    }

    #[test]
    fn shard_parsing() {
        assert_eq!("3/8".parse::<Shard>(), Ok(Shard { index: 3, count: 8 }));
        assert!("0/8".parse::<Shard>().is_err());
        assert!("9/8".parse::<Shard>().is_err());
        assert!("1/0".parse::<Shard>().is_err());
        assert!("3".parse::<Shard>().is_err());
        assert!("a/b".parse::<Shard>().is_err());
        assert_eq!(Shard { index: 3, count: 8 }.to_string(), "3/8");
    }
}
