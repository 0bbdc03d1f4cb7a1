//! The `free` scene: explicit materials, particles (listed or from a packing file), bonds and
//! walls, run for a number of steps or a duration. Schema documented in `docs/scenes.md`.

mod impact;
mod schema;

pub use schema::{
    BondSpec, FreeScene, MaterialFile, OutputSpec, PackingSpec, PairSpec, ParticleSelection,
    ParticleSpec, RunSpec, WallSpec,
};

use super::material::Law;
use super::output::{HistoryWriter, SceneSummary};
use crate::dem::{
    ContactBond, ContactLaw, HertzMindlin, Linear, Material, ParallelBondParams, Params, Surface,
    TimestepMode, Vec3, Wall, WallShape, World, fix,
};
use crate::error::{Error, Result};
use crate::progress::Observer;
use crate::units::{Dimension, show};
use std::path::Path;

/// Builds the world of `scene` (read from `path`) and runs it, writing outputs to `out`.
/// Its steps are reported to `observer`.
pub fn run(
    scene: &FreeScene,
    path: &Path,
    out: &Path,
    observer: &dyn Observer,
) -> Result<SceneSummary> {
    match Law::parse(&scene.law)? {
        Law::Linear => run_with::<Linear>(scene, path, out, observer),
        Law::Hertz => run_with::<HertzMindlin>(scene, path, out, observer),
    }
}

fn run_with<L: ContactLaw>(
    scene: &FreeScene,
    path: &Path,
    out: &Path,
    observer: &dyn Observer,
) -> Result<SceneSummary> {
    let mut world = build::<L>(scene, path)?;
    let steps = step_count(&scene.run, world.timestep())?;
    let every = scene.output.every.unwrap_or((steps / 100).max(1)).max(1);
    let n = world.particles.len();
    let ids: Vec<usize> = match &scene.output.particles {
        None => (0..n).collect(),
        Some(ParticleSelection::All(s)) if s == "all" => (0..n).collect(),
        Some(ParticleSelection::All(s)) => {
            return Err(Error::parameter(
                "output.particles",
                format!("`{s}`: give \"all\" or a list of indices"),
            ));
        }
        Some(ParticleSelection::List(v)) => {
            if let Some(&bad) = v.iter().find(|&&i| i >= n) {
                return Err(Error::parameter(
                    "output.particles",
                    format!("no particle {bad}"),
                ));
            }
            v.clone()
        }
    };
    // Outputs name particles by their original index (the world sorted them spatially).
    let index = world.particles.index_of_ids();
    let chosen = ids.iter().map(|&id| index[id] as usize).collect();
    let mut history =
        HistoryWriter::create(out, &world, chosen, scene.output.contacts.unwrap_or(true))?;
    observer.start(steps, "running");
    let start = std::time::Instant::now();
    let mut watch = impact::Watch::new(&world);
    history.record(&world)?;
    for s in 1..=steps {
        world.step()?;
        watch.observe(&world);
        if s % every == 0 || s == steps {
            history.record(&world)?;
            let t = show(world.time, Dimension::Time);
            observer.advance(s, &format!("step {s} of {steps}, t = {t}"));
        }
    }
    observer.finish(&format!(
        "{steps} steps to t = {}",
        show(world.time, Dimension::Time)
    ));
    let elapsed = start.elapsed().as_secs_f64();
    history.finish(&world)?;
    let impact = watch.finish(&world);
    SceneSummary::write(out, "free", L::NAME, &world, (steps, elapsed), impact)
}

fn step_count(run: &RunSpec, dt: f64) -> Result<u64> {
    match (run.steps, run.duration) {
        (Some(n), None) => Ok(n),
        (None, Some(t)) if t > 0.0 && t.is_finite() => Ok((t / dt).ceil() as u64),
        (None, Some(t)) => Err(Error::parameter(
            "run.duration",
            format!("must be positive, got {t}"),
        )),
        _ => Err(Error::parameter(
            "run",
            "give exactly one of `steps` and `duration`",
        )),
    }
}

fn vec3(a: Option<[f64; 3]>) -> Vec3 {
    a.map_or_else(Vec3::zeros, Vec3::from)
}

fn unit(name: &str, a: Option<[f64; 3]>) -> Result<Vec3> {
    let v = a
        .map(Vec3::from)
        .ok_or_else(|| Error::parameter(name, "required"))?;
    let n = v.norm();
    if !(n > 0.0 && n.is_finite()) {
        return Err(Error::parameter(name, "must be a non-zero vector"));
    }
    Ok(v / n)
}

/// Builds the world described by `scene` (relative paths resolved next to `path`).
pub fn build<L: ContactLaw>(scene: &FreeScene, path: &Path) -> Result<World<L>> {
    let names: Vec<&String> = scene.materials.keys().collect();
    let materials: Vec<Material> = scene
        .materials
        .iter()
        .map(|(name, m)| m.resolve(name).material)
        .collect();
    let material_index = |field: &str, name: &str| -> Result<usize> {
        names
            .iter()
            .position(|n| n.as_str() == name)
            .ok_or_else(|| {
                Error::parameter(
                    field,
                    format!(
                        "unknown material `{name}` (defined: {})",
                        scene
                            .materials
                            .keys()
                            .cloned()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
    };
    let r = &scene.run;
    let params = params(r)?;
    let mut world: World<L> = World::new(materials, params)?;
    for p in &scene.pairs {
        let a = material_index("pairs.materials", &p.materials[0])?;
        let b = material_index("pairs.materials", &p.materials[1])?;
        crate::dem::material::non_negative("pairs.friction", p.friction)?;
        world.set_pair_friction(a, b, p.friction);
    }
    add_particles(&mut world, scene, path, &material_index)?;
    if world.particles.is_empty() {
        return Err(Error::parameter("particles", "the scene has no particles"));
    }
    for (k, w) in scene.walls.iter().enumerate() {
        world.add_wall(wall::<L>(k, w)?);
    }
    // Cell order for memory locality; listed indices (bonds, outputs) are original ids.
    world.sort_spatially();
    let seed = r.seed.unwrap_or(1);
    for (k, b) in scene.bonds.iter().enumerate() {
        install_bond(
            &mut world,
            k,
            b,
            &material_index,
            seed.wrapping_add(k as u64),
        )?;
    }
    world.prepare()?;
    check_overlaps(&mut world, r.overlap_tolerance.unwrap_or(0.0))?;
    Ok(world)
}

/// The engine parameters of `[run]`.
fn params(r: &RunSpec) -> Result<Params> {
    let timestep = match (r.timestep, r.density_scaling) {
        (Some(dt), false) => TimestepMode::Fixed { dt },
        (Some(dt), true) => TimestepMode::Scaled {
            dt,
            safety: r.safety.unwrap_or(0.8),
        },
        (None, false) => TimestepMode::Auto {
            safety: r.safety.unwrap_or(0.8),
        },
        (None, true) => {
            return Err(Error::parameter(
                "run.density_scaling",
                "needs `run.timestep`",
            ));
        }
    };
    Ok(Params {
        gravity: vec3(r.gravity),
        local_damping: r
            .damping
            .unwrap_or(crate::dem::damping::DEFAULT_LOCAL_DAMPING),
        timestep,
        skin: r.skin,
        rotation: r.rotation.unwrap_or(true),
        track_energy: true,
        simd: true,
        threads: None,
    })
}

/// Adds the listed particles, then those of the packing file (relative to `path`).
fn add_particles<L: ContactLaw>(
    world: &mut World<L>,
    scene: &FreeScene,
    path: &Path,
    material_index: &dyn Fn(&str, &str) -> Result<usize>,
) -> Result<()> {
    for (k, p) in scene.particles.iter().enumerate() {
        let m = material_index(&format!("particles[{k}].material"), &p.material)?;
        let q = world.add_particle(Vec3::from(p.position), p.radius, m)?;
        world.particles.vel[q] = vec3(p.velocity);
        world.particles.spin[q] = vec3(p.spin);
        world.particles.set_external_force(q, vec3(p.force));
        world.particles.set_external_torque(q, vec3(p.torque));
        world.particles.fixity[q] = fixity_bits(&format!("particles[{k}].fixed"), &p.fixed)?;
    }
    if let Some(pk) = &scene.packing {
        let m = material_index("packing.material", &pk.material)?;
        let file = path.parent().unwrap_or(Path::new(".")).join(&pk.file);
        for (line, (x, rad)) in super::packing::read_lines(&file)? {
            let q = world
                .add_particle(x, rad, m)
                .map_err(|e| Error::parse(&file, Some(line), None, e.to_string()))?;
            world.particles.vel[q] = vec3(pk.velocity);
        }
    }
    Ok(())
}

fn fixity_bits(field: &str, names: &[String]) -> Result<u8> {
    let mut bits = 0;
    for n in names {
        bits |= match n.as_str() {
            "vx" => fix::VX,
            "vy" => fix::VY,
            "vz" => fix::VZ,
            "wx" => fix::WX,
            "wy" => fix::WY,
            "wz" => fix::WZ,
            "velocity" => fix::VELOCITY,
            "spin" => fix::SPIN,
            "all" => fix::VELOCITY | fix::SPIN,
            other => {
                return Err(Error::parameter(
                    field,
                    format!("unknown component `{other}` (vx vy vz wx wy wz velocity spin all)"),
                ));
            }
        };
    }
    Ok(bits)
}

fn wall<L: ContactLaw>(k: usize, w: &WallSpec) -> Result<Wall> {
    let field = |f: &str| format!("walls[{k}].{f}");
    let shape = match w.shape.as_str() {
        "plane" => WallShape::Plane {
            point: Vec3::from(w.point),
            normal: unit(&field("normal"), w.normal)?,
        },
        "cylinder" => {
            let radius = w
                .radius
                .ok_or_else(|| Error::parameter(field("radius"), "required for a cylinder"))?;
            crate::dem::material::positive(&field("radius"), radius)?;
            WallShape::Cylinder {
                point: Vec3::from(w.point),
                axis: unit(&field("axis"), w.axis)?,
                radius,
            }
        }
        other => {
            return Err(Error::parameter(
                field("type"),
                format!("unknown wall type `{other}` (plane, cylinder)"),
            ));
        }
    };
    L::check_wall_stiffness(&field("kn"), w.kn)?;
    crate::dem::material::non_negative(&field("ks"), w.ks)?;
    crate::dem::material::non_negative(&field("friction"), w.friction)?;
    let surface = Surface {
        kn: w.kn,
        ks: w.ks,
        friction: w.friction,
        shear_modulus: w.shear_modulus,
        poisson: w.poisson,
        normal_damping: 0.0,
    };
    let mut wall = Wall::new(
        &w.name.clone().unwrap_or_else(|| format!("wall{k}")),
        shape,
        surface,
    );
    wall.velocity = vec3(w.velocity);
    wall.radial_velocity = w.radial_velocity.unwrap_or(0.0);
    Ok(wall)
}

fn install_bond<L: ContactLaw>(
    world: &mut World<L>,
    k: usize,
    b: &BondSpec,
    material_index: &dyn Fn(&str, &str) -> Result<usize>,
    seed: u64,
) -> Result<()> {
    let field = |f: &str| format!("bonds[{k}].{f}");
    let need =
        |name: &str, v: Option<f64>| v.ok_or_else(|| Error::parameter(field(name), "required"));
    let materials = match &b.materials {
        Some([a, c]) => Some((
            material_index(&field("materials"), a)?,
            material_index(&field("materials"), c)?,
        )),
        None => None,
    };
    if materials.is_some() == b.pairs.is_some() {
        return Err(Error::parameter(
            field("pairs"),
            "give exactly one of `pairs` and `materials`",
        ));
    }
    let n = world.particles.len();
    let index = world.particles.index_of_ids();
    let mut pairs = Vec::new();
    for &[i, j] in b.pairs.iter().flatten() {
        if i >= n || j >= n || i == j {
            return Err(Error::parameter(
                field("pairs"),
                format!("bad pair [{i}, {j}] for {n} particles"),
            ));
        }
        pairs.push((index[i] as usize, index[j] as usize));
    }
    match b.kind.as_str() {
        "contact" => {
            let bond = ContactBond {
                normal_strength: need("normal_strength", b.normal_strength)?,
                shear_strength: need("shear_strength", b.shear_strength)?,
            };
            crate::dem::material::positive(&field("normal_strength"), bond.normal_strength)?;
            crate::dem::material::positive(&field("shear_strength"), bond.shear_strength)?;
            if let Some((a, c)) = materials {
                world.install_contact_bonds(a, c, bond, b.gap)?;
            }
            for &(i, j) in &pairs {
                world.add_contact_bond(i, j, bond)?;
            }
        }
        "parallel" => {
            let p = ParallelBondParams {
                kn: need("kn", b.kn)?,
                ks: need("ks", b.ks)?,
                radius_multiplier: need("radius", b.radius)?,
                tensile_strength: need("tensile_strength", b.tensile_strength)?,
                shear_strength: need("shear_strength", b.shear_strength)?,
                tensile_std: b.tensile_std,
                shear_std: b.shear_std,
            };
            if let Some((a, c)) = materials {
                world
                    .install_parallel_bonds(a, c, &p, b.gap, seed)
                    .map_err(|e| prefix(&field(""), e))?;
            }
            for &(i, j) in &pairs {
                world
                    .add_parallel_bond(i, j, &p)
                    .map_err(|e| prefix(&field(""), e))?;
            }
        }
        other => {
            return Err(Error::parameter(
                field("type"),
                format!("unknown bond type `{other}` (contact, parallel)"),
            ));
        }
    }
    Ok(())
}

/// Prefixes a parameter error's name with the scene path of its table.
fn prefix(table: &str, e: Error) -> Error {
    match e {
        Error::Parameter { name, message } => Error::parameter(format!("{table}{name}"), message),
        other => other,
    }
}

/// Fails if two particles without a bond between them overlap by more than `tolerance` (m).
fn check_overlaps<L: ContactLaw>(world: &mut World<L>, tolerance: f64) -> Result<()> {
    let bonded: std::collections::BTreeSet<(usize, usize)> = world
        .bonds
        .iter()
        .map(|b| (b.i as usize, b.j as usize))
        .chain(
            world
                .contacts
                .states
                .iter()
                .filter(|c| c.bond.is_some())
                .map(|c| (c.i as usize, c.j as usize)),
        )
        .collect();
    let bad: Vec<_> = world
        .overlapping_pairs(tolerance)?
        .into_iter()
        .filter(|(i, j, _)| !bonded.contains(&(*i, *j)))
        .collect();
    if let Some(&(i, j, u)) = bad.first() {
        return Err(Error::parameter(
            "particles",
            format!(
                "{} unbonded pairs overlap initially, e.g. particles {i} and {j} by {u:e} m (raise run.overlap_tolerance or bond them)",
                bad.len()
            ),
        ));
    }
    Ok(())
}
