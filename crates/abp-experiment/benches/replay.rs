//! Speed of the replay Monte Carlo's contacts on the shipped `solid-2d` dataset
//! (built into `datasets/build/solid-2d` when missing), one thread: 500 trials of
//! the default sweep's passive (`theta_loc` 1) and fully active (`theta_loc` 0)
//! steering, with and without prefetching the next contact's likelihood row
//! ([`ReplayEnvironment::with_prefetch`]; the draws and results are the same).
//! Each benchmark prints its contact count, so time per contact = time / contacts.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use abp_core::{derive_seed, stream_rng};
use abp_experiment::config::{SolidSweepConfig, Steering};
use abp_experiment::montecarlo::{ReplaySetup, build_policy, trial_start};
use abp_experiment::{
    Decision, EpisodeScratch, ReplayEnvironment, prepare_replay, resolve_dataset,
};
use abp_filter::Belief;
use abp_loop::run_episode;
use abp_sim::ReplayTapper;
use criterion::{Criterion, criterion_group, criterion_main};

const TRIALS: u64 = 500;

/// Runs trials `0..TRIALS` of `steering` and returns the contacts made.
fn run_trials(
    setup: &ReplaySetup,
    steering: &Steering,
    sweep: &abp_experiment::config::ResolvedSolidSweep,
    prefetch: bool,
) -> u64 {
    let space = &setup.space;
    let tapper = ReplayTapper::new(setup.index.clone(), 0).unwrap();
    let mut env =
        ReplayEnvironment::new(tapper, &setup.table, space.location()).with_prefetch(prefetch);
    let mut policy = build_policy(setup, steering, &sweep.fixation).unwrap();
    let mut scratch = EpisodeScratch::new(Belief::uniform(space));
    let mut decisions = vec![Decision::default(); sweep.theta_id.len()];
    let key = steering.seed_key();
    let mut contacts = 0;
    for trial in 0..TRIALS {
        let (location, identity) = trial_start(space, sweep.seed, trial);
        env.start(
            identity,
            location,
            derive_seed(sweep.seed, &[key, trial, 0]),
        )
        .unwrap();
        let mut rng = stream_rng(sweep.seed, &[key, trial, 1]);
        run_episode(
            &mut env,
            policy.as_mut(),
            &mut scratch,
            &sweep.theta_id,
            sweep.max_contacts,
            &mut rng,
            &mut decisions,
            None,
        )
        .unwrap();
        contacts += u64::from(scratch.contacts());
    }
    contacts
}

fn replay(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets");
    let config = SolidSweepConfig::default();
    let dir = resolve_dataset(&config.dataset, &root).unwrap();
    let prepared = prepare_replay(&dir, &config.model).unwrap();
    let setup = &prepared.setup;
    let sweep = config.resolve(&setup.space).unwrap();
    let mut group = c.benchmark_group("replay_500_trials");
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(10));
    for (name, theta_loc) in [("passive", 1.0), ("active", 0.0)] {
        let steering = Steering::Fixation {
            theta_loc,
            sigma: 0.0,
        };
        let contacts = run_trials(setup, &steering, &sweep, false);
        assert_eq!(contacts, run_trials(setup, &steering, &sweep, true));
        println!("replay_500_trials/{name}: {contacts} contacts per iteration");
        for (label, prefetch) in [("plain", false), ("prefetched", true)] {
            group.bench_function(format!("{name}/{label}"), |b| {
                b.iter(|| black_box(run_trials(setup, &steering, &sweep, prefetch)))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, replay);
criterion_main!(benches);
