//! The error type of `abp-data`: every variant names the file it is about.
//!
//! For datasets checked in memory ([`Dataset::new`](crate::Dataset::new)), `file` is the
//! path *relative to the dataset directory* that the offending value would be written to
//! (e.g. `train/labels.npy`); for datasets read from disk it is the full path.

use std::path::PathBuf;

use abp_core::CoreError;

/// Errors raised while reading, checking or writing a dataset or an `.npy` file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DataError {
    /// An operating-system I/O call failed.
    #[error("{}: cannot {op}: {source}", file.display())]
    Io {
        /// File or directory the call was about.
        file: PathBuf,
        /// What was being done, e.g. `"open"`, `"rename into place"`.
        op: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The manifest file does not exist.
    #[error("{}: manifest not found (a dataset directory must hold `manifest.ron`)", file.display())]
    ManifestMissing {
        /// The manifest path looked for.
        file: PathBuf,
    },
    /// The manifest is not valid RON for a [`Manifest`](crate::Manifest) (syntax error,
    /// unknown or missing field, wrong type).
    #[error("{}:{line}:{col}: cannot parse manifest: {reason}", file.display())]
    ManifestParse {
        /// The manifest path.
        file: PathBuf,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        col: usize,
        /// The parser's description (names the unknown/missing field when there is one).
        reason: String,
    },
    /// A manifest field has a value that cannot describe a dataset.
    #[error("{}: manifest field `{field}` {reason}", file.display())]
    ManifestField {
        /// The manifest path.
        file: PathBuf,
        /// The offending field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The manifest's `location`/`identity` do not form a valid class space.
    #[error("{}: manifest class space is invalid: {source}", file.display())]
    ManifestClasses {
        /// The manifest path.
        file: PathBuf,
        /// What `abp-core` rejected (names the axis or identity field).
        source: CoreError,
    },
    /// The file is not an `.npy` file, or its header cannot be understood.
    #[error("{}: not a readable .npy file: {reason}", file.display())]
    NpyHeader {
        /// The array file.
        file: PathBuf,
        /// What is wrong with the header.
        reason: String,
    },
    /// The file holds fewer data bytes than its header announces.
    #[error(
        "{}: truncated: header announces {expected_bytes} data bytes, file holds {found_bytes}",
        file.display()
    )]
    Truncated {
        /// The array file.
        file: PathBuf,
        /// Data bytes the header's shape and dtype ask for.
        expected_bytes: u64,
        /// Data bytes present after the header.
        found_bytes: u64,
    },
    /// The file holds more data bytes than its header announces.
    #[error(
        "{}: {found_bytes} data bytes after the header, but its shape and dtype ask for {expected_bytes}",
        file.display()
    )]
    TrailingBytes {
        /// The array file.
        file: PathBuf,
        /// Data bytes the header's shape and dtype ask for.
        expected_bytes: u64,
        /// Data bytes present after the header.
        found_bytes: u64,
    },
    /// The array is stored in Fortran (column-major) order; only C order is accepted.
    #[error(
        "{}: array is in Fortran order; save it in C order (e.g. np.ascontiguousarray)",
        file.display()
    )]
    FortranOrder {
        /// The array file.
        file: PathBuf,
    },
    /// The array's dtype is not one this file may hold.
    #[error("{}: dtype {found} is not accepted here; expected {expected}", file.display())]
    WrongDtype {
        /// The array file.
        file: PathBuf,
        /// Accepted dtypes, e.g. `"float32 or float64 ('<f4', '<f8')"`.
        expected: &'static str,
        /// The dtype description found in the header, e.g. `'<i2'`.
        found: String,
    },
    /// The array has the wrong number of dimensions.
    #[error("{}: expected a {expected}-dimensional array ({layout}), found shape {found:?}", file.display())]
    WrongRank {
        /// The array file.
        file: PathBuf,
        /// Dimensions expected.
        expected: usize,
        /// What the dimensions mean, e.g. `"[n_taps, samples, channels]"`.
        layout: &'static str,
        /// The shape found.
        found: Vec<u64>,
    },
    /// One dimension of the array disagrees with the manifest.
    #[error("{}: dimension {axis} (`{what}`) is {found}, the manifest says {expected}", file.display())]
    ShapeMismatch {
        /// The array file.
        file: PathBuf,
        /// Index of the dimension.
        axis: usize,
        /// What the dimension means, e.g. `"samples"`, `"n_axes + 1"`.
        what: &'static str,
        /// Size the manifest asks for.
        expected: u64,
        /// Size found.
        found: u64,
    },
    /// `taps.npy` and `labels.npy` of one split hold different numbers of taps.
    #[error(
        "{}: {labels} label rows, but {} holds {taps} taps",
        labels_file.display(),
        taps_file.display()
    )]
    LengthMismatch {
        /// The taps file.
        taps_file: PathBuf,
        /// The labels file.
        labels_file: PathBuf,
        /// Taps in the taps file.
        taps: u64,
        /// Rows in the labels file.
        labels: u64,
    },
    /// A label entry is negative or not below its class count.
    #[error(
        "{}: row {row}, column {column} (`{axis}`) is {value}, expected 0..{count}",
        file.display()
    )]
    LabelOutOfRange {
        /// The labels file.
        file: PathBuf,
        /// Row (tap index).
        row: usize,
        /// Column (location axis index, or `n_axes` for the identity).
        column: usize,
        /// Axis name, or the identity name.
        axis: String,
        /// The value found.
        value: i64,
        /// Number of classes on that axis.
        count: usize,
    },
    /// An in-memory contact has a joint class outside the class space.
    #[error("{}: tap {tap} has joint class {class}, but there are {count}", file.display())]
    ClassOutOfRange {
        /// The labels file the class would be written to.
        file: PathBuf,
        /// Tap index.
        tap: usize,
        /// The joint class index.
        class: usize,
        /// Number of joint classes.
        count: usize,
    },
    /// A tap sample is NaN or infinite.
    #[error("{}: tap {tap}, sample {sample}, channel {channel} is not finite ({value})", file.display())]
    NonFinite {
        /// The taps file.
        file: PathBuf,
        /// Tap index.
        tap: usize,
        /// Time-sample index within the tap.
        sample: usize,
        /// Channel index.
        channel: usize,
        /// The offending value.
        value: f64,
    },
    /// A finite tap value does not fit the requested on-disk float type.
    #[error(
        "{}: tap {tap}, sample {sample}, channel {channel} = {value} overflows float32; write float64",
        file.display()
    )]
    NotRepresentable {
        /// The taps file.
        file: PathBuf,
        /// Tap index.
        tap: usize,
        /// Time-sample index within the tap.
        sample: usize,
        /// Channel index.
        channel: usize,
        /// The offending value.
        value: f64,
    },
    /// A joint class has no training tap (the empty-class policy: an error for `train`).
    #[error(
        "{}: joint class {class} ({location}{sep}identity {identity}) has no training taps{more}; \
         every joint class needs at least one",
        file.display(),
        sep = if location.is_empty() { "" } else { "; " },
        more = if *others > 0 { format!(" (and {others} more classes are empty)") } else { String::new() }
    )]
    EmptyClass {
        /// The training labels file.
        file: PathBuf,
        /// The first empty joint class.
        class: usize,
        /// Its location coordinates, e.g. `x=3 mm, y=0.8 mm` (empty with no axes).
        location: String,
        /// Its identity label, quoted.
        identity: String,
        /// How many further joint classes are empty.
        others: usize,
    },
    /// A split's contacts have a different shape from the manifest's.
    #[error("{}: contacts have {what} = {found}, the manifest says {expected}", file.display())]
    ContactShape {
        /// The taps file the contacts would be written to.
        file: PathBuf,
        /// `"samples"` or `"channels"`.
        what: &'static str,
        /// Manifest value.
        expected: usize,
        /// Contact set value.
        found: usize,
    },
    /// The output directory exists and does not look like a dataset, so it is not replaced.
    #[error(
        "{}: exists, is not empty and holds no manifest.ron; refusing to replace it",
        file.display()
    )]
    OutputNotDataset {
        /// The output directory.
        file: PathBuf,
    },
    /// A dataset file is not a regular file (a FIFO, device, directory, socket); it
    /// is refused without being opened for reading (a FIFO would block forever).
    #[error("{}: is {found}, not a regular file; a dataset file must be a regular file", file.display())]
    NotAFile {
        /// The path.
        file: PathBuf,
        /// What it is, e.g. `a named pipe (FIFO)`.
        found: &'static str,
    },
    /// An array declares more values than can be held in memory.
    #[error("{}: declares {values} values ({bytes} bytes), which cannot be allocated", file.display())]
    TooLarge {
        /// The file.
        file: PathBuf,
        /// Values declared.
        values: u64,
        /// Bytes they would take.
        bytes: u128,
    },
    /// A shape and a data length disagree when writing an array.
    #[error("{}: shape {shape:?} asks for {expected} values, {found} given", file.display())]
    DataLength {
        /// The array file.
        file: PathBuf,
        /// Shape given.
        shape: Vec<u64>,
        /// Product of the shape.
        expected: u64,
        /// Values given.
        found: usize,
    },
    /// An error from `abp-core`.
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// Result alias of `abp-data`.
pub type Result<T, E = DataError> = std::result::Result<T, E>;

impl DataError {
    /// The file the error is about (the taps file for [`DataError::LengthMismatch`];
    /// `None` only for [`DataError::Core`]).
    pub fn file(&self) -> Option<&std::path::Path> {
        use DataError::*;
        match self {
            Io { file, .. }
            | ManifestMissing { file }
            | ManifestParse { file, .. }
            | ManifestField { file, .. }
            | ManifestClasses { file, .. }
            | NpyHeader { file, .. }
            | Truncated { file, .. }
            | TrailingBytes { file, .. }
            | FortranOrder { file }
            | WrongDtype { file, .. }
            | WrongRank { file, .. }
            | ShapeMismatch { file, .. }
            | LabelOutOfRange { file, .. }
            | ClassOutOfRange { file, .. }
            | NonFinite { file, .. }
            | NotRepresentable { file, .. }
            | EmptyClass { file, .. }
            | ContactShape { file, .. }
            | OutputNotDataset { file }
            | NotAFile { file, .. }
            | TooLarge { file, .. }
            | DataLength { file, .. } => Some(file),
            LengthMismatch { taps_file, .. } => Some(taps_file),
            Core(_) => None,
        }
    }

    /// Refuses `path` unless it is a regular file (following symlinks), without opening it.
    pub(crate) fn check_regular(path: &std::path::Path) -> crate::Result<()> {
        let meta = std::fs::metadata(path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound if path.ends_with(crate::MANIFEST_FILE) => {
                DataError::ManifestMissing {
                    file: path.to_path_buf(),
                }
            }
            _ => DataError::io(path, "open", e),
        })?;
        if meta.is_file() {
            return Ok(());
        }
        let t = meta.file_type();
        let mut found = if t.is_dir() {
            "a directory"
        } else {
            "not a regular file"
        };
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if t.is_fifo() {
                found = "a named pipe (FIFO)";
            } else if t.is_char_device() || t.is_block_device() {
                found = "a device";
            } else if t.is_socket() {
                found = "a socket";
            }
        }
        Err(DataError::NotAFile {
            file: path.to_path_buf(),
            found,
        })
    }

    pub(crate) fn io(file: impl Into<PathBuf>, op: &'static str, source: std::io::Error) -> Self {
        Self::Io {
            file: file.into(),
            op,
            source,
        }
    }
}
