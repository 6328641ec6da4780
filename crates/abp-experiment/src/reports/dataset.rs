//! `cargo xtask dataset report DIR`: what a dataset looks like and how separable its
//! classes are from one contact — the sweep and tap overview figures of paper 000
//! Sec. IV (Figs. 3-4), and the single-contact accuracy of the histogram model per
//! location, in an offline HTML page with sibling SVG figures and `accuracy.csv`.

mod accuracy;
mod options;
mod plots;
mod summary;
mod sweep;
mod table;
mod traces;

use std::path::Path;

use abp_data::Dataset;

pub use accuracy::{Accuracy, Chance, Tally, chance_axis_error, single_contact_accuracy};
pub use options::{DatasetReportOptions, TapSummary};
pub use summary::DatasetReport;
pub use table::ACCURACY_CSV;

use crate::Result;
use crate::error::io_err;
use plots::{Summaries, accuracy_figure, sweep_figure, taps_figure};

/// File name of the Fig. 3-like sweep figure (only with location axes).
pub const SWEEP_SVG: &str = "fig3_sweep.svg";
/// File name of the Fig. 4-like tap overview figure.
pub const TAPS_SVG: &str = "fig4_taps.svg";
/// File name of the accuracy-per-location figure (only with location axes and test taps).
pub const ACCURACY_SVG: &str = "accuracy.svg";
/// File name of the HTML page.
pub const REPORT_HTML: &str = "dataset_report.html";

/// A physical value for titles and text: rounded to 9 decimals, shortest form
/// (`1.2`, not `1.2000000000000002`).
fn pretty(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 { "0".into() } else { r.to_string() }
}

/// Reads the dataset in `dataset_dir` and writes its report into `out_dir` (created if
/// needed; files are replaced atomically):
///
/// - [`SWEEP_SVG`] (with location axes): for identity `options.identity`, the per-tap
///   [`TapSummary`] of every channel of the training taps along the first location axis
///   at the lowest class of the others, and single taps at the start, middle and end
///   (paper 000 Fig. 3);
/// - [`TAPS_SVG`]: one panel per identity, every training tap in recording order, with
///   vertical lines where the least often changing location axis changes (paper 000
///   Fig. 4: the limits of each horizontal sweep);
/// - [`ACCURACY_CSV`] and [`ACCURACY_SVG`] (with test taps): a histogram model
///   (`options.model`) trained on the training split decides each test tap by its
///   maximum-likelihood joint class; identity accuracy and location error overall and
///   per location class, against chance ([`single_contact_accuracy`]);
/// - [`REPORT_HTML`]: the figures and the summary tables.
///
/// # Errors
/// Dataset errors name the file (a missing folder is a missing `manifest.ron` under it);
/// [`ExperimentError::InvalidConfig`](crate::ExperimentError::InvalidConfig) for an
/// identity out of range, model errors for bad parameters;
/// [`ExperimentError::Io`](crate::ExperimentError::Io) naming `out_dir` or the file that
/// cannot be written.
pub fn write_dataset_report(
    dataset_dir: &Path,
    out_dir: &Path,
    options: &DatasetReportOptions,
) -> Result<DatasetReport> {
    let dataset = Dataset::read(dataset_dir)?;
    let params = options.check(dataset.space.n_id())?;
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    let accuracy = if dataset.test.is_empty() {
        None
    } else {
        Some(single_contact_accuracy(
            &dataset.space,
            &dataset.train,
            &dataset.test,
            &params,
        )?)
    };
    let summaries = Summaries {
        space: &dataset.space,
        set: &dataset.train,
        values: options.summary.of_set(&dataset.train),
        summary: options.summary,
        sample_rate_hz: dataset.manifest.sample_rate_hz,
    };
    let mut files = Vec::new();
    let path = out_dir.join(SWEEP_SVG);
    if sweep_figure(&path, &summaries, options.identity)? {
        files.push(path);
    }
    let path = out_dir.join(TAPS_SVG);
    let tick_axis = taps_figure(&path, &summaries)?;
    files.push(path);
    if let Some(acc) = &accuracy {
        let path = out_dir.join(ACCURACY_CSV);
        crate::output::write_atomic(&path, &table::accuracy_csv(&dataset.space, acc)?)?;
        files.push(path);
        let path = out_dir.join(ACCURACY_SVG);
        if accuracy_figure(&path, &dataset.space, acc)? {
            files.push(path);
        }
    }
    files.push(out_dir.join(REPORT_HTML));
    let report = DatasetReport {
        dataset_dir: dataset_dir.to_path_buf(),
        out_dir: out_dir.to_path_buf(),
        train_taps: dataset.train.len(),
        test_taps: dataset.test.len(),
        identity: options.identity,
        summary: options.summary,
        tick_axis,
        accuracy,
        files,
        manifest: dataset.manifest,
        space: dataset.space,
    };
    crate::output::write_atomic(&out_dir.join(REPORT_HTML), report.html().as_bytes())?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    #[test]
    fn pretty_values_drop_rounding_noise() {
        assert_eq!(super::pretty(3.0 * 0.4), "1.2");
        assert_eq!(super::pretty(-0.0), "0");
        assert_eq!(super::pretty(12.0), "12");
        assert_eq!(super::pretty(0.125), "0.125");
    }
}
