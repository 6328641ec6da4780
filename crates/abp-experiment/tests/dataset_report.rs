//! `write_dataset_report` on small synthetic datasets with 0, 1 and 2 location axes.

use std::fs;
use std::path::Path;

use abp_core::{ContactSet, Identity, LocationAxis};
use abp_data::{Dataset, Manifest, TapDtype};
use abp_experiment::ExperimentError;
use abp_experiment::dataset_report::{
    ACCURACY_CSV, ACCURACY_SVG, DatasetReportOptions, REPORT_HTML, SWEEP_SVG, TAPS_SVG, TapSummary,
    write_dataset_report,
};
use rand::RngExt;

const SAMPLES: usize = 6;
const CHANNELS: usize = 3;

/// How tap values depend on the class.
#[derive(Clone, Copy)]
enum Signal {
    /// Channel 0 is the location index, channel 1 the identity index, channel 2 a ramp:
    /// every class has its own bins.
    Separable,
    /// Uniform noise, independent of the class.
    Noise,
    /// Values near +-f64::MAX (valid f64 data whose ranges overflow a naive span).
    Huge,
}

/// A dataset over `axes` (class counts, steps 1 mm and 0.4 mm), recorded as in
/// paper 000: for each class of the last axis, a sweep along the first; `taps` per class.
fn dataset(
    axes: &[usize],
    values: bool,
    taps: usize,
    test_taps: usize,
    signal: Signal,
    seed: u64,
) -> Dataset {
    let location: Vec<LocationAxis> = axes
        .iter()
        .enumerate()
        .map(|(a, &n)| {
            LocationAxis::new(["x", "y", "z"][a], "mm", 0.0, [1.0, 0.4, 2.0][a], n).unwrap()
        })
        .collect();
    let labels: Vec<String> = ["4 mm", "6 mm", "8 mm"].map(String::from).to_vec();
    let identity = if values {
        Identity::new(
            "diameter",
            Some("mm".into()),
            labels,
            Some(vec![4.0, 6.0, 8.0]),
        )
        .unwrap()
    } else {
        Identity::labelled("object", ["cup", "ball"]).unwrap()
    };
    let manifest = Manifest {
        name: "synthetic".into(),
        channels: CHANNELS,
        samples: SAMPLES,
        sample_rate_hz: 50.0,
        location,
        identity,
        description: Some("test data".into()),
        sensor: None,
        provenance: None,
    };
    let space = manifest.class_space().unwrap();
    let grid = space.location().clone();
    // Recording order: identity, then the last axis slowest, the first axis fastest.
    let mut order: Vec<usize> = (0..grid.len()).collect();
    order.sort_by_key(|&l| {
        let mut key: Vec<usize> = grid.coords(l);
        key.reverse();
        key
    });
    let make = |per_class: usize, split: u64| {
        let mut rng = abp_core::stream_rng(seed, &[split]);
        let mut set = ContactSet::empty(SAMPLES, CHANNELS);
        for i in 0..space.n_id() {
            for &l in &order {
                for _ in 0..per_class {
                    let mut v = Vec::with_capacity(SAMPLES * CHANNELS);
                    for s in 0..SAMPLES {
                        match signal {
                            Signal::Separable => v.extend([l as f64, i as f64, s as f64]),
                            Signal::Noise => {
                                v.extend((0..CHANNELS).map(|_| rng.random_range(-1.0..1.0)))
                            }
                            Signal::Huge => v.extend((0..CHANNELS).map(|k| {
                                let sign = if (l + i + s + k) % 2 == 0 { 1.0 } else { -1.0 };
                                sign * 1.7e308 * rng.random_range(0.9..1.0)
                            })),
                        }
                    }
                    let c = abp_core::Contact::new(SAMPLES, CHANNELS, v).unwrap();
                    set.push(c.as_ref(), space.joint(l, i)).unwrap();
                }
            }
        }
        set
    };
    Dataset::new(manifest, make(taps, 1), make(test_taps, 2)).unwrap()
}

fn write(ds: &Dataset, dir: &Path) {
    ds.write(dir, TapDtype::F64).unwrap();
}

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn two_axes_report_every_file_and_perfect_accuracy_on_separable_data() {
    let tmp = tempfile::tempdir().unwrap();
    let (data, out) = (tmp.path().join("data"), tmp.path().join("out"));
    write(&dataset(&[5, 3], true, 4, 2, Signal::Separable, 1), &data);
    let report = write_dataset_report(&data, &out, &DatasetReportOptions::default()).unwrap();
    for f in [SWEEP_SVG, TAPS_SVG, ACCURACY_SVG, ACCURACY_CSV, REPORT_HTML] {
        assert!(
            report.files.contains(&out.join(f)),
            "{f} missing from {:?}",
            report.files
        );
        assert!(
            fs::metadata(out.join(f)).unwrap().len() > 100,
            "{f} is (nearly) empty"
        );
    }
    assert_eq!(report.files.last(), Some(&out.join(REPORT_HTML)));
    let html = fs::read_to_string(out.join(REPORT_HTML)).unwrap();
    for f in [SWEEP_SVG, TAPS_SVG, ACCURACY_SVG] {
        assert!(html.contains(&format!("src=\"{f}\"")), "{f} not shown");
    }
    assert!(
        html.contains("identity accuracy") && html.contains("test data"),
        "{html}"
    );
    let svg = fs::read_to_string(out.join(SWEEP_SVG)).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("ch 2"),
        "legend missing"
    );
    // The paper-like recording order: each sweep along x ends where y changes.
    assert_eq!(report.tick_axis, Some(1));

    let acc = report.accuracy.as_ref().unwrap();
    assert_eq!(acc.overall.taps, 5 * 3 * 3 * 2);
    assert_eq!(acc.overall.identity_accuracy(), Some(1.0));
    assert_eq!(acc.overall.location_accuracy(), Some(1.0));
    assert_eq!(acc.overall.location_mae(0), Some(0.0));
    assert_eq!(acc.overall.location_mae(1), Some(0.0));
    assert!((acc.chance.identity_accuracy - 1.0 / 3.0).abs() < 1e-12);
    assert!((acc.chance.location_accuracy - 1.0 / 15.0).abs() < 1e-12);
    // x: 5 classes of 1 mm, mean over uniform truth and guess (n^2 - 1) / 3n = 1.6 mm; y: 3 of 0.4 mm = 0.4 * 8/9.
    assert!(
        (acc.chance.location_mae[0] - 1.6).abs() < 1e-12,
        "{:?}",
        acc.chance
    );
    assert!(
        (acc.chance.location_mae[1] - 0.4 * 8.0 / 9.0).abs() < 1e-12,
        "{:?}",
        acc.chance
    );
    assert!(
        (acc.chance.identity_error - 16.0 / 9.0).abs() < 1e-12,
        "{:?}",
        acc.chance
    );

    let (header, rows) = csv_rows(&out.join(ACCURACY_CSV));
    assert_eq!(rows.len(), 15);
    let (x, y, taps, id_acc, mae_y) = (
        column(&header, "x_mm"),
        column(&header, "y_mm"),
        column(&header, "taps"),
        column(&header, "identity_accuracy"),
        column(&header, "mae_y_mm"),
    );
    for name in [
        "loc",
        "identity_error",
        "location_accuracy",
        "mae_x_mm",
        "chance_mae_x_mm",
        "chance_mae_y_mm",
    ] {
        column(&header, name);
    }
    assert_eq!((rows[4][x].as_str(), rows[4][y].as_str()), ("1", "0.4"));
    for row in &rows {
        assert_eq!(row[taps], "6");
        assert_eq!(row[id_acc], "1");
        assert_eq!(row[mae_y], "0");
    }
    let text = report.to_string();
    assert!(
        text.contains("identity accuracy: 100.0% (chance 33.3%)"),
        "{text}"
    );
    assert!(
        text.contains(&out.join(REPORT_HTML).display().to_string()),
        "{text}"
    );
}

#[test]
fn one_axis_report_with_mean_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let (data, out) = (tmp.path().join("data"), tmp.path().join("out"));
    write(&dataset(&[6], false, 3, 2, Signal::Separable, 2), &data);
    let options = DatasetReportOptions {
        identity: 1,
        summary: TapSummary::Mean,
        ..Default::default()
    };
    let report = write_dataset_report(&data, &out, &options).unwrap();
    for f in [SWEEP_SVG, TAPS_SVG, ACCURACY_SVG, ACCURACY_CSV, REPORT_HTML] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let svg = fs::read_to_string(out.join(SWEEP_SVG)).unwrap();
    assert!(
        svg.contains("ball") && svg.contains("mean value"),
        "identity or summary not shown"
    );
    // With one axis, the first axis is the only one that changes.
    assert_eq!(report.tick_axis, Some(0));
    let acc = report.accuracy.as_ref().unwrap();
    assert_eq!(acc.overall.identity_accuracy(), Some(1.0));
    assert_eq!(acc.confusion, vec![12, 0, 0, 12]);
    let (header, rows) = csv_rows(&out.join(ACCURACY_CSV));
    assert_eq!(rows.len(), 6);
    assert!(!header.contains(&"y_mm".to_string()));
    assert_eq!(rows[5][column(&header, "x_mm")], "5");
    assert_eq!(rows[5][column(&header, "identity_error")], "0");
}

#[test]
fn zero_axes_skip_the_sweep_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let (data, out) = (tmp.path().join("data"), tmp.path().join("out"));
    write(&dataset(&[], true, 4, 3, Signal::Separable, 3), &data);
    let report = write_dataset_report(&data, &out, &DatasetReportOptions::default()).unwrap();
    assert!(!out.join(SWEEP_SVG).exists() && !out.join(ACCURACY_SVG).exists());
    assert!(out.join(TAPS_SVG).is_file() && out.join(REPORT_HTML).is_file());
    assert_eq!(report.tick_axis, None);
    assert_eq!(
        report
            .accuracy
            .as_ref()
            .unwrap()
            .overall
            .identity_accuracy(),
        Some(1.0)
    );
    let (header, rows) = csv_rows(&out.join(ACCURACY_CSV));
    assert_eq!(
        header,
        [
            "loc",
            "taps",
            "identity_accuracy",
            "identity_error",
            "location_accuracy"
        ]
    );
    assert_eq!(rows, vec![vec!["0", "9", "1", "0", "1"]]);
    let html = fs::read_to_string(out.join(REPORT_HTML)).unwrap();
    assert!(!html.contains(SWEEP_SVG) && html.contains(TAPS_SVG));
}

#[test]
fn pure_noise_is_near_chance() {
    let tmp = tempfile::tempdir().unwrap();
    let (data, out) = (tmp.path().join("data"), tmp.path().join("out"));
    write(&dataset(&[4], false, 10, 40, Signal::Noise, 4), &data);
    let options = DatasetReportOptions {
        model: abp_model::HistogramParams {
            bins: 10,
            ..Default::default()
        },
        ..Default::default()
    };
    let report = write_dataset_report(&data, &out, &options).unwrap();
    let acc = report.accuracy.unwrap();
    assert_eq!(acc.overall.taps, 4 * 2 * 40);
    let id = acc.overall.identity_accuracy().unwrap();
    let loc = acc.overall.location_accuracy().unwrap();
    assert!(
        (id - 0.5).abs() < 0.1,
        "identity accuracy {id} is not near chance 0.5"
    );
    assert!(
        (loc - 0.25).abs() < 0.1,
        "location accuracy {loc} is not near chance 0.25"
    );
    let mae = acc.overall.location_mae(0).unwrap();
    assert!(
        (mae - acc.chance.location_mae[0]).abs() < 0.3,
        "x error {mae} vs chance {}",
        acc.chance.location_mae[0]
    );
}

#[test]
fn an_empty_test_split_reports_no_accuracy() {
    let tmp = tempfile::tempdir().unwrap();
    let (data, out) = (tmp.path().join("data"), tmp.path().join("out"));
    write(&dataset(&[3, 2], true, 2, 0, Signal::Separable, 5), &data);
    let report = write_dataset_report(&data, &out, &DatasetReportOptions::default()).unwrap();
    assert!(report.accuracy.is_none());
    assert!(!out.join(ACCURACY_CSV).exists() && !out.join(ACCURACY_SVG).exists());
    assert!(out.join(SWEEP_SVG).is_file() && out.join(REPORT_HTML).is_file());
    assert!(report.to_string().contains("no test taps"), "{report}");
}

#[test]
fn errors_name_the_dataset_the_output_and_the_option() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    let missing = tmp.path().join("no-such-dataset");
    let err = write_dataset_report(
        &missing,
        &tmp.path().join("out"),
        &DatasetReportOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("no-such-dataset"), "{err}");
    assert!(
        !tmp.path().join("out").exists(),
        "no output folder for a failed read"
    );

    write(&dataset(&[3], true, 2, 1, Signal::Separable, 6), &data);
    let file = tmp.path().join("plain-file");
    fs::write(&file, b"x").unwrap();
    let under = file.join("out");
    let err = write_dataset_report(&data, &under, &DatasetReportOptions::default()).unwrap_err();
    assert!(matches!(err, ExperimentError::Io { .. }), "{err}");
    assert!(err.to_string().contains("plain-file"), "{err}");

    let options = DatasetReportOptions {
        identity: 3,
        ..Default::default()
    };
    let err = write_dataset_report(&data, &tmp.path().join("out"), &options).unwrap_err();
    assert!(
        matches!(
            err,
            ExperimentError::InvalidConfig {
                field: "identity",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn values_near_the_largest_f64_are_plotted_without_hanging() {
    // `dataset report` spun forever in the axis computation on such data (issue 15).
    let tmp = tempfile::tempdir().unwrap();
    let (data, out) = (tmp.path().join("data"), tmp.path().join("out"));
    write(&dataset(&[4], true, 3, 2, Signal::Huge, 5), &data);
    let report = write_dataset_report(&data, &out, &DatasetReportOptions::default()).unwrap();
    assert!(out.join(REPORT_HTML).exists(), "{:?}", report.files);
    for f in report
        .files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "svg"))
    {
        let text = fs::read_to_string(f).unwrap();
        assert!(!text.contains("NaN"), "{}", f.display());
    }
}
