//! Physical sanity of the simulators.

use abp_hw::{CartesianTapper, Degrees, Hand, Position, hand_channel};
use abp_sim::{HandSim, HandSimParams, TapperSim, TapperSimParams};

fn argmax(v: &[f64]) -> usize {
    (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap()
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn peak_pressure_grows_with_depth() {
    let sim = TapperSim::new(&TapperSimParams::default(), 1).unwrap();
    for rod in 0..5 {
        for x in [4.0, 10.0, 16.0] {
            let peaks: Vec<f64> = (0..10)
                .map(|r| max(&sim.peak_counts(x, 4.0 - 0.4 * f64::from(r), rod).unwrap()))
                .collect();
            assert!(
                peaks.windows(2).all(|w| w[1] > w[0]),
                "rod {rod} x {x}: {peaks:?}"
            );
        }
    }
}

#[test]
fn most_active_taxel_moves_from_base_to_tip_with_x() {
    let p = TapperSimParams::default();
    let sim = TapperSim::new(&p, 1).unwrap();
    for rod in 0..5 {
        // Positions where some taxel reads above rest (the whole-skin bulge can cancel
        // the weak press of the smallest rod at the very base end).
        let u_of_max: Vec<f64> = (0..=10)
            .filter_map(|i| {
                let c = sim.peak_counts(2.0 * f64::from(i), 1.0, rod).unwrap();
                (max(&c) > 0.0).then(|| p.taxels[argmax(&c)].u_mm)
            })
            .collect();
        assert!(u_of_max.len() >= 10, "rod {rod}: {u_of_max:?}");
        assert!(
            u_of_max.windows(2).all(|w| w[1] >= w[0]),
            "rod {rod}: {u_of_max:?}"
        );
        assert!(
            u_of_max[0] < -3.0 && u_of_max[u_of_max.len() - 1] > 3.0,
            "rod {rod}: {u_of_max:?}"
        );
    }
}

#[test]
fn larger_rods_activate_more_taxels_and_press_harder() {
    let sim = TapperSim::new(&TapperSimParams::default(), 1).unwrap();
    let active = |rod: usize| {
        let c = sim.peak_counts(10.0, 1.0, rod).unwrap();
        let m = max(&c);
        (
            c.iter().filter(|&&v| v > 0.5 * m).count(),
            c.iter().sum::<f64>(),
        )
    };
    let stats: Vec<(usize, f64)> = (0..5).map(active).collect();
    assert!(stats.windows(2).all(|w| w[1].0 >= w[0].0), "{stats:?}");
    assert!(stats[4].0 > stats[0].0, "{stats:?}");
    assert!(stats.windows(2).all(|w| w[1].1 > w[0].1), "{stats:?}");
}

#[test]
fn taps_rise_fast_decay_and_undershoot_with_some_negative_taxels() {
    let mut sim = TapperSim::new(&TapperSimParams::default(), 3).unwrap();
    sim.set_object(0).unwrap();
    let c = sim.tap_at(&Position::new(&[10.0, 0.0]).unwrap()).unwrap();
    let (samples, channels) = (c.samples(), c.channels());
    let r = c.as_ref();
    let total: Vec<f64> = (0..samples)
        .map(|j| (0..channels).map(|k| r.at(j, k)).sum())
        .collect();
    let peak = total.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // Rises to 80 % of its maximum within 0.2 s of a 1 s window at 50 Hz.
    let rise = total.iter().position(|&v| v >= 0.8 * peak).unwrap();
    assert!(rise <= 10, "rise at sample {rise}: {total:?}");
    // Decays within 0.15 s of the release, then undershoots slightly (high-pass).
    let p = sim.params();
    let release = p.bottom_time_s + p.hold_s + p.depth_at_y0_mm / p.tap_speed_mm_s;
    let j = ((release + 0.15) * p.sample_rate_hz).ceil() as usize;
    assert!(total[j].abs() < 0.3 * peak, "{total:?}");
    let last = total[samples - 1];
    assert!(last < 0.0 && last > -0.35 * peak, "{last} vs {peak}");
    // Outward deformation: with a small rod, taxels beside the contact read below rest.
    let m = sim.model();
    let mut levels = vec![0.0; m.levels() * m.taxels()];
    m.pressure_levels(0.0, m.depth_at(0.0), 2.0, &mut levels);
    let full = &levels[(m.levels() - 1) * m.taxels()..];
    assert!(full.iter().any(|&v| v < 0.0), "{full:?}");
    // Values are normalised to the 8-bit full scale.
    assert!(c.values().iter().all(|v| v.abs() <= 1.0));
}

#[test]
fn far_taxels_read_the_whole_skin_bulge_of_larger_rods_and_deeper_taps() {
    // Static reading of the tip taxel (channel 11, u = 8 mm) for a contact near the
    // base (x = 2 mm, 16 mm away from it): only the bulge reaches that far.
    let far = |p: &TapperSimParams, y: f64, rod: usize| {
        let sim = TapperSim::new(p, 1).unwrap();
        let m = sim.model();
        let mut levels = vec![0.0; m.levels() * m.taxels()];
        let u_c = 2.0 - p.centre_x_mm;
        m.pressure_levels(
            u_c,
            m.depth_at(y),
            p.rod_diameters_mm[rod] / 2.0,
            &mut levels,
        );
        levels[(m.levels() - 1) * m.taxels() + 11]
    };
    let p = TapperSimParams::default();
    assert!(p.bulge_weight > 0.0);
    let by_rod: Vec<f64> = (0..5).map(|rod| far(&p, 1.0, rod)).collect();
    assert!(by_rod.iter().all(|&v| v < 0.0), "{by_rod:?}");
    assert!(by_rod.windows(2).all(|w| w[1] < w[0]), "{by_rod:?}");
    let by_depth: Vec<f64> = [3.6, 2.0, 0.0].iter().map(|&y| far(&p, y, 2)).collect();
    assert!(by_depth.windows(2).all(|w| w[1] < w[0]), "{by_depth:?}");
    let flat = TapperSimParams {
        bulge_weight: 0.0,
        ..p
    };
    let without = far(&flat, 1.0, 4);
    assert!(
        without.abs() < 0.01 * by_rod[4].abs(),
        "{without} vs {by_rod:?}"
    );
}

#[test]
fn glancing_and_shallow_contacts_are_weak() {
    let sim = TapperSim::new(&TapperSimParams::default(), 1).unwrap();
    for rod in 0..5 {
        let centre = max(&sim.peak_counts(10.0, 1.0, rod).unwrap());
        let base = max(&sim.peak_counts(0.0, 1.0, rod).unwrap());
        let shallow = max(&sim.peak_counts(10.0, 3.6, rod).unwrap());
        assert!(
            base < 0.8 * centre,
            "rod {rod}: base {base} vs centre {centre}"
        );
        assert!(
            shallow < 0.85 * centre,
            "rod {rod}: shallow {shallow} vs {centre}"
        );
    }
}

#[test]
fn hand_fingers_follow_orientation_only_for_non_round_objects() {
    let p = HandSimParams::default();
    let sim = HandSim::new(&p, 1).unwrap();
    for (i, obj) in p.objects.iter().enumerate() {
        let mut spread = 0.0f64;
        for f in 0..3 {
            let q: Vec<f64> = (0..30)
                .map(|o| sim.contact_angles(Degrees(12.0 * f64::from(o)), i).unwrap()[f])
                .collect();
            spread = spread.max(max(&q) - q.iter().copied().fold(f64::INFINITY, f64::min));
        }
        if obj.shape.is_round() {
            assert!(spread < 1e-9, "{}: {spread}", obj.label);
        } else {
            assert!(spread > 5.0, "{}: {spread}", obj.label);
        }
    }
}

#[test]
fn hand_contacts_are_noisy_transients_settling_at_contact() {
    let p = HandSimParams::default();
    let mut sim = HandSim::new(&p, 7).unwrap();
    for obj in 0..p.objects.len() {
        sim.set_object(obj).unwrap();
        let mut means = Vec::new();
        for o in [0.0, 36.0, 90.0] {
            let c = sim.grasp_at(Degrees(o)).unwrap();
            let r = c.as_ref();
            let ideal = sim.contact_angles(Degrees(o), obj).unwrap();
            for f in 0..3 {
                // Fingers move monotonically (up to noise) and settle near the contact angle.
                let first = r.at(0, f);
                let last: f64 = (40..50).map(|j| r.at(j, f)).sum::<f64>() / 10.0;
                assert!(last >= first - 1.5, "finger {f} moved back");
                // Settled: the last samples vary by noise only.
                let sd = ((40..50).map(|j| (r.at(j, f) - last).powi(2)).sum::<f64>() / 10.0).sqrt();
                assert!(
                    sd < 4.0 * p.finger_noise_deg,
                    "finger {f} still moving: sd {sd}"
                );
                if p.objects[obj].shape.is_round() {
                    // Near the exact contact angle (2 mm placement jitter ~ a few degrees).
                    assert!(
                        (last - ideal[f]).abs() < 8.0,
                        "finger {f}: {last} vs {}",
                        ideal[f]
                    );
                }
            }
            let wrist: f64 = (0..50)
                .map(|j| r.at(j, hand_channel::ORIENTATION))
                .sum::<f64>()
                / 50.0;
            assert!((wrist - o).abs() < 0.2);
            let spread: f64 = (0..50).map(|j| r.at(j, hand_channel::SPREAD)).sum::<f64>() / 50.0;
            assert!((spread - p.spread_deg).abs() < 0.2);
            // Average the thumb over repeated grasps (the placement jitter is per grasp).
            let mut thumb = 0.0;
            for _ in 0..8 {
                let g = sim.grasp_at(Degrees(o)).unwrap();
                thumb += (25..50)
                    .map(|j| g.as_ref().at(j, hand_channel::FINGER_3))
                    .sum::<f64>()
                    / 25.0;
            }
            means.push(thumb / 8.0);
        }
        if p.objects[obj].shape.is_round() {
            // Up to noise and placement jitter, the thumb reads the same at every orientation.
            let d = max(&means) - means.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(d < 3.0, "{}: {means:?}", p.objects[obj].label);
        } else {
            let d = max(&means) - means.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(d > 3.0, "{}: {means:?}", p.objects[obj].label);
        }
    }
}

mod invariants {
    use abp_hw::{CartesianTapper, Position};
    use abp_sim::{TapperSim, TapperSimParams};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn any_tap_is_finite_normalised_and_reproducible(
            x in 0.0f64..=20.0, y in 0.0f64..=4.0, rod in 0usize..5, seed in any::<u64>()
        ) {
            let p = TapperSimParams::default();
            let at = Position::new(&[x, y]).unwrap();
            let mut a = TapperSim::new(&p, seed).unwrap();
            let mut b = TapperSim::new(&p, seed).unwrap();
            a.set_object(rod).unwrap();
            b.set_object(rod).unwrap();
            let ta = a.tap_at(&at).unwrap();
            prop_assert_eq!((ta.samples(), ta.channels()), (50, 12));
            prop_assert!(ta.values().iter().all(|v| v.is_finite() && v.abs() <= 1.0));
            prop_assert_eq!(ta, b.tap_at(&at).unwrap());
            prop_assert_eq!(a.position(), at);
        }
    }
}
