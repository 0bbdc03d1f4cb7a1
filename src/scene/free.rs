//! The `free` scene: explicit materials, particles (listed or from a packing file), bonds and
//! walls, run for a number of steps or a duration. Schema documented in `docs/scenes.md`.

use super::output::{HistoryWriter, SceneSummary};
use crate::dem::{
    ContactBond, ContactLaw, HertzMindlin, Linear, Material, ParallelBondParams, Params, Surface,
    TimestepMode, Vec3, Wall, WallShape, World, fix,
};
use crate::error::{Error, Result};
use crate::progress::Observer;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A `kind = "free"` scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeScene {
    /// Always `"free"`.
    pub kind: String,
    /// Contact law: `linear` (default) or `hertz`.
    #[serde(default = "default_law")]
    pub law: String,
    /// Run control.
    pub run: RunSpec,
    /// Output control.
    #[serde(default)]
    pub output: OutputSpec,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Friction overrides for material pairs (interface classes).
    #[serde(default)]
    pub pairs: Vec<PairSpec>,
    /// Listed particles.
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    /// Particles from a packing file (after the listed ones).
    pub packing: Option<PackingSpec>,
    /// Walls.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// Bonds.
    #[serde(default)]
    pub bonds: Vec<BondSpec>,
}

fn default_law() -> String {
    "linear".into()
}

/// `[run]`: duration and timestep.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Number of steps (give this or `duration`).
    pub steps: Option<u64>,
    /// Simulated duration in s.
    pub duration: Option<f64>,
    /// Fixed timestep in s (default: automatic).
    pub timestep: Option<f64>,
    /// Safety factor of the automatic timestep (default 0.8).
    pub safety: Option<f64>,
    /// With `timestep`: scale inertial masses so the fixed step is stable (quasi-static only).
    #[serde(default)]
    pub density_scaling: bool,
    /// Local damping coefficient (default 0.7).
    pub damping: Option<f64>,
    /// Gravity in m/s^2 (default none).
    pub gravity: Option<[f64; 3]>,
    /// Integrate rotations (default true).
    pub rotation: Option<bool>,
    /// Verlet skin in m (default 0.2 times the smallest radius).
    pub skin: Option<f64>,
    /// Seed for bond-strength scatter (default 1).
    pub seed: Option<u64>,
    /// Largest initial overlap (m) tolerated between unbonded particles (default 0).
    pub overlap_tolerance: Option<f64>,
}

/// `[output]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Write a history row every this many steps (default: 100 rows over the run).
    pub every: Option<u64>,
    /// Particles in `history.csv`: `"all"` (default) or a list of indices.
    pub particles: Option<ParticleSelection>,
    /// Write `contacts.csv` (default true).
    pub contacts: Option<bool>,
}

/// Which particles go into the history.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum ParticleSelection {
    /// `"all"`.
    All(String),
    /// Particle indices.
    List(Vec<usize>),
}

/// `[materials.NAME]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Density in kg/m^3.
    pub density: f64,
    /// Ball normal stiffness in N/m (linear law).
    #[serde(default)]
    pub kn: f64,
    /// Ball shear stiffness in N/m (linear law).
    #[serde(default)]
    pub ks: f64,
    /// Friction coefficient.
    #[serde(default)]
    pub friction: f64,
    /// Shear modulus in Pa (hertz law).
    pub shear_modulus: Option<f64>,
    /// Poisson's ratio (hertz law).
    pub poisson: Option<f64>,
    /// Normal dashpot critical-damping ratio (default 0).
    #[serde(default)]
    pub normal_damping: f64,
}

/// `[[pairs]]`: an interface class.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// The two material names.
    pub materials: [String; 2],
    /// Friction coefficient of their contacts.
    pub friction: f64,
}

/// `[[particles]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Centre in m.
    pub position: [f64; 3],
    /// Radius in m.
    pub radius: f64,
    /// Material name.
    pub material: String,
    /// Initial velocity in m/s.
    pub velocity: Option<[f64; 3]>,
    /// Initial spin in rad/s.
    pub spin: Option<[f64; 3]>,
    /// Components held at their initial values: any of `vx vy vz wx wy wz`, or `velocity`,
    /// `spin`, `all`.
    #[serde(default)]
    pub fixed: Vec<String>,
    /// Applied external force in N.
    pub force: Option<[f64; 3]>,
    /// Applied external moment in N m.
    pub torque: Option<[f64; 3]>,
}

/// `[packing]`: particles from a text file of `x y z r` lines (m).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSpec {
    /// Path, relative to the scene file.
    pub file: String,
    /// Material of all its particles.
    pub material: String,
    /// Initial velocity in m/s of all its particles.
    pub velocity: Option<[f64; 3]>,
}

/// `[[walls]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Name (default `wallN`).
    pub name: Option<String>,
    /// `plane` or `cylinder`.
    #[serde(rename = "type")]
    pub shape: String,
    /// Plane: a point of it; cylinder: a point on the axis (m).
    pub point: [f64; 3],
    /// Plane: normal towards the balls.
    pub normal: Option<[f64; 3]>,
    /// Cylinder: axis direction.
    pub axis: Option<[f64; 3]>,
    /// Cylinder: radius in m.
    pub radius: Option<f64>,
    /// Translation velocity in m/s.
    pub velocity: Option<[f64; 3]>,
    /// Cylinder: rate of change of the radius in m/s.
    pub radial_velocity: Option<f64>,
    /// Normal stiffness in N/m (linear law).
    #[serde(default)]
    pub kn: f64,
    /// Shear stiffness in N/m (linear law).
    #[serde(default)]
    pub ks: f64,
    /// Friction coefficient.
    #[serde(default)]
    pub friction: f64,
    /// Hertz: shear modulus in Pa (absent: rigid).
    pub shear_modulus: Option<f64>,
    /// Hertz: Poisson's ratio.
    pub poisson: Option<f64>,
}

/// `[[bonds]]`: a bond class installed between listed pairs or all touching pairs of two
/// materials.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondSpec {
    /// `contact` or `parallel`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Explicit particle pairs (indices).
    pub pairs: Option<Vec<[usize; 2]>>,
    /// Or: bond every contact between these two materials.
    pub materials: Option<[String; 2]>,
    /// With `materials`: largest gap (m) still bonded (default 0: touching).
    #[serde(default)]
    pub gap: f64,
    /// Contact bond: normal strength in N.
    pub normal_strength: Option<f64>,
    /// Contact bond: shear strength in N; parallel bond: mean shear strength in Pa.
    pub shear_strength: Option<f64>,
    /// Parallel bond: normal stiffness per area in N/m^3.
    pub kn: Option<f64>,
    /// Parallel bond: shear stiffness per area in N/m^3.
    pub ks: Option<f64>,
    /// Parallel bond: radius multiplier.
    pub radius: Option<f64>,
    /// Parallel bond: mean tensile strength in Pa.
    pub tensile_strength: Option<f64>,
    /// Parallel bond: standard deviation of the tensile strength in Pa.
    #[serde(default)]
    pub tensile_std: f64,
    /// Parallel bond: standard deviation of the shear strength in Pa.
    #[serde(default)]
    pub shear_std: f64,
}

/// Builds the world of `scene` (read from `path`) and runs it, writing outputs to `out`.
/// Its steps are reported to `observer`.
pub fn run(
    scene: &FreeScene,
    path: &Path,
    out: &Path,
    observer: &dyn Observer,
) -> Result<SceneSummary> {
    match scene.law.as_str() {
        "linear" => run_with::<Linear>(scene, path, out, observer),
        "hertz" => run_with::<HertzMindlin>(scene, path, out, observer),
        other => Err(Error::parameter(
            "law",
            format!("unknown law `{other}` (known: linear, hertz)"),
        )),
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
    observer.start(steps, "steps");
    let start = std::time::Instant::now();
    history.record(&world)?;
    for s in 1..=steps {
        world.step()?;
        if s % every == 0 || s == steps {
            history.record(&world)?;
            observer.advance(s, "");
        }
    }
    observer.finish("");
    let elapsed = start.elapsed().as_secs_f64();
    history.finish(&world)?;
    SceneSummary::write(out, "free", L::NAME, &world, steps, elapsed)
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
        .map(|(name, m)| Material {
            name: name.clone(),
            density: m.density,
            kn: m.kn,
            ks: m.ks,
            friction: m.friction,
            shear_modulus: m.shear_modulus,
            poisson: m.poisson,
            normal_damping: m.normal_damping,
        })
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
    let params = Params {
        gravity: vec3(r.gravity),
        local_damping: r
            .damping
            .unwrap_or(crate::dem::damping::DEFAULT_LOCAL_DAMPING),
        timestep,
        skin: r.skin,
        rotation: r.rotation.unwrap_or(true),
        track_energy: true,
    };
    let mut world: World<L> = World::new(materials, params)?;
    for p in &scene.pairs {
        let a = material_index("pairs.materials", &p.materials[0])?;
        let b = material_index("pairs.materials", &p.materials[1])?;
        crate::dem::material::non_negative("pairs.friction", p.friction)?;
        world.set_pair_friction(a, b, p.friction);
    }
    for (k, p) in scene.particles.iter().enumerate() {
        let m = material_index(&format!("particles[{k}].material"), &p.material)?;
        let q = world.add_particle(Vec3::from(p.position), p.radius, m)?;
        world.particles.vel[q] = vec3(p.velocity);
        world.particles.spin[q] = vec3(p.spin);
        world.particles.ext_force[q] = vec3(p.force);
        world.particles.ext_torque[q] = vec3(p.torque);
        world.particles.fixity[q] = fixity_bits(&format!("particles[{k}].fixed"), &p.fixed)?;
    }
    if let Some(pk) = &scene.packing {
        let m = material_index("packing.material", &pk.material)?;
        let file = path.parent().unwrap_or(Path::new(".")).join(&pk.file);
        for (line, (x, rad)) in read_packing(&file)? {
            let q = world
                .add_particle(x, rad, m)
                .map_err(|e| Error::parse(&file, Some(line), None, e.to_string()))?;
            world.particles.vel[q] = vec3(pk.velocity);
        }
    }
    if world.particles.is_empty() {
        return Err(Error::parameter("particles", "the scene has no particles"));
    }
    for (k, w) in scene.walls.iter().enumerate() {
        world.add_wall(wall(k, w, &scene.law)?);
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

/// Reads `x y z r` lines (m); blank lines and `#` comments are skipped.
pub(crate) fn read_packing(file: &Path) -> Result<Vec<(usize, (Vec3, f64))>> {
    let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, e))?;
    let mut out = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("");
        if line.trim().is_empty() {
            continue;
        }
        let mut values = [0.0; 4];
        let mut count = 0;
        let mut column = 1;
        for (start, word) in words(line) {
            if count == 4 {
                return Err(Error::parse(
                    file,
                    Some(k + 1),
                    Some(start + 1),
                    "more than 4 values (expected x y z r)",
                ));
            }
            values[count] = word.parse::<f64>().map_err(|_| {
                Error::parse(
                    file,
                    Some(k + 1),
                    Some(start + 1),
                    format!("`{word}` is not a number"),
                )
            })?;
            column = start + 1;
            count += 1;
        }
        if count < 4 {
            return Err(Error::parse(
                file,
                Some(k + 1),
                Some(column),
                format!("{count} values, expected x y z r"),
            ));
        }
        out.push((
            k + 1,
            (Vec3::new(values[0], values[1], values[2]), values[3]),
        ));
    }
    Ok(out)
}

/// Whitespace- or comma-separated words with their byte offsets.
fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split(|c: char| c.is_whitespace() || c == ',')
        .scan(0usize, |pos, w| {
            let start = *pos;
            *pos += w.len() + 1;
            Some((start, w))
        })
        .filter(|(_, w)| !w.is_empty())
}

fn wall(k: usize, w: &WallSpec, law: &str) -> Result<Wall> {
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
    if law == "linear" {
        // A linear-law wall without stiffness would let balls pass straight through it.
        crate::dem::material::positive(&field("kn"), w.kn)?;
    } else {
        crate::dem::material::non_negative(&field("kn"), w.kn)?;
    }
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
