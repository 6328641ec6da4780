//! A robot team composing model + filter + policy over its own tapper backend,
//! driving the perception loop from its own control code with a session.
//!
//! `MyRobot` stands in for a team's driver (here it forwards to the simulator;
//! on a real rig its methods talk to the motion controller and the sensor).
//! The team collects training data with abp's protocol, trains the histogram
//! model, then runs an online [`TapperSession`] with a fixation policy: the
//! robot taps, the session answers with the belief and the next move, the
//! robot executes the move and reports what it executed.
//!
//! Run: `cargo run --release -p abp-loop --example own_backend`

use std::sync::Arc;

use abp_hw::{CartesianTapper, ContactShape, Position, Workspace};
use abp_loop::{SessionParams, TapperSession, executed_move};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::{FixationParams, FixationPoint};
use abp_sim::{Protocol, Recipe, Simulator, TapperSim};

/// The team's backend: only the required methods of the trait.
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
    let policy = FixationPoint::new(space.location(), &FixationParams::new([8.0], 0.0))?;
    let mut params = SessionParams::new([0.5, 0.9, 0.99]);
    params.max_contacts = 50;
    let mut session = TapperSession::new(Arc::new(model), Box::new(policy), params)?;

    // 3. The robot's own control loop.
    let grid = space.location();
    let mut path = Vec::new();
    loop {
        let contact = robot.tap()?;
        let step = session.observe(contact.as_ref())?;
        path.push(grid.axes()[0].class_of(robot.position().as_mm()[0]));
        for d in &step.decisions {
            println!(
                "theta_id {}: rod {} after {} taps (true rod {})",
                d.threshold,
                space.identity().labels[d.identity],
                d.contacts,
                space.identity().labels[3]
            );
        }
        if step.done {
            break;
        }
        if let Some(requested) = &step.next_move {
            let before = robot.position();
            let mut target = before;
            for (a, axis) in grid.axes().iter().enumerate() {
                target.as_mm_mut()[a] += requested.deltas()[a] as f64 * axis.step;
            }
            let target = robot.workspace().clamp(&target)?;
            let reached = robot.move_to(&target)?;
            session.moved(&executed_move(grid, &before, &reached))?;
        }
    }
    println!("sensor location class per tap: {path:?}");
    Ok(())
}
