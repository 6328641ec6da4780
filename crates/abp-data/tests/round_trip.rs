//! Write-then-read is exact, and numpy-written files read correctly.

use std::fs;

use crate::common::{numpy_file, written};
use abp_core::{ContactSet, Identity, JointClass, LocationAxis};
use abp_data::{Dataset, MANIFEST_FILE, Manifest, Split, TapDtype, checksum, inspect};
use proptest::prelude::*;
use proptest::sample::Index;

/// Shape of a random small dataset.
#[derive(Debug, Clone)]
struct Shape {
    axes: Vec<(usize, f64, f64)>,
    n_id: usize,
    with_values: bool,
    samples: usize,
    channels: usize,
    rate: f64,
    extra_train: Vec<Index>,
    test: Vec<Index>,
}

fn shapes() -> impl Strategy<Value = Shape> {
    (
        prop::collection::vec((1usize..=3, -100.0..100.0f64, 1e-3..10.0f64), 0..=2),
        1usize..=4,
        any::<bool>(),
        1usize..=3,
        1usize..=3,
        1e-2..1e5f64,
        prop::collection::vec(any::<Index>(), 0..4),
        prop::collection::vec(any::<Index>(), 0..5),
    )
        .prop_map(
            |(axes, n_id, with_values, samples, channels, rate, extra_train, test)| Shape {
                axes,
                n_id,
                with_values,
                samples,
                channels,
                rate,
                extra_train,
                test,
            },
        )
}

fn finite_f64() -> impl Strategy<Value = f64> + Clone {
    use prop::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO
}

fn finite_f32() -> impl Strategy<Value = f64> + Clone {
    use prop::num::f32::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    (POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO).prop_map(f64::from)
}

/// Builds the dataset of `shape` with contact values drawn from `values`.
fn build(shape: &Shape, values: &[f64]) -> Dataset {
    let location: Vec<LocationAxis> = shape
        .axes
        .iter()
        .enumerate()
        .map(|(a, &(classes, origin, step))| {
            LocationAxis::new(format!("a{a}"), "mm", origin, step, classes).unwrap()
        })
        .collect();
    let labels: Vec<String> = (0..shape.n_id).map(|i| format!("id {i}")).collect();
    let identity_values = shape
        .with_values
        .then(|| (0..shape.n_id).map(|i| i as f64 * 1.5 + 0.1).collect());
    let identity = Identity::new("what", Some("mm".into()), labels, identity_values).unwrap();
    let manifest = Manifest {
        name: "random".into(),
        channels: shape.channels,
        samples: shape.samples,
        sample_rate_hz: shape.rate,
        location,
        identity,
        description: shape
            .with_values
            .then(|| "with \"quotes\" and\nnewline".into()),
        sensor: None,
        provenance: Some("proptest".into()),
    };
    let n = manifest.class_space().unwrap().len();
    let mut train: Vec<JointClass> = (0..n).map(JointClass).collect();
    train.extend(shape.extra_train.iter().map(|i| JointClass(i.index(n))));
    let test: Vec<JointClass> = shape.test.iter().map(|i| JointClass(i.index(n))).collect();
    let per = shape.samples * shape.channels;
    let (train_values, test_values) = values.split_at(train.len() * per);
    let train =
        ContactSet::new(shape.samples, shape.channels, train_values.to_vec(), train).unwrap();
    let test = ContactSet::new(shape.samples, shape.channels, test_values.to_vec(), test).unwrap();
    Dataset::new(manifest, train, test).unwrap()
}

/// Random datasets with values drawn from `value`.
fn datasets(value: impl Strategy<Value = f64> + Clone + 'static) -> impl Strategy<Value = Dataset> {
    shapes().prop_flat_map(move |shape| {
        let n: usize = shape.axes.iter().map(|a| a.0).product::<usize>() * shape.n_id;
        let taps = n + shape.extra_train.len() + shape.test.len();
        let len = taps * shape.samples * shape.channels;
        prop::collection::vec(value.clone(), len).prop_map(move |values| build(&shape, &values))
    })
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

fn assert_round_trip(ds: &Dataset, dtype: TapDtype) -> Result<(), TestCaseError> {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ds");
    ds.write(&dir, dtype).unwrap();
    let back = Dataset::read(&dir).unwrap();
    prop_assert_eq!(&back, ds);
    for split in Split::ALL {
        prop_assert_eq!(
            bits(back.split(split).values()),
            bits(ds.split(split).values())
        );
    }
    prop_assert!(inspect(&dir).is_ok());
    // Writing the read-back dataset reproduces the files byte for byte.
    let again = root.path().join("again");
    back.write(&again, dtype).unwrap();
    prop_assert_eq!(checksum(&dir).unwrap(), checksum(&again).unwrap());
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn float64_round_trip_is_bit_exact(ds in datasets(finite_f64())) {
        assert_round_trip(&ds, TapDtype::F64)?;
    }

    #[test]
    fn float32_round_trip_is_exact_for_f32_values(ds in datasets(finite_f32())) {
        assert_round_trip(&ds, TapDtype::F32)?;
    }
}

#[test]
fn a_hand_made_numpy_dataset_reads_correctly() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    fs::write(
        dir.join(MANIFEST_FILE),
        r#"(
    name: "from-numpy",
    channels: 4,
    samples: 3,
    sample_rate_hz: 50.0,
    location: [(name: "x", unit: "mm", origin: 0.0, step: 1.0, classes: 2)],
    identity: (name: "object", labels: ["cup"]),
)
"#,
    )
    .unwrap();
    for split in Split::ALL {
        fs::create_dir(dir.join(split.dir_name())).unwrap();
    }
    // np.save("train/taps.npy", np.arange(24, dtype=np.float32).reshape(2, 3, 4) / 4)
    let taps: Vec<f32> = (0..24).map(|v| v as f32 / 4.0).collect();
    let bytes: Vec<u8> = taps.iter().flat_map(|v| v.to_le_bytes()).collect();
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 4), }";
    fs::write(Split::Train.taps_file(dir), numpy_file(header, &bytes)).unwrap();
    // np.save("train/labels.npy", np.array([[1, 0], [0, 0]]))  (int64 on Linux)
    let bytes: Vec<u8> = [1i64, 0, 0, 0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let header = "{'descr': '<i8', 'fortran_order': False, 'shape': (2, 2), }";
    fs::write(Split::Train.labels_file(dir), numpy_file(header, &bytes)).unwrap();
    // An empty test split in float64 with int32 labels.
    let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (0, 3, 4), }";
    fs::write(Split::Test.taps_file(dir), numpy_file(header, &[])).unwrap();
    let header = "{'descr': '<i4', 'fortran_order': False, 'shape': (0, 2), }";
    fs::write(Split::Test.labels_file(dir), numpy_file(header, &[])).unwrap();

    let ds = Dataset::read(dir).unwrap();
    assert_eq!(ds.space.len(), 2);
    assert_eq!(ds.train.classes(), &[JointClass(1), JointClass(0)]);
    assert_eq!(ds.train.contact(1).at(2, 3), 23.0 / 4.0);
    assert_eq!(ds.train.contact(0).at(0, 1), 0.25);
    assert!(ds.test.is_empty());
    assert_eq!(ds.missing_classes(Split::Test).len(), 2);
}

#[test]
fn checksum_is_stable_and_content_sensitive() {
    let (_g, dir) = written(1);
    let (_g2, dir2) = written(1);
    let sum = checksum(&dir).unwrap();
    assert_eq!(checksum(&dir2).unwrap(), sum, "same content, same hash");
    let ds = Dataset::read(&dir).unwrap();
    ds.write(&dir2, TapDtype::F32).unwrap();
    assert_ne!(checksum(&dir2).unwrap(), sum, "file dtype is content");
}
