//! Session adaptation (`split: Session`, issue 12, session 8; an option): the
//! information-gain predictor learnt from the test session's own contacts,
//! without labels.
//!
//! The test split's recordings of each (action, class) are divided in recorded
//! order: the first half is the **adaptation** half, the second the
//! **evaluation** half that every policy replays. Adaptation trials replay the
//! adaptation half with the shipped `intrinsic` policy (random exploration
//! without repeats) up to the experiment's highest threshold; the contacts of a
//! trial that reached it are labelled with the trial's decision (never the true
//! class, which only counts the pseudo-label errors reported). Each distinct
//! (recording, label) gives one predictor row, the recording's likelihood row
//! under the trained model: the same [`ContactPredictor`] type as the held-out
//! training rows, only the source of the rows changes. A pair (action, class)
//! that no labelled contact reached keeps its held-out training rows.

use std::collections::HashSet;

use abp_core::{ClassSpace, ContactSet, stream_rng};
use abp_filter::Belief;
use abp_loop::{
    ActionDecision, ActionEnvironment, ActionModel, ActionScratch, EpisodeLimits, Evidence,
    LoopError, run_action_episode,
};
use abp_model::LikelihoodMatrix;
use abp_policy::{ContactPredictor, IntrinsicMotivation, IntrinsicParams};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;

use super::ExploreConfig;
use super::setup::{ENV_KEY, OBJECT_KEY, POLICY_KEY, argmax, invalid};
use crate::Result;

/// Stream key of the adaptation trials ("ADAPT!").
const ADAPT_KEY: u64 = 0x4144_4150_5421;

/// What the adaptation phase did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SessionSummary {
    /// Adaptation trials run.
    pub trials: usize,
    /// Trials that reached the highest threshold (their contacts are labelled).
    pub labelled: usize,
    /// Labelled trials whose decision was not the true class (the
    /// pseudo-label error; the true class is used for this count only).
    pub mislabelled: usize,
    /// Predictor rows: distinct (recording, label) pairs.
    pub rows: usize,
    /// Recordings of the adaptation half.
    pub recordings: usize,
    /// (action, class) pairs without a labelled contact (held-out training rows kept).
    pub fallback_pairs: usize,
    /// `InfoGainSessionRobust`'s `k`: the rule on the labelled rows, or the config's value.
    pub candidates: usize,
}

/// The session predictor and how it was made.
pub(super) struct SessionPredictor {
    pub(super) predictor: ContactPredictor,
    pub(super) summary: SessionSummary,
}

/// Each class's contacts of `set` in two halves in recorded order (`rank < n / 2` first).
pub(super) fn halves(space: &ClassSpace, set: &ContactSet) -> Result<[ContactSet; 2]> {
    let mut out = [0, 1].map(|_| ContactSet::empty(set.samples(), set.channels()));
    let mut half = vec![0usize; set.len()];
    for list in set.indices_by_class(space) {
        for (rank, &t) in list.iter().enumerate() {
            half[t] = usize::from(2 * rank >= list.len());
        }
    }
    for (t, (contact, class)) in set.iter().enumerate() {
        out[half[t]].push(contact, class)?;
    }
    Ok(out)
}

/// The adaptation half replayed; remembers which recordings it served.
struct AdaptEnv<'a> {
    rows: &'a LikelihoodMatrix,
    by_pair: &'a [Vec<usize>],
    n_act: usize,
    n_id: usize,
    object: usize,
    rng: Pcg64Mcg,
    served: Vec<usize>,
}

impl ActionEnvironment for AdaptEnv<'_> {
    fn n_actions(&self) -> usize {
        self.n_act
    }

    fn contact_at(&mut self, action: usize) -> abp_loop::Result<Evidence<'_>> {
        let list = self
            .by_pair
            .get(action * self.n_id + self.object)
            .filter(|l| !l.is_empty())
            .ok_or(LoopError::UnknownAction {
                action,
                n_actions: self.n_act,
            })?;
        let t = list[self.rng.random_range(0..list.len())];
        self.served.push(t);
        Ok(Evidence::LogLikelihood(self.rows.row(t)))
    }
}

/// What the adaptation needs besides the config.
pub(super) struct Adaptation<'a> {
    pub(super) space: &'a ClassSpace,
    pub(super) model: &'a ActionModel,
    /// The adaptation half of the test split.
    pub(super) set: &'a ContactSet,
    /// The training split and its held-out rows (`n_act * n_id` per contact), for pairs no labelled contact reached.
    pub(super) train: &'a ContactSet,
    pub(super) train_rows: &'a LikelihoodMatrix,
    pub(super) initial: &'a [usize],
    pub(super) max_contacts: u32,
}

/// Runs the adaptation trials and builds the session predictor.
pub(super) fn adapt(config: &ExploreConfig, a: &Adaptation<'_>) -> Result<SessionPredictor> {
    let (n_act, n_id) = (a.space.n_loc(), a.space.n_id());
    let trials = match config.adaptation_trials {
        Some(0) => return Err(invalid("adaptation_trials", "must be at least 1")),
        Some(k) => k,
        // The rule: as many trials as the adaptation half holds recordings.
        None => a.set.len(),
    };
    let top = config.theta.iter().copied().fold(0.0, f64::max);
    let rows = a.model.object_rows(a.set)?;
    let mut by_pair = vec![Vec::new(); n_act * n_id];
    let action_of: Vec<usize> = a.set.classes().iter().map(|&c| a.space.loc_of(c)).collect();
    for (t, &c) in a.set.classes().iter().enumerate() {
        by_pair[a.space.loc_of(c) * n_id + a.space.id_of(c)].push(t);
    }
    let mut policy =
        IntrinsicMotivation::new(n_act, &IntrinsicParams::new(a.initial.to_vec(), top))?;
    let mut objects = stream_rng(config.seed, &[ADAPT_KEY, OBJECT_KEY]);
    let mut rng = stream_rng(config.seed, &[ADAPT_KEY, POLICY_KEY]);
    let mut env = AdaptEnv {
        rows: &rows,
        by_pair: &by_pair,
        n_act,
        n_id,
        object: 0,
        rng: stream_rng(config.seed, &[ADAPT_KEY, ENV_KEY]),
        served: Vec::new(),
    };
    let limits = EpisodeLimits {
        min_contacts: a.initial.len().max(1) as u32,
        max_contacts: a.max_contacts,
    };
    let mut scratch = ActionScratch::new(Belief::uniform(a.model.belief_space()));
    let mut decision = [ActionDecision::default()];
    let (mut labelled, mut mislabelled) = (0, 0);
    // Distinct (recording, label) pairs in the order first labelled.
    let mut seen = HashSet::new();
    let mut labels: Vec<(usize, usize)> = Vec::new();
    for _ in 0..trials {
        env.object = objects.random_range(0..n_id);
        env.served.clear();
        run_action_episode(
            &mut env,
            &mut policy,
            &mut scratch,
            &[top],
            limits,
            &mut rng,
            &mut decision,
        )?;
        let d = decision[0];
        if d.capped {
            continue;
        }
        labelled += 1;
        mislabelled += usize::from(d.object != env.object);
        for &t in &env.served {
            if seen.insert((t, d.object)) {
                labels.push((t, d.object));
            }
        }
    }
    let mut builder = ContactPredictor::builder(n_act, n_id)?;
    let mut filled = vec![false; n_act * n_id];
    let mut hits = vec![(0usize, 0usize); n_act];
    for &(t, label) in &labels {
        let (act, row) = (action_of[t], rows.row(t));
        builder.push_log_row(act, label, row)?;
        filled[act * n_id + label] = true;
        hits[act].1 += 1;
        hits[act].0 += usize::from(argmax(row) == label);
    }
    let fallback_pairs = filled.iter().filter(|f| !**f).count();
    for (t, &c) in a.train.classes().iter().enumerate() {
        let (act, i) = (a.space.loc_of(c), a.space.id_of(c));
        if !filled[act * n_id + i] {
            let row = &a.train_rows.row(t)[act * n_id..(act + 1) * n_id];
            builder.push_log_row(act, i, row)?;
        }
    }
    let candidates = match config.robust_candidates {
        Some(k) => k.clamp(1, n_act),
        None => abp_policy::plausibly_best_count(&hits)?,
    };
    Ok(SessionPredictor {
        predictor: builder.build()?,
        summary: SessionSummary {
            trials,
            labelled,
            mislabelled,
            rows: labels.len(),
            recordings: a.set.len(),
            fallback_pairs,
            candidates,
        },
    })
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use abp_data::Dataset;

    use super::super::setup::{Setup, prepare};
    use super::super::{ExploreConfig, ExplorePolicy, ExploreSplit};
    use super::*;
    use crate::ExperimentError;

    fn palpation() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/palpation-phantom-2")
    }

    fn session_config() -> ExploreConfig {
        ExploreConfig {
            trials: 50,
            calibration_trials: 0,
            theta: vec![0.5, 0.999],
            policies: vec![ExplorePolicy::Random, ExplorePolicy::InfoGainSessionRobust],
            split: ExploreSplit::Session,
            adaptation_trials: Some(60),
            ..ExploreConfig::palpation().unwrap()
        }
    }

    #[test]
    fn halves_keep_recorded_order_and_split_every_class() {
        let d = Dataset::read(&palpation()).unwrap();
        let [first, second] = halves(&d.space, &d.test).unwrap();
        assert_eq!(first.len() + second.len(), d.test.len());
        let (all, a, b) = (
            d.test.indices_by_class(&d.space),
            first.indices_by_class(&d.space),
            second.indices_by_class(&d.space),
        );
        for c in 0..all.len() {
            let n = all[c].len();
            assert_eq!((a[c].len(), b[c].len()), (n / 2, n - n / 2), "class {c}");
            // The first half is the first recordings of the class, in order.
            for (k, &t) in a[c].iter().enumerate() {
                assert_eq!(first.contact(t), d.test.contact(all[c][k]));
            }
        }
    }

    #[test]
    fn the_session_split_replays_the_evaluation_half_and_labels_by_decision() {
        let d = Dataset::read(&palpation()).unwrap();
        let s = prepare(&session_config(), &palpation()).unwrap();
        let per_class = d.test.indices_by_class(&d.space);
        // Every policy replays only the second half of each class's test recordings.
        for (a, list) in s.by_pair.iter().enumerate() {
            let n = per_class[a].len();
            assert_eq!(list.len(), n - n / 2);
        }
        let sum = s.session.as_ref().unwrap().summary;
        assert_eq!(sum.trials, 60);
        assert_eq!(sum.recordings, d.test.len() - s.test_rows.len() / s.n_id);
        assert!(sum.labelled <= sum.trials && sum.mislabelled <= sum.labelled);
        assert!(sum.rows > 0 && sum.rows <= sum.recordings * s.n_id);
        assert!((1..=s.n_act).contains(&sum.candidates));
        // The same run seed gives the same predictor, another seed another one.
        let again = prepare(&session_config(), &palpation()).unwrap();
        let other = ExploreConfig {
            seed: 2,
            ..session_config()
        };
        let other = prepare(&other, &palpation()).unwrap();
        let p = |s: &Setup| s.session.as_ref().unwrap().predictor.clone();
        assert_eq!(p(&s), p(&again));
        assert_ne!(p(&s), p(&other));
        // No other split builds a session predictor.
        let shipped = ExploreConfig {
            split: ExploreSplit::Shipped,
            policies: vec![ExplorePolicy::Random],
            ..session_config()
        };
        assert!(prepare(&shipped, &palpation()).unwrap().session.is_none());
    }

    #[test]
    fn the_default_rule_runs_one_trial_per_adaptation_recording() {
        let c = ExploreConfig {
            adaptation_trials: None,
            ..session_config()
        };
        let s = prepare(&c, &palpation()).unwrap();
        let sum = s.session.unwrap().summary;
        assert_eq!(sum.trials, sum.recordings);
    }

    #[test]
    fn session_policies_need_the_session_split_and_trials() {
        let field = |c: ExploreConfig| match prepare(&c, &palpation()) {
            Err(ExperimentError::InvalidConfig { field, .. }) => field,
            other => panic!("expected a config error, got {:?}", other.map(|_| ())),
        };
        for split in [ExploreSplit::Shipped, ExploreSplit::TrainHalves] {
            let c = ExploreConfig {
                split,
                ..session_config()
            };
            assert_eq!(field(c), "policies");
        }
        let c = ExploreConfig {
            adaptation_trials: Some(0),
            ..session_config()
        };
        assert_eq!(field(c), "adaptation_trials");
    }
}
