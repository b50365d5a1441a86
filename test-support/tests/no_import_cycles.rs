//! No two source files of the workspace import each other, directly or through others.
//!
//! A file's imports are the modules its non-test code names: `crate::a::b` paths (also inside
//! `use crate::{…}` groups), `super::…` paths, and a parent module naming its own child (`child::f()`,
//! `use child::X`). A parent's `mod child;` declarations and `pub use child::…` re-exports are its
//! public face, not imports, so `mod.rs` may re-export what its children define; what it may not
//! do is both call into a child and be called back by it. Comment lines and `#[cfg(test)]` modules
//! are skipped (a test module imports whatever it checks).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates' source roots, relative to the workspace root.
const ROOTS: &[&str] = &["mesh/src", "tokenizers/src", "metrics/src", "render/src", "harness/src", "test-support/src", "python/src"];

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("test-support sits in the workspace").to_path_buf()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).expect("readable source folder").map(|e| e.expect("entry").path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// `a/b/mod.rs` → `a::b`, `a/b.rs` → `a::b`, `lib.rs` / `main.rs` → `` (the crate root).
fn module_path(root: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(root).expect("under root").with_extension("");
    let parts: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into_owned()).collect();
    let parts: Vec<String> = match parts.as_slice() {
        [only] if only == "lib" || only == "main" => Vec::new(),
        [rest @ .., last] if last == "mod" => rest.to_vec(),
        all => all.to_vec(),
    };
    parts.join("::")
}

/// The source without comment lines and without `#[cfg(test)]` items (brace-matched).
fn code_of(text: &str) -> String {
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim_start().starts_with("//")).collect();
    let joined = lines.join("\n");
    let mut out = String::with_capacity(joined.len());
    let mut rest = joined.as_str();
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let after = &rest[at..];
        // Skip the attribute and the item it applies to: up to its matching closing brace, or to
        // the `;` of a braceless item (`#[cfg(test)] mod tests;`).
        let brace = after.find('{');
        let semi = after.find(';');
        let end = match (brace, semi) {
            (Some(b), Some(s)) if s < b => s + 1,
            (Some(b), _) => {
                let mut depth = 0usize;
                let mut end = after.len();
                for (i, c) in after[b..].char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = b + i + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                end
            }
            (None, Some(s)) => s + 1,
            (None, None) => after.len(),
        };
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// `(path, position)` for every `prefix::path` in `code` (the path being `ident(::ident)*`),
/// where `prefix` stands as a word of its own.
fn paths_after(code: &str, prefix: &str) -> Vec<String> {
    let mut found = Vec::new();
    let pat = format!("{prefix}::");
    let mut from = 0;
    while let Some(i) = code[from..].find(&pat) {
        let at = from + i;
        from = at + pat.len();
        let before = code[..at].chars().next_back();
        if before.is_some_and(|c| is_ident(c) || c == ':') {
            continue;
        }
        let tail = &code[from..];
        if let Some(group) = tail.strip_prefix('{') {
            // `prefix::{a::b, c}`: one path per top-level item of the group.
            let mut depth = 1usize;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => {
                        found.push(leading_path(&item));
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                if depth == 1 {
                    item.push(c);
                }
            }
            found.push(leading_path(&item));
        } else {
            found.push(leading_path(tail));
        }
    }
    found.retain(|p| !p.is_empty());
    found
}

/// The `ident(::ident)*` at the start of `s` (after whitespace).
fn leading_path(s: &str) -> String {
    let s = s.trim_start();
    let mut end = 0;
    let bytes: Vec<char> = s.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        if is_ident(bytes[i]) {
            i += 1;
            end = i;
        } else if bytes[i] == ':' && bytes.get(i + 1) == Some(&':') && bytes.get(i + 2).is_some_and(|c| is_ident(*c)) {
            i += 2;
        } else {
            break;
        }
    }
    bytes[..end].iter().collect()
}

/// The longest prefix of `path` (a `::` path relative to the crate root) that is a module.
fn resolve<'a>(modules: &'a BTreeSet<String>, path: &str) -> Option<&'a String> {
    let parts: Vec<&str> = path.split("::").filter(|p| !p.is_empty()).collect();
    (0..=parts.len()).rev().find_map(|k| modules.get(&parts[..k].join("::")))
}

fn join(a: &str, b: &str) -> String {
    match (a.is_empty(), b.is_empty()) {
        (true, _) => b.to_string(),
        (_, true) => a.to_string(),
        _ => format!("{a}::{b}"),
    }
}

/// The module graph of one crate: module → (imported module → one file:line-free witness path).
fn graph(root: &Path) -> (BTreeMap<String, PathBuf>, BTreeMap<String, BTreeMap<String, String>>) {
    let mut files = Vec::new();
    rust_files(root, &mut files);
    let files: BTreeMap<String, PathBuf> = files.into_iter().map(|f| (module_path(root, &f), f)).collect();
    let modules: BTreeSet<String> = files.keys().cloned().collect();
    let mut edges: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for (module, file) in &files {
        let code = code_of(&std::fs::read_to_string(file).expect("readable source"));
        let parent = module.rsplit_once("::").map_or(String::new(), |(p, _)| p.to_string());
        let mut named: Vec<(String, String)> = Vec::new();
        for p in paths_after(&code, "crate") {
            named.push((p.clone(), format!("crate::{p}")));
        }
        if !module.is_empty() {
            for p in paths_after(&code, "super") {
                named.push((join(&parent, &p), format!("super::{p}")));
            }
        }
        for p in paths_after(&code, "self") {
            named.push((join(module, &p), format!("self::{p}")));
        }
        // A parent naming its own children (not by `mod` or `pub use`).
        let facade: String = code
            .split(';')
            .filter(|stmt| {
                let s = stmt.trim_start();
                let s = s.strip_prefix("pub(crate) ").or_else(|| s.strip_prefix("pub ")).unwrap_or(s);
                let reexport = stmt.trim_start().starts_with("pub") && s.starts_with("use ");
                !(s.starts_with("mod ") || reexport)
            })
            .collect::<Vec<_>>()
            .join(";");
        for child in modules.iter().filter(|m| m.rsplit_once("::").map_or(String::new(), |(p, _)| p.to_string()) == *module && !m.is_empty()) {
            let name = child.rsplit("::").next().expect("a name");
            for p in paths_after(&facade, name) {
                named.push((join(child, &p), format!("{name}::{p}")));
            }
        }
        // A module's `pub use` of its own descendants is its facade (`pub use crate::child::X` in
        // lib.rs), not an import.
        let reexports: String = code
            .split(';')
            .filter(|stmt| {
                let s = stmt.trim_start();
                s.starts_with("pub") && s.trim_start_matches(|c: char| c != ' ').trim_start().starts_with("use ")
            })
            .collect::<Vec<_>>()
            .join(";");
        let reexported: BTreeSet<String> = paths_after(&reexports, "crate").into_iter().chain(paths_after(&reexports, "self").into_iter().map(|p| join(module, &p))).filter_map(|p| resolve(&modules, &p).cloned()).filter(|t| module.is_empty() || t.starts_with(&format!("{module}::"))).collect();
        for (path, witness) in named {
            if let Some(target) = resolve(&modules, &path) {
                if target != module && !(reexported.contains(target) && !code_names_outside_reexports(&facade, target, module)) {
                    edges.entry(module.clone()).or_default().entry(target.clone()).or_insert(witness);
                }
            }
        }
    }
    (files, edges)
}

/// Whether `code` (without its `mod` and `pub use` statements) names `target` by a `crate::` or
/// `self::` path.
fn code_names_outside_reexports(code: &str, target: &str, module: &str) -> bool {
    paths_after(code, "crate").iter().any(|p| p == target || p.starts_with(&format!("{target}::")))
        || paths_after(code, "self").iter().any(|p| join(module, p) == target || join(module, p).starts_with(&format!("{target}::")))
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(nodes: &[String], edges: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<Vec<String>> {
    struct T<'a> {
        edges: &'a BTreeMap<String, BTreeMap<String, String>>,
        index: BTreeMap<String, usize>,
        low: BTreeMap<String, usize>,
        stack: Vec<String>,
        on: BTreeSet<String>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit(t: &mut T, v: &str) {
        t.index.insert(v.to_string(), t.next);
        t.low.insert(v.to_string(), t.next);
        t.next += 1;
        t.stack.push(v.to_string());
        t.on.insert(v.to_string());
        let targets: Vec<String> = t.edges.get(v).map(|e| e.keys().cloned().collect()).unwrap_or_default();
        for w in targets {
            if !t.index.contains_key(&w) {
                visit(t, &w);
                let lw = t.low[&w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if t.on.contains(&w) {
                let iw = t.index[&w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = t.stack.pop().expect("on stack");
                t.on.remove(&w);
                let done = w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T { edges, index: BTreeMap::new(), low: BTreeMap::new(), stack: Vec::new(), on: BTreeSet::new(), next: 0, out: Vec::new() };
    for n in nodes {
        if !t.index.contains_key(n) {
            visit(&mut t, n);
        }
    }
    t.out
}

#[test]
fn no_source_file_imports_itself_through_others() {
    let ws = workspace_root();
    let mut report = String::new();
    for root in ROOTS {
        let dir = ws.join(root);
        let (files, edges) = graph(&dir);
        let nodes: Vec<String> = files.keys().cloned().collect();
        for comp in cycles(&nodes, &edges) {
            report.push_str(&format!("\n{root}: {} files import each other:\n", comp.len()));
            for m in &comp {
                for (target, witness) in edges.get(m).into_iter().flatten() {
                    if comp.contains(target) {
                        report.push_str(&format!("  {} → {} (names `{witness}`)\n", files[m].strip_prefix(&ws).unwrap().display(), files[target].strip_prefix(&ws).unwrap().display()));
                    }
                }
            }
        }
    }
    assert!(report.is_empty(), "import circles:{report}");
}

#[test]
fn the_checker_sees_a_circle() {
    let dir = std::env::temp_dir().join(format!("meshbench-cycles-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::write(dir.join("lib.rs"), "pub mod a;\npub mod b;\n").unwrap();
    std::fs::write(dir.join("a/mod.rs"), "pub mod x;\npub use x::Thing;\npub struct Shared;\n").unwrap();
    std::fs::write(dir.join("a/x.rs"), "use crate::b::helper;\npub struct Thing;\n// use super::Shared;\n").unwrap();
    std::fs::write(dir.join("b.rs"), "use crate::{a::Shared, other};\npub fn helper() {}\n#[cfg(test)]\nmod tests { use crate::a::x::Thing; }\n").unwrap();
    let (files, edges) = graph(&dir);
    let nodes: Vec<String> = files.keys().cloned().collect();
    // a/x → b → a (mod.rs): a circle of three modules? No: a/mod.rs only re-exports x, so the
    // circle is b → a and a/x → b only if a reaches x by more than a re-export.
    assert_eq!(cycles(&nodes, &edges), Vec::<Vec<String>>::new(), "{edges:?}");
    // a/mod.rs now calls into its child, which (through b) calls back: a circle.
    std::fs::write(dir.join("a/mod.rs"), "pub mod x;\npub struct Shared;\npub fn f() { x::go() }\n").unwrap();
    let (files, edges) = graph(&dir);
    let nodes: Vec<String> = files.keys().cloned().collect();
    assert_eq!(cycles(&nodes, &edges), vec![vec!["a".to_string(), "a::x".to_string(), "b".to_string()]]);
    // The commented-out and test-only imports never counted.
    assert!(!edges["b"].contains_key("a::x"));
    std::fs::remove_dir_all(&dir).unwrap();
}
