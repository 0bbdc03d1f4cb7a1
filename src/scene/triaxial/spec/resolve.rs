//! Validation of a [`TriaxialFile`] into a [`TriaxialSpec`]: every quantity to SI, every
//! error naming its field.

use super::{
    Law, Layer, MaterialFile, MaterialSpec, NumericsFile, ParallelBondSpec, TriaxialFile,
    TriaxialSpec, mean_sphere_volume,
};
use crate::dem::Material;
use crate::error::{Error, Result};
use crate::units::{Dimension, require_non_negative as non_negative, require_positive as positive};

/// The specimen's size (m), radius range (m) and particle count.
struct Geometry {
    diameter: f64,
    height: f64,
    r_min: f64,
    r_max: f64,
    particles: usize,
}

/// The particle count that fills `volume` (m^3) at `porosity` with radii (m) uniform in
/// [r_min, r_max].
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
        let law = Law::parse(&self.law)?;
        let s = &self.specimen;
        let Geometry {
            diameter,
            height,
            r_min,
            r_max,
            particles,
        } = self.geometry()?;
        let names: Vec<String> = self.materials.keys().cloned().collect();
        let materials = self
            .materials
            .iter()
            .map(|(name, m)| resolve_material(name, m, law))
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
        let (interface_friction, interface_roughness_m) = self.interface(&materials)?;
        let l = &self.loading;
        let confining_pa = non_negative(
            "loading.confining",
            l.confining.si("loading.confining", Dimension::Pressure)?,
        )?;
        let n = &self.numerics;
        check_numerics(n)?;
        if self.output.curve_every == 0 {
            return Err(Error::parameter("output.curve_every", "must be at least 1"));
        }
        let spec = TriaxialSpec {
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
            platen_friction: match self.walls.platen_friction {
                Some(f) => non_negative("walls.platen_friction", f)?,
                None => self.walls.friction,
            },
            confining_pa,
            lateral: l.lateral,
            law,
            strain_rate: positive("loading.strain_rate", l.strain_rate)?,
            axial_strain_limit: in_unit_interval(
                "loading.axial_strain_limit",
                l.axial_strain_limit,
            )?,
            post_peak_drop: l
                .post_peak_drop
                .map(|d| in_unit_interval("loading.post_peak_drop", d))
                .transpose()?,
            post_peak_strain: in_unit_interval("loading.post_peak_strain", l.post_peak_strain)?,
            adaptive_rate: l.adaptive_rate.validated("loading.adaptive_rate")?,
            numerics: n.clone(),
            output: self.output.clone(),
            analysis: self.analysis.resolve(&|key| format!("analysis.{key}"))?,
        };
        super::reach::check(&spec)?;
        Ok(spec)
    }

    /// The specimen's size, radius range and particle count.
    fn geometry(&self) -> Result<Geometry> {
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
        Ok(Geometry {
            diameter,
            height,
            r_min,
            r_max,
            particles,
        })
    }

    /// The interface friction and roughness (amplitude, wavelength).
    fn interface(&self, materials: &[MaterialSpec]) -> Result<(f64, Option<(f64, f64)>)> {
        let interface_friction = match self.interface.friction {
            Some(f) => non_negative("interface.friction", f)?,
            None => materials
                .iter()
                .map(|m| m.material.friction)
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
        Ok((interface_friction, interface_roughness_m))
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

/// Checks the numerical settings' ranges.
fn check_numerics(n: &NumericsFile) -> Result<()> {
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
    Ok(())
}

/// The material `name` for `law`: the linear law needs `kn` and `kn_over_ks`, the
/// Hertz-Mindlin law `shear_modulus` and `poisson`.
fn resolve_material(name: &str, m: &MaterialFile, law: Law) -> Result<MaterialSpec> {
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
    let (kn, ks) = match law {
        Law::Linear => (
            positive(&field("kn"), m.kn)?,
            m.kn / positive(&field("kn_over_ks"), m.kn_over_ks)?,
        ),
        Law::Hertz => {
            let kn = non_negative(&field("kn"), m.kn)?;
            let ratio = non_negative(&field("kn_over_ks"), m.kn_over_ks)?;
            (kn, if ratio > 0.0 { kn / ratio } else { 0.0 })
        }
    };
    let hertz = |f: &str, v: Option<f64>| match (law, v) {
        (Law::Hertz, None) => Err(Error::parameter(field(f), "required by the hertz law")),
        _ => Ok(v),
    };
    Ok(MaterialSpec {
        material: Material {
            name: name.to_string(),
            kn,
            ks,
            friction: non_negative(&field("friction"), m.friction)?,
            density: positive(&field("density"), m.density)?,
            shear_modulus: hertz("shear_modulus", m.shear_modulus)?,
            poisson: hertz("poisson", m.poisson)?,
            normal_damping: 0.0,
        },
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
