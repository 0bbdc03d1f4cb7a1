//! Determinism: the same bonded, walled, frictional scene gives bitwise-identical states,
//! energies and crack logs on one, two and three threads (fixed work chunks, gathered sums;
//! one thread moves each chunk right behind the contact pass, more threads run the two passes
//! one after the other); and an unbonded and a bonded scene the same states with contacts
//! and bonds updated in SIMD lanes or one at a time.

use rand::{Rng, SeedableRng};
use triax::dem::{
    Linear, Material, ParallelBondParams, Params, Surface, Vec3, Wall, WallShape, World,
};

fn scene() -> World<Linear> {
    bonded_scene(Params {
        gravity: Vec3::new(0.0, 0.0, -9.81),
        ..Params::default()
    })
}

/// [`unbonded_scene`] with parallel bonds between the touching balls.
fn bonded_scene(prm: Params) -> World<Linear> {
    let mut w = unbonded_scene(prm);
    let pb = ParallelBondParams {
        kn: 6.56e12,
        ks: 6.56e12 / 3.5,
        radius_multiplier: 0.85,
        tensile_strength: 4e6,
        shear_strength: 4e6,
        tensile_std: 1e6,
        shear_std: 1e6,
    };
    let bonded = w.install_parallel_bonds(0, 0, &pb, 1e-5, 42).unwrap();
    assert!(bonded > 3000, "{bonded} bonds");
    w
}

/// 2816 frictional balls of 1 mm, moving at random between a floor and a descending top.
fn unbonded_scene(prm: Params) -> World<Linear> {
    let r = 1e-3;
    let mat = Material::linear("rock", 2650.0, 2e7, 2e7 / 3.5, 0.56);
    let mut w: World<Linear> = World::new(vec![mat], prm).unwrap();
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(5);
    for i in 0..16 {
        for j in 0..16 {
            // 2816 balls: five full chunks of 512 and a part one.
            for k in 0..11 {
                let x = Vec3::new(i as f64, j as f64, k as f64) * 1.98 * r
                    + Vec3::new(
                        rng.random::<f64>(),
                        rng.random::<f64>(),
                        rng.random::<f64>(),
                    ) * 0.01
                        * r;
                let q = w.add_particle(x, r, 0).unwrap();
                w.particles.vel[q] = Vec3::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                ) * 0.5;
            }
        }
    }
    let s = Surface {
        kn: 2e7,
        ks: 2e7,
        friction: 0.3,
        shear_modulus: None,
        poisson: None,
        normal_damping: 0.0,
    };
    w.add_wall(Wall::new(
        "floor",
        WallShape::Plane {
            point: Vec3::new(0.0, 0.0, -r),
            normal: Vec3::z(),
        },
        s,
    ));
    let mut top = Wall::new(
        "top",
        WallShape::Plane {
            point: Vec3::new(0.0, 0.0, 10.0 * 1.98 * r + r),
            normal: -Vec3::z(),
        },
        s,
    );
    top.velocity = Vec3::new(0.0, 0.0, -0.5);
    w.add_wall(top);
    w
}

fn run_on(threads: usize) -> World<Linear> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut w = scene();
        w.run(400).unwrap();
        w
    })
}

#[test]
fn one_two_and_three_threads_give_bitwise_identical_results() {
    let a = run_on(1);
    assert!(!a.cracks.is_empty(), "the scene should break bonds");
    // Three threads on two cores: helpers lose their core and miss passes, others steal.
    for threads in [2, 3] {
        let b = run_on(threads);
        assert_eq!(a.particles.pos, b.particles.pos, "{threads} threads");
        assert_eq!(a.particles.vel, b.particles.vel);
        assert_eq!(a.particles.spin, b.particles.spin);
        assert_eq!(a.energy(), b.energy());
        assert_eq!(a.cracks, b.cracks);
        assert_eq!(a.walls(), b.walls());
    }
}

#[test]
fn spatial_sorting_mid_run_keeps_the_dynamics() {
    // Sorting renumbers particles and flips the A/B roles of some contacts and bonds; their
    // stored shear forces and bond vectors must follow, so the sorted run continues the
    // unsorted one (to rounding: the gather order changes).
    let mut a = scene();
    a.run(100).unwrap();
    let mut b = a.clone();
    b.sort_spatially();
    // Both rebuild their lists (and re-evaluate the automatic timestep) at the same step.
    a.invalidate_neighbors();
    assert_ne!(b.particles.id, a.particles.id, "sorting changed nothing");
    a.run(100).unwrap();
    b.run(100).unwrap();
    let index = b.particles.index_of_ids();
    let mut worst = 0.0_f64;
    for q in 0..a.particles.len() {
        let k = index[a.particles.id[q] as usize] as usize;
        worst = worst.max((a.particles.pos[q] - b.particles.pos[k]).norm());
        worst = worst.max((a.particles.vel[q] - b.particles.vel[k]).norm() * a.timestep());
    }
    // Rounding differences only: below 1e-15 m (1e-12 of a radius) after 100 steps.
    assert!(worst < 1e-15, "sorted run departs by {worst:e} m");
    assert_eq!(a.cracks.len(), b.cracks.len());
    assert_eq!(a.intact_bond_count(), b.intact_bond_count());
}

#[test]
fn contacts_in_simd_lanes_give_bitwise_identical_results() {
    // Without energy books the linear contacts without contact bonds go through the lanes
    // where the CPU has AVX2, with one intact parallel bond or none (elsewhere both runs
    // update one contact at a time; the lanes' own tests cover them). The bonded scene mixes
    // both kinds of lane slot in one batch, and its bonds that break in the lanes go back to
    // the scalar path.
    let avx2 = cfg!(target_arch = "x86_64") && std::is_x86_feature_detected!("avx2");
    let run = |bonded: bool, simd: bool, threads: usize| {
        let prm = Params {
            track_energy: false,
            simd,
            ..Params::default()
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut w = if bonded {
                bonded_scene(prm)
            } else {
                unbonded_scene(prm)
            };
            let mut largest_share = 0.0_f64;
            for _ in 0..400 {
                w.step().unwrap();
                largest_share = largest_share.max(w.lane_share());
            }
            (w, largest_share)
        })
    };
    for bonded in [false, true] {
        let (a, share) = run(bonded, false, 1);
        assert_eq!(share, 0.0, "lanes ran with simd off");
        assert!(a.contacts.active_count() > 1000, "the balls should touch");
        if bonded {
            assert!(a.cracks.len() > 10, "{} bonds broke", a.cracks.len());
        }
        for (simd, threads) in [(true, 1), (true, 2)] {
            let (b, share) = run(bonded, simd, threads);
            if avx2 {
                // The lanes took most slots of either scene.
                assert!(share > 0.9, "lane share {share} (bonded: {bonded})");
            }
            let what = format!("bonded: {bonded}, {threads} threads");
            assert_eq!(a.particles.pos, b.particles.pos, "{what}");
            assert_eq!(a.particles.vel, b.particles.vel, "{what}");
            assert_eq!(a.particles.spin, b.particles.spin, "{what}");
            assert_eq!(a.contacts.states, b.contacts.states, "{what}");
            assert_eq!(a.bonds, b.bonds, "{what}");
            assert_eq!(a.walls(), b.walls(), "{what}");
            assert_eq!(a.cracks, b.cracks, "{what}");
        }
    }
}
