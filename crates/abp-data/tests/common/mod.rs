//! Shared builders for the integration tests.
#![allow(dead_code, unreachable_pub)] // each test binary uses a different subset

use std::path::{Path, PathBuf};

use abp_core::{ContactSet, Identity, JointClass, LocationAxis};
use abp_data::{Dataset, Manifest, TapDtype};

/// A manifest with axes `x` (3 classes) and optionally `y` (2 classes), 2 identities,
/// 2 samples x 3 channels.
pub fn manifest(n_axes: usize) -> Manifest {
    let axes = [
        LocationAxis::new("x", "mm", 0.0, 1.0, 3).unwrap(),
        LocationAxis::new("y", "mm", -1.0, 0.5, 2).unwrap(),
    ];
    Manifest {
        name: "tiny".into(),
        channels: 3,
        samples: 2,
        sample_rate_hz: 50.0,
        location: axes[..n_axes].to_vec(),
        identity: Identity::new(
            "diameter",
            Some("mm".into()),
            vec!["4 mm".into(), "6 mm".into()],
            Some(vec![4.0, 6.0]),
        )
        .unwrap(),
        description: None,
        sensor: None,
        provenance: None,
    }
}

/// A valid dataset: every class once in train (plus one extra), three test taps.
pub fn dataset(n_axes: usize) -> Dataset {
    let m = manifest(n_axes);
    let n = m.class_space().unwrap().len();
    let per = m.samples * m.channels;
    let mut classes: Vec<JointClass> = (0..n).map(JointClass).collect();
    classes.push(JointClass(0));
    let values = (0..classes.len() * per)
        .map(|v| v as f64 * 0.5 - 1.0)
        .collect();
    let train = ContactSet::new(m.samples, m.channels, values, classes).unwrap();
    let test_classes = vec![JointClass(1), JointClass(n - 1), JointClass(1)];
    let values = (0..3 * per).map(|v| (v as f64).sin()).collect();
    let test = ContactSet::new(m.samples, m.channels, values, test_classes).unwrap();
    Dataset::new(m, train, test).unwrap()
}

/// Writes `dataset(n_axes)` into a fresh temporary directory; returns (guard, dataset dir).
pub fn written(n_axes: usize) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ds");
    dataset(n_axes).write(&dir, TapDtype::F64).unwrap();
    (root, dir)
}

/// An `.npy` v1.0 file exactly as numpy writes it (header padded to 64 bytes with spaces
/// and a newline).
pub fn numpy_file(dict: &str, data: &[u8]) -> Vec<u8> {
    let mut text = dict.as_bytes().to_vec();
    while !(10 + text.len() + 1).is_multiple_of(64) {
        text.push(b' ');
    }
    text.push(b'\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(text.len() as u16).to_le_bytes());
    out.extend_from_slice(&text);
    out.extend_from_slice(data);
    out
}

/// Writes a numpy-style file with `descr`, `fortran_order` and `shape` (a Python tuple).
pub fn write_raw(path: &Path, descr: &str, fortran: bool, shape: &str, data: &[u8]) {
    let dict = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    std::fs::write(path, numpy_file(&dict, data)).unwrap();
}
