//! Specimen genesis by radius expansion (Potyondy & Cundall 2004, section 3.1):
//! (1) random non-overlapping placement at reduced size inside a frictionless vessel (two
//! planes and a cylinder), (2) radius expansion to the drawn radii (the target porosity),
//! (3) installation of a small isotropic stress by scaling all radii, each correction measured
//! once the packing is in equilibrium, (4) floater elimination (balls with fewer than 3
//! contacts are enlarged a little and the packing re-cycled), then the isotropic stress once
//! more (floater growth raises it) and a final calm. The balls are renumbered in cell order
//! once they are placed (a step then takes 1.2-1.3x less time at 15000 balls), so the
//! packing lists them roughly in cell order, not in the order of their placement.
//!
//! The result depends only on the geometry, the radius range, the particle count, the seed,
//! the genesis stiffness and the genesis stress (see [`GenesisInput`]): material strengths and
//! frictions play no part, so a calibration loop reuses one packing for every trial
//! (through a [`PackingCache`] it owns).

use crate::dem::{
    Linear, Material, Params, Surface, TimestepMode, Vec3, Wall, WallId, WallShape, World,
};
use crate::error::{Error, Result};
use crate::progress::Observer;
pub use crate::scene::packing::Packing;
use crate::units::sig4;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Everything genesis depends on, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct GenesisInput {
    /// Cylinder diameter, m.
    pub diameter_m: f64,
    /// Cylinder height, m.
    pub height_m: f64,
    /// Radius range of the uniform size distribution, m.
    pub radius_range_m: (f64, f64),
    /// Number of particles.
    pub particles: usize,
    /// Seed of the radii and positions.
    pub seed: u64,
    /// Ball and vessel normal stiffness during genesis, N/m.
    pub kn: f64,
    /// Isotropic stress installed at the end of genesis, Pa.
    pub stress_pa: f64,
    /// Threads of the genesis world ([`crate::dem::Params::threads`]); not part of a
    /// packing's identity, since the packing does not depend on it.
    pub threads: Option<usize>,
}

/// What genesis achieved.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GenesisStats {
    /// Porosity of the final packing in the vessel (overlaps ignored).
    pub porosity: f64,
    /// Mean vessel-wall stress at the end, Pa.
    pub stress_pa: f64,
    /// Balls left with fewer than 3 contacts.
    pub floaters: usize,
    /// DEM steps taken.
    pub steps: u64,
    /// Wall-clock time of genesis, s (0 when the packing came from the cache or a file).
    pub wall_time_s: f64,
}

/// Fraction of the drawn radius at which balls are first placed.
const PLACEMENT_SCALE: f64 = 0.6;
/// Expansion stages and steps per stage.
const GROWTH_STAGES: usize = 20;
const STEPS_PER_STAGE: u64 = 60;
/// Steps between radius corrections while installing the isotropic stress.
const STRESS_STEPS: u64 = 50;
/// Accepted relative error of the installed stress (a frictionless packing near jamming
/// responds unevenly to radius changes; sigma0 only has to be small and known, it is reported).
const STRESS_TOLERANCE: f64 = 0.2;
/// Largest relative radius change per correction, and the number of corrections allowed.
const MAX_RADIUS_STEP: f64 = 5e-3;
const STRESS_ROUNDS: usize = 200;
/// Each stress correction is measured in equilibrium: after cycling until the mean unbalanced
/// force is below this fraction of the mean contact force (at most SETTLE_ROUNDS runs of
/// STRESS_STEPS). A frictionless packing near jamming that is still relaxing shows a dynamic
/// stress far above its static one; installing the stress on that leaves a loose packing with
/// about half of its contacts, whose bond count depends on when each seed happened to stop.
const EQUILIBRIUM_RATIO: f64 = 3e-2;
const SETTLE_ROUNDS: usize = 60;
const MAX_GAIN: f64 = 1e3;
/// Two balls (or a ball and a wall) closer than this fraction of the smallest radius are
/// neighbours: bonded by the assembly, and counted against floaters. At the genesis stress the
/// overlaps are ~5e-5 r, so "overlapping in the last step" would miss about a tenth of the
/// neighbours that are in contact on average.
pub const NEAR_GAP_FRACTION: f64 = 1e-2;
/// Neighbours a ball needs not to be a floater (P&C: 3 contacts).
const MIN_CONTACTS: usize = 3;
/// Floater elimination rounds and the radius increase of a floater per round.
const FLOATER_ROUNDS: usize = 8;
const FLOATER_GROWTH: f64 = 0.01;

/// The three vessel walls: bottom plane (index 0), top plane (1), cylinder (2).
pub fn vessel(diameter_m: f64, height_m: f64, surface: Surface) -> [Wall; 3] {
    [
        Wall::new(
            "bottom",
            WallShape::Plane {
                point: Vec3::zeros(),
                normal: Vec3::z(),
            },
            surface,
        ),
        Wall::new(
            "top",
            WallShape::Plane {
                point: Vec3::new(0.0, 0.0, height_m),
                normal: -Vec3::z(),
            },
            surface,
        ),
        Wall::new(
            "lateral",
            WallShape::Cylinder {
                point: Vec3::zeros(),
                axis: Vec3::z(),
                radius: 0.5 * diameter_m,
            },
            surface,
        ),
    ]
}

/// Mean stress on the three vessel walls `[bottom, top, cylinder]` (radial stress counted
/// twice), Pa.
pub fn vessel_stress(
    world: &World<Linear>,
    [bottom, top, cylinder]: [WallId; 3],
    radius_m: f64,
    height_m: f64,
) -> f64 {
    let area = std::f64::consts::PI * radius_m * radius_m;
    let axial = 0.5 * (world.wall(bottom).force.z.abs() + world.wall(top).force.z.abs()) / area;
    let radial =
        super::boundary::cylinder_stress(world.wall(cylinder).radial_force, radius_m, height_m);
    (axial + 2.0 * radial) / 3.0
}

/// Runs genesis (see the module doc), reporting each stage to `observer` as advances of the
/// caller's task (the steps taken so far, and the stage: expansion, stress correction,
/// floaters); the caller starts and finishes that task.
pub fn generate(input: &GenesisInput, observer: &dyn Observer) -> Result<(Packing, GenesisStats)> {
    crate::scene::memory::check_particles("specimen.particles", input.particles)?;
    let start = std::time::Instant::now();
    let radius = 0.5 * input.diameter_m;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(input.seed);
    let (r_min, r_max) = input.radius_range_m;
    let radii: Vec<f64> = (0..input.particles)
        .map(|_| r_min + (r_max - r_min) * rng.random::<f64>())
        .collect();
    let centres = place(&radii, PLACEMENT_SCALE, radius, input.height_m, &mut rng)?;

    let material = Material::linear("genesis", 2650.0, input.kn, input.kn, 0.0);
    let params = Params {
        rotation: false,
        track_energy: false,
        timestep: TimestepMode::Auto { safety: 0.8 },
        threads: input.threads,
        ..Params::default()
    };
    let mut world: World<Linear> = World::new(vec![material.clone()], params)?;
    for (&x, &r) in centres.iter().zip(&radii) {
        world.add_particle(x, r * PLACEMENT_SCALE, 0)?;
    }
    let walls =
        vessel(input.diameter_m, input.height_m, material.surface()).map(|w| world.add_wall(w));
    // Renumbered once in cell order, so that neighbours sit close in memory (in placement
    // order every contact reads two random balls); the packing lists them in that order.
    world.sort_spatially();
    // (2) Expansion to the drawn radii in stages.
    let stage_factor = (1.0 / PLACEMENT_SCALE).powf(1.0 / GROWTH_STAGES as f64);
    for stage in 1..=GROWTH_STAGES {
        scale_radii(&mut world, |_| stage_factor);
        world.run(STEPS_PER_STAGE)?;
        calm(&mut world);
        let status = format!("expansion {stage}/{GROWTH_STAGES}");
        observer.advance(world.step_count, &status);
    }
    // (3) The isotropic stress.
    let r_mean = 0.5 * (r_min + r_max);
    install_stress(&mut world, walls, input, r_mean, ("stress", observer))?;
    // (4) Floaters.
    let mut floaters = floater_list(&world);
    for round in 1..=FLOATER_ROUNDS {
        if floaters.len() * 200 <= world.particles.len() {
            break;
        }
        let status = format!(
            "floaters: {} of {} balls, round {round}/{FLOATER_ROUNDS}",
            floaters.len(),
            world.particles.len()
        );
        observer.advance(world.step_count, &status);
        let mut grow = vec![1.0; world.particles.len()];
        for &q in &floaters {
            grow[q] = 1.0 + FLOATER_GROWTH;
        }
        scale_radii(&mut world, |q| grow[q]);
        world.run(2 * STRESS_STEPS)?;
        floaters = floater_list(&world);
    }
    // Floater growth raises the stress of a packing at jamming (a 0.5 % solid volume is
    // a 0.2 % strain, several MPa): install the isotropic stress again, which also relaxes
    // the few large overlaps of grown floaters (bonds installed on them would break at once).
    let stress = install_stress(
        &mut world,
        walls,
        input,
        r_mean,
        ("stress after the floaters", observer),
    )?;
    calm(&mut world);
    let floaters = floater_list(&world);
    let stats = GenesisStats {
        porosity: 1.0 - solid_fraction(&world, input),
        stress_pa: stress,
        floaters: floaters.len(),
        steps: world.step_count,
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    let packing = Packing {
        centres: world.particles.pos.clone(),
        radii: world.particles.radius.clone(),
    };
    Ok((packing, stats))
}

type CacheKey = [u64; 9];

/// The genesis input as hexadecimal words (every bit of each field): what a packing file
/// kept for later runs records, so that a file made from other inputs is recognised.
pub fn input_fingerprint(input: &GenesisInput) -> String {
    cache_key(input)
        .iter()
        .map(|w| format!("{w:016x}"))
        .collect()
}

fn cache_key(input: &GenesisInput) -> CacheKey {
    [
        input.diameter_m.to_bits(),
        input.height_m.to_bits(),
        input.radius_range_m.0.to_bits(),
        input.radius_range_m.1.to_bits(),
        input.particles as u64,
        input.seed,
        input.kn.to_bits(),
        input.stress_pa.to_bits(),
        0,
    ]
}

/// Most packings a [`PackingCache`] holds (it empties itself when full).
const CACHE_CAPACITY: usize = 16;

/// Packings already generated, keyed by their full [`GenesisInput`]: the caller owns one for
/// as long as its runs may share packings (a calibration, a ladder of runs, a rate check) and
/// passes it to each run. Shared between threads.
#[derive(Debug, Default)]
pub struct PackingCache(Mutex<HashMap<CacheKey, Arc<(Packing, GenesisStats)>>>);

impl PackingCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// [`generate`] (its progress reported to `observer`), or the packing this cache already
    /// holds for the same input (its `wall_time_s` is then 0). At most 16 packings are kept.
    pub fn generate(
        &self,
        input: &GenesisInput,
        observer: &dyn Observer,
    ) -> Result<Arc<(Packing, GenesisStats)>> {
        let key = cache_key(input);
        let hit = self.lock().get(&key).cloned();
        if let Some(hit) = hit {
            let mut stats = hit.1;
            stats.wall_time_s = 0.0;
            return Ok(Arc::new((hit.0.clone(), stats)));
        }
        let fresh = Arc::new(generate(input, observer)?);
        let mut map = self.lock();
        if map.len() >= CACHE_CAPACITY {
            map.clear();
        }
        map.insert(key, fresh.clone());
        Ok(fresh)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<CacheKey, Arc<(Packing, GenesisStats)>>> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Multiplies each radius by `factor(q)` and updates masses (density 2650 kg/m^3 of the
/// genesis material; the test world sets its own).
fn scale_radii(world: &mut World<Linear>, factor: impl Fn(usize) -> f64) {
    let p = &mut world.particles;
    for q in 0..p.len() {
        let f = factor(q);
        p.radius[q] *= f;
        let f3 = f * f * f;
        p.mass[q] *= f3;
        p.inertial_mass[q] *= f3;
        p.inertia[q] *= f3 * f * f;
        p.inertial_inertia[q] *= f3 * f * f;
    }
    world.invalidate_neighbors();
}

/// Scales all radii until the mean vessel stress is `input.stress_pa` (within
/// STRESS_TOLERANCE); returns it. With linear contacts the stress is proportional to the mean
/// overlap, so the overlap is scaled by target / stress (a Newton step at a fixed contact
/// network, with an adaptive gain). Each correction's stress is reported to `observer`
/// under `stage`'s name.
fn install_stress(
    world: &mut World<Linear>,
    vessel: [WallId; 3],
    input: &GenesisInput,
    r_mean: f64,
    (stage, observer): (&str, &dyn Observer),
) -> Result<f64> {
    let radius = 0.5 * input.diameter_m;
    let target = input.stress_pa;
    let first_radius = world.particles.radius.first().copied().unwrap_or(1.0);
    let mut stress = 0.0;
    let mut good = 0;
    // The packing also rearranges while it grows (frictionless balls), so the static Newton
    // step is too timid near jamming: the gain doubles while the error shrinks by under 20 % and
    // halves when the error changes sign.
    let (mut gain, mut last_error) = (1.0f64, 0.0);
    for round in 1..=STRESS_ROUNDS {
        calm(world);
        world.run(STRESS_STEPS / 2)?;
        settle(world)?;
        // The mean over the second half of the round: one step's wall force is noisy.
        stress = 0.0;
        for _ in 0..STRESS_STEPS / 2 {
            world.step()?;
            stress += vessel_stress(world, vessel, radius, input.height_m);
        }
        stress /= (STRESS_STEPS / 2) as f64;
        let status = format!(
            "{stage} {} of {} MPa, correction {round}",
            sig4(stress / 1e6),
            sig4(target / 1e6)
        );
        observer.advance(world.step_count, &status);
        good = if (stress - target).abs() <= STRESS_TOLERANCE * target {
            good + 1
        } else {
            0
        };
        if good >= 1 {
            break;
        }
        let overlap = mean_overlap(world);
        let error = target / stress.max(1e-12 * target) - 1.0;
        if error * last_error < 0.0 {
            gain = (0.5 * gain).max(1.0);
        } else if error.abs() > 0.8 * last_error.abs() {
            gain = (2.0 * gain).min(MAX_GAIN);
        }
        last_error = error;
        let step = if stress > 0.0 && overlap > 0.0 {
            gain * overlap * error / (2.0 * r_mean)
        } else {
            MAX_RADIUS_STEP
        };
        let step = step.clamp(-MAX_RADIUS_STEP, MAX_RADIUS_STEP);
        scale_radii(world, |_| 1.0 + step);
    }
    if good == 0 {
        let growth = world
            .particles
            .radius
            .first()
            .map_or(1.0, |r| r / first_radius);
        let hint = if growth > LARGE_GROWTH {
            format!(
                "; the radii grew {growth:.2}x and were still short of filling the vessel: too few balls for `specimen.particles` at these radii"
            )
        } else {
            String::new()
        };
        return Err(Error::Numerical {
            message: format!(
                "genesis could not install the isotropic stress {target:e} Pa (vessel stress {stress:e} Pa after {STRESS_ROUNDS} corrections{hint})"
            ),
        });
    }
    Ok(stress)
}

/// A stress installation that grew the radii by more than this factor started far from
/// jamming: the drawn radii did not fill the vessel.
const LARGE_GROWTH: f64 = 1.5;

/// Volume of the balls over the vessel's.
fn solid_fraction(world: &World<Linear>, input: &GenesisInput) -> f64 {
    let solid: f64 = world
        .particles
        .radius
        .iter()
        .map(|&r| crate::dem::math::sphere_volume(r))
        .sum();
    let radius = 0.5 * input.diameter_m;
    solid / (std::f64::consts::PI * radius * radius * input.height_m)
}

/// Cycles until the packing is in equilibrium (unbalanced-force ratio below
/// EQUILIBRIUM_RATIO) or SETTLE_ROUNDS runs of STRESS_STEPS have passed. A packing without a
/// loaded contact has nothing to settle (its ratio is infinite).
fn settle(world: &mut World<Linear>) -> Result<()> {
    for _ in 0..SETTLE_ROUNDS {
        let ratio = super::measure::unbalanced_ratio(world);
        if ratio < EQUILIBRIUM_RATIO || ratio.is_infinite() {
            break;
        }
        world.run(STRESS_STEPS)?;
    }
    Ok(())
}

/// Sets all velocities to zero (PFC's `calm`): local damping only acts on balls that carry
/// force, so rattlers would keep the kinetic energy of the expansion.
fn calm(world: &mut World<Linear>) {
    let p = &mut world.particles;
    p.vel.iter_mut().for_each(|v| *v = Vec3::zeros());
    p.spin.iter_mut().for_each(|w| *w = Vec3::zeros());
}

/// Mean overlap of the overlapping ball-ball contacts, m (0 without any).
fn mean_overlap(world: &World<Linear>) -> f64 {
    let (sum, n) = world
        .contacts
        .states
        .iter()
        .filter(|c| c.overlap > 0.0)
        .fold((0.0, 0usize), |(s, n), c| (s + c.overlap, n + 1));
    if n > 0 { sum / n as f64 } else { 0.0 }
}

/// Neighbours of each particle: balls and walls within a gap of `gap` m (the bonding
/// tolerance: a floater is a ball that would get fewer than 3 bonds or wall contacts).
pub fn neighbour_counts(world: &World<Linear>, gap: f64) -> Vec<usize> {
    let p = &world.particles;
    let mut count = vec![0; p.len()];
    for c in &world.contacts.states {
        let (i, j) = (c.i as usize, c.j as usize);
        if (p.pos[j] - p.pos[i]).norm() - p.radius[i] - p.radius[j] <= gap {
            count[i] += 1;
            count[j] += 1;
        }
    }
    for c in &world.wall_contacts.states {
        let i = c.i as usize;
        if world.walls()[c.j as usize].geometry(p.pos[i]).1 - p.radius[i] <= gap {
            count[i] += 1;
        }
    }
    count
}

fn floater_list(world: &World<Linear>) -> Vec<usize> {
    let gap = NEAR_GAP_FRACTION * world.particles.min_radius();
    neighbour_counts(world, gap)
        .iter()
        .enumerate()
        .filter(|&(_, &n)| n < MIN_CONTACTS)
        .map(|(q, _)| q)
        .collect()
}

/// Random sequential placement of spheres of radii `scale * radii` inside the cylinder of
/// `radius` and `height`, without overlaps (a cell grid finds the neighbours).
fn place(
    radii: &[f64],
    scale: f64,
    radius: f64,
    height: f64,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<Vec<Vec3>> {
    let r_big = radii.iter().copied().fold(0.0, f64::max) * scale;
    let cell = 2.0 * r_big;
    let nx = ((2.0 * radius / cell).ceil() as usize).max(1);
    let nz = ((height / cell).ceil() as usize).max(1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nx * nx * nz];
    let index = |x: Vec3| {
        let ix = (((x.x + radius) / cell) as usize).min(nx - 1);
        let iy = (((x.y + radius) / cell) as usize).min(nx - 1);
        let iz = ((x.z / cell) as usize).min(nz - 1);
        (ix, iy, iz)
    };
    let mut centres: Vec<Vec3> = Vec::with_capacity(radii.len());
    for (q, &r0) in radii.iter().enumerate() {
        let r = r0 * scale;
        let mut placed = false;
        for _ in 0..10_000 {
            let rho = (radius - r) * rng.random::<f64>().sqrt();
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            let x = Vec3::new(
                rho * phi.cos(),
                rho * phi.sin(),
                r + (height - 2.0 * r) * rng.random::<f64>(),
            );
            let (ix, iy, iz) = index(x);
            let free = (ix.saturating_sub(1)..=(ix + 1).min(nx - 1)).all(|a| {
                (iy.saturating_sub(1)..=(iy + 1).min(nx - 1)).all(|b| {
                    (iz.saturating_sub(1)..=(iz + 1).min(nz - 1)).all(|c| {
                        grid[(a * nx + b) * nz + c].iter().all(|&o| {
                            let o = o as usize;
                            (centres[o] - x).norm() >= r + radii[o] * scale
                        })
                    })
                })
            });
            if free {
                grid[(ix * nx + iy) * nz + iz].push(q as u32);
                centres.push(x);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(Error::parameter(
                "specimen.particles",
                format!(
                    "cannot place particle {q} of {} at {scale} of its radius without overlap: too many particles for the specimen",
                    radii.len()
                ),
            ));
        }
    }
    Ok(centres)
}
