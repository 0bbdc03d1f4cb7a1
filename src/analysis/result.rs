//! Result types of the analysis. Their serde names are the public JSON interface documented in
//! `docs/json.md`: keep them, extend rather than rename.

use crate::record::ChannelSource;
use serde::{Deserialize, Serialize};

/// How a modulus or Poisson's ratio was computed (ASTM D7012 / ISRM methods).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModulusMethod {
    /// Tangent slope at 50 % of the peak deviator stress.
    #[serde(rename = "tangent_50")]
    Tangent50,
    /// Secant from the start of loading to 50 % of peak.
    #[serde(rename = "secant_50")]
    Secant50,
    /// Least-squares slope over the linear portion, found automatically.
    LinearAuto,
    /// Least-squares slope over a user window.
    Window,
    /// Unloading slope of an unload-reload loop.
    Unloading,
}

/// The part of the curve a value was computed over.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// What `lower` and `upper` measure.
    pub basis: WindowBasis,
    /// Lower bound of the window.
    pub lower: f64,
    /// Upper bound of the window.
    pub upper: f64,
}

/// The quantity a [`Window`] is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WindowBasis {
    /// Fraction of the peak deviator stress (0..1).
    FractionOfPeak,
    /// Axial strain, fraction.
    AxialStrain,
    /// Sample indices in the reduced curve.
    SampleIndex,
}

/// Young's modulus by one method: `{method, window, value_pa}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Modulus {
    /// Method used.
    pub method: ModulusMethod,
    /// Window used.
    pub window: Window,
    /// The modulus, Pa.
    pub value_pa: f64,
}

/// Poisson's ratio by one method: `{method, window, value}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Poisson {
    /// Method used (the same as the matching modulus).
    pub method: ModulusMethod,
    /// Window used.
    pub window: Window,
    /// The ratio, dimensionless.
    pub value: f64,
}

/// The peak of one test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    /// Peak deviator stress q = sigma1 - sigma3, Pa.
    pub deviator_stress_pa: f64,
    /// Total axial stress at the peak, sigma1 = q + sigma3, Pa.
    pub sigma1_pa: f64,
    /// Axial strain at the peak, fraction.
    pub axial_strain: f64,
    /// Index of the peak sample in the reduced curve.
    pub index: usize,
    /// The peak is the record's last sample: the test ended before failure, so the true
    /// peak may be higher (a lower bound, not a strength).
    #[serde(default)]
    pub at_record_end: bool,
    /// The noise band of the peak: the deviator's sample noise (standard deviation), Pa,
    /// estimated from second differences (0 on a smooth record).
    #[serde(default)]
    pub noise_pa: f64,
    /// The largest centred moving mean of the deviator, Pa: the peak with the noise averaged
    /// out (a noisy record's recorded maximum is biased upward by the noise).
    #[serde(default)]
    pub smoothed_deviator_pa: f64,
}

/// Residual strength, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    /// Mean deviator stress over the residual window, Pa; `None` when not reached.
    pub deviator_stress_pa: Option<f64>,
    /// The window averaged over, when reached.
    pub window: Option<Window>,
    /// Why no residual is reported, when not reached.
    pub reason: Option<String>,
}

/// A named brittleness index: `{name, value, inputs}`, or the reason it cannot be computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Brittleness {
    /// Index name, e.g. `stress_drop_bishop`, `tarasov_potvin_k`, `rickman`.
    pub name: String,
    /// The value; `None` when it cannot be computed.
    pub value: Option<f64>,
    /// The inputs used (each with its unit in the key name), or what was missing.
    pub inputs: serde_json::Map<String, serde_json::Value>,
    /// Why the value is missing, when it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// Mohr-Coulomb envelope `sigma1 = n*sigma3 + UCS`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MohrCoulomb {
    /// Fit method: `least_squares_sigma1_sigma3`, `tangent_to_circles`, `through_origin`.
    pub method: String,
    /// Unconfined compressive strength (intercept), Pa.
    pub ucs_pa: f64,
    /// Slope n = (f + sqrt(1+f^2))^2.
    pub n: f64,
    /// Friction coefficient f = (n-1)/(2 sqrt n).
    pub friction_coefficient: f64,
    /// Friction angle, degrees.
    pub friction_angle_deg: f64,
    /// Cohesion c = UCS/(2 sqrt n), Pa.
    pub cohesion_pa: f64,
    /// 95 % confidence interval of UCS, Pa, `[low, high]`; `None` with fewer than 3 points.
    pub ucs_ci95_pa: Option<[f64; 2]>,
    /// 95 % confidence interval of n; `None` with fewer than 3 points.
    pub n_ci95: Option<[f64; 2]>,
    /// Standard error of UCS, Pa; `None` with fewer than 3 points or when not estimated.
    #[serde(default)]
    pub ucs_se_pa: Option<f64>,
    /// Standard error of n; `None` with fewer than 3 points or when not estimated.
    #[serde(default)]
    pub n_se: Option<f64>,
    /// 95 % interval of the friction angle, degrees, mapped from `n_ci95` (phi grows with n).
    #[serde(default)]
    pub friction_angle_ci95_deg: Option<[f64; 2]>,
    /// Coefficient of determination of the fit.
    pub r2: f64,
}

/// Hoek-Brown intact-rock envelope `sigma1 = sigma3 + sigma_ci (mi sigma3/sigma_ci + 1)^0.5`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HoekBrown {
    /// Fit method: `hoek_linear_regression` or `nonlinear_least_squares`.
    pub method: String,
    /// Intact uniaxial strength sigma_ci, Pa; `None` when the fit is degenerate.
    pub sigma_ci_pa: Option<f64>,
    /// Material constant mi; `None` when the fit is degenerate.
    pub mi: Option<f64>,
    /// Warnings: ill-conditioning, degeneracy, too few points.
    pub warnings: Vec<String>,
}

/// One (sigma3, sigma1) failure point for an envelope fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailurePoint {
    /// Where the point came from (test source or table row).
    pub source: String,
    /// Confining (minor principal) stress sigma3, Pa (effective when pore pressure is known).
    pub sigma3_pa: f64,
    /// Major principal stress at failure sigma1, Pa.
    pub sigma1_pa: f64,
}

/// Failure envelopes fitted over several tests: the `envelope` object of the JSON output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// The points fitted.
    pub points: Vec<FailurePoint>,
    /// The primary Mohr-Coulomb fit (least squares of sigma1 on sigma3); `None` when impossible.
    pub mohr_coulomb: Option<MohrCoulomb>,
    /// The other Mohr-Coulomb fits (tangent to the Mohr circles, through the origin).
    pub mohr_coulomb_alternatives: Vec<MohrCoulomb>,
    /// The primary Hoek-Brown fit (Hoek's linear regression); `None` when impossible.
    pub hoek_brown: Option<HoekBrown>,
    /// The other Hoek-Brown fits (non-linear least squares).
    pub hoek_brown_alternatives: Vec<HoekBrown>,
    /// Why a fit is missing or doubtful (single test, same confining pressure twice...).
    pub warnings: Vec<String>,
}

/// A reduced stress-strain curve: what the property code reads. Lab and DEM curves alike.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Where the curve came from.
    pub source: String,
    /// Confining pressure sigma3 during shearing, Pa.
    pub confining_pressure_pa: f64,
    /// Axial strain from the start of deviatoric loading, fraction (compression positive).
    pub axial_strain: Vec<f64>,
    /// Deviator stress q = sigma1 - sigma3, Pa.
    pub deviator_stress_pa: Vec<f64>,
    /// Radial strain, fraction (extension negative), when measured.
    pub radial_strain: Option<Vec<f64>>,
    /// Volumetric strain eps_a + 2 eps_r, fraction (compaction positive), when known.
    pub volumetric_strain: Option<Vec<f64>>,
    /// Reduction steps applied (zero offset, area and membrane corrections) and the import's
    /// conventions, in words.
    pub corrections: Vec<String>,
    /// How each channel was obtained (importer provenance, or `simulated`).
    #[serde(default)]
    pub provenance: Vec<ChannelSource>,
    /// Warnings carried over from the import (dropped rows, duplicates, constant columns...).
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// Everything derived from one test: one entry of the JSON `tests[]` array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestResult {
    /// Where the test came from.
    pub source: String,
    /// Confining pressure sigma3, Pa.
    pub confining_pressure_pa: f64,
    /// The peak.
    pub peak: Peak,
    /// The residual strength, or why none.
    pub residual: Residual,
    /// Young's modulus by each method.
    pub youngs_modulus: Vec<Modulus>,
    /// Poisson's ratio by each method (empty without radial strain).
    pub poisson_ratio: Vec<Poisson>,
    /// Unloading modulus of each unload-reload loop.
    pub unloading_moduli: Vec<Modulus>,
    /// Crack-damage threshold (volumetric-strain reversal) deviator stress, Pa, when found.
    pub crack_damage_pa: Option<f64>,
    /// Brittleness indices.
    pub brittleness: Vec<Brittleness>,
    /// Reduction steps applied and conventions, in words.
    pub corrections: Vec<String>,
    /// Which source column became which channel, in which unit, and why.
    #[serde(default)]
    pub channels: Vec<ChannelSource>,
    /// Warnings about this test, the import's included.
    pub warnings: Vec<String>,
}

/// The whole analysis of a set of tests: the JSON document of `triax analyze --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Per-test results, in input order.
    pub tests: Vec<TestResult>,
    /// Envelopes over all tests.
    pub envelope: Envelope,
    /// Unit system of every number: always SI (`"SI"`), keys name the unit (`_pa`).
    pub units: String,
}
