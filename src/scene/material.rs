//! The material of a scene's particles, resolved to SI: one type for free and triaxial
//! scenes (each reads it from its own `[materials.NAME]` table), turned into the engine's
//! [`Material`] and, for a bonded material, its parallel-bond parameters.

use crate::dem::{Material, ParallelBondParams};
use crate::error::{Error, Result};

/// The contact law a scene names in its `law` key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Law {
    /// `linear`: linear springs (PFC's linear contact model).
    #[default]
    Linear,
    /// `hertz`: Hertz-Mindlin, from shear modulus and Poisson's ratio.
    Hertz,
}

impl Law {
    /// The law called `name`.
    pub fn parse(name: &str) -> Result<Law> {
        match name {
            "linear" => Ok(Law::Linear),
            "hertz" => Ok(Law::Hertz),
            other => Err(Error::parameter(
                "law",
                format!("unknown law `{other}` (known: linear, hertz)"),
            )),
        }
    }
}

/// A resolved material, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialSpec {
    /// Material name.
    pub name: String,
    /// Ball normal stiffness, N/m (linear law).
    pub kn: f64,
    /// Ball shear stiffness, N/m (linear law).
    pub ks: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Shear modulus, Pa (Hertz-Mindlin law).
    pub shear_modulus: Option<f64>,
    /// Poisson's ratio (Hertz-Mindlin law).
    pub poisson: Option<f64>,
    /// Critical-damping ratio of the normal dashpot (0 = none).
    pub normal_damping: f64,
    /// Parallel bond between touching particles of the material, when it is bonded.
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

impl MaterialSpec {
    /// The engine's material.
    pub fn material(&self) -> Material {
        Material {
            name: self.name.clone(),
            density: self.density,
            kn: self.kn,
            ks: self.ks,
            friction: self.friction,
            shear_modulus: self.shear_modulus,
            poisson: self.poisson,
            normal_damping: self.normal_damping,
        }
    }
}

impl ParallelBondSpec {
    /// The engine's bond parameters (strength deviations in Pa).
    pub fn params(&self) -> ParallelBondParams {
        ParallelBondParams {
            kn: self.kn,
            ks: self.ks,
            radius_multiplier: self.radius_multiplier,
            tensile_strength: self.normal_strength_pa,
            shear_strength: self.shear_strength_pa,
            tensile_std: self.strength_sd_fraction * self.normal_strength_pa,
            shear_std: self.strength_sd_fraction * self.shear_strength_pa,
        }
    }
}
