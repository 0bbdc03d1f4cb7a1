//! The calibration config file (`triax calibrate CONFIG.toml`): its TOML schema and its
//! validation into a [`Calibration`]. Errors name the file with line and column for TOML
//! syntax and schema errors, and the field path (`free."hydrostone.friction".lower`) for
//! invalid values. Schema: `docs/calibration.md`.

use super::params::{FreeParam, ParamPath, ParamSpace, Role, Scale};
use super::targets::TargetWeights;
use crate::analysis::AnalysisProfile;
use crate::analysis::profile::AnalysisFile;
use crate::error::{Error, Result};
use crate::labdata::ImportOptions;
use crate::scene::triaxial::fidelity::Preset;
use crate::scene::triaxial::spec::TriaxialFile;
use crate::study::slurm::SlurmFile;
use crate::units::{Dimension, QuantityValue};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The config file as written.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationFile {
    /// Triaxial scene template (path relative to the config file).
    pub scene: String,
    /// The lab data.
    pub lab: LabFile,
    /// Free micro-properties, by `MATERIAL.FIELD`.
    pub free: BTreeMap<String, FreeFile>,
    /// Fixed micro-properties overriding the template, by `MATERIAL.FIELD` (SI or with unit).
    #[serde(default)]
    pub fixed: BTreeMap<String, QuantityValue>,
    /// Materials taken whole from other scene files (e.g. an earlier calibration's
    /// `calibrated.toml`), by material name; paths relative to the config. Applied before
    /// `[fixed]`.
    #[serde(default)]
    pub materials_from: BTreeMap<String, String>,
    /// What to match besides the peaks.
    #[serde(default)]
    pub targets: TargetsFile,
    /// `[analysis]`: how the lab records and the simulated tests are both reduced and
    /// measured (the keys of `triax analyze`'s flags; default: its defaults).
    #[serde(default)]
    pub analysis: AnalysisFile,
    /// Packings (random seeds) per evaluation; the seeds are the template's seed, +1, +2...
    #[serde(default = "one")]
    pub packings: usize,
    /// Packings the calibrated point is run at afterwards to measure the packing scatter
    /// (outside the run budget; default `packings`: no extra runs).
    pub scatter_packings: Option<usize>,
    /// The optimiser.
    #[serde(default)]
    pub method: Method,
    /// Fidelity preset the DEM runs use (`fast`, `balanced`, `accurate`; default `balanced`),
    /// recorded with every run in the run log.
    #[serde(default = "default_fidelity")]
    pub fidelity: String,
    /// Largest acceptable relative error of every target (default 0.02).
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// When to stop.
    pub budget: BudgetFile,
    /// `[refine]`: a second stage at a costlier fidelity preset, started from this one's
    /// answer (multi-fidelity); none when omitted.
    pub refine: Option<RefineFile>,
    /// `[slurm]`: how `triax calibrate --backend slurm` submits the runs (the keys of a
    /// study's `[slurm]`, docs/studies.md).
    #[serde(default)]
    pub slurm: SlurmFile,
}

/// `[lab]`: the lab records and import options.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabFile {
    /// Files or folders of load-frame records (relative to the config file).
    pub paths: Vec<String>,
    /// Specimen diameter where the files lack it (e.g. `"1 in"`).
    pub diameter: Option<QuantityValue>,
    /// Specimen height where the files lack it (e.g. `"2 in"`).
    pub height: Option<QuantityValue>,
}

/// One entry of `[free]`: bounds and scale.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeFile {
    /// Lower bound (SI, or with a unit for strengths).
    pub lower: QuantityValue,
    /// Upper bound.
    pub upper: QuantityValue,
    /// `linear` (default) or `log`.
    #[serde(default)]
    pub scale: Scale,
}

/// `[targets]`: optional modulus, Poisson's-ratio and envelope (UCS, friction coefficient)
/// targets. Their relative errors are multiplied by the weight before comparing with the
/// tolerance (weight 0: not a target).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetsFile {
    /// Weight of Young's modulus (default 0).
    #[serde(default)]
    pub youngs_modulus_weight: f64,
    /// Weight of Poisson's ratio (default 0).
    #[serde(default)]
    pub poisson_ratio_weight: f64,
    /// Weight of the Mohr-Coulomb envelope's UCS (default 0).
    #[serde(default)]
    pub ucs_weight: f64,
    /// Weight of the Mohr-Coulomb envelope's friction coefficient (default 0).
    #[serde(default)]
    pub friction_coefficient_weight: f64,
    /// Confining pressure of lab tests left out of the fit (e.g. `"1000 psi"`): the calibrated
    /// values then predict their peak, reported as `out_of_sample` in `summary.json`.
    pub leave_out: Option<QuantityValue>,
}

/// `[budget]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetFile {
    /// Most DEM runs (each confining pressure and packing is one run).
    pub dem_runs: usize,
    /// Most wall time (e.g. `"2 h"`); none when omitted.
    pub wall_time: Option<QuantityValue>,
}

/// `[refine]`: the multi-fidelity stage.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefineFile {
    /// The costlier preset the answer is carried to (e.g. `accurate`).
    pub fidelity: String,
    /// Packings per evaluation at that preset (default [`REFINE_PACKINGS`]).
    #[serde(default = "refine_packings")]
    pub packings: usize,
    /// Most evaluations at that preset (default [`REFINE_EVALUATIONS`]).
    #[serde(default = "refine_evaluations")]
    pub evaluations: usize,
}

/// Default packings per evaluation at the refinement's preset: at the source study's
/// specimen (D/d 20.32) the peak scatters by 1.7 % over 8 packings
/// (`reports/packing_scatter/`), so 3 put the mean's standard error (0.98 %) at half the
/// default 2 % tolerance.
pub const REFINE_PACKINGS: usize = 3;
/// Default most evaluations at the refinement's preset: one measures the transfer, one
/// corrects it, one more if the correction fell short.
pub const REFINE_EVALUATIONS: usize = 3;

fn refine_packings() -> usize {
    REFINE_PACKINGS
}
fn refine_evaluations() -> usize {
    REFINE_EVALUATIONS
}

/// The optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Stiffness and strength levels from the scaling relations, shape by quasi-Newton steps.
    #[default]
    Physics,
    /// Plain Nelder-Mead (argmin) over all free parameters.
    NelderMead,
}

fn one() -> usize {
    1
}
fn default_fidelity() -> String {
    Preset::Balanced.name().into()
}
fn default_tolerance() -> f64 {
    0.02
}

/// The validated calibration problem, SI.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The config file, for messages.
    pub config_path: PathBuf,
    /// The scene template path (resolved).
    pub scene_path: PathBuf,
    /// The parameter space over the template (fixed values applied).
    pub space: ParamSpace,
    /// Lab record paths (resolved).
    pub lab_paths: Vec<PathBuf>,
    /// Import options for the lab records.
    pub import: ImportOptions,
    /// The analysis profile of the lab records and the simulated tests alike.
    pub analysis: AnalysisProfile,
    /// Weights of the property targets (0: none).
    pub weights: TargetWeights,
    /// Confining pressure of the lab tests left out of the fit, Pa.
    pub leave_out_pa: Option<f64>,
    /// Packing seeds per evaluation.
    pub seeds: Vec<u64>,
    /// Packing seeds of the scatter check of the calibrated point (`seeds` first).
    pub scatter_seeds: Vec<u64>,
    /// The optimiser.
    pub method: Method,
    /// Fidelity preset of the DEM runs.
    pub fidelity: Preset,
    /// How runs are submitted with `--backend slurm`.
    pub slurm: SlurmFile,
    /// Relative tolerance of every target.
    pub tolerance: f64,
    /// Most DEM runs.
    pub max_runs: usize,
    /// Most wall time, s.
    pub max_wall_time_s: Option<f64>,
    /// The multi-fidelity stage, if any.
    pub refine: Option<Refine>,
}

/// The validated `[refine]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Refine {
    /// The costlier preset.
    pub fidelity: Preset,
    /// Packing seeds per evaluation there.
    pub seeds: Vec<u64>,
    /// Most evaluations there.
    pub max_evaluations: usize,
}

impl Calibration {
    /// The calibration run at `preset`: a costlier preset than the config's `fidelity`
    /// becomes (or replaces) the refinement stage, the config's preset calibrating first;
    /// the config's preset or a cheaper one is calibrated at directly, in one stage.
    pub fn at_fidelity(mut self, preset: Preset) -> Calibration {
        if preset > self.fidelity {
            let seed0 = self.seeds[0];
            let refine = self.refine.take();
            self.refine = Some(Refine {
                fidelity: preset,
                seeds: refine
                    .as_ref()
                    .map_or_else(|| seeds_from(seed0, REFINE_PACKINGS), |r| r.seeds.clone()),
                max_evaluations: refine.map_or(REFINE_EVALUATIONS, |r| r.max_evaluations),
            });
        } else {
            self.fidelity = preset;
            self.refine = None;
        }
        self
    }

    /// A refinement needs the physics loop (it carries the loop's Jacobian to the costlier
    /// preset): the error when another method would run it.
    pub fn check_refine_method(&self) -> Result<()> {
        if self.refine.is_some() && self.method != Method::Physics {
            return Err(Error::parameter(
                "refine",
                "needs method = \"physics\" (it carries the physics loop's Jacobian to the costlier preset)",
            ));
        }
        Ok(())
    }

    /// The stage whose answer is the calibration's (its refinement's, or this one) over
    /// `points` confining pressures.
    pub fn last_stage(&self, points: usize) -> Calibration {
        self.refinement_stage(points)
            .unwrap_or_else(|| self.clone())
    }

    /// The second stage of a multi-fidelity calibration: at the refinement's preset and
    /// packings, with a budget of its evaluations of `points` confining pressures and no
    /// scatter check beyond its packings. `None` without a refinement.
    pub fn refinement_stage(&self, points: usize) -> Option<Calibration> {
        let r = self.refine.as_ref()?;
        Some(Calibration {
            fidelity: r.fidelity,
            seeds: r.seeds.clone(),
            scatter_seeds: r.seeds.clone(),
            max_runs: r.max_evaluations * points * r.seeds.len(),
            max_wall_time_s: None,
            refine: None,
            ..self.clone()
        })
    }
}

/// Reads and validates a config file.
pub fn load(path: &Path) -> Result<Calibration> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let file: CalibrationFile = parse_toml(path, &text)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let scene_path = dir.join(&file.scene);
    let scene_text = std::fs::read_to_string(&scene_path).map_err(|e| Error::io(&scene_path, e))?;
    let mut template: TriaxialFile = parse_toml(&scene_path, &scene_text)?;
    for (name, source) in &file.materials_from {
        let source = dir.join(source);
        let text = std::fs::read_to_string(&source).map_err(|e| Error::io(&source, e))?;
        let scene: TriaxialFile = parse_toml(&source, &text)?;
        let material = scene.materials.get(name).ok_or_else(|| {
            Error::parameter(
                format!("materials_from.{name}"),
                format!("{} defines no material `{name}`", source.display()),
            )
        })?;
        template.materials.insert(name.clone(), material.clone());
    }
    let mut cal = validate(&file, template)?;
    cal.config_path = path.to_path_buf();
    cal.scene_path = scene_path;
    cal.lab_paths = file.lab.paths.iter().map(|p| dir.join(p)).collect();
    Ok(cal)
}

/// Parses TOML text, mapping syntax and schema errors to the file's line and column.
pub fn parse_toml<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::toml(path, text, &e))
}

/// Validates a parsed config against its scene template (paths are left as written).
pub fn validate(file: &CalibrationFile, template: TriaxialFile) -> Result<Calibration> {
    let mut template = template;
    apply_fixed(file, &mut template)?;
    let free = free_params(file, &template)?;
    // The scene must stay valid at the template values (bounds are checked per run).
    template.resolve()?;
    if file.lab.paths.is_empty() {
        return Err(Error::parameter(
            "lab.paths",
            "name at least one file or folder",
        ));
    }
    let fidelity: Preset = file.fidelity.parse()?;
    check_numbers(file)?;
    let max_wall_time_s = file
        .budget
        .wall_time
        .as_ref()
        .map(|q| q.si("budget.wall_time", Dimension::Time))
        .transpose()?;
    let import = import_options(&file.lab)?;
    let analysis = file.analysis.resolve(&|key| format!("analysis.{key}"))?;
    let seed0 = template.specimen.seed;
    let scatter_packings = scatter_packings(file)?;
    let leave_out_pa = leave_out(&file.targets)?;
    let refine = file
        .refine
        .as_ref()
        .map(|r| refine(r, fidelity, seed0))
        .transpose()?;
    let cal = Calibration {
        config_path: PathBuf::new(),
        scene_path: PathBuf::new(),
        space: ParamSpace { template, free },
        lab_paths: file.lab.paths.iter().map(PathBuf::from).collect(),
        import,
        analysis,
        weights: TargetWeights {
            youngs_modulus: file.targets.youngs_modulus_weight,
            poisson_ratio: file.targets.poisson_ratio_weight,
            ucs: file.targets.ucs_weight,
            friction_coefficient: file.targets.friction_coefficient_weight,
        },
        leave_out_pa,
        seeds: seeds_from(seed0, file.packings),
        scatter_seeds: seeds_from(seed0, scatter_packings),
        method: file.method,
        fidelity,
        slurm: file.slurm.clone(),
        tolerance: file.tolerance,
        max_runs: file.budget.dem_runs,
        max_wall_time_s,
        refine,
    };
    cal.check_refine_method()?;
    Ok(cal)
}

/// `n` packing seeds from `seed0` on.
fn seeds_from(seed0: u64, n: usize) -> Vec<u64> {
    (0..n as u64).map(|k| seed0 + k).collect()
}

/// Validates `[refine]` against the first stage's preset.
fn refine(r: &RefineFile, first: Preset, seed0: u64) -> Result<Refine> {
    let fidelity: Preset = r.fidelity.parse().map_err(|e| match e {
        Error::Parameter { message, .. } => Error::parameter("refine.fidelity", message),
        other => other,
    })?;
    if fidelity <= first {
        return Err(Error::parameter(
            "refine.fidelity",
            format!(
                "`{}` is not costlier than `fidelity` (`{}`): refine to a more accurate preset",
                fidelity.name(),
                first.name()
            ),
        ));
    }
    for (name, n) in [
        ("refine.packings", r.packings),
        ("refine.evaluations", r.evaluations),
    ] {
        if n == 0 {
            return Err(Error::parameter(name, "must be at least 1"));
        }
    }
    Ok(Refine {
        fidelity,
        seeds: seeds_from(seed0, r.packings),
        max_evaluations: r.evaluations,
    })
}

/// Applies `[fixed]` to the template.
fn apply_fixed(file: &CalibrationFile, template: &mut TriaxialFile) -> Result<()> {
    for (name, value) in &file.fixed {
        let field = format!("fixed.\"{name}\"");
        let path = ParamPath::parse(name, &field)?;
        let v = value_si(&path, value, &field)?;
        path.set(template, v)?;
    }
    Ok(())
}

/// The `[free]` parameters with their bounds in SI.
fn free_params(file: &CalibrationFile, template: &TriaxialFile) -> Result<Vec<FreeParam>> {
    if file.free.is_empty() {
        return Err(Error::parameter(
            "free",
            "name at least one free micro-property",
        ));
    }
    let mut free = Vec::new();
    for (name, f) in &file.free {
        let field = format!("free.\"{name}\"");
        let path = ParamPath::parse(name, &field)?;
        if file.fixed.contains_key(name) {
            return Err(Error::parameter(&field, "is also in [fixed]"));
        }
        path.get(template)?;
        let lower = value_si(&path, &f.lower, &format!("{field}.lower"))?;
        let upper = value_si(&path, &f.upper, &format!("{field}.upper"))?;
        if upper <= lower {
            return Err(Error::parameter(
                format!("{field}.upper"),
                format!("{upper} must be larger than lower ({lower})"),
            ));
        }
        if f.scale == Scale::Log && lower <= 0.0 {
            return Err(Error::parameter(
                format!("{field}.lower"),
                format!("{lower} must be positive for scale = \"log\""),
            ));
        }
        free.push(FreeParam {
            path,
            lower,
            upper,
            scale: f.scale,
        });
    }
    Ok(free)
}

/// Packings, tolerance, target weights and the run budget.
fn check_numbers(file: &CalibrationFile) -> Result<()> {
    if file.packings == 0 {
        return Err(Error::parameter("packings", "must be at least 1"));
    }
    if !(file.tolerance > 0.0 && file.tolerance < 1.0) {
        return Err(Error::parameter(
            "tolerance",
            format!("{} must lie in (0, 1)", file.tolerance),
        ));
    }
    for (name, w) in [
        (
            "targets.youngs_modulus_weight",
            file.targets.youngs_modulus_weight,
        ),
        (
            "targets.poisson_ratio_weight",
            file.targets.poisson_ratio_weight,
        ),
        ("targets.ucs_weight", file.targets.ucs_weight),
        (
            "targets.friction_coefficient_weight",
            file.targets.friction_coefficient_weight,
        ),
    ] {
        if !(w.is_finite() && w >= 0.0) {
            return Err(Error::parameter(name, format!("{w} must be >= 0")));
        }
    }
    if file.budget.dem_runs == 0 {
        return Err(Error::parameter("budget.dem_runs", "must be at least 1"));
    }
    Ok(())
}

/// Import options of the lab records (the specimen size where the files lack it).
fn import_options(lab: &LabFile) -> Result<ImportOptions> {
    let length = |q: &Option<QuantityValue>, name: &str| {
        q.as_ref()
            .map(|v| v.si(name, Dimension::Length))
            .transpose()
    };
    Ok(ImportOptions {
        diameter_m: length(&lab.diameter, "lab.diameter")?,
        height_m: length(&lab.height, "lab.height")?,
        ..ImportOptions::default()
    })
}

/// Packings of the scatter check: at least the calibration's.
fn scatter_packings(file: &CalibrationFile) -> Result<usize> {
    let scatter_packings = file.scatter_packings.unwrap_or(file.packings);
    if scatter_packings < file.packings {
        return Err(Error::parameter(
            "scatter_packings",
            format!(
                "{scatter_packings} is fewer than packings = {}: the scatter check includes the calibration's packings",
                file.packings
            ),
        ));
    }
    Ok(scatter_packings)
}

/// The confining pressure left out of the fit, Pa (not negative).
fn leave_out(targets: &TargetsFile) -> Result<Option<f64>> {
    let field = "targets.leave_out";
    let Some(q) = &targets.leave_out else {
        return Ok(None);
    };
    let pa = q.si(field, Dimension::Pressure)?;
    if !(pa.is_finite() && pa >= 0.0) {
        return Err(Error::parameter(field, format!("{pa} Pa must be >= 0")));
    }
    Ok(Some(pa))
}

/// A config value in SI: strengths may carry a pressure unit, everything else is a number.
fn value_si(path: &ParamPath, value: &QuantityValue, field: &str) -> Result<f64> {
    let v = match (path.role, value) {
        (Role::Strength, q) => q.si(field, Dimension::Pressure)?,
        (_, QuantityValue::Si(v)) if v.is_finite() => *v,
        (_, other) => {
            return Err(Error::parameter(
                field,
                format!("{other:?} must be a plain finite number in SI units"),
            ));
        }
    };
    if v < 0.0 {
        return Err(Error::parameter(field, format!("{v} must be >= 0")));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_errors_count_columns_in_characters() {
        // `ü` is two bytes: the stray `5` is character 13 of its line, byte 14.
        let text = "# config\nscene = \"ü\" 5\n";
        let err = parse_toml::<CalibrationFile>(Path::new("c.toml"), text)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("c.toml:2:13:"), "{err}");
    }
}
