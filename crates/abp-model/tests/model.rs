//! Public-API tests of training and evaluation: [P000 Eq. 1] normalisation, [P000 Eq. 2] closed form,
//! batch = per-contact, edge bins, bin ranges and training errors.

use abp_core::{ClassSpace, Contact, ContactSet, Identity, JointClass, LocationAxis};
use abp_model::{BinRange, HistogramModel, HistogramParams, ModelError};
use proptest::prelude::*;

fn space(n_loc: usize, n_id: usize) -> ClassSpace {
    let labels: Vec<String> = (0..n_id).map(|i| format!("id{i}")).collect();
    ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, n_loc).unwrap()],
        Identity::labelled("object", labels).unwrap(),
    )
    .unwrap()
}

fn params(bins: usize, epsilon: f64, range: BinRange) -> abp_model::ValidHistogramParams {
    HistogramParams {
        bins,
        epsilon,
        range,
    }
    .check()
    .unwrap()
}

/// [P000 Eq. 2] evaluated literally, sample by sample, from the public accessors.
fn direct(model: &HistogramModel, values: &[f64]) -> Vec<f64> {
    let (s, k) = (model.samples(), model.channels());
    (0..model.n_classes())
        .map(|n| {
            let mut sum = 0.0;
            for j in 0..s {
                for c in 0..k {
                    let b = model.bin_of(c, values[j * k + c]);
                    sum += model.log_prob(JointClass(n), c, b);
                }
            }
            sum / (s * k) as f64
        })
        .collect()
}

#[derive(Debug, Clone)]
struct Case {
    n_loc: usize,
    n_id: usize,
    samples: usize,
    channels: usize,
    bins: usize,
    epsilon: f64,
    range: BinRange,
    train: Vec<f64>,
    test: Vec<f64>,
}

impl Case {
    fn n(&self) -> usize {
        self.n_loc * self.n_id
    }

    fn train_set(&self) -> ContactSet {
        let per = self.samples * self.channels;
        let taps = self.train.len() / per;
        let classes = (0..taps).map(|t| JointClass(t % self.n())).collect();
        ContactSet::new(self.samples, self.channels, self.train.clone(), classes).unwrap()
    }

    fn test_set(&self) -> ContactSet {
        let per = self.samples * self.channels;
        let taps = self.test.len() / per;
        let classes = (0..taps).map(|t| JointClass(t % self.n())).collect();
        ContactSet::new(self.samples, self.channels, self.test.clone(), classes).unwrap()
    }

    fn model(&self) -> HistogramModel {
        HistogramModel::train(
            &space(self.n_loc, self.n_id),
            &self.train_set(),
            &params(self.bins, self.epsilon, self.range),
        )
        .unwrap()
    }
}

fn cases() -> impl Strategy<Value = Case> {
    (
        1usize..4,
        1usize..4,
        1usize..4,
        1usize..4,
        2usize..9,
        1e-6f64..2.0,
        any::<bool>(),
        1usize..4,
        0usize..6,
    )
        .prop_flat_map(
            |(n_loc, n_id, samples, channels, bins, epsilon, global, per_class, n_test)| {
                let per = samples * channels;
                let n_train = n_loc * n_id * per_class * per;
                (
                    proptest::collection::vec(-10.0f64..10.0, n_train),
                    proptest::collection::vec(-15.0f64..15.0, n_test * per),
                )
                    .prop_map(move |(train, test)| Case {
                        n_loc,
                        n_id,
                        samples,
                        channels,
                        bins,
                        epsilon,
                        range: if global {
                            BinRange::Global
                        } else {
                            BinRange::PerChannel
                        },
                        train,
                        test,
                    })
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// [P000 Eq. 1]: every regularised histogram is a probability distribution over bins.
    #[test]
    fn histograms_sum_to_one(case in cases()) {
        let model = case.model();
        for n in 0..model.n_classes() {
            for k in 0..model.channels() {
                let sum: f64 = (0..model.bins())
                    .map(|b| model.log_prob(JointClass(n), k, b).exp())
                    .sum();
                prop_assert!((sum - 1.0).abs() < 1e-12, "class {n} channel {k}: {sum}");
            }
        }
    }

    /// The batch kernel equals the single-contact kernel bit for bit, and both equal
    /// [P000 Eq. 2] evaluated per contact and per sample.
    #[test]
    fn batch_matrix_equals_per_contact(case in cases()) {
        let model = case.model();
        let test = case.test_set();
        let matrix = model.likelihood_matrix(&test).unwrap();
        prop_assert_eq!((matrix.rows(), matrix.cols()), (test.len(), model.n_classes()));
        for t in 0..test.len() {
            let single = model.log_likelihood(test.contact(t)).unwrap();
            let literal = direct(&model, test.contact(t).values());
            prop_assert_eq!(matrix.row(t), &single[..]);
            for n in 0..model.n_classes() {
                prop_assert!((literal[n] - single[n]).abs() < 1e-9);
            }
        }
    }

    /// Test values outside the training range fall into the edge bins.
    #[test]
    fn out_of_range_values_land_in_edge_bins(case in cases(), far in 0.0f64..1e6) {
        let model = case.model();
        for k in 0..model.channels() {
            let (lo, hi) = model.channel_range(k);
            prop_assert!(lo <= hi);
            prop_assert_eq!(model.bin_of(k, lo - far - 1e-9), 0);
            let top = if hi > lo { model.bins() - 1 } else { 0 };
            prop_assert_eq!(model.bin_of(k, hi + far), top);
            prop_assert_eq!(model.bin_of(k, hi), top);
            prop_assert_eq!(model.bin_of(k, lo), 0);
        }
    }
}

/// 2 classes, 1 channel, 2 bins over [0, 1], epsilon 0.5:
/// class 0 counts (3, 1) -> P = (0.7, 0.3); class 1 counts (0, 2) -> P = (1/6, 5/6).
#[test]
fn closed_form_two_classes_two_bins() {
    let space = ClassSpace::identity_only(Identity::labelled("o", ["a", "b"]).unwrap()).unwrap();
    let train = ContactSet::new(
        2,
        1,
        vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
        vec![JointClass(0), JointClass(0), JointClass(1)],
    )
    .unwrap();
    let model =
        HistogramModel::train(&space, &train, &params(2, 0.5, BinRange::PerChannel)).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-14;
    assert!(close(model.log_prob(JointClass(0), 0, 0), 0.7f64.ln()));
    assert!(close(model.log_prob(JointClass(0), 0, 1), 0.3f64.ln()));
    assert!(close(
        model.log_prob(JointClass(1), 0, 0),
        (1.0f64 / 6.0).ln()
    ));
    assert!(close(
        model.log_prob(JointClass(1), 0, 1),
        (5.0f64 / 6.0).ln()
    ));
    assert_eq!(model.bin_edges(0), vec![0.0, 0.5, 1.0]);

    // 0.2 -> bin 0, 2.0 (above the range) -> bin 1: mean of the two logs.
    let contact = Contact::new(2, 1, vec![0.2, 2.0]).unwrap();
    let ll = model.log_likelihood(contact.as_ref()).unwrap();
    assert!(close(ll[0], (0.7f64.ln() + 0.3f64.ln()) / 2.0));
    assert!(close(
        ll[1],
        ((1.0f64 / 6.0).ln() + (5.0f64 / 6.0).ln()) / 2.0
    ));

    // Both samples below the range -> bin 0.
    let contact = Contact::new(2, 1, vec![-5.0, -5.0]).unwrap();
    let ll = model.log_likelihood(contact.as_ref()).unwrap();
    assert!(close(ll[0], 0.7f64.ln()));
    assert!(close(ll[1], (1.0f64 / 6.0).ln()));
}

#[test]
fn global_range_differs_from_per_channel() {
    let space = space(1, 2);
    // channel 0 spans [0, 1], channel 1 spans [0, 10]
    let train = ContactSet::new(
        1,
        2,
        vec![0.0, 0.0, 1.0, 10.0],
        vec![JointClass(0), JointClass(1)],
    )
    .unwrap();
    let per =
        HistogramModel::train(&space, &train, &params(10, 1e-3, BinRange::PerChannel)).unwrap();
    let global =
        HistogramModel::train(&space, &train, &params(10, 1e-3, BinRange::Global)).unwrap();
    assert_eq!(per.channel_range(0), (0.0, 1.0));
    assert_eq!(per.channel_range(1), (0.0, 10.0));
    assert_eq!(global.channel_range(0), (0.0, 10.0));
    assert_eq!(global.channel_range(1), (0.0, 10.0));
    assert_eq!(per.bin_of(0, 0.95), 9);
    assert_eq!(global.bin_of(0, 0.95), 0);
    let contact = Contact::new(1, 2, vec![0.95, 5.0]).unwrap();
    assert_ne!(
        per.log_likelihood(contact.as_ref()).unwrap(),
        global.log_likelihood(contact.as_ref()).unwrap()
    );
}

#[test]
fn degenerate_channel_is_uninformative_and_finite() {
    let space = space(1, 2);
    // channel 1 is constant in training
    let train = ContactSet::new(
        1,
        2,
        vec![0.0, 3.0, 1.0, 3.0],
        vec![JointClass(0), JointClass(1)],
    )
    .unwrap();
    let model =
        HistogramModel::train(&space, &train, &params(4, 1e-3, BinRange::PerChannel)).unwrap();
    assert_eq!(model.channel_range(1), (3.0, 3.0));
    for v in [-1.0, 3.0, 7.0] {
        assert_eq!(model.bin_of(1, v), 0);
    }
    let ll = model
        .log_likelihood(Contact::new(1, 2, vec![0.0, 9.0]).unwrap().as_ref())
        .unwrap();
    assert!(ll.iter().all(|v| v.is_finite()));
    assert!(ll[0] > ll[1]);
}

#[test]
fn training_errors_name_the_problem() {
    let space = space(2, 2);
    let p = HistogramParams::default().check().unwrap();
    let empty = ContactSet::empty(2, 1);
    assert!(matches!(
        HistogramModel::train(&space, &empty, &p),
        Err(ModelError::EmptyTrainingSet)
    ));

    // class 3 = location 1, identity "id1" has no contact
    let set = ContactSet::new(
        1,
        1,
        vec![0.0, 1.0, 2.0],
        vec![JointClass(0), JointClass(1), JointClass(2)],
    )
    .unwrap();
    let err = HistogramModel::train(&space, &set, &p).unwrap_err();
    match &err {
        ModelError::EmptyClass {
            class,
            location,
            identity,
        } => {
            assert_eq!(
                (*class, location.as_slice(), identity.as_str()),
                (3, &[1][..], "id1")
            );
        }
        other => panic!("unexpected {other}"),
    }
    assert!(err.to_string().contains("\"id1\""), "{err}");

    let set = ContactSet::new(1, 1, vec![0.0, 1.0], vec![JointClass(0), JointClass(4)]).unwrap();
    assert!(matches!(
        HistogramModel::train(&space, &set, &p),
        Err(ModelError::ClassOutOfRange {
            contact: 1,
            class: 4,
            classes: 4
        })
    ));
}

#[test]
fn evaluation_checks_shapes() {
    let space = space(1, 2);
    let train = ContactSet::new(
        2,
        1,
        vec![0.0, 1.0, 2.0, 3.0],
        vec![JointClass(0), JointClass(1)],
    )
    .unwrap();
    let model = HistogramModel::train(&space, &train, &HistogramParams::default().check().unwrap())
        .unwrap();
    let wrong = Contact::new(1, 2, vec![0.0, 1.0]).unwrap();
    assert!(matches!(
        model.log_likelihood(wrong.as_ref()),
        Err(ModelError::ShapeMismatch {
            what: "contact samples",
            ..
        })
    ));
    let ok = Contact::new(2, 1, vec![0.0, 1.0]).unwrap();
    let mut out = vec![0.0; 3];
    assert!(matches!(
        model.log_likelihood_into(ok.as_ref(), &mut out),
        Err(ModelError::ShapeMismatch {
            what: "output length",
            expected: 2,
            found: 3
        })
    ));
    let set = ContactSet::new(1, 2, vec![0.0, 1.0], vec![JointClass(0)]).unwrap();
    assert!(model.likelihood_matrix(&set).is_err());
    let none = model.likelihood_matrix(&ContactSet::empty(2, 1)).unwrap();
    assert_eq!((none.rows(), none.cols()), (0, 2));
}

#[test]
fn many_bins_use_several_count_chunks() {
    // 300 bins exceed the 128-bin stack chunk of the single-contact path.
    let space = space(2, 1);
    let values: Vec<f64> = (0..40).map(|i| f64::from(i) * 0.37 % 5.0).collect();
    let classes = (0..20).map(|t| JointClass(t % 2)).collect();
    let train = ContactSet::new(2, 1, values, classes).unwrap();
    let model =
        HistogramModel::train(&space, &train, &params(300, 1e-3, BinRange::PerChannel)).unwrap();
    let test = ContactSet::new(2, 1, vec![0.1, 4.9, 2.5, 2.6], vec![JointClass(0); 2]).unwrap();
    let matrix = model.likelihood_matrix(&test).unwrap();
    for t in 0..2 {
        let single = model.log_likelihood(test.contact(t)).unwrap();
        let literal = direct(&model, test.contact(t).values());
        for n in 0..2 {
            assert!((single[n] - literal[n]).abs() < 1e-12);
            assert!((matrix.row(t)[n] - literal[n]).abs() < 1e-9);
        }
    }
}

#[test]
fn batch_spans_several_product_blocks() {
    // 4,500 contacts cover more than two 2,048-row blocks of the matrix product.
    let space = space(3, 1);
    let values: Vec<f64> = (0..30).map(|i| f64::from(i) * 0.61 % 4.0).collect();
    let classes = (0..15).map(|t| JointClass(t % 3)).collect();
    let train = ContactSet::new(2, 1, values, classes).unwrap();
    let model =
        HistogramModel::train(&space, &train, &params(6, 1e-2, BinRange::PerChannel)).unwrap();
    let taps = 4500;
    let test_values: Vec<f64> = (0..2 * taps)
        .map(|i| (i as f64 * 0.37).sin() * 2.5 + 2.0)
        .collect();
    let test = ContactSet::new(2, 1, test_values, vec![JointClass(0); taps]).unwrap();
    let matrix = model.likelihood_matrix(&test).unwrap();
    assert_eq!(matrix.as_slice().len(), taps * 3);
    for t in (0..taps)
        .step_by(7)
        .chain([2047, 2048, 4095, 4096, taps - 1])
    {
        let literal = direct(&model, test.contact(t).values());
        for n in 0..3 {
            assert!(
                (matrix.row(t)[n] - literal[n]).abs() < 1e-9,
                "tap {t} class {n}"
            );
        }
    }
    let rows = matrix.rows();
    let data = matrix.into_vec();
    assert_eq!(data.len(), rows * 3);
}
