//! Property tests of the public filter API: the invariants [P000 Eqs. 3-10] promise.

use abp_core::{ClassMove, ClassSpace, Identity, LocationAxis};
use abp_filter::{Belief, LikelihoodRows, move_decision, stop_decision};
use proptest::prelude::*;

const TOL: f64 = 1e-12;

fn space(classes: &[usize], n_id: usize) -> ClassSpace {
    let axes = classes
        .iter()
        .enumerate()
        .map(|(a, &c)| LocationAxis::new(format!("a{a}"), "mm", 0.0, 1.0, c).unwrap())
        .collect();
    let labels: Vec<String> = (0..n_id).map(|i| format!("w{i}")).collect();
    ClassSpace::new(axes, Identity::labelled("id", labels).unwrap()).unwrap()
}

/// A class space (0-3 axes of 1-6 classes, 1-4 identities) with `rows` log-likelihood
/// rows and `moves` moves for it.
fn case(
    rows: usize,
    moves: usize,
) -> impl Strategy<Value = (ClassSpace, Vec<Vec<f64>>, Vec<ClassMove>)> {
    (prop::collection::vec(1usize..=6, 0..=3), 1usize..=4).prop_flat_map(move |(classes, n_id)| {
        let s = space(&classes, n_id);
        let n = s.len();
        let k = classes.len();
        (
            Just(s),
            prop::collection::vec(prop::collection::vec(-60.0f64..5.0, n), rows),
            prop::collection::vec(
                prop::collection::vec(-7i64..=7, k).prop_map(|d| ClassMove::new(&d).unwrap()),
                moves,
            ),
        )
    })
}

fn assert_normalised(b: &Belief) -> Result<(), TestCaseError> {
    prop_assert!(
        b.probs().iter().all(|p| p.is_finite() && *p >= 0.0),
        "{:?}",
        b.probs()
    );
    let total: f64 = b.probs().iter().sum();
    prop_assert!((total - 1.0).abs() < TOL, "sum {total}");
    Ok(())
}

fn assert_close(a: &[f64], b: &[f64]) -> Result<(), TestCaseError> {
    prop_assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        prop_assert!((x - y).abs() < TOL, "{:?} vs {:?}", a, b);
    }
    Ok(())
}

/// Reference shift written straight from [P000 Eq. 10], one joint entry at a time.
fn naive_shift(s: &ClassSpace, p: &[f64], mv: &ClassMove) -> Vec<f64> {
    let grid = s.location();
    let fill = 1.0 / s.len() as f64;
    let mut out = vec![0.0; s.len()];
    for l in 0..s.n_loc() {
        let src: Option<Vec<usize>> = grid
            .coords(l)
            .iter()
            .zip(mv.deltas())
            .zip(grid.axes())
            .map(|((&c, &d), axis)| {
                let s = c as i64 - d;
                (0..axis.classes as i64).contains(&s).then_some(s as usize)
            })
            .collect();
        for i in 0..s.n_id() {
            out[s.joint(l, i).0] = match &src {
                Some(c) => p[s.joint(grid.flat(c).unwrap(), i).0],
                None => fill,
            };
        }
    }
    let total: f64 = out.iter().sum();
    out.iter().map(|x| x / total).collect()
}

/// The unfused marginals of `b.probs()`: one plain loop per quantity, in the
/// summation order the filter promises (`P(x_l)`: over `i`; `P(w_i)`: over `l`
/// ascending), and first-maximum MAP indices.
fn naive_marginals(b: &Belief) -> (Vec<f64>, Vec<f64>, usize, usize) {
    let (n_loc, n_id) = (b.n_loc(), b.n_id());
    let mut loc = vec![0.0; n_loc];
    let mut id = vec![0.0; n_id];
    for l in 0..n_loc {
        for i in 0..n_id {
            let p = b.prob(l, i).unwrap();
            loc[l] += p;
            id[i] += p;
        }
    }
    let first_max = |m: &[f64]| {
        let mut best = (0, f64::NEG_INFINITY);
        for (k, &v) in m.iter().enumerate() {
            if v > best.1 {
                best = (k, v);
            }
        }
        best.0
    };
    let (ml, mi) = (first_max(&loc), first_max(&id));
    (loc, id, ml, mi)
}

/// Like [`case`] but with up to 11 identities (the fused kernel has a register
/// path for 1-8 identities and a general one above).
fn wide_case(rows: usize) -> impl Strategy<Value = (ClassSpace, Vec<Vec<f64>>, Vec<ClassMove>)> {
    (prop::collection::vec(1usize..=5, 0..=2), 1usize..=11).prop_flat_map(move |(classes, n_id)| {
        let s = space(&classes, n_id);
        let n = s.len();
        let k = classes.len();
        (
            Just(s),
            prop::collection::vec(prop::collection::vec(-30.0f64..5.0, n), rows),
            prop::collection::vec(
                prop::collection::vec(-3i64..=3, k).prop_map(|d| ClassMove::new(&d).unwrap()),
                rows,
            ),
        )
    })
}

proptest! {
    /// The marginals and MAP indices computed in the update's normalisation pass
    /// (fused kernel) equal the unfused loops over the belief, after every kind
    /// of update and after shifts (where they are recomputed): the location
    /// marginal bit for bit (same order), the identity marginal within 1e-12
    /// (summed in interleaved partial sums), the MAP indices exactly the first
    /// maxima of the filter's own marginals and maxima of the naive ones, and
    /// `Belief::move_decision` the decision on the location marginal.
    #[test]
    fn fused_marginals_equal_the_unfused_loops((s, rows, moves) in wide_case(5)) {
        let mut b = Belief::uniform(&s);
        let check = |b: &Belief| -> Result<(), TestCaseError> {
            let (loc, id, ml, _) = naive_marginals(b);
            let max = |m: &[f64]| m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&b.location_marginal()), bits(&loc));
            assert_close(&b.identity_marginal(), &id)?;
            prop_assert_eq!(b.map_location(), ml);
            let own = b.identity_marginal();
            let first_max = own.iter().position(|&v| v == max(&own)).unwrap();
            prop_assert_eq!(b.map_identity(), first_max);
            prop_assert!((id[b.map_identity()] - max(&id)).abs() < TOL);
            // The belief's own move decision (its cached MAP location and maximum
            // after an update) is the decision on its location marginal, also at
            // a threshold equal to the maximum, where it must not fire.
            let own_loc = b.location_marginal();
            let top = max(&own_loc);
            for theta in [0.0, 0.5, 1.0, top, top * (1.0 - 1e-12), f64::NAN] {
                prop_assert_eq!(b.move_decision(theta), move_decision(&own_loc, theta), "theta {}", theta);
            }
            Ok(())
        };
        for (k, (row, mv)) in rows.iter().zip(&moves).enumerate() {
            let max = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lik: Vec<f64> = row.iter().map(|v| (v - max).exp()).collect();
            match k % 3 {
                0 => {
                    b.update_log(row).unwrap();
                }
                1 => {
                    b.update_lik(&lik).unwrap();
                }
                _ => {
                    let table = LikelihoodRows::new(lik.len(), lik.clone()).unwrap();
                    b.update_checked(table.row(0).unwrap()).unwrap();
                }
            }
            check(&b)?;
            b.shift(mv).unwrap();
            check(&b)?;
        }
        b.reset();
        check(&b)?;
    }

    /// The fused multiply-and-sum update gives the belief of multiplying and
    /// normalising in separate passes, within a relative 1e-12 (the normaliser
    /// is summed in 32 partial sums, not left to right).
    #[test]
    fn fused_update_equals_the_unfused_passes((s, rows, _) in wide_case(3)) {
        let mut b = Belief::uniform(&s);
        for row in &rows {
            let max = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lik: Vec<f64> = row.iter().map(|v| (v - max).exp()).collect();
            let prior = b.probs().to_vec();
            let product: Vec<f64> = prior.iter().zip(&lik).map(|(p, l)| p * l).collect();
            let total: f64 = product.iter().sum();
            let log_marginal = b.update_lik(&lik).unwrap();
            for (got, p) in b.probs().iter().zip(&product) {
                let want = p / total;
                prop_assert!((got - want).abs() <= TOL * want, "{got} vs {want}");
            }
            prop_assert!((log_marginal - total.ln()).abs() < TOL);
        }
    }

    #[test]
    fn belief_stays_normalised_through_updates_and_shifts((s, rows, moves) in case(6, 6)) {
        let mut b = Belief::uniform(&s);
        for (row, mv) in rows.iter().zip(&moves) {
            b.update_log(row).unwrap();
            assert_normalised(&b)?;
            b.shift(mv).unwrap();
            assert_normalised(&b)?;
        }
        // The fused shift-and-update leaves a normalised belief after every call.
        let mut b = Belief::uniform(&s);
        b.update_log(&rows[0]).unwrap();
        for (row, mv) in rows.iter().zip(&moves) {
            b.update_log_after_shift(mv, row).unwrap();
            assert_normalised(&b)?;
        }
    }

    /// A shift [P000 Eq. 10] fused into the next update [P000 Eqs. 3-4] gives
    /// the belief, the marginals and the log marginal likelihood of shifting
    /// and then updating, within a relative 1e-12 (the normalisers are summed
    /// in another order), for each kind of row; after a plain shift (marginals
    /// not cached) as well as after an update.
    #[test]
    fn update_after_shift_equals_shift_then_update((s, rows, moves) in wide_case(6)) {
        let mut reference = Belief::uniform(&s);
        reference.update_log(&rows[0]).unwrap();
        for (k, (row, mv)) in rows.iter().zip(&moves).enumerate() {
            if k % 4 == 3 {
                reference.shift(&mv.reversed()).unwrap();
            }
            let mut fused = reference.clone();
            let max = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lik: Vec<f64> = row.iter().map(|v| (v - max).exp()).collect();
            let table = LikelihoodRows::new(lik.len(), lik.clone()).unwrap();
            let checked = table.row(0).unwrap();
            reference.shift(mv).unwrap();
            let (want, got) = match k % 3 {
                0 => (reference.update_log(row), fused.update_log_after_shift(mv, row)),
                1 => (reference.update_lik(&lik), fused.update_lik_after_shift(mv, &lik)),
                _ => (reference.update_checked(checked), fused.update_checked_after_shift(mv, checked)),
            };
            prop_assert!((want.unwrap() - got.unwrap()).abs() < TOL);
            for (g, w) in fused.probs().iter().zip(reference.probs()) {
                prop_assert!((g - w).abs() <= TOL * w, "{g} vs {w}");
            }
            assert_close(&fused.location_marginal(), &reference.location_marginal())?;
            assert_close(&fused.identity_marginal(), &reference.identity_marginal())?;
            assert_normalised(&fused)?;
        }
    }

    /// At the paper's task size the loop's fused contacts (a checked row after
    /// every move) stay within a relative 1e-12 of shifting and then updating
    /// over 40 contacts, each run on its own.
    #[test]
    fn paper_sized_fused_contacts_follow_shift_then_update(
        rows in prop::collection::vec(prop::collection::vec(-12.0f64..0.0, 1000), 8),
        moves in prop::collection::vec((-3i64..=3, -3i64..=3), 40),
    ) {
        let s = space(&[20, 10], 5);
        let flat: Vec<f64> = rows.iter().flatten().map(|v| v.exp()).collect();
        let table = LikelihoodRows::new(1000, flat).unwrap();
        let (mut fused, mut reference) = (Belief::uniform(&s), Belief::uniform(&s));
        fused.update_checked(table.row(0).unwrap()).unwrap();
        reference.update_checked(table.row(0).unwrap()).unwrap();
        for (t, &(dx, dy)) in moves.iter().enumerate() {
            let mv = ClassMove::new(&[dx, dy]).unwrap();
            let row = table.row((t + 1) % table.rows()).unwrap();
            let got = fused.update_checked_after_shift(&mv, row).unwrap();
            reference.shift(&mv).unwrap();
            let want = reference.update_checked(row).unwrap();
            prop_assert!((got - want).abs() < TOL);
            assert_normalised(&fused)?;
            for (g, w) in fused.probs().iter().zip(reference.probs()) {
                prop_assert!((g - w).abs() <= TOL * w, "{g} vs {w}");
            }
        }
    }

    /// At the paper's task size (20 x 10 locations, 5 identities: the chunked
    /// and blocked kernel paths, not only their tails) a long run of checked
    /// updates and shifts keeps the belief finite and normalised within 1e-12,
    /// and its marginals within 1e-12 of the naive sums.
    #[test]
    fn paper_sized_beliefs_stay_normalised(
        rows in prop::collection::vec(prop::collection::vec(-12.0f64..0.0, 1000), 8),
        moves in prop::collection::vec((-3i64..=3, -3i64..=3), 40),
    ) {
        let s = space(&[20, 10], 5);
        let flat: Vec<f64> = rows.iter().flatten().map(|v| v.exp()).collect();
        let table = LikelihoodRows::new(1000, flat).unwrap();
        let mut b = Belief::uniform(&s);
        for (t, &(dx, dy)) in moves.iter().enumerate() {
            b.update_checked(table.row(t % table.rows()).unwrap()).unwrap();
            assert_normalised(&b)?;
            let (loc, id, _, _) = naive_marginals(&b);
            assert_close(&b.location_marginal(), &loc)?;
            assert_close(&b.identity_marginal(), &id)?;
            b.shift(&ClassMove::new(&[dx, dy]).unwrap()).unwrap();
            assert_normalised(&b)?;
        }
    }

    #[test]
    fn update_is_bayes_rule((s, rows, _) in case(2, 0)) {
        let mut b = Belief::uniform(&s);
        b.update_log(&rows[0]).unwrap();
        let prior = b.probs().to_vec();
        let log_evidence = b.update_log(&rows[1]).unwrap();
        let joint: Vec<f64> = prior.iter().zip(&rows[1]).map(|(p, l)| p * l.exp()).collect();
        let evidence: f64 = joint.iter().sum();
        let want: Vec<f64> = joint.iter().map(|j| j / evidence).collect();
        assert_close(b.probs(), &want)?;
        prop_assert!((log_evidence - evidence.ln()).abs() < 1e-9);
    }

    #[test]
    fn marginals_agree_with_the_joint((s, rows, _) in case(2, 0)) {
        let mut b = Belief::uniform(&s);
        for row in &rows {
            b.update_log(row).unwrap();
        }
        let (loc, id) = (b.location_marginal(), b.identity_marginal());
        prop_assert!((loc.iter().sum::<f64>() - 1.0).abs() < TOL);
        prop_assert!((id.iter().sum::<f64>() - 1.0).abs() < TOL);
        for l in 0..s.n_loc() {
            let want: f64 = (0..s.n_id()).map(|i| b.prob(l, i).unwrap()).sum();
            prop_assert!((loc[l] - want).abs() < TOL);
        }
        for i in 0..s.n_id() {
            let want: f64 = (0..s.n_loc()).map(|l| b.prob(l, i).unwrap()).sum();
            prop_assert!((id[i] - want).abs() < TOL);
        }
        let max = |m: &[f64]| m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        prop_assert_eq!(loc[b.map_location()], max(&loc));
        prop_assert_eq!(id[b.map_identity()], max(&id));
        let n = b.map_joint();
        prop_assert_eq!(b.probs()[n.0], max(b.probs()));
    }

    #[test]
    fn update_order_does_not_matter((s, rows, _) in case(2, 0)) {
        let (mut ab, mut ba) = (Belief::uniform(&s), Belief::uniform(&s));
        ab.update_log(&rows[0]).unwrap();
        ab.update_log(&rows[1]).unwrap();
        ba.update_log(&rows[1]).unwrap();
        ba.update_log(&rows[0]).unwrap();
        assert_close(ab.probs(), ba.probs())?;
    }

    #[test]
    fn constant_row_leaves_the_belief_unchanged((s, rows, _) in case(1, 0), c in -700.0f64..700.0) {
        let mut b = Belief::uniform(&s);
        b.update_log(&rows[0]).unwrap();
        let before = b.probs().to_vec();
        let lm = b.update_log(&vec![c; s.len()]).unwrap();
        assert_close(b.probs(), &before)?;
        prop_assert!((lm - c).abs() < 1e-9 * c.abs().max(1.0));
        b.update_lik(&vec![c.exp().max(1e-300); s.len()]).unwrap();
        assert_close(b.probs(), &before)?;
    }

    #[test]
    fn linear_update_equals_log_update((s, rows, _) in case(3, 0)) {
        let (mut a, mut b) = (Belief::uniform(&s), Belief::uniform(&s));
        for row in &rows {
            let max = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lik: Vec<f64> = row.iter().map(|v| (v - max).exp()).collect();
            let la = a.update_log(row).unwrap();
            let lb = b.update_lik(&lik).unwrap();
            assert_close(a.probs(), b.probs())?;
            prop_assert!((la - (lb + max)).abs() < 1e-12);
        }
    }

    #[test]
    fn zero_shift_is_the_identity((s, rows, _) in case(1, 0)) {
        let mut b = Belief::uniform(&s);
        b.update_log(&rows[0]).unwrap();
        let before = b.clone();
        b.shift(&ClassMove::zero(s.location().n_axes())).unwrap();
        prop_assert_eq!(b, before);
    }

    #[test]
    fn shift_matches_eq_10_reference((s, rows, moves) in case(1, 1)) {
        let mut b = Belief::uniform(&s);
        b.update_log(&rows[0]).unwrap();
        let want = naive_shift(&s, b.probs(), &moves[0]);
        b.shift(&moves[0]).unwrap();
        assert_close(b.probs(), &want)?;
    }

    #[test]
    fn shift_and_unshift_keep_interior_ratios((s, rows, moves) in case(1, 1)) {
        let mv = moves[0];
        let mut b = Belief::uniform(&s);
        b.update_log(&rows[0]).unwrap();
        let before = b.probs().to_vec();
        b.shift(&mv).unwrap();
        b.shift(&mv.reversed()).unwrap();
        let grid = s.location();
        // Entries whose location l also has l + Δ inside the grid went out and came back.
        let interior: Vec<usize> = (0..s.len())
            .filter(|&n| {
                let l = s.loc_of(abp_core::JointClass(n));
                grid.coords(l).iter().zip(mv.deltas()).zip(grid.axes()).all(|((&c, &d), axis)| {
                    (0..axis.classes as i64).contains(&(c as i64 + d))
                })
            })
            .collect();
        prop_assume!(!interior.is_empty());
        let mass = |p: &[f64]| interior.iter().map(|&n| p[n]).sum::<f64>();
        let (m0, m1) = (mass(&before), mass(b.probs()));
        for &n in &interior {
            prop_assert!((before[n] / m0 - b.probs()[n] / m1).abs() < TOL);
        }
    }

    #[test]
    fn decisions_fire_iff_the_max_marginal_exceeds_the_threshold(
        (s, rows, _) in case(1, 0),
        theta in 0.0f64..=1.0,
    ) {
        let mut b = Belief::uniform(&s);
        b.update_log(&rows[0]).unwrap();
        let (loc, id) = (b.location_marginal(), b.identity_marginal());
        let max = |m: &[f64]| m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        match stop_decision(&id, theta) {
            Some(i) => {
                prop_assert!(max(&id) > theta);
                prop_assert_eq!(i, b.map_identity());
            }
            None => prop_assert!(max(&id) <= theta),
        }
        match move_decision(&loc, theta) {
            Some(l) => {
                prop_assert!(max(&loc) > theta);
                prop_assert_eq!(l, b.map_location());
            }
            None => prop_assert!(max(&loc) <= theta),
        }
        prop_assert_eq!(move_decision(&loc, 0.0), Some(b.map_location()));
    }
}

/// A fused shift and update whose update is degenerate is an error that leaves
/// the belief as it was: not updated and not shifted either.
#[test]
fn degenerate_update_after_a_shift_is_an_error_and_changes_nothing() {
    use abp_filter::FilterError;
    let s = space(&[4], 1);
    let mut b = Belief::from_probs(&s, &[1.0, 0.0, 0.0, 0.0]).unwrap();
    let before = b.clone();
    let (loc, id) = (b.location_marginal(), b.identity_marginal());
    // Shifted by +1 the mass is on classes 0 (the fill) and 1; the row has none there.
    let mv = ClassMove::new(&[1]).unwrap();
    let row = [0.0, 0.0, 1.0, 1.0];
    let table = LikelihoodRows::new(4, row.to_vec()).unwrap();
    let log_row = [-1e4, -1e4, 0.0, 0.0];
    for result in [
        b.update_lik_after_shift(&mv, &row),
        b.update_checked_after_shift(&mv, table.row(0).unwrap()),
        b.update_log_after_shift(&mv, &log_row),
    ] {
        assert!(
            matches!(result, Err(FilterError::DegenerateBelief { total_mass }) if total_mass < f64::MIN_POSITIVE),
            "{result:?}"
        );
        assert_eq!(b, before);
        assert_eq!(
            (b.location_marginal(), b.identity_marginal()),
            (loc.clone(), id.clone())
        );
    }
    // Bad moves and rows are refused before anything is computed.
    assert!(matches!(
        b.update_lik_after_shift(&ClassMove::new(&[1, 0]).unwrap(), &row),
        Err(FilterError::MoveAxes {
            expected: 1,
            found: 2
        })
    ));
    assert!(matches!(
        b.update_lik_after_shift(&mv, &[1.0, f64::NAN, 1.0, 1.0]),
        Err(FilterError::InvalidLikelihood { index: 1, .. })
    ));
    assert!(matches!(
        b.update_log_after_shift(&mv, &[0.0; 3]),
        Err(FilterError::ShapeMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
    assert_eq!(b, before);
    // The same shift with a row that sees the shifted mass works, and is the two steps.
    let mut reference = before.clone();
    reference.shift(&mv).unwrap();
    reference.update_lik(&[1.0, 0.5, 1.0, 1.0]).unwrap();
    b.update_lik_after_shift(&mv, &[1.0, 0.5, 1.0, 1.0])
        .unwrap();
    for (g, w) in b.probs().iter().zip(reference.probs()) {
        assert!((g - w).abs() <= TOL * w, "{g} vs {w}");
    }
    // A zero move is the plain update, bit for bit.
    let mut plain = before.clone();
    plain.update_lik(&[1.0, 0.5, 1.0, 1.0]).unwrap();
    let mut zero = before.clone();
    zero.update_lik_after_shift(&ClassMove::zero(1), &[1.0, 0.5, 1.0, 1.0])
        .unwrap();
    assert_eq!(zero, plain);
}
