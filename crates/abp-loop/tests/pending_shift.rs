//! `run_episode` fuses each executed move's shift [P000 Eq. 10] into the next
//! contact's update [P000 Eqs. 3-4]: it follows shift-then-update within
//! rounding, and a move it has not yet shifted in never outlives the call, on
//! success or on an error.

use abp_core::{ClassMove, ClassSpace, Identity, LocationAxis};
use abp_filter::{Belief, FilterError};
use abp_loop::{Decision, Environment, EpisodeScratch, Evidence, LoopError, Step, run_episode};
use abp_policy::Policy;
use rand::SeedableRng;

fn line() -> ClassSpace {
    ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, 5).unwrap()],
        Identity::labelled("rod", ["a", "b"]).unwrap(),
    )
    .unwrap()
}

/// Returns its rows in order (then fails), executes every move as asked.
struct Script {
    rows: Vec<Vec<f64>>,
    next: usize,
    at: usize,
}

impl Environment for Script {
    fn observe(&mut self) -> abp_loop::Result<Evidence<'_>> {
        let row = self.rows.get(self.next).ok_or(LoopError::InvalidParams {
            field: "script",
            reason: "out of rows".into(),
        })?;
        self.next += 1;
        Ok(Evidence::Likelihood(row))
    }
    fn execute(&mut self, requested: &ClassMove) -> abp_loop::Result<ClassMove> {
        self.at = (self.at as i64 + requested.deltas()[0]) as usize;
        Ok(*requested)
    }
    fn true_location(&self) -> usize {
        self.at
    }
}

/// Asks for +1, -2, +1, ... whatever the belief.
struct Zigzag(usize);

impl Policy for Zigzag {
    fn name(&self) -> &str {
        "zigzag"
    }
    fn decide(&mut self, _: &Belief, _: &mut dyn rand::Rng) -> abp_policy::Result<ClassMove> {
        self.0 += 1;
        Ok(ClassMove::new(&[if self.0 % 2 == 1 { 1 } else { -2 }]).unwrap())
    }
    fn reset(&mut self) {
        self.0 = 0;
    }
}

fn rows() -> Vec<Vec<f64>> {
    (0..6)
        .map(|t| {
            (0..10)
                .map(|n| 0.1 + ((n * 7 + t * 3) % 11) as f64 / 11.0)
                .collect()
        })
        .collect()
}

/// The belief of the unfused loop after `rows` with the zigzag's moves between them.
fn reference(rows: &[Vec<f64>]) -> Belief {
    let mut b = Belief::uniform(&line());
    let mut policy = Zigzag(0);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(0);
    for (t, row) in rows.iter().enumerate() {
        if t > 0 {
            b.shift(&policy.decide(&b, &mut rng).unwrap()).unwrap();
        }
        b.update_lik(row).unwrap();
    }
    b
}

fn close(a: &Belief, b: &Belief) -> bool {
    a.probs()
        .iter()
        .zip(b.probs())
        .all(|(x, y)| (x - y).abs() <= 1e-12 * y)
}

fn run(
    env: &mut Script,
    scratch: &mut EpisodeScratch,
    traj: &mut Vec<Step>,
) -> abp_loop::Result<()> {
    let mut decisions = [Decision::default()];
    run_episode(
        env,
        &mut Zigzag(0),
        scratch,
        &[0.999_999],
        6,
        &mut rand_pcg::Pcg64Mcg::seed_from_u64(0),
        &mut decisions,
        Some(traj),
    )
}

#[test]
fn the_fused_loop_follows_shift_then_update_and_ends_shifted_in() {
    let mut env = Script {
        rows: rows(),
        next: 0,
        at: 2,
    };
    let mut scratch = EpisodeScratch::new(Belief::uniform(&line()));
    let mut traj = Vec::new();
    run(&mut env, &mut scratch, &mut traj).unwrap();
    assert_eq!(traj.len(), 6);
    let want = reference(&rows());
    assert!(
        close(scratch.belief(), &want),
        "{:?} vs {:?}",
        scratch.belief(),
        want
    );
    assert!((scratch.belief().probs().iter().sum::<f64>() - 1.0).abs() < 1e-12);
    let mut id = vec![0.0; 2];
    want.identity_marginal_into(&mut id).unwrap();
    for (g, w) in scratch.identity_marginal().iter().zip(&id) {
        assert!((g - w).abs() < 1e-12);
    }
}

#[test]
fn an_error_after_a_move_leaves_the_belief_shifted_by_it() {
    // Out of rows at the fourth contact: three updates and the move after them.
    let mut env = Script {
        rows: rows()[..3].to_vec(),
        next: 0,
        at: 2,
    };
    let mut scratch = EpisodeScratch::new(Belief::uniform(&line()));
    let e = run(&mut env, &mut scratch, &mut Vec::new()).unwrap_err();
    assert!(
        matches!(
            e,
            LoopError::InvalidParams {
                field: "script",
                ..
            }
        ),
        "{e}"
    );
    let mut want = reference(&rows()[..3]);
    want.shift(&ClassMove::new(&[1]).unwrap()).unwrap();
    assert!(
        close(scratch.belief(), &want),
        "{:?} vs {:?}",
        scratch.belief(),
        want
    );
}

#[test]
fn a_degenerate_update_after_a_move_is_an_error_and_the_move_is_still_shifted_in() {
    // The second contact (after the first move) has a zero row.
    let mut script = rows()[..2].to_vec();
    script[1] = vec![0.0; 10];
    let mut env = Script {
        rows: script.clone(),
        next: 0,
        at: 2,
    };
    let mut scratch = EpisodeScratch::new(Belief::uniform(&line()));
    let e = run(&mut env, &mut scratch, &mut Vec::new()).unwrap_err();
    assert!(
        matches!(e, LoopError::Filter(FilterError::DegenerateBelief { total_mass }) if total_mass == 0.0),
        "{e}"
    );
    let mut want = reference(&script[..1]);
    want.shift(&ClassMove::new(&[1]).unwrap()).unwrap();
    assert!(
        close(scratch.belief(), &want),
        "{:?} vs {:?}",
        scratch.belief(),
        want
    );
    // The scratch serves the next episode as a fresh one.
    let mut env = Script {
        rows: rows(),
        next: 0,
        at: 2,
    };
    let mut traj = Vec::new();
    run(&mut env, &mut scratch, &mut traj).unwrap();
    assert!(close(scratch.belief(), &reference(&rows())));
}
