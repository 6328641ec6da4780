//! Environments and models the loop tests share.

use abp_core::{ClassSpace, ContactSet, Identity, JointClass, LocationAxis};
use abp_filter::Belief;
use abp_hw::CartesianTapper;
use abp_loop::{
    ActionDecision, ActionEnvironment, ActionModel, ActionModelKind, ActionScratch, EpisodeLimits,
    Evidence, SessionParams, TapperSession, run_action_episode,
};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::ActionPolicy;
use abp_sim::{Protocol, Recipe, SetObject, Simulator, TapperSim};

/// Always returns the same likelihood row: object 0 twice as likely as the others.
pub(crate) struct Biased {
    pub row: Vec<f64>,
}

impl ActionEnvironment for Biased {
    fn n_actions(&self) -> usize {
        4
    }
    fn contact_at(&mut self, _action: usize) -> abp_loop::Result<Evidence<'_>> {
        Ok(Evidence::Likelihood(&self.row))
    }
}

pub(crate) fn objects(n: usize) -> ClassSpace {
    let labels: Vec<String> = (0..n).map(|k| format!("o{k}")).collect();
    ClassSpace::identity_only(Identity::labelled("object", labels).unwrap()).unwrap()
}

pub(crate) fn rl_1d() -> (ClassSpace, TapperSim, HistogramModel) {
    let (space, sim, model, _) = rl_1d_with_train();
    (space, sim, model)
}

pub(crate) fn rl_1d_with_train() -> (ClassSpace, TapperSim, HistogramModel, ContactSet) {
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
    (space, sim, model, train)
}

/// Drives a session with the live simulator the way a robot's loop would:
/// tap, observe, execute the requested move, report it.
pub(crate) fn drive_session(
    session: &mut TapperSession,
    sim: &mut TapperSim,
    space: &ClassSpace,
) -> Vec<abp_loop::ThresholdDecision> {
    let grid = space.location();
    let mut decisions = Vec::new();
    loop {
        let contact = sim.tap().unwrap();
        let step = session.observe(contact.as_ref()).unwrap();
        decisions.extend(step.decisions.iter().copied());
        if step.done {
            return decisions;
        }
        if let Some(requested) = &step.next_move {
            let before = sim.position();
            let mut target = before;
            target.as_mm_mut()[0] += requested.deltas()[0] as f64 * grid.axes()[0].step;
            let target = sim.workspace().clamp(&target).unwrap();
            let reached = sim.move_to(&target).unwrap();
            let executed = abp_loop::executed_move(grid, &before, &reached);
            session.moved(&executed).unwrap();
        }
    }
}

/// An action-chosen environment whose object rows are drawn from a table per action.
pub(crate) struct Table {
    pub rows: Vec<Vec<f64>>,
    pub n_actions: usize,
}

impl ActionEnvironment for Table {
    fn n_actions(&self) -> usize {
        self.n_actions
    }
    fn contact_at(&mut self, action: usize) -> abp_loop::Result<Evidence<'_>> {
        Ok(Evidence::LogLikelihood(&self.rows[action]))
    }
}

/// `run_action_episode` over a [`Table`] of `rows` (one object row per action) with the
/// session's stream, limits and thresholds.
pub(crate) fn table_episode(
    model: &ActionModel,
    rows: Vec<Vec<f64>>,
    policy: &mut dyn ActionPolicy,
    params: &SessionParams,
    expected: &mut [ActionDecision],
) {
    let mut env = Table {
        n_actions: rows.len(),
        rows,
    };
    let mut scratch = ActionScratch::new(Belief::uniform(model.belief_space()));
    let limits = EpisodeLimits {
        min_contacts: params.min_contacts,
        max_contacts: params.max_contacts,
    };
    run_action_episode(
        &mut env,
        policy,
        &mut scratch,
        &params.thresholds,
        limits,
        &mut params.policy_rng(),
        expected,
    )
    .unwrap();
}

pub(crate) fn palpation_like() -> (ClassSpace, ActionModel) {
    let (space, model, _) = palpation_with_train();
    (space, model)
}

pub(crate) fn palpation_with_train() -> (ClassSpace, ActionModel, ContactSet) {
    // 3 actions x 2 objects, 2 samples x 1 channel; action 2 separates the objects best.
    let space = ClassSpace::new(
        vec![LocationAxis::new("action", "index", 0.0, 1.0, 3).unwrap()],
        Identity::labelled("nodule", ["none", "hard"]).unwrap(),
    )
    .unwrap();
    let mut values = Vec::new();
    let mut classes = Vec::new();
    for a in 0..3 {
        for i in 0..2 {
            for k in 0..4 {
                let v = (i * (a + 1)) as f64 + 0.1 * k as f64;
                values.extend([v, v + 0.05]);
                classes.push(JointClass(a * 2 + i));
            }
        }
    }
    let train = ContactSet::new(2, 1, values, classes).unwrap();
    let params = HistogramParams {
        bins: 6,
        ..HistogramParams::default()
    };
    let model =
        ActionModel::train(&space, &train, &params, ActionModelKind::PerOrientation).unwrap();
    (space, model, train)
}
