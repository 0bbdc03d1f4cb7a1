//! The extremes matrix (see `docs/extremes.md`): each case ends in a correct
//! result, checked against a closed form or a conservation law, or in a clear error naming
//! the parameter, particles or step; never NaN, infinity or a hang. Small sizes: the whole
//! module runs in seconds in release.

mod bonds;
mod friction;
mod labdata;
mod neighbors;
mod stiffness;
mod timestep;
mod triaxial;

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use triax::dem::{ContactLaw, Material, Params, Surface, Vec3, Wall, WallShape, World};

/// A jittered cubic lattice of `n^3` balls of material 0 with radii drawn uniformly in
/// `[r_min, r_max]` (seeded), centres `spacing` apart: neighbours overlap where the two
/// radii add up to more than the spacing.
pub fn lattice<L: ContactLaw>(
    materials: Vec<Material>,
    params: Params,
    n: usize,
    spacing: f64,
    (r_min, r_max): (f64, f64),
    seed: u64,
) -> World<L> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut w = World::new(materials, params).unwrap();
    for (x, y, z) in (0..n).flat_map(|x| (0..n).flat_map(move |y| (0..n).map(move |z| (x, y, z)))) {
        let pos = Vec3::new(x as f64, y as f64, z as f64) * spacing;
        w.add_particle(pos, rng.random_range(r_min..=r_max), 0)
            .unwrap();
    }
    w
}

/// Panics unless every position, velocity and spin of the world is finite.
pub fn assert_state_finite<L: ContactLaw>(w: &World<L>) {
    let p = &w.particles;
    for q in 0..p.len() {
        let s = (p.pos[q] + p.vel[q] + p.spin[q] + p.force[q]).sum();
        assert!(
            s.is_finite(),
            "particle {q} is not finite at step {}",
            w.step_count
        );
    }
}

/// Adds the six planes of the cube `[lo, hi]^3` (m), facing inwards.
pub fn add_box<L: ContactLaw>(w: &mut World<L>, lo: f64, hi: f64, surface: Surface) {
    for axis in 0..3 {
        for (name, at, sign) in [("low", lo, 1.0), ("high", hi, -1.0)] {
            let mut point = Vec3::zeros();
            point[axis] = at;
            let mut normal = Vec3::zeros();
            normal[axis] = sign;
            let name = format!("{name}_{}", ["x", "y", "z"][axis]);
            w.add_wall(Wall::new(
                &name,
                WallShape::Plane { point, normal },
                surface,
            ));
        }
    }
}
