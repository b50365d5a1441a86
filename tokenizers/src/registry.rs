//! The tokenizer registry: every scheme by name, in the order reports list them. Adding a scheme =
//! its file + one line in [`BUILTIN`]. [`register`] adds one at run time (a plugin, or a test's
//! dummy scheme); it is listed after the builtin ones, and every command, report and suite that
//! takes tokenizer names sees it.

use std::sync::RwLock;

use crate::*;

/// Makes a tokenizer with the given options.
pub type Constructor = fn(&Options) -> Box<dyn Tokenizer>;

/// The builtin schemes, in report order.
const BUILTIN: &[(&str, Constructor)] = &[
        ("naive", naive::Naive::boxed),
        ("amt", amt::Amt::boxed),
        ("amt-comp", amt_comp::AmtComp::boxed),
        ("edgerunner", edgerunner::EdgeRunner::boxed),
        ("nautilus", nautilus::new),
        ("nautilus-release", nautilus::new_release),
        ("nautilus-rep-only", nautilus_rep_only::new),
        ("nautilus-comp-only", nautilus_comp_only::new),
        ("bpt", bpt::new),
        ("deepmesh", deepmesh::new),
        ("silksong", silksong::Silksong::boxed),
        ("treemeshgpt", treemeshgpt::TreeMeshGpt::boxed),
        ("meshxl", meshxl::MeshXl::boxed),
];

static REGISTERED: RwLock<Vec<(&'static str, Constructor)>> = RwLock::new(Vec::new());

/// All tokenizers, by name, in the order reports list them: the builtin ones, then those added
/// with [`register`] in the order they were added.
pub fn registry() -> Vec<(&'static str, Constructor)> {
    let mut all = BUILTIN.to_vec();
    all.extend(REGISTERED.read().unwrap_or_else(|e| e.into_inner()).iter().copied());
    all
}

/// Adds a scheme under `name`. Errors (and changes nothing) when the name is taken.
pub fn register(name: &'static str, make: Constructor) -> Result<(), String> {
    let mut added = REGISTERED.write().unwrap_or_else(|e| e.into_inner());
    if BUILTIN.iter().chain(added.iter()).any(|(n, _)| *n == name) {
        return Err(format!("a tokenizer called {name:?} is already registered"));
    }
    added.push((name, make));
    Ok(())
}

/// Names of all registered tokenizers.
pub fn names() -> Vec<&'static str> {
    registry().iter().map(|(n, _)| *n).collect()
}

/// Builds the tokenizer called `name`, or `None` if there is none.
pub fn by_name(name: &str, options: &Options) -> Option<Box<dyn Tokenizer>> {
    registry().iter().find(|(n, _)| *n == name).map(|(_, make)| make(options))
}
