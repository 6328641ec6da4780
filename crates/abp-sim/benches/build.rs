//! Building the SOLID 2-D data set (20,000 taps: train and test sessions) from its recipe,
//! and single simulated taps.

use abp_hw::{CartesianTapper, Position};
use abp_sim::{Recipe, TapperSim, TapperSimParams};
use criterion::{Criterion, criterion_group, criterion_main};

fn build_solid_2d(c: &mut Criterion) {
    let recipe = Recipe::builtin("solid-2d").expect("built-in recipe");
    let mut g = c.benchmark_group("build");
    g.sample_size(10);
    g.bench_function("solid-2d (20,000 taps)", |b| {
        b.iter(|| recipe.build().expect("build"));
    });
    let rl = Recipe::builtin("rl-1d").expect("built-in recipe");
    g.bench_function("rl-1d (3,200 taps)", |b| {
        b.iter(|| rl.build().expect("build"))
    });
    let hand = Recipe::builtin("hand-6").expect("built-in recipe");
    g.bench_function("hand-6 (900 grasps)", |b| {
        b.iter(|| hand.build().expect("build"))
    });
    g.finish();
}

fn single_tap(c: &mut Criterion) {
    let mut sim = TapperSim::new(&TapperSimParams::default(), 1).expect("params");
    sim.set_object(4).expect("rod");
    let at = Position::new(&[10.0, 1.0]).expect("position");
    sim.move_to(&at).expect("move");
    c.bench_function("tap (12 mm rod, centre)", |b| {
        b.iter(|| sim.tap().expect("tap"))
    });
}

criterion_group!(benches, build_solid_2d, single_tap);
criterion_main!(benches);
