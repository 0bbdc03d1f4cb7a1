//! The interface between the calibration loop and whatever simulates a triaxial test.

use crate::analysis::result::{Curve, TestResult};
use crate::error::{Error, Result};
use crate::progress::Silent;
use crate::scene::triaxial::fidelity::Preset;
use crate::scene::triaxial::genesis::PackingCache;
use crate::scene::triaxial::spec::TriaxialSpec;
use crate::study::execute::prepare;
use crate::study::plan::Plan;
use crate::study::result::{RunOutcome, read_result};
use crate::study::slurm::{SlurmFile, run_slurm};
use std::path::PathBuf;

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

/// `spec` at the `fidelity` preset and the confining pressure `confining_pa`.
fn at_pressure(fidelity: Preset, spec: &TriaxialSpec, confining_pa: f64) -> Result<TriaxialSpec> {
    let mut spec = fidelity.apply(spec)?;
    spec.confining_pa = confining_pa;
    Ok(spec)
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
        let spec = at_pressure(self.fidelity, spec, confining_pa)?;
        let start = std::time::Instant::now();
        let outcome = crate::study::runner::run_test(&spec, seed, &self.packings)?;
        Ok(ModelRun {
            curve: outcome.curve,
            properties: outcome.properties,
            wall_time_s: start.elapsed().as_secs_f64(),
        })
    }
}

/// The DEM triaxial runner on a Slurm cluster: each run is a one-run study plan in its own
/// folder under `dir` (named by the run's content hash), submitted and waited for by the
/// study's Slurm backend; the result file it writes is the same as a local run's, so a run
/// log is shared with [`DemModel`]. Runs of one evaluation are in the queue together when the
/// calibration's pool has a worker per run.
#[derive(Debug)]
pub struct SlurmModel {
    /// The preset applied to every spec before it runs.
    pub fidelity: Preset,
    /// How runs are submitted.
    pub config: SlurmFile,
    /// The folder of the runs' plans and results (on a filesystem the nodes share).
    pub dir: PathBuf,
}

impl TriaxialModel for SlurmModel {
    fn name(&self) -> &'static str {
        "dem"
    }

    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> Result<ModelRun> {
        let plan = Plan::single(
            "calibration",
            at_pressure(self.fidelity, spec, confining_pa)?,
            seed,
        );
        let run = &plan.runs[0];
        let out = self.dir.join(&run.hash);
        prepare(&out, &plan, true)?;
        run_slurm(&plan, &self.config, &out, &Silent)?;
        let result = read_result(&out, run).ok_or_else(|| Error::Numerical {
            message: format!(
                "the Slurm run in {} left no result (see its slurm/ logs)",
                out.display()
            ),
        })?;
        match result.outcome {
            RunOutcome::Ok(m) => Ok(ModelRun {
                curve: m.curve,
                properties: m.properties,
                wall_time_s: m.wall_time_s + m.genesis_wall_time_s,
            }),
            RunOutcome::Failed { error } => Err(Error::Numerical { message: error }),
        }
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
