//! The `triaxial` scene kind: specimen genesis, platens, servo wall or membrane, layered samples,
//! and the measurements that make a simulated test a [`crate::record::Record`].
//!
//! [`run_triaxial`] is the whole test on a resolved [`TriaxialSpec`]: genesis (or the packing
//! file, or the packing already generated in this process for the same genesis input, see
//! [`genesis::generate_cached`]) -> assembly (materials per layer, walls, bonds) ->
//! isotropic consolidation -> shearing -> the lab analysis of the simulated curve
//! ([`crate::analysis::reduce::reduce`] and [`crate::analysis::properties::test_properties`]
//! by the spec's profile, by default what `triax analyze curve.csv` does). [`run_file`] adds the
//! scene file and the outputs (`curve.csv`, `summary.json`, `monitor.csv`, `packing.txt`,
//! `vtk/`).

pub mod assemble;
pub mod boundary;
pub mod fidelity;
pub mod genesis;
pub mod layers;
pub mod measure;
pub mod output;
pub mod protocol;
pub mod spec;

#[cfg(test)]
pub(crate) mod tests;

use crate::analysis::properties::test_properties;
use crate::analysis::reduce::reduce;
use crate::analysis::result::{Curve, Modulus, Peak, Poisson, TestResult};
use crate::error::{Error, Result};
use crate::record::Record;
use genesis::{GenesisInput, GenesisStats, Packing};
use serde::{Deserialize, Serialize};
use spec::{LateralBoundary, TriaxialFile, TriaxialSpec};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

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
    /// Axial strain rate, 1/s.
    pub strain_rate: f64,
    /// Genesis statistics.
    pub genesis: GenesisStats,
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

/// How [`run_file`] runs a scene.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunOptions {
    /// Draw a progress bar.
    pub progress: bool,
    /// Numerical settings overriding the scene's (a preset's, see [`fidelity`]).
    pub fidelity: Option<fidelity::Fidelity>,
    /// Rerun at half the strain rate and report the peak change ([`RateCheck`]).
    pub check_rate: bool,
}

/// What [`run_triaxial`] returns: the simulated record and its summary.
#[derive(Debug, Clone)]
pub struct TriaxialOutcome {
    /// The canonical record of the shear stage.
    pub record: Record,
    /// The summary (`summary.json`).
    pub summary: TriaxialSummary,
    /// The record reduced by the spec's analysis profile.
    pub curve: Curve,
    /// The curve's properties by the same profile.
    pub properties: TestResult,
    /// The packing the test started from (after genesis or import).
    pub packing: Arc<Packing>,
    /// Monitors of the shear stage (`monitor.csv`).
    pub run: protocol::Run,
}

/// The genesis input of a spec: geometry, radii, count, seed and the genesis numerics only.
pub fn genesis_input(spec: &TriaxialSpec) -> GenesisInput {
    GenesisInput {
        diameter_m: spec.diameter_m,
        height_m: spec.height_m,
        radius_range_m: spec.radius_range_m,
        particles: spec.particles,
        seed: spec.seed,
        kn: spec.numerics.genesis_kn,
        stress_pa: spec.numerics.genesis_stress_pa,
    }
}

/// Runs the whole test (see the module doc); `progress` draws a progress bar.
pub fn run_triaxial(spec: &TriaxialSpec, progress: bool) -> Result<TriaxialOutcome> {
    run_with_snapshots(spec, progress, &mut |_, _, _| Ok(()))
}

/// Runs in a pool of `numerics.threads` workers when given (results do not depend on it).
fn run_with_snapshots(
    spec: &TriaxialSpec,
    progress: bool,
    snapshot: &mut protocol::Snapshot,
) -> Result<TriaxialOutcome> {
    match spec.numerics.threads {
        0 => run_here(spec, progress, snapshot),
        n => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Error::parameter("numerics.threads", e.to_string()))?
            .install(|| run_here(spec, progress, snapshot)),
    }
}

fn run_here(
    spec: &TriaxialSpec,
    progress: bool,
    snapshot: &mut protocol::Snapshot,
) -> Result<TriaxialOutcome> {
    let start = std::time::Instant::now();
    let (packing, genesis) = match &spec.packing {
        Some(file) => {
            let packing = output::read_packing(Path::new(file))?;
            assemble::check_packing(spec, &packing, file)?;
            let stats = GenesisStats {
                porosity: f64::NAN,
                stress_pa: 0.0,
                floaters: 0,
                steps: 0,
                wall_time_s: 0.0,
            };
            (Arc::new(packing), stats)
        }
        None => {
            let generated = genesis::generate_cached(&genesis_input(spec))?;
            (Arc::new(generated.0.clone()), generated.1)
        }
    };
    let genesis = GenesisStats {
        porosity: if genesis.porosity.is_finite() {
            genesis.porosity
        } else {
            packing_porosity(spec, &packing)
        },
        ..genesis
    };
    let assembly = assemble::assemble(spec, &packing)?;
    let bonds_installed = assembly.bonds_installed;
    let (run, world) = protocol::run(spec, assembly, progress, snapshot)?;
    let source = format!(
        "triaxial simulation ({} boundary, confining {:e} Pa, seed {})",
        match spec.lateral {
            LateralBoundary::Servo => "servo",
            LateralBoundary::Membrane => "membrane",
        },
        spec.confining_pa,
        spec.seed
    );
    let record = output::record(spec, &run, &source);
    let curve = reduce(&record, &spec.analysis.reduce)?;
    let props = test_properties(&curve, &spec.analysis.properties)?;
    let peak_sample = run
        .samples
        .iter()
        .min_by(|a, b| {
            (a.axial_strain - props.peak.axial_strain)
                .abs()
                .total_cmp(&(b.axial_strain - props.peak.axial_strain).abs())
        })
        .copied();
    let mut by_material = BTreeMap::new();
    for &m in &world.particles.material {
        *by_material
            .entry(spec.materials[m as usize].name.clone())
            .or_insert(0) += 1;
    }
    let count = |k: crate::dem::CrackKind| world.cracks.iter().filter(|c| c.kind == k).count();
    let n_samples = run.samples.len().max(1) as f64;
    let inertial_number_max = run
        .samples
        .iter()
        .map(|s| s.inertial_number)
        .fold(0.0, f64::max);
    let mut warnings = props.warnings.clone();
    warnings.extend(run.warnings.iter().cloned());
    warnings.extend(measure::quasi_static_warning(inertial_number_max));
    let summary = TriaxialSummary {
        kind: "triaxial".into(),
        lateral: spec.lateral,
        particles: world.particles.len(),
        particles_by_material: by_material,
        steps: run.consolidation_steps + run.shear_steps,
        consolidation_steps: run.consolidation_steps,
        wall_time_s: start.elapsed().as_secs_f64(),
        timestep_s: world.timestep(),
        strain_rate: spec.strain_rate,
        genesis,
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
            tensile: count(crate::dem::CrackKind::Tensile),
            shear: count(crate::dem::CrackKind::Shear),
            during_consolidation: run.consolidation_cracks,
        },
        bonds: BondSummary {
            installed: bonds_installed,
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
    };
    Ok(TriaxialOutcome {
        record,
        summary,
        curve,
        properties: props,
        packing,
        run,
    })
}

fn packing_porosity(spec: &TriaxialSpec, packing: &Packing) -> f64 {
    let solid: f64 = packing
        .radii
        .iter()
        .map(|&r| crate::dem::math::sphere_volume(r))
        .sum();
    1.0 - solid / (std::f64::consts::PI * spec.diameter_m.powi(2) / 4.0 * spec.height_m)
}

/// Parses and resolves a triaxial scene file; a relative `specimen.packing` path is taken
/// next to the scene file.
pub fn read_scene(path: &Path, text: &str) -> Result<TriaxialSpec> {
    let file: TriaxialFile =
        toml::from_str(text).map_err(|e| super::toml_error::convert(path, text, &e))?;
    let mut spec = file.resolve()?;
    if let Some(p) = &spec.packing {
        let dir = path.parent().unwrap_or(Path::new("."));
        spec.packing = Some(dir.join(p).to_string_lossy().into_owned());
    }
    Ok(spec)
}

/// Reruns `spec` at half its strain rate (genesis is reused) and compares the peak deviator
/// with `summary`'s; warns in `summary.warnings` when it changes by more than
/// [`RATE_CHECK_TOLERANCE`].
pub fn check_rate(spec: &TriaxialSpec, summary: &mut TriaxialSummary) -> Result<()> {
    let mut half = spec.clone();
    half.strain_rate = 0.5 * spec.strain_rate;
    let rerun = run_with_snapshots(&half, false, &mut |_, _, _| Ok(()))?.summary;
    let peak = summary.peak.deviator_stress_pa;
    let half_peak = rerun.peak.deviator_stress_pa;
    let peak_change = if peak != 0.0 {
        (half_peak - peak) / peak
    } else {
        0.0
    };
    if peak_change.abs() > RATE_CHECK_TOLERANCE {
        summary.warnings.push(format!(
            "rate-dependent: halving the strain rate to {}/s changes the peak deviator by {:+.2} % (more than {} %)",
            half.strain_rate,
            100.0 * peak_change,
            100.0 * RATE_CHECK_TOLERANCE
        ));
    }
    summary.rate_check = Some(RateCheck {
        half_strain_rate: half.strain_rate,
        half_rate_peak_deviator_pa: half_peak,
        peak_change,
        wall_time_s: rerun.wall_time_s,
    });
    Ok(())
}

/// Runs the scene in `path` (its text already read) with `options` and writes into `out`
/// (created): `curve.csv` (canonical channels, what `triax analyze` reads), `summary.json`,
/// `monitor.csv`, `packing.txt` and, with `output.vtk_every`, `vtk/step_NNNNNNNN.vtk`.
pub fn run_file(
    path: &Path,
    text: &str,
    out: &Path,
    options: &RunOptions,
) -> Result<TriaxialSummary> {
    let scene = read_scene(path, text)?;
    let spec = match &options.fidelity {
        Some(f) => f.apply(&scene)?,
        None => scene,
    };
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let vtk_dir = out.join("vtk");
    if spec.output.vtk_every > 0 {
        std::fs::create_dir_all(&vtk_dir).map_err(|e| Error::io(&vtk_dir, e))?;
    }
    let every = spec.output.vtk_every;
    let mut snapshot = |world: &crate::dem::World<crate::dem::Linear>,
                        step: u64,
                        start: &[crate::dem::Vec3]|
     -> Result<()> {
        if every == 0 {
            return Ok(());
        }
        output::write(
            &vtk_dir.join(format!("step_{step:08}.vtk")),
            &output::vtk(world, start),
        )
    };
    let mut outcome = run_with_snapshots(&spec, options.progress, &mut snapshot)?;
    if options.check_rate {
        check_rate(&spec, &mut outcome.summary)?;
    }
    output::write(&out.join("curve.csv"), &outcome.record.to_canonical_csv())?;
    output::write(&out.join("monitor.csv"), &output::monitor_csv(&outcome.run))?;
    output::write(
        &out.join("packing.txt"),
        &output::packing_text(&outcome.packing),
    )?;
    let json = serde_json::to_string_pretty(&outcome.summary)
        .map_err(|e| Error::analysis("summary.json", e.to_string()))?;
    output::write(&out.join("summary.json"), &(json + "\n"))?;
    Ok(outcome.summary)
}
