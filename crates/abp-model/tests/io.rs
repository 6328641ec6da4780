//! Public-API tests of model files: exact round trip and load validation.

use std::path::Path;

use abp_core::{ClassSpace, ContactSet, Identity, JointClass, LocationAxis};
use abp_model::{BinRange, HistogramModel, HistogramParams, ModelError};

fn model() -> HistogramModel {
    let space = ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 0.5, 3).unwrap()],
        Identity::new(
            "d",
            Some("mm".into()),
            vec!["4".into(), "6".into()],
            Some(vec![4.0, 6.0]),
        )
        .unwrap(),
    )
    .unwrap();
    let (samples, channels) = (3, 2);
    let taps = 12;
    let values = (0..taps * samples * channels)
        .map(|i| (f64::from(i as u32) * 0.731).sin() * 3.0)
        .collect();
    let classes = (0..taps).map(|t| JointClass(t % space.len())).collect();
    let train = ContactSet::new(samples, channels, values, classes).unwrap();
    let params = HistogramParams {
        bins: 7,
        epsilon: 0.013,
        range: BinRange::Global,
    };
    HistogramModel::train(&space, &train, &params.check().unwrap()).unwrap()
}

fn saved(dir: &Path) -> (HistogramModel, std::path::PathBuf, Vec<u8>) {
    let model = model();
    let path = dir.join("model.abph");
    model.save(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    (model, path, bytes)
}

fn load_bytes(path: &Path, bytes: &[u8]) -> ModelError {
    std::fs::write(path, bytes).unwrap();
    HistogramModel::load(path).unwrap_err()
}

#[test]
fn round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let (model, path, _) = saved(dir.path());
    let back = HistogramModel::load(&path).unwrap();
    assert_eq!(back, model);
    let bits = |m: &HistogramModel| {
        m.log_table()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&back), bits(&model));
    assert_eq!(back.params().epsilon().to_bits(), 0.013f64.to_bits());
    // no temporary file is left behind
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1);
    // overwriting works
    back.save(&path).unwrap();
    assert_eq!(HistogramModel::load(&path).unwrap(), model);
}

#[test]
fn truncated_files_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let (_, path, bytes) = saved(dir.path());
    let err = load_bytes(&path, &bytes[..bytes.len() - 3]);
    assert!(
        matches!(&err, ModelError::Truncated { expected, found, .. } if *expected == bytes.len() && *found == bytes.len() - 3),
        "{err}"
    );
    assert!(err.to_string().contains("model.abph"), "{err}");
    let err = load_bytes(&path, &bytes[..15]);
    assert!(matches!(err, ModelError::Truncated { .. }), "{err}");
    let err = load_bytes(&path, &bytes[..40]);
    assert!(matches!(err, ModelError::Truncated { .. }), "{err}");
    let mut longer = bytes.clone();
    longer.push(0);
    let err = load_bytes(&path, &longer);
    assert!(matches!(err, ModelError::TrailingBytes { .. }), "{err}");
}

#[test]
fn bad_magic_and_version_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let (_, path, bytes) = saved(dir.path());
    let mut bad = bytes.clone();
    bad[0] = b'X';
    let err = load_bytes(&path, &bad);
    assert!(matches!(err, ModelError::BadMagic { .. }), "{err}");
    let err = load_bytes(&path, b"AB");
    assert!(matches!(err, ModelError::BadMagic { .. }), "{err}");
    let mut bad = bytes.clone();
    bad[8] = 9;
    let err = load_bytes(&path, &bad);
    assert!(
        matches!(
            err,
            ModelError::UnsupportedVersion {
                found: 9,
                supported: 1,
                ..
            }
        ),
        "{err}"
    );
    let err = HistogramModel::load(&dir.path().join("missing.abph")).unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }), "{err}");
    assert!(err.to_string().contains("missing.abph"), "{err}");
}

#[test]
fn corrupt_contents_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let (model, path, bytes) = saved(dir.path());
    let floats = model.log_table().len() + 2 * model.channels();
    let payload = bytes.len() - 8 * floats;

    // a NaN in the last table entry
    let mut bad = bytes.clone();
    let at = bytes.len() - 8;
    bad[at..].copy_from_slice(&f64::NAN.to_le_bytes());
    let err = load_bytes(&path, &bad);
    assert!(matches!(err, ModelError::BadLogProb { .. }), "{err}");

    // a changed (finite, negative) entry breaks normalisation
    let mut bad = bytes.clone();
    bad[at..].copy_from_slice(&(-0.01f64).to_le_bytes());
    let err = load_bytes(&path, &bad);
    assert!(matches!(err, ModelError::NotNormalised { .. }), "{err}");

    // lower edge of channel 0 above its upper edge
    let mut bad = bytes.clone();
    bad[payload..payload + 8].copy_from_slice(&1e9f64.to_le_bytes());
    let err = load_bytes(&path, &bad);
    assert!(
        matches!(err, ModelError::BadRange { channel: 0, .. }),
        "{err}"
    );

    // an unparsable header
    let mut bad = bytes.clone();
    bad[20] = b'#';
    let err = load_bytes(&path, &bad);
    assert!(matches!(err, ModelError::BadHeader { .. }), "{err}");

    // header announcing an invalid bin count
    let header_len = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
    let header = std::str::from_utf8(&bytes[20..20 + header_len]).unwrap();
    assert!(header.contains("bins:7"), "{header}");
    let mut bad = bytes[..20].to_vec();
    bad.extend_from_slice(header.replace("bins:7", "bins:1").as_bytes());
    bad.extend_from_slice(&bytes[20 + header_len..]);
    let err = load_bytes(&path, &bad);
    assert!(
        matches!(
            err,
            ModelError::BadHeaderField {
                field: "params",
                ..
            }
        ),
        "{err}"
    );
}
