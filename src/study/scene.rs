//! The run options of a triaxial scene as the studies use them: the caller's observer, a
//! packing cache the study owns, an optional fidelity override and the rate check.
//!
//! Local stand-in for `scene::triaxial::{RunOptions, PackingCache, run_triaxial}` with the
//! same shape; it forwards to the scene's runner (whose genesis cache is process-wide, so
//! the cache here holds nothing and the observer hears nothing from inside a run).

use crate::error::Result;
use crate::progress::Observer;
use crate::scene::triaxial::TriaxialOutcome;
use crate::scene::triaxial::fidelity::Fidelity;
use crate::scene::triaxial::spec::TriaxialSpec;

/// The packings generated for a study's runs, owned by the study.
#[derive(Debug, Default)]
pub struct PackingCache {
    _packings: (),
}

/// How a triaxial scene is run.
pub struct RunOptions<'a> {
    /// Reports the run's progress.
    pub observer: &'a dyn Observer,
    /// Reuses packings generated before for the same genesis input.
    pub packings: Option<&'a PackingCache>,
    /// Numerical settings overriding the spec's.
    pub fidelity: Option<Fidelity>,
    /// Rerun at half the strain rate and report the peak change.
    pub check_rate: bool,
}

/// Runs the whole test on `spec` with `options`.
pub fn run_triaxial(spec: &TriaxialSpec, options: &RunOptions) -> Result<TriaxialOutcome> {
    let spec = match &options.fidelity {
        Some(f) => f.apply(spec)?,
        None => spec.clone(),
    };
    let mut outcome = crate::scene::triaxial::run_triaxial(&spec, false)?;
    if options.check_rate {
        crate::scene::triaxial::check_rate(&spec, &mut outcome.summary)?;
    }
    Ok(outcome)
}
