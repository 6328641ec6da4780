//! Property tests: a session's beliefs stay normalised and finite and it repeats the episode.

use std::sync::Arc;

use abp_core::{ClassMove, ClassSpace, ContactSet, Identity, JointClass, LocationAxis};
use abp_filter::Belief;
use abp_loop::{
    Decision, Environment, EpisodeScratch, Evidence, SessionParams, TapperSession, run_episode,
};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::{FixationNoiseParams, FixationWithNoise, Policy};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Whatever the evidence, a session's marginals stay normalised and finite,
    /// its decisions come in threshold order, and it repeats `run_episode`.
    #[test]
    fn session_steps_stay_normalised_and_repeat_the_episode(
        rows in proptest::collection::vec(proptest::collection::vec(-30.0f64..0.0, 8), 1..20),
        seed in 0u64..1000,
    ) {
        let space = ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, 4).unwrap()],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        ).unwrap();
        let train = ContactSet::new(1, 1, (0..8).map(f64::from).collect(), (0..8).map(JointClass).collect()).unwrap();
        let model = Arc::new(HistogramModel::train(&space, &train, &HistogramParams::default().check().unwrap()).unwrap());
        let mut params = SessionParams::new([0.6, 0.8, 0.95]);
        params.max_contacts = rows.len() as u32;
        params.seed = seed;
        let policy = || -> Box<dyn Policy> {
            Box::new(FixationWithNoise::new(space.location(), &FixationNoiseParams::new([1.0], 0.3, [1.0])).unwrap())
        };

        /// Replays `rows` in order; moves clamp to the grid.
        struct Scripted<'r> { rows: &'r [Vec<f64>], next: usize, at: i64 }
        impl Environment for Scripted<'_> {
            fn observe(&mut self) -> abp_loop::Result<Evidence<'_>> {
                self.next += 1;
                Ok(Evidence::LogLikelihood(&self.rows[self.next - 1]))
            }
            fn execute(&mut self, requested: &ClassMove) -> abp_loop::Result<ClassMove> {
                let to = (self.at + requested.deltas()[0]).clamp(0, 3);
                let executed = ClassMove::new(&[to - self.at])?;
                self.at = to;
                Ok(executed)
            }
            fn true_location(&self) -> usize { self.at as usize }
        }

        let mut env = Scripted { rows: &rows, next: 0, at: 0 };
        let mut scratch = EpisodeScratch::new(Belief::uniform(&space));
        let mut expected = [Decision::default(); 3];
        run_episode(&mut env, policy().as_mut(), &mut scratch, &params.thresholds, params.max_contacts, &mut params.policy_rng(), &mut expected, None).unwrap();

        let mut session = TapperSession::new(model, policy(), params).unwrap();
        let mut at = 0i64;
        let mut got = Vec::new();
        for row in &rows {
            let step = session.observe_log_likelihood(row).unwrap();
            for m in [&step.identity_marginal, &step.location_marginal] {
                prop_assert!(m.iter().all(|p| p.is_finite() && *p >= 0.0));
                prop_assert!((m.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            }
            got.extend(step.decisions.iter().copied());
            if step.done { break; }
            if let Some(requested) = &step.next_move {
                let to = (at + requested.deltas()[0]).clamp(0, 3);
                session.moved(&ClassMove::new(&[to - at]).unwrap()).unwrap();
                at = to;
            }
        }
        prop_assert_eq!(got.len(), 3);
        prop_assert!(got.windows(2).all(|w| w[0].threshold <= w[1].threshold && w[0].contacts <= w[1].contacts));
        for (g, e) in got.iter().zip(&expected) {
            prop_assert_eq!((g.contacts, g.identity, g.location, g.capped), (e.contacts, e.identity, Some(e.location), e.capped));
        }
    }
}
