//! The material of a scene's particles, resolved to SI: one type for free and triaxial
//! scenes (each reads it from its own `[materials.NAME]` table), turned into the engine's
//! [`Material`] and, for a bonded material, its parallel-bond parameters.

use crate::dem::{Material, ParallelBondParams};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// The contact law a scene names in its `law` key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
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

/// A resolved material, SI: the engine's ball material and, for a bonded material, its
/// parallel bond.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialSpec {
    /// The ball material (name, density, stiffnesses, friction, Hertz moduli, dashpot).
    pub material: Material,
    /// Parallel bond between touching particles of the material, when it is bonded.
    pub parallel_bond: Option<ParallelBondSpec>,
}

/// A resolved parallel bond, SI.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
