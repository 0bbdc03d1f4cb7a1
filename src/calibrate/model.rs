//! The interface between the calibration loop and whatever simulates a triaxial test.

use crate::analysis::result::Curve;
use crate::error::Result;
use crate::scene::triaxial::fidelity::Preset;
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
    /// A short name recorded with every logged run, so a log is never replayed into another model.
    fn name(&self) -> &'static str;

    /// One simulated triaxial test: the curve (reduced, ready for analysis) at this confining
    /// pressure (Pa) and packing seed.
    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> Result<ModelRun>;
}

/// The DEM triaxial runner: one [`crate::scene::triaxial::run_triaxial`] per call on the spec
/// with the fidelity preset applied (genesis is cached per geometry and seed, so it runs once
/// per packing), reduced by the lab pipeline's own [`crate::analysis::reduce::reduce`] so lab
/// and simulated curves share one code path.
#[derive(Debug)]
pub struct DemModel {
    /// The preset applied to every spec before it runs.
    pub fidelity: Preset,
    /// The packings of this calibration's runs.
    pub packings: crate::scene::triaxial::genesis::PackingCache,
}

impl TriaxialModel for DemModel {
    fn name(&self) -> &'static str {
        "dem"
    }

    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> Result<ModelRun> {
        let mut spec = self.fidelity.apply(spec)?;
        spec.confining_pa = confining_pa;
        spec.seed = seed;
        let start = std::time::Instant::now();
        let options = crate::scene::triaxial::RunOptions {
            packings: Some(&self.packings),
            ..Default::default()
        };
        // The calibration runs its tests side by side; each test takes one worker.
        let outcome = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .map_err(|e| crate::Error::parameter("threads", e.to_string()))?
            .install(|| crate::scene::triaxial::run_triaxial(&spec, &options))?;
        let curve = crate::analysis::reduce::reduce(&outcome.record, &Default::default())?;
        Ok(ModelRun {
            curve,
            wall_time_s: start.elapsed().as_secs_f64(),
        })
    }
}
