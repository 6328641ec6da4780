//! Inspection of a dataset directory: what it holds and every problem found, for
//! `cargo xtask dataset info DIR`. Unlike [`Dataset::read`](crate::Dataset::read) it keeps
//! going after a problem and collects as many as it can.

use std::path::{Path, PathBuf};

use abp_core::{ClassSpace, JointClass};

use crate::npy_read::{OpenNpy, Want};
use crate::validate::{
    check_labels_shape, check_lengths, check_no_empty, check_taps_shape, counts_per_class,
    decode_row, empty_classes, non_finite,
};
use crate::{DataError, MANIFEST_FILE, Manifest, Split, checksum};

/// Problems of one kind in one file (bad label rows, non-finite values) listed at most.
pub const MAX_PROBLEMS_PER_FILE: usize = 10;

/// What [`inspect`] found in a dataset directory.
#[derive(Debug)]
pub struct InspectReport {
    /// The directory inspected.
    pub dir: PathBuf,
    /// The manifest, if it parsed (even when its values are invalid).
    pub manifest: Option<Manifest>,
    /// The class space, if the manifest is valid.
    pub space: Option<ClassSpace>,
    /// [`checksum`] of the directory, if every file could be read.
    pub checksum: Option<String>,
    /// One report per split, train first.
    pub splits: Vec<SplitReport>,
    /// Every problem found, in discovery order; empty means [`Dataset::read`](crate::Dataset::read) succeeds.
    pub problems: Vec<DataError>,
    /// Further problems of a kind already listed [`MAX_PROBLEMS_PER_FILE`] times in a file.
    pub problems_not_listed: usize,
}

/// What one split holds.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitReport {
    /// The split.
    pub split: Split,
    /// Dtype of `taps.npy`, e.g. `'<f4'`, if its header is readable.
    pub taps_dtype: Option<String>,
    /// Dtype of `labels.npy`, if its header is readable.
    pub labels_dtype: Option<String>,
    /// Taps in `taps.npy`, if its header is readable.
    pub n_taps: Option<u64>,
    /// Taps per joint class (`[n]`, valid label rows only), if the labels are usable.
    pub taps_per_class: Option<Vec<usize>>,
    /// Value statistics per channel over finite values, if the taps are usable.
    pub channels: Vec<ChannelStats>,
    /// Number of NaN or infinite values in `taps.npy`.
    pub non_finite: usize,
}

/// Statistics of one channel over the finite values of a split.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelStats {
    /// Smallest value (`+inf` when `count == 0`).
    pub min: f64,
    /// Largest value (`-inf` when `count == 0`).
    pub max: f64,
    /// Mean value (`NaN` when `count == 0`).
    pub mean: f64,
    /// Number of finite values.
    pub count: u64,
}

/// Minimum, maximum and mean of the taps per joint class.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CountStats {
    /// Fewest taps of a class.
    pub min: usize,
    /// Most taps of a class.
    pub max: usize,
    /// Mean taps per class.
    pub mean: f64,
}

impl SplitReport {
    fn new(split: Split) -> Self {
        Self {
            split,
            taps_dtype: None,
            labels_dtype: None,
            n_taps: None,
            taps_per_class: None,
            channels: Vec::new(),
            non_finite: 0,
        }
    }

    /// Min/max/mean taps per joint class, if the labels were usable.
    pub fn count_stats(&self) -> Option<CountStats> {
        let counts = self.taps_per_class.as_ref()?;
        let min = *counts.iter().min()?;
        let max = *counts.iter().max()?;
        let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
        Some(CountStats { min, max, mean })
    }

    /// Joint classes with no tap (empty if the labels were unusable).
    pub fn empty_classes(&self) -> Vec<JointClass> {
        self.taps_per_class
            .as_deref()
            .map(empty_classes)
            .unwrap_or_default()
    }
}

impl InspectReport {
    /// Whether no problem was found.
    pub fn is_ok(&self) -> bool {
        self.problems.is_empty() && self.problems_not_listed == 0
    }

    /// Total number of problems, listed or not.
    pub fn problem_count(&self) -> usize {
        self.problems.len() + self.problems_not_listed
    }
}

/// Inspects the dataset in `dir`, collecting every problem it can instead of stopping at
/// the first. Never fails: unreadable parts are reported as problems.
pub fn inspect(dir: &Path) -> InspectReport {
    let mut report = InspectReport {
        dir: dir.to_path_buf(),
        manifest: None,
        space: None,
        checksum: None,
        splits: Vec::new(),
        problems: Vec::new(),
        problems_not_listed: 0,
    };
    let manifest_file = dir.join(MANIFEST_FILE);
    match read_manifest(&manifest_file) {
        Ok(m) => {
            match m.check(&manifest_file) {
                Ok(space) => report.space = Some(space),
                Err(e) => report.problems.push(e),
            }
            report.manifest = Some(m);
        }
        Err(e) => report.problems.push(e),
    }
    for split in Split::ALL {
        let split_report = inspect_split(dir, split, &mut report);
        report.splits.push(split_report);
    }
    report.checksum = checksum(dir).ok();
    report
}

/// Parses the manifest without checking its values.
fn read_manifest(file: &Path) -> crate::Result<Manifest> {
    DataError::check_regular(file)?;
    let text = std::fs::read_to_string(file).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => DataError::ManifestMissing {
            file: file.to_path_buf(),
        },
        _ => DataError::io(file, "read", e),
    })?;
    Manifest::from_ron(&text, file)
}

/// Caps problems of one kind in one file at [`MAX_PROBLEMS_PER_FILE`].
struct Capped<'a> {
    report: &'a mut InspectReport,
    listed: usize,
}

impl Capped<'_> {
    fn push(&mut self, e: DataError) {
        if self.listed < MAX_PROBLEMS_PER_FILE {
            self.report.problems.push(e);
            self.listed += 1;
        } else {
            self.report.problems_not_listed += 1;
        }
    }
}

fn inspect_split(dir: &Path, split: Split, report: &mut InspectReport) -> SplitReport {
    let mut out = SplitReport::new(split);
    let labels_file = split.labels_file(dir);
    let taps_file = split.taps_file(dir);
    let space = report.space.clone();

    // Labels: usable when the header is readable and (given a space) the shape fits.
    let mut label_rows = None;
    match OpenNpy::open(&labels_file, Want::Int) {
        Ok(npy) => {
            out.labels_dtype = Some(npy.descr());
            let shape = npy.shape().to_vec();
            let shape_ok = match &space {
                Some(space) => match check_labels_shape(&labels_file, &shape, space) {
                    Ok(()) => true,
                    Err(e) => {
                        report.problems.push(e);
                        false
                    }
                },
                None => false,
            };
            match npy.read_i64() {
                Ok(values) if shape_ok => label_rows = Some((shape, values)),
                Ok(_) => {}
                Err(e) => report.problems.push(e),
            }
        }
        Err(e) => report.problems.push(e),
    }

    // Taps.
    let mut taps_len = None;
    match OpenNpy::open(&taps_file, Want::Float) {
        Ok(npy) => {
            out.taps_dtype = Some(npy.descr());
            let shape = npy.shape().to_vec();
            if let Some(m) = &report.manifest
                && let Err(e) = check_taps_shape(npy.path(), &shape, m)
            {
                report.problems.push(e);
            }
            if shape.len() == 3 {
                out.n_taps = Some(shape[0]);
                taps_len = Some(shape[0]);
                match npy.read_f64() {
                    Ok(values) => {
                        let (samples, channels) = (shape[1] as usize, shape[2] as usize);
                        out.channels = channel_stats(&values, channels);
                        let mut capped = Capped {
                            report: &mut *report,
                            listed: 0,
                        };
                        for (tap, sample, channel, value) in non_finite(&values, samples, channels)
                        {
                            out.non_finite += 1;
                            capped.push(DataError::NonFinite {
                                file: taps_file.clone(),
                                tap,
                                sample,
                                channel,
                                value,
                            });
                        }
                    }
                    Err(e) => report.problems.push(e),
                }
            } else if report.manifest.is_none() {
                report.problems.push(DataError::WrongRank {
                    file: taps_file.clone(),
                    expected: 3,
                    layout: crate::validate::TAPS_LAYOUT,
                    found: shape,
                });
            }
        }
        Err(e) => report.problems.push(e),
    }

    if let (Some(space), Some((shape, values))) = (&space, &label_rows) {
        if let Some(taps) = taps_len
            && let Err(e) = check_lengths(&taps_file, taps, &labels_file, shape[0])
        {
            report.problems.push(e);
        }
        let width = space.location().n_axes() + 1;
        let mut classes = Vec::with_capacity(values.len() / width);
        let mut capped = Capped {
            report: &mut *report,
            listed: 0,
        };
        for (row, v) in values.chunks_exact(width).enumerate() {
            match decode_row(&labels_file, space, row, v) {
                Ok(c) => classes.push(c),
                Err(e) => capped.push(e),
            }
        }
        let counts = counts_per_class(space, &classes);
        if split == Split::Train
            && let Err(e) = check_no_empty(&labels_file, space, &counts)
        {
            report.problems.push(e);
        }
        out.taps_per_class = Some(counts);
    }
    out
}

/// Per-channel statistics over the finite values of a `[n, samples, channels]` array
/// (none without values, so a header's channel count alone never sizes an allocation).
fn channel_stats(values: &[f64], channels: usize) -> Vec<ChannelStats> {
    if values.is_empty() {
        return Vec::new();
    }
    let mut stats = vec![
        ChannelStats {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            mean: 0.0,
            count: 0,
        };
        channels
    ];
    let mut sums = vec![0.0; channels];
    for row in values.chunks_exact(channels) {
        for ((s, sum), &v) in stats.iter_mut().zip(&mut sums).zip(row) {
            if v.is_finite() {
                s.min = s.min.min(v);
                s.max = s.max.max(v);
                *sum += v;
                s.count += 1;
            }
        }
    }
    for (k, (s, sum)) in stats.iter_mut().zip(sums).enumerate() {
        s.mean = if s.count == 0 {
            f64::NAN
        } else if sum.is_finite() {
            sum / s.count as f64
        } else {
            // The plain sum overflowed (values near f64::MAX): a running mean
            // stays between the channel's min and max.
            running_mean(values.chunks_exact(channels).map(|row| row[k]))
        };
    }
    stats
}

/// The mean of the finite values of `values`, updated one value at a time
/// (`m += v/n - m/n`: every term is finite, so it never overflows).
fn running_mean(values: impl Iterator<Item = f64>) -> f64 {
    let mut mean = 0.0;
    let mut n = 0.0;
    for v in values.filter(|v| v.is_finite()) {
        n += 1.0;
        mean += v / n - mean / n;
    }
    mean
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_stats_skip_non_finite_values() {
        let v = [1.0, 10.0, 3.0, f64::NAN, -1.0, 20.0];
        let s = channel_stats(&v, 2);
        assert_eq!(
            (s[0].min, s[0].max, s[0].mean, s[0].count),
            (-1.0, 3.0, 1.0, 3)
        );
        assert_eq!(
            (s[1].min, s[1].max, s[1].mean, s[1].count),
            (10.0, 20.0, 15.0, 2)
        );
    }

    #[test]
    fn channel_means_near_the_largest_double_stay_finite() {
        let big = f64::MAX * 0.9;
        let v = [big, -big, big, big, big, 1.0];
        let s = channel_stats(&v, 2);
        assert!(s[0].mean.is_finite() && s[1].mean.is_finite(), "{s:?}");
        assert!((s[0].mean - big).abs() <= big * 1e-12, "{}", s[0].mean);
        assert!((s[1].mean - 1.0 / 3.0).abs() <= 1e-12, "{}", s[1].mean);
    }

    proptest::proptest! {
        #[test]
        fn running_mean_agrees_with_the_plain_mean(v in proptest::collection::vec(-1e6f64..1e6, 1..50)) {
            let plain = v.iter().sum::<f64>() / v.len() as f64;
            let running = running_mean(v.iter().copied());
            proptest::prop_assert!((plain - running).abs() <= 1e-6, "{plain} vs {running}");
        }
    }

    #[test]
    fn missing_directory_collects_every_missing_file() {
        let dir = tempfile::tempdir().unwrap();
        let report = inspect(&dir.path().join("nothing"));
        assert!(!report.is_ok());
        // manifest + 2 files per split.
        assert_eq!(report.problems.len(), 5, "{report}");
        assert!(matches!(
            report.problems[0],
            DataError::ManifestMissing { .. }
        ));
        assert!(report.checksum.is_none());
    }
}
