//! Reading a dataset directory, checking everything against the manifest.

use std::path::Path;

use abp_core::{ClassSpace, ContactSet};

use crate::npy_read::{OpenNpy, Want};
use crate::validate::{
    check_finite, check_labels_shape, check_lengths, check_no_empty, check_taps_shape,
    counts_per_class, decode_labels,
};
use crate::{Dataset, MANIFEST_FILE, Manifest, Result, Split};

impl Dataset {
    /// Reads and checks the dataset in `dir` (layout in `docs/dataset-format.md`).
    ///
    /// Every error names the file and what is wrong: a missing, unparsable or invalid
    /// manifest; an array that is not `.npy`, truncated, Fortran-ordered, of the wrong
    /// dtype, rank or shape; a label out of range (row, column, axis); taps and labels of
    /// different lengths; a NaN or infinite sample (tap, sample, channel); or a joint class
    /// without training taps (see the empty-class policy on [`Dataset`]).
    pub fn read(dir: &Path) -> Result<Dataset> {
        Ok(Self::read_with(dir, |_, _| ())?.0)
    }

    /// [`Dataset::read`], running `on_train` on the checked training split while the
    /// test split is still being read (for example to train a model on it: the two
    /// overlap on two cores), and returning its result with the dataset.
    ///
    /// `on_train` runs only when the training split was read and passed its checks.
    /// Errors are those of [`Dataset::read`], in the same order (the training split's
    /// first); `on_train`'s result is dropped when the test split fails.
    pub fn read_with<T: Send>(
        dir: &Path,
        on_train: impl FnOnce(&ClassSpace, &ContactSet) -> T + Send,
    ) -> Result<(Dataset, T)> {
        let manifest_file = dir.join(MANIFEST_FILE);
        let manifest = Manifest::read(&manifest_file)?;
        let space = manifest.check(&manifest_file)?;
        // The two splits are read at the same time (each one file pair, converted to
        // `f64`); errors are reported as if read one after the other: the training
        // split's first.
        let (train, test) = std::thread::scope(|scope| {
            let test = scope.spawn(|| read_split(dir, Split::Test, &manifest, &space));
            let train = read_split(dir, Split::Train, &manifest, &space).and_then(|train| {
                check_no_empty(
                    &Split::Train.labels_file(dir),
                    &space,
                    &counts_per_class(&space, train.classes()),
                )?;
                let done = on_train(&space, &train);
                Ok((train, done))
            });
            let test = test
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (train, test)
        });
        let (train, done) = train?;
        let test = test?;
        Ok((
            Dataset {
                manifest,
                space,
                train,
                test,
            },
            done,
        ))
    }
}

/// Reads one split's taps and labels; shapes are checked before any data is read.
pub(crate) fn read_split(
    dir: &Path,
    split: Split,
    manifest: &Manifest,
    space: &ClassSpace,
) -> Result<ContactSet> {
    let labels_file = split.labels_file(dir);
    let taps_file = split.taps_file(dir);
    let labels = OpenNpy::open(&labels_file, Want::Int)?;
    check_labels_shape(&labels_file, labels.shape(), space)?;
    let taps = OpenNpy::open(&taps_file, Want::Float)?;
    check_taps_shape(&taps_file, taps.shape(), manifest)?;
    check_lengths(&taps_file, taps.shape()[0], &labels_file, labels.shape()[0])?;
    let classes = decode_labels(&labels_file, space, &labels.read_i64()?)?;
    // Finiteness is checked while converting (the contact set trusts that check); the
    // positions only for a bad file.
    let values = taps.read_f64_finite()?;
    if values.first_non_finite().is_some() {
        check_finite(
            &taps_file,
            values.values(),
            manifest.samples,
            manifest.channels,
        )?;
    }
    Ok(ContactSet::from_finite(
        manifest.samples,
        manifest.channels,
        values,
        classes,
    )?)
}
