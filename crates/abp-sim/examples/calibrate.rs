//! Calibration figures of the tapper simulator (`docs/simulators.md`).
//!
//! Builds a tapping recipe (default `solid-2d`; `cargo run --release -p abp-sim
//! --example calibrate -- <recipe.ron>` for another), trains the histogram model
//! of abp-model on the training split and classifies every test tap on its own:
//! single-tap identity accuracy and location error per horizontal and vertical
//! class (joint MAP). It then runs a rough Monte Carlo of passive and active
//! (fixation-point, optionally noisy) perception on the likelihood matrix — a
//! quick check of the simulator, not the experiment engine of abp.
//!
//! Environment: `ABP_EPSILON` overrides the histogram regulariser (default
//! abp-model's), `ABP_TRIALS` the Monte Carlo trials (default 2000).

use std::time::Instant;

use abp_core::ClassSpace;
use abp_model::{HistogramModel, HistogramParams, LikelihoodMatrix};
use abp_sim::Recipe;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64Mcg;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let recipe = match std::env::args().nth(1) {
        Some(path) => Recipe::from_path(path)?,
        None => Recipe::builtin("solid-2d")?,
    };
    let t0 = Instant::now();
    let data = recipe.build()?;
    println!(
        "built `{}` ({} + {} taps) in {:.2?}",
        recipe.name,
        data.train.len(),
        data.test.len(),
        t0.elapsed()
    );
    let mut params = HistogramParams::default();
    if let Some(eps) = std::env::var("ABP_EPSILON")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.epsilon = eps;
    }
    let model = HistogramModel::train(&data.space, &data.train, &params.check()?)?;
    let m = model.likelihood_matrix(&data.test)?;
    single_tap(&data.space, &m, data.test.classes());
    if !matches!(recipe.protocol, abp_sim::Protocol::Sweep(_)) {
        return Ok(());
    }
    let trials = std::env::var("ABP_TRIALS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    let by_class = data.test.indices_by_class(&data.space);
    println!(
        "\nrough Monte Carlo ({trials} trials; fixation at the centre of axis 0, class 2 of axis 1):"
    );
    println!("theta  mode          taps   e_loc0  e_loc1  e_id");
    for theta in [0.3, 0.5, 0.7, 0.9] {
        for (label, active, sigma) in [
            ("passive", false, 0.0),
            ("active", true, 0.0),
            ("active s=1", true, 1.0),
            ("active s=2", true, 2.0),
        ] {
            let r = monte_carlo(&data.space, &m, &by_class, theta, active, sigma, trials);
            println!(
                "{theta:.2}   {label:<12} {:6.2}  {:6.2}  {:6.3}  {:5.2}",
                r[0], r[1], r[2], r[3]
            );
        }
    }
    Ok(())
}

/// Per-axis-class single-tap identity accuracy and location MAE (joint MAP).
fn single_tap(space: &ClassSpace, m: &LikelihoodMatrix, truth: &[abp_core::JointClass]) {
    let grid = space.location();
    for (a, axis) in grid.axes().iter().enumerate() {
        let mut ok = vec![0.0; axis.classes];
        let mut err = vec![0.0; axis.classes];
        let mut n = vec![0.0; axis.classes];
        for (t, c) in truth.iter().enumerate() {
            let best = argmax(m.row(t));
            let (ct, cb) = (
                grid.coord(space.loc_of(*c), a),
                grid.coord(best / space.n_id(), a),
            );
            ok[ct] += f64::from(u8::from(space.id_of(*c) == best % space.n_id()));
            err[ct] += axis.step * (ct as f64 - cb as f64).abs();
            n[ct] += 1.0;
        }
        println!(
            "\nsingle tap by `{}` class: identity accuracy %, `{}` MAE {}",
            axis.name, axis.name, axis.unit
        );
        for c in 0..axis.classes {
            println!("{c:3}  {:5.1}  {:5.2}", 100.0 * ok[c] / n[c], err[c] / n[c]);
        }
    }
    let ok = truth
        .iter()
        .enumerate()
        .filter(|(t, c)| space.id_of(**c) == argmax(m.row(*t)) % space.n_id())
        .count();
    let id_mae: f64 = truth
        .iter()
        .enumerate()
        .map(|(t, c)| {
            space
                .identity()
                .error(space.id_of(*c), argmax(m.row(t)) % space.n_id())
        })
        .sum::<f64>()
        / truth.len() as f64;
    println!(
        "\noverall single-tap identity accuracy {:.1} % (chance {:.1} %), identity MAE {id_mae:.2}",
        100.0 * ok as f64 / truth.len() as f64,
        100.0 / space.n_id() as f64
    );
}

fn argmax(v: &[f64]) -> usize {
    (0..v.len())
        .max_by(|&a, &b| v[a].total_cmp(&v[b]))
        .unwrap_or(0)
}

/// Mean decision time and location / identity errors of the threshold rule on
/// the identity marginal [P000 Eqs. 3-10], passive or fixation-point active.
fn monte_carlo(
    space: &ClassSpace,
    m: &LikelihoodMatrix,
    by_class: &[Vec<usize>],
    theta: f64,
    active: bool,
    sigma: f64,
    trials: usize,
) -> [f64; 4] {
    let grid = space.location();
    let dims: Vec<i64> = grid.axes().iter().map(|a| a.classes as i64).collect();
    let fix: Vec<i64> = dims
        .iter()
        .enumerate()
        .map(|(a, &d)| if a == 0 { d / 2 } else { 2.min(d - 1) })
        .collect();
    let (n, ni) = (space.len(), space.n_id());
    let mut rng = Pcg64Mcg::seed_from_u64(99);
    let mut total = [0.0; 4];
    let mut post = vec![0.0; n];
    let mut shifted = vec![0.0; n];
    for _ in 0..trials {
        let mut at: Vec<i64> = dims.iter().map(|&d| rng.random_range(0..d)).collect();
        let id = rng.random_range(0..ni);
        post.fill(1.0 / n as f64);
        for t in 1..=50 {
            let coords: Vec<usize> = at.iter().map(|&c| c as usize).collect();
            let l = grid.flat(&coords).unwrap_or(0);
            let list = &by_class[l * ni + id];
            let row = m.row(list[rng.random_range(0..list.len())]);
            let mx = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            post.iter_mut()
                .zip(row)
                .for_each(|(p, &r)| *p *= (r - mx).exp());
            let z: f64 = post.iter().sum();
            post.iter_mut().for_each(|p| *p /= z);
            let mut p_id = vec![0.0; ni];
            let mut p_loc = vec![0.0; grid.len()];
            for (c, &p) in post.iter().enumerate() {
                p_id[c % ni] += p;
                p_loc[c / ni] += p;
            }
            let best_id = argmax(&p_id);
            let best_loc = grid.coords(argmax(&p_loc));
            if p_id[best_id] > theta || t == 50 {
                total[0] += t as f64;
                for a in 0..dims.len().min(2) {
                    total[1 + a] += grid.axes()[a].step * (best_loc[a] as i64 - at[a]).abs() as f64;
                }
                total[3] += space.identity().error(id, best_id);
                break;
            }
            if active {
                // Move by fix (+ noise) - estimate, clamped; shift the belief by the executed move.
                let mut moved = vec![0i64; dims.len()];
                for a in 0..dims.len() {
                    let noise = (sigma * rng.sample::<f64, _>(StandardNormal)).round() as i64;
                    let target =
                        (at[a] + fix[a] + noise - best_loc[a] as i64).clamp(0, dims[a] - 1);
                    moved[a] = target - at[a];
                    at[a] = target;
                }
                for l in 0..grid.len() {
                    let c = grid.coords(l);
                    let src: Option<Vec<usize>> = c
                        .iter()
                        .zip(&moved)
                        .zip(&dims)
                        .map(|((&c, &d), &dim)| {
                            let s = c as i64 - d;
                            (0..dim).contains(&s).then_some(s as usize)
                        })
                        .collect();
                    for i in 0..ni {
                        shifted[l * ni + i] = match &src {
                            Some(s) => post[grid.flat(s).unwrap_or(0) * ni + i],
                            None => 1.0 / n as f64,
                        };
                    }
                }
                let z: f64 = shifted.iter().sum();
                post.iter_mut().zip(&shifted).for_each(|(p, &s)| *p = s / z);
            }
        }
    }
    total.map(|v| v / trials as f64)
}
