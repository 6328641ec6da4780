//! Small synthetic datasets for the experiment tests.

#![allow(dead_code)] // each test binary uses a different part of this module

pub(crate) mod count;

use std::path::Path;

use abp_core::{ContactSet, Identity, LocationAxis};
use abp_data::{Dataset, Manifest, TapDtype};
use abp_experiment::solid::SweepOptions;
use rand::RngExt;

/// A 1- or 2-axis dataset whose contacts depend smoothly on location and identity, with noise.
pub(crate) fn synthetic(
    axes: &[(usize, f64)],
    n_id: usize,
    taps_per_class: usize,
    seed: u64,
) -> Dataset {
    let location: Vec<LocationAxis> = axes
        .iter()
        .enumerate()
        .map(|(a, &(classes, step))| {
            LocationAxis::new(["x", "y", "z"][a], "mm", 0.0, step, classes).unwrap()
        })
        .collect();
    let labels: Vec<String> = (0..n_id).map(|i| format!("{} mm", 4 + 2 * i)).collect();
    let values: Vec<f64> = (0..n_id).map(|i| (4 + 2 * i) as f64).collect();
    let manifest = Manifest {
        name: "synthetic".into(),
        channels: 4,
        samples: 8,
        sample_rate_hz: 50.0,
        location,
        identity: Identity::new("diameter", Some("mm".into()), labels, Some(values)).unwrap(),
        description: None,
        sensor: None,
        provenance: None,
    };
    let space = manifest.class_space().unwrap();
    let grid = space.location().clone();
    let make = |split_seed: u64| {
        let mut rng = abp_core::stream_rng(seed, &[split_seed]);
        let mut set = ContactSet::empty(8, 4);
        for l in 0..grid.len() {
            let coords = grid.coords(l);
            for i in 0..n_id {
                for _ in 0..taps_per_class {
                    let mut v = Vec::with_capacity(32);
                    for j in 0..8 {
                        for k in 0..4 {
                            let pos = coords.first().copied().unwrap_or(0) as f64 / 2.0;
                            let depth = 1.0 + coords.get(1).copied().unwrap_or(0) as f64 * 0.3;
                            let base = (-(k as f64 - pos).powi(2) / 3.0).exp()
                                * depth
                                * (1.0 + 0.4 * i as f64);
                            let shape = (j as f64 / 2.0).min(1.0);
                            v.push(base * shape + rng.random_range(-0.4..0.4));
                        }
                    }
                    let c = abp_core::Contact::new(8, 4, v).unwrap();
                    set.push(c.as_ref(), space.joint(l, i)).unwrap();
                }
            }
        }
        set
    };
    Dataset::new(manifest, make(1), make(2)).unwrap()
}

/// Writes `dataset` into `dir` (float64 taps).
pub(crate) fn write(dataset: &Dataset, dir: &Path) {
    dataset.write(dir, TapDtype::F64).unwrap();
}

/// Options of a fresh two-thread sweep into `out` (no resume, no shard, no
/// built-in data sets).
pub(crate) fn solid_options(out: &Path) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        resume: false,
        force: false,
        shard: None,
        threads: Some(2),
        git_revision: None,
        datasets_root: out.join("unused-datasets"),
    }
}
