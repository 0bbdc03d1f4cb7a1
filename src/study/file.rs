//! The study file (`triax study STUDY.toml`): a base triaxial scene, edits to it, the axes
//! swept and the packings per point. Its schema is in `docs/studies.md`.

use super::slurm::SlurmFile;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The study file as written.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Name used in figure titles and file headers (default: the file's stem).
    pub name: Option<String>,
    /// What the study reproduces, in words (e.g. "source study Figures 5.6-5.7").
    #[serde(default)]
    pub title: String,
    /// The base triaxial scene (path relative to the study file), e.g. a calibration's
    /// `calibrated.toml`.
    pub scene: String,
    /// Materials taken whole from other scene files (e.g. `calibrated.toml`), by material
    /// name; paths relative to the study file. Applied before `[set]`.
    #[serde(default)]
    pub materials_from: BTreeMap<String, String>,
    /// Fixed edits to the base scene, by field path (`"loading.confining" = "300 psi"`).
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
    /// The axes swept; the points are every combination of their values.
    #[serde(rename = "axes")]
    pub axes: Vec<AxisFile>,
    /// Packings (random seeds) per point: the base scene's seed, +1, +2...
    #[serde(default = "default_packings")]
    pub packings: usize,
    /// Fidelity preset applied to every point (`fast`, `balanced`, `accurate`); a field an
    /// axis sweeps (strain rate, lateral boundary, radii) keeps the axis's value.
    pub fidelity: Option<String>,
    /// Runs per array task and `#SBATCH` lines of the Slurm backend.
    #[serde(default)]
    pub slurm: SlurmFile,
}

fn default_packings() -> usize {
    3
}

/// One `[[axes]]` entry: a field path and its values, or named variants each setting
/// several fields.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisFile {
    /// Axis name (a column of the tables, the x label of its figure).
    pub name: String,
    /// Field path of the scene (`alternating.count`, `loading.confining`, `layers[0].thickness`).
    pub path: Option<String>,
    /// The values of `path` (numbers, quantities with units such as `"0.5 in"`, or words).
    #[serde(default)]
    pub values: Vec<toml::Value>,
    /// Labels of `values` (default: the values as written).
    pub labels: Option<Vec<String>>,
    /// Named variants, each setting several fields (exclusive with `path`).
    #[serde(default)]
    pub variants: Vec<VariantFile>,
    /// Unit of the variants' `x` (e.g. `"in"`).
    #[serde(default)]
    pub unit: String,
}

/// One `[[axes.variants]]` entry.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantFile {
    /// The variant's label.
    pub label: String,
    /// The fields it sets, by path.
    pub set: BTreeMap<String, toml::Value>,
    /// Its position on a numeric axis (in the axis's `unit`); when every variant has one,
    /// the axis is numeric and gets a slope.
    pub x: Option<f64>,
}
