//! Hertz-Mindlin contact (source study eq. 11-12, in the E*, R*, G* form of Chung & Ooi 2011):
//! F^n = 4/3 E* sqrt(R*) U^{3/2}, tangent shear stiffness k^s = 8 G* sqrt(R* U).
//! For two equal balls this is exactly PFC's eq. 11-12. A wall without a shear modulus is
//! rigid. The normal spring carries no tension, so contact bonds are not available.

use super::ContactLaw;
use crate::dem::material::{Material, Surface};
use crate::error::{Error, Result};

/// The Hertz-Mindlin (no-slip Mindlin tangent stiffness) law.
#[derive(Debug, Clone, Copy, Default)]
pub struct HertzMindlin;

/// Pair properties of the Hertz-Mindlin law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzPair {
    /// Effective Young's modulus E* in Pa.
    pub e_star: f64,
    /// Effective shear modulus G* in Pa.
    pub g_star: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Normal dashpot critical-damping ratio (on the tangent normal stiffness).
    pub damping: f64,
}

/// (1 - nu^2)/E and (2 - nu)/G of one side; zero for a rigid side.
fn compliances(s: &Surface) -> (f64, f64) {
    match (s.shear_modulus, s.poisson) {
        (Some(g), Some(nu)) if g > 0.0 => {
            let e = 2.0 * g * (1.0 + nu);
            ((1.0 - nu * nu) / e, (2.0 - nu) / g)
        }
        _ => (0.0, 0.0),
    }
}

impl ContactLaw for HertzMindlin {
    type Pair = HertzPair;
    const NAME: &'static str = "hertz";
    const NEEDS_RADIUS: bool = true;
    const TENSION: bool = false;

    fn check_material(m: &Material) -> Result<()> {
        if m.shear_modulus.is_none() || m.poisson.is_none() {
            return Err(Error::parameter(
                format!("materials.{}", m.name),
                "the hertz law needs shear_modulus and poisson",
            ));
        }
        Ok(())
    }

    fn pair(a: &Surface, b: &Surface) -> HertzPair {
        let (ea, ga) = compliances(a);
        let (eb, gb) = compliances(b);
        HertzPair {
            e_star: 1.0 / (ea + eb),
            g_star: 1.0 / (ga + gb),
            friction: a.friction.min(b.friction),
            damping: a.normal_damping.max(b.normal_damping),
        }
    }

    fn friction(p: &HertzPair) -> f64 {
        p.friction
    }

    fn damping_ratio(p: &HertzPair) -> f64 {
        p.damping
    }

    #[inline]
    fn normal(p: &HertzPair, u: f64, r_eff: f64) -> (f64, f64) {
        if u <= 0.0 {
            return (0.0, 0.0);
        }
        let root = (r_eff * u).sqrt();
        (4.0 / 3.0 * p.e_star * root * u, 2.0 * p.e_star * root)
    }

    #[inline]
    fn shear_stiffness(p: &HertzPair, u: f64, r_eff: f64) -> f64 {
        8.0 * p.g_star * (r_eff * u.max(0.0)).sqrt()
    }

    #[inline]
    fn normal_energy(p: &HertzPair, f: f64, r_eff: f64) -> f64 {
        if f <= 0.0 {
            return 0.0;
        }
        // F = K U^{3/2} with K = 4/3 E* sqrt(R*); energy = 2/5 F U.
        let k = 4.0 / 3.0 * p.e_star * r_eff.sqrt();
        0.4 * f * (f / k).powf(2.0 / 3.0)
    }
}
