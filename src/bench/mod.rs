//! Throughput benchmark of the DEM engine on a triaxial-like scene (`triax bench`), built
//! from the engine's public API only (see `docs/bench.md`):
//! 1. genesis: balls on a jittered cubic lattice inside a cylinder between two platens,
//!    radii shrunk, then grown back in small increments (frictionless, damped);
//! 2. consolidation: top platen and cylinder servo-controlled to the confining stress;
//! 3. (hydrostone) parallel bonds installed at every touching pair;
//! 4. shearing: top platen at a constant axial strain rate, cylinder still servoed. Only
//!    this phase is timed.

use crate::dem::team::Team;
use crate::dem::{
    Linear, Material, ParallelBondParams, Params, Surface, TimestepMode, Vec3, Wall, WallId,
    WallShape, World,
};
use crate::error::{Error, Result};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;
use std::time::Instant;

/// 300 psi in Pa (the peers' confinement).
pub const CONFINEMENT: f64 = 300.0 * crate::units::PSI;
/// The peers' fixed timestep for the sand scene in s.
pub const SAND_TIMESTEP: f64 = 2.82e-7;
/// Smallest and largest ball radius in m.
pub const RADIUS_RANGE: (f64, f64) = (0.5e-3, 0.75e-3);
/// Axial strain rate of the shearing phase in 1/s (the peers' 1 /s).
pub const STRAIN_RATE: f64 = 1.0;

/// Which material the bench scene is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchScene {
    /// Table 4.3-like sand: linear springs, contact kn 1.3e6 N/m, kn/ks 3.5, friction 1.5.
    Sand,
    /// Table 4.2 hydrostone: the sand packing with parallel bonds at every contact.
    Hydrostone,
}

impl std::str::FromStr for BenchScene {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "sand" => Ok(BenchScene::Sand),
            "hydrostone" => Ok(BenchScene::Hydrostone),
            other => Err(Error::parameter(
                "--scene",
                format!("`{other}` is not a scene (sand or hydrostone)"),
            )),
        }
    }
}

/// What one bench run measured.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    /// Scene name (`sand` or `hydrostone`).
    pub scene: String,
    /// Number of balls.
    pub particles: usize,
    /// Worker threads.
    pub threads: usize,
    /// Timed (shearing) steps.
    pub steps: u64,
    /// Timestep in s.
    pub timestep_s: f64,
    /// Wall-clock time of genesis, consolidation and bonding in s (not timed below).
    pub build_s: f64,
    /// Wall-clock time of the timed steps in s.
    pub run_s: f64,
    /// CPU time of the process (all threads, user + system) during the timed steps in s;
    /// on a loaded machine `particles * steps / cpu_s` is steadier than the wall-clock rate
    /// for one thread.
    pub cpu_s: f64,
    /// Timed steps per second (1/s).
    pub steps_per_s: f64,
    /// Balls times steps per second (1/s).
    pub particle_steps_per_s: f64,
    /// Ball-ball contacts (touching or bonded) times two over balls, at the end.
    pub contacts_per_particle: f64,
    /// Intact parallel bonds at the end.
    pub bonds: usize,
    /// Bytes held by the engine's arrays per ball (lengths, not capacities) in B.
    pub engine_bytes_per_particle: f64,
    /// Peak resident set size of the process (VmHWM) in B; 0 where /proc is missing.
    pub peak_rss_bytes: u64,
    /// The engine's array bytes times timed steps per second (B/s): the traffic if every
    /// array were touched once per step (the passes touch the contact arrays at least once).
    pub engine_bytes_per_s: f64,
    /// What this machine streams on the same threads through a buffer as large as the
    /// engine's arrays (B/s, read plus write, measured right after the timed steps; see
    /// [`stream_bytes_per_s`]). Where the engine's rate falls as the scene grows while
    /// `engine_bytes_per_s` nears this, the passes are bound by memory traffic.
    pub stream_bytes_per_s: f64,
    /// Axial strain reached at the end of shearing (dimensionless, compression positive).
    pub axial_strain: f64,
    /// Lateral (cylinder) stress at the end in Pa.
    pub lateral_stress: f64,
}

/// Pairs closer than this fraction of the smallest radius get a parallel bond (PFC bonds
/// "contacts" within a small tolerance; the stiff hydrostone overlaps by far less).
pub const BOND_GAP: f64 = 0.05;

/// A bench world and its walls.
pub struct BenchWorld {
    /// The consolidated (and, hydrostone, bonded) world.
    pub world: World<Linear>,
    bottom: WallId,
    top: WallId,
    cylinder: WallId,
}

fn material(scene: BenchScene) -> Material {
    match scene {
        // Ball stiffness twice the contact stiffness (two springs in series).
        BenchScene::Sand => Material::linear("sand", 2650.0, 2.6e6, 2.6e6 / 3.5, 1.5),
        BenchScene::Hydrostone => Material::linear("hydrostone", 2650.0, 2e7, 2e7 / 3.5, 0.56),
    }
}

/// Table 4.2 parallel bonds (as in `benches/dem.rs`).
fn bond_params() -> ParallelBondParams {
    ParallelBondParams {
        kn: 6.56e12,
        ks: 6.56e12 / 3.5,
        radius_multiplier: 0.85,
        tensile_strength: 4e7,
        shear_strength: 4e7,
        tensile_std: 0.0,
        shear_std: 0.0,
    }
}

/// Cylinder radius (m) holding `n` balls at solid fraction about 0.6 with height 2 x diameter.
fn cylinder_radius(n: usize) -> f64 {
    let (a, b) = RADIUS_RANGE;
    let mean_r3 = (b.powi(4) - a.powi(4)) / (4.0 * (b - a));
    let solids = n as f64 * 4.0 / 3.0 * PI * mean_r3;
    (solids / 0.6 / (4.0 * PI)).cbrt()
}

/// Builds, consolidates and (hydrostone) bonds a bench world of `n` balls with `seed`.
pub fn build(scene: BenchScene, n: usize, seed: u64) -> Result<BenchWorld> {
    if n < 50 {
        return Err(Error::parameter(
            "--particles",
            format!("need at least 50, got {n}"),
        ));
    }
    let mat = material(scene);
    let timestep = match scene {
        BenchScene::Sand => TimestepMode::Unchecked { dt: SAND_TIMESTEP },
        BenchScene::Hydrostone => TimestepMode::Auto { safety: 0.8 },
    };
    let genesis_mat = Material {
        friction: 0.0,
        ..mat.clone()
    };
    let params = Params {
        timestep,
        track_energy: false,
        ..Params::default()
    };
    let mut w: World<Linear> = World::new(vec![genesis_mat], params)?;
    let (r_lo, r_hi) = RADIUS_RANGE;
    let radius = cylinder_radius(n);
    // Lattice of spacing s: shrunk balls (largest 0.98 s / 2) grow back by `grow`.
    let s = 1.2e-3;
    let grow = 0.98 * s / (2.0 * r_hi);
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let reach = radius - 0.5 * s;
    let m = (reach / s) as i64;
    let mut ring = Vec::new();
    for ix in -m..=m {
        for iy in -m..=m {
            let (x, y) = (ix as f64 * s, iy as f64 * s);
            if x * x + y * y <= reach * reach {
                ring.push((x, y));
            }
        }
    }
    let layers = n.div_ceil(ring.len());
    let height = layers as f64 * s;
    for q in 0..n {
        let (x, y) = ring[q % ring.len()];
        let z = (q / ring.len()) as f64 * s + 0.5 * s;
        let jitter = Vec3::new(rng.random(), rng.random(), rng.random()) * (0.01 * s);
        let r = (r_lo + (r_hi - r_lo) * rng.random::<f64>()) * grow;
        w.add_particle(Vec3::new(x, y, z) + jitter, r, 0)?;
    }
    let surface = Surface {
        friction: 0.0,
        ..mat.surface()
    };
    let plane = |z: f64, up: f64| WallShape::Plane {
        point: Vec3::new(0.0, 0.0, z),
        normal: Vec3::z() * up,
    };
    let bottom = w.add_wall(Wall::new("bottom", plane(0.0, 1.0), surface));
    let top = w.add_wall(Wall::new("top", plane(height, -1.0), surface));
    let cylinder = w.add_wall(Wall::new(
        "cylinder",
        WallShape::Cylinder {
            point: Vec3::zeros(),
            axis: Vec3::z(),
            radius,
        },
        surface,
    ));
    w.sort_spatially();
    let mut b = BenchWorld {
        world: w,
        bottom,
        top,
        cylinder,
    };
    let increments = 40;
    let factor = (1.0 / grow).powf(1.0 / increments as f64);
    for _ in 0..increments {
        b.world.scale_radii(factor)?;
        b.world.run(40)?;
    }
    for _ in 0..1500 {
        b.servo(true);
        b.world.step()?;
    }
    let w = &mut b.world;
    w.materials[0] = mat;
    w.properties_changed();
    if scene == BenchScene::Hydrostone {
        w.install_parallel_bonds(0, 0, &bond_params(), BOND_GAP * RADIUS_RANGE.0, seed)?;
    }
    Ok(b)
}

impl BenchWorld {
    /// Servo: moves a wall towards the balls when its stress is below [`CONFINEMENT`], away
    /// when above, at the PFC rate v = 0.5 A (sigma_target - sigma) / (k_sum dt), capped.
    fn servo(&mut self, platen: bool) {
        let dt = self.world.timestep();
        let v_max = 1e-3 * RADIUS_RANGE.0 / dt.max(1e-300);
        let gain = |area: f64, k: f64| 0.5 * area / (k.max(1.0) * dt);
        let h = self.platen_gap();
        let cyl = self.world.wall(self.cylinder);
        let r = match cyl.shape {
            WallShape::Cylinder { radius, .. } => radius,
            WallShape::Plane { .. } => unreachable!("the bench's lateral wall is a cylinder"),
        };
        let lateral = cyl.radial_force / (2.0 * PI * r * h);
        let v = (gain(2.0 * PI * r * h, cyl.stiffness_sum) * (CONFINEMENT - lateral))
            .clamp(-v_max, v_max);
        self.world.wall_mut(self.cylinder).radial_velocity = -v;
        if platen {
            let top = self.world.wall(self.top);
            let axial = top.force.z / (PI * r * r);
            let v =
                (gain(PI * r * r, top.stiffness_sum) * (CONFINEMENT - axial)).clamp(-v_max, v_max);
            self.world.wall_mut(self.top).velocity = Vec3::new(0.0, 0.0, -v);
        }
    }

    fn platen_gap(&self) -> f64 {
        let z = |k: WallId| match self.world.wall(k).shape {
            WallShape::Plane { point, .. } => point.z,
            WallShape::Cylinder { .. } => 0.0,
        };
        z(self.top) - z(self.bottom)
    }

    /// Lateral stress on the cylinder in Pa.
    fn lateral_stress(&self) -> f64 {
        let cyl = self.world.wall(self.cylinder);
        match cyl.shape {
            WallShape::Cylinder { radius, .. } => {
                cyl.radial_force / (2.0 * PI * radius * self.platen_gap())
            }
            WallShape::Plane { .. } => 0.0,
        }
    }
}

/// Peak resident set size (VmHWM of /proc/self/status) in B, 0 if unavailable.
pub fn peak_rss_bytes() -> u64 {
    let Ok(text) = std::fs::read_to_string("/proc/self/status") else {
        return 0;
    };
    text.lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

/// CPU time (user + system, all threads) of this process in s from /proc/self/stat
/// (clock ticks of 1/100 s); 0 where unavailable.
pub fn process_cpu_s() -> f64 {
    let Ok(text) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let Some(rest) = text.rsplit_once(')').map(|(_, r)| r) else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |k: usize| f.get(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// Bytes per second (read plus write) that a team of `threads` threads (as the engine's
/// passes run on) moves through a buffer of `bytes` (at least 8 KiB) when each f64 is read,
/// scaled and written back once per sweep, as STREAM's scale kernel: the memory (or cache)
/// bandwidth at that size. The buffer is shared out in 128 KiB chunks (so one of 128 KiB or
/// less runs on one thread). At least 3 sweeps and 0.3 s after one untimed sweep (page
/// faults).
pub fn stream_bytes_per_s(bytes: usize, threads: usize) -> f64 {
    let team = Team::new(threads);
    let mut buf = vec![1.0f64; (bytes / 8).max(1024)];
    let sweep = |buf: &mut [f64]| {
        team.map(buf.chunks_mut(1 << 14).collect(), |_, c| {
            c.iter_mut().for_each(|x| *x = *x * 0.999_999 + 1e-9)
        });
    };
    sweep(&mut buf);
    let t0 = Instant::now();
    let mut sweeps = 0u32;
    while sweeps < 3 || t0.elapsed().as_secs_f64() < 0.3 {
        sweep(std::hint::black_box(&mut buf));
        sweeps += 1;
    }
    16.0 * buf.len() as f64 * f64::from(sweeps) / t0.elapsed().as_secs_f64()
}

/// Builds the scene on `threads` threads, then times `steps` shearing steps.
pub fn run(scene: BenchScene, n: usize, steps: u64, threads: usize) -> Result<BenchReport> {
    if threads == 0 {
        return Err(Error::parameter("--threads", "must be at least 1"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::parameter("--threads", e.to_string()))?;
    pool.install(|| {
        let t0 = Instant::now();
        let mut b = build(scene, n, 1)?;
        let build_s = t0.elapsed().as_secs_f64();
        let h0 = b.platen_gap();
        b.world.wall_mut(b.top).velocity = Vec3::new(0.0, 0.0, -STRAIN_RATE * h0);
        let (t1, c1) = (Instant::now(), process_cpu_s());
        for _ in 0..steps {
            b.servo(false);
            b.world.step()?;
        }
        let w = &b.world;
        let run_s = t1.elapsed().as_secs_f64().max(1e-9);
        let cpu_s = process_cpu_s() - c1;
        let active = w
            .contacts
            .states
            .iter()
            .filter(|c| c.overlap > 0.0)
            .count()
            .max(w.intact_bond_count());
        Ok(BenchReport {
            scene: match scene {
                BenchScene::Sand => "sand",
                BenchScene::Hydrostone => "hydrostone",
            }
            .into(),
            particles: n,
            threads,
            steps,
            timestep_s: w.timestep(),
            build_s,
            run_s,
            cpu_s,
            steps_per_s: steps as f64 / run_s,
            particle_steps_per_s: (n as u64 * steps) as f64 / run_s,
            contacts_per_particle: 2.0 * active as f64 / n as f64,
            bonds: w.intact_bond_count(),
            engine_bytes_per_particle: w.memory_bytes() as f64 / n as f64,
            peak_rss_bytes: peak_rss_bytes(),
            engine_bytes_per_s: w.memory_bytes() as f64 * steps as f64 / run_s,
            stream_bytes_per_s: stream_bytes_per_s(w.memory_bytes(), threads),
            axial_strain: 1.0 - b.platen_gap() / h0,
            lateral_stress: b.lateral_stress(),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consolidated_sand_is_dense_and_near_the_confinement() {
        let b = build(BenchScene::Sand, 600, 3).unwrap();
        let active = b
            .world
            .contacts
            .states
            .iter()
            .filter(|c| c.overlap > 0.0)
            .count();
        let z = 2.0 * active as f64 / 600.0;
        // A frictionless dense packing sits near 6 contacts per ball (isostatic); small
        // samples lose some at the walls, so 3.5-7 brackets it.
        assert!((3.5..7.0).contains(&z), "contacts per particle {z}");
        let s = b.lateral_stress();
        // The servo holds the stress within its proportional lag: 25 %.
        assert!((s / CONFINEMENT - 1.0).abs() < 0.25, "lateral {s} Pa");
    }

    #[test]
    fn bad_arguments_are_named() {
        assert!("clay".parse::<BenchScene>().is_err());
        assert!(run(BenchScene::Sand, 10, 1, 1).is_err());
        assert!(run(BenchScene::Sand, 100, 1, 0).is_err());
    }

    #[test]
    fn streaming_rate_is_plausible_at_cache_and_memory_sizes() {
        for bytes in [0, 1 << 20, 64 << 20] {
            let rate = stream_bytes_per_s(bytes, 2);
            // Any machine moves between 100 MB/s and 10 TB/s.
            assert!(
                rate.is_finite() && (1e8..1e13).contains(&rate),
                "{bytes} B: {rate}"
            );
        }
    }
}
