//! The interface between the calibration loop and whatever simulates a triaxial test.

use crate::analysis::result::Curve;
use crate::error::Result;
use crate::scene::triaxial::spec::TriaxialSpec;

/// One simulated triaxial test's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelRun {
    /// The reduced stress-strain curve, ready for [`crate::analysis::analyze_curves`].
    pub curve: Curve,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

/// A triaxial test simulator: the DEM scene runner, or a test double.
/// Must be deterministic: the same spec, confining pressure and seed give the same curve.
pub trait TriaxialModel: Sync {
    /// One simulated triaxial test: the curve (reduced, ready for analysis) at this confining
    /// pressure (Pa) and packing seed.
    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> Result<ModelRun>;
}
