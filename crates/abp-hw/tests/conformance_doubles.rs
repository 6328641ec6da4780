//! The conformance suite on the test doubles, through the public macros.

use abp_core::Contact;
use abp_hw::{
    AxisRange, Degrees, Millimetres, ScriptedHand, ScriptedTapper, Workspace, WristRange,
};

fn tapper_2d() -> ScriptedTapper {
    let ws = Workspace::new(vec![
        AxisRange::new("x", Millimetres(0.0), Millimetres(20.0)).unwrap(),
        AxisRange::new("y", Millimetres(0.0), Millimetres(4.0)).unwrap(),
    ])
    .unwrap();
    let script = (0..3)
        .map(|i| Contact::new(50, 12, vec![f64::from(i); 600]).unwrap())
        .collect();
    ScriptedTapper::new(ws, script).unwrap()
}

fn tapper_1d() -> ScriptedTapper {
    let ws = Workspace::new(vec![
        AxisRange::new("x", Millimetres(-8.0), Millimetres(8.0)).unwrap(),
    ])
    .unwrap();
    ScriptedTapper::new(ws, vec![Contact::new(50, 12, vec![0.5; 600]).unwrap()]).unwrap()
}

fn hand() -> ScriptedHand {
    let wrist = WristRange::new(Degrees(0.0), Degrees(348.0)).unwrap();
    ScriptedHand::new(wrist, vec![Contact::new(50, 5, vec![1.0; 250]).unwrap()]).unwrap()
}

abp_hw::tapper_conformance!(scripted_tapper_2d, tapper_2d);
abp_hw::tapper_conformance!(scripted_tapper_1d, || tapper_1d());
abp_hw::hand_conformance!(scripted_hand, hand);
