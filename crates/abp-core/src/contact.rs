//! Contacts: one tap or grasp is a `samples x channels` time series `z = {s_k(j)}`
//! (000 Sec. III), stored sample-major (`values[j * channels + k]`), the same
//! layout as a C-order `[samples, channels]` array.

use crate::{ClassSpace, CoreError, JointClass, Result};

/// A borrowed contact: `samples x channels` finite values, sample-major.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRef<'a> {
    samples: usize,
    channels: usize,
    values: &'a [f64],
}

impl<'a> ContactRef<'a> {
    /// Wraps `values` (sample-major) as a contact, checking shape and finiteness.
    pub fn new(samples: usize, channels: usize, values: &'a [f64]) -> Result<Self> {
        check_values(samples, channels, values)?;
        Ok(Self {
            samples,
            channels,
            values,
        })
    }

    /// Number of time samples `N_samples`.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Number of channels `N_channels`.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// All values, sample-major.
    pub fn values(&self) -> &'a [f64] {
        self.values
    }

    /// Value `s_k(j)` of channel `k` at sample `j`.
    pub fn at(&self, sample: usize, channel: usize) -> f64 {
        self.values[sample * self.channels + channel]
    }

    /// Copies into an owned contact.
    pub fn to_owned(&self) -> Contact {
        Contact {
            samples: self.samples,
            channels: self.channels,
            values: self.values.to_vec(),
        }
    }
}

/// Position of the first NaN or infinite value, if any.
///
/// Checks blocks without an early exit (so the check vectorises: a dataset of millions
/// of samples is checked at memory speed), then searches only a block that failed.
pub fn first_non_finite(values: &[f64]) -> Option<usize> {
    const BLOCK: usize = 1024;
    values.chunks(BLOCK).enumerate().find_map(|(b, chunk)| {
        let all_finite = chunk.iter().fold(true, |ok, v| ok & v.is_finite());
        if all_finite {
            None
        } else {
            chunk
                .iter()
                .position(|v| !v.is_finite())
                .map(|p| b * BLOCK + p)
        }
    })
}

fn check_values(samples: usize, channels: usize, values: &[f64]) -> Result<()> {
    let expected = samples * channels;
    if values.len() != expected || samples == 0 || channels == 0 {
        return Err(CoreError::ShapeMismatch {
            expected,
            found: values.len(),
        });
    }
    if let Some(pos) = first_non_finite(values) {
        return Err(CoreError::NonFiniteSample {
            sample: pos / channels,
            channel: pos % channels,
            value: values[pos],
        });
    }
    Ok(())
}

/// An owned contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    samples: usize,
    channels: usize,
    values: Vec<f64>,
}

impl Contact {
    /// Builds a contact from sample-major values, checking shape and finiteness.
    pub fn new(samples: usize, channels: usize, values: Vec<f64>) -> Result<Self> {
        check_values(samples, channels, &values)?;
        Ok(Self {
            samples,
            channels,
            values,
        })
    }

    /// Borrowed view.
    pub fn as_ref(&self) -> ContactRef<'_> {
        ContactRef {
            samples: self.samples,
            channels: self.channels,
            values: &self.values,
        }
    }

    /// Number of time samples.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// All values, sample-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Consumes the contact, returning its values.
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }
}

/// Sample values known to be finite: appended block by block, each block checked as it
/// is appended (while it is still in cache), so a [`ContactSet`] built from them
/// ([`ContactSet::from_finite`]) needs no second pass over them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FiniteValues {
    values: Vec<f64>,
    /// Position of the first NaN or infinite value appended, if any.
    first_bad: Option<usize>,
}

impl FiniteValues {
    /// No values yet, room for `n` without reallocating.
    ///
    /// # Errors
    /// When `n` values cannot be allocated.
    pub fn with_capacity(n: usize) -> std::result::Result<Self, std::collections::TryReserveError> {
        let mut values = Vec::new();
        values.try_reserve_exact(n)?;
        Ok(Self {
            values,
            first_bad: None,
        })
    }

    /// Appends `block` and checks it.
    pub fn extend(&mut self, block: impl IntoIterator<Item = f64>) {
        let from = self.values.len();
        self.values.extend(block);
        if self.first_bad.is_none() {
            self.first_bad = first_non_finite(&self.values[from..]).map(|p| from + p);
        }
    }

    /// Position of the first NaN or infinite value, if any.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.first_bad
    }

    /// The values, in order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

impl From<Vec<f64>> for FiniteValues {
    /// Checks `values` in one pass.
    fn from(values: Vec<f64>) -> Self {
        let first_bad = first_non_finite(&values);
        Self { values, first_bad }
    }
}

/// A labelled set of contacts of one shape (a dataset split), stored contiguously.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSet {
    samples: usize,
    channels: usize,
    values: Vec<f64>,
    classes: Vec<JointClass>,
}

impl ContactSet {
    /// An empty set of contacts of shape `samples x channels`.
    pub fn empty(samples: usize, channels: usize) -> Self {
        Self {
            samples,
            channels,
            values: Vec::new(),
            classes: Vec::new(),
        }
    }

    /// Builds a set from contiguous values (`[n, samples, channels]`, C order) and one
    /// joint class per contact, checking shape and finiteness.
    pub fn new(
        samples: usize,
        channels: usize,
        values: Vec<f64>,
        classes: Vec<JointClass>,
    ) -> Result<Self> {
        Self::from_finite(samples, channels, values.into(), classes)
    }

    /// [`ContactSet::new`] from values checked while they were collected: the same
    /// checks and errors, without a second pass over the values.
    pub fn from_finite(
        samples: usize,
        channels: usize,
        values: FiniteValues,
        classes: Vec<JointClass>,
    ) -> Result<Self> {
        let FiniteValues { values, first_bad } = values;
        let per = samples * channels;
        let expected = per * classes.len();
        if values.len() != expected || per == 0 {
            return Err(CoreError::ShapeMismatch {
                expected,
                found: values.len(),
            });
        }
        if let Some(pos) = first_bad {
            let within = pos % per;
            return Err(CoreError::NonFiniteSample {
                sample: within / channels,
                channel: within % channels,
                value: values[pos],
            });
        }
        Ok(Self {
            samples,
            channels,
            values,
            classes,
        })
    }

    /// Appends a contact of class `class`.
    pub fn push(&mut self, contact: ContactRef<'_>, class: JointClass) -> Result<()> {
        if contact.samples != self.samples || contact.channels != self.channels {
            return Err(CoreError::ShapeMismatch {
                expected: self.samples * self.channels,
                found: contact.samples * contact.channels,
            });
        }
        self.values.extend_from_slice(contact.values);
        self.classes.push(class);
        Ok(())
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.classes.len()
    }

    /// Whether the set holds no contact.
    pub fn is_empty(&self) -> bool {
        self.classes.is_empty()
    }

    /// Samples per contact.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Channels per contact.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Contact `t`.
    ///
    /// # Panics
    /// If `t >= len()` (checked first: in release arithmetic the offset of a
    /// huge `t` would wrap round to a real contact).
    pub fn contact(&self, t: usize) -> ContactRef<'_> {
        assert!(
            t < self.len(),
            "contact {t} of a {}-contact set",
            self.len()
        );
        let per = self.samples * self.channels;
        ContactRef {
            samples: self.samples,
            channels: self.channels,
            values: &self.values[t * per..(t + 1) * per],
        }
    }

    /// Joint class label of contact `t`.
    pub fn class(&self, t: usize) -> JointClass {
        self.classes[t]
    }

    /// All joint class labels.
    pub fn classes(&self) -> &[JointClass] {
        &self.classes
    }

    /// All values, `[n, samples, channels]` C order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Iterates `(contact, class)` pairs.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (ContactRef<'_>, JointClass)> + '_ {
        (0..self.len()).map(|t| (self.contact(t), self.classes[t]))
    }

    /// Indices of the contacts of each joint class of `space` (`result[n]`).
    pub fn indices_by_class(&self, space: &ClassSpace) -> Vec<Vec<usize>> {
        let mut by = vec![Vec::new(); space.len()];
        for (t, c) in self.classes.iter().enumerate() {
            if let Some(list) = by.get_mut(c.0) {
                list.push(t);
            }
        }
        by
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// The blocked scan finds exactly the first bad value a plain search finds, for
        /// bad values anywhere, including across block edges.
        #[test]
        fn first_non_finite_is_the_first_bad_position(
            len in 0usize..5000,
            bad in proptest::collection::vec((0usize..5000, 0u8..3), 0..4),
        ) {
            let mut values: Vec<f64> = (0..len).map(|i| i as f64 * 0.25 - 7.0).collect();
            for (pos, kind) in bad {
                if pos < len {
                    values[pos] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][kind as usize];
                }
            }
            let plain = values.iter().position(|v| !v.is_finite());
            prop_assert_eq!(first_non_finite(&values), plain);
        }
    }

    proptest! {
        /// Values checked block by block give the set (or the error) of the one-pass check.
        #[test]
        fn sets_from_checked_blocks_equal_checked_sets(
            taps in 1usize..40,
            block in 1usize..50,
            bad in proptest::collection::vec((0usize..240, 0u8..3), 0..3),
        ) {
            let mut values: Vec<f64> = (0..taps * 6).map(|i| i as f64 * 0.5 - 3.0).collect();
            for (pos, kind) in bad {
                if pos < values.len() {
                    values[pos] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][kind as usize];
                }
            }
            let classes = vec![JointClass(0); taps];
            let mut blocks = FiniteValues::with_capacity(values.len()).unwrap();
            for chunk in values.chunks(block) {
                blocks.extend(chunk.iter().copied());
            }
            prop_assert_eq!(blocks.first_non_finite(), first_non_finite(&values));
            let a = ContactSet::from_finite(2, 3, blocks, classes.clone());
            let b = ContactSet::new(2, 3, values, classes);
            prop_assert_eq!(format!("{a:?}"), format!("{b:?}"));
        }
    }

    /// `2^63 * 2` wraps to 0 in release arithmetic: without the check this
    /// would be contact 0.
    #[test]
    #[should_panic(expected = "contact 9223372036854775808 of a 2-contact set")]
    fn a_contact_index_whose_offset_overflows_is_past_the_end() {
        let set = ContactSet::new(1, 2, vec![0.0; 4], vec![JointClass(0); 2]).unwrap();
        assert_eq!(set.contact(1).values().len(), 2);
        let _ = set.contact(usize::MAX / 2 + 1);
    }

    #[test]
    fn contacts_are_sample_major_and_checked() {
        let c = Contact::new(2, 3, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!(c.as_ref().at(1, 0), 3.0);
        assert!(Contact::new(2, 3, vec![0.0; 5]).is_err());
        let err = Contact::new(2, 2, vec![0.0, 0.0, f64::NAN, 0.0]).unwrap_err();
        assert!(
            matches!(
                err,
                CoreError::NonFiniteSample {
                    sample: 1,
                    channel: 0,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn sets_slice_contacts() {
        let mut set = ContactSet::empty(1, 2);
        set.push(
            Contact::new(1, 2, vec![1.0, 2.0]).unwrap().as_ref(),
            JointClass(3),
        )
        .unwrap();
        set.push(
            Contact::new(1, 2, vec![3.0, 4.0]).unwrap().as_ref(),
            JointClass(1),
        )
        .unwrap();
        assert_eq!(set.len(), 2);
        assert_eq!(set.contact(1).values(), &[3.0, 4.0]);
        assert_eq!(set.class(0), JointClass(3));
        assert!(
            set.push(
                Contact::new(2, 1, vec![0.0, 0.0]).unwrap().as_ref(),
                JointClass(0)
            )
            .is_err()
        );
    }
}
