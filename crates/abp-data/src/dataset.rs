//! A dataset in memory: manifest, class space and the train/test contact sets.

use std::path::Path;

use abp_core::{ClassSpace, ContactSet, JointClass};

use crate::validate::{check_no_empty, counts_per_class, describe, empty_classes};
use crate::{DataError, MANIFEST_FILE, Manifest, Result, Split};

/// A checked dataset: a manifest, its class space and both splits.
///
/// **Empty-class policy:** every joint class must have at least one *training* tap
/// (a model cannot be fitted to a class it has never seen), so [`Dataset::new`],
/// [`Dataset::read`] and [`Dataset::write`] reject a training split with an empty class,
/// naming it by its location coordinates and identity label. The *test* split may lack
/// classes; [`Dataset::missing_classes`] lists them so that a sweep that needs every
/// class can reject the dataset itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// What the arrays mean.
    pub manifest: Manifest,
    /// The class space built from the manifest.
    pub space: ClassSpace,
    /// Training contacts.
    pub train: ContactSet,
    /// Test contacts.
    pub test: ContactSet,
}

impl Dataset {
    /// Builds and checks a dataset (see [`Dataset::check`]).
    pub fn new(manifest: Manifest, train: ContactSet, test: ContactSet) -> Result<Self> {
        let space = manifest.class_space()?;
        let dataset = Self {
            manifest,
            space,
            train,
            test,
        };
        dataset.check()?;
        Ok(dataset)
    }

    /// Checks the dataset: a valid manifest whose class space equals `space`, contacts of
    /// the manifest's `samples x channels`, joint classes inside the space, and no empty
    /// training class. Errors name the file each value would be written to, relative to
    /// the dataset directory.
    pub fn check(&self) -> Result<()> {
        self.check_in(Path::new(""))
    }

    /// [`Dataset::check`] with errors naming files under `dir`.
    pub(crate) fn check_in(&self, dir: &Path) -> Result<()> {
        let manifest_file = dir.join(MANIFEST_FILE);
        let space = self.manifest.check(&manifest_file)?;
        if space != self.space {
            return Err(DataError::ManifestField {
                file: manifest_file,
                field: "location",
                reason: "and `identity` do not match the dataset's class space".into(),
            });
        }
        for split in Split::ALL {
            let set = self.split(split);
            let taps_file = split.taps_file(dir);
            for (what, expected, found) in [
                ("samples", self.manifest.samples, set.samples()),
                ("channels", self.manifest.channels, set.channels()),
            ] {
                if expected != found {
                    return Err(DataError::ContactShape {
                        file: taps_file,
                        what,
                        expected,
                        found,
                    });
                }
            }
            if let Some((tap, class)) = set
                .classes()
                .iter()
                .enumerate()
                .find(|(_, c)| c.0 >= space.len())
            {
                return Err(DataError::ClassOutOfRange {
                    file: split.labels_file(dir),
                    tap,
                    class: class.0,
                    count: space.len(),
                });
            }
        }
        check_no_empty(
            &Split::Train.labels_file(dir),
            &self.space,
            &self.taps_per_class(Split::Train),
        )
    }

    /// The contacts of `split`.
    pub fn split(&self, split: Split) -> &ContactSet {
        match split {
            Split::Train => &self.train,
            Split::Test => &self.test,
        }
    }

    /// Number of taps of each joint class in `split` (`result[n]`).
    pub fn taps_per_class(&self, split: Split) -> Vec<usize> {
        counts_per_class(&self.space, self.split(split).classes())
    }

    /// Joint classes with no tap in `split`, ascending (always empty for `Train` on a
    /// checked dataset).
    pub fn missing_classes(&self, split: Split) -> Vec<JointClass> {
        empty_classes(&self.taps_per_class(split))
    }

    /// A readable name of joint class `n`, e.g. `x[3]=3 mm, y[2]=0.8 mm; diameter "6 mm"`.
    pub fn describe_class(&self, n: JointClass) -> String {
        let (location, identity) = describe(&self.space, n);
        let name = &self.space.identity().name;
        if location.is_empty() {
            format!("{name} {identity}")
        } else {
            format!("{location}; {name} {identity}")
        }
    }
}
