//! `cargo xtask bench`: the default SOLID sweep timed phase by phase, and with
//! `--compare-numpy` the 2-D comparison sweep against the vectorised numpy
//! reference `bench/solid_numpy.py`, both on the same dataset in one run.

use std::process::Command;
use std::time::Instant;

use abp_experiment::config::SolidSweepConfig;
use abp_experiment::solid::{SolidOutcome, SweepOptions, run_solid_sweep};
use anyhow::{Context, bail};

use crate::cli::BenchArgs;
use crate::{git_revision, workspace_root};

/// Steering thresholds of the comparison sweep: passive, weakly active, fully active.
const COMPARE_THETA_LOC: [f64; 3] = [1.0, 0.5, 0.0];

/// Runs `config` into `<args.out or results>/<name>` (replaced) and returns
/// the outcome and its wall time.
fn timed_sweep(
    name: &str,
    config: &SolidSweepConfig,
    args: &BenchArgs,
) -> anyhow::Result<(SolidOutcome, f64)> {
    let threads = args.threads;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("results"))
        .join(name);
    if out.exists() {
        std::fs::remove_dir_all(&out)
            .with_context(|| format!("removing the previous bench output {}", out.display()))?;
    }
    let options = SweepOptions {
        out,
        resume: false,
        force: false,
        shard: None,
        threads,
        git_revision: git_revision(),
        datasets_root: workspace_root().join("datasets"),
    };
    let start = Instant::now();
    let outcome = run_solid_sweep(config, &options, &abp_experiment::Silent)?;
    Ok((outcome, start.elapsed().as_secs_f64()))
}

fn print_phases(outcome: &SolidOutcome, wall: f64) {
    for (what, secs) in &outcome.phases {
        println!("  {what:<50} {secs:>7.3} s");
    }
    let listed: f64 = outcome.phases.iter().map(|p| p.1).sum();
    println!("  {:<50} {:>7.3} s", "(other)", (wall - listed).max(0.0));
    println!("  {:<50} {wall:>7.3} s", "whole run");
}

pub(crate) fn run(args: BenchArgs) -> anyhow::Result<()> {
    abp_experiment::limits::check_threads(args.threads)?;
    let config = SolidSweepConfig {
        trials: args.trials,
        ..SolidSweepConfig::default()
    };
    let (outcome, wall) = timed_sweep("bench-solid", &config, &args)?;
    let trials: u64 = outcome
        .results
        .iter()
        .map(|r| r.overall.first().map_or(0, |s| s.taps.n))
        .sum();
    let configs: usize = outcome.results.iter().map(|r| r.theta_id.len()).sum();
    println!(
        "default SOLID sweep: {configs} configurations, {trials} trajectories, Monte Carlo {:.2} s (target <= 1.5 s), whole run {wall:.2} s (target <= 3 s)",
        outcome.monte_carlo_s
    );
    print_phases(&outcome, wall);
    if args.compare_numpy {
        compare_numpy(&args)?;
    }
    Ok(())
}

/// The 2-D comparison sweep in abp, then in numpy, on the same dataset folder.
fn compare_numpy(args: &BenchArgs) -> anyhow::Result<()> {
    let trials = args.trials.unwrap_or(5000);
    let config = SolidSweepConfig {
        theta_loc: Some(COMPARE_THETA_LOC.to_vec()),
        sigma: Some(vec![0.0]),
        trials: Some(trials),
        ..SolidSweepConfig::default()
    };
    let (outcome, wall) = timed_sweep("bench-compare", &config, args)?;
    println!(
        "\ncomparison sweep (solid-2d, 12 theta_id x {} theta_loc x {trials} trials), abp:",
        COMPARE_THETA_LOC.len()
    );
    print_phases(&outcome, wall);
    let dataset = workspace_root()
        .join("datasets")
        .join("build")
        .join("solid-2d");
    let script = workspace_root().join("bench").join("solid_numpy.py");
    let theta_loc: Vec<String> = COMPARE_THETA_LOC.iter().map(f64::to_string).collect();
    let start = Instant::now();
    let run = Command::new("python3")
        .arg(&script)
        .arg(&dataset)
        .args(["--trials", &trials.to_string()])
        .args(["--theta-loc", &theta_loc.join(",")])
        .arg("--json")
        .output();
    let numpy_wall = start.elapsed().as_secs_f64();
    let run = match run {
        Ok(r) => r,
        Err(e) => {
            println!("numpy comparison skipped: python3 could not be started ({e})");
            return Ok(());
        }
    };
    if run.status.code() == Some(3) {
        println!(
            "numpy comparison skipped: {}",
            String::from_utf8_lossy(&run.stderr).trim()
        );
        return Ok(());
    }
    if !run.status.success() {
        bail!(
            "{} failed: {}",
            script.display(),
            String::from_utf8_lossy(&run.stderr).trim()
        );
    }
    let stdout = String::from_utf8_lossy(&run.stdout);
    let json = stdout
        .lines()
        .last()
        .context("the numpy reference printed nothing")?;
    let field = |name: &str| -> anyhow::Result<f64> {
        let key = format!("\"{name}\": ");
        let at = json
            .find(&key)
            .with_context(|| format!("no {name} in the numpy output"))?;
        let rest = &json[at + key.len()..];
        let end = rest.find([',', '}']).unwrap_or(rest.len());
        Ok(rest[..end].trim().parse()?)
    };
    let numpy_mc = field("monte_carlo_s")?;
    let numpy_total = field("total_s")?;
    println!("numpy reference ({}):", script.display());
    for name in [
        "load_s",
        "train_s",
        "likelihood_s",
        "monte_carlo_s",
        "total_s",
    ] {
        println!("  {name:<50} {:>7.3} s", field(name)?);
    }
    println!(
        "  {:<50} {numpy_wall:>7.3} s",
        "whole process (with interpreter)"
    );
    let abp_mc = outcome.monte_carlo_s;
    println!(
        "ratio numpy / abp: whole run {:.1}x (target >= 20x), Monte Carlo {:.1}x (target >= 30x)",
        numpy_total / wall,
        numpy_mc / abp_mc
    );
    Ok(())
}
