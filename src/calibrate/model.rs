//! The interface between the calibration loop and whatever simulates a triaxial test.

use crate::analysis::result::{Curve, TestResult};
use crate::error::Result;
use crate::scene::triaxial::fidelity::Preset;
use crate::scene::triaxial::genesis::PackingCache;
use crate::scene::triaxial::spec::TriaxialSpec;

/// One simulated triaxial test's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelRun {
    /// The stress-strain curve, reduced by the spec's analysis profile.
    pub curve: Curve,
    /// The curve's properties by the same profile.
    pub properties: TestResult,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

/// A triaxial test simulator: the DEM scene runner, or a test double.
/// Must be deterministic: the same spec, confining pressure and seed give the same curve.
pub trait TriaxialModel: Sync {
    /// A short name recorded with every logged run, so a log is never replayed into another model.
    fn name(&self) -> &'static str;

    /// One simulated triaxial test at this confining pressure (Pa) and packing seed: the
    /// curve and its properties, both by `spec.analysis` (the lab records' profile).
    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> Result<ModelRun>;
}

/// The DEM triaxial runner: one triaxial scene run per call on the spec with the fidelity
/// preset applied (genesis runs once per packing, kept in `packings`); the scene reduces and
/// measures the simulated record by the spec's profile, the code the lab records go through.
#[derive(Debug)]
pub struct DemModel {
    /// The preset applied to every spec before it runs.
    pub fidelity: Preset,
    /// The packings of this calibration's runs.
    pub packings: PackingCache,
}

impl TriaxialModel for DemModel {
    fn name(&self) -> &'static str {
        "dem"
    }

    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> Result<ModelRun> {
        let mut spec = self.fidelity.apply(spec)?;
        spec.confining_pa = confining_pa;
        let start = std::time::Instant::now();
        let outcome = crate::study::runner::run_test(&spec, seed, &self.packings)?;
        Ok(ModelRun {
            curve: outcome.curve,
            properties: outcome.properties,
            wall_time_s: start.elapsed().as_secs_f64(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::properties::test_properties;
    use crate::analysis::reduce::MembraneCorrection;

    #[test]
    fn the_dem_model_reduces_and_measures_by_the_specs_profile() {
        let text = crate::scene::triaxial::tests::TINY;
        let mut spec =
            crate::scene::triaxial::read_scene(std::path::Path::new("tiny.toml"), text).unwrap();
        let model = DemModel {
            fidelity: Preset::Fast,
            packings: PackingCache::default(),
        };
        let plain = model.run(&spec, spec.confining_pa, spec.seed).unwrap();
        spec.analysis.reduce.membrane = Some(MembraneCorrection::SeedEq15);
        let corrected = model.run(&spec, spec.confining_pa, spec.seed).unwrap();
        assert!(
            corrected
                .curve
                .corrections
                .iter()
                .any(|n| n.contains("membrane correction (source study eq. 15)"))
        );
        assert!(
            corrected.properties.peak.deviator_stress_pa < plain.properties.peak.deviator_stress_pa
        );
        // The properties are the curve's by the same profile, as the lab code gives them.
        let again = test_properties(&corrected.curve, &spec.analysis.properties).unwrap();
        assert_eq!(corrected.properties, again);
    }
}
