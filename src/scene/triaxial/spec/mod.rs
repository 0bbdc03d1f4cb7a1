//! The `kind = "triaxial"` scene file: its TOML schema (quantities with units) and its
//! validation into a resolved, SI-only [`TriaxialSpec`].
//!
//! Every field error names the field path (`specimen.radius_max`, `layers[1].thickness`).

pub mod reach;
mod resolve;

pub use super::rate::AdaptiveRate;
use crate::analysis::profile::AnalysisFile;
use crate::dem::TimestepMode;
pub use crate::scene::material::{Law, MaterialSpec, ParallelBondSpec};
use crate::units::QuantityValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The scene file as written (quantities may carry units).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriaxialFile {
    /// Must be `"triaxial"`.
    pub kind: String,
    /// Contact law: `linear` (default) or `hertz` (materials then give `shear_modulus` and
    /// `poisson`; the walls are rigid).
    #[serde(default = "default_law")]
    pub law: String,
    /// Specimen geometry and packing.
    pub specimen: SpecimenFile,
    /// Named materials.
    pub materials: BTreeMap<String, MaterialFile>,
    /// Layer stack from bottom to top; one layer of `specimen.material` when omitted.
    #[serde(default)]
    pub layers: Vec<LayerFile>,
    /// "N alternating layers of A and B" shorthand (exclusive with `layers`).
    pub alternating: Option<AlternatingFile>,
    /// Contacts between particles of different materials.
    #[serde(default)]
    pub interface: InterfaceFile,
    /// Platens and the rigid lateral wall.
    #[serde(default)]
    pub walls: WallsFile,
    /// Confinement and shearing protocol.
    pub loading: LoadingFile,
    /// Numerical settings.
    #[serde(default)]
    pub numerics: NumericsFile,
    /// Output settings.
    #[serde(default)]
    pub output: OutputFile,
    /// `[analysis]`: how the simulated record is reduced and measured, with the keys of a
    /// calibration config's `[analysis]` (and the `triax analyze` flags); default: the
    /// default profile. A calibration sets its own.
    #[serde(default, skip_serializing_if = "AnalysisFile::is_default")]
    pub analysis: AnalysisFile,
}

/// `[specimen]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenFile {
    /// Cylinder diameter (e.g. `"1 in"`).
    pub diameter: QuantityValue,
    /// Cylinder height (e.g. `"2 in"`).
    pub height: QuantityValue,
    /// Smallest particle radius (e.g. `"500 um"`).
    pub radius_min: QuantityValue,
    /// Largest particle radius (e.g. `"750 um"`).
    pub radius_max: QuantityValue,
    /// Number of particles; exclusive with `porosity`.
    pub particles: Option<usize>,
    /// Target porosity (0..1) from which the particle count follows; exclusive with `particles`.
    pub porosity: Option<f64>,
    /// Seed of the random packing.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Material of a single-material specimen (when no layers are given).
    pub material: Option<String>,
    /// A packing file (`x y z r` text, metres) to use instead of genesis.
    pub packing: Option<String>,
}

fn default_law() -> String {
    "linear".into()
}

fn default_seed() -> u64 {
    1
}

/// `[materials.NAME]`: PFC 4.0 micro-properties (Tables 4.2, 4.3).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Ball normal stiffness Knn, N/m (linear law).
    #[serde(default)]
    pub kn: f64,
    /// Knn/Kss (linear law).
    #[serde(default)]
    pub kn_over_ks: f64,
    /// Shear modulus, Pa (Hertz-Mindlin law).
    pub shear_modulus: Option<f64>,
    /// Poisson's ratio (Hertz-Mindlin law).
    pub poisson: Option<f64>,
    /// Particle friction coefficient.
    pub friction: f64,
    /// Particle density, kg/m^3 (default 2650).
    #[serde(default = "default_density")]
    pub density: f64,
    /// Parallel bonds between touching particles of this material.
    pub parallel_bond: Option<ParallelBondFile>,
}

fn default_density() -> f64 {
    2650.0
}

/// `[materials.NAME.parallel_bond]` (PFC 4.0 `pb_*` properties).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParallelBondFile {
    /// Normal stiffness per unit area `pb_kn`, N/m^3.
    pub kn: f64,
    /// `pb_kn/pb_ks`.
    pub kn_over_ks: f64,
    /// Radius multiplier `pb_rad`.
    pub radius_multiplier: f64,
    /// Mean normal (tensile) strength `pb_nstren` (e.g. `"40 MPa"` or 4e7).
    pub normal_strength: QuantityValue,
    /// Mean shear strength `pb_sstren`.
    pub shear_strength: QuantityValue,
    /// Standard deviation of both strengths as a fraction of the mean (default 0).
    #[serde(default)]
    pub strength_sd_fraction: f64,
}

/// One entry of `[[layers]]`, bottom to top.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerFile {
    /// Material name.
    pub material: String,
    /// Layer thickness.
    pub thickness: QuantityValue,
}

/// `[alternating]`: N layers of equal thickness alternating between two materials.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlternatingFile {
    /// Number of layers.
    pub count: usize,
    /// The two materials; the first one is at the bottom (touching the bottom platen).
    pub materials: [String; 2],
}

/// `[interface]`: contacts between particles of different materials.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InterfaceFile {
    /// Friction coefficient of interface contacts; default the smaller of the two materials'.
    pub friction: Option<f64>,
    /// Whether interface contacts are parallel-bonded (with the weaker material's bond).
    #[serde(default)]
    pub bonded: bool,
    /// Amplitude of a sinusoidal interface surface (0 = smooth plane).
    pub roughness_amplitude: Option<QuantityValue>,
    /// Wavelength of the sinusoidal interface surface.
    pub roughness_wavelength: Option<QuantityValue>,
}

/// `[walls]` (Table 4.2: W_stiff 1e6 N/m, wall friction 0).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsFile {
    /// Wall normal stiffness, N/m.
    #[serde(default = "default_wall_kn")]
    pub kn: f64,
    /// Wall friction coefficient (platens and servo wall).
    #[serde(default)]
    pub friction: f64,
    /// Friction coefficient of the platens alone (default: `friction`): a load frame's steel
    /// platens grip the specimen's ends while the confining fluid does not shear its sides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platen_friction: Option<f64>,
}

fn default_wall_kn() -> f64 {
    1e6
}

impl Default for WallsFile {
    fn default() -> Self {
        WallsFile {
            kn: default_wall_kn(),
            friction: 0.0,
            platen_friction: None,
        }
    }
}

/// Lateral boundary of the specimen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralBoundary {
    /// Rigid cylindrical wall servo-controlled to the confining stress (displacement boundary).
    Servo,
    /// Pressure forces on the outer ring of particles (source study eq. 14-17; stress boundary).
    Membrane,
}

/// `[loading]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadingFile {
    /// Confining stress (e.g. `"300 psi"`); 0 for a UCS test.
    pub confining: QuantityValue,
    /// Lateral boundary: `servo` or `membrane`.
    #[serde(default = "default_lateral")]
    pub lateral: LateralBoundary,
    /// Axial strain rate, 1/s (seed: 0.1).
    #[serde(default = "default_strain_rate")]
    pub strain_rate: f64,
    /// Stop at this axial strain (fraction).
    #[serde(default = "default_strain_limit")]
    pub axial_strain_limit: f64,
    /// Stop once the deviator has dropped this fraction below its peak (e.g. 0.3); none when omitted.
    pub post_peak_drop: Option<f64>,
    /// Axial strain past the peak before `post_peak_drop` may stop the test (fraction).
    #[serde(default = "default_post_peak_strain")]
    pub post_peak_strain: f64,
    /// `[loading.adaptive_rate]`: shear faster while the specimen is intact (constant rate
    /// when omitted).
    #[serde(default, skip_serializing_if = "is_constant")]
    pub adaptive_rate: AdaptiveRate,
}

fn is_constant(rate: &AdaptiveRate) -> bool {
    !rate.is_adaptive()
}

fn default_lateral() -> LateralBoundary {
    LateralBoundary::Servo
}
fn default_strain_rate() -> f64 {
    0.1
}
fn default_strain_limit() -> f64 {
    0.03
}

/// Early fluctuations of a small deviator are not a failure: a drop stops the test only this
/// far past its peak.
fn default_post_peak_strain() -> f64 {
    5e-3
}

/// `[numerics]` (PFC 4.0 defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsFile {
    /// Local damping coefficient (PFC default 0.7).
    #[serde(default = "default_damping")]
    pub damping: f64,
    /// Timestep safety factor on the critical timestep (PFC default 0.8).
    #[serde(default = "default_safety")]
    pub timestep_safety: f64,
    /// Which critical timestep the safety factor multiplies: `per_ball` (PFC's estimate) or
    /// `network` (the whole network's, by power iteration: larger, fewer steps).
    #[serde(default)]
    pub timestep: TimestepEstimate,
    /// Density (inertial mass) scaling factor, 1 = none.
    #[serde(default = "default_density_scale")]
    pub density_scale: f64,
    /// Threads of the run's worlds (0: as many as the pool the scene is run in, by default
    /// all cores). Results do not depend on it.
    #[serde(default)]
    pub threads: usize,
    /// Ball and vessel normal stiffness during genesis, N/m (Table 4.2 Knn). Genesis depends
    /// only on geometry, radii, seed and this stiffness and stress, so calibration reuses it.
    #[serde(default = "default_genesis_kn")]
    pub genesis_kn: f64,
    /// Isotropic stress installed at the end of genesis, Pa (P&C 2004: about 1 % of UCS).
    #[serde(default = "default_genesis_stress")]
    pub genesis_stress_pa: f64,
    /// Relaxation factor alpha of the servo gain (0 < alpha < 1; P&C 2004: 0.5).
    #[serde(default = "default_servo_relaxation")]
    pub servo_relaxation: f64,
}

/// `numerics.timestep`: the critical timestep the safety factor applies to.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimestepEstimate {
    /// PFC 4.0's per-ball estimate min sqrt(m/k) (safe for any network).
    #[default]
    PerBall,
    /// The critical step 2 / omega_max of the linearised network (power iteration).
    Network,
}

impl TimestepEstimate {
    /// The world's timestep mode with safety factor `safety`.
    pub fn mode(self, safety: f64) -> TimestepMode {
        match self {
            TimestepEstimate::PerBall => TimestepMode::Auto { safety },
            TimestepEstimate::Network => TimestepMode::Network { safety },
        }
    }
}

fn default_genesis_kn() -> f64 {
    2e7
}
fn default_genesis_stress() -> f64 {
    1e5
}
fn default_servo_relaxation() -> f64 {
    0.5
}

fn default_damping() -> f64 {
    0.7
}
fn default_safety() -> f64 {
    0.8
}
fn default_density_scale() -> f64 {
    1.0
}

impl NumericsFile {
    /// The thread count of the run's worlds: `threads`, or `None` (the pool's) for 0.
    pub fn world_threads(&self) -> Option<usize> {
        (self.threads > 0).then_some(self.threads)
    }
}

impl Default for NumericsFile {
    fn default() -> Self {
        NumericsFile {
            damping: default_damping(),
            timestep_safety: default_safety(),
            timestep: TimestepEstimate::default(),
            density_scale: default_density_scale(),
            threads: 0,
            genesis_kn: default_genesis_kn(),
            genesis_stress_pa: default_genesis_stress(),
            servo_relaxation: default_servo_relaxation(),
        }
    }
}

/// `[output]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputFile {
    /// Record a curve sample every this many steps.
    #[serde(default = "default_curve_every")]
    pub curve_every: usize,
    /// Write a VTK snapshot every this many steps (0 = none).
    #[serde(default)]
    pub vtk_every: usize,
}

fn default_curve_every() -> usize {
    50
}

impl Default for OutputFile {
    fn default() -> Self {
        OutputFile {
            curve_every: default_curve_every(),
            vtk_every: 0,
        }
    }
}

/// One resolved layer: material index and its vertical extent, m from the bottom platen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Index into [`TriaxialSpec::materials`].
    pub material: usize,
    /// Bottom of the layer, m.
    pub bottom_m: f64,
    /// Top of the layer, m.
    pub top_m: f64,
}

/// The validated scene, SI throughout (serialised in a study's `plan.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TriaxialSpec {
    /// Specimen diameter, m.
    pub diameter_m: f64,
    /// Specimen height, m.
    pub height_m: f64,
    /// Particle radius range, m.
    pub radius_range_m: (f64, f64),
    /// Number of particles.
    pub particles: usize,
    /// Packing seed.
    pub seed: u64,
    /// Optional packing file path.
    pub packing: Option<String>,
    /// Materials, by index.
    pub materials: Vec<MaterialSpec>,
    /// Layers bottom to top, covering the height exactly.
    pub layers: Vec<Layer>,
    /// Interface friction (between different materials).
    pub interface_friction: f64,
    /// Whether interface contacts are bonded.
    pub interface_bonded: bool,
    /// Interface roughness (amplitude, wavelength), m; `None` for a smooth plane.
    pub interface_roughness_m: Option<(f64, f64)>,
    /// Wall stiffness, N/m, and friction.
    pub wall_kn: f64,
    /// Wall friction coefficient (the servo wall's).
    pub wall_friction: f64,
    /// Friction coefficient of the platens.
    pub platen_friction: f64,
    /// Confining stress, Pa.
    pub confining_pa: f64,
    /// Lateral boundary.
    pub lateral: LateralBoundary,
    /// Contact law.
    pub law: Law,
    /// Axial strain rate, 1/s.
    pub strain_rate: f64,
    /// Axial strain limit, fraction.
    pub axial_strain_limit: f64,
    /// Post-peak stop fraction.
    pub post_peak_drop: Option<f64>,
    /// Axial strain past the peak before the post-peak drop may stop the test, fraction.
    #[serde(default = "default_post_peak_strain")]
    pub post_peak_strain: f64,
    /// How the strain rate follows the specimen.
    pub adaptive_rate: AdaptiveRate,
    /// Numerics.
    pub numerics: NumericsFile,
    /// Output.
    pub output: OutputFile,
    /// How the simulated record is reduced and measured (a calibration sets its own).
    pub analysis: crate::analysis::AnalysisProfile,
}

/// Mean sphere volume, m^3, for radii (m) drawn uniformly in [r_min, r_max]: (4/3) pi E[r^3]
/// with E[r^3] = (r_max^4 - r_min^4) / (4 (r_max - r_min)), or r^3 when equal.
pub fn mean_sphere_volume(r_min: f64, r_max: f64) -> f64 {
    let mean_r3 = if r_max > r_min {
        (r_max.powi(4) - r_min.powi(4)) / (4.0 * (r_max - r_min))
    } else {
        r_min.powi(3)
    };
    4.0 / 3.0 * std::f64::consts::PI * mean_r3
}
