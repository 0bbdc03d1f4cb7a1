//! Bond extremes. Strength ~0: every parallel bond of a packing breaks in the first steps of
//! a uniform expansion, each break logged once with finite stresses, the energy books finite.
//! Huge strength: a bonded chain of touching balls pulled apart never breaks and its end
//! force follows the closed form F = (pb_kn A / links) x elongation (the unbonded contacts
//! carry no tension, so the bonds alone act, in series).

use super::lattice;
use std::collections::BTreeSet;
use std::f64::consts::PI;
use triax::dem::{Linear, Material, ParallelBondParams, Params, Vec3, World, fix};

const R: f64 = 0.001;
const PB_KN: f64 = 6.56e12;
const LAMBDA: f64 = 0.85;

fn bond(strength: f64) -> ParallelBondParams {
    ParallelBondParams {
        kn: PB_KN,
        ks: PB_KN / 3.5,
        radius_multiplier: LAMBDA,
        tensile_strength: strength,
        shear_strength: strength,
        tensile_std: 0.0,
        shear_std: 0.0,
    }
}

fn rock() -> Material {
    Material::linear("rock", 2650.0, 2e7, 2e7 / 3.5, 0.5)
}

#[test]
fn bonds_of_strength_1_pa_all_break_at_once_and_each_is_logged() {
    // 125 balls of radius R exactly 2 R apart: every neighbour pair touches.
    let mut w: World<Linear> = lattice(vec![rock()], Params::default(), 5, 2.0 * R, (R, R), 1);
    let installed = w
        .install_parallel_bonds(0, 0, &bond(1.0), 1e-3 * R, 1)
        .unwrap();
    assert_eq!(installed, 3 * 5 * 5 * 4, "the lattice's neighbour pairs");
    // Uniform expansion at 1/s about the centre: every bond opens from the first step.
    let centre = Vec3::repeat(4.0 * R);
    for q in 0..w.particles.len() {
        w.particles.vel[q] = (w.particles.pos[q] - centre) * 1.0;
    }
    w.run(20).unwrap();
    super::assert_state_finite(&w);
    assert_eq!(w.intact_bond_count(), 0);
    assert_eq!(w.cracks.len(), installed, "one crack per bond");
    let logged: BTreeSet<[u32; 2]> = w.cracks.iter().map(|c| c.particles).collect();
    let bonded: BTreeSet<[u32; 2]> = w.bonds.iter().map(|b| [b.i, b.j]).collect();
    assert_eq!(logged, bonded, "the crack log names each bonded pair");
    for c in &w.cracks {
        assert!(c.step <= 1, "a bond survived to step {}", c.step);
        assert!(
            c.tensile.is_finite()
                && c.shear.is_finite()
                && c.position.iter().all(|x| x.is_finite())
        );
    }
    let e = w.energy();
    assert!(
        e.total().is_finite() && e.bond_break.is_finite() && e.bond_strain == 0.0,
        "{e:?}"
    );
}

#[test]
fn bonds_of_huge_strength_never_break_and_follow_the_series_closed_form() {
    let links = 4;
    let mut w: World<Linear> = World::new(vec![rock()], Params::default()).unwrap();
    for q in 0..=links {
        w.add_particle(Vec3::new(2.0 * R * q as f64, 0.0, 0.0), R, 0)
            .unwrap();
    }
    let strong = bond(1e30);
    for q in 0..links {
        w.add_parallel_bond(q, q + 1, &strong).unwrap();
    }
    // Ball 0 held, the last pulled along x at 1 mm/s: quasi-static (the chain's wave transit
    // takes a few steps, the pull about 80 000), to an elongation of 1 % of R per link.
    let speed = 1e-3;
    w.particles.fixity[0] = fix::VELOCITY | fix::SPIN;
    w.particles.fixity[links] = fix::VELOCITY | fix::SPIN;
    w.particles.vel[links] = Vec3::new(speed, 0.0, 0.0);
    w.step().unwrap();
    let steps = (0.01 * R * links as f64 / (speed * w.timestep())) as u64;
    w.run(steps).unwrap();
    super::assert_state_finite(&w);
    assert!(w.cracks.is_empty() && w.intact_bond_count() == links);
    let elongation = w.particles.pos[links].x - 2.0 * R * links as f64;
    let area = PI * (LAMBDA * R).powi(2);
    let want = PB_KN * area / links as f64 * elongation;
    // The bonds pull the held end ball towards +x.
    let got = w.particles.force[0].x;
    // Local damping and the finite pull rate leave the interior balls a velocity-
    // proportional lag (2e-5 of the force at this rate); 1e-3 bounds it with margin (one link
    // too many or too few is off by 20 % or more).
    assert!(
        (got / want - 1.0).abs() < 1e-3,
        "end force {got:e} N vs {want:e} N"
    );
}
