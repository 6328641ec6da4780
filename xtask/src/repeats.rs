//! `cargo xtask sweep ... --recordings K --repeats R`: a sweep judged over K
//! simulated recordings x R run seeds, with the evidence report.

use abp_experiment::config::SweepFile;
use abp_experiment::evidence::{EvidenceOutcome, RepeatPlan};
use abp_experiment::hand::run_hand_repeats;
use abp_experiment::rl::run_rl_repeats;
use abp_experiment::solid::run_solid_repeats;
use anyhow::bail;
use std::time::Instant;

use crate::cli::SweepArgs;
use crate::progress::Progress;
use crate::sweep::{hand_config, load, rl_config, solid_config, sweep_options};

/// Runs the sweep of `args` over `plan` (default output `results/<name>-<K>x<R>`).
pub(crate) fn run(args: &SweepArgs, plan: RepeatPlan) -> anyhow::Result<()> {
    if args.shard.is_some() || args.sub.is_some() {
        bail!("--shard and `sweep merge` do not combine with --recordings / --repeats");
    }
    let (file, name) = load(args)?;
    let name = format!("{name}-{}x{}", plan.recordings, plan.repeats);
    let options = sweep_options(args, &name, None);
    let progress = Progress::new();
    let start = Instant::now();
    let outcome: abp_experiment::Result<EvidenceOutcome> = match file {
        SweepFile::Solid(c) => {
            let (c, _) = solid_config(args, c, name.clone())?;
            run_solid_repeats(&c, &options, plan, &progress)
        }
        SweepFile::Rl(c) => run_rl_repeats(&rl_config(args, c)?, &options, plan, &progress),
        SweepFile::Hand(c) => run_hand_repeats(&hand_config(args, c)?, &options, plan, &progress),
    };
    progress.finish();
    let outcome = outcome?;
    println!(
        "{} runs ({} recording(s) x {} run seed(s)): Monte Carlo {:.2} s summed over the runs, wall clock {:.2} s (data set builds included)",
        outcome.runs.len(),
        plan.recordings,
        plan.repeats,
        outcome.monte_carlo_s,
        start.elapsed().as_secs_f64()
    );
    print!("{}", outcome.text());
    println!("report: {}", outcome.out.join("report.html").display());
    Ok(())
}
