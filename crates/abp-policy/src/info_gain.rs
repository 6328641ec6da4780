//! Expected one-contact-ahead information gain (beyond papers 000-002, in the
//! spirit of paper 000 Sec. II's 'Bayesian exploration'): parameters, the
//! objective, and the pruned expectation shared by the action and move policies.

use abp_core::Identity;
use serde::{Deserialize, Serialize};

use crate::fixation::check_unit_interval;
use crate::{ContactPredictor, PolicyError, Result};

/// What the information-gain policies minimise in expectation over the next contact.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Objective {
    /// Shannon entropy (nats) of the identity marginal,
    /// `H = -sum_i P(w_i) ln P(w_i)` ([P000 Eq. 6] marginal): minimising
    /// its expectation maximises the expected information gain. The default.
    #[default]
    Entropy,
    /// Bayes risk of the identity decision, `min_j sum_i P(w_i) e(i, j)` with
    /// `e` = [`Identity::error`] (`|value_i - value_j|` when the identity has
    /// values, e.g. rod diameters in mm, else the 0-1 loss, giving
    /// `1 - max_i P(w_i)`). Like the entropy it is concave in the belief.
    BayesRisk,
}

/// Parameters of the information-gain expectation; [`InfoGainParams::check`] validates them.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `objective` | `Entropy` | quantity minimised in expectation: identity entropy or Bayes risk | `Entropy`, `BayesRisk` |
/// | `max_hypotheses` | `16` | at most this many hypothesis classes `c` (largest belief first) enter the expectation | `>= 1` |
/// | `mass_fraction` | `0.99` | stop adding hypotheses once they hold this fraction of the belief | `(0, 1]` |
///
/// **Pruning approximation.** The exact expectation sums over every class
/// `c` with belief. Here hypotheses are taken in decreasing belief order
/// (ties by index) until either `max_hypotheses` are taken or the taken mass
/// reaches `mass_fraction`; classes with zero belief are never taken; the
/// taken weights are renormalised to sum to 1 (the left-out mass is assumed
/// to behave like the kept hypotheses on average). The posterior of each
/// predicted row is still computed over **all** belief classes. With
/// `max_hypotheses >= N` and `mass_fraction = 1` the expectation is exact
/// (for the given rows).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InfoGainParams {
    /// Quantity minimised in expectation.
    #[serde(default)]
    pub objective: Objective,
    /// Most hypothesis classes in the expectation.
    #[serde(default = "default_max_hypotheses")]
    pub max_hypotheses: usize,
    /// Belief mass after which no more hypotheses are added.
    #[serde(default = "default_mass_fraction")]
    pub mass_fraction: f64,
}

fn default_max_hypotheses() -> usize {
    16
}

fn default_mass_fraction() -> f64 {
    0.99
}

impl Default for InfoGainParams {
    fn default() -> Self {
        Self {
            objective: Objective::default(),
            max_hypotheses: default_max_hypotheses(),
            mass_fraction: default_mass_fraction(),
        }
    }
}

impl InfoGainParams {
    /// The exact expectation (no pruning) with objective `objective`.
    pub fn exact(objective: Objective) -> Self {
        Self {
            objective,
            max_hypotheses: usize::MAX,
            mass_fraction: 1.0,
        }
    }

    /// Checks the parameters.
    ///
    /// Errors: `max_hypotheses == 0` ([`PolicyError::InvalidCount`]) or
    /// `mass_fraction` not in `(0, 1]` ([`PolicyError::InvalidParameter`]).
    pub fn check(&self) -> Result<ValidInfoGain> {
        if self.max_hypotheses == 0 {
            return Err(PolicyError::InvalidCount {
                name: "max_hypotheses",
                value: 0,
                range: ">= 1",
            });
        }
        check_unit_interval("mass_fraction", self.mass_fraction)?;
        if self.mass_fraction == 0.0 {
            return Err(PolicyError::InvalidParameter {
                name: "mass_fraction",
                value: 0.0,
                range: "in (0, 1]",
            });
        }
        Ok(ValidInfoGain {
            objective: self.objective,
            max_hypotheses: self.max_hypotheses,
            mass_fraction: self.mass_fraction,
        })
    }
}

/// Checked [`InfoGainParams`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidInfoGain {
    objective: Objective,
    max_hypotheses: usize,
    mass_fraction: f64,
}

impl ValidInfoGain {
    /// The objective.
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// Most hypothesis classes in the expectation.
    pub fn max_hypotheses(&self) -> usize {
        self.max_hypotheses
    }

    /// Belief mass after which no more hypotheses are added.
    pub fn mass_fraction(&self) -> f64 {
        self.mass_fraction
    }
}

/// The expectation engine with its scratch buffers (allocation-free after construction).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Scorer {
    valid: ValidInfoGain,
    n_id: usize,
    /// `e(i, j)` row-major for [`Objective::BayesRisk`], empty otherwise.
    loss: Vec<f64>,
    /// Hypothesis order buffer, one entry per belief class.
    order: Vec<u32>,
    /// Identity marginal buffer.
    marginal: Vec<f64>,
}

impl Scorer {
    /// An engine for beliefs of `n_classes` classes over `identity`.
    pub(crate) fn new(valid: ValidInfoGain, identity: &Identity, n_classes: usize) -> Self {
        let n_id = identity.len();
        let loss = match valid.objective {
            Objective::Entropy => Vec::new(),
            Objective::BayesRisk => (0..n_id * n_id)
                .map(|k| identity.error(k / n_id, k % n_id))
                .collect(),
        };
        Self {
            valid,
            n_id,
            loss,
            order: vec![0; n_classes],
            marginal: vec![0.0; n_id],
        }
    }

    /// The objective of the identity marginal of the (normalised) belief `probs`.
    pub(crate) fn current(&mut self, probs: &[f64]) -> f64 {
        self.marginal.fill(0.0);
        for row in probs.chunks_exact(self.n_id) {
            for (m, &p) in self.marginal.iter_mut().zip(row) {
                *m += p;
            }
        }
        let total: f64 = self.marginal.iter().sum();
        objective(&self.valid, &self.loss, &mut self.marginal, total)
    }

    /// The expected objective after one more contact at `action` from the
    /// (normalised) belief `probs`:
    /// `sum_c w_c * mean_k O(marginal(probs * row_{a,c,k}))` over the kept
    /// hypotheses `c` (weights `w_c` = belief, renormalised; see
    /// [`InfoGainParams`]). A predicted row whose posterior normaliser
    /// underflows counts as leaving the belief unchanged.
    ///
    /// `probs` has `predictor.n_classes()` entries and `action < predictor.n_actions()`.
    pub(crate) fn expected(
        &mut self,
        probs: &[f64],
        predictor: &ContactPredictor,
        action: usize,
    ) -> f64 {
        let n = probs.len();
        debug_assert_eq!(n, predictor.n_classes());
        let m = top_hypotheses(probs, self.valid.max_hypotheses, &mut self.order);
        let mut unchanged = None;
        let (mut kept, mut sum) = (0.0, 0.0);
        for h in 0..m {
            let c = self.order[h] as usize;
            let w = probs[c];
            if w <= 0.0 {
                break;
            }
            let rows = predictor.rows(action, c);
            let mut value = 0.0;
            for row in rows.chunks_exact(n) {
                let total = weigh_by_identity(probs, row, &mut self.marginal);
                value += if total >= f64::MIN_POSITIVE && total.is_finite() {
                    objective(&self.valid, &self.loss, &mut self.marginal, total)
                } else {
                    *unchanged.get_or_insert_with(|| self.current(probs))
                };
            }
            sum += w * value / (rows.len() / n) as f64;
            kept += w;
            if kept >= self.valid.mass_fraction {
                break;
            }
        }
        if kept > 0.0 {
            sum / kept
        } else {
            self.current(probs)
        }
    }
}

/// Writes the indices of the (at most) `max` largest entries of `probs` into
/// `order[..m]`, largest first, ties by lower index; returns `m = min(max, len)`.
/// `order` has `probs.len()` entries; no allocation.
fn top_hypotheses(probs: &[f64], max: usize, order: &mut [u32]) -> usize {
    let n = probs.len();
    let m = max.min(n);
    if m == n {
        for (i, o) in order.iter_mut().enumerate() {
            *o = i as u32;
        }
        order.sort_unstable_by(|a, b| {
            probs[*b as usize]
                .total_cmp(&probs[*a as usize])
                .then(a.cmp(b))
        });
        return m;
    }
    // One pass keeping a sorted top list: an entry enters only if strictly
    // larger than the current m-th, so among equal entries lower indices stay.
    let mut len = 0;
    for (i, &p) in probs.iter().enumerate() {
        if len == m && p <= probs[order[m - 1] as usize] {
            continue;
        }
        let mut at = len.min(m - 1);
        while at > 0 && probs[order[at - 1] as usize] < p {
            order[at] = order[at - 1];
            at -= 1;
        }
        order[at] = i as u32;
        len = (len + 1).min(m);
    }
    m
}

/// `marginal[i] = sum_l probs[l, i] * row[l, i]` (location-major, `N_id =
/// marginal.len()`); returns the sum of `marginal`. Monomorphised for small
/// `N_id`: the products are summed into a `W = 4 N_id`-wide accumulator
/// (element-wise, so it vectorises), folded per identity at the end.
fn weigh_by_identity(probs: &[f64], row: &[f64], marginal: &mut [f64]) -> f64 {
    match marginal.len() {
        1 => weigh_fixed::<1, 4>(probs, row, marginal),
        2 => weigh_fixed::<2, 8>(probs, row, marginal),
        3 => weigh_fixed::<3, 12>(probs, row, marginal),
        4 => weigh_fixed::<4, 16>(probs, row, marginal),
        5 => weigh_fixed::<5, 20>(probs, row, marginal),
        6 => weigh_fixed::<6, 24>(probs, row, marginal),
        7 => weigh_fixed::<7, 28>(probs, row, marginal),
        8 => weigh_fixed::<8, 32>(probs, row, marginal),
        n_id => {
            marginal.fill(0.0);
            for (p, r) in probs.chunks_exact(n_id).zip(row.chunks_exact(n_id)) {
                for i in 0..n_id {
                    marginal[i] += p[i] * r[i];
                }
            }
            marginal.iter().sum()
        }
    }
}

/// [`weigh_by_identity`] for `N` identities with a `W = 4 N` accumulator.
fn weigh_fixed<const N: usize, const W: usize>(
    probs: &[f64],
    row: &[f64],
    marginal: &mut [f64],
) -> f64 {
    debug_assert_eq!(W, 4 * N);
    let (p, p_tail) = probs.as_chunks::<W>();
    let (r, r_tail) = row.as_chunks::<W>();
    let mut acc = [0.0; W];
    for (pc, rc) in p.iter().zip(r) {
        for j in 0..W {
            acc[j] += pc[j] * rc[j];
        }
    }
    // The tail holds whole locations (lengths are multiples of N).
    for (j, (pv, rv)) in p_tail.iter().zip(r_tail).enumerate() {
        acc[j] += pv * rv;
    }
    let mut total = 0.0;
    for i in 0..N {
        marginal[i] = (acc[i] + acc[N + i]) + (acc[2 * N + i] + acc[3 * N + i]);
        total += marginal[i];
    }
    total
}

/// The objective of the identity distribution `marginal / total` (`marginal`
/// is normalised in place).
fn objective(valid: &ValidInfoGain, loss: &[f64], marginal: &mut [f64], total: f64) -> f64 {
    let inv = 1.0 / total;
    marginal.iter_mut().for_each(|m| *m *= inv);
    match valid.objective {
        Objective::Entropy => -marginal
            .iter()
            .filter(|&&p| p > 0.0)
            .map(|&p| p * p.ln())
            .sum::<f64>(),
        Objective::BayesRisk => {
            let n_id = marginal.len();
            (0..n_id)
                .map(|j| (0..n_id).map(|i| marginal[i] * loss[i * n_id + j]).sum())
                .fold(f64::INFINITY, f64::min)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(n: usize) -> Identity {
        Identity::labelled("w", (0..n).map(|i| format!("w{i}"))).unwrap()
    }

    #[test]
    fn params_are_checked_and_deserialized_strictly() {
        assert!(InfoGainParams::default().check().is_ok());
        assert!(InfoGainParams::exact(Objective::BayesRisk).check().is_ok());
        let p = InfoGainParams {
            max_hypotheses: 0,
            ..InfoGainParams::default()
        };
        assert!(matches!(
            p.check(),
            Err(PolicyError::InvalidCount {
                name: "max_hypotheses",
                ..
            })
        ));
        for f in [0.0, -0.5, 1.5, f64::NAN] {
            let p = InfoGainParams {
                mass_fraction: f,
                ..InfoGainParams::default()
            };
            assert!(matches!(
                p.check(),
                Err(PolicyError::InvalidParameter {
                    name: "mass_fraction",
                    ..
                })
            ));
        }
        let p: InfoGainParams = ron::from_str("(objective: BayesRisk)").unwrap();
        assert_eq!(p.objective, Objective::BayesRisk);
        assert_eq!(p.max_hypotheses, 16);
        assert_eq!(p.mass_fraction, 0.99);
        assert!(ron::from_str::<InfoGainParams>("(hypotheses: 3)").is_err());
    }

    #[test]
    fn objectives_closed_form() {
        let valid = InfoGainParams::exact(Objective::Entropy).check().unwrap();
        let mut s = Scorer::new(valid, &ids(2), 4);
        // Two locations x two identities; identity marginal (0.25, 0.75).
        let probs = [0.125, 0.375, 0.125, 0.375];
        let h = -(0.25f64 * 0.25f64.ln() + 0.75 * 0.75f64.ln());
        assert!((s.current(&probs) - h).abs() < 1e-15);
        let valid = InfoGainParams::exact(Objective::BayesRisk).check().unwrap();
        let mut s = Scorer::new(valid, &ids(2), 4);
        assert!((s.current(&probs) - 0.25).abs() < 1e-15);
        // With values the risk is min_j sum_i p_i |v_i - v_j|: values (4, 6, 8) mm,
        // p = (0.5, 0.2, 0.3): j = 0: 0.2*2 + 0.3*4 = 1.6; j = 1: 0.5*2 + 0.3*2 = 1.6;
        // j = 2: 0.5*4 + 0.2*2 = 2.4.
        let rods = Identity::new(
            "rod",
            Some("mm".into()),
            vec!["4".into(), "6".into(), "8".into()],
            Some(vec![4.0, 6.0, 8.0]),
        )
        .unwrap();
        let mut s = Scorer::new(valid, &rods, 3);
        assert!((s.current(&[0.5, 0.2, 0.3]) - 1.6).abs() < 1e-15);
    }

    #[test]
    fn expectation_closed_form_and_pruning() {
        // One action, two identity classes, one row each; prior (0.5, 0.5).
        // Row of class 0: likelihoods (1, 1/3) -> posterior (0.75, 0.25).
        // Row of class 1: likelihoods (1/3, 1) -> posterior (0.25, 0.75).
        let third = (1.0f64 / 3.0).ln();
        let p = ContactPredictor::from_log_rows(1, 2, 1, &[0.0, third, third, 0.0]).unwrap();
        let h = -(0.75f64 * 0.75f64.ln() + 0.25 * 0.25f64.ln());
        let valid = InfoGainParams::exact(Objective::Entropy).check().unwrap();
        let mut s = Scorer::new(valid, &ids(2), 2);
        assert!((s.expected(&[0.5, 0.5], &p, 0) - h).abs() < 1e-15);
        // Prior (0.9, 0.1): class 0's row -> (27/28, 1/28); class 1's -> (0.75, 0.25).
        let h0 = -(27.0f64 / 28.0 * (27.0f64 / 28.0).ln() + 1.0 / 28.0 * (1.0f64 / 28.0).ln());
        let want = 0.9 * h0 + 0.1 * h;
        assert!((s.expected(&[0.9, 0.1], &p, 0) - want).abs() < 1e-15);
        // One hypothesis only: the most probable class 0 alone.
        let valid = InfoGainParams {
            max_hypotheses: 1,
            ..InfoGainParams::exact(Objective::Entropy)
        }
        .check()
        .unwrap();
        let mut s = Scorer::new(valid, &ids(2), 2);
        assert!((s.expected(&[0.9, 0.1], &p, 0) - h0).abs() < 1e-15);
        // A mass fraction of 0.9 stops after class 0 too; 0.95 takes both.
        for (f, want) in [(0.9, h0), (0.95, want)] {
            let valid = InfoGainParams {
                mass_fraction: f,
                ..InfoGainParams::exact(Objective::Entropy)
            }
            .check()
            .unwrap();
            let mut s = Scorer::new(valid, &ids(2), 2);
            assert!((s.expected(&[0.9, 0.1], &p, 0) - want).abs() < 1e-15);
        }
    }

    #[test]
    fn top_hypotheses_match_a_full_sort() {
        let probs = [0.1, 0.3, 0.05, 0.3, 0.0, 0.2, 0.05];
        let mut order = [0u32; 7];
        let full: Vec<u32> = {
            top_hypotheses(&probs, 7, &mut order);
            order.to_vec()
        };
        assert_eq!(full, [1, 3, 5, 0, 2, 6, 4]);
        for m in 1..7 {
            let mut order = [0u32; 7];
            assert_eq!(top_hypotheses(&probs, m, &mut order), m);
            assert_eq!(&order[..m], &full[..m], "m = {m}");
        }
        let mut order = [0u32; 7];
        assert_eq!(top_hypotheses(&probs, usize::MAX, &mut order), 7);
        // Equal entries keep index order.
        let flat = [0.25; 4];
        let mut order = [0u32; 4];
        top_hypotheses(&flat, 2, &mut order);
        assert_eq!(&order[..2], &[0, 1]);
    }

    #[test]
    fn kernels_agree_for_every_identity_count() {
        for n_id in 1..=10 {
            let n = n_id * 7;
            let probs: Vec<f64> = (0..n).map(|k| ((k * 37) % 11) as f64 + 0.5).collect();
            let row: Vec<f64> = (0..n).map(|k| ((k * 13) % 7) as f64 * 0.1).collect();
            let mut got = vec![0.0; n_id];
            let total = weigh_by_identity(&probs, &row, &mut got);
            for i in 0..n_id {
                let want: f64 = (0..7)
                    .map(|l| probs[l * n_id + i] * row[l * n_id + i])
                    .sum();
                assert!((got[i] - want).abs() < 1e-12, "n_id {n_id}, i {i}");
            }
            assert!((total - got.iter().sum::<f64>()).abs() < 1e-12);
        }
    }

    #[test]
    fn an_underflowing_row_counts_as_no_change() {
        // Belief all on class 0; class 0's predicted row has likelihood 0 there.
        let p = ContactPredictor::from_log_rows(1, 2, 1, &[-800.0, 0.0, 0.0, 0.0]).unwrap();
        let valid = InfoGainParams::exact(Objective::Entropy).check().unwrap();
        let mut s = Scorer::new(valid, &ids(2), 2);
        let e = s.expected(&[1.0, 0.0], &p, 0);
        assert_eq!(e, 0.0);
        assert!(e.is_finite());
    }
}
