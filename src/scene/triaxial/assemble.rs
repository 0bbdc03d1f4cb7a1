//! The test world from a packing and a [`TriaxialSpec`]: one DEM material per scene material,
//! each particle in the layer holding its centre, platens (and the servo cylinder for the
//! displacement boundary) with the scene's wall stiffness and friction, the interface friction
//! class, and parallel bonds at every pair of a bonded material closer than 1 % of r_min (and across
//! interfaces when `interface.bonded`, with the weaker of the two bonds).

use super::genesis::{NEAR_GAP_FRACTION, Packing, vessel};
use super::layers::material_at;
use super::spec::{LateralBoundary, TriaxialSpec};
use crate::dem::{ContactLaw, Material, Params, Surface, WallId, World};
use crate::error::{Error, Result};

/// The assembled world and what was installed.
#[derive(Debug, Clone)]
pub struct Assembly<L: ContactLaw> {
    /// The world: platens and, for the servo boundary, the lateral wall.
    pub world: World<L>,
    /// The bottom and top platens.
    pub platens: [WallId; 2],
    /// The lateral servo wall (displacement boundary only).
    pub lateral_wall: Option<WallId>,
    /// Membrane (boundary) particles: centres in the outer ring of thickness 2 r_max.
    pub ring: Vec<usize>,
    /// Parallel bonds installed.
    pub bonds_installed: usize,
    /// Coordination number of the packing: twice the overlapping ball-ball pairs per ball.
    pub coordination_number: f64,
}

/// Checks that an imported packing lies inside the specimen (centres within the cylinder and
/// between the platens) and that its radii are positive.
pub fn check_packing(spec: &TriaxialSpec, packing: &Packing, source: &str) -> Result<()> {
    let radius = 0.5 * spec.diameter_m;
    for (q, (x, &r)) in packing.centres.iter().zip(&packing.radii).enumerate() {
        let rho = x.x.hypot(x.y);
        let inside =
            r > 0.0 && r.is_finite() && rho <= radius && (0.0..=spec.height_m).contains(&x.z);
        if !inside {
            return Err(Error::parameter(
                "specimen.packing",
                format!(
                    "{source}: particle {} (x {:e}, y {:e}, z {:e}, r {r:e} m) is outside the {:e} m x {:e} m specimen (axis z, bottom at z = 0)",
                    q + 1,
                    x.x,
                    x.y,
                    x.z,
                    spec.diameter_m,
                    spec.height_m
                ),
            ));
        }
    }
    if packing.radii.is_empty() {
        return Err(Error::parameter(
            "specimen.packing",
            format!("{source}: no particles"),
        ));
    }
    Ok(())
}

/// Builds the test world (see the module doc).
pub fn assemble<L: ContactLaw>(spec: &TriaxialSpec, packing: &Packing) -> Result<Assembly<L>> {
    let materials: Vec<Material> = spec.materials.iter().map(|m| m.material.clone()).collect();
    let params = Params {
        local_damping: spec.numerics.damping,
        timestep: spec.numerics.timestep.mode(spec.numerics.timestep_safety),
        track_energy: false,
        threads: spec.numerics.world_threads(),
        ..Params::default()
    };
    let mut world: World<L> = World::new(materials, params)?;
    for (&x, &r) in packing.centres.iter().zip(&packing.radii) {
        let m = material_at(&spec.layers, spec.interface_roughness_m, x);
        world.add_particle(x, r, m)?;
    }
    let surface = Surface {
        kn: spec.wall_kn,
        ks: spec.wall_kn,
        friction: spec.wall_friction,
        shear_modulus: None,
        poisson: None,
        normal_damping: 0.0,
    };
    let [mut bottom, mut top, lateral] = vessel(spec.diameter_m, spec.height_m, surface);
    bottom.surface.friction = spec.platen_friction;
    top.surface.friction = spec.platen_friction;
    let platens = [world.add_wall(bottom), world.add_wall(top)];
    let lateral_wall = (spec.lateral == LateralBoundary::Servo).then(|| world.add_wall(lateral));
    // A packing file may list the balls in any order (genesis's are roughly in cell order
    // already): in cell order the passes read neighbours close in memory (a 15102-ball test
    // takes 25-30 % less CPU time than in placement order). Outputs name balls by
    // `particles.id`, their index in the packing.
    world.sort_spatially();
    let n_mat = spec.materials.len();
    for a in 0..n_mat {
        for b in a + 1..n_mat {
            world.set_pair_friction(a, b, spec.interface_friction);
        }
    }
    // Neighbours (within NEAR_GAP_FRACTION r_min) are bonded.
    let gap = NEAR_GAP_FRACTION * packing.radii.iter().copied().fold(f64::INFINITY, f64::min);
    let bonds_installed = install_bonds(&mut world, spec, gap)?;
    let touching = world.overlapping_pairs(0.0)?.len();
    let coordination_number = 2.0 * touching as f64 / world.particles.len() as f64;
    scale_density(&mut world, spec.numerics.density_scale);
    let ring = match spec.lateral {
        LateralBoundary::Membrane => membrane_ring(&world, spec),
        LateralBoundary::Servo => Vec::new(),
    };
    Ok(Assembly {
        world,
        platens,
        lateral_wall,
        ring,
        bonds_installed,
        coordination_number,
    })
}

/// Installs the parallel bonds of each bonded material between its neighbours closer than
/// `gap` (m), and across interfaces when `interface.bonded` (the weaker bond of the two);
/// returns how many.
fn install_bonds<L: ContactLaw>(
    world: &mut World<L>,
    spec: &TriaxialSpec,
    gap: f64,
) -> Result<usize> {
    let n_mat = spec.materials.len();
    let mut bonds_installed = 0;
    for (k, m) in spec.materials.iter().enumerate() {
        if let Some(b) = &m.parallel_bond {
            let seed = spec.seed.wrapping_mul(31).wrapping_add(k as u64);
            bonds_installed += world.install_parallel_bonds(k, k, &b.params(), gap, seed)?;
        }
    }
    if spec.interface_bonded {
        for a in 0..n_mat {
            for b in a + 1..n_mat {
                let weaker = [a, b]
                    .iter()
                    .filter_map(|&k| spec.materials[k].parallel_bond.as_ref())
                    .min_by(|x, y| x.normal_strength_pa.total_cmp(&y.normal_strength_pa))
                    .ok_or_else(|| {
                        Error::parameter(
                            "interface.bonded",
                            format!(
                                "neither `{}` nor `{}` has a parallel bond to bond their interface with",
                                spec.materials[a].material.name, spec.materials[b].material.name
                            ),
                        )
                    })?;
                let seed = spec
                    .seed
                    .wrapping_mul(37)
                    .wrapping_add((a * n_mat + b) as u64);
                bonds_installed +=
                    world.install_parallel_bonds(a, b, &weaker.params(), gap, seed)?;
            }
        }
    }
    Ok(bonds_installed)
}

/// Scales the inertial masses and moments of inertia by `scale` (density scaling).
fn scale_density<L: ContactLaw>(world: &mut World<L>, scale: f64) {
    if scale != 1.0 {
        let p = &mut world.particles;
        for q in 0..p.len() {
            p.inertial_mass[q] *= scale;
            p.inertial_inertia[q] *= scale;
        }
        world.invalidate_neighbors();
    }
}

/// The membrane particles: centres in the outer ring of thickness 2 r_max.
fn membrane_ring<L: ContactLaw>(world: &World<L>, spec: &TriaxialSpec) -> Vec<usize> {
    let r_max = spec.radius_range_m.1;
    let edge = 0.5 * spec.diameter_m - 2.0 * r_max;
    (0..world.particles.len())
        .filter(|&q| {
            let x = world.particles.pos[q];
            x.x.hypot(x.y) > edge
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::{Linear, Vec3};
    use crate::progress::Silent;
    use crate::scene::triaxial::genesis::generate;
    use crate::scene::triaxial::tests::TINY;
    use crate::scene::triaxial::{genesis_input, read_scene};

    /// Mean distance between consecutive centres, m.
    fn mean_step(centres: &[Vec3]) -> f64 {
        let steps = centres.windows(2).map(|w| (w[1] - w[0]).norm());
        steps.sum::<f64>() / (centres.len() - 1) as f64
    }

    #[test]
    fn genesis_and_the_test_world_hold_the_balls_in_cell_order() {
        use rand::SeedableRng;
        use rand::seq::SliceRandom;
        let spec = read_scene(std::path::Path::new("tiny.toml"), TINY).unwrap();
        let generated = generate(&genesis_input(&spec), &Silent).unwrap().0;
        // The same balls in a random order, as a packing file may list them.
        let mut order: Vec<usize> = (0..generated.radii.len()).collect();
        order.shuffle(&mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3));
        let packing = Packing {
            centres: order.iter().map(|&q| generated.centres[q]).collect(),
            radii: order.iter().map(|&q| generated.radii[q]).collect(),
        };
        let p = assemble::<Linear>(&spec, &packing).unwrap().world.particles;
        // Every ball of the packing once, named by its index there.
        assert_eq!(p.len(), packing.radii.len());
        let mut ids = p.id.clone();
        ids.sort_unstable();
        assert!(ids.iter().enumerate().all(|(k, &id)| id as usize == k));
        for k in 0..p.len() {
            let q = p.id[k] as usize;
            assert_eq!(
                (p.pos[k], p.radius[k]),
                (packing.centres[q], packing.radii[q])
            );
        }
        // A random order steps across the specimen; cell order steps to a neighbouring cell
        // (a few diameters) but at the end of a row or plane.
        let shuffled = mean_step(&packing.centres);
        let (genesis_step, sorted) = (mean_step(&generated.centres), mean_step(&p.pos));
        assert!(
            genesis_step < 0.5 * shuffled,
            "{genesis_step} m against {shuffled} m"
        );
        assert!(sorted < 0.5 * shuffled, "{sorted} m against {shuffled} m");
    }
}
