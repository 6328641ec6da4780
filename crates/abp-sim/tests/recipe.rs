//! Recipes: the built-ins parse and match the documented defaults, bad recipes
//! name the offending field, and the same recipe builds byte-identical files.

use abp_data::TapDtype;
use abp_hw::{HandProtocol, SweepAxis, SweepProtocol};
use abp_sim::{HandSimParams, Protocol, Recipe, SimError, Simulator, TapperSimParams};

fn field_of(r: Result<Recipe, SimError>) -> String {
    match r {
        Err(SimError::InvalidParam { field, .. }) => field,
        other => panic!("expected InvalidParam, got {other:?}"),
    }
}

/// `text` with `from` replaced by `to`; `from` must occur (so a stale pattern fails the test).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "pattern {from:?} not in the recipe");
    text.replace(from, to)
}

fn syntax_message(r: Result<Recipe, SimError>) -> String {
    match r {
        Err(SimError::RecipeSyntax { message, .. }) => message,
        other => panic!("expected RecipeSyntax, got {other:?}"),
    }
}

#[test]
fn builtins_parse_and_match_the_defaults() {
    assert_eq!(Recipe::builtin_names(), &["solid-2d", "rl-1d", "hand-6"]);
    let solid = Recipe::builtin("solid-2d").unwrap();
    assert_eq!(
        solid.simulator,
        Simulator::Tapper(TapperSimParams::default())
    );
    assert_eq!(solid.protocol, Protocol::Sweep(SweepProtocol::solid_2d()));
    let rl = Recipe::builtin("rl-1d").unwrap();
    assert_eq!(rl.simulator, Simulator::Tapper(TapperSimParams::rl_1d()));
    assert_eq!(rl.protocol, Protocol::Sweep(SweepProtocol::rl_1d()));
    let hand = Recipe::builtin("hand-6").unwrap();
    assert_eq!(hand.simulator, Simulator::Hand(HandSimParams::default()));
    assert_eq!(hand.protocol, Protocol::Hand(HandProtocol::paper_002()));
    assert_eq!(solid.class_space().unwrap().len(), 1000);
    assert_eq!(rl.class_space().unwrap().len(), 80);
    assert_eq!(hand.class_space().unwrap().len(), 180);
    assert!(matches!(
        Recipe::builtin("solid-3d"),
        Err(SimError::UnknownRecipe { .. })
    ));
    // The files on disk are the embedded ones, and a recipe survives a RON round trip.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../datasets");
    for name in Recipe::builtin_names() {
        let from_file = Recipe::from_path(format!("{dir}/{name}.ron")).unwrap();
        assert_eq!(from_file, Recipe::builtin(name).unwrap());
        assert_eq!(
            Recipe::from_ron(&from_file.to_ron(), name).unwrap(),
            from_file
        );
    }
}

#[test]
fn bad_recipes_name_the_field() {
    let text = include_str!("../../../datasets/solid-2d.ron");
    let neg = edit(
        text,
        "rod_diameters_mm: [4.0, 6.0, 8.0,",
        "rod_diameters_mm: [4.0, 6.0, -8.0,",
    );
    assert_eq!(
        field_of(Recipe::from_ron(&neg, "t")),
        "simulator.rod_diameters_mm[2]"
    );

    let start = text.find("taxels: [").unwrap();
    let end = start + text[start..].find("],").unwrap() + 2;
    let no_taxels = format!("{}taxels: [],{}", &text[..start], &text[end..]);
    assert_eq!(
        field_of(Recipe::from_ron(&no_taxels, "t")),
        "simulator.taxels"
    );

    let step = edit(text, "tap_step_mm: 0.1,", "tap_step_mm: 0.3,");
    assert_eq!(
        field_of(Recipe::from_ron(&step, "t")),
        "protocol.axes[0].tap_step_mm"
    );

    let class = edit(text, "class_mm: 1.0", "class_mm: 3.0");
    assert_eq!(
        field_of(Recipe::from_ron(&class, "t")),
        "protocol.axes[0].class_mm"
    );

    let unknown = edit(text, "adc_bits: 8,", "adc_bits: 8, noise_colour: 2.0,");
    let msg = syntax_message(Recipe::from_ron(&unknown, "t"));
    assert!(msg.contains("noise_colour"), "{msg}");

    let top = edit(text, "seed: 2013,", "seed: 2013, colour: 1,");
    let msg = syntax_message(Recipe::from_ron(&top, "t"));
    assert!(msg.contains("colour"), "{msg}");

    let wide = edit(
        text,
        "range_mm: 20.0, tap_step_mm",
        "range_mm: 30.0, tap_step_mm",
    );
    assert_eq!(
        field_of(Recipe::from_ron(&wide, "t")),
        "protocol.axes[0].range_mm"
    );

    let hand = include_str!("../../../datasets/hand-6.ron");
    let one_rep = edit(hand, "repetitions: 5", "repetitions: 1");
    assert_eq!(
        field_of(Recipe::from_ron(&one_rep, "t")),
        "protocol.repetitions"
    );
    let bad_box = edit(hand, "width_mm: 60.0", "width_mm: 0.0");
    assert_eq!(
        field_of(Recipe::from_ron(&bad_box, "t")),
        "simulator.objects[4].shape.width_mm"
    );

    let mut mixed = Recipe::builtin("hand-6").unwrap();
    mixed.protocol = Protocol::Sweep(SweepProtocol::rl_1d());
    assert_eq!(field_of(mixed.check().map(|()| mixed.clone())), "protocol");

    assert!(matches!(
        Recipe::from_path("/nonexistent/recipe.ron"),
        Err(SimError::Io { .. })
    ));
}

/// The solid-2d recipe on a small sweep (2 rods, 2 x 2 classes, 2 taps each).
fn reduced_solid() -> Recipe {
    let mut r = Recipe::builtin("solid-2d").unwrap();
    r.name = "solid-2d-reduced".into();
    if let Simulator::Tapper(p) = &mut r.simulator {
        p.rod_diameters_mm = vec![4.0, 12.0];
    }
    r.protocol = Protocol::Sweep(SweepProtocol {
        axes: vec![
            SweepAxis {
                name: "x".into(),
                start_mm: 8.0,
                range_mm: 2.0,
                tap_step_mm: 0.5,
                class_mm: 1.0,
            },
            SweepAxis {
                name: "y".into(),
                start_mm: 0.0,
                range_mm: 0.8,
                tap_step_mm: 0.4,
                class_mm: 0.4,
            },
        ],
    });
    r
}

fn files(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["", "train", "test"] {
        let d = dir.join(sub);
        let mut names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect();
        names.sort();
        for p in names {
            out.push((
                p.strip_prefix(dir).unwrap().display().to_string(),
                std::fs::read(&p).unwrap(),
            ));
        }
    }
    out
}

#[test]
fn same_recipe_same_bytes() {
    let recipe = reduced_solid();
    let a = recipe.build().unwrap();
    let b = recipe.clone().build().unwrap();
    assert_eq!(a, b);
    assert_eq!(a.train.len(), 2 * (2 * 2) * 2);
    assert_eq!(a.test.len(), a.train.len());
    assert_eq!(a.train.classes(), a.test.classes());
    assert_ne!(
        a.train.values(),
        a.test.values(),
        "train and test are separate sessions"
    );
    let tmp = tempfile::tempdir().unwrap();
    a.write(&tmp.path().join("a"), TapDtype::F64).unwrap();
    b.write(&tmp.path().join("b"), TapDtype::F64).unwrap();
    let (fa, fb) = (files(&tmp.path().join("a")), files(&tmp.path().join("b")));
    assert!(
        fa.len() >= 5,
        "{:?}",
        fa.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert_eq!(fa, fb);
    // Another seed gives other data.
    let mut other = recipe;
    other.seed += 1;
    assert_ne!(other.build().unwrap().train.values(), a.train.values());
}

#[test]
fn hand_recipe_stacks_four_test_repetitions() {
    let mut r = Recipe::builtin("hand-6").unwrap();
    if let Protocol::Hand(h) = &mut r.protocol {
        h.orientations = 5;
        h.step_deg = 72.0;
    }
    let d = r.build().unwrap();
    assert_eq!(d.manifest.location[0].name, "orientation");
    assert_eq!(d.manifest.location[0].unit, "deg");
    assert_eq!(d.manifest.identity.labels[5], "white box");
    assert!(d.manifest.identity.values.is_none());
    assert_eq!(d.train.len(), 6 * 5);
    assert_eq!(d.test.len(), 4 * 6 * 5);
    assert_eq!((d.train.samples(), d.train.channels()), (50, 5));
    // Each test repetition holds every class once, in the training order.
    for rep in 0..4 {
        assert_eq!(
            &d.test.classes()[rep * 30..(rep + 1) * 30],
            d.train.classes()
        );
    }
}

#[test]
#[ignore = "full builds: run with `cargo test -p abp-sim -- --ignored`"]
fn full_builtins_build() {
    for name in Recipe::builtin_names() {
        let d = Recipe::builtin(name).unwrap().build().unwrap();
        assert_eq!(
            d.train.len(),
            d.space.len()
                * if *name == "hand-6" {
                    1
                } else if *name == "rl-1d" {
                    20
                } else {
                    10
                }
        );
    }
}
