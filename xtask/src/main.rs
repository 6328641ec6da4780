//! `cargo xtask`: the command line of abp, a thin layer over `abp-experiment`.
//!
//! Every command here parses arguments, calls one library function and prints
//! its outcome; the algorithms live in the library crates.

mod bench;
mod cli;
mod dataset;
mod likelihood;
mod progress;
mod repeats;
mod serve;
mod sweep;

use clap::Parser;

fn main() -> anyhow::Result<()> {
    // RUST_LOG is one level (error, warn, info, debug, trace, off); default info.
    let level = std::env::var("RUST_LOG")
        .ok()
        .and_then(|v| {
            v.trim()
                .parse::<tracing_subscriber::filter::LevelFilter>()
                .ok()
        })
        .unwrap_or(tracing_subscriber::filter::LevelFilter::INFO);
    tracing_subscriber::fmt()
        .with_max_level(level)
        .with_writer(std::io::stderr)
        .init();
    match cli::Cli::parse().command {
        cli::Command::Sweep(args) => sweep::run(*args),
        cli::Command::Likelihood(args) => likelihood::run(args),
        cli::Command::Dataset(args) => dataset::run(args),
        cli::Command::Bench(args) => bench::run(args),
        cli::Command::Serve(args) => serve::run(args),
    }
}

/// The workspace root (xtask lives one level below it).
pub(crate) fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default()
}

/// `git rev-parse HEAD` of the workspace, when available.
pub(crate) fn git_revision() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(workspace_root())
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}
