//! Analysis: reduction of records to stress-strain curves, per-test properties (peak,
//! residual, moduli, Poisson's ratio, brittleness) and failure envelopes over several tests.
//! Pure functions over [`crate::record::Record`]: lab and simulated curves share this code,
//! and one [`AnalysisProfile`] says how both are reduced and measured.

pub mod brittleness;
pub mod envelope;
mod loops;
pub mod membrane;
pub mod profile;
pub mod properties;
pub mod reduce;
pub mod regression;
pub mod result;
pub mod select;
pub mod stats;
mod zero;

pub use profile::AnalysisProfile;

use crate::Result;
use crate::record::Record;
use properties::PropertyOptions;
use rayon::prelude::*;
use result::{Analysis, Curve, FailurePoint, TestResult};

/// Reduces every record, derives its properties and fits the envelopes over all of them,
/// all by `profile`. Returns the reduced curves (input order) and the analysis.
pub fn analyze(records: &[Record], profile: &AnalysisProfile) -> Result<(Vec<Curve>, Analysis)> {
    let curves = records
        .par_iter()
        .map(|r| reduce::reduce(r, &profile.reduce))
        .collect::<Result<Vec<_>>>()?;
    let analysis = analyze_curves(&curves, &profile.properties)?;
    Ok((curves, analysis))
}

/// Properties of each curve and the envelopes over their peaks (see [`analyze_tests`]).
pub fn analyze_curves(curves: &[Curve], props: &PropertyOptions) -> Result<Analysis> {
    let tests = curves
        .par_iter()
        .map(|c| properties::test_properties(c, props))
        .collect::<Result<Vec<_>>>()?;
    Ok(analyze_tests(tests, props))
}

/// The envelopes over the peaks of tests whose properties are already derived (by `props`);
/// adds the envelope-based brittleness indices (sin(phi); Hucka-Das B1/B2 with the envelope
/// UCS for confined tests).
pub fn analyze_tests(mut tests: Vec<TestResult>, props: &PropertyOptions) -> Analysis {
    let points: Vec<FailurePoint> = tests
        .iter()
        .map(|t| FailurePoint {
            source: t.source.clone(),
            sigma3_pa: t.confining_pressure_pa,
            sigma1_pa: t.peak.sigma1_pa,
        })
        .collect();
    let envelope = envelope::fit_envelope(&points);
    let mc = envelope.mohr_coulomb.as_ref();
    for t in &mut tests {
        t.brittleness.push(brittleness::sin_phi(mc));
        let own_ucs = t
            .brittleness
            .iter()
            .any(|b| b.name == "hucka_das_b1" && b.value.is_some());
        if let (false, Some(mc), Some(_)) = (own_ucs, mc, props.tensile_strength_pa) {
            let fresh =
                brittleness::tensile_indices(Ok(mc.ucs_pa), &mc.method, props.tensile_strength_pa);
            for b in fresh {
                if let Some(slot) = t.brittleness.iter_mut().find(|x| x.name == b.name) {
                    *slot = b;
                }
            }
        }
    }
    Analysis {
        tests,
        envelope,
        units: "SI".into(),
    }
}
