//! Materials (ball properties) and surfaces (what a contact law combines for a pair).

use crate::error::{Error, Result};

/// A ball material, PFC 4.0 style: ball stiffnesses in N/m combined in series at a contact.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Name used in scenes and error messages.
    pub name: String,
    /// Density in kg/m^3.
    pub density: f64,
    /// Ball normal stiffness `kn` in N/m (linear law).
    pub kn: f64,
    /// Ball shear stiffness `ks` in N/m (linear law).
    pub ks: f64,
    /// Friction coefficient (dimensionless); a pair uses the smaller of its two.
    pub friction: f64,
    /// Shear modulus in Pa (Hertz-Mindlin law only).
    pub shear_modulus: Option<f64>,
    /// Poisson's ratio (Hertz-Mindlin law only).
    pub poisson: Option<f64>,
    /// Critical-damping ratio of the optional normal dashpot (0 = off, the default).
    pub normal_damping: f64,
}

impl Material {
    /// A linear-law material with the given density (kg/m^3), stiffnesses (N/m) and friction.
    pub fn linear(name: &str, density: f64, kn: f64, ks: f64, friction: f64) -> Self {
        Material {
            name: name.to_string(),
            density,
            kn,
            ks,
            friction,
            shear_modulus: None,
            poisson: None,
            normal_damping: 0.0,
        }
    }

    /// A Hertz-Mindlin material from density (kg/m^3), shear modulus (Pa), Poisson's ratio and friction.
    pub fn hertz(
        name: &str,
        density: f64,
        shear_modulus: f64,
        poisson: f64,
        friction: f64,
    ) -> Self {
        Material {
            name: name.to_string(),
            density,
            kn: 0.0,
            ks: 0.0,
            friction,
            shear_modulus: Some(shear_modulus),
            poisson: Some(poisson),
            normal_damping: 0.0,
        }
    }

    /// Checks the values, naming the offending field as `materials.<name>.<field>`.
    pub fn validate(&self) -> Result<()> {
        let field = |f: &str| format!("materials.{}.{f}", self.name);
        positive(&field("density"), self.density)?;
        non_negative(&field("kn"), self.kn)?;
        non_negative(&field("ks"), self.ks)?;
        non_negative(&field("friction"), self.friction)?;
        non_negative(&field("normal_damping"), self.normal_damping)?;
        if self.normal_damping >= 1.0 {
            return Err(Error::parameter(
                field("normal_damping"),
                "must be below 1 (critical damping)",
            ));
        }
        if let Some(g) = self.shear_modulus {
            positive(&field("shear_modulus"), g)?;
        }
        if let Some(nu) = self.poisson
            && !(-1.0..0.5).contains(&nu)
        {
            return Err(Error::parameter(
                field("poisson"),
                format!("{nu} is outside [-1, 0.5)"),
            ));
        }
        Ok(())
    }

    /// The contact-relevant part of this material.
    pub fn surface(&self) -> Surface {
        Surface {
            kn: self.kn,
            ks: self.ks,
            friction: self.friction,
            shear_modulus: self.shear_modulus,
            poisson: self.poisson,
            normal_damping: self.normal_damping,
        }
    }
}

/// The contact properties of one side of a contact: a ball's material or a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Normal stiffness in N/m (linear law); 0 for a wall means rigid in the Hertz law.
    pub kn: f64,
    /// Shear stiffness in N/m (linear law).
    pub ks: f64,
    /// Friction coefficient (dimensionless).
    pub friction: f64,
    /// Shear modulus in Pa (Hertz); `None` on a wall means a rigid wall.
    pub shear_modulus: Option<f64>,
    /// Poisson's ratio (Hertz).
    pub poisson: Option<f64>,
    /// Critical-damping ratio of the normal dashpot; a pair uses the larger of its two.
    pub normal_damping: f64,
}

/// Fails unless `value` is finite and > 0 (the engine's use of [`crate::units::require_positive`]).
pub fn positive(name: &str, value: f64) -> Result<()> {
    crate::units::require_positive(name, value).map(|_| ())
}

/// Fails unless `value` is finite and >= 0 (see [`crate::units::require_non_negative`]).
pub fn non_negative(name: &str, value: f64) -> Result<()> {
    crate::units::require_non_negative(name, value).map(|_| ())
}

/// Springs in series: `a b / (a + b)`; 0 if both are 0.
#[inline]
pub fn series(a: f64, b: f64) -> f64 {
    if a + b > 0.0 { a * b / (a + b) } else { 0.0 }
}
