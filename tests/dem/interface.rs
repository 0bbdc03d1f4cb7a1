//! Interfaces between materials: a friction override governs slip between its two materials
//! only, and a layered specimen's interface is bonded with the weaker material's bond when
//! (and only when) the scene asks for it.

use std::path::Path;
use triax::dem::{Linear, Material, Params, TimestepMode, Vec3, World, fix};
use triax::progress::Silent;
use triax::scene::triaxial::assemble::assemble;
use triax::scene::triaxial::genesis::generate;
use triax::scene::triaxial::{genesis_input, read_scene};

const R: f64 = 1e-3;
const OVERLAP: f64 = 1e-5;

/// Slides the second ball of each pressed pair along y until it slips; returns the shear
/// over the normal component of the force on each moved ball, taken on the pair's current
/// normal (the mobilised friction).
fn mobilised_friction(w: &mut World<Linear>, moved: &[usize]) -> Vec<f64> {
    for q in 0..w.particles.len() {
        w.particles.fixity[q] = fix::VELOCITY | fix::SPIN;
    }
    for &q in moved {
        w.particles.vel[q] = Vec3::new(0.0, 0.1, 0.0);
    }
    // The shear spring reaches mu K^n U after mu (kn/ks) U of sliding (at most 3.2e-5 m
    // here, 3200 steps): run well past it.
    w.run(6000).unwrap();
    moved
        .iter()
        .map(|&q| {
            let p = &w.particles;
            let n = (p.pos[q] - p.pos[q - 1]).normalize();
            let f = p.force[q];
            let normal = f.dot(&n);
            (f - n * normal).norm() / normal.abs()
        })
        .collect()
}

#[test]
fn a_friction_override_governs_slip_between_its_two_materials_only() {
    let prm = Params {
        local_damping: 0.0,
        timestep: TimestepMode::Fixed { dt: 1e-7 },
        ..Params::default()
    };
    let materials = vec![
        Material::linear("rock", 2650.0, 2e7, 2e7 / 3.5, 0.9),
        Material::linear("sand", 2650.0, 2e7, 2e7 / 3.5, 0.5),
    ];
    let mut w: World<Linear> = World::new(materials, prm).unwrap();
    // rock-rock, sand-rock (the override's pair in the other order) and sand-sand, far apart.
    let pairs = [(0, 0), (1, 0), (1, 1)];
    let mut moved = Vec::new();
    for (k, &(a, b)) in pairs.iter().enumerate() {
        let x0 = Vec3::new(10.0 * R * k as f64, 0.0, 0.0);
        w.add_particle(x0, R, a).unwrap();
        let q = w
            .add_particle(x0 + Vec3::new(2.0 * R - OVERLAP, 0.0, 0.0), R, b)
            .unwrap();
        moved.push(q);
    }
    w.set_pair_friction(0, 1, 0.2);
    let mu = mobilised_friction(&mut w, &moved);
    // At slip the ratio is the coefficient up to the turn of the contact frame with the
    // sliding (3e-2 rad), which the rotated shear force follows to second order (1e-5 seen).
    for (got, want, what) in [
        (mu[0], 0.9, "rock-rock (own friction)"),
        (mu[1], 0.2, "sand-rock (the override)"),
        (mu[2], 0.5, "sand-sand (own friction)"),
    ] {
        assert!(
            (got - want).abs() < 1e-4 * want,
            "{what}: mobilised {got} against {want}"
        );
    }
}

/// A 1 in x 1 in two-layer specimen of about 400 balls: `stiff` below, `soft` above, both
/// bonded (the soft bond weaker and more compliant), its interface bonded or not.
fn two_layers(bonded: bool) -> String {
    format!(
        r#"
kind = "triaxial"
[specimen]
diameter = "1 in"
height = "1 in"
radius_min = "1500 um"
radius_max = "2250 um"
particles = 400
seed = 2
[alternating]
count = 2
materials = ["stiff", "soft"]
[interface]
bonded = {bonded}
[materials.stiff]
kn = 2e7
kn_over_ks = 3.5
friction = 0.56
[materials.stiff.parallel_bond]
kn = 6.56e12
kn_over_ks = 3.5
radius_multiplier = 0.85
normal_strength = "40 MPa"
shear_strength = "40 MPa"
[materials.soft]
kn = 2e7
kn_over_ks = 3.5
friction = 0.56
[materials.soft.parallel_bond]
kn = 1e12
kn_over_ks = 2.0
radius_multiplier = 0.85
normal_strength = "10 MPa"
shear_strength = "12 MPa"
[loading]
confining = "300 psi"
"#
    )
}

/// Bonds of the assembled specimen: (materials of the pair, kn, ks, tensile and shear
/// strength in Pa).
fn bonds_by_material(bonded: bool) -> Vec<((u32, u32), [f64; 4])> {
    let spec = read_scene(Path::new("two_layers.toml"), &two_layers(bonded)).unwrap();
    let packing = generate(&genesis_input(&spec), &Silent).unwrap().0;
    let a = assemble::<Linear>(&spec, &packing).unwrap();
    let w = &a.world;
    let mat = |q: u32| w.particles.material[q as usize];
    let names: Vec<&str> = spec
        .materials
        .iter()
        .map(|m| m.material.name.as_str())
        .collect();
    let soft = names.iter().position(|&n| n == "soft").unwrap() as u32;
    w.bonds
        .iter()
        .map(|b| {
            let k = w.bond_stiffness[b.stiffness_index as usize];
            let s = w.bond_strengths[b.strength_index as usize];
            let (x, y) = (mat(b.i), mat(b.j));
            // Pairs named (stiff = 0, soft = 1) whatever the material table's order.
            let key = |m: u32| u32::from(m == soft);
            let pair = (key(x).min(key(y)), key(x).max(key(y)));
            (pair, [k.kn, k.ks, s.tensile, s.shear])
        })
        .collect()
}

#[test]
fn a_bonded_interface_carries_the_weaker_bond_and_an_unbonded_one_none() {
    let stiff = [6.56e12, 6.56e12 / 3.5, 4e7, 4e7];
    let soft = [1e12, 0.5e12, 1e7, 1.2e7];
    for bonded in [true, false] {
        let bonds = bonds_by_material(bonded);
        let count = |pair| bonds.iter().filter(|(p, _)| *p == pair).count();
        let (within_stiff, within_soft, across) = (count((0, 0)), count((1, 1)), count((0, 1)));
        println!("bonded {bonded}: stiff {within_stiff}, soft {within_soft}, across {across}");
        assert!(within_stiff > 100 && within_soft > 100);
        for (pair, props) in &bonds {
            let want = if *pair == (0, 0) { stiff } else { soft };
            assert_eq!(*props, want, "bond between materials {pair:?}");
        }
        if bonded {
            // A plane through about 200 balls per layer: tens of neighbour pairs across it.
            assert!(across > 10, "only {across} bonds across the interface");
        } else {
            assert_eq!(across, 0);
        }
    }
}
