//! The perception loop over the live tapper simulator: contacts synthesised anew
//! each tap, continuous positions, moves clamped by the backend.

use abp_experiment::{Decision, Environment, EpisodeScratch, TapperEnvironment, run_episode};
use abp_filter::Belief;
use abp_hw::{CartesianTapper, Position};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::{FixationParams, FixationPoint};
use abp_sim::{Protocol, Recipe, SetObject, Simulator, TapperSim};
use rand::SeedableRng;

#[test]
fn the_loop_runs_live_and_fixates() {
    let recipe = Recipe::builtin("rl-1d").unwrap();
    let (Simulator::Tapper(params), Protocol::Sweep(protocol)) =
        (&recipe.simulator, &recipe.protocol)
    else {
        panic!("rl-1d is a tapper sweep")
    };
    let space = recipe.manifest().unwrap().class_space().unwrap();
    let mut sim = TapperSim::new(params, 3).unwrap();
    let train = protocol.run(&mut sim, &mut SetObject, &space).unwrap();
    let model = HistogramModel::train(&space, &train, &HistogramParams::default().check().unwrap())
        .unwrap();
    sim.set_object(2).unwrap();
    sim.move_to(&Position::new(&[14.2]).unwrap()).unwrap();
    let mut env = TapperEnvironment::new(sim, &model).unwrap();
    assert_eq!(env.true_location(), 14);
    let mut policy =
        FixationPoint::new(space.location(), &FixationParams::new([8.0], 0.0)).unwrap();
    let mut scratch = EpisodeScratch::new(Belief::uniform(&space));
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
    let mut decisions = [Decision::default(); 2];
    let mut trajectory = Vec::new();
    run_episode(
        &mut env,
        &mut policy,
        &mut scratch,
        &[0.3, 0.6],
        40,
        &mut rng,
        &mut decisions,
        Some(&mut trajectory),
    )
    .unwrap();
    assert!(decisions[0].contacts <= decisions[1].contacts);
    assert_eq!(trajectory[0].true_location, 14);
    // Fully active fixation carries the sensor to the fixation class (8 mm) and keeps it near there.
    let last = trajectory.last().unwrap().true_location;
    assert!(
        (7..=9).contains(&last),
        "ended at class {last}: {trajectory:?}"
    );
    // A move past the range is clamped by the backend and reported as executed.
    let executed = env
        .execute(&abp_core::ClassMove::new(&[100]).unwrap())
        .unwrap();
    assert_eq!(env.true_location(), 15);
    assert_eq!(executed.deltas()[0], 15 - last as i64);
}
