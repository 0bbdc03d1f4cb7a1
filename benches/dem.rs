//! Force-loop throughput of the DEM core on ~15 000-particle dense packings: unbonded sand
//! (source study Table 4.3) and parallel-bonded hydrostone (Table 4.2), one and two threads.
//! Reported as particle-steps per second (criterion "elements").

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use triax::dem::{
    Linear, Material, ParallelBondParams, Params, Surface, Vec3, Wall, WallShape, World,
};

/// FCC packing of 15 360 balls, nearest-neighbour distance 1.25 mm, radii uniform in
/// [0.495, 0.505] x 1.25 mm: about half the 12 neighbours overlap (by at most 1 % of the
/// diameter), a coordination near 6 as in a dense stressed packing; six walls around it.
fn packing(bonded: bool, track_energy: bool) -> World<Linear> {
    let d = 1.25e-3;
    let a = d * std::f64::consts::SQRT_2;
    let mat = if bonded {
        Material::linear("hydrostone", 2650.0, 2e7, 2e7 / 3.5, 0.56)
    } else {
        Material::linear("sand", 2650.0, 1.3e6, 1.3e6 / 3.5, 1.5)
    };
    let mut w: World<Linear> = World::new(
        vec![mat],
        Params {
            track_energy,
            ..Params::default()
        },
    )
    .unwrap();
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
    let basis = [
        Vec3::zeros(),
        Vec3::new(0.5, 0.5, 0.0),
        Vec3::new(0.5, 0.0, 0.5),
        Vec3::new(0.0, 0.5, 0.5),
    ];
    let (nx, ny, nz) = (15, 16, 16);
    for i in 0..nx {
        for j in 0..ny {
            for k in 0..nz {
                for b in &basis {
                    let x = (Vec3::new(i as f64, j as f64, k as f64) + b) * a;
                    w.add_particle(x, d * (0.495 + 0.01 * rng.random::<f64>()), 0)
                        .unwrap();
                }
            }
        }
    }
    let s = Surface {
        kn: 1e6,
        ks: 1e6,
        friction: 0.0,
        shear_modulus: None,
        poisson: None,
        normal_damping: 0.0,
    };
    let hi = Vec3::new(nx as f64, ny as f64, nz as f64) * a;
    for axis in 0..3 {
        let mut n = Vec3::zeros();
        n[axis] = 1.0;
        w.add_wall(Wall::new(
            "low",
            WallShape::Plane {
                point: -n * (0.5 * d),
                normal: n,
            },
            s,
        ));
        w.add_wall(Wall::new(
            "high",
            WallShape::Plane {
                point: n * (hi[axis] - 0.5 * a),
                normal: -n,
            },
            s,
        ));
    }
    if bonded {
        let pb = ParallelBondParams {
            kn: 6.56e12,
            ks: 6.56e12 / 3.5,
            radius_multiplier: 0.85,
            tensile_strength: 4e7,
            shear_strength: 4e7,
            tensile_std: 0.0,
            shear_std: 0.0,
        };
        w.install_parallel_bonds(0, 0, &pb, 0.0, 1).unwrap();
    }
    w.run(20).unwrap();
    w
}

fn throughput(c: &mut Criterion) {
    let steps = 20;
    for (bonded, energy) in [(false, false), (false, true), (true, false)] {
        let name = format!(
            "{}{}",
            if bonded { "hydrostone_bonded" } else { "sand" },
            if energy { "_energy" } else { "" }
        );
        let mut group = c.benchmark_group(name.as_str());
        group.sample_size(10);
        let base = packing(bonded, energy);
        eprintln!(
            "{name}: {} particles, {} contacts, {} bonds, {} B/particle",
            base.particles.len(),
            base.contact_count(),
            base.bonds.len(),
            base.memory_bytes() / base.particles.len()
        );
        group.throughput(Throughput::Elements((base.particles.len() * steps) as u64));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut w = base.clone();
            group.bench_function(format!("{threads}_threads"), |b| {
                b.iter(|| pool.install(|| w.run(steps as u64).unwrap()));
            });
        }
        group.finish();
    }
}

criterion_group!(benches, throughput);
criterion_main!(benches);
