//! Architecture invariants of docs/ARCHITECTURE.md, checked against the real
//! dependency graph (`cargo tree`, normal dependencies, features resolved for
//! each crate built alone, as a robot team's crate would build it).
//!
//! - The order of the crate table in docs/ARCHITECTURE.md is the layering: no
//!   abp crate depends on one listed after it, and every workspace crate is listed.
//! - The crates a robot team composes never pull plotting, CSV, CLI, thread-pool,
//!   simulator or sweep dependencies, even transitively.
//! - `anyhow` and `clap` appear only in `xtask`; `plotters` and `csv` only in
//!   `abp-experiment` (and what builds on it).

use std::collections::BTreeSet;
use std::process::Command;

use crate::root;

/// Crate names in the order of the table under "## Crates" in docs/ARCHITECTURE.md.
fn documented_order() -> Vec<String> {
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    let table = doc
        .split("\n## ")
        .find(|s| s.starts_with("Crates"))
        .expect("docs/ARCHITECTURE.md has a `## Crates` section");
    table
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(str::to_owned)
        .collect()
}

/// Every package of the workspace: the folders of `crates/` and `xtask`.
fn workspace_crates() -> BTreeSet<String> {
    let mut names: BTreeSet<String> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .filter_map(|e| {
            let e = e.unwrap();
            e.path()
                .join("Cargo.toml")
                .exists()
                .then(|| e.file_name().to_string_lossy().into_owned())
        })
        .collect();
    names.insert("xtask".into());
    names
}

/// `(depth, package name)` of every line of `cargo tree -p name -e normal`.
fn tree(name: &str) -> Vec<(usize, String)> {
    let out = Command::new(env!("CARGO"))
        .current_dir(root())
        .args(["tree", "--offline", "-e", "normal", "--prefix", "depth"])
        .args(["--format", "{p}", "-p", name])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cargo tree -p {name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let digits = l.chars().take_while(char::is_ascii_digit).count();
            let depth = l[..digits].parse().ok()?;
            let package = l[digits..].split_whitespace().next()?.to_owned();
            Some((depth, package))
        })
        .collect()
}

fn direct(name: &str) -> BTreeSet<String> {
    tree(name)
        .into_iter()
        .filter(|(d, _)| *d == 1)
        .map(|(_, p)| p)
        .collect()
}

fn all(name: &str) -> BTreeSet<String> {
    tree(name).into_iter().skip(1).map(|(_, p)| p).collect()
}

#[test]
fn every_crate_is_documented_and_depends_only_on_crates_listed_before_it() {
    let order = documented_order();
    let documented: BTreeSet<String> = order.iter().cloned().collect();
    assert_eq!(
        documented,
        workspace_crates(),
        "the crate table of docs/ARCHITECTURE.md must list every workspace crate"
    );
    for (k, name) in order.iter().enumerate() {
        for dep in direct(name) {
            if let Some(at) = order.iter().position(|c| *c == dep) {
                assert!(
                    at < k,
                    "{name} depends on {dep}, which docs/ARCHITECTURE.md lists after it"
                );
            }
        }
    }
}

#[test]
fn robot_facing_crates_pull_no_plotting_csv_cli_thread_pool_or_sweep_code() {
    const FORBIDDEN: [&str; 9] = [
        "plotters",
        "csv",
        "rayon",
        "clap",
        "anyhow",
        "indicatif",
        "tracing-subscriber",
        "abp-sim",
        "abp-experiment",
    ];
    for name in [
        "abp-core",
        "abp-model",
        "abp-filter",
        "abp-policy",
        "abp-bandit",
        "abp-hw",
        "abp-loop",
    ] {
        let deps = all(name);
        let bad: Vec<_> = FORBIDDEN.iter().filter(|f| deps.contains(**f)).collect();
        assert!(bad.is_empty(), "{name} pulls in {bad:?}");
    }
}

#[test]
fn cli_and_report_dependencies_stay_where_they_belong() {
    let may_use = |dep: &str| -> &'static [&'static str] {
        match dep {
            "anyhow" | "clap" | "indicatif" | "tracing-subscriber" => &["xtask"],
            "plotters" | "csv" | "rayon" => &["abp-experiment"],
            _ => unreachable!(),
        }
    };
    for name in workspace_crates() {
        let deps = direct(&name);
        for dep in [
            "anyhow",
            "clap",
            "indicatif",
            "tracing-subscriber",
            "plotters",
            "csv",
            "rayon",
        ] {
            assert!(
                !deps.contains(dep) || may_use(dep).contains(&name.as_str()),
                "{name} depends on {dep} directly; only {:?} may",
                may_use(dep)
            );
        }
    }
}

#[test]
fn the_test_fixtures_crate_is_only_ever_a_dev_dependency() {
    for name in workspace_crates() {
        if name != "abp-testkit" {
            assert!(
                !all(&name).contains("abp-testkit"),
                "{name} depends on abp-testkit as a normal dependency; it is for tests and benches only"
            );
        }
    }
}
