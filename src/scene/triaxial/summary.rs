//! `summary.json` of a triaxial run: what the run and the lab analysis of its curve found.

use super::genesis::GenesisStats;
use super::measure;
use super::protocol::{Run, Sample};
use super::rate::RateHistory;
use super::spec::{LateralBoundary, TriaxialSpec};
use crate::analysis::result::{Modulus, Peak, Poisson, TestResult};
use crate::dem::{ContactLaw, CrackKind, World};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The confinement achieved during shearing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConfiningSummary {
    /// Target confining stress, Pa.
    pub target_pa: f64,
    /// Mean confinement applied during shearing after 0.1 % axial strain, Pa.
    pub mean_applied_pa: f64,
    /// RMS of (applied - target) / target over the same window (`null` for a zero target).
    pub rms_relative_error: Option<f64>,
    /// Membrane only: the total membrane force over the lateral area at the end, Pa (the ring
    /// of thickness 2 r_max holds more than one layer of particles, so this exceeds P).
    pub membrane_effective_pa: Option<f64>,
}

/// Crack counts at the end of the test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrackSummary {
    /// Bonds broken in tension.
    pub tensile: usize,
    /// Bonds broken in shear.
    pub shear: usize,
    /// Of these, bonds broken during consolidation (before shearing).
    pub during_consolidation: usize,
}

/// The packing the test started from, as assembled (before consolidation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PackingSummary {
    /// Porosity in the specimen's cylinder (overlaps ignored).
    pub porosity: f64,
    /// Coordination number: ball-ball contacts (touching or overlapping) per ball, times two.
    pub coordination_number: f64,
    /// Parallel bonds installed per ball.
    pub bonds_per_ball: f64,
}

/// How the loading rate followed the specimen (`loading.adaptive_rate`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LoadingRateSummary {
    /// Axial strain rate at the peak sample, 1/s.
    pub rate_at_peak: f64,
    /// The factor that acted (1: constant rate) and where the rate changed.
    #[serde(flatten)]
    pub history: RateHistory,
}

/// The bonds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondSummary {
    /// Parallel bonds installed.
    pub installed: usize,
    /// Still intact at the end.
    pub intact: usize,
}

/// `summary.json` of a triaxial run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TriaxialSummary {
    /// Always `"triaxial"`.
    pub kind: String,
    /// Lateral boundary used.
    pub lateral: LateralBoundary,
    /// Number of particles.
    pub particles: usize,
    /// Particles per material.
    pub particles_by_material: BTreeMap<String, usize>,
    /// Steps of consolidation and shearing (genesis excluded, see `genesis.steps`).
    pub steps: u64,
    /// Consolidation steps.
    pub consolidation_steps: u64,
    /// Wall-clock time of the whole run (genesis included), s.
    pub wall_time_s: f64,
    /// Timestep at the end, s.
    pub timestep_s: f64,
    /// Axial strain rate, 1/s (the scene's; see `loading_rate` for an adaptive rate).
    pub strain_rate: f64,
    /// How the rate followed the specimen.
    #[serde(default)]
    pub loading_rate: LoadingRateSummary,
    /// Genesis statistics.
    pub genesis: GenesisStats,
    /// The packing as assembled: porosity, coordination and bonds per ball.
    pub packing: PackingSummary,
    /// Peak of the simulated curve from the lab analysis.
    pub peak: Peak,
    /// Confinement.
    pub confining: ConfiningSummary,
    /// Young's modulus by each lab method (`analysis::properties`).
    pub youngs_modulus: Vec<Modulus>,
    /// Poisson's ratio by each lab method.
    pub poisson_ratio: Vec<Poisson>,
    /// Cracks.
    pub cracks: CrackSummary,
    /// Parallel bonds.
    pub bonds: BondSummary,
    /// Inertial number at the peak (quasi-static below about 1e-3).
    pub inertial_number: f64,
    /// Largest inertial number over the shear stage.
    pub inertial_number_max: f64,
    /// Mean unbalanced-force ratio over the shear stage.
    pub unbalanced_force_ratio: f64,
    /// The rate-halving check (`triax simulate --check-rate`), when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_check: Option<RateCheck>,
    /// Warnings: the lab analysis's, the quasi-static criterion's and the rate check's.
    pub warnings: Vec<String>,
}

/// The same test rerun at half the strain rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RateCheck {
    /// The halved strain rate, 1/s.
    pub half_strain_rate: f64,
    /// Peak deviator stress at the halved rate, Pa.
    pub half_rate_peak_deviator_pa: f64,
    /// Relative change of the peak deviator, (half-rate peak - peak) / peak.
    pub peak_change: f64,
    /// Wall-clock time of the rerun, s.
    pub wall_time_s: f64,
}

/// Largest relative peak change on halving the rate that counts as rate-independent.
pub const RATE_CHECK_TOLERANCE: f64 = 0.01;

/// What the assembly installed: bonds and the contacts' coordination number.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Installed {
    /// Parallel bonds installed.
    pub bonds: usize,
    /// Ball-ball contacts per ball, times two.
    pub coordination_number: f64,
}

/// The summary of `run` on `spec`, ending in `world`, whose curve has the lab properties
/// `props` with its peak nearest to `peak_sample`; its wall time is 0 (the caller times the
/// run).
pub(crate) fn summarize<L: ContactLaw>(
    spec: &TriaxialSpec,
    run: &Run,
    world: &World<L>,
    props: &TestResult,
    peak_sample: Option<Sample>,
    genesis: GenesisStats,
    installed: Installed,
) -> TriaxialSummary {
    let mut by_material = BTreeMap::new();
    for &m in &world.particles.material {
        *by_material
            .entry(spec.materials[m as usize].material.name.clone())
            .or_insert(0) += 1;
    }
    let count = |k: CrackKind| world.cracks.iter().filter(|c| c.kind == k).count();
    let n_samples = run.samples.len().max(1) as f64;
    let inertial_number_max = run
        .samples
        .iter()
        .map(|s| s.inertial_number)
        .fold(0.0, f64::max);
    let mut warnings = props.warnings.clone();
    warnings.extend(run.warnings.iter().cloned());
    warnings.extend(measure::quasi_static_warning(inertial_number_max));
    let rate_at_peak = peak_sample.map_or(spec.strain_rate, |s| s.strain_rate);
    if rate_at_peak > spec.strain_rate * (1.0 + 1e-9) {
        // Fast again before the peak: a drop of `resume_drop` that was not the peak.
        let fast_again = run.rate_history.fast_again_at_strain.first();
        let rose_before_peak =
            peak_sample.is_some_and(|s| fast_again.is_some_and(|&e| e < s.axial_strain));
        let hint = if rose_before_peak {
            "the rate rose again after a drop that was not the peak: raise resume_drop"
        } else {
            "the onset came too late: lower onset_cracks or transition_strain"
        };
        warnings.push(format!(
            "loading.adaptive_rate: the peak came at {rate_at_peak:e}/s, above loading.strain_rate = {:e}/s ({hint})",
            spec.strain_rate
        ));
    }
    TriaxialSummary {
        kind: "triaxial".into(),
        lateral: spec.lateral,
        particles: world.particles.len(),
        particles_by_material: by_material,
        steps: run.consolidation_steps + run.shear_steps,
        consolidation_steps: run.consolidation_steps,
        wall_time_s: 0.0,
        timestep_s: world.timestep(),
        strain_rate: spec.strain_rate,
        loading_rate: LoadingRateSummary {
            rate_at_peak,
            history: run.rate_history.clone(),
        },
        genesis,
        packing: PackingSummary {
            porosity: genesis.porosity,
            coordination_number: installed.coordination_number,
            bonds_per_ball: installed.bonds as f64 / world.particles.len().max(1) as f64,
        },
        peak: props.peak.clone(),
        confining: ConfiningSummary {
            target_pa: spec.confining_pa,
            mean_applied_pa: run.mean_confining_pa,
            rms_relative_error: run.rms_relative_error,
            membrane_effective_pa: run.membrane_effective_pa,
        },
        youngs_modulus: props.youngs_modulus.clone(),
        poisson_ratio: props.poisson_ratio.clone(),
        cracks: CrackSummary {
            tensile: count(CrackKind::Tensile),
            shear: count(CrackKind::Shear),
            during_consolidation: run.consolidation_cracks,
        },
        bonds: BondSummary {
            installed: installed.bonds,
            intact: world.bonds.iter().filter(|b| b.intact).count(),
        },
        inertial_number: peak_sample.map_or(0.0, |s| s.inertial_number),
        inertial_number_max,
        unbalanced_force_ratio: run
            .samples
            .iter()
            .map(|s| s.unbalanced_ratio)
            .filter(|u| u.is_finite())
            .sum::<f64>()
            / n_samples,
        rate_check: None,
        warnings,
    }
}
