//! Preparation of the exploration experiment: the dataset, the measurement model,
//! the held-out predictor, per-action accuracy, and the replayed environment.

use std::path::{Path, PathBuf};

use abp_core::ClassSpace;
use abp_data::Dataset;
use abp_loop::{ActionEnvironment, ActionModel, ActionModelKind, Evidence, LoopError};
use abp_policy::ContactPredictor;
use rand::RngExt;
use rand_pcg::Pcg64Mcg;

use super::session::{Adaptation, SessionPredictor, adapt, halves};
use super::{ExploreConfig, ExploreSplit};
use crate::source::DatasetSource;
use crate::{ExperimentError, Result};

pub(super) const OBJECT_KEY: u64 = 0x4F42_4A45_4354;
pub(super) const ENV_KEY: u64 = 0x454E_5649_524F;
pub(super) const POLICY_KEY: u64 = 0x504F_4C49_4359;
pub(super) const CALIB_KEY: u64 = 0x4341_4C49_4221;

/// Single-contact accuracy of one action: cross-validated on the training split and on the test split.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerAction {
    /// The action's value on its axis.
    pub value: f64,
    /// Fraction of training contacts whose held-out row's MAP is the true class.
    pub train_cv: f64,
    /// Fraction of test contacts whose row's MAP is the true class.
    pub test: f64,
}

/// Everything the trials share.
pub(super) struct Setup {
    pub(super) belief_space: ClassSpace,
    pub(super) axis_name: String,
    pub(super) axis_unit: String,
    pub(super) n_act: usize,
    pub(super) n_id: usize,
    /// Rows of the replayed split (the test split, or the second half of the training split).
    pub(super) test_rows: Vec<f64>,
    pub(super) by_pair: Vec<Vec<usize>>,
    pub(super) predictor: ContactPredictor,
    /// The predictor with each action's likelihood exponent fitted by log-loss on its held-out rows.
    pub(super) tempered: ContactPredictor,
    /// Those exponents, per action.
    pub(super) temperatures: Vec<f64>,
    pub(super) held_out: bool,
    pub(super) per_action: Vec<PerAction>,
    pub(super) best_fixed: usize,
    /// Candidates of the robust explorer: the config's value, else the rule on the training split.
    pub(super) candidates: usize,
    /// Whether `candidates` came from the rule (not the config).
    pub(super) candidates_by_rule: bool,
    /// The rule on rows held out in recording order (halves of each class's training contacts).
    pub(super) blocked_candidates: usize,
    pub(super) initial: Vec<usize>,
    pub(super) max_contacts: u32,
    /// The session predictor (`split: Session` only).
    pub(super) session: Option<SessionPredictor>,
}

pub(super) fn invalid(field: &'static str, reason: impl Into<String>) -> ExperimentError {
    ExperimentError::InvalidConfig {
        field,
        reason: reason.into(),
    }
}

/// The folder of `source`: a shipped dataset folder `datasets/<name>` when it
/// exists, else an embedded recipe built into `datasets/build/<name>`.
pub(super) fn dataset_dir(source: &DatasetSource, datasets_root: &Path) -> Result<PathBuf> {
    match source {
        DatasetSource::Builtin(name) => {
            let shipped = datasets_root.join(name);
            if shipped.join(abp_data::MANIFEST_FILE).exists() {
                Ok(shipped)
            } else {
                crate::resolve_dataset(source, datasets_root)
            }
        }
        DatasetSource::Dir(d) => Ok(d.clone()),
    }
}

pub(super) fn argmax(row: &[f64]) -> usize {
    (0..row.len())
        .max_by(|&a, &b| row[a].total_cmp(&row[b]).then(b.cmp(&a)))
        .unwrap_or(0)
}

pub(super) fn prepare(config: &ExploreConfig, dir: &Path) -> Result<Setup> {
    config.model.check()?;
    let dataset = Dataset::read(dir)?;
    let space = dataset.space.clone();
    let (dataset, adaptation) = match config.split {
        ExploreSplit::Shipped => (dataset, None),
        ExploreSplit::TrainHalves => (train_halves(&space, &dataset)?, None),
        ExploreSplit::Session => {
            let [adaptation, evaluation] = halves(&space, &dataset.test)?;
            let evaluated = Dataset::new(dataset.manifest.clone(), dataset.train, evaluation)?;
            (evaluated, Some(adaptation))
        }
    };
    let axis = abp_loop::action_axis(&space)?.clone();
    crate::prepare::require_test_classes(&dataset, dir)?;
    if config.theta.is_empty() {
        return Err(invalid("theta", "must not be empty"));
    }
    if let Some(v) = config
        .theta
        .iter()
        .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
    {
        return Err(invalid("theta", format!("{v} is outside [0, 1]")));
    }
    if config.policies.is_empty() {
        return Err(invalid("policies", "must not be empty"));
    }
    for (k, p) in config.policies.iter().enumerate() {
        if config.policies[..k].contains(p) {
            return Err(invalid("policies", format!("names {} twice", p.name())));
        }
    }
    if let Some(p) = config.policies.iter().find(|p| p.is_session())
        && config.split != ExploreSplit::Session
    {
        return Err(invalid(
            "policies",
            format!(
                "{} needs split: Session (its predictor is learnt from the session's adaptation half)",
                p.name()
            ),
        ));
    }
    if config.trials == 0 {
        return Err(invalid("trials", "must be at least 1"));
    }
    let (n_act, n_id) = (space.n_loc(), space.n_id());
    let mut initial = Vec::with_capacity(config.initial.len());
    for &v in &config.initial {
        let class = axis
            .class_of(v)
            .filter(|&c| (axis.value(c) - v).abs() <= 1e-6 * axis.step)
            .ok_or_else(|| {
                invalid(
                    "initial",
                    format!(
                        "{v} {} is not one of the values of axis `{}` ({} to {} every {})",
                        axis.unit,
                        axis.name,
                        axis.value(0),
                        axis.value(n_act - 1),
                        axis.step
                    ),
                )
            })?;
        if initial.contains(&class) {
            return Err(invalid("initial", format!("names {v} {} twice", axis.unit)));
        }
        initial.push(class);
    }
    let max_contacts = config.max_contacts.unwrap_or(n_act as u32);
    if max_contacts == 0 || (max_contacts as usize) < initial.len() {
        return Err(invalid(
            "max_contacts",
            format!(
                "{max_contacts} must be at least 1 and at least the initial exploration ({})",
                initial.len()
            ),
        ));
    }
    let model = ActionModel::train(
        &space,
        &dataset.train,
        &config.model,
        ActionModelKind::PerOrientation,
    )?;
    // Held-out rows of the training split (never the test split): the predictor is the
    // one the online action sessions build; its rows also give each action's held-out
    // single-contact accuracy.
    let predictor = abp_loop::action_predictor(&model, &dataset.train)?;
    let temperatures = abp_policy::fit_temperatures(&predictor)?;
    let tempered = predictor.tempered(&temperatures)?;
    let (rows, held_out) = abp_loop::training_rows(model.histograms(), &dataset.train)?;
    let mut train_hits = vec![(0usize, 0usize); n_act];
    for (t, &c) in dataset.train.classes().iter().enumerate() {
        let (a, i) = (space.loc_of(c), space.id_of(c));
        let row = &rows.row(t)[a * n_id..(a + 1) * n_id];
        train_hits[a].1 += 1;
        train_hits[a].0 += usize::from(argmax(row) == i);
    }
    // The same rule on rows held out in recording order (each half of every class's
    // training contacts scored by a model of the other half): a cross-validation
    // that sees drift inside the training session, where the interleaved folds do not.
    let blocked_hits = blocked_hits(&space, &dataset, &config.model)?;
    let blocked_candidates = match config.robust_candidates {
        Some(k) => k.clamp(1, n_act),
        None => abp_policy::plausibly_best_count(&blocked_hits)?,
    };
    let (candidates, candidates_by_rule) = match config.robust_candidates {
        Some(0) => return Err(invalid("robust_candidates", "must be at least 1")),
        Some(k) => (k.min(n_act), false),
        None => (abp_policy::plausibly_best_count(&train_hits)?, true),
    };
    let test = model.object_rows(&dataset.test)?;
    let mut by_pair = vec![Vec::new(); n_act * n_id];
    let mut test_hits = vec![(0usize, 0usize); n_act];
    for (t, &c) in dataset.test.classes().iter().enumerate() {
        let (a, i) = (space.loc_of(c), space.id_of(c));
        by_pair[a * n_id + i].push(t);
        test_hits[a].1 += 1;
        test_hits[a].0 += usize::from(argmax(test.row(t)) == i);
    }
    let session = match &adaptation {
        Some(set) => {
            let by_class = set.indices_by_class(&space);
            let missing: Vec<usize> = (0..by_class.len())
                .filter(|&c| by_class[c].is_empty())
                .collect();
            if let Some(&first) = missing.first() {
                return Err(ExperimentError::MissingClasses {
                    dataset: dir.to_path_buf(),
                    split: "test (adaptation half)",
                    count: missing.len(),
                    example: dataset.describe_class(abp_core::JointClass(first)),
                });
            }
            Some(adapt(
                config,
                &Adaptation {
                    space: &space,
                    model: &model,
                    set,
                    train: &dataset.train,
                    train_rows: &rows,
                    initial: &initial,
                    max_contacts,
                },
            )?)
        }
        None => None,
    };
    let frac = |(h, n): (usize, usize)| if n == 0 { 0.0 } else { h as f64 / n as f64 };
    let per_action: Vec<PerAction> = (0..n_act)
        .map(|a| PerAction {
            value: axis.value(a),
            train_cv: frac(train_hits[a]),
            test: frac(test_hits[a]),
        })
        .collect();
    let best_fixed = (0..n_act)
        .max_by(|&a, &b| {
            per_action[a]
                .train_cv
                .total_cmp(&per_action[b].train_cv)
                .then(b.cmp(&a))
        })
        .unwrap_or(0);
    Ok(Setup {
        candidates,
        candidates_by_rule,
        blocked_candidates,
        belief_space: model.belief_space().clone(),
        axis_name: axis.name.clone(),
        axis_unit: axis.unit.clone(),
        n_act,
        n_id,
        test_rows: test.into_vec(),
        by_pair,
        predictor,
        tempered,
        temperatures,
        held_out,
        per_action,
        best_fixed,
        initial,
        max_contacts,
        session,
    })
}

/// Per action, (correct, contacts) of the training contacts scored by a model
/// trained on the other half of their class's training contacts (halves in
/// recorded order, as [`train_halves`]).
fn blocked_hits(
    space: &ClassSpace,
    dataset: &Dataset,
    params: &abp_model::HistogramParams,
) -> Result<Vec<(usize, usize)>> {
    let (n_act, n_id) = (space.n_loc(), space.n_id());
    let halves = train_halves(space, dataset)?;
    let mut hits = vec![(0usize, 0usize); n_act];
    for (fit, score) in [(&halves.train, &halves.test), (&halves.test, &halves.train)] {
        if fit.indices_by_class(space).iter().any(Vec::is_empty) {
            continue;
        }
        let model = ActionModel::train(space, fit, params, ActionModelKind::PerOrientation)?;
        let rows = model.object_rows(score)?;
        for (t, &c) in score.classes().iter().enumerate() {
            let (a, i) = (space.loc_of(c), space.id_of(c));
            hits[a].1 += 1;
            hits[a].0 += usize::from(argmax(&rows.row(t)[..n_id]) == i);
        }
    }
    Ok(hits)
}

/// The split check that never reads the test split: the first half of each
/// class's training contacts (in recorded order, `rank < n / 2`) is the
/// training split, the rest is replayed as the test split.
fn train_halves(space: &ClassSpace, dataset: &Dataset) -> Result<Dataset> {
    let [first, second] = halves(space, &dataset.train)?;
    Ok(Dataset::new(dataset.manifest.clone(), first, second)?)
}

/// The replayed test split: a contact at action `a` of the true class is a
/// uniformly drawn recorded test contact of (a, class).
pub(super) struct TestEnv<'a> {
    pub(super) setup: &'a Setup,
    pub(super) object: usize,
    pub(super) rng: Pcg64Mcg,
}

impl ActionEnvironment for TestEnv<'_> {
    fn n_actions(&self) -> usize {
        self.setup.n_act
    }

    fn contact_at(&mut self, action: usize) -> abp_loop::Result<Evidence<'_>> {
        let n_id = self.setup.n_id;
        let Some(list) = self.setup.by_pair.get(action * n_id + self.object) else {
            return Err(LoopError::UnknownAction {
                action,
                n_actions: self.setup.n_act,
            });
        };
        let t = list[self.rng.random_range(0..list.len())];
        Ok(Evidence::LogLikelihood(
            &self.setup.test_rows[t * n_id..(t + 1) * n_id],
        ))
    }
}
