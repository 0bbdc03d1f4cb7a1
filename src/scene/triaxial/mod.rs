//! The `triaxial` scene kind: specimen genesis, platens, servo wall or membrane, layered samples,
//! and the measurements that make a simulated test a [`crate::record::Record`].
//!
//! [`run_triaxial`] is the whole test on a resolved [`TriaxialSpec`]: genesis (or the packing
//! file, or the packing the caller's [`genesis::PackingCache`] already holds for the same
//! genesis input) -> assembly (materials per layer, walls, bonds) ->
//! isotropic consolidation -> shearing -> the lab analysis of the simulated curve
//! ([`crate::analysis::reduce::reduce`] and [`crate::analysis::properties::test_properties`]
//! by the spec's profile, by default what `triax analyze curve.csv` does). [`run_file`] adds the
//! scene file and the outputs (`curve.csv`, `summary.json`, `monitor.csv`, `packing.txt`,
//! `report/`, and with `output.vtk_every` `snapshots.pvd` and `vtk/`).

pub mod assemble;
pub mod boundary;
pub mod fidelity;
pub mod genesis;
pub mod layers;
pub mod measure;
pub mod output;
pub mod protocol;
pub mod rate;
pub mod spec;
mod summary;

#[cfg(test)]
pub(crate) mod tests;

pub use summary::{
    BondSummary, ConfiningSummary, CrackSummary, LoadingRateSummary, PackingSummary,
    RATE_CHECK_TOLERANCE, RateCheck, TriaxialSummary,
};

use crate::analysis::properties::test_properties;
use crate::analysis::reduce::reduce;
use crate::analysis::result::{Curve, TestResult};
use crate::dem::{ContactLaw, HertzMindlin, Linear};
use crate::error::{Error, Result};
use crate::progress::{Observer, Silent};
use crate::record::Record;
use crate::units::{StressUnits, sig4};
use genesis::{GenesisInput, GenesisStats, Packing, PackingCache};
use spec::{Law, TriaxialFile, TriaxialSpec};
use std::path::Path;
use std::sync::Arc;

/// How a triaxial run is carried out: who hears of its progress, which packings it may
/// share with other runs, a fidelity override and the rate check. It runs on the caller's
/// rayon pool (results do not depend on its size).
#[derive(Clone, Copy)]
pub struct RunOptions<'a> {
    /// Receives the progress of each stage as a task (`genesis` or `packing`,
    /// `consolidation`, `shearing`, those of the rate check's rerun prefixed `rate check`),
    /// or of a `free` scene's steps.
    pub observer: &'a dyn Observer,
    /// Packings to reuse and keep; without one, a cache for this run only (the rate check's
    /// rerun reuses its packing).
    pub packings: Option<&'a PackingCache>,
    /// Numerical settings overriding the scene's (a preset's, see [`fidelity`]).
    pub fidelity: Option<fidelity::Fidelity>,
    /// Rerun at half the strain rate and report the peak change ([`RateCheck`]).
    pub check_rate: bool,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            observer: &Silent,
            packings: None,
            fidelity: None,
            check_rate: false,
        }
    }
}

impl std::fmt::Debug for RunOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("packings", &self.packings.is_some())
            .field("fidelity", &self.fidelity)
            .field("check_rate", &self.check_rate)
            .finish_non_exhaustive()
    }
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
        threads: spec.numerics.world_threads(),
    }
}

/// Runs the whole test (see the module doc) with `options`: the fidelity override applied
/// first, the rate check last.
pub fn run_triaxial(spec: &TriaxialSpec, options: &RunOptions) -> Result<TriaxialOutcome> {
    run_with_snapshots(spec, options, &mut |_| Ok(()))
}

fn run_with_snapshots(
    spec: &TriaxialSpec,
    options: &RunOptions,
    snapshot: &mut protocol::Snapshot,
) -> Result<TriaxialOutcome> {
    let own = PackingCache::new();
    let packings = options.packings.unwrap_or(&own);
    let spec = match &options.fidelity {
        Some(f) => f.apply(spec)?,
        None => spec.clone(),
    };
    let mut outcome = run_law(&spec, options.observer, packings, snapshot)?;
    if options.check_rate {
        check_rate(&spec, packings, options.observer, &mut outcome.summary)?;
    }
    Ok(outcome)
}

/// [`run_here`] with the scene's contact law.
fn run_law(
    spec: &TriaxialSpec,
    observer: &dyn Observer,
    packings: &PackingCache,
    snapshot: &mut protocol::Snapshot,
) -> Result<TriaxialOutcome> {
    match spec.law {
        Law::Linear => run_here::<Linear>(spec, observer, packings, snapshot),
        Law::Hertz => run_here::<HertzMindlin>(spec, observer, packings, snapshot),
    }
}

fn run_here<L: ContactLaw>(
    spec: &TriaxialSpec,
    observer: &dyn Observer,
    packings: &PackingCache,
    snapshot: &mut protocol::Snapshot,
) -> Result<TriaxialOutcome> {
    let start = std::time::Instant::now();
    let phase = match spec.packing {
        Some(_) => "packing",
        None => "genesis",
    };
    observer.start(0, phase);
    let (packing, genesis) = starting_packing(spec, packings, observer)?;
    let assembly = assemble::assemble::<L>(spec, &packing)?;
    let installed = summary::Installed {
        bonds: assembly.bonds_installed,
        coordination_number: assembly.coordination_number,
    };
    observer.finish(&format!(
        "{} particles, porosity {}, {} bonds",
        packing.radii.len(),
        sig4(genesis.porosity),
        installed.bonds
    ));
    let (run, world) = protocol::run(spec, assembly, observer, snapshot)?;
    let source = output::source(spec);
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
    let summary = TriaxialSummary {
        wall_time_s: start.elapsed().as_secs_f64(),
        ..summary::summarize(spec, &run, &world, &props, peak_sample, genesis, installed)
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

/// The packing the test starts from: the scene's packing file, or genesis (through
/// `packings`, its progress reported to `observer`), with its statistics.
fn starting_packing(
    spec: &TriaxialSpec,
    packings: &PackingCache,
    observer: &dyn Observer,
) -> Result<(Arc<Packing>, GenesisStats)> {
    let (packing, genesis) = match &spec.packing {
        Some(file) => {
            let packing = crate::scene::packing::read(Path::new(file))?;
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
            let generated = packings.generate(&genesis_input(spec), observer)?;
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
    Ok((packing, genesis))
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
    let file: TriaxialFile = toml::from_str(text).map_err(|e| Error::toml(path, text, &e))?;
    let mut spec = file.resolve()?;
    if let Some(p) = &spec.packing {
        let dir = path.parent().unwrap_or(Path::new("."));
        spec.packing = Some(dir.join(p).to_string_lossy().into_owned());
    }
    Ok(spec)
}

/// An observer that passes everything on with each task's name prefixed.
struct Prefixed<'a> {
    inner: &'a dyn Observer,
    prefix: &'a str,
}

impl Observer for Prefixed<'_> {
    fn start(&self, total: u64, unit: &str) {
        self.inner.start(total, &format!("{}{unit}", self.prefix));
    }
    fn advance(&self, done: u64, status: &str) {
        self.inner.advance(done, status);
    }
    fn replayed(&self, done: u64) {
        self.inner.replayed(done);
    }
    fn finish(&self, note: &str) {
        self.inner.finish(note);
    }
}

/// Reruns `spec` at half its strain rate (genesis reused from `packings`, its stages
/// reported to `observer` as `rate check, ...`) and compares the peak deviator with
/// `summary`'s; warns in `summary.warnings` when it changes by more than
/// [`RATE_CHECK_TOLERANCE`].
fn check_rate(
    spec: &TriaxialSpec,
    packings: &PackingCache,
    observer: &dyn Observer,
    summary: &mut TriaxialSummary,
) -> Result<()> {
    let mut half = spec.clone();
    half.strain_rate = 0.5 * spec.strain_rate;
    let observer = Prefixed {
        inner: observer,
        prefix: "rate check, ",
    };
    let rerun = run_law(&half, &observer, packings, &mut |_| Ok(()))?.summary;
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

/// The folder of the figures of a run, inside its output folder.
pub const REPORT_DIR: &str = "report";

/// Runs the scene in `path` (its text already read) with `options` and writes into `out`
/// (created): `curve.csv` (canonical channels, what `triax analyze` reads), `summary.json`,
/// `monitor.csv`, `packing.txt`, the figures of `triax analyze --report` for the run's curve
/// in `report/`, and with `output.vtk_every` the snapshots (`snapshots.pvd`, `vtk/`; those of
/// an earlier run into `out` are removed first in any case).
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
    crate::scene::output::create_out_dir(out)?;
    output::Series::clear(out)?;
    let mut series = match spec.output.vtk_every {
        0 => None,
        _ => Some(output::Series::new(out)?),
    };
    let mut snapshot = |frame: &output::Frame| series.as_mut().map_or(Ok(()), |s| s.write(frame));
    let applied = RunOptions {
        fidelity: None,
        ..*options
    };
    let outcome = run_with_snapshots(&spec, &applied, &mut snapshot)?;
    if let Some(series) = series {
        series.finish()?;
    }
    output::write(&out.join("curve.csv"), &outcome.record.to_canonical_csv())?;
    output::write(&out.join("monitor.csv"), &output::monitor_csv(&outcome.run))?;
    output::write(
        &out.join("packing.txt"),
        &crate::scene::packing::text(&outcome.packing),
    )?;
    let json = serde_json::to_string_pretty(&outcome.summary)
        .map_err(|e| Error::analysis("summary.json", e.to_string()))?;
    output::write(&out.join("summary.json"), &(json + "\n"))?;
    write_figures(&out.join(REPORT_DIR), &spec, &outcome)?;
    Ok(outcome.summary)
}

/// The report of `triax analyze --report` for the run's own curve, by the spec's profile:
/// the figures and the analysis's `summary.json` in `dir`.
fn write_figures(dir: &Path, spec: &TriaxialSpec, outcome: &TriaxialOutcome) -> Result<()> {
    let props = &spec.analysis.properties;
    let analysis = crate::analysis::analyze_tests(vec![outcome.properties.clone()], props);
    let curves = std::slice::from_ref(&outcome.curve);
    crate::report::write_report(dir, curves, &analysis, StressUnits::default())?;
    Ok(())
}
