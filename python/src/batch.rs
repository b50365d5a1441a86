//! The batch forms: items converted under the GIL, worked on in a local rayon pool off the GIL,
//! results collected in input order (so they are identical whatever the thread count), errors
//! either raised (first failing item) or returned in place.

use pyo3::prelude::*;
use rayon::prelude::*;

use crate::geometry::{self, Source};
use crate::MeshbenchError;

/// What to do with a failing item.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum OnError {
    Raise,
    Return,
}

impl OnError {
    pub fn parse(s: &str) -> PyResult<OnError> {
        match s {
            "raise" => Ok(OnError::Raise),
            "return" => Ok(OnError::Return),
            other => Err(MeshbenchError::new_err(format!(
                "on_error must be \"raise\" or \"return\", got {other:?}"
            ))),
        }
    }
}

/// The mesh arguments of a batch call (a list or any iterable of them).
pub fn sources(items: &Bound<'_, PyAny>) -> PyResult<Vec<Source>> {
    items
        .try_iter()?
        .enumerate()
        .map(|(i, item)| geometry::source(&item?, &format!("item {i}")))
        .collect()
}

/// `message` naming the file of `src` unless it already does (the CLI's `<file>: <reason>`).
pub fn with_label(src: &Source, message: String) -> String {
    match src.label() {
        Some(l) if !message.contains(&l) => format!("{l}: {message}"),
        _ => message,
    }
}

/// Runs `work` on every item in a pool of `threads` workers (None = one per core), in input
/// order, each item's panic turned into its error.
pub fn run<I, T: Send>(
    items: &[I],
    threads: Option<usize>,
    work: impl Fn(&I) -> Result<T, String> + Sync,
) -> PyResult<Vec<Result<T, String>>>
where
    I: Labelled + Sync,
{
    if threads == Some(0) {
        return Err(MeshbenchError::new_err("threads must be at least 1"));
    }
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| MeshbenchError::new_err(format!("cannot start the thread pool: {e}")))?;
    Ok(pool.install(|| {
        items
            .par_iter()
            .map(|item| crate::guard_str(|| work(item)).map_err(|e| item.labelled(e)))
            .collect()
    }))
}

/// Items whose errors are prefixed with what they are (a file name).
pub trait Labelled {
    fn labelled(&self, message: String) -> String;
}

impl Labelled for Source {
    fn labelled(&self, message: String) -> String {
        with_label(self, message)
    }
}

impl Labelled for (Source, Source) {
    fn labelled(&self, message: String) -> String {
        message
    }
}

/// Python list of the results, in order; errors raised or returned as `on_error` says.
pub fn collect<T>(
    py: Python<'_>,
    results: Vec<Result<T, String>>,
    mode: OnError,
    mut to_py: impl FnMut(Python<'_>, T) -> PyResult<Py<PyAny>>,
) -> PyResult<Vec<Py<PyAny>>> {
    if mode == OnError::Raise {
        if let Some((i, Err(e))) = results.iter().enumerate().find(|(_, r)| r.is_err()) {
            return Err(MeshbenchError::new_err(format!("item {i}: {e}")));
        }
    }
    results
        .into_iter()
        .map(|r| match r {
            Ok(v) => to_py(py, v),
            Err(e) => Ok(MeshbenchError::new_err(e).into_value(py).into_any()),
        })
        .collect()
}
