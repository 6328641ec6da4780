//! Every validation rule of `Dataset::read` gives a structured error naming the file.

use std::fs;
use std::path::Path;

use crate::common::{dataset, manifest, write_raw, written};
use abp_core::{ContactSet, JointClass};
use abp_data::{
    DataError, Dataset, MANIFEST_FILE, Split, TapDtype, inspect, write_npy_f64, write_npy_i64,
};

/// The error of `Dataset::read`, which `inspect` must report too.
fn read_err(dir: &Path) -> DataError {
    let err = Dataset::read(dir).expect_err("dataset should be rejected");
    let report = inspect(dir);
    assert!(
        report
            .problems
            .iter()
            .any(|p| p.to_string() == err.to_string()),
        "inspect missed `{err}`:\n{report}"
    );
    err
}

/// Asserts the error names `file` both structurally and in its message.
fn names(err: &DataError, file: &Path) {
    assert_eq!(err.file(), Some(file), "{err}");
    assert!(
        err.to_string().contains(&file.display().to_string()),
        "{err}"
    );
}

#[test]
fn a_written_dataset_reads_back() {
    for n_axes in 0..=2 {
        let (_g, dir) = written(n_axes);
        assert_eq!(Dataset::read(&dir).unwrap(), dataset(n_axes));
    }
}

#[test]
fn manifest_missing_unparsable_or_with_unknown_fields() {
    let (_g, dir) = written(1);
    let file = dir.join(MANIFEST_FILE);
    let text = fs::read_to_string(&file).unwrap();

    fs::remove_file(&file).unwrap();
    let err = read_err(&dir);
    assert!(matches!(err, DataError::ManifestMissing { .. }), "{err}");
    names(&err, &file);

    fs::write(&file, "(name: \"tiny\",\n  channels: [oops").unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(err, DataError::ManifestParse { line: 2, .. }),
        "{err}"
    );
    names(&err, &file);

    fs::write(
        &file,
        text.replace("samples: 2,", "samples: 2,\n    gain: 3.0,"),
    )
    .unwrap();
    let err = read_err(&dir);
    let DataError::ManifestParse {
        line, col, reason, ..
    } = &err
    else {
        panic!("{err}")
    };
    assert_eq!((*line, *col > 0), (5, true), "{err}");
    assert!(reason.contains("gain"), "{err}");
    assert!(err.to_string().contains(":5:"), "{err}");
}

#[test]
fn manifest_values_are_checked() {
    let (_g, dir) = written(1);
    let file = dir.join(MANIFEST_FILE);
    let text = fs::read_to_string(&file).unwrap();
    for (from, to, field) in [
        ("channels: 3", "channels: 0", "channels"),
        ("samples: 2", "samples: 0", "samples"),
        (
            "sample_rate_hz: 50.0",
            "sample_rate_hz: -1.0",
            "sample_rate_hz",
        ),
    ] {
        fs::write(&file, text.replace(from, to)).unwrap();
        let err = read_err(&dir);
        assert!(
            matches!(&err, DataError::ManifestField { field: f, .. } if *f == field),
            "{err}"
        );
        names(&err, &file);
    }
    fs::write(&file, text.replace("classes: 3", "classes: 0")).unwrap();
    let err = read_err(&dir);
    assert!(matches!(err, DataError::ManifestClasses { .. }), "{err}");
    assert!(err.to_string().contains("classes"), "{err}");
    names(&err, &file);
}

#[test]
fn truncated_taps() {
    let (_g, dir) = written(1);
    let file = Split::Train.taps_file(&dir);
    let bytes = fs::read(&file).unwrap();
    fs::write(&file, &bytes[..bytes.len() - 3]).unwrap();
    let err = read_err(&dir);
    assert!(matches!(err, DataError::Truncated { .. }), "{err}");
    names(&err, &file);
}

#[test]
fn with_both_splits_broken_the_training_split_is_reported_first() {
    // The splits are read at the same time; the errors come as from a sequential read.
    let (_g, dir) = written(1);
    for split in [Split::Train, Split::Test] {
        let file = split.taps_file(&dir);
        let bytes = fs::read(&file).unwrap();
        fs::write(&file, &bytes[..bytes.len() - 3]).unwrap();
    }
    let err = read_err(&dir);
    assert!(matches!(err, DataError::Truncated { .. }), "{err}");
    names(&err, &Split::Train.taps_file(&dir));
    // A training class without taps comes before a broken test split too.
    let (_g, dir) = written(2);
    let labels = Split::Train.labels_file(&dir);
    write_npy_f64(&Split::Train.taps_file(&dir), &[2, 2, 3], &[0.0; 12]).unwrap();
    write_npy_i64(&labels, &[2, 3], &[1, 1, 1, 0, 0, 0]).unwrap();
    let test = Split::Test.taps_file(&dir);
    let bytes = fs::read(&test).unwrap();
    fs::write(&test, &bytes[..bytes.len() - 3]).unwrap();
    let err = Dataset::read(&dir).expect_err("dataset should be rejected");
    assert!(matches!(err, DataError::EmptyClass { .. }), "{err}");
    names(&err, &labels);
}

#[test]
fn read_with_hands_over_the_checked_training_split_and_keeps_the_error_order() {
    let (_g, dir) = written(1);
    let (ds, seen) = Dataset::read_with(&dir, |space, train| (space.len(), train.clone())).unwrap();
    assert_eq!(ds, dataset(1));
    assert_eq!(seen, (ds.space.len(), ds.train.clone()));
    // A broken test split: its error, although the hook ran on the training split.
    let test = Split::Test.taps_file(&dir);
    let bytes = fs::read(&test).unwrap();
    fs::write(&test, &bytes[..bytes.len() - 3]).unwrap();
    let ran = std::sync::atomic::AtomicBool::new(false);
    let err = Dataset::read_with(&dir, |_, _| {
        ran.store(true, std::sync::atomic::Ordering::SeqCst)
    })
    .expect_err("the test split is truncated");
    assert!(matches!(err, DataError::Truncated { .. }), "{err}");
    names(&err, &test);
    assert!(ran.load(std::sync::atomic::Ordering::SeqCst));
    // A training class without taps: that error, and the hook never sees the split.
    let (_g, dir) = written(2);
    let labels = Split::Train.labels_file(&dir);
    write_npy_f64(&Split::Train.taps_file(&dir), &[2, 2, 3], &[0.0; 12]).unwrap();
    write_npy_i64(&labels, &[2, 3], &[1, 1, 1, 0, 0, 0]).unwrap();
    let err = Dataset::read_with(&dir, |_, _| panic!("the hook ran on a rejected split"))
        .expect_err("a training class has no taps");
    assert!(matches!(err, DataError::EmptyClass { .. }), "{err}");
    names(&err, &labels);
}

#[test]
fn wrong_dtypes() {
    let (_g, dir) = written(1);
    let taps = Split::Train.taps_file(&dir);
    write_raw(&taps, "<i2", false, "(7, 2, 3)", &[0; 7 * 6 * 2]);
    let err = read_err(&dir);
    assert!(
        matches!(&err, DataError::WrongDtype { found, .. } if found.contains("i2")),
        "{err}"
    );
    names(&err, &taps);

    let (_g, dir) = written(1);
    let labels = Split::Train.labels_file(&dir);
    write_npy_f64(&labels, &[7, 2], &[0.0; 14]).unwrap();
    let err = read_err(&dir);
    assert!(matches!(err, DataError::WrongDtype { .. }), "{err}");
    names(&err, &labels);
}

#[test]
fn fortran_order() {
    let (_g, dir) = written(1);
    let taps = Split::Test.taps_file(&dir);
    write_raw(&taps, "<f8", true, "(3, 2, 3)", &[0; 3 * 6 * 8]);
    let err = read_err(&dir);
    assert!(matches!(err, DataError::FortranOrder { .. }), "{err}");
    names(&err, &taps);
}

#[test]
fn wrong_rank_or_shape() {
    // 1 axis: train has 3*2 + 1 = 7 taps.
    let (_g, dir) = written(1);
    let taps = Split::Train.taps_file(&dir);
    let labels = Split::Train.labels_file(&dir);
    let original_taps = fs::read(&taps).unwrap();
    let original_labels = fs::read(&labels).unwrap();

    write_npy_f64(&taps, &[7, 6], &[0.0; 42]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(err, DataError::WrongRank { expected: 3, .. }),
        "{err}"
    );
    names(&err, &taps);

    write_npy_f64(&taps, &[7, 3, 3], &[0.0; 63]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(
            err,
            DataError::ShapeMismatch {
                axis: 1,
                what: "samples",
                expected: 2,
                found: 3,
                ..
            }
        ),
        "{err}"
    );
    write_npy_f64(&taps, &[7, 2, 4], &[0.0; 56]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(
            err,
            DataError::ShapeMismatch {
                axis: 2,
                what: "channels",
                ..
            }
        ),
        "{err}"
    );
    fs::write(&taps, &original_taps).unwrap();

    write_npy_i64(&labels, &[7, 3], &[0; 21]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(
            err,
            DataError::ShapeMismatch {
                what: "n_axes + 1",
                expected: 2,
                found: 3,
                ..
            }
        ),
        "{err}"
    );
    names(&err, &labels);
    write_npy_i64(&labels, &[14], &[0; 14]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(err, DataError::WrongRank { expected: 2, .. }),
        "{err}"
    );
    fs::write(&labels, &original_labels).unwrap();
    Dataset::read(&dir).unwrap();
}

#[test]
fn labels_out_of_range_or_negative_name_row_and_axis() {
    let (_g, dir) = written(2);
    let labels = Split::Test.labels_file(&dir);
    // 3 test taps, columns x, y, diameter.
    write_npy_i64(&labels, &[3, 3], &[0, 0, 0, 2, 2, 0, 0, 0, 1]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(&err, DataError::LabelOutOfRange { row: 1, column: 1, axis, value: 2, count: 2, .. } if axis == "y"),
        "{err}"
    );
    names(&err, &labels);
    write_npy_i64(&labels, &[3, 3], &[0, 0, 0, 0, 0, 0, 0, 0, -1]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(&err, DataError::LabelOutOfRange { row: 2, column: 2, axis, value: -1, .. } if axis == "diameter"),
        "{err}"
    );
}

#[test]
fn taps_and_labels_of_different_length() {
    let (_g, dir) = written(1);
    let labels = Split::Test.labels_file(&dir);
    write_npy_i64(&labels, &[2, 2], &[0, 0, 1, 1]).unwrap();
    let err = read_err(&dir);
    assert!(
        matches!(
            err,
            DataError::LengthMismatch {
                taps: 3,
                labels: 2,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("labels.npy") && err.to_string().contains("taps.npy"));
}

#[test]
fn non_finite_samples_name_tap_sample_channel() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (_g, dir) = written(1);
        let taps = Split::Train.taps_file(&dir);
        let mut values = vec![0.0; 7 * 2 * 3];
        values[4 * 6 + 3 + 2] = bad; // tap 4, sample 1, channel 2
        write_npy_f64(&taps, &[7, 2, 3], &values).unwrap();
        let err = read_err(&dir);
        assert!(
            matches!(
                err,
                DataError::NonFinite {
                    tap: 4,
                    sample: 1,
                    channel: 2,
                    ..
                }
            ),
            "{err}"
        );
        names(&err, &taps);
    }
}

#[test]
fn a_train_class_without_taps_is_an_error_naming_it() {
    let (_g, dir) = written(2);
    let taps = Split::Train.taps_file(&dir);
    let labels = Split::Train.labels_file(&dir);
    // Only class (x=1, y=1, "6 mm") and (x=0, y=0, "4 mm").
    write_npy_f64(&taps, &[2, 2, 3], &[0.0; 12]).unwrap();
    write_npy_i64(&labels, &[2, 3], &[1, 1, 1, 0, 0, 0]).unwrap();
    let err = read_err(&dir);
    let DataError::EmptyClass {
        class,
        location,
        identity,
        others,
        ..
    } = &err
    else {
        panic!("{err}")
    };
    // The first empty class is n = 1: location (0, 0), identity "6 mm".
    assert_eq!(*class, 1);
    assert_eq!(location, "x[0]=0 mm, y[0]=-1 mm");
    assert_eq!(identity, "\"6 mm\"");
    assert_eq!(*others, 12 - 3);
    names(&err, &labels);
}

#[test]
fn the_test_split_may_miss_classes() {
    let (_g, dir) = written(1);
    let ds = Dataset::read(&dir).unwrap();
    // Test holds classes 1 and 5 of 6.
    assert_eq!(
        ds.missing_classes(Split::Test),
        [0, 2, 3, 4].map(JointClass).to_vec()
    );
    assert!(ds.missing_classes(Split::Train).is_empty());
    assert_eq!(ds.taps_per_class(Split::Test), vec![0, 2, 0, 0, 0, 1]);
    // An empty test split is fine too.
    let mut ds = ds;
    ds.test = ContactSet::empty(2, 3);
    let root = tempfile::tempdir().unwrap();
    ds.write(&root.path().join("d"), TapDtype::F32).unwrap();
    assert_eq!(Dataset::read(&root.path().join("d")).unwrap(), ds);
}

#[test]
fn dataset_new_checks_shapes_and_classes() {
    let good = dataset(1);
    let m = manifest(1);
    let wrong_shape = ContactSet::new(3, 3, vec![0.0; 9], vec![JointClass(0)]).unwrap();
    let err = Dataset::new(m.clone(), good.train.clone(), wrong_shape).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::ContactShape {
                what: "samples",
                expected: 2,
                found: 3,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(err.file(), Some(Path::new("test/taps.npy")));

    let out_of_range = ContactSet::new(2, 3, vec![0.0; 6], vec![JointClass(6)]).unwrap();
    let err = Dataset::new(m.clone(), good.train.clone(), out_of_range).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::ClassOutOfRange {
                tap: 0,
                class: 6,
                count: 6,
                ..
            }
        ),
        "{err}"
    );

    let sparse = ContactSet::new(2, 3, vec![0.0; 6], vec![JointClass(2)]).unwrap();
    let err = Dataset::new(m.clone(), sparse, good.test.clone()).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::EmptyClass {
                class: 0,
                others: 4,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(err.file(), Some(Path::new("train/labels.npy")));

    let mut bad = m;
    bad.sample_rate_hz = f64::NAN;
    let err = Dataset::new(bad, good.train.clone(), good.test.clone()).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::ManifestField {
                field: "sample_rate_hz",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn unwritable_output_paths_are_errors_naming_the_path() {
    let root = tempfile::tempdir().unwrap();
    let blocker = root.path().join("plain-file");
    fs::write(&blocker, "not a directory").unwrap();
    let out = blocker.join("ds");
    let err = dataset(1).write(&out, TapDtype::F64).unwrap_err();
    assert!(matches!(err, DataError::Io { .. }), "{err}");
    names(&err, &out);
    assert_eq!(fs::read_to_string(&blocker).unwrap(), "not a directory");

    // A regular file where the dataset should go is not replaced.
    let err = dataset(1).write(&blocker, TapDtype::F64).unwrap_err();
    assert!(matches!(err, DataError::OutputNotDataset { .. }), "{err}");
    assert_eq!(fs::read_to_string(&blocker).unwrap(), "not a directory");
}

#[test]
fn rewriting_replaces_a_dataset_and_failures_keep_the_old_one() {
    let (_g, dir) = written(1);
    let mut ds = Dataset::read(&dir).unwrap();
    let before = fs::read(Split::Train.taps_file(&dir)).unwrap();
    // A value beyond f32 cannot be written as F32: error, old dataset untouched.
    let mut values = ds.train.values().to_vec();
    values[5] = 1e300;
    ds.train = ContactSet::new(2, 3, values, ds.train.classes().to_vec()).unwrap();
    let err = ds.write(&dir, TapDtype::F32).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::NotRepresentable {
                tap: 0,
                sample: 1,
                channel: 2,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(fs::read(Split::Train.taps_file(&dir)).unwrap(), before);
    // As F64 it replaces the old dataset, leaving no temporary siblings.
    ds.write(&dir, TapDtype::F64).unwrap();
    assert_eq!(Dataset::read(&dir).unwrap(), ds);
    let siblings: Vec<_> = fs::read_dir(dir.parent().unwrap()).unwrap().collect();
    assert_eq!(siblings.len(), 1);
}
