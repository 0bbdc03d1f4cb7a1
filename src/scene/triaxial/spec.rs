//! The `kind = "triaxial"` scene file: its TOML schema (quantities with units) and its
//! validation into a resolved, SI-only [`TriaxialSpec`].
//!
//! Every field error names the field path (`specimen.radius_max`, `layers[1].thickness`).

use crate::error::{Error, Result};
use crate::units::{
    Dimension, QuantityValue, require_non_negative as non_negative, require_positive as positive,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The scene file as written (quantities may carry units).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriaxialFile {
    /// Must be `"triaxial"`.
    pub kind: String,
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

fn default_seed() -> u64 {
    1
}

/// `[materials.NAME]`: PFC 4.0 micro-properties (Tables 4.2, 4.3).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    /// Ball normal stiffness Knn, N/m.
    pub kn: f64,
    /// Knn/Kss.
    pub kn_over_ks: f64,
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
    /// Wall friction coefficient.
    #[serde(default)]
    pub friction: f64,
}

fn default_wall_kn() -> f64 {
    1e6
}

impl Default for WallsFile {
    fn default() -> Self {
        WallsFile {
            kn: default_wall_kn(),
            friction: 0.0,
        }
    }
}

/// Lateral boundary of the specimen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralBoundary {
    /// Rigid cylindrical wall servo-controlled to the confining stress (displacement boundary).
    Servo,
    /// Pressure forces on the outer ring of particles (seed eq. 14-17; stress boundary).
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
    /// Density (inertial mass) scaling factor, 1 = none.
    #[serde(default = "default_density_scale")]
    pub density_scale: f64,
    /// Worker threads (0 = all cores).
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

impl Default for NumericsFile {
    fn default() -> Self {
        NumericsFile {
            damping: default_damping(),
            timestep_safety: default_safety(),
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
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Index into [`TriaxialSpec::materials`].
    pub material: usize,
    /// Bottom of the layer, m.
    pub bottom_m: f64,
    /// Top of the layer, m.
    pub top_m: f64,
}

/// A resolved material, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialSpec {
    /// Material name.
    pub name: String,
    /// Ball normal stiffness, N/m.
    pub kn: f64,
    /// Ball shear stiffness, N/m.
    pub ks: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Parallel bond, when the material is bonded.
    pub parallel_bond: Option<ParallelBondSpec>,
}

/// A resolved parallel bond, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelBondSpec {
    /// Normal stiffness per area, N/m^3.
    pub kn: f64,
    /// Shear stiffness per area, N/m^3.
    pub ks: f64,
    /// Radius multiplier.
    pub radius_multiplier: f64,
    /// Mean normal strength, Pa.
    pub normal_strength_pa: f64,
    /// Mean shear strength, Pa.
    pub shear_strength_pa: f64,
    /// Strength standard deviation as a fraction of the mean.
    pub strength_sd_fraction: f64,
}

/// The validated scene, SI throughout.
#[derive(Debug, Clone, PartialEq)]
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
    /// Wall friction coefficient.
    pub wall_friction: f64,
    /// Confining stress, Pa.
    pub confining_pa: f64,
    /// Lateral boundary.
    pub lateral: LateralBoundary,
    /// Axial strain rate, 1/s.
    pub strain_rate: f64,
    /// Axial strain limit, fraction.
    pub axial_strain_limit: f64,
    /// Post-peak stop fraction.
    pub post_peak_drop: Option<f64>,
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

/// Mean porosity of a random packing that [`TriaxialFile`] assumes when `porosity` sets the count.
fn particle_count_from_porosity(volume: f64, porosity: f64, r_min: f64, r_max: f64) -> usize {
    ((1.0 - porosity) * volume / mean_sphere_volume(r_min, r_max)).round() as usize
}

impl TriaxialFile {
    /// Validates the file and resolves every quantity to SI.
    pub fn resolve(&self) -> Result<TriaxialSpec> {
        if self.kind != "triaxial" {
            return Err(Error::parameter(
                "kind",
                format!("expected \"triaxial\", found \"{}\"", self.kind),
            ));
        }
        let s = &self.specimen;
        let diameter = positive(
            "specimen.diameter",
            s.diameter.si("specimen.diameter", Dimension::Length)?,
        )?;
        let height = positive(
            "specimen.height",
            s.height.si("specimen.height", Dimension::Length)?,
        )?;
        let r_min = positive(
            "specimen.radius_min",
            s.radius_min.si("specimen.radius_min", Dimension::Length)?,
        )?;
        let r_max = positive(
            "specimen.radius_max",
            s.radius_max.si("specimen.radius_max", Dimension::Length)?,
        )?;
        if r_max < r_min {
            return Err(Error::parameter(
                "specimen.radius_max",
                "is smaller than specimen.radius_min",
            ));
        }
        if 2.0 * r_max >= 0.5 * diameter.min(height) {
            return Err(Error::parameter(
                "specimen.radius_max",
                format!(
                    "particles of radius {r_max:e} m are too large for a {diameter:e} m x {height:e} m specimen (need 4 r_max < min(D, H))"
                ),
            ));
        }
        let volume = std::f64::consts::PI * diameter * diameter / 4.0 * height;
        let particles = match (s.particles, s.porosity) {
            (Some(_), Some(_)) => {
                return Err(Error::parameter(
                    "specimen.porosity",
                    "give either particles or porosity, not both",
                ));
            }
            (Some(n), None) => n,
            (None, Some(p)) if (0.2..0.9).contains(&p) => {
                particle_count_from_porosity(volume, p, r_min, r_max)
            }
            (None, Some(p)) => {
                return Err(Error::parameter(
                    "specimen.porosity",
                    format!("{p} is outside 0.2..0.9"),
                ));
            }
            (None, None) => return Err(Error::parameter("specimen", "give particles or porosity")),
        };
        if particles < 10 {
            return Err(Error::parameter(
                "specimen.particles",
                format!("{particles} is too few (at least 10)"),
            ));
        }
        let names: Vec<String> = self.materials.keys().cloned().collect();
        let materials = self
            .materials
            .iter()
            .map(|(name, m)| resolve_material(name, m))
            .collect::<Result<Vec<_>>>()?;
        let index_of = |field: &str, name: &str| -> Result<usize> {
            names.iter().position(|n| n == name).ok_or_else(|| {
                Error::parameter(
                    field,
                    format!("unknown material `{name}`; defined: {}", names.join(", ")),
                )
            })
        };
        let layers = self.resolve_layers(height, &index_of)?;
        let interface_friction = match self.interface.friction {
            Some(f) => non_negative("interface.friction", f)?,
            None => materials
                .iter()
                .map(|m| m.friction)
                .fold(f64::INFINITY, f64::min),
        };
        let interface_roughness_m = match (
            &self.interface.roughness_amplitude,
            &self.interface.roughness_wavelength,
        ) {
            (None, None) => None,
            (Some(a), Some(w)) => Some((
                non_negative(
                    "interface.roughness_amplitude",
                    a.si("interface.roughness_amplitude", Dimension::Length)?,
                )?,
                positive(
                    "interface.roughness_wavelength",
                    w.si("interface.roughness_wavelength", Dimension::Length)?,
                )?,
            )),
            _ => {
                return Err(Error::parameter(
                    "interface",
                    "give both roughness_amplitude and roughness_wavelength, or neither",
                ));
            }
        };
        let l = &self.loading;
        let confining_pa = non_negative(
            "loading.confining",
            l.confining.si("loading.confining", Dimension::Pressure)?,
        )?;
        let n = &self.numerics;
        if !(0.0..1.0).contains(&n.damping) {
            return Err(Error::parameter(
                "numerics.damping",
                format!("{} is outside [0, 1)", n.damping),
            ));
        }
        if !(n.timestep_safety > 0.0 && n.timestep_safety <= 1.0) {
            return Err(Error::parameter(
                "numerics.timestep_safety",
                format!("{} is outside (0, 1]", n.timestep_safety),
            ));
        }
        positive("numerics.density_scale", n.density_scale)?;
        positive("numerics.genesis_kn", n.genesis_kn)?;
        positive("numerics.genesis_stress_pa", n.genesis_stress_pa)?;
        if !(n.servo_relaxation > 0.0 && n.servo_relaxation < 1.0) {
            return Err(Error::parameter(
                "numerics.servo_relaxation",
                format!("{} is outside (0, 1)", n.servo_relaxation),
            ));
        }
        if self.output.curve_every == 0 {
            return Err(Error::parameter("output.curve_every", "must be at least 1"));
        }
        Ok(TriaxialSpec {
            diameter_m: diameter,
            height_m: height,
            radius_range_m: (r_min, r_max),
            particles,
            seed: s.seed,
            packing: s.packing.clone(),
            materials,
            layers,
            interface_friction,
            interface_bonded: self.interface.bonded,
            interface_roughness_m,
            wall_kn: positive("walls.kn", self.walls.kn)?,
            wall_friction: non_negative("walls.friction", self.walls.friction)?,
            confining_pa,
            lateral: l.lateral,
            strain_rate: positive("loading.strain_rate", l.strain_rate)?,
            axial_strain_limit: in_unit_interval(
                "loading.axial_strain_limit",
                l.axial_strain_limit,
            )?,
            post_peak_drop: l
                .post_peak_drop
                .map(|d| in_unit_interval("loading.post_peak_drop", d))
                .transpose()?,
            numerics: n.clone(),
            output: self.output.clone(),
            analysis: Default::default(),
        })
    }

    fn resolve_layers(
        &self,
        height: f64,
        index_of: &dyn Fn(&str, &str) -> Result<usize>,
    ) -> Result<Vec<Layer>> {
        let stack: Vec<(usize, f64)> = match (
            &self.alternating,
            self.layers.is_empty(),
            &self.specimen.material,
        ) {
            (Some(_), false, _) => {
                return Err(Error::parameter(
                    "alternating",
                    "give either [[layers]] or [alternating], not both",
                ));
            }
            (Some(alt), true, _) => {
                if alt.count == 0 {
                    return Err(Error::parameter("alternating.count", "must be at least 1"));
                }
                let pair = [
                    index_of("alternating.materials[0]", &alt.materials[0])?,
                    index_of("alternating.materials[1]", &alt.materials[1])?,
                ];
                (0..alt.count)
                    .map(|k| (pair[k % 2], height / alt.count as f64))
                    .collect()
            }
            (None, false, _) => self
                .layers
                .iter()
                .enumerate()
                .map(|(k, layer)| {
                    let field = format!("layers[{k}].thickness");
                    let t = positive(&field, layer.thickness.si(&field, Dimension::Length)?)?;
                    Ok((
                        index_of(&format!("layers[{k}].material"), &layer.material)?,
                        t,
                    ))
                })
                .collect::<Result<_>>()?,
            (None, true, Some(name)) => vec![(index_of("specimen.material", name)?, height)],
            (None, true, None) => {
                return Err(Error::parameter(
                    "specimen.material",
                    "name the specimen's material, or give [[layers]] or [alternating]",
                ));
            }
        };
        let total: f64 = stack.iter().map(|(_, t)| t).sum();
        if (total - height).abs() > 1e-9 * height {
            return Err(Error::parameter(
                "layers",
                format!(
                    "layer thicknesses add up to {total:e} m, but specimen.height is {height:e} m"
                ),
            ));
        }
        let mut bottom = 0.0;
        Ok(stack
            .into_iter()
            .map(|(material, t)| {
                let layer = Layer {
                    material,
                    bottom_m: bottom,
                    top_m: bottom + t,
                };
                bottom += t;
                layer
            })
            .collect())
    }
}

fn resolve_material(name: &str, m: &MaterialFile) -> Result<MaterialSpec> {
    let field = |f: &str| format!("materials.{name}.{f}");
    let parallel_bond = match &m.parallel_bond {
        None => None,
        Some(pb) => {
            let f = |x: &str| format!("materials.{name}.parallel_bond.{x}");
            Some(ParallelBondSpec {
                kn: positive(&f("kn"), pb.kn)?,
                ks: positive(&f("kn"), pb.kn)? / positive(&f("kn_over_ks"), pb.kn_over_ks)?,
                radius_multiplier: positive(&f("radius_multiplier"), pb.radius_multiplier)?,
                normal_strength_pa: positive(
                    &f("normal_strength"),
                    pb.normal_strength
                        .si(&f("normal_strength"), Dimension::Pressure)?,
                )?,
                shear_strength_pa: positive(
                    &f("shear_strength"),
                    pb.shear_strength
                        .si(&f("shear_strength"), Dimension::Pressure)?,
                )?,
                strength_sd_fraction: in_unit_interval(
                    &f("strength_sd_fraction"),
                    pb.strength_sd_fraction,
                )?,
            })
        }
    };
    Ok(MaterialSpec {
        name: name.to_string(),
        kn: positive(&field("kn"), m.kn)?,
        ks: m.kn / positive(&field("kn_over_ks"), m.kn_over_ks)?,
        friction: non_negative(&field("friction"), m.friction)?,
        density: positive(&field("density"), m.density)?,
        parallel_bond,
    })
}

fn in_unit_interval(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(Error::parameter(name, format!("{v} must lie in [0, 1]")))
    }
}
