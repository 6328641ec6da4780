//! A robot team composing model + filter + policy over its own tapper backend.
//!
//! `MyRobot` stands in for a team's driver (here it forwards to the simulator;
//! on a real rig its methods talk to the motion controller and the sensor).
//! The team collects training data with abp's protocol, trains the histogram
//! model, then runs the active perception loop with a fixation policy.
//!
//! Run: `cargo run --release -p abp-experiment --example own_backend`

use abp_experiment::{Decision, EpisodeScratch, TapperEnvironment, run_episode};
use abp_filter::Belief;
use abp_hw::{CartesianTapper, ContactShape, Position, Workspace};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::{FixationParams, FixationPoint};
use abp_sim::{Protocol, Recipe, Simulator, TapperSim};
use rand::SeedableRng;

/// The team's backend: only the four required methods of the trait.
struct MyRobot {
    driver: TapperSim,
}

impl CartesianTapper for MyRobot {
    fn workspace(&self) -> &Workspace {
        self.driver.workspace()
    }
    fn contact_shape(&self) -> ContactShape {
        self.driver.contact_shape()
    }
    fn position(&self) -> Position {
        self.driver.position()
    }
    fn move_to(&mut self, target: &Position) -> abp_hw::Result<Position> {
        self.driver.move_to(target)
    }
    fn tap(&mut self) -> abp_hw::Result<abp_core::Contact> {
        self.driver.tap()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The 1-D task of paper 001: 16 location classes of 1 mm, 5 rods.
    let recipe = Recipe::builtin("rl-1d")?;
    let (Simulator::Tapper(params), Protocol::Sweep(protocol)) =
        (&recipe.simulator, &recipe.protocol)
    else {
        return Err("rl-1d is a tapper sweep".into());
    };
    let space = recipe.manifest()?.class_space()?;
    let mut robot = MyRobot {
        driver: TapperSim::new(params, 7)?,
    };

    // 1. Collect a training set; an "operator" swaps the rods when asked.
    let mut operator = |r: &mut MyRobot, object: usize, label: &str| {
        println!("operator: mount rod {label}");
        r.driver.set_object(object)
    };
    let train = protocol.run(&mut robot, &mut operator, &space)?;
    let model = HistogramModel::train(&space, &train, &HistogramParams::default().check()?)?;
    println!(
        "trained on {} taps over {} joint classes",
        train.len(),
        space.len()
    );

    // 2. Perceive an unknown rod from an unknown starting place, fixating at 8 mm.
    robot.driver.set_object(3)?;
    robot.move_to(&Position::new(&[1.5])?)?;
    let mut env = TapperEnvironment::new(robot, &model)?;
    let mut policy = FixationPoint::new(space.location(), &FixationParams::new([8.0], 0.0))?;
    let mut scratch = EpisodeScratch::new(Belief::uniform(&space));
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    let thresholds = [0.5, 0.9, 0.99];
    let mut decisions = [Decision::default(); 3];
    let mut trajectory = Vec::new();
    run_episode(
        &mut env,
        &mut policy,
        &mut scratch,
        &thresholds,
        50,
        &mut rng,
        &mut decisions,
        Some(&mut trajectory),
    )?;
    for (theta, d) in thresholds.iter().zip(&decisions) {
        println!(
            "theta_id {theta}: rod {} after {} taps (true rod {})",
            space.identity().labels[d.identity],
            d.contacts,
            space.identity().labels[3]
        );
    }
    let path: Vec<usize> = trajectory.iter().map(|s| s.true_location).collect();
    println!("sensor location class per tap: {path:?}");
    Ok(())
}
