#![doc = include_str!("../README.md")]

mod atomic;
mod checksum;
mod dataset;
mod error;
mod inspect;
mod inspect_display;
mod manifest;
mod npy_read;
mod npy_write;
mod read;
mod split;
mod validate;
mod write;

pub use checksum::{CHECKSUM_FILES, CHECKSUM_PREFIX, checksum};
pub use dataset::Dataset;
pub use error::{DataError, Result};
pub use inspect::{
    ChannelStats, CountStats, InspectReport, MAX_PROBLEMS_PER_FILE, SplitReport, inspect,
};
pub use manifest::{MANIFEST_FILE, MAX_JOINT_CLASSES, Manifest};
pub use npy_read::{MAX_HEADER_LEN, read_npy_f64, read_npy_i64};
pub use npy_write::{write_npy_f32, write_npy_f64, write_npy_i64};
pub use split::{LABELS_FILE, Split, TAPS_FILE};
pub use write::TapDtype;
