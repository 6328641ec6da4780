//! Training: per-class, per-channel histograms of the training split, regularised and
//! normalised into `log P(b | c_n, k)` [P000 Eq. 1].

use abp_core::{ClassSpace, ContactSet, JointClass};

use crate::aligned::LineAligned;
use crate::binning::Binning;
use crate::{HistogramModel, ModelError, Result, ValidHistogramParams};

/// Refuses a model whose tables (`u32` counts and `f64` log-likelihoods, 12
/// bytes per class, channel and bin) would overflow `usize` or take more than
/// [`MAX_MODEL_BYTES`](crate::params::MAX_MODEL_BYTES).
fn check_table_size(classes: usize, channels: usize, bins: usize) -> Result<()> {
    let entries = (classes as u128) * (channels as u128) * (bins as u128);
    let bytes = entries * 12;
    if usize::try_from(entries).is_err() || bytes > crate::params::MAX_MODEL_BYTES {
        return Err(ModelError::InvalidParam {
            name: "bins",
            reason: format!(
                "{bins} bins x {channels} channels x {classes} classes need about {:.1} GiB of model tables, above the {} GiB limit",
                bytes as f64 / f64::from(1u32 << 30),
                crate::params::MAX_MODEL_BYTES >> 30
            ),
        });
    }
    Ok(())
}

impl HistogramModel {
    /// Trains the model on `train`, whose labels are joint classes of `space`.
    ///
    /// Bin edges come from the training values (per channel, or one global range, see
    /// [`BinRange`](crate::BinRange)). For joint class `c_n` and channel `k`, `h(b, k)` counts
    /// the training samples of that class and channel in bin `b`, and ([P000 Eq. 1]
    /// with the `h + epsilon` regulariser of Sec. III)
    ///
    /// `P(b | c_n, k) = (h(b, k) + epsilon) / sum_b' (h(b', k) + epsilon)`.
    ///
    /// # Errors
    /// [`ModelError::EmptyTrainingSet`] for an empty set, [`ModelError::ShapeMismatch`] for
    /// zero samples or channels, [`ModelError::ClassOutOfRange`] for a label outside `space`,
    /// and [`ModelError::EmptyClass`] when a joint class has no training contact.
    pub fn train(
        space: &ClassSpace,
        train: &ContactSet,
        params: &ValidHistogramParams,
    ) -> Result<Self> {
        if train.is_empty() {
            return Err(ModelError::EmptyTrainingSet);
        }
        let (samples, channels) = (train.samples(), train.channels());
        for (what, found) in [
            ("training samples", samples),
            ("training channels", channels),
        ] {
            if found == 0 {
                return Err(ModelError::ShapeMismatch {
                    what,
                    expected: 1,
                    found,
                });
            }
        }
        let n_classes = space.len();
        let bins = params.bins();
        check_table_size(n_classes, channels, bins)?;
        let binning = Binning::from_values(bins, channels, train.values(), params.range());

        // Counted class-major `[class][channel][bin]` so each contact's increments stay in
        // one small block; transposed into the `[channel][bin][class]` table below.
        let width = channels * bins;
        let mut per_class = vec![0usize; n_classes];
        let mut counts = vec![0u32; n_classes * width];
        for (t, (contact, class)) in train.iter().enumerate() {
            let n = class.0;
            if n >= n_classes {
                return Err(ModelError::ClassOutOfRange {
                    contact: t,
                    class: n,
                    classes: n_classes,
                });
            }
            per_class[n] += 1;
            let block = &mut counts[n * width..(n + 1) * width];
            for row in contact.values().chunks_exact(channels) {
                for (k, &v) in row.iter().enumerate() {
                    block[k * bins + binning.bin_of(k, v)] += 1;
                }
            }
        }
        if let Some(n) = per_class.iter().position(|&c| c == 0) {
            let class = JointClass(n);
            return Err(ModelError::EmptyClass {
                class: n,
                location: space.location().coords(space.loc_of(class)),
                identity: space.identity().labels[space.id_of(class)].clone(),
            });
        }

        // Denominator of [P000 Eq. 1]: every sample of the class lands in exactly one bin.
        let eps = params.epsilon();
        let log_total: Vec<f64> = per_class
            .iter()
            .map(|&c| ((c * samples) as f64 + bins as f64 * eps).ln())
            .collect();
        // Counts are small integers: tabulate `ln(h + eps)` once per distinct count.
        let max_count = counts.iter().copied().max().unwrap_or(0);
        let log_count: Vec<f64> = (0..=max_count).map(|h| (f64::from(h) + eps).ln()).collect();
        let mut log_table = LineAligned::zeros(counts.len());
        for (n, (block, &lt)) in counts.chunks_exact(width).zip(&log_total).enumerate() {
            for (kb, &h) in block.iter().enumerate() {
                log_table[kb * n_classes + n] = log_count[h as usize] - lt;
            }
        }
        tracing::debug!(
            classes = n_classes,
            channels,
            bins,
            contacts = train.len(),
            "trained histogram model"
        );
        Ok(Self {
            space: space.clone(),
            params: *params,
            samples,
            channels,
            binning,
            log_table,
        })
    }
}
