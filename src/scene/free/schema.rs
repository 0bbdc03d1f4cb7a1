//! The `free` scene file's schema (documented in `docs/scenes.md`).

use crate::dem::Material;
use crate::scene::material::MaterialSpec;
use serde::Deserialize;
use std::collections::BTreeMap;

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
    pub materials: BTreeMap<String, MaterialFile>,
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
pub struct MaterialFile {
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

impl MaterialFile {
    /// The material `name`, SI (a free scene bonds with `[[bonds]]`, not per material).
    pub fn resolve(&self, name: &str) -> MaterialSpec {
        MaterialSpec {
            material: Material {
                name: name.to_string(),
                density: self.density,
                kn: self.kn,
                ks: self.ks,
                friction: self.friction,
                shear_modulus: self.shear_modulus,
                poisson: self.poisson,
                normal_damping: self.normal_damping,
            },
            parallel_bond: None,
        }
    }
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
