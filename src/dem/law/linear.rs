//! Linear contact (PFC 4.0, eq. 7-10): ball stiffnesses in series, total-form normal force,
//! incremental shear force with a constant tangent stiffness.

use super::ContactLaw;
use crate::dem::material::{Surface, series};

/// The linear law (springs in series).
#[derive(Debug, Clone, Copy, Default)]
pub struct Linear;

/// Pair properties of the linear law.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinearPair {
    /// Contact normal stiffness K^n in N/m.
    pub kn: f64,
    /// Contact shear stiffness k^s in N/m.
    pub ks: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Normal dashpot critical-damping ratio.
    pub damping: f64,
}

impl ContactLaw for Linear {
    type Pair = LinearPair;
    const NAME: &'static str = "linear";
    const NEEDS_RADIUS: bool = false;
    const TENSION: bool = true;

    /// A linear-law wall without stiffness would let balls pass straight through it.
    fn check_wall_stiffness(field: &str, kn: f64) -> crate::error::Result<()> {
        crate::dem::material::positive(field, kn)
    }

    fn pair(a: &Surface, b: &Surface) -> LinearPair {
        LinearPair {
            kn: series(a.kn, b.kn),
            ks: series(a.ks, b.ks),
            friction: a.friction.min(b.friction),
            damping: a.normal_damping.max(b.normal_damping),
        }
    }

    fn friction(p: &LinearPair) -> f64 {
        p.friction
    }

    fn damping_ratio(p: &LinearPair) -> f64 {
        p.damping
    }

    #[inline]
    fn normal(p: &LinearPair, u: f64, _r_eff: f64) -> (f64, f64) {
        (p.kn * u, p.kn)
    }

    #[inline]
    fn shear_stiffness(p: &LinearPair, _u: f64, _r_eff: f64) -> f64 {
        p.ks
    }

    #[inline(always)]
    fn plain_linear(p: &LinearPair) -> Option<LinearPair> {
        (p.damping <= 0.0).then_some(*p)
    }

    #[inline]
    fn normal_energy(p: &LinearPair, f: f64, _r_eff: f64) -> f64 {
        if p.kn > 0.0 { 0.5 * f * f / p.kn } else { 0.0 }
    }
}
