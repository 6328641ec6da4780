//! `inspect` reports contents and collects problems instead of stopping at the first.

use crate::common::written;
use abp_data::{DataError, MAX_PROBLEMS_PER_FILE, Split, inspect, write_npy_f64, write_npy_i64};

#[test]
fn a_valid_dataset_reports_classes_counts_and_ranges() {
    let (_g, dir) = written(2);
    let report = inspect(&dir);
    assert!(report.is_ok(), "{report}");
    let space = report.space.as_ref().unwrap();
    assert_eq!(space.len(), 12);
    let train = &report.splits[0];
    assert_eq!(train.split, Split::Train);
    assert_eq!(train.n_taps, Some(13));
    assert_eq!(train.taps_dtype.as_deref(), Some("'<f8'"));
    assert_eq!(train.labels_dtype.as_deref(), Some("'<i8'"));
    let c = train.count_stats().unwrap();
    assert_eq!((c.min, c.max), (1, 2));
    assert!((c.mean - 13.0 / 12.0).abs() < 1e-12);
    // Train values are v*0.5 - 1 for v in 0..78, channel k holds v = 3j + k.
    assert_eq!(train.channels.len(), 3);
    assert_eq!(train.channels[0].min, -1.0);
    assert_eq!(train.channels[2].max, 77.0 * 0.5 - 1.0);
    let test = &report.splits[1];
    assert_eq!(test.empty_classes().len(), 10);

    let text = report.to_string();
    for needle in [
        "name: tiny",
        "classes: 12 joint = 6 location(s) x 2 identities",
        "axis y: 2 classes, origin -1 mm, step 0.5 mm",
        "identity diameter: \"4 mm\", \"6 mm\" (values 4, 6 mm)",
        "train: 13 taps",
        "taps per class: min 1, max 2, mean 1.08",
        "classes with zero taps: none",
        "classes with zero taps (10):",
        "x[0]=0 mm, y[0]=-1 mm; diameter \"4 mm\"",
        "ch   2:",
        "checksum: xxh3-64:",
        "OK: no problems found",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
}

#[test]
fn problems_in_every_file_are_collected() {
    let (_g, dir) = written(1);
    // Train: 7 taps; two NaNs and two bad label rows; test: wrong channel count.
    let mut values = vec![0.0; 7 * 6];
    values[0] = f64::NAN;
    values[41] = f64::INFINITY;
    write_npy_f64(&Split::Train.taps_file(&dir), &[7, 2, 3], &values).unwrap();
    let labels = [0, 0, 0, 1, 1, 0, 1, 1, 9, 0, 2, 5, 2, 1];
    write_npy_i64(&Split::Train.labels_file(&dir), &[7, 2], &labels).unwrap();
    write_npy_f64(&Split::Test.taps_file(&dir), &[3, 2, 4], &[0.0; 24]).unwrap();

    let report = inspect(&dir);
    let kinds: Vec<&str> = report
        .problems
        .iter()
        .map(|p| match p {
            DataError::NonFinite { .. } => "nonfinite",
            DataError::LabelOutOfRange { .. } => "label",
            DataError::EmptyClass { .. } => "empty",
            DataError::ShapeMismatch {
                what: "channels", ..
            } => "channels",
            other => panic!("unexpected {other}"),
        })
        .collect();
    assert_eq!(
        kinds,
        [
            "nonfinite",
            "nonfinite",
            "label",
            "label",
            "empty",
            "channels"
        ],
        "{report}"
    );
    // Rows 4 (x=9) and 5 (identity 5) are skipped; (x=2, "4 mm") = class 4 has no tap.
    assert!(matches!(
        report.problems[4],
        DataError::EmptyClass { class: 4, .. }
    ));
    assert_eq!(report.splits[0].non_finite, 2);
    let text = report.to_string();
    assert!(text.contains("6 problem(s):"), "{text}");
    assert!(text.contains("non-finite values: 2"), "{text}");
}

#[test]
fn repeated_problems_are_capped_per_file() {
    let (_g, dir) = written(1);
    write_npy_f64(&Split::Train.taps_file(&dir), &[7, 2, 3], &[f64::NAN; 42]).unwrap();
    let report = inspect(&dir);
    assert_eq!(report.problems.len(), MAX_PROBLEMS_PER_FILE);
    assert_eq!(report.problems_not_listed, 42 - MAX_PROBLEMS_PER_FILE);
    assert_eq!(report.problem_count(), 42);
    assert!(report.to_string().contains("and 32 more not listed"));
}
