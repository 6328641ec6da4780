use super::*;

const SPEC: &str = r#"Import(
    name: "toy",
    pattern: "{identity}_{action}_{trial}",
    sample_rate_hz: 10.0,
    location: [(name: "action", unit: "index", origin: 0.0, step: 1.0, classes: 2)],
    identity: (name: "nodule", labels: ["hard", "none"]),
    split: TestTrials(from: 2),
)"#;

struct Tmp(PathBuf);
impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A folder of 2 labels x 2 actions x 3 trials, CSV and `.npy` mixed, 3 samples x 2 channels.
fn recordings(tag: &str) -> Tmp {
    let dir = std::env::temp_dir().join(format!("abp-import-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("in")).unwrap();
    for (i, label) in ["hard", "none"].iter().enumerate() {
        for a in 0..2 {
            for t in 0..3 {
                let v: Vec<f64> = (0..6).map(|k| (i * 100 + a * 10 + t + k) as f64).collect();
                let stem = dir.join("in").join(format!("{label}_{a}_{t}"));
                if t == 0 {
                    abp_data::write_npy_f64(&stem.with_extension("npy"), &[3, 2], &v).unwrap();
                } else {
                    let text: String = v
                        .chunks(2)
                        .map(|r| format!("{},{}\n", r[0], r[1]))
                        .collect();
                    std::fs::write(stem.with_extension("csv"), text).unwrap();
                }
            }
        }
    }
    std::fs::write(dir.join("in").join("README.txt"), "ignored").unwrap();
    Tmp(dir)
}

fn run(tmp: &Tmp, spec: &str, force: bool) -> Result<ImportSummary> {
    let spec = ImportSpec::from_ron(spec, Path::new("spec.ron"))?;
    import_dataset(
        &tmp.0.join("in"),
        &spec,
        Path::new("spec.ron"),
        &tmp.0.join("out"),
        force,
    )
}

fn err(tmp: &Tmp, spec: &str) -> String {
    run(tmp, spec, false).unwrap_err().to_string()
}

#[test]
fn imports_a_folder_and_the_dataset_reads_back() {
    let tmp = recordings("ok");
    let s = run(&tmp, SPEC, false).unwrap();
    assert_eq!(
        s,
        ImportSummary {
            train: 8,
            test: 4,
            shape: (3, 2)
        }
    );
    let d = Dataset::read(&tmp.0.join("out")).unwrap();
    assert_eq!(d.space.n_loc(), 2);
    assert_eq!(d.space.identity().labels, vec!["hard", "none"]);
    // "none"_1_2 is class (action 1, identity 1) and its values start at 112.
    let c = d.space.joint(1, 1);
    let k = d.test.classes().iter().position(|&x| x == c).unwrap();
    assert_eq!(d.test.iter().nth(k).unwrap().0.values()[0], 112.0);
    // Refused without --force, replaced with it.
    assert!(err(&tmp, SPEC).contains("--force"));
    run(&tmp, SPEC, true).unwrap();
    // A seeded fraction: same seed, same split; every class keeps a training recording.
    let frac = SPEC.replace("TestTrials(from: 2)", "Fraction(test: 0.4, seed: 3)");
    let s = run(&tmp, &frac, true).unwrap();
    assert_eq!((s.train, s.test), (8, 4));
}

#[test]
fn bad_inputs_name_the_file() {
    let tmp = recordings("bad");
    let input = tmp.0.join("in");
    std::fs::write(input.join("hard-0-9.csv"), "1,2\n3,4\n5,6\n").unwrap();
    let e = err(&tmp, SPEC);
    assert!(
        e.contains("hard-0-9.csv") && e.contains("does not match"),
        "{e}"
    );
    std::fs::remove_file(input.join("hard-0-9.csv")).unwrap();
    std::fs::write(input.join("soft_0_9.csv"), "1,2\n3,4\n5,6\n").unwrap();
    let e = err(&tmp, SPEC);
    assert!(
        e.contains("soft_0_9.csv") && e.contains("not declared"),
        "{e}"
    );
    std::fs::remove_file(input.join("soft_0_9.csv")).unwrap();
    std::fs::write(input.join("hard_5_9.csv"), "1,2\n3,4\n5,6\n").unwrap();
    let e = err(&tmp, SPEC);
    assert!(
        e.contains("hard_5_9.csv") && e.contains("class index"),
        "{e}"
    );
    std::fs::remove_file(input.join("hard_5_9.csv")).unwrap();
    std::fs::write(input.join("hard_0_9.csv"), "1,2\n3,4\n").unwrap();
    let e = err(&tmp, SPEC);
    assert!(
        e.contains("hard_0_9.csv") && e.contains("2 samples x 2 channels"),
        "{e}"
    );
    std::fs::write(input.join("hard_0_9.csv"), "1,2\n3,NaN\n5,6\n").unwrap();
    let e = err(&tmp, SPEC);
    assert!(e.contains("hard_0_9.csv") && e.contains("finite"), "{e}");
    std::fs::remove_file(input.join("hard_0_9.csv")).unwrap();
    let e = err(&tmp, &SPEC.replace("from: 2", "from: 0"));
    assert!(
        e.contains("no training recording") && e.contains("action 0"),
        "{e}"
    );
    let e = err(
        &tmp,
        &SPEC.replace("{identity}_{action}_{trial}", "{identity}_{trial}"),
    );
    assert!(e.contains("spec.ron") && e.contains("{action}"), "{e}");
    assert!(
        !tmp.0.join("out").exists(),
        "no failed import leaves an output folder"
    );
}
