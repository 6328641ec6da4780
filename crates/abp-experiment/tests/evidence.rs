//! A sweep judged over several run seeds: one ordinary folder per run, the same
//! results as the single runs, and an evidence report that counts them.

use std::fs;
use std::path::Path;

use abp_experiment::Silent;
use abp_experiment::config::{DatasetSource, SolidSweepConfig};
use abp_experiment::evidence::RepeatPlan;
use abp_experiment::solid::{SweepOptions, run_solid_repeats, run_solid_sweep};

fn config(dataset: &Path) -> SolidSweepConfig {
    SolidSweepConfig {
        dataset: DatasetSource::Dir(dataset.to_path_buf()),
        theta_id: Some(vec![0.3, 0.5, 0.9]),
        theta_loc: Some(vec![1.0, 0.5, 0.0]),
        sigma: Some(vec![1.0]),
        fixation: Some(vec![4.0, 1.0]),
        trials: Some(120),
        seed: Some(3),
        max_contacts: Some(30),
        trajectories: Some(4),
        ..SolidSweepConfig::default()
    }
}

fn options(out: &Path) -> SweepOptions {
    crate::common::solid_options(out)
}

#[test]
fn repeats_run_every_seed_as_its_own_sweep_and_count_the_findings() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    crate::common::write(
        &crate::common::synthetic(&[(8, 1.0), (4, 0.5)], 3, 5, 9),
        &data,
    );
    let out = tmp.path().join("out");
    let plan = RepeatPlan {
        recordings: 1,
        repeats: 2,
    };
    let multi = run_solid_repeats(&config(&data), &options(&out), plan, &Silent).unwrap();
    assert_eq!(multi.runs.len(), 2);
    assert_eq!(multi.findings.len(), 4);
    for f in &multi.findings {
        assert_eq!(f.passes.len(), 2);
        assert!(f.holds() <= 2);
    }
    // Run 2 is the single sweep with seed 4, byte for byte.
    let single = tmp.path().join("single");
    let mut c = config(&data);
    c.seed = Some(4);
    run_solid_sweep(&c, &options(&single), &Silent).unwrap();
    let run2 = out.join("runs").join("recording-1-run-seed-4");
    assert_eq!(
        fs::read(run2.join("results.csv")).unwrap(),
        fs::read(single.join("results.csv")).unwrap()
    );
    assert!(out.join("runs/recording-1-run-seed-3/report.html").exists());
    let report = fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains("holds in"), "no findings table");
    let findings = fs::read_to_string(out.join("findings.csv")).unwrap();
    assert!(findings.starts_with("finding,name,holds,runs,effect,bar,estimate,lo,hi\n"));
    // Finding 1's ratio over two runs has an interval.
    let row = findings.lines().find(|l| l.starts_with("1,")).unwrap();
    let cols: Vec<&str> = row.rsplitn(3, ',').collect();
    assert!(
        cols[0].parse::<f64>().is_ok() && cols[1].parse::<f64>().is_ok(),
        "{row}"
    );
    let effects = fs::read_to_string(out.join("effects.csv")).unwrap();
    assert!(effects.lines().count() > 2);
    // More recordings of a folder are refused, naming the option.
    let err = run_solid_repeats(
        &config(&data),
        &options(&tmp.path().join("o2")),
        RepeatPlan {
            recordings: 2,
            repeats: 1,
        },
        &Silent,
    )
    .unwrap_err();
    assert!(err.to_string().contains("recordings"), "{err}");
}
