//! Tests of the output folder: atomic writes, identities, part files, the lock and the claim.

use serde::Deserialize;

use super::*;

#[test]
fn atomic_write_replaces_and_reports_unwritable_paths() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.txt");
    write_atomic(&p, b"one").unwrap();
    write_atomic(&p, b"two").unwrap();
    assert_eq!(fs::read(&p).unwrap(), b"two");
    // A path under a regular file cannot be written, even as root.
    let bad = p.join("b.txt");
    let err = write_atomic(&bad, b"x").unwrap_err();
    assert!(err.to_string().contains("a.txt"), "{err}");
    assert_eq!(fs::read(&p).unwrap(), b"two");
}

#[test]
fn shards_partition_configurations() {
    let s = Shard::parse("1/3").unwrap();
    assert!(s.owns(1) && s.owns(4) && !s.owns(0));
    assert!(Shard::parse("3/3").is_err());
    assert!(Shard::parse("x").is_err());
    assert!(Shard::parse("0/0").is_err());
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Model {
    bins: usize,
    epsilon: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Config {
    model: Model,
    trials: usize,
    seed: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Manifest {
    kind: String,
    config: Config,
    dataset_checksum: String,
}

impl SweepIdentity for Manifest {
    fn identity(&self) -> Result<RunIdentity> {
        RunIdentity::new(&self.kind, &self.config, &self.dataset_checksum, None)
    }
}

fn manifest(seed: u64) -> Manifest {
    Manifest {
        kind: "solid".into(),
        config: Config {
            model: Model {
                bins: 100,
                epsilon: 1e-16,
            },
            trials: 200,
            seed,
        },
        dataset_checksum: "fnv1a64:0000000000000001".into(),
    }
}

#[test]
fn identity_differences_name_the_field_in_the_users_words() {
    let a = manifest(1).identity().unwrap();
    assert_eq!(a.difference(&a), None);
    let mut m = manifest(1);
    m.config.seed = 2;
    let d = a.difference(&m.identity().unwrap()).unwrap();
    assert_eq!(d, "config field `seed` differs: 1 there, 2 here");
    let mut m = manifest(1);
    m.config.model.bins = 50;
    let d = a.difference(&m.identity().unwrap()).unwrap();
    assert_eq!(d, "config field `model.bins` differs: 100 there, 50 here");
    let mut m = manifest(1);
    m.dataset_checksum = "fnv1a64:0000000000000002".into();
    let d = a.difference(&m.identity().unwrap()).unwrap();
    assert!(d.contains("dataset differs"), "{d}");
    let d = a
        .difference(&a.with_shard(Some(Shard { index: 1, count: 2 })))
        .unwrap();
    assert!(d.contains("shard none") && d.contains("1/2"), "{d}");
    let mut m = manifest(1);
    m.kind = "rl".into();
    let d = a.difference(&m.identity().unwrap()).unwrap();
    assert!(d.contains("solid sweep") && d.contains("rl sweep"), "{d}");
    assert_ne!(a.fingerprint(), m.identity().unwrap().fingerprint());
}

#[test]
fn parts_of_another_run_or_shard_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("part.ron");
    let a = manifest(1).identity().unwrap();
    assert_eq!(read_part::<u32>(&p, &a).unwrap(), None);
    write_part(&p, &a, &7u32).unwrap();
    assert_eq!(read_part::<u32>(&p, &a).unwrap(), Some(7));
    assert_eq!(load_part::<u32>(&p, &a).unwrap(), 7);
    let text = fs::read_to_string(&p).unwrap();
    assert!(
        text.contains(&format!("run:\"{}\"", a.fingerprint())),
        "{text}"
    );
    let b = manifest(2).identity().unwrap();
    for e in [
        read_part::<u32>(&p, &b).unwrap_err(),
        load_part::<u32>(&p, &b).unwrap_err(),
    ] {
        assert!(matches!(e, ExperimentError::ForeignPart { .. }), "{e}");
        assert!(e.to_string().contains("part.ron"), "{e}");
    }
    let sharded = a.with_shard(Some(Shard { index: 0, count: 2 }));
    let e = read_part::<u32>(&p, &sharded).unwrap_err();
    assert!(e.to_string().contains("shard"), "{e}");
    // An undecodable part (an older layout) is recomputed, not trusted.
    fs::write(&p, "(steering: Fixation)").unwrap();
    assert_eq!(read_part::<u32>(&p, &a).unwrap(), None);
}

#[test]
fn folder_contents_are_described() {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join("out");
    assert_eq!(inspect_folder(&d).unwrap(), FolderContent::Absent);
    fs::create_dir(&d).unwrap();
    assert_eq!(inspect_folder(&d).unwrap(), FolderContent::Empty);
    fs::write(d.join(".manifest.ron.tmp-12"), "x").unwrap();
    assert_eq!(inspect_folder(&d).unwrap(), FolderContent::Empty);
    fs::write(d.join("results.csv"), "mine").unwrap();
    let c = inspect_folder(&d).unwrap().describe();
    assert!(
        c.contains("results.csv") && c.contains("no manifest.ron"),
        "{c}"
    );
    // A UTF-8 byte-order mark does not hide a sweep manifest.
    write_ron(&d.join("manifest.ron"), &manifest(1)).unwrap();
    let text = fs::read_to_string(d.join("manifest.ron")).unwrap();
    fs::write(d.join("manifest.ron"), format!("\u{feff}{text}")).unwrap();
    assert_eq!(
        inspect_folder(&d).unwrap(),
        FolderContent::Sweep {
            kind: "solid".into()
        }
    );
    assert!(read_ron::<Manifest>(&d.join("manifest.ron")).is_ok());
    fs::remove_file(d.join("manifest.ron")).unwrap();
    fs::create_dir(d.join("manifest.ron")).unwrap();
    let c = inspect_folder(&d).unwrap().describe();
    assert!(c.contains("a directory named manifest.ron"), "{c}");
    let e = read_ron::<Manifest>(&d.join("manifest.ron")).unwrap_err();
    assert!(matches!(e, ExperimentError::NotAFile { .. }), "{e}");
    fs::remove_dir(d.join("manifest.ron")).unwrap();
    fs::write(
        d.join("manifest.ron"),
        r#"(name: "solid-2d", channels: 1, samples: 1, sample_rate_hz: 1.0, location: [], identity: (name: "id", unit: None, labels: ["a"], values: None))"#,
    )
    .unwrap();
    assert_eq!(
        inspect_folder(&d).unwrap(),
        FolderContent::Dataset {
            name: "solid-2d".into()
        }
    );
    fs::write(d.join("manifest.ron"), "hello").unwrap();
    let c = inspect_folder(&d).unwrap().describe();
    assert!(c.contains("neither a sweep's nor a dataset's"), "{c}");
    let f = root.path().join("file");
    fs::write(&f, "x").unwrap();
    assert!(
        inspect_folder(&f)
            .unwrap()
            .describe()
            .contains("not a folder")
    );
}

#[test]
fn a_second_lock_fails_at_once_naming_the_holder() {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join("out");
    let first = OutputLock::acquire(&d).unwrap();
    assert_eq!(first.path(), root.path().join(".out.lock"));
    let e = OutputLock::acquire(&d).unwrap_err();
    assert!(matches!(e, ExperimentError::OutputLocked { .. }), "{e}");
    let pid = std::process::id().to_string();
    assert!(e.to_string().contains(&format!("process {pid}")), "{e}");
    drop(first);
    OutputLock::acquire(&d).unwrap();
}

#[test]
fn claims_follow_the_folder_rule_and_force_moves_content_aside() {
    let root = tempfile::tempdir().unwrap();
    let out = OutputDir::new(root.path().join("out"));
    let m = manifest(1);
    let resume = ClaimMode {
        resume: true,
        force: false,
    };
    // Nothing there: free; the claim writes nothing into the folder.
    let c = claim_output(&out, &m, ClaimMode::default()).unwrap();
    assert!(c.previous.is_none() && !out.root().exists());
    drop(c);
    out.create().unwrap();
    write_ron(&out.manifest(), &m).unwrap();
    let e = claim_output(&out, &m, ClaimMode::default()).unwrap_err();
    assert!(
        e.to_string().contains("already holds this solid sweep"),
        "{e}"
    );
    assert_eq!(
        claim_output(&out, &m, resume).unwrap().previous,
        Some(m.clone())
    );
    let e = claim_output(&out, &manifest(2), resume).unwrap_err();
    assert!(e.to_string().contains("config field `seed` differs"), "{e}");
    // --force moves the folder aside, whole, and the run starts afresh.
    let forced = ClaimMode {
        resume: false,
        force: true,
    };
    let c = claim_output(&out, &manifest(2), forced).unwrap();
    let aside = c.moved_to.clone().unwrap();
    assert_eq!(aside, root.path().join("out.old-1"));
    assert_eq!(
        read_ron::<Manifest>(&aside.join("manifest.ron")).unwrap(),
        m
    );
    assert!(!out.root().exists());
    drop(c);
    // A dataset build takes a dataset folder, not a sweep folder.
    out.create().unwrap();
    write_ron(&out.manifest(), &m).unwrap();
    let e = claim_dataset_output(out.root(), false).unwrap_err();
    assert!(e.to_string().contains("holds a solid sweep"), "{e}");
    claim_dataset_output(out.root(), true).unwrap();
    assert!(root.path().join("out.old-2/manifest.ron").is_file());
}
