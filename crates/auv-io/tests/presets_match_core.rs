//! The preset files and the presets `auv-core` builds in code are the same vehicles, number
//! for number (the core's physics tests run on the latter).

#[test]
fn the_core_presets_are_the_preset_files() {
    for name in ["bluerov2-heavy", "bluerov2-heavy-wu2018"] {
        let file = auv_io::load_vehicle_file(name).unwrap();
        assert_eq!(
            Some(file.params.clone()),
            auv_core::sim::presets::params(name),
            "{name}"
        );
    }
    let v = auv_io::load_vehicle_file("bluerov2-heavy")
        .unwrap()
        .vehicle6()
        .unwrap();
    let core = auv_core::sim::presets::bluerov2_heavy();
    assert_eq!(v.model.params(), core.model.params());
    // The kinds (thruster layout and curves), by their full description.
    assert_eq!(format!("{:?}", v.kind), format!("{:?}", core.kind));
    assert_eq!(v.battery, core.battery);
}
