use super::spec::*;

/// About 250 Table 4.2 hydrostone balls (D/d 5) in the 1 in x 2 in cylinder, 300 psi,
/// sheared to 0.4 % strain at 20/s: about a second in release.
pub(crate) const TINY: &str = r#"
kind = "triaxial"
[specimen]
diameter = "1 in"
height = "2 in"
radius_min = "2032 um"
radius_max = "3048 um"
particles = 250
seed = 3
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
shear_strength = "40 MPa"
[loading]
confining = "300 psi"
strain_rate = 20.0
axial_strain_limit = 0.004
[output]
curve_every = 20
"#;

/// The source study's Table 4.1 specimen of Table 4.2 hydrostone at 300 psi (15102 balls).
const HYDROSTONE: &str = include_str!("../../../tests/fixtures/table_4_2_hydrostone.toml");

fn parse(text: &str) -> TriaxialFile {
    toml::from_str(text).unwrap()
}

#[test]
fn a_scene_sets_its_analysis_profile_and_writes_it_back_only_when_set() {
    use crate::analysis::reduce::MembraneCorrection;
    let plain = parse(TINY);
    assert_eq!(plain.resolve().unwrap().analysis, Default::default());
    assert!(!toml::to_string(&plain).unwrap().contains("[analysis]"));
    let with = format!("{TINY}\n[analysis]\nmembrane = \"seed-eq15\"\n");
    let file = parse(&with);
    assert_eq!(
        file.resolve().unwrap().analysis.reduce.membrane,
        Some(MembraneCorrection::SeedEq15)
    );
    assert!(toml::to_string(&file).unwrap().contains("[analysis]"));
    let bad = format!("{TINY}\n[analysis]\nmembrane = \"rubber\"\n");
    let e = parse(&bad).resolve().err().unwrap().to_string();
    assert!(e.contains("analysis.membrane"), "{e}");
}

#[test]
fn table_4_2_scene_resolves_to_si() {
    let spec = parse(HYDROSTONE).resolve().unwrap();
    assert!((spec.diameter_m - 0.0254).abs() < 1e-15 && (spec.height_m - 0.0508).abs() < 1e-15);
    assert_eq!(spec.particles, 15102);
    assert!((spec.confining_pa - 300.0 * crate::units::PSI).abs() < 1e-6);
    let m = &spec.materials[0];
    assert!((m.material.ks - 2e7 / 3.5).abs() < 1e-6);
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
        .position(|m| m.material.name == "hydrostone")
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

// ---- genesis, assembly and the protocol on small specimens (a few hundred particles) ----

use super::assemble::assemble;
use super::{genesis::GenesisInput, genesis::generate, genesis_input, run_triaxial};
use crate::dem::Linear;
use crate::progress::Silent;
use crate::scene::packing::{read as read_packing, text as packing_text};

/// A coarse Table 4.1 specimen (1 in x 2 in, radii x3: about 560 particles) with the
/// Table 4.2 hydrostone, confined at 300 psi; tests edit the text.
fn coarse(lateral: &str) -> String {
    HYDROSTONE
        .replace("\"500 um\"", "\"1500 um\"")
        .replace("\"750 um\"", "\"2250 um\"")
        .replace("particles = 15102", "particles = 560")
        + &format!("lateral = \"{lateral}\"\nstrain_rate = 5.0\naxial_strain_limit = 0.006\n")
}

/// A 1 in x 1 in vessel, radii 1-1.5 mm: 944 particles (the drawn radii fill 62 %).
fn small_genesis() -> GenesisInput {
    GenesisInput {
        diameter_m: 0.0254,
        height_m: 0.0254,
        radius_range_m: (1e-3, 1.5e-3),
        particles: 944,
        seed: 7,
        kn: 2e7,
        stress_pa: 1e5,
        threads: None,
    }
}

#[test]
fn genesis_fills_the_vessel_at_the_requested_stress() {
    let input = small_genesis();
    let (packing, stats) = generate(&input, &Silent).unwrap();
    assert_eq!(packing.radii.len(), 944);
    let (radius, h) = (0.5 * input.diameter_m, input.height_m);
    for (x, &r) in packing.centres.iter().zip(&packing.radii) {
        // Centres inside the vessel; overlaps with the walls at 0.1 MPa are tiny (the contact
        // force ~ sigma d^2 ~ 2 N over k = 1e7 N/m: under 1e-6 m), but the last floater
        // growth (1 % of r) may not have relaxed fully: allow 3 % of r.
        assert!(x.x.hypot(x.y) + r <= radius + 0.03 * r, "{x:?} r {r}");
        assert!(
            x.z - r >= -0.03 * r && x.z + r <= h + 0.03 * r,
            "{x:?} r {r}"
        );
    }
    // The stress loop accepts 20 % (STRESS_TOLERANCE).
    assert!(
        (stats.stress_pa - 1e5).abs() <= 0.2 * 1e5,
        "stress {}",
        stats.stress_pa
    );
    // A random packing of spheres in a narrow vessel (D/d about 10): between random close
    // packing (0.36) and a loose random packing with strong wall effects (0.5).
    assert!(
        (0.36..0.5).contains(&stats.porosity),
        "porosity {}",
        stats.porosity
    );
    // Radii stay near the drawn range: the stress installation scales them all by a few
    // percent, floater elimination grows a floater by at most 1.01^10 - 1 = 10.5 %.
    let r_min = packing.radii.iter().copied().fold(f64::INFINITY, f64::min);
    let r_max = packing.radii.iter().copied().fold(0.0, f64::max);
    assert!(
        r_min > 0.9 * 1e-3 && r_max < 1.15 * 1.5e-3,
        "{r_min} {r_max}"
    );
    // Floater elimination leaves a small fraction of balls with under 3 contacts (this
    // vessel is only 10 diameters wide, so wall rattlers abound: allow 5 %).
    assert!(stats.floaters * 20 <= 944, "{} floaters", stats.floaters);
}

#[test]
fn genesis_ends_jammed_in_equilibrium() {
    // A frictionless packing in static equilibrium is jammed: isostatic in the bulk (6 contacts
    // per ball, O'Hern et al. 2003, Phys. Rev. E 68, 011306), fewer at the walls and on
    // rattlers. Below 4 the packing was still moving when genesis stopped (its vessel stress a
    // dynamic overshoot), and it would rearrange under the test.
    let (packing, _) = generate(&small_genesis(), &Silent).unwrap();
    let n = packing.radii.len();
    let mut touching = 0;
    for i in 0..n {
        for j in i + 1..n {
            let gap = (packing.centres[j] - packing.centres[i]).norm()
                - packing.radii[i]
                - packing.radii[j];
            touching += usize::from(gap < 0.0);
        }
    }
    let coordination = 2.0 * touching as f64 / n as f64;
    assert!(
        (4.0..6.0).contains(&coordination),
        "coordination {coordination}"
    );
}

#[test]
fn a_vessel_far_too_large_for_its_balls_names_the_particle_count() {
    // 50 balls fill 3 % of the vessel: the stress installation grows them by at most
    // 1.005^200 = 2.7x, about what jamming would need, and runs out of corrections.
    let few = GenesisInput {
        particles: 50,
        ..small_genesis()
    };
    let error = generate(&few, &Silent).unwrap_err().to_string();
    assert!(error.contains("specimen.particles"), "{error}");
    assert!(error.contains("the radii grew"), "{error}");
}

#[test]
fn genesis_is_deterministic_and_seeded() {
    let input = small_genesis();
    let a = generate(&input, &Silent).unwrap().0;
    let b = generate(&input, &Silent).unwrap().0;
    assert_eq!(a, b);
    let reseeded = GenesisInput { seed: 8, ..input };
    let c = generate(&reseeded, &Silent).unwrap().0;
    assert_ne!(a.centres, c.centres);
}

#[test]
fn genesis_ignores_strengths_and_friction() {
    // Calibration edits these between runs: the genesis input, hence the packing, must not move.
    let base = parse(&coarse("servo")).resolve().unwrap();
    let mut edited = base.clone();
    edited.materials[0].material.friction = 0.9;
    edited.materials[0].material.kn = 5e7;
    edited.materials[0]
        .parallel_bond
        .as_mut()
        .unwrap()
        .normal_strength_pa = 9e7;
    edited.confining_pa = 7e6;
    assert_eq!(genesis_input(&base), genesis_input(&edited));
    let mut reseeded = base.clone();
    reseeded.seed += 1;
    assert_ne!(genesis_input(&base), genesis_input(&reseeded));
}

#[test]
fn packing_text_round_trips_exactly() {
    let (packing, _) = generate(&small_genesis(), &Silent).unwrap();
    let path = std::env::temp_dir().join(format!("triax-packing-{}.txt", std::process::id()));
    std::fs::write(&path, packing_text(&packing)).unwrap();
    // `{:e}` prints the shortest decimal that parses back to the same f64.
    assert_eq!(read_packing(&path).unwrap(), packing);
    std::fs::remove_file(&path).ok();
}

#[test]
fn layers_assign_materials_and_bond_only_hydrostone() {
    let text = coarse("servo").replace("material = \"hydrostone\"\n[materials", "[materials")
        + "[materials.sand]\nkn = 1.3e6\nkn_over_ks = 3.5\nfriction = 1.5\n[alternating]\ncount = 2\nmaterials = [\"hydrostone\", \"sand\"]\n";
    let spec = parse(&text).resolve().unwrap();
    let packing = generate(&genesis_input(&spec), &Silent).unwrap().0;
    let a = assemble::<Linear>(&spec, &packing).unwrap();
    let w = &a.world;
    let hydro = spec
        .materials
        .iter()
        .position(|m| m.material.name == "hydrostone")
        .unwrap() as u32;
    let half = 0.5 * spec.height_m;
    for (x, &m) in w.particles.pos.iter().zip(&w.particles.material) {
        assert_eq!(m == hydro, x.z < half, "z {} material {m}", x.z);
    }
    assert!(a.bonds_installed > 0 && a.bonds_installed == w.bonds.len());
    for b in &w.bonds {
        assert_eq!(w.particles.material[b.i as usize], hydro);
        assert_eq!(w.particles.material[b.j as usize], hydro);
    }
}

#[test]
fn servo_holds_the_confining_stress_within_half_a_percent() {
    let spec = parse(&coarse("servo")).resolve().unwrap();
    let out = run_triaxial(&spec, &Default::default()).unwrap();
    let c = &out.summary.confining;
    let rms = c.rms_relative_error.unwrap();
    // The issue's requirement: RMS relative error under 0.5 % after the first 0.1 % strain.
    assert!(rms < 5e-3, "servo RMS error {rms}");
    assert!((c.mean_applied_pa - c.target_pa).abs() < 5e-3 * c.target_pa);
    // The bonded specimen carries a deviator well above the confinement before 0.6 % strain.
    assert!(out.summary.peak.deviator_stress_pa > c.target_pa);
    // Genesis leaves the packing at rest: consolidation breaks hardly any bond (1 %).
    let b = &out.summary.bonds;
    assert!(b.installed > 0);
    assert!(out.summary.cracks.during_consolidation * 100 <= b.installed);
    // Quasi-static by the inertial number (GDR MiDi: I < 1e-3).
    assert!(out.summary.inertial_number_max < 1e-3);
}

#[test]
fn a_timestep_that_would_never_end_the_test_is_refused_naming_the_stiffness() {
    let text = coarse("servo").replace("kn = 2e7", "kn = 1e300");
    let e = parse(&text).resolve().unwrap_err().to_string();
    assert!(
        e.contains("materials.hydrostone.kn") && e.contains("steps"),
        "{e}"
    );
    parse(&coarse("servo")).resolve().unwrap();
}

#[test]
fn membrane_applies_seed_eq_14_15() {
    let spec = parse(&coarse("membrane")).resolve().unwrap();
    let out = run_triaxial(&spec, &Default::default()).unwrap();
    let r = &out.record;
    let conf = r
        .channel(crate::record::Channel::ConfiningPressure)
        .unwrap();
    let ea = r.channel(crate::record::Channel::AxialStrain).unwrap();
    let radial = r.channel(crate::record::Channel::RadialStrain).unwrap();
    let d = spec.diameter_m;
    for ((&c, &e), &er) in conf.iter().zip(ea).zip(radial) {
        // The pressure applied is P + sigma_bp(D, eps) by eq. 15 with D the current diameter,
        // about D0 (1 - eps_r). The diameter the run uses differs from D0 (1 - eps_r) by the
        // consolidation strain (< 1e-3), which moves 0.038/D kPa (1.5 kPa) by under 2 Pa:
        // a relative tolerance of 1e-5 on 2 MPa.
        let expected = spec.confining_pa
            + crate::analysis::reduce::eq15_membrane_correction_pa(d * (1.0 - er), e);
        assert!((c - expected).abs() < 1e-5 * expected, "{c} vs {expected}");
    }
    // The ring carries P (plus eq. 15) over the whole lateral area.
    let eff = out.summary.confining.membrane_effective_pa.unwrap();
    let delivered = out.summary.confining.mean_applied_pa;
    assert!(
        (eff - delivered).abs() < 1e-2 * delivered,
        "{eff} vs {delivered}"
    );
}

#[test]
fn the_membrane_carries_p_over_the_lateral_area_at_every_preset_resolution() {
    use super::fidelity::Preset;
    for preset in [Preset::Fast, Preset::Balanced, Preset::Accurate] {
        let base = parse(
            &coarse("membrane")
                .replace("axial_strain_limit = 0.006", "axial_strain_limit = 0.0002"),
        )
        .resolve()
        .unwrap();
        let spec = preset.apply(&base).unwrap();
        let out = run_triaxial(&spec, &Default::default()).unwrap();
        let c = &out.summary.confining;
        let eff = c.membrane_effective_pa.unwrap();
        // Within 1 % of P times the lateral area (the eq. 15 term is under 0.1 % at this strain).
        assert!(
            (eff - spec.confining_pa).abs() < 1e-2 * spec.confining_pa,
            "{}: {eff} vs {}",
            preset.name(),
            spec.confining_pa
        );
    }
}

#[test]
fn unreachable_confinement_is_refused_at_validation_and_by_the_servo() {
    let text = coarse("servo").replace("\"300 psi\"", "\"1e13 Pa\"");
    let e = parse(&text).resolve().unwrap_err().to_string();
    // The coarse hydrostone contact (ball springs 1e7 N/m in series plus the bond's 5.2e7 N/m)
    // carries about 4e9 Pa at half a radius of overlap.
    assert!(
        e.contains("loading.confining") && e.contains("at most about 4."),
        "{e}"
    );
    // Past validation (a spec edited after it), the servo still finds the wall cannot get there.
    let mut spec = parse(&coarse("servo")).resolve().unwrap();
    spec.confining_pa = 1e13;
    let err = run_triaxial(&spec, &Default::default()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, crate::Error::Numerical { .. }), "{msg}");
    assert!(msg.contains("lateral") && msg.contains("1e13"), "{msg}");
}

fn tiny_at_rate(rate: f64) -> TriaxialSpec {
    let text = TINY.replace("strain_rate = 20.0", &format!("strain_rate = {rate}"));
    super::read_scene(std::path::Path::new("tiny.toml"), &text).unwrap()
}

#[test]
fn the_inertial_number_warning_fires_on_a_fast_run_only() {
    // I = rate d sqrt(rho / p), d = 5.08 mm, rho = 2650, p ~ 2.5 MPa (300 psi + q / 3):
    // about 0.033 at 200/s and 3.3e-4 at 2/s, on either side of 1e-3 by a factor of 3 or more.
    let fast = super::run_triaxial(&tiny_at_rate(200.0), &Default::default())
        .unwrap()
        .summary;
    assert!(
        fast.inertial_number_max > 1e-2,
        "{}",
        fast.inertial_number_max
    );
    assert!(
        fast.warnings.iter().any(|w| w.contains("not quasi-static")),
        "{:?}",
        fast.warnings
    );
    let slow = super::run_triaxial(&tiny_at_rate(2.0), &Default::default())
        .unwrap()
        .summary;
    assert!(
        slow.inertial_number_max < 1e-3,
        "{}",
        slow.inertial_number_max
    );
    assert!(!slow.warnings.iter().any(|w| w.contains("quasi-static")));
}

#[test]
fn check_rate_reruns_at_half_the_rate_and_compares_the_peaks() {
    let dir = std::env::temp_dir().join(format!("triax-check-rate-{}", std::process::id()));
    let text = TINY.replace("strain_rate = 20.0", "strain_rate = 4.0");
    let path = dir.join("tiny.toml");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&path, &text).unwrap();
    let options = super::RunOptions {
        check_rate: true,
        ..Default::default()
    };
    let s = super::run_file(&path, &text, &dir.join("out"), &options).unwrap();
    let check = s.rate_check.unwrap();
    assert_eq!(check.half_strain_rate, 2.0);
    // The rerun is the same test at 2/s: its peak is that of a direct run at 2/s.
    let direct = super::run_triaxial(&tiny_at_rate(2.0), &Default::default())
        .unwrap()
        .summary;
    assert_eq!(
        check.half_rate_peak_deviator_pa,
        direct.peak.deviator_stress_pa
    );
    let expected =
        (direct.peak.deviator_stress_pa - s.peak.deviator_stress_pa) / s.peak.deviator_stress_pa;
    assert_eq!(check.peak_change, expected);
    let warned = s.warnings.iter().any(|w| w.contains("rate-dependent"));
    assert_eq!(warned, expected.abs() > super::RATE_CHECK_TOLERANCE);
    let json = std::fs::read_to_string(dir.join("out/summary.json")).unwrap();
    assert!(json.contains("\"rate_check\"") && json.contains("\"inertial_number_max\""));
}

#[test]
fn a_fidelity_override_reaches_the_run() {
    let dir = std::env::temp_dir().join(format!("triax-fidelity-run-{}", std::process::id()));
    let path = dir.join("tiny.toml");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&path, TINY).unwrap();
    let options = super::RunOptions {
        fidelity: Some(super::fidelity::Fidelity {
            resolution: Some(4.0),
            ..Default::default()
        }),
        ..Default::default()
    };
    let s = super::run_file(&path, TINY, &dir.join("out"), &options).unwrap();
    // D/d 5 -> 4 at the same solid volume: 250 (4/5)^3 = 128 balls.
    assert_eq!(s.particles, 128);
}

#[test]
fn a_scene_models_only_what_it_requires() {
    // Sand (no parallel_bond table): no bond is installed and none is carried through the run;
    // the servo scene has no membrane particles, the membrane scene no lateral wall.
    let start = TINY.find("[materials.hydrostone.parallel_bond]").unwrap();
    let end = TINY.find("[loading]").unwrap();
    let sand_text = format!("{}{}", &TINY[..start], &TINY[end..]);
    let path = std::path::Path::new("sand.toml");
    let sand = super::read_scene(path, &sand_text).unwrap();
    assert!(sand.materials[0].parallel_bond.is_none());
    let packing = generate(&genesis_input(&sand), &Silent).unwrap();
    let servo = super::assemble::assemble::<Linear>(&sand, &packing.0).unwrap();
    assert_eq!((servo.bonds_installed, servo.world.bonds.len()), (0, 0));
    assert!(servo.ring.is_empty());
    assert_eq!(servo.world.walls().len(), 3);
    let mut membrane_spec = sand.clone();
    membrane_spec.lateral = LateralBoundary::Membrane;
    let membrane = super::assemble::assemble::<Linear>(&membrane_spec, &packing.0).unwrap();
    assert!(!membrane.ring.is_empty());
    assert_eq!(membrane.world.walls().len(), 2);
    let run = super::run_triaxial(&sand, &Default::default())
        .unwrap()
        .summary;
    assert_eq!(
        (run.bonds.installed, run.cracks.tensile + run.cracks.shear),
        (0, 0)
    );
    // The bonded scene on the same packing does install bonds (the check above can fail).
    let bonded = super::read_scene(path, TINY).unwrap();
    assert!(
        super::assemble::assemble::<Linear>(&bonded, &packing.0)
            .unwrap()
            .bonds_installed
            > 0
    );
}

#[test]
fn a_hertz_specimen_is_sheared_at_its_confinement() {
    // The tiny specimen of unbonded Hertz-Mindlin spheres (G 10 GPa, nu 0.25, glass-like)
    // sheared at 5/s: the servo, acting on the tangent stiffness of the wall contacts, holds
    // 300 psi, and the test is quasi-static.
    let start = TINY.find("[materials.hydrostone.parallel_bond]").unwrap();
    let end = TINY.find("[loading]").unwrap();
    let text = format!("law = \"hertz\"\n{}{}", &TINY[..start], &TINY[end..])
        .replace(
            "kn = 2e7\nkn_over_ks = 3.5\n",
            "shear_modulus = 1e10\npoisson = 0.25\n",
        )
        .replace("strain_rate = 20.0", "strain_rate = 5.0");
    let spec = super::read_scene(std::path::Path::new("hertz.toml"), &text).unwrap();
    assert_eq!(spec.law, Law::Hertz);
    let s = run_triaxial(&spec, &Default::default()).unwrap().summary;
    let c = &s.confining;
    let rms = c.rms_relative_error.unwrap();
    assert!(rms < 1e-2, "servo RMS error {rms}");
    assert!((c.mean_applied_pa - c.target_pa).abs() < 1e-2 * c.target_pa);
    assert!(s.inertial_number_max < 1e-3, "{}", s.inertial_number_max);
    // A frictional packing sheared at 300 psi carries a deviator of the order of the confinement.
    let q = s.peak.deviator_stress_pa;
    assert!(
        q > 0.2 * c.target_pa && q < 5.0 * c.target_pa,
        "peak deviator {q}"
    );
    // Without kn the linear law is refused by name.
    let linear = text.replace("law = \"hertz\"\n", "");
    let err = super::read_scene(std::path::Path::new("linear.toml"), &linear).unwrap_err();
    assert!(err.to_string().contains("materials.hydrostone.kn"), "{err}");
}

#[test]
fn membrane_and_servo_agree_on_the_same_packing_before_failure() {
    // The same packing (seed) confined at P by the servo-controlled rigid wall and by the
    // membrane: both deliver P on average, and before the bonds break the specimen's
    // stiffness depends on its contacts and the lateral stress, not on how that stress is
    // applied.
    let modulus = |out: &super::TriaxialOutcome| {
        out.properties
            .youngs_modulus
            .iter()
            .find(|m| m.method == crate::analysis::result::ModulusMethod::LinearAuto)
            .map(|m| m.value_pa)
            .unwrap()
    };
    let run = |lateral: &str| {
        let text =
            coarse(lateral).replace("axial_strain_limit = 0.006", "axial_strain_limit = 0.002");
        let spec = parse(&text).resolve().unwrap();
        run_triaxial(&spec, &Default::default()).unwrap()
    };
    let (servo, membrane) = (run("servo"), run("membrane"));
    let p = 300.0 * crate::units::PSI;
    for out in [&servo, &membrane] {
        let applied = out.summary.confining.mean_applied_pa;
        assert!((applied / p - 1.0).abs() < 1e-2, "{applied} vs {p}");
    }
    let (es, em) = (modulus(&servo), modulus(&membrane));
    // Measured 0.7 % apart: what differs is only how the outer ring of balls is loaded
    // (one rigid frictionless wall against a ring of membrane balls), a few per cent of the
    // contacts at this resolution; 3 % allows for that and still fails a boundary that
    // loads the specimen at another stress or stiffens it.
    assert!(
        (em / es - 1.0).abs() < 0.03,
        "E servo {es:e}, membrane {em:e}"
    );
}
