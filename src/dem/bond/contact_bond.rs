//! The PFC 4.0 contact bond: no stiffness of its own, strengths in force units. While it
//! holds, the normal spring may carry tension and slip is disabled.

use super::CrackKind;

/// Strengths of one contact bond.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactBond {
    /// Normal (tensile) strength in N.
    pub normal_strength: f64,
    /// Shear strength in N.
    pub shear_strength: f64,
}

impl ContactBond {
    /// Failure check for normal force `fn_` (N, compression positive) and shear force
    /// magnitude `fs` (N): tensile if -fn >= normal strength, else shear if fs >= shear strength.
    #[inline]
    pub fn check(&self, fn_: f64, fs: f64) -> Option<CrackKind> {
        if -fn_ >= self.normal_strength {
            Some(CrackKind::Tensile)
        } else if fs >= self.shear_strength {
            Some(CrackKind::Shear)
        } else {
            None
        }
    }
}
