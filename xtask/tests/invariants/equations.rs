//! Equation tags: every `[P00k Eq. n]` / `[P00k Eqs. n-m]` cited in code or docs
//! has a row in docs/equations.md, and every function a row names exists.

use std::collections::BTreeSet;
use std::path::Path;

use crate::root;

/// `(paper, equation)` of every tag in `text`: `[P000 Eq. 7]` gives (0, 7),
/// `[P000 Eqs. 3-4]` gives (0, 3) and (0, 4).
fn tags(text: &str) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for (k, _) in text.match_indices("[P00") {
        let rest = &text[k + 1..];
        let Some(end) = rest.find(']') else { continue };
        let tag = &rest[..end];
        let Some((paper, eq)) = tag.split_once(' ') else {
            continue;
        };
        let Ok(paper) = paper[1..].parse::<u32>() else {
            continue;
        };
        let numbers = eq.strip_prefix("Eqs. ").or_else(|| eq.strip_prefix("Eq. "));
        let Some(numbers) = numbers else { continue };
        let bounds: Vec<u32> = numbers.split('-').filter_map(|n| n.parse().ok()).collect();
        match bounds[..] {
            [n] => out.push((paper, n)),
            [a, b] if a <= b => out.extend((a..=b).map(|n| (paper, n))),
            _ => panic!("malformed equation tag `[{tag}]`"),
        }
    }
    out
}

/// The table rows of docs/equations.md: (tag, implementing names).
fn rows() -> Vec<((u32, u32), Vec<String>)> {
    let doc = std::fs::read_to_string(root().join("docs/equations.md")).unwrap();
    doc.lines()
        .filter(|l| l.starts_with("| `[P"))
        .map(|l| {
            // `\|` is a pipe inside a cell (a conditional probability), not a column break.
            let row = l.replace("\\|", "/");
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            assert_eq!(cells.len(), 6, "a row has four columns: {l}");
            let tag = tags(cells[1]);
            assert_eq!(tag.len(), 1, "a row is one equation: {l}");
            let names = cells[4]
                .split('`')
                .skip(1)
                .step_by(2)
                .map(str::to_owned)
                .collect();
            (tag[0], names)
        })
        .collect()
}

fn visit(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if p.is_dir() {
            if name != "target" && !name.starts_with('.') && name != "build" {
                visit(&p, out);
            }
        } else if [".rs", ".md", ".py", ".pyi", ".ron"]
            .iter()
            .any(|x| name.ends_with(x))
        {
            out.push(p);
        }
    }
}

fn sources() -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for dir in ["crates", "xtask", "docs", "bench", "examples"] {
        visit(&root().join(dir), &mut out);
    }
    out.push(root().join("README.md"));
    out
}

#[test]
fn tag_parsing_expands_ranges() {
    assert_eq!(
        tags("see [P000 Eq. 7] and [P002 Eqs. 7-9]."),
        [(0, 7), (2, 7), (2, 8), (2, 9)]
    );
    assert!(tags("[P000] [not a tag] [P1 Eq. x]").is_empty());
}

#[test]
fn every_cited_equation_has_a_row() {
    let documented: BTreeSet<(u32, u32)> = rows().into_iter().map(|(t, _)| t).collect();
    let mut missing = Vec::new();
    for file in sources() {
        let text = std::fs::read_to_string(&file).unwrap();
        for t in tags(&text) {
            if !documented.contains(&t) {
                missing.push(format!("{}: [P00{} Eq. {}]", file.display(), t.0, t.1));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "tags without a row in docs/equations.md:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_row_names_functions_that_exist() {
    let mut code = String::new();
    for file in sources() {
        if file.extension().is_some_and(|e| e == "rs") {
            code.push_str(&std::fs::read_to_string(&file).unwrap());
        }
    }
    let rows = rows();
    assert!(rows.len() >= 29, "one row per equation of the three papers");
    for ((paper, eq), names) in rows {
        assert!(!names.is_empty(), "[P00{paper} Eq. {eq}] names no function");
        for name in names {
            let (owner, function) = match name.rsplit_once("::") {
                Some((owner, function)) => (Some(owner), function),
                None => (None, name.as_str()),
            };
            assert!(
                code.contains(&format!("fn {function}("))
                    || code.contains(&format!("fn {function}<")),
                "[P00{paper} Eq. {eq}] names `{name}`, but no `fn {function}` exists"
            );
            if let Some(owner) = owner {
                let defined = ["struct", "enum", "trait"].iter().any(|kind| {
                    code.contains(&format!("{kind} {owner} "))
                        || code.contains(&format!("{kind} {owner}<"))
                });
                assert!(
                    defined,
                    "[P00{paper} Eq. {eq}] names `{name}`, but `{owner}` is not defined"
                );
            }
        }
    }
}

/// Citations that are not in the one tag form: `Eq. 7`, `Eq. (7)`, `Eqs. (3)-(4)`,
/// `paper 001 Eq. 10` outside a `[P00k Eq. n]` tag. Returns `(line, text)` of each.
fn untagged_citations(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut from = 0;
        while let Some(k) = line[from..].find("Eq").map(|k| k + from) {
            from = k + 2;
            let rest = &line[k..];
            let after = rest
                .strip_prefix("Eqs.")
                .or_else(|| rest.strip_prefix("Eq."))
                .map(|r| r.trim_start_matches(' ').trim_start_matches('('));
            let cites = after.is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()));
            let word_start = k == 0 || !line.as_bytes()[k - 1].is_ascii_alphanumeric();
            let in_tag = line[..k]
                .rfind("[P00")
                .is_some_and(|t| !line[t..k].contains(']'));
            if cites && word_start && !in_tag {
                out.push((n + 1, line.trim().to_owned()));
            }
        }
    }
    out
}

#[test]
fn the_untagged_check_finds_the_old_forms_and_passes_tags() {
    for old in [
        "Eq. 7",
        "Eq. (7)",
        "see Eqs. (3)-(4).",
        "paper 001 Eq. 10",
        "(Eq.7)",
    ] {
        assert_eq!(untagged_citations(old).len(), 1, "{old}");
    }
    for ok in [
        "[P000 Eq. 7]",
        "[P002 Eqs. 7-9] and [P001 Eq. 10]",
        "Equation",
        "Eq. of state",
    ] {
        assert!(untagged_citations(ok).is_empty(), "{ok}");
    }
}

#[test]
fn every_citation_is_in_the_tag_form() {
    let mut found = Vec::new();
    for file in sources() {
        // The table itself, and this file's own examples of the old forms.
        if file.ends_with("docs/equations.md") || file.ends_with("invariants/equations.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        for (line, cite) in untagged_citations(&text) {
            found.push(format!("{}:{line}: {cite}", file.display()));
        }
    }
    assert!(
        found.is_empty(),
        "cite equations as `[P00k Eq. n]` / `[P00k Eqs. a-b]` (docs/equations.md):\n{}",
        found.join("\n")
    );
}
