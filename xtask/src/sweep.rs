//! `cargo xtask sweep` and `cargo xtask bench`.

use std::path::PathBuf;

use abp_experiment::config::{DatasetSource, SolidSweepConfig, SweepFile};
use abp_experiment::output::Shard;
use abp_experiment::report::checks_text;
use abp_experiment::solid::{SweepOptions, merge_solid, run_solid_sweep};
use anyhow::bail;

use crate::cli::{BenchArgs, SweepArgs, SweepSub};
use crate::likelihood::model_params;
use crate::progress::Progress;
use crate::{git_revision, workspace_root};

fn solid_config(args: &SweepArgs) -> anyhow::Result<(SolidSweepConfig, String)> {
    let (mut config, name) = match args.config.as_deref() {
        None => (SolidSweepConfig::default(), "solid".to_string()),
        Some(shipped @ ("rl" | "hand")) => {
            bail!("the shipped `{shipped}` sweep is not available yet in this version of abp")
        }
        Some(file) => {
            let path = PathBuf::from(file);
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "sweep".into());
            match SweepFile::read(&path)? {
                SweepFile::Solid(c) => (c, name),
            }
        }
    };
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
    Ok((config, name))
}

pub(crate) fn run(args: SweepArgs) -> anyhow::Result<()> {
    if let Some(SweepSub::Merge { dirs, out }) = &args.sub {
        let outcome = merge_solid(dirs, out)?;
        println!(
            "merged {} shard folder(s) into {}",
            dirs.len(),
            outcome.out.display()
        );
        print!("{}", checks_text(&outcome.checks));
        return Ok(());
    }
    let (config, name) = solid_config(&args)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let out = args.out.clone().unwrap_or_else(|| {
        let mut n = name.clone();
        if let Some(s) = shard {
            n.push_str(&format!("-shard{}of{}", s.index, s.count));
        }
        workspace_root().join("results").join(n)
    });
    let options = SweepOptions {
        out,
        resume: args.resume,
        shard,
        threads: args.threads,
        git_revision: git_revision(),
        datasets_root: workspace_root().join("datasets"),
    };
    let progress = Progress::new();
    let outcome = run_solid_sweep(&config, &options, &progress);
    progress.finish();
    let outcome = outcome?;
    println!("Monte Carlo: {:.2} s", outcome.monte_carlo_s);
    if outcome.results.is_empty() {
        println!(
            "shard written to {}; combine shards with `cargo xtask sweep merge DIR... --out DIR`",
            outcome.out.display()
        );
    } else {
        print!("{}", checks_text(&outcome.checks));
        println!("report: {}", outcome.out.join("report.html").display());
    }
    Ok(())
}

pub(crate) fn bench(args: BenchArgs) -> anyhow::Result<()> {
    let out = workspace_root().join("results").join("bench-solid");
    if out.exists() {
        std::fs::remove_dir_all(&out)?;
    }
    let config = SolidSweepConfig {
        trials: args.trials,
        ..SolidSweepConfig::default()
    };
    let options = SweepOptions {
        out,
        resume: false,
        shard: None,
        threads: args.threads,
        git_revision: git_revision(),
        datasets_root: workspace_root().join("datasets"),
    };
    let outcome = run_solid_sweep(&config, &options, &abp_experiment::Silent)?;
    let trials: u64 = outcome
        .results
        .iter()
        .map(|r| r.overall.first().map_or(0, |s| s.taps.n))
        .sum();
    let configs: usize = outcome.results.iter().map(|r| r.theta_id.len()).sum();
    println!(
        "default SOLID sweep: {configs} configurations, {trials} trajectories, Monte Carlo {:.2} s (target <= 5 s)",
        outcome.monte_carlo_s
    );
    Ok(())
}
