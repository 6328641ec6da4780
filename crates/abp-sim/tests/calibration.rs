//! Calibration of the SOLID 2-D data set against the histogram model (slow: builds
//! all 20,000 taps). Run with `cargo test --release -p abp-sim -- --ignored`.

use abp_model::{HistogramModel, HistogramParams};
use abp_sim::Recipe;

#[test]
#[ignore = "builds the full solid-2d data set; run with --ignored (release recommended)"]
fn single_tap_identity_accuracy_is_informative_and_worse_at_the_ends() {
    let data = Recipe::builtin("solid-2d").unwrap().build().unwrap();
    let params = HistogramParams::default().check().unwrap();
    let model = HistogramModel::train(&data.space, &data.train, &params).unwrap();
    let m = model.likelihood_matrix(&data.test).unwrap();
    let space = &data.space;
    let grid = space.location();
    let nx = grid.axes()[0].classes;
    let mut ok = vec![0.0; nx];
    let mut n = vec![0.0; nx];
    for (t, c) in data.test.classes().iter().enumerate() {
        let row = m.row(t);
        let best = (0..row.len())
            .max_by(|&a, &b| row[a].total_cmp(&row[b]))
            .unwrap();
        let x = grid.coord(space.loc_of(*c), 0);
        ok[x] += f64::from(u8::from(best % space.n_id() == space.id_of(*c)));
        n[x] += 1.0;
    }
    let acc = |xs: std::ops::Range<usize>| {
        xs.clone().map(|x| ok[x]).sum::<f64>() / xs.map(|x| n[x]).sum::<f64>()
    };
    let overall = acc(0..nx);
    let (ends, middle) = ((acc(0..3) + acc(nx - 3..nx)) / 2.0, acc(7..13));
    assert!(overall > 0.35 && overall < 0.8, "overall {overall}");
    assert!(middle > ends + 0.15, "middle {middle} vs ends {ends}");
}
