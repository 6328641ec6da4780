//! `cargo xtask sweep` and `cargo xtask bench`.

use std::path::PathBuf;

use abp_experiment::check::checks_text;
use abp_experiment::config::{DatasetSource, SolidSweepConfig, SweepFile};
use abp_experiment::explore::{ExploreConfig, run_explore_threads};
use abp_experiment::hand::{HandSweepConfig, merge_hand, run_hand_sweep};
use abp_experiment::output::{FolderContent, Shard, inspect_folder};
use abp_experiment::rl::{FixationSet, RlSweepConfig, merge_rl, run_rl_sweep};
use abp_experiment::runner::SweepOptions;
use abp_experiment::solid::{merge_solid, run_solid_sweep};
use anyhow::bail;

use crate::cli::{SweepArgs, SweepSub};
use crate::likelihood::model_params;
use crate::progress::Progress;
use crate::{git_revision, workspace_root};

/// The sweep a command line asks for (before flag overrides) and its output name.
pub(crate) fn load(args: &SweepArgs) -> anyhow::Result<(SweepFile, String)> {
    Ok(match args.config.as_deref() {
        None => (
            SweepFile::Solid(SolidSweepConfig::default()),
            "solid".to_string(),
        ),
        Some("rl") => (SweepFile::Rl(RlSweepConfig::shipped()?), "rl".to_string()),
        Some("hand") => (
            SweepFile::Hand(HandSweepConfig::shipped()?),
            "hand".to_string(),
        ),
        Some(file) => {
            let path = PathBuf::from(file);
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "sweep".into());
            (SweepFile::read(&path)?, name)
        }
    })
}

/// Applies the flags that mean something for the RL sweep; refuses the others.
pub(crate) fn rl_config(
    args: &SweepArgs,
    mut config: RlSweepConfig,
) -> anyhow::Result<RlSweepConfig> {
    for (flag, set) in [
        ("--theta-loc", args.theta_loc.is_some()),
        ("--sigma", args.sigma.is_some()),
        ("--info-gain", args.info_gain),
        ("--per-location", args.per_location),
    ] {
        if set {
            bail!("{flag} does not apply to the rl sweep");
        }
    }
    if let Some(d) = &args.dataset {
        config.dataset = DatasetSource::Dir(d.clone());
    }
    config.model = model_params(config.model, &args.model);
    if let Some(t) = &args.theta_id {
        config.theta_id.clone_from(t);
    }
    if let Some(f) = &args.fixation {
        config.fixation = FixationSet::Points(f.clone());
    }
    if let Some(n) = args.trials {
        config.learning_run.trials = n;
        config.risk_sweep.trials = n;
        config.comparison.trials = n;
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    Ok(config)
}

/// Where and how a sweep named `name` runs, from the flags (default output `results/<name>`).
pub(crate) fn sweep_options(args: &SweepArgs, name: &str, shard: Option<Shard>) -> SweepOptions {
    SweepOptions {
        out: args
            .out
            .clone()
            .unwrap_or_else(|| workspace_root().join("results").join(name)),
        resume: args.resume,
        force: args.force,
        shard,
        threads: args.threads,
        git_revision: git_revision(),
        datasets_root: workspace_root().join("datasets"),
    }
}

fn run_rl(args: &SweepArgs, config: RlSweepConfig, name: &str) -> anyhow::Result<()> {
    let config = rl_config(args, config)?;
    let (name, shard) = shard_name(args, name)?;
    let options = sweep_options(args, &name, shard);
    let progress = Progress::new();
    let outcome = run_rl_sweep(&config, &options, &progress);
    progress.finish();
    let outcome = outcome?;
    let t = &outcome.timings;
    let secs = |v: Option<f64>| v.map_or("n/a".to_string(), |s| format!("{s:.2} s"));
    println!(
        "brute-force map {} (target <= 20 s), learning run {}, risk sweep {} (target <= 60 s), learner comparison {}; {} part(s) resumed",
        secs(t.brute_force_s),
        secs(t.learning_run_s),
        secs(t.risk_sweep_s),
        secs(t.comparison_s),
        outcome.skipped
    );
    done_text(&outcome.out, &outcome.checks, outcome.results.is_some());
    Ok(())
}

/// The shard of `--shard` and the default output name of the sweep `name` with it.
fn shard_name(args: &SweepArgs, name: &str) -> anyhow::Result<(String, Option<Shard>)> {
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let name = match shard {
        Some(s) => format!("{name}-shard{}of{}", s.index, s.count),
        None => name.to_string(),
    };
    Ok((name, shard))
}

/// The closing lines of a run: the checks and the report, or where a shard went.
fn done_text(out: &std::path::Path, checks: &[abp_experiment::check::Check], finished: bool) {
    if finished {
        print!("{}", checks_text(checks));
        println!("report: {}", out.join("report.html").display());
    } else {
        println!(
            "shard written to {}; combine shards with `cargo xtask sweep merge DIR... --out DIR`",
            out.display()
        );
    }
}

/// `cargo xtask sweep merge`: the kind of sweep is read from the first shard folder.
fn merge(dirs: &[PathBuf], out: &std::path::Path, force: bool) -> anyhow::Result<()> {
    let Some(first) = dirs.first() else {
        bail!("sweep merge: give the shard folders to merge");
    };
    let checks = match inspect_folder(first)? {
        FolderContent::Sweep { kind } if kind == "rl" => merge_rl(dirs, out, force)?.checks,
        FolderContent::Sweep { kind } if kind == "hand" => merge_hand(dirs, out, force)?.checks,
        // SOLID, or anything else: merge_solid names what the folder holds.
        _ => merge_solid(dirs, out, force)?.checks,
    };
    println!(
        "merged {} shard folder(s) into {}",
        dirs.len(),
        out.display()
    );
    print!("{}", checks_text(&checks));
    Ok(())
}

/// Applies the flags that mean something for the hand sweep; refuses the others.
pub(crate) fn hand_config(
    args: &SweepArgs,
    mut config: HandSweepConfig,
) -> anyhow::Result<HandSweepConfig> {
    for (flag, set) in [
        ("--theta-loc", args.theta_loc.is_some()),
        ("--sigma", args.sigma.is_some()),
        ("--fixation", args.fixation.is_some()),
        ("--info-gain", args.info_gain),
        ("--per-location", args.per_location),
    ] {
        if set {
            bail!("{flag} does not apply to the hand sweep");
        }
    }
    if let Some(d) = &args.dataset {
        config.dataset = DatasetSource::Dir(d.clone());
    }
    config.model = model_params(config.model, &args.model);
    if let Some(t) = &args.theta_id {
        config.theta.clone_from(t);
    }
    if let Some(n) = args.trials {
        config.simulated.trials = n;
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    Ok(config)
}

fn run_hand(args: &SweepArgs, config: HandSweepConfig, name: &str) -> anyhow::Result<()> {
    let config = hand_config(args, config)?;
    let (name, shard) = shard_name(args, name)?;
    let options = sweep_options(args, &name, shard);
    let progress = Progress::new();
    let outcome = run_hand_sweep(&config, &options, &progress);
    progress.finish();
    let outcome = outcome?;
    let t = &outcome.timings;
    let secs = |v: Option<f64>| v.map_or("n/a".to_string(), |s| format!("{s:.2} s"));
    println!(
        "prepare {:.2} s, predictor {}, simulated environment {} (target <= 60 s), live hand {}; {} part(s) resumed",
        t.prepare_s,
        secs(t.predictor_s),
        secs(t.simulated_s),
        secs(t.live_s),
        outcome.skipped
    );
    done_text(&outcome.out, &outcome.checks, outcome.results.is_some());
    Ok(())
}

pub(crate) fn solid_config(
    args: &SweepArgs,
    mut config: SolidSweepConfig,
    name: String,
) -> anyhow::Result<(SolidSweepConfig, String)> {
    if let Some(d) = &args.dataset {
        config.dataset = DatasetSource::Dir(d.clone());
    }
    config.model = model_params(config.model, &args.model);
    let set = |target: &mut Option<Vec<f64>>, v: &Option<Vec<f64>>| {
        if v.is_some() {
            target.clone_from(v);
        }
    };
    set(&mut config.theta_id, &args.theta_id);
    set(&mut config.theta_loc, &args.theta_loc);
    set(&mut config.sigma, &args.sigma);
    set(&mut config.fixation, &args.fixation);
    if args.trials.is_some() {
        config.trials = args.trials;
    }
    if args.seed.is_some() {
        config.seed = args.seed;
    }
    if args.info_gain {
        config.info_gain = Some(true);
    }
    if args.per_location {
        config.per_location = Some(true);
    }
    Ok((config, name))
}

/// `cargo xtask sweep palpation` or an `Explore(...)` config file: the exploration
/// experiment on recorded data (abp_experiment::explore).
fn run_explore(args: &SweepArgs, mut config: ExploreConfig, name: &str) -> anyhow::Result<()> {
    for (flag, set) in [
        ("--theta-loc", args.theta_loc.is_some()),
        ("--sigma", args.sigma.is_some()),
        ("--info-gain", args.info_gain),
        ("--per-location", args.per_location),
        ("--shard", args.shard.is_some()),
    ] {
        if set {
            bail!("{flag} does not apply to the exploration sweep");
        }
    }
    if let Some(d) = &args.dataset {
        config.dataset = DatasetSource::Dir(d.clone());
    }
    if let Some(t) = &args.theta_id {
        config.theta.clone_from(t);
    }
    if let Some(n) = args.trials {
        config.trials = n;
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| workspace_root().join("results").join(name));
    // The folder rule of the other sweeps: a new or empty folder, or one holding
    // this same run (its manifest.ron; rerun in place, so --resume changes
    // nothing: the run has no parts); anything else needs --force.
    let lock = abp_experiment::explore::claim_explore_output(
        &config,
        &workspace_root().join("datasets"),
        &out,
        args.force,
    )?;
    let outcome = run_explore_threads(&config, &workspace_root(), &out, args.threads)?;
    drop(lock);
    println!(
        "Monte Carlo {:.2} s ({} policies; target <= 10 s for 3 policies x 4 thresholds x 5,000 trials)",
        outcome.monte_carlo_s,
        config.policies.len()
    );
    print!("{}", checks_text(&outcome.checks));
    println!("report: {}", outcome.out.join("report.html").display());
    Ok(())
}

pub(crate) fn run(args: SweepArgs) -> anyhow::Result<()> {
    match args.config.as_deref() {
        Some("palpation") => {
            return run_explore(&args, ExploreConfig::palpation()?, "palpation");
        }
        Some(file) if file.ends_with(".ron") => {
            let path = PathBuf::from(file);
            let text = std::fs::read_to_string(&path)?;
            if abp_experiment::explore::is_explore(&text) {
                let name = path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "explore".into());
                return run_explore(&args, ExploreConfig::from_ron(&text, &path)?, &name);
            }
        }
        _ => {}
    }
    if let Some(SweepSub::Merge { dirs, out, force }) = &args.sub {
        return merge(dirs, out, *force);
    }
    let plan = abp_experiment::evidence::RepeatPlan {
        recordings: args.recordings,
        repeats: args.repeats,
    };
    if !plan.is_single() {
        return crate::repeats::run(&args, plan);
    }
    let (config, name) = match load(&args)? {
        (SweepFile::Solid(c), name) => solid_config(&args, c, name)?,
        (SweepFile::Rl(c), name) => return run_rl(&args, c, &name),
        (SweepFile::Hand(c), name) => return run_hand(&args, c, &name),
    };
    let (name, shard) = shard_name(&args, &name)?;
    let options = sweep_options(&args, &name, shard);
    let progress = Progress::new();
    let outcome = run_solid_sweep(&config, &options, &progress);
    progress.finish();
    let outcome = outcome?;
    println!("Monte Carlo: {:.2} s", outcome.monte_carlo_s);
    done_text(&outcome.out, &outcome.checks, shard.is_none());
    Ok(())
}
