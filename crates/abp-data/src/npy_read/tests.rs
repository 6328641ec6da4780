use super::*;

/// An `.npy` v1.0 file exactly as numpy writes it: header padded with spaces and a
/// newline so that the data starts at a multiple of 64 bytes.
fn numpy_file(dict: &str, data: &[u8]) -> Vec<u8> {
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

fn write_tmp(bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.npy");
    std::fs::write(&path, bytes).unwrap();
    (dir, path)
}

#[test]
fn reads_a_numpy_written_f4_array() {
    let values: Vec<f32> = (0..24).map(|v| v as f32 * 0.5 - 3.0).collect();
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let bytes = numpy_file(
        "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 4), }",
        &data,
    );
    assert_eq!(bytes.len() % 64, 96 % 64, "data starts 64-aligned");
    let (_d, path) = write_tmp(&bytes);
    let (shape, read) = read_npy_f64(&path).unwrap();
    assert_eq!(shape, vec![2, 3, 4]);
    let expected: Vec<f64> = values.iter().map(|&v| f64::from(v)).collect();
    assert_eq!(read, expected);
}

#[test]
fn big_endian_files_of_every_dtype_read_as_their_values() {
    let floats = [1.5f64, -2.25, 1e300, f64::MIN_POSITIVE];
    let f8: Vec<u8> = floats.iter().flat_map(|v| v.to_be_bytes()).collect();
    let f4: Vec<u8> = floats
        .iter()
        .flat_map(|&v| (v as f32).to_be_bytes())
        .collect();
    let ints = [7i64, -3, i64::from(i32::MAX) + 1, i64::MIN];
    let i8: Vec<u8> = ints.iter().flat_map(|v| v.to_be_bytes()).collect();
    let i4: Vec<u8> = [7i32, -3, i32::MAX, i32::MIN]
        .iter()
        .flat_map(|v| v.to_be_bytes())
        .collect();
    let dict = |d: &str| format!("{{'descr': '{d}', 'fortran_order': False, 'shape': (4,), }}");
    let (_a, p) = write_tmp(&numpy_file(&dict(">f8"), &f8));
    assert_eq!(read_npy_f64(&p).unwrap().1, floats);
    let (_b, p) = write_tmp(&numpy_file(&dict(">f4"), &f4));
    let want: Vec<f64> = floats.iter().map(|&v| f64::from(v as f32)).collect();
    assert_eq!(read_npy_f64(&p).unwrap().1, want);
    let (_c, p) = write_tmp(&numpy_file(&dict(">i8"), &i8));
    assert_eq!(read_npy_i64(&p).unwrap().1, ints);
    let (_d, p) = write_tmp(&numpy_file(&dict(">i4"), &i4));
    assert_eq!(
        read_npy_i64(&p).unwrap().1,
        [7, -3, i64::from(i32::MAX), i64::from(i32::MIN)]
    );
}

#[test]
fn arrays_longer_than_one_read_block_arrive_whole_and_in_order() {
    let values: Vec<f32> = (0..40_000).map(|v| v as f32).collect();
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (40000,), }";
    let (_d, p) = write_tmp(&numpy_file(dict, &data));
    let read = read_npy_f64(&p).unwrap().1;
    assert!(read.iter().zip(&values).all(|(&r, &v)| r == f64::from(v)));
    assert_eq!(read.len(), values.len());
}

#[test]
fn reads_numpy_written_int_arrays_of_both_widths() {
    let data: Vec<u8> = [3i32, -1, 7].iter().flat_map(|v| v.to_le_bytes()).collect();
    let bytes = numpy_file(
        "{'descr': '<i4', 'fortran_order': False, 'shape': (3,), }",
        &data,
    );
    let (_d, path) = write_tmp(&bytes);
    assert_eq!(read_npy_i64(&path).unwrap(), (vec![3], vec![3, -1, 7]));
    let data: Vec<u8> = [5i64, 1 << 40]
        .iter()
        .flat_map(|v| v.to_be_bytes())
        .collect();
    let bytes = numpy_file(
        "{'descr': '>i8', 'fortran_order': False, 'shape': (1, 2), }",
        &data,
    );
    let (_d, path) = write_tmp(&bytes);
    assert_eq!(read_npy_i64(&path).unwrap(), (vec![1, 2], vec![5, 1 << 40]));
}

#[test]
fn fortran_order_is_rejected() {
    let bytes = numpy_file(
        "{'descr': '<f8', 'fortran_order': True, 'shape': (1, 1), }",
        &[0; 8],
    );
    let (_d, path) = write_tmp(&bytes);
    let err = read_npy_f64(&path).unwrap_err();
    assert!(
        matches!(&err, DataError::FortranOrder { file } if *file == path),
        "{err}"
    );
}

#[test]
fn wrong_dtypes_are_rejected_with_the_descr() {
    let bytes = numpy_file(
        "{'descr': '<i2', 'fortran_order': False, 'shape': (2,), }",
        &[0; 4],
    );
    let (_d, path) = write_tmp(&bytes);
    let err = read_npy_f64(&path).unwrap_err();
    assert!(
        matches!(&err, DataError::WrongDtype { found, .. } if found == "'<i2'"),
        "{err}"
    );
    let bytes = numpy_file(
        "{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }",
        &[0; 8],
    );
    let (_d, path) = write_tmp(&bytes);
    let err = read_npy_i64(&path).unwrap_err();
    assert!(matches!(&err, DataError::WrongDtype { .. }), "{err}");
    // Timedeltas are 8-byte integers to npyz; they are not labels.
    let bytes = numpy_file(
        "{'descr': '<m8[s]', 'fortran_order': False, 'shape': (1,), }",
        &[0; 8],
    );
    let (_d, path) = write_tmp(&bytes);
    assert!(matches!(
        read_npy_i64(&path),
        Err(DataError::WrongDtype { .. })
    ));
}

#[test]
fn truncation_and_trailing_bytes_are_detected_before_reading() {
    let dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }";
    let (_d, path) = write_tmp(&numpy_file(dict, &[0; 31]));
    let err = read_npy_f64(&path).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::Truncated {
                expected_bytes: 32,
                found_bytes: 31,
                ..
            }
        ),
        "{err}"
    );
    let (_d, path) = write_tmp(&numpy_file(dict, &[0; 33]));
    let err = read_npy_f64(&path).unwrap_err();
    assert!(matches!(err, DataError::TrailingBytes { .. }), "{err}");
    // Cut inside the header.
    let full = numpy_file(dict, &[0; 32]);
    let (_d, path) = write_tmp(&full[..40]);
    let err = read_npy_f64(&path).unwrap_err();
    assert!(
        matches!(&err, DataError::NpyHeader { reason, .. } if reason.contains("truncated")),
        "{err}"
    );
    let (_d, path) = write_tmp(&full[..5]);
    assert!(matches!(
        read_npy_f64(&path),
        Err(DataError::NpyHeader { .. })
    ));
}

#[test]
fn hostile_headers_are_errors_not_panics_or_huge_allocations() {
    let huge_shape =
        "{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 0), }";
    let (_d, path) = write_tmp(&numpy_file(huge_shape, &[]));
    let err = read_npy_f64(&path).unwrap_err();
    assert!(matches!(err, DataError::NpyHeader { .. }), "{err}");

    let big_but_fits = "{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000, 1000), }";
    let (_d, path) = write_tmp(&numpy_file(big_but_fits, &[0; 16]));
    let err = read_npy_f64(&path).unwrap_err();
    assert!(matches!(err, DataError::Truncated { .. }), "{err}");

    let deep = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': {}1{}, }}",
        "(".repeat(500),
        ",)".repeat(500)
    );
    let (_d, path) = write_tmp(&numpy_file(&deep, &[0; 8]));
    assert!(matches!(
        read_npy_f64(&path),
        Err(DataError::NpyHeader { .. })
    ));

    // A header length far beyond the file.
    let mut bytes = b"\x93NUMPY\x02\x00".to_vec();
    bytes.extend_from_slice(&u32::MAX.to_le_bytes());
    bytes.extend_from_slice(b"{'descr'");
    let (_d, path) = write_tmp(&bytes);
    assert!(matches!(
        read_npy_f64(&path),
        Err(DataError::NpyHeader { .. })
    ));

    for junk in [
        &b"not an npy file at all"[..],
        b"\x93NUMPY\x09\x00\x10\x00{}",
        b"\x93NUMPY\x01\x00\x04\x00\xff\xfe\xfd\xfc",
    ] {
        let (_d, path) = write_tmp(junk);
        assert!(matches!(
            read_npy_f64(&path),
            Err(DataError::NpyHeader { .. })
        ));
    }
    let bytes = numpy_file("{'descr': '<f8', 'shape': (1,), }", &[0; 8]);
    let (_d, path) = write_tmp(&bytes);
    assert!(matches!(
        read_npy_f64(&path),
        Err(DataError::NpyHeader { .. })
    ));
    let bytes = numpy_file(
        "{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (1,), }",
        &[0; 8],
    );
    let (_d, path) = write_tmp(&bytes);
    assert!(matches!(
        read_npy_f64(&path),
        Err(DataError::WrongDtype { .. })
    ));
    let minus_chain = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}1,), }}",
        "-".repeat(4001)
    );
    let (_d, path) = write_tmp(&numpy_file(&minus_chain, &[0; 8]));
    assert!(read_npy_f64(&path).is_err());
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nope.npy");
    let err = read_npy_f64(&path).unwrap_err();
    assert!(
        matches!(&err, DataError::Io { file, .. } if *file == path),
        "{err}"
    );
    assert!(err.to_string().contains("nope.npy"));
}

#[test]
fn a_sparse_file_declaring_a_billion_rows_is_an_error_not_an_abort() {
    // 10^9 x 50 x 12 f4 values: the file really has that length (2.4 TB, sparse),
    // so the size check passes; holding it as f64 cannot be allocated.
    let bytes = numpy_file(
        "{'descr': '<f4', 'fortran_order': False, 'shape': (1000000000, 50, 12), }",
        &[],
    );
    let (_dir, path) = write_tmp(&bytes);
    let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    f.set_len(bytes.len() as u64 + 1_000_000_000 * 50 * 12 * 4)
        .unwrap();
    drop(f);
    let err = read_npy_f64(&path).unwrap_err();
    assert!(matches!(err, DataError::TooLarge { .. }), "{err}");
    assert!(err.to_string().contains("a.npy"), "{err}");
}

#[test]
fn non_regular_files_are_refused_without_opening_them() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("taps.npy");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success(), "mkfifo failed");
    // Opening a FIFO for reading would block this test forever.
    let err = read_npy_f64(&fifo).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::NotAFile {
                found: "a named pipe (FIFO)",
                ..
            }
        ),
        "{err}"
    );
    let sub = dir.path().join("labels.npy");
    std::fs::create_dir(&sub).unwrap();
    let err = read_npy_i64(&sub).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::NotAFile {
                found: "a directory",
                ..
            }
        ),
        "{err}"
    );
    let err = read_npy_f64(Path::new("/dev/zero")).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::NotAFile {
                found: "a device",
                ..
            }
        ),
        "{err}"
    );
    let err = crate::checksum(dir.path()).unwrap_err();
    assert!(
        matches!(
            err,
            DataError::Io { .. } | DataError::ManifestMissing { .. }
        ),
        "{err}"
    );
}

#[test]
fn finiteness_is_checked_in_every_block_of_the_conversion() {
    // 40,000 `f4` values span three 64 KB read blocks; one bad value in the last.
    for (dtype, width) in [("<f4", 4), ("<f8", 8)] {
        for bad in [None, Some(f32::NAN), Some(f32::INFINITY)] {
            let mut values: Vec<f32> = (0..40_000).map(|v| v as f32 * 0.25).collect();
            if let Some(b) = bad {
                values[39_001] = b;
            }
            let data: Vec<u8> = if width == 4 {
                values.iter().flat_map(|v| v.to_le_bytes()).collect()
            } else {
                values
                    .iter()
                    .flat_map(|v| f64::from(*v).to_le_bytes())
                    .collect()
            };
            let dict =
                format!("{{'descr': '{dtype}', 'fortran_order': False, 'shape': (40000,), }}");
            let (_dir, path) = write_tmp(&numpy_file(&dict, &data));
            let read = OpenNpy::open(&path, Want::Float)
                .unwrap()
                .read_f64_finite()
                .unwrap();
            let first_bad = bad.map(|_| 39_001);
            assert_eq!(read.first_non_finite(), first_bad, "{dtype} {bad:?}");
            assert_eq!(read.values().len(), 40_000);
            assert_eq!(read.values()[39_000], 9_750.0);
        }
    }
}
