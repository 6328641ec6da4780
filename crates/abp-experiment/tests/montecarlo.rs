//! Monte Carlo engine: determinism across thread counts and exact sharing of one
//! trajectory across every identity threshold.

use abp_experiment::config::Steering;
use abp_experiment::montecarlo::{MonteCarloParams, run_steering};
use abp_experiment::prepare_replay;
use abp_model::HistogramParams;

fn params(theta_id: Vec<f64>) -> MonteCarloParams {
    MonteCarloParams {
        theta_id,
        fixation: vec![4.0, 1.0],
        trials: 300,
        seed: 11,
        max_contacts: 40,
        trajectories: 5,
    }
}

fn setup() -> (tempfile::TempDir, abp_experiment::Prepared) {
    let dir = tempfile::tempdir().unwrap();
    crate::common::write(
        &crate::common::synthetic(&[(8, 1.0), (4, 0.5)], 3, 6, 5),
        dir.path(),
    );
    let prepared = prepare_replay(dir.path(), &HistogramParams::default()).unwrap();
    (dir, prepared)
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn results_are_identical_for_any_thread_count() {
    let (_dir, prepared) = setup();
    for steering in [
        Steering::Fixation {
            theta_loc: 1.0,
            sigma: 0.0,
        },
        Steering::Fixation {
            theta_loc: 0.0,
            sigma: 0.0,
        },
        Steering::Fixation {
            theta_loc: 0.0,
            sigma: 1.5,
        },
    ] {
        let p = params(vec![0.3, 0.6, 0.9]);
        let one = in_pool(1, || run_steering(&prepared.setup, &steering, &p).unwrap());
        let two = in_pool(2, || run_steering(&prepared.setup, &steering, &p).unwrap());
        let three = in_pool(3, || run_steering(&prepared.setup, &steering, &p).unwrap());
        assert_eq!(one, two, "{steering:?}");
        assert_eq!(one, three, "{steering:?}");
        assert_eq!(one.trajectories.len(), 5);
    }
}

#[test]
fn one_trajectory_serves_every_threshold_exactly() {
    let (_dir, prepared) = setup();
    let thresholds = vec![0.0, 0.5, 0.8, 0.95];
    for steering in [
        Steering::Fixation {
            theta_loc: 0.0,
            sigma: 0.0,
        },
        Steering::Fixation {
            theta_loc: 0.0,
            sigma: 2.0,
        },
    ] {
        let joint = run_steering(&prepared.setup, &steering, &params(thresholds.clone())).unwrap();
        for (j, &t) in thresholds.iter().enumerate() {
            let alone = run_steering(&prepared.setup, &steering, &params(vec![t])).unwrap();
            assert_eq!(
                alone.overall[0], joint.overall[j],
                "theta_id {t}, {steering:?}"
            );
            assert_eq!(alone.per_location[0], joint.per_location[j], "theta_id {t}");
        }
    }
}

#[test]
fn decision_time_grows_with_threshold_and_active_beats_passive() {
    let (_dir, prepared) = setup();
    let p = params(vec![0.0, 0.5, 0.9]);
    let passive = run_steering(
        &prepared.setup,
        &Steering::Fixation {
            theta_loc: 1.0,
            sigma: 0.0,
        },
        &p,
    )
    .unwrap();
    let taps: Vec<f64> = passive.overall.iter().map(|s| s.taps.mean()).collect();
    assert_eq!(
        taps[0], 1.0,
        "theta_id = 0 stops after exactly one contact [P000 Eq. 7]"
    );
    assert!(taps[0] <= taps[1] && taps[1] <= taps[2], "{taps:?}");
    // Passive perception never moves: the sensor's true location never changes.
    for t in &passive.trajectories {
        assert!(t.true_location.windows(2).all(|w| w[0] == w[1]));
    }
    let active = run_steering(
        &prepared.setup,
        &Steering::Fixation {
            theta_loc: 0.0,
            sigma: 0.0,
        },
        &p,
    )
    .unwrap();
    // Active perception homes in on the fixation class (x = 4 mm -> class 4, y = 1.0 mm -> class 2).
    let grid = prepared.setup.space.location();
    let target = grid.flat(&[4, 2]).unwrap();
    let reached = active
        .trajectories
        .iter()
        .filter(|t| t.true_location.len() > 3 && t.true_location[3..].contains(&target))
        .count();
    assert!(
        reached >= 1,
        "no active trajectory reached the fixation class"
    );
}

#[test]
fn information_gain_runs_deterministically_and_needs_a_predictor() {
    let (_dir, prepared) = setup();
    let p = params(vec![0.5, 0.9]);
    let err = run_steering(&prepared.setup, &Steering::InfoGain, &p).unwrap_err();
    assert!(err.to_string().contains("predictor"), "{err}");
    let predictor = abp_loop::tapper_predictor(&prepared.model, &prepared.train, 2).unwrap();
    let setup = prepared.setup.clone().with_predictor(predictor);
    let one = in_pool(1, || run_steering(&setup, &Steering::InfoGain, &p).unwrap());
    let two = in_pool(2, || run_steering(&setup, &Steering::InfoGain, &p).unwrap());
    assert_eq!(one, two);
    assert!(one.overall[1].taps.mean() >= one.overall[0].taps.mean());
}
