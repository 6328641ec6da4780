//! Property tests of the dispatched kernels: bit-identical to their
//! undispatched bodies (baseline x86-64 code), for any length (whole chunks
//! and tails), and within a relative 1e-12 of naive left-to-right loops (the
//! kernels reassociate their sums into many partial sums, so the last bits
//! differ from the naive order).

use proptest::prelude::*;

use crate::kernel::{self, Marginals};

/// Non-negative belief-like entries, some exactly zero, spanning many magnitudes.
fn entries(max_len: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(
        prop_oneof![Just(0.0), 1e-300f64..1e-200, 0.0f64..1.0, 1.0f64..1e6],
        0..max_len,
    )
}

/// Left-to-right sum: the reference the reassociated kernels are compared with.
fn naive_sum(xs: &[f64]) -> f64 {
    xs.iter().sum()
}

/// `a` within a relative 1e-12 of `b` (entries are non-negative, so the sum
/// of their magnitudes is `b` itself).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

fn all_close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(&x, &y)| close(x, y))
}

fn bits(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

/// The bits of a weighing pass run from `prior` (`Some`: the total and the
/// output) and in place (`None`, the prior copied into the output first: the
/// total, the prior's sum and the output).
type FromPriorAndInPlace = ((u64, Vec<u64>), (u64, u64, Vec<u64>));

fn both_ways(
    prior: &[f64],
    pass: impl Fn(Option<&[f64]>, &mut [f64]) -> (f64, f64),
) -> FromPriorAndInPlace {
    let mut out = vec![0.0; prior.len()];
    let (total, _) = pass(Some(prior), &mut out);
    let from_prior = (total.to_bits(), bits(&out));
    out.copy_from_slice(prior);
    let (total, prior_total) = pass(None, &mut out);
    (
        from_prior,
        (total.to_bits(), prior_total.to_bits(), bits(&out)),
    )
}

proptest! {
    #[test]
    fn sum_and_scale_match_the_reference(xs in entries(200), factor in 1e-3f64..1e3) {
        prop_assert!(close(kernel::sum(&xs), naive_sum(&xs)), "{} vs {}", kernel::sum(&xs), naive_sum(&xs));
        prop_assert_eq!(kernel::sum(&xs).to_bits(), kernel::sum_body(&xs).to_bits());
        let (mut a, mut b) = (xs.clone(), xs.clone());
        kernel::scale(&mut a, factor);
        kernel::scale_body(&mut b, factor);
        prop_assert_eq!(bits(&a), bits(&b));
        prop_assert_eq!(bits(&a), bits(&xs.iter().map(|x| x * factor).collect::<Vec<_>>()));
    }

    #[test]
    fn weighing_matches_the_reference(pairs in prop::collection::vec((0.0f64..1.0, 0.0f32..2.0), 0..200)) {
        let prior: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let row: Vec<f32> = pairs.iter().map(|p| p.1).collect();
        let wide: Vec<f64> = row.iter().map(|&v| f64::from(v)).collect();
        let want: Vec<f64> = prior.iter().zip(&wide).map(|(p, l)| p * l).collect();
        let mut out = vec![0.0; prior.len()];
        let total = kernel::weigh_linear_f32(&prior, &row, &mut out);
        prop_assert_eq!(bits(&out), bits(&want));
        prop_assert!(close(total, naive_sum(&want)));
        let mut body = vec![0.0; prior.len()];
        kernel::weigh(&prior, &row, &mut body, f64::from);
        let t = kernel::sum_body(&body);
        prop_assert_eq!((t.to_bits(), bits(&body)), (total.to_bits(), bits(&out)));
        // In place (the prior in the output buffer, as after a shift), dispatched:
        // the same products and total, and the prior's sum as `sum` adds it.
        let in_place = (t.to_bits(), kernel::sum_body(&prior).to_bits(), bits(&body));
        let mut each = prior.clone();
        let (t_in, p_in) = kernel::weigh_linear_f32_in_place(&mut each, &row);
        prop_assert_eq!(&(t_in.to_bits(), p_in.to_bits(), bits(&each)), &in_place);
        let mut each = prior.clone();
        let (t_in, p_in) = kernel::weigh_sum_in_place(&mut each, &row, f64::from);
        prop_assert_eq!(&(t_in.to_bits(), p_in.to_bits(), bits(&each)), &in_place);
        // Every instruction set this CPU has, not only the one dispatch picks,
        // from the prior and in place.
        let expect = ((t.to_bits(), bits(&body)), in_place);
        let got = both_ways(&prior, |p, o| kernel::weigh_linear_f32_on(pulp::Scalar::new(), p, &row, o));
        prop_assert_eq!(&got, &expect);
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                let got = both_ways(&prior, |p, o| kernel::weigh_linear_f32_on(v3, p, &row, o));
                prop_assert_eq!(&got, &expect);
            }
            if let Some(v4) = pulp::x86::V4::try_new() {
                let got = both_ways(&prior, |p, o| kernel::weigh_linear_f32_on(v4, p, &row, o));
                prop_assert_eq!(&got, &expect);
            }
        }
        let total = kernel::weigh_linear(&prior, &wide, &mut out);
        prop_assert_eq!(bits(&out), bits(&want));
        prop_assert_eq!(total.to_bits(), t.to_bits());
    }

    #[test]
    fn log_weighing_and_range_match_their_bodies(pairs in prop::collection::vec((0.0f64..1.0, -800.0f64..0.0), 0..200)) {
        let prior: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let ll: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        let r = kernel::range_and_probe(&ll);
        let rb = kernel::range_and_probe_body(&ll);
        prop_assert_eq!((r.0.to_bits(), r.1.to_bits(), r.2.to_bits()), (rb.0.to_bits(), rb.1.to_bits(), rb.2.to_bits()));
        let (mut a, mut b) = (vec![0.0; ll.len()], vec![0.0; ll.len()]);
        let ta = kernel::weigh_log(&prior, &ll, 0.0, &mut a);
        kernel::weigh_log_body(&prior, &ll, 0.0, &mut b);
        let tb = kernel::sum_body(&b);
        prop_assert_eq!((ta.to_bits(), bits(&a)), (tb.to_bits(), bits(&b)));
    }

    #[test]
    fn fused_marginals_match_naive_loops(n_loc in 1usize..40, n_id in 1usize..12, seed in entries(480), factor in 1e-3f64..1e3) {
        let n = n_loc * n_id;
        let xs: Vec<f64> = (0..n).map(|k| seed.get(k).copied().unwrap_or(0.25)).collect();
        let scaled: Vec<f64> = xs.iter().map(|x| x * factor).collect();
        // Naive: location sums over i ascending, identity sums over l ascending, both from 0.
        let mut loc = vec![0.0; n_loc];
        let mut id = vec![0.0; n_id];
        for l in 0..n_loc {
            for i in 0..n_id {
                loc[l] += scaled[l * n_id + i];
                id[i] += scaled[l * n_id + i];
            }
        }
        let mut got = xs.clone();
        let mut m = Marginals::new(n_loc, n_id);
        kernel::scale_with_marginals(&mut got, factor, &mut m);
        prop_assert_eq!(bits(&got), bits(&scaled));
        // The location sums keep the naive order; the identity sums are reassociated.
        prop_assert_eq!(bits(&m.location), bits(&loc));
        prop_assert!(all_close(&m.identity, &id), "{:?} vs {:?}", m.identity, id);
        prop_assert_eq!(m.map_location, kernel::argmax(&loc).0);
        prop_assert_eq!(m.map_identity, kernel::argmax(&m.identity).0);
        let mut body = xs.clone();
        let mut mb = Marginals::new(n_loc, n_id);
        kernel::scale_with_marginals_body(&mut body, factor, &mut mb);
        prop_assert_eq!(&mb, &m);
        // The lazy marginals of the scaled belief: the same orders, the same bits.
        let mut lazy_id = vec![0.0; n_id];
        kernel::identity_sums(&scaled, &mut lazy_id);
        prop_assert_eq!(bits(&lazy_id), bits(&m.identity));
        let mut lazy_loc = vec![0.0; n_loc];
        let best = kernel::location_sums(&scaled, &mut lazy_loc);
        prop_assert_eq!(bits(&lazy_loc), bits(&loc));
        prop_assert_eq!(best.0, m.map_location);
    }

    /// The branch-free argmax is the first maximum of a compare-and-branch loop.
    #[test]
    fn argmax_is_the_first_maximum(xs in prop::collection::vec(prop_oneof![Just(0.5), Just(f64::NAN), Just(f64::NEG_INFINITY), 0.0f64..1.0], 0..40)) {
        let mut best = (0, f64::NEG_INFINITY);
        for (i, &x) in xs.iter().enumerate() {
            if x > best.1 {
                best = (i, x);
            }
        }
        let got = kernel::argmax(&xs);
        prop_assert_eq!((got.0, got.1.to_bits()), (best.0, best.1.to_bits()));
    }
}

proptest! {
    /// A row that is zero wherever the belief has mass gives a zero normaliser:
    /// an error, and the belief (and its cached marginals) unchanged.
    #[test]
    fn a_zero_normaliser_is_an_error(n_loc in 1usize..30, n_id in 1usize..7, support in prop::collection::vec(any::<bool>(), 1..200)) {
        let labels: Vec<String> = (0..n_id).map(|i| format!("w{i}")).collect();
        let label_refs: Vec<&str> = labels.iter().map(String::as_str).collect();
        let space = abp_testkit::grid_space(&[n_loc], &label_refs);
        let n = space.len();
        let on = |k: usize| support[k % support.len()];
        prop_assume!((0..n).any(on));
        let weights: Vec<f64> = (0..n).map(|k| if on(k) { 1.0 + k as f64 } else { 0.0 }).collect();
        let mut belief = crate::Belief::from_probs(&space, &weights).unwrap();
        let before = belief.clone();
        let (loc, id) = (belief.location_marginal(), belief.identity_marginal());
        let row: Vec<f64> = (0..n).map(|k| if on(k) { 0.0 } else { 1.0 }).collect();
        let table = crate::LikelihoodRows::new(n, row.clone()).unwrap();
        let checked = belief.update_checked(table.row(0).unwrap());
        let zero = matches!(checked, Err(crate::FilterError::DegenerateBelief { total_mass }) if total_mass == 0.0);
        prop_assert!(zero, "checked update: {:?}", checked);
        let lik = belief.update_lik(&row);
        let zero = matches!(lik, Err(crate::FilterError::DegenerateBelief { .. }));
        prop_assert!(zero, "linear update: {:?}", lik);
        prop_assert_eq!(&belief, &before);
        prop_assert_eq!(bits(&belief.location_marginal()), bits(&loc));
        prop_assert_eq!(bits(&belief.identity_marginal()), bits(&id));
    }
}
