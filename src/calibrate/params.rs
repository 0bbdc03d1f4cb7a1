//! The parameter space: named micro-properties (`MATERIAL.FIELD`, e.g.
//! `hydrostone.parallel_bond.normal_strength`), their bounds and scales, and how a set of
//! values is written into a triaxial scene file.

use crate::error::{Error, Result};
use crate::scene::triaxial::spec::{MaterialFile, TriaxialFile};
use crate::units::{QuantityValue, Unit};
use serde::{Deserialize, Serialize};

/// Strengths are written in MPa, the unit the scene files use.
fn mpa() -> Unit {
    Unit::parse("MPa").expect("MPa is in the unit table")
}

/// How the optimisers move a parameter between its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Steps are equal in the value.
    #[default]
    Linear,
    /// Steps are equal in the logarithm (positive bounds only).
    Log,
}

/// What a micro-property controls, by the scaling relations of the linear + parallel-bond
/// model (reference dem.md 3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A bond strength (Pa): peaks are homogeneous of degree one in the strengths and sigma3.
    Strength,
    /// A stiffness (ball `kn` N/m, bond `kn` N/m^3): E is linear in them at fixed ratios.
    Stiffness,
    /// Everything else (ratios, friction, radius multiplier): sets the shape of the response.
    Shape,
}

/// The micro-property fields of a material that can be calibrated.
const FIELDS: [(&str, Role); 10] = [
    ("kn", Role::Stiffness),
    ("kn_over_ks", Role::Shape),
    ("friction", Role::Shape),
    ("density", Role::Shape),
    ("parallel_bond.kn", Role::Stiffness),
    ("parallel_bond.kn_over_ks", Role::Shape),
    ("parallel_bond.radius_multiplier", Role::Shape),
    ("parallel_bond.normal_strength", Role::Strength),
    ("parallel_bond.shear_strength", Role::Strength),
    ("parallel_bond.strength_sd_fraction", Role::Shape),
];

/// The pseudo-material naming the `[interface]` table (contacts between two materials of a
/// layered specimen): `interface.friction`.
pub const INTERFACE: &str = "interface";
/// The calibratable fields of `[interface]`.
const INTERFACE_FIELDS: [(&str, Role); 1] = [("friction", Role::Shape)];
/// The pseudo-material naming the `[walls]` table: `walls.platen_friction`, `walls.friction`.
pub const WALLS: &str = "walls";
/// The calibratable fields of `[walls]`.
const WALLS_FIELDS: [(&str, Role); 2] =
    [("friction", Role::Shape), ("platen_friction", Role::Shape)];

/// A parameter path split into its material and field, with the field's role.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamPath {
    /// The full name as written, e.g. `hydrostone.friction`.
    pub name: String,
    /// Material name (a key of `[materials]`).
    pub material: String,
    /// Field within the material, e.g. `parallel_bond.normal_strength`.
    pub field: String,
    /// What the field controls.
    pub role: Role,
}

impl ParamPath {
    /// Parses `MATERIAL.FIELD`; `context` is the config field path used in errors.
    pub fn parse(name: &str, context: &str) -> Result<ParamPath> {
        let (material, field) = name.split_once('.').ok_or_else(|| {
            Error::parameter(
                context,
                format!("`{name}` is not of the form MATERIAL.FIELD"),
            )
        })?;
        let fields: &[(&str, Role)] = match material {
            INTERFACE => &INTERFACE_FIELDS,
            WALLS => &WALLS_FIELDS,
            _ => &FIELDS,
        };
        let role = fields
            .iter()
            .find(|(f, _)| *f == field)
            .map(|(_, r)| *r)
            .ok_or_else(|| {
                let known: Vec<&str> = fields.iter().map(|(f, _)| *f).collect();
                Error::parameter(
                    context,
                    format!(
                        "unknown field `{field}`; calibratable: {}",
                        known.join(", ")
                    ),
                )
            })?;
        Ok(ParamPath {
            name: name.to_string(),
            material: material.to_string(),
            field: field.to_string(),
            role,
        })
    }

    /// The value of this parameter in a scene file, SI.
    pub fn get(&self, scene: &TriaxialFile) -> Result<f64> {
        self.check_not_shadowed(scene)?;
        if self.material == INTERFACE {
            // Unset, the interface friction is the smaller of the materials' (as the scene does).
            return Ok(scene.interface.friction.unwrap_or_else(|| {
                scene
                    .materials
                    .values()
                    .map(|m| m.friction)
                    .fold(f64::INFINITY, f64::min)
            }));
        }
        if self.material == WALLS {
            let walls = &scene.walls;
            return Ok(match self.field.as_str() {
                "friction" => walls.friction,
                _ => walls.platen_friction.unwrap_or(walls.friction),
            });
        }
        let m = self.material_of(scene)?;
        let pb = || {
            m.parallel_bond.as_ref().ok_or_else(|| {
                Error::parameter(
                    &self.name,
                    format!("material `{}` has no parallel_bond", self.material),
                )
            })
        };
        let strength = |q: &QuantityValue| q.si(&self.name, crate::units::Dimension::Pressure);
        Ok(match self.field.as_str() {
            "kn" => m.kn,
            "kn_over_ks" => m.kn_over_ks,
            "friction" => m.friction,
            "density" => m.density,
            "parallel_bond.kn" => pb()?.kn,
            "parallel_bond.kn_over_ks" => pb()?.kn_over_ks,
            "parallel_bond.radius_multiplier" => pb()?.radius_multiplier,
            "parallel_bond.normal_strength" => strength(&pb()?.normal_strength)?,
            "parallel_bond.shear_strength" => strength(&pb()?.shear_strength)?,
            "parallel_bond.strength_sd_fraction" => pb()?.strength_sd_fraction,
            other => unreachable!("field `{other}` was checked by ParamPath::parse"),
        })
    }

    /// Writes `value` (SI) into the scene file.
    pub fn set(&self, scene: &mut TriaxialFile, value: f64) -> Result<()> {
        self.check_not_shadowed(scene)?;
        if self.material == INTERFACE {
            scene.interface.friction = Some(value);
            return Ok(());
        }
        if self.material == WALLS {
            match self.field.as_str() {
                "friction" => scene.walls.friction = value,
                _ => scene.walls.platen_friction = Some(value),
            }
            return Ok(());
        }
        let name = self.name.clone();
        let material = self.material.clone();
        let m = scene.materials.get_mut(&material).ok_or_else(|| {
            Error::parameter(&name, format!("the scene has no material `{material}`"))
        })?;
        if self.field == "kn" {
            m.kn = value;
            return Ok(());
        }
        let slot = match self.field.as_str() {
            "kn_over_ks" => &mut m.kn_over_ks,
            "friction" => &mut m.friction,
            "density" => &mut m.density,
            _ => {
                let pb = m.parallel_bond.as_mut().ok_or_else(|| {
                    Error::parameter(&name, format!("material `{material}` has no parallel_bond"))
                })?;
                match self.field.as_str() {
                    "parallel_bond.kn" => &mut pb.kn,
                    "parallel_bond.kn_over_ks" => &mut pb.kn_over_ks,
                    "parallel_bond.radius_multiplier" => &mut pb.radius_multiplier,
                    "parallel_bond.strength_sd_fraction" => &mut pb.strength_sd_fraction,
                    "parallel_bond.normal_strength" => {
                        pb.normal_strength = QuantityValue::exact_in(value, mpa());
                        return Ok(());
                    }
                    "parallel_bond.shear_strength" => {
                        pb.shear_strength = QuantityValue::exact_in(value, mpa());
                        return Ok(());
                    }
                    other => unreachable!("field `{other}` was checked by ParamPath::parse"),
                }
            }
        };
        *slot = value;
        Ok(())
    }

    /// A material named as one of the scene's tables (`interface`, `walls`) cannot be
    /// addressed: the path names the table.
    fn check_not_shadowed(&self, scene: &TriaxialFile) -> Result<()> {
        let table = [INTERFACE, WALLS].contains(&self.material.as_str());
        if table && scene.materials.contains_key(&self.material) {
            return Err(Error::parameter(
                &self.name,
                format!(
                    "`{}.` names the scene's [{}] table, so the material `{}` cannot be calibrated: rename it",
                    self.material, self.material, self.material
                ),
            ));
        }
        Ok(())
    }

    fn material_of<'a>(&self, scene: &'a TriaxialFile) -> Result<&'a MaterialFile> {
        scene.materials.get(&self.material).ok_or_else(|| {
            let known: Vec<&str> = scene.materials.keys().map(String::as_str).collect();
            Error::parameter(
                &self.name,
                format!(
                    "the scene has no material `{}`; defined: {}",
                    self.material,
                    known.join(", ")
                ),
            )
        })
    }
}

/// One free parameter: its path, bounds (SI) and scale.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeParam {
    /// Which micro-property.
    pub path: ParamPath,
    /// Lower bound, SI.
    pub lower: f64,
    /// Upper bound, SI.
    pub upper: f64,
    /// Scale of the search.
    pub scale: Scale,
}

impl FreeParam {
    /// The value clamped into the bounds.
    pub fn clamp(&self, v: f64) -> f64 {
        v.clamp(self.lower, self.upper)
    }

    /// Whether `v` sits on a bound (relative tolerance 1e-9 of the range).
    pub fn at_bound(&self, v: f64) -> bool {
        let tol = 1e-9 * (self.upper - self.lower).abs().max(self.upper.abs());
        (v - self.lower).abs() <= tol || (v - self.upper).abs() <= tol
    }

    /// The value mapped to [0, 1] (in the log for [`Scale::Log`]).
    pub fn to_unit(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lower) / (self.upper - self.lower),
            Scale::Log => (v / self.lower).ln() / (self.upper / self.lower).ln(),
        }
    }

    /// The inverse of [`FreeParam::to_unit`]; `u` is clamped into [0, 1].
    pub fn from_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self.scale {
            Scale::Linear => self.lower + u * (self.upper - self.lower),
            Scale::Log => self.lower * (self.upper / self.lower).powf(u),
        }
    }
}

/// The free parameters over a template scene.
#[derive(Debug, Clone)]
pub struct ParamSpace {
    /// The template scene (fixed values already applied).
    pub template: TriaxialFile,
    /// The free parameters, in config order.
    pub free: Vec<FreeParam>,
}

impl ParamSpace {
    /// The template's values of the free parameters, clamped into their bounds.
    pub fn initial(&self) -> Result<Vec<f64>> {
        self.free
            .iter()
            .map(|p| Ok(p.clamp(p.path.get(&self.template)?)))
            .collect()
    }

    /// The template with `values` (SI, one per free parameter) written in.
    pub fn scene(&self, values: &[f64]) -> Result<TriaxialFile> {
        let mut scene = self.template.clone();
        for (p, &v) in self.free.iter().zip(values) {
            p.path.set(&mut scene, v)?;
        }
        Ok(scene)
    }

    /// Names of the free parameters.
    pub fn names(&self) -> Vec<String> {
        self.free.iter().map(|p| p.path.name.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = include_str!("../../tests/fixtures/table_4_2_hydrostone.toml");

    #[test]
    fn every_field_reads_back_what_was_written() {
        let mut scene: TriaxialFile = toml::from_str(SCENE).unwrap();
        for (k, (field, _)) in FIELDS.iter().enumerate() {
            let path = ParamPath::parse(&format!("hydrostone.{field}"), "free").unwrap();
            let value = 0.1 + k as f64 * 0.01;
            path.set(&mut scene, value).unwrap();
            assert_eq!(path.get(&scene).unwrap(), value, "{field}");
        }
        // The strengths went in as SI numbers and resolve to the same Pa (unconfined: springs
        // of 0.1 N/m carry no confinement, which validation refuses).
        scene.loading.confining = 0.0.into();
        let spec = scene.resolve().unwrap();
        let pb = spec.materials[0].parallel_bond.as_ref().unwrap();
        assert_eq!(pb.normal_strength_pa, 0.1 + 7.0 * 0.01);
    }

    #[test]
    fn strength_with_a_unit_reads_in_pa_and_roles_follow_the_field() {
        let scene: TriaxialFile = toml::from_str(SCENE).unwrap();
        let p = ParamPath::parse("hydrostone.parallel_bond.normal_strength", "free").unwrap();
        assert_eq!(p.get(&scene).unwrap(), 40e6);
        assert_eq!(p.role, Role::Strength);
        assert_eq!(
            ParamPath::parse("hydrostone.kn", "f").unwrap().role,
            Role::Stiffness
        );
        assert_eq!(
            ParamPath::parse("hydrostone.friction", "f").unwrap().role,
            Role::Shape
        );
    }

    #[test]
    fn bad_paths_name_the_context() {
        let err = ParamPath::parse("hydrostone", "free.\"hydrostone\"")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("free.\"hydrostone\"") && err.contains("MATERIAL.FIELD"),
            "{err}"
        );
        let err = ParamPath::parse("hydrostone.colour", "fixed.x")
            .unwrap_err()
            .to_string();
        assert!(err.contains("fixed.x") && err.contains("colour"), "{err}");
        let scene: TriaxialFile = toml::from_str(SCENE).unwrap();
        let err = ParamPath::parse("granite.kn", "f")
            .unwrap()
            .get(&scene)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("granite") && err.contains("hydrostone"),
            "{err}"
        );
    }

    #[test]
    fn interface_friction_defaults_to_the_weaker_material_and_resolves() {
        let mut scene: TriaxialFile = toml::from_str(SCENE).unwrap();
        let p = ParamPath::parse("interface.friction", "free").unwrap();
        assert_eq!(p.role, Role::Shape);
        assert_eq!(
            p.get(&scene).unwrap(),
            0.56,
            "unset: the smaller material friction"
        );
        p.set(&mut scene, 0.3).unwrap();
        assert_eq!(p.get(&scene).unwrap(), 0.3);
        assert_eq!(scene.resolve().unwrap().interface_friction, 0.3);
        let err = ParamPath::parse("interface.kn", "free")
            .unwrap_err()
            .to_string();
        assert!(err.contains("kn") && err.contains("friction"), "{err}");
    }

    #[test]
    fn platen_friction_defaults_to_the_wall_friction_and_reaches_the_platens_only() {
        let mut scene: TriaxialFile = toml::from_str(SCENE).unwrap();
        scene.walls.friction = 0.1;
        let p = ParamPath::parse("walls.platen_friction", "free").unwrap();
        assert_eq!(p.role, Role::Shape);
        assert_eq!(p.get(&scene).unwrap(), 0.1, "unset: the wall friction");
        p.set(&mut scene, 0.25).unwrap();
        assert_eq!(p.get(&scene).unwrap(), 0.25);
        let spec = scene.resolve().unwrap();
        assert_eq!((spec.platen_friction, spec.wall_friction), (0.25, 0.1));
        let walls = ParamPath::parse("walls.friction", "free").unwrap();
        walls.set(&mut scene, 0.0).unwrap();
        assert_eq!(p.get(&scene).unwrap(), 0.25, "set platens keep their own");
        // A material called `walls` would be shadowed by the table: refused by name.
        let hydrostone = scene.materials["hydrostone"].clone();
        scene.materials.insert("walls".into(), hydrostone);
        let err = walls.get(&scene).unwrap_err().to_string();
        assert!(
            err.contains("walls.friction") && err.contains("rename"),
            "{err}"
        );
    }

    #[test]
    fn unit_coordinates_invert_on_both_scales() {
        for scale in [Scale::Linear, Scale::Log] {
            let p = FreeParam {
                path: ParamPath::parse("hydrostone.kn", "f").unwrap(),
                lower: 1e6,
                upper: 1e9,
                scale,
            };
            for v in [1e6, 3.3e7, 1e9] {
                let back = p.from_unit(p.to_unit(v));
                assert!((back / v - 1.0).abs() < 1e-12, "{scale:?} {v} -> {back}");
            }
            assert_eq!(p.from_unit(1.5), 1e9, "clamped into the bounds");
        }
        let log = FreeParam {
            path: ParamPath::parse("hydrostone.kn", "f").unwrap(),
            lower: 1e6,
            upper: 1e9,
            scale: Scale::Log,
        };
        // The geometric midpoint sits at u = 1/2 on the log scale.
        assert!((log.to_unit(10f64.powf(7.5)) - 0.5).abs() < 1e-12);
    }
}
