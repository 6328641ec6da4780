//! The module layers of abp-experiment (docs/ARCHITECTURE.md, "Module tree of
//! abp-experiment"): the experiments know nothing of figures, HTML or the
//! sweeps layer; the reports never call the sweeps layer; and no import cycle
//! runs between the top-level modules of `src/`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::root;

fn src() -> PathBuf {
    root().join("crates/abp-experiment/src")
}

/// Every `.rs` file under `dir`.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out
}

/// The source of `path` without its `//` comments (doc comments included).
fn code(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The first path segments after every `crate::` in `code` (`crate::{a, b::c}` gives both).
fn crate_paths(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name = ident(item.trim());
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        } else {
            out.insert(ident(rest));
        }
    }
    out
}

/// The top-level module a file of `src/` belongs to (`None` for `lib.rs`).
fn top(path: &Path) -> Option<String> {
    let rel = path.strip_prefix(src()).unwrap();
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    (first != "lib.rs").then(|| first.trim_end_matches(".rs").to_string())
}

/// Edges between the top-level modules: `from -> {to}` (self-edges dropped).
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut modules = BTreeSet::new();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files(&src()) {
        if let Some(t) = top(&f) {
            modules.insert(t.clone());
            edges
                .entry(t.clone())
                .or_default()
                .extend(crate_paths(&code(&f)));
        }
    }
    for (from, to) in edges.iter_mut() {
        to.retain(|t| t != from && modules.contains(t));
    }
    edges
}

/// The public names `lib.rs` gathers from several layers; code of the crate
/// names the modules themselves.
const FACADES: [&str; 6] = ["solid", "rl", "hand", "explore", "dataset_report", "config"];

fn named_facades(f: &Path, paths: &BTreeSet<String>) -> Vec<String> {
    let rel = f.strip_prefix(src()).unwrap().to_str().unwrap().to_string();
    paths
        .iter()
        .filter(|p| FACADES.contains(&p.as_str()))
        .map(|p| format!("{rel} uses crate::{p}"))
        .collect()
}

#[test]
fn experiments_know_nothing_of_plotters_html_or_the_sweeps_layer() {
    let mut bad = Vec::new();
    for f in files(&src()) {
        if !f.ends_with("lib.rs") {
            bad.extend(named_facades(&f, &crate_paths(&code(&f))));
        }
    }
    for f in files(&src().join("experiments")) {
        let code = code(&f);
        let paths = crate_paths(&code);
        for p in paths
            .iter()
            .filter(|p| ["reports", "sweeps"].contains(&p.as_str()))
        {
            bad.push(format!("{} uses crate::{p}", f.display()));
        }
        if code.contains("plotters") {
            bad.push(format!("{} uses plotters", f.display()));
        }
    }
    for f in files(&src().join("reports")) {
        if crate_paths(&code(&f)).contains("sweeps") {
            bad.push(format!("{} uses crate::sweeps", f.display()));
        }
    }
    assert!(bad.is_empty(), "layer violations:\n{}", bad.join("\n"));
}

#[test]
fn no_import_cycle_runs_between_the_top_level_modules() {
    let edges = graph();
    assert!(
        edges["experiments"].contains("runner") && edges["sweeps"].contains("reports"),
        "the scan finds the edges it should: {edges:?}"
    );
    // Depth-first search; a module met again while on the stack closes a cycle.
    fn visit(
        m: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|s| s == m) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(m.to_string());
            return Some(cycle);
        }
        if !done.insert(m.to_string()) {
            return None;
        }
        stack.push(m.to_string());
        for to in edges.get(m).into_iter().flatten() {
            if let Some(c) = visit(to, edges, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        None
    }
    let mut done = BTreeSet::new();
    for m in edges.keys() {
        if let Some(cycle) = visit(m, &edges, &mut Vec::new(), &mut done) {
            panic!("import cycle: {}", cycle.join(" -> "));
        }
    }
}
