use super::spec::*;

const HYDROSTONE: &str = r#"
kind = "triaxial"
[specimen]
diameter = "1 in"
height = "2 in"
radius_min = "500 um"
radius_max = "750 um"
particles = 15102
material = "hydrostone"
[materials.hydrostone]
kn = 2e7
kn_over_ks = 3.5
friction = 0.56
[materials.hydrostone.parallel_bond]
kn = 6.56e12
kn_over_ks = 3.5
radius_multiplier = 0.85
normal_strength = "40 MPa"
shear_strength = 4e7
[walls]
kn = 1e6
[loading]
confining = "300 psi"
"#;

fn parse(text: &str) -> TriaxialFile {
    toml::from_str(text).unwrap()
}

#[test]
fn table_4_2_scene_resolves_to_si() {
    let spec = parse(HYDROSTONE).resolve().unwrap();
    assert!((spec.diameter_m - 0.0254).abs() < 1e-15 && (spec.height_m - 0.0508).abs() < 1e-15);
    assert_eq!(spec.particles, 15102);
    assert!((spec.confining_pa - 300.0 * crate::units::PSI).abs() < 1e-6);
    let m = &spec.materials[0];
    assert!((m.ks - 2e7 / 3.5).abs() < 1e-6);
    let pb = m.parallel_bond.as_ref().unwrap();
    assert_eq!((pb.normal_strength_pa, pb.shear_strength_pa), (4e7, 4e7));
    assert_eq!(spec.layers.len(), 1);
    assert_eq!(spec.layers[0].top_m, spec.height_m);
}

#[test]
fn layers_must_add_up_to_the_height() {
    let text = HYDROSTONE.replace("material = \"hydrostone\"\n[materials", "[materials")
        + "[[layers]]\nmaterial = \"hydrostone\"\nthickness = \"1 in\"\n[[layers]]\nmaterial = \"hydrostone\"\nthickness = \"0.5 in\"\n";
    let err = parse(&text).resolve().unwrap_err().to_string();
    assert!(err.contains("layers") && err.contains("add up"), "{err}");
}

#[test]
fn alternating_layers_split_the_height_evenly() {
    let text = HYDROSTONE.replace("material = \"hydrostone\"\n[materials", "[materials")
        + "[materials.sand]\nkn = 1.3e6\nkn_over_ks = 3.5\nfriction = 1.5\n[alternating]\ncount = 4\nmaterials = [\"hydrostone\", \"sand\"]\n";
    let spec = parse(&text).resolve().unwrap();
    assert_eq!(spec.layers.len(), 4);
    let h = spec
        .materials
        .iter()
        .position(|m| m.name == "hydrostone")
        .unwrap();
    assert_eq!(spec.layers[0].material, h);
    assert_ne!(spec.layers[1].material, h);
    assert!((spec.layers[1].top_m - 0.0254).abs() < 1e-15);
    // Interface friction defaults to the smaller material friction.
    assert_eq!(spec.interface_friction, 0.56);
}

#[test]
fn bad_scenes_name_the_field() {
    let cases = [
        (
            HYDROSTONE.replace("\"750 um\"", "\"10 mm\""),
            "specimen.radius_max",
        ),
        (
            HYDROSTONE.replace("\"300 psi\"", "\"300 in\""),
            "loading.confining",
        ),
        (
            HYDROSTONE.replace("material = \"hydrostone\"", "material = \"granite\""),
            "specimen.material",
        ),
        (
            HYDROSTONE.replace("friction = 0.56", "friction = -1"),
            "materials.hydrostone.friction",
        ),
        (
            HYDROSTONE.replace("kind = \"triaxial\"", "kind = \"free\""),
            "kind",
        ),
    ];
    for (text, field) in cases {
        let err = parse(&text).resolve().unwrap_err().to_string();
        assert!(err.contains(field), "expected `{field}` in: {err}");
    }
}

#[test]
fn unknown_fields_are_rejected_by_name() {
    let err = toml::from_str::<TriaxialFile>(&HYDROSTONE.replace("kn = 1e6", "stiffness = 1e6"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("stiffness"), "{err}");
}
