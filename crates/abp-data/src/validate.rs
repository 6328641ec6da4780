//! Checks shared by [`Dataset::read`](crate::Dataset::read), [`Dataset::new`](crate::Dataset::new)
//! and [`inspect`](crate::inspect): array shapes against the manifest, label rows,
//! finiteness, and the empty-class policy.

use std::path::Path;

use abp_core::{ClassSpace, JointClass};

use crate::{DataError, Manifest, Result};

/// Meaning of the taps array dimensions.
pub(crate) const TAPS_LAYOUT: &str = "[n_taps, samples, channels]";
/// Meaning of the labels array dimensions.
pub(crate) const LABELS_LAYOUT: &str = "[n_taps, n_axes + 1]";

/// Checks a taps shape `[n_taps, samples, channels]` against the manifest.
pub(crate) fn check_taps_shape(file: &Path, shape: &[u64], manifest: &Manifest) -> Result<()> {
    if shape.len() != 3 {
        return Err(DataError::WrongRank {
            file: file.to_path_buf(),
            expected: 3,
            layout: TAPS_LAYOUT,
            found: shape.to_vec(),
        });
    }
    for (axis, what, expected) in [
        (1, "samples", manifest.samples),
        (2, "channels", manifest.channels),
    ] {
        if shape[axis] != expected as u64 {
            return Err(DataError::ShapeMismatch {
                file: file.to_path_buf(),
                axis,
                what,
                expected: expected as u64,
                found: shape[axis],
            });
        }
    }
    Ok(())
}

/// Checks a labels shape `[n_taps, n_axes + 1]` against the class space.
pub(crate) fn check_labels_shape(file: &Path, shape: &[u64], space: &ClassSpace) -> Result<()> {
    if shape.len() != 2 {
        return Err(DataError::WrongRank {
            file: file.to_path_buf(),
            expected: 2,
            layout: LABELS_LAYOUT,
            found: shape.to_vec(),
        });
    }
    let columns = space.location().n_axes() as u64 + 1;
    if shape[1] != columns {
        return Err(DataError::ShapeMismatch {
            file: file.to_path_buf(),
            axis: 1,
            what: "n_axes + 1",
            expected: columns,
            found: shape[1],
        });
    }
    Ok(())
}

/// Checks that taps and labels hold the same number of taps.
pub(crate) fn check_lengths(
    taps_file: &Path,
    taps: u64,
    labels_file: &Path,
    labels: u64,
) -> Result<()> {
    if taps != labels {
        return Err(DataError::LengthMismatch {
            taps_file: taps_file.to_path_buf(),
            labels_file: labels_file.to_path_buf(),
            taps,
            labels,
        });
    }
    Ok(())
}

/// Decodes label row `row` (`[c_0, .., c_{A-1}, identity]`) into its joint class.
pub(crate) fn decode_row(
    file: &Path,
    space: &ClassSpace,
    row: usize,
    values: &[i64],
) -> Result<JointClass> {
    let grid = space.location();
    let n_axes = grid.n_axes();
    let mut l = 0;
    for (column, &value) in values.iter().enumerate() {
        let (name, count) = if column < n_axes {
            let axis = &grid.axes()[column];
            (&axis.name, axis.classes)
        } else {
            (&space.identity().name, space.n_id())
        };
        let class = usize::try_from(value).ok().filter(|&c| c < count);
        let Some(class) = class else {
            return Err(DataError::LabelOutOfRange {
                file: file.to_path_buf(),
                row,
                column,
                axis: name.clone(),
                value,
                count,
            });
        };
        if column < n_axes {
            l += class * grid.stride(column);
        } else {
            return Ok(space.joint(l, class));
        }
    }
    // Only reached with a row shorter than n_axes + 1, which shape checks exclude.
    Err(DataError::ShapeMismatch {
        file: file.to_path_buf(),
        axis: 1,
        what: "n_axes + 1",
        expected: n_axes as u64 + 1,
        found: values.len() as u64,
    })
}

/// Decodes all label rows, stopping at the first bad entry.
pub(crate) fn decode_labels(
    file: &Path,
    space: &ClassSpace,
    values: &[i64],
) -> Result<Vec<JointClass>> {
    let width = space.location().n_axes() + 1;
    values
        .chunks_exact(width)
        .enumerate()
        .map(|(row, v)| decode_row(file, space, row, v))
        .collect()
}

/// Label rows (`[c_0, .., c_{A-1}, identity]`, flattened) of joint classes.
pub(crate) fn encode_labels(space: &ClassSpace, classes: &[JointClass]) -> Vec<i64> {
    let n_axes = space.location().n_axes();
    let mut out = Vec::with_capacity(classes.len() * (n_axes + 1));
    for &n in classes {
        let l = space.loc_of(n);
        for a in 0..n_axes {
            out.push(space.location().coord(l, a) as i64);
        }
        out.push(space.id_of(n) as i64);
    }
    out
}

/// Positions `(tap, sample, channel, value)` of non-finite values of a `[n, samples, channels]` array.
pub(crate) fn non_finite(
    values: &[f64],
    samples: usize,
    channels: usize,
) -> impl Iterator<Item = (usize, usize, usize, f64)> + '_ {
    let per = (samples * channels).max(1);
    let channels = channels.max(1);
    values
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.is_finite())
        .map(move |(pos, &v)| (pos / per, (pos % per) / channels, pos % channels, v))
}

/// The first non-finite value as an error naming `file`.
pub(crate) fn check_finite(
    file: &Path,
    values: &[f64],
    samples: usize,
    channels: usize,
) -> Result<()> {
    // The vectorised scan first; the positions only for a file that has a bad value.
    if abp_core::first_non_finite(values).is_none() {
        return Ok(());
    }
    match non_finite(values, samples, channels).next() {
        Some((tap, sample, channel, value)) => Err(DataError::NonFinite {
            file: file.to_path_buf(),
            tap,
            sample,
            channel,
            value,
        }),
        None => Ok(()),
    }
}

/// Number of taps of each joint class (classes outside the space are not counted).
pub(crate) fn counts_per_class(space: &ClassSpace, classes: &[JointClass]) -> Vec<usize> {
    let mut counts = vec![0; space.len()];
    for c in classes {
        if let Some(k) = counts.get_mut(c.0) {
            *k += 1;
        }
    }
    counts
}

/// Joint classes with no tap.
pub(crate) fn empty_classes(counts: &[usize]) -> Vec<JointClass> {
    counts
        .iter()
        .enumerate()
        .filter(|(_, k)| **k == 0)
        .map(|(n, _)| JointClass(n))
        .collect()
}

/// A short decimal rendering of an axis coordinate (`0.8`, not `0.8000000000000002`).
fn short(value: f64) -> String {
    let text = format!("{value:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// The location of joint class `n` as `x[3]=3 mm, y[2]=0.8 mm` (empty with no axes),
/// and its identity label, quoted.
pub(crate) fn describe(space: &ClassSpace, n: JointClass) -> (String, String) {
    let l = space.loc_of(n);
    let location = space
        .location()
        .axes()
        .iter()
        .enumerate()
        .map(|(a, axis)| {
            let c = space.location().coord(l, a);
            format!("{}[{c}]={} {}", axis.name, short(axis.value(c)), axis.unit)
        })
        .collect::<Vec<_>>()
        .join(", ");
    let identity = format!("{:?}", space.identity().labels[space.id_of(n)]);
    (location, identity)
}

/// The empty-class policy: every joint class needs at least one training tap.
pub(crate) fn check_no_empty(file: &Path, space: &ClassSpace, counts: &[usize]) -> Result<()> {
    let empty = empty_classes(counts);
    match empty.first() {
        Some(&first) => {
            let (location, identity) = describe(space, first);
            Err(DataError::EmptyClass {
                file: file.to_path_buf(),
                class: first.0,
                location,
                identity,
                others: empty.len() - 1,
            })
        }
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> ClassSpace {
        abp_testkit::grid_space(&[3, 4], &["a", "b"])
    }

    #[test]
    fn label_rows_decode_location_major_and_encode_back() {
        let s = space();
        let f = Path::new("l.npy");
        // x=2, y=1, id=1 -> l = 2*4 + 1 = 9, n = 9*2 + 1 = 19.
        assert_eq!(decode_row(f, &s, 0, &[2, 1, 1]).unwrap(), JointClass(19));
        let all: Vec<JointClass> = (0..s.len()).map(JointClass).collect();
        let rows = encode_labels(&s, &all);
        assert_eq!(decode_labels(f, &s, &rows).unwrap(), all);
    }

    #[test]
    fn bad_label_entries_name_row_column_and_axis() {
        let s = space();
        let f = Path::new("l.npy");
        let rows = [0, 0, 0, 1, 4, 0];
        let err = decode_labels(f, &s, &rows).unwrap_err();
        assert!(
            matches!(&err, DataError::LabelOutOfRange { row: 1, column: 1, axis, value: 4, count: 4, .. } if axis == "y"),
            "{err}"
        );
        let err = decode_row(f, &s, 7, &[0, 0, -1]).unwrap_err();
        assert!(
            matches!(&err, DataError::LabelOutOfRange { row: 7, column: 2, axis, value: -1, .. } if axis == "rod"),
            "{err}"
        );
        let err = decode_row(f, &s, 0, &[i64::MIN, 0, 0]).unwrap_err();
        assert!(
            matches!(err, DataError::LabelOutOfRange { column: 0, .. }),
            "{err}"
        );
    }

    #[test]
    fn non_finite_positions_are_tap_sample_channel() {
        let mut v = vec![0.0; 2 * 3 * 4];
        v[12 + 4 + 3] = f64::NAN; // tap 1, sample 1, channel 3
        let err = check_finite(Path::new("t.npy"), &v, 3, 4).unwrap_err();
        assert!(
            matches!(
                err,
                DataError::NonFinite {
                    tap: 1,
                    sample: 1,
                    channel: 3,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn empty_classes_are_named_by_coordinates_and_label() {
        let s = space();
        let mut counts = vec![1; s.len()];
        counts[19] = 0;
        counts[3] = 0;
        let err = check_no_empty(Path::new("train/labels.npy"), &s, &counts).unwrap_err();
        // class 3: l = 1 -> x=0, y=1 (0.4 mm); id 1 = "b".
        let text = err.to_string();
        assert!(text.contains("x[0]=0 mm, y[1]=0.4 mm"), "{text}");
        assert!(text.contains("\"b\""), "{text}");
        assert!(text.contains("1 more"), "{text}");
        assert_eq!(describe(&s, JointClass(19)).0, "x[2]=2 mm, y[1]=0.4 mm");
        assert_eq!(short(0.4 * 3.0), "1.2");
    }
}
