//! The analysis profile: how a record is reduced to a curve and how the curve's properties
//! are derived. One profile serves every curve that is compared with another (`triax
//! analyze`, a simulated test, the lab and simulated curves of a calibration, a fidelity
//! ladder), so a correction applied to one side is applied to the other.
//!
//! [`AnalysisFile`] is the written form shared by the command line (`triax analyze` flags)
//! and the `[analysis]` table of a calibration config: the same keys and the same grammar.

use crate::analysis::properties::PropertyOptions;
use crate::analysis::reduce::{AreaCorrection, StrainMeasure};
use crate::analysis::reduce::{MembraneCorrection, ReduceOptions, ZeroOffset};
use crate::error::{Error, Result};
use crate::units::{Dimension, QuantityValue, parse_quantity, require_positive};
use serde::{Deserialize, Serialize};

/// Reduction and property options together. The default is the rock default (ASTM D7012:
/// engineering strain, initial area, no membrane correction, auto zero, auto stage; the
/// standard modulus windows, no tensile strength).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "AnalysisFile", into = "AnalysisFile")]
pub struct AnalysisProfile {
    /// How a record becomes a stress-strain curve.
    pub reduce: ReduceOptions,
    /// How the curve's properties are derived.
    pub properties: PropertyOptions,
}

/// A profile as written: every key optional, defaults as in [`AnalysisProfile::default`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisFile {
    /// Strain measure: `engineering` or `true`.
    #[serde(default)]
    pub strain: StrainMeasure,
    /// Area correction: `none`, `right-cylinder` or `drained`.
    #[serde(default)]
    pub area: AreaCorrection,
    /// Membrane correction: `none`, `seed-eq15`, or `astm:<modulus>[:<thickness>]` (e.g.
    /// `astm:1.4MPa:0.3mm`; without a thickness, the record's metadata gives it).
    pub membrane: Option<String>,
    /// Zero of strain and deviator at this sample of the analysed stage (0-based) instead of
    /// the auto-detected start of deviatoric loading.
    pub zero_at: Option<usize>,
    /// No zero offset at all: strains and deviator as recorded (`zero_at` must be unset).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub no_zero: bool,
    /// Subtract the deviator before loading too (by default it is kept unless negative).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub zero_stress: bool,
    /// Stage to analyse (value of the stage channel); default: the largest deviator rise.
    pub stage: Option<i64>,
    /// User window of the `window` modulus method, fractions of peak `LOW:HIGH`.
    pub window: Option<String>,
    /// Tensile strength for the Hucka-Das B1/B2 indices (SI, or with a unit: `"600 psi"`).
    pub tensile_strength: Option<QuantityValue>,
}

impl AnalysisFile {
    /// Whether every key is at its default (nothing written).
    pub fn is_default(&self) -> bool {
        *self == AnalysisFile::default()
    }

    /// Validates into a profile; `name` turns a key (`membrane`, `zero_at`) into the parameter
    /// name used in errors (`--membrane`, `analysis.membrane`).
    pub fn resolve(&self, name: &dyn Fn(&str) -> String) -> Result<AnalysisProfile> {
        let membrane = match &self.membrane {
            None => None,
            Some(text) => parse_membrane(&name("membrane"), text)?,
        };
        let modulus_window = match &self.window {
            None => None,
            Some(text) => Some(parse_window(&name("window"), text)?),
        };
        let tensile_strength_pa = self
            .tensile_strength
            .as_ref()
            .map(|q| q.si(&name("tensile_strength"), Dimension::Pressure))
            .transpose()?;
        let zero = match (self.no_zero, self.zero_at) {
            (false, at) => at.map_or(ZeroOffset::Auto, ZeroOffset::Index),
            (true, None) => ZeroOffset::None,
            (true, Some(_)) => {
                return Err(Error::parameter(
                    name("no_zero"),
                    "excludes a zero sample (`zero_at`)",
                ));
            }
        };
        Ok(AnalysisProfile {
            reduce: ReduceOptions {
                strain: self.strain,
                area: self.area,
                membrane,
                zero,
                zero_stress: self.zero_stress,
                stage: self.stage,
            },
            properties: PropertyOptions {
                modulus_window,
                tensile_strength_pa,
            },
        })
    }
}

impl TryFrom<AnalysisFile> for AnalysisProfile {
    type Error = Error;

    fn try_from(file: AnalysisFile) -> Result<AnalysisProfile> {
        file.resolve(&|key| format!("analysis.{key}"))
    }
}

impl From<AnalysisProfile> for AnalysisFile {
    /// The written form of a profile, SI values with their units: it resolves to the same
    /// profile.
    fn from(p: AnalysisProfile) -> AnalysisFile {
        let membrane = match p.reduce.membrane {
            None => "none".to_string(),
            Some(MembraneCorrection::SeedEq15) => "seed-eq15".to_string(),
            Some(MembraneCorrection::Astm {
                modulus_pa,
                thickness_m,
            }) => match thickness_m {
                Some(t) => format!("astm:{modulus_pa:e} Pa:{t:e} m"),
                None => format!("astm:{modulus_pa:e} Pa"),
            },
        };
        AnalysisFile {
            strain: p.reduce.strain,
            area: p.reduce.area,
            membrane: Some(membrane),
            zero_at: match p.reduce.zero {
                ZeroOffset::Index(i) => Some(i),
                ZeroOffset::Auto | ZeroOffset::None => None,
            },
            no_zero: p.reduce.zero == ZeroOffset::None,
            zero_stress: p.reduce.zero_stress,
            stage: p.reduce.stage,
            window: p
                .properties
                .modulus_window
                .map(|(low, high)| format!("{low:e}:{high:e}")),
            tensile_strength: p.properties.tensile_strength_pa.map(QuantityValue::Si),
        }
    }
}

/// Parses `none`, `seed-eq15` or `astm:<modulus>[:<thickness>]`.
pub fn parse_membrane(name: &str, text: &str) -> Result<Option<MembraneCorrection>> {
    match text.trim() {
        "none" => Ok(None),
        "seed-eq15" => Ok(Some(MembraneCorrection::SeedEq15)),
        other => match other.strip_prefix("astm:") {
            Some(spec) => {
                let (modulus, thickness) = match spec.split_once(':') {
                    Some((m, t)) => (m, Some(t)),
                    None => (spec, None),
                };
                let modulus = parse_quantity(name, modulus, Dimension::Pressure)?;
                let thickness = thickness
                    .map(|t| parse_quantity(name, t, Dimension::Length))
                    .transpose()?;
                Ok(Some(MembraneCorrection::Astm {
                    modulus_pa: require_positive(name, modulus)?,
                    thickness_m: thickness.map(|t| require_positive(name, t)).transpose()?,
                }))
            }
            None => Err(Error::parameter(
                name,
                format!("`{other}` is not one of none, seed-eq15, astm:<modulus>[:<thickness>]"),
            )),
        },
    }
}

/// Parses `LOW:HIGH` fractions of peak with 0 <= LOW < HIGH <= 1.
pub fn parse_window(name: &str, text: &str) -> Result<(f64, f64)> {
    let bad = || {
        Error::parameter(
            name,
            format!("`{text}` is not LOW:HIGH with 0 <= LOW < HIGH <= 1"),
        )
    };
    let (low, high) = text.split_once(':').ok_or_else(bad)?;
    let (low, high): (f64, f64) = (
        low.trim().parse().map_err(|_| bad())?,
        high.trim().parse().map_err(|_| bad())?,
    );
    if !((0.0..1.0).contains(&low) && low < high && high <= 1.0) {
        return Err(bad());
    }
    Ok((low, high))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_parse_and_reject_nonsense() {
        assert_eq!(parse_window("--window", "0.3:0.6").unwrap(), (0.3, 0.6));
        for bad in ["0.6:0.3", "0.3", "a:b", "-0.1:0.5", "0.2:1.5"] {
            let err = parse_window("--window", bad).unwrap_err().to_string();
            assert!(err.contains("--window"), "{err}");
        }
    }

    #[test]
    fn an_empty_table_is_the_default_profile_and_keys_name_the_table() {
        let empty: AnalysisProfile = toml::from_str("").unwrap();
        assert_eq!(empty, AnalysisProfile::default());
        let p: AnalysisProfile = toml::from_str(
            "strain = \"true\"\narea = \"right-cylinder\"\nmembrane = \"astm:1.4 MPa:0.3 mm\"\n\
             zero_at = 4\nwindow = \"0.3:0.6\"\ntensile_strength = \"2 MPa\"",
        )
        .unwrap();
        assert_eq!(p.reduce.strain, StrainMeasure::True);
        assert_eq!(p.reduce.area, AreaCorrection::RightCylinder);
        assert_eq!(p.reduce.zero, ZeroOffset::Index(4));
        assert_eq!(p.properties.modulus_window, Some((0.3, 0.6)));
        assert_eq!(p.properties.tensile_strength_pa, Some(2e6));
        let Some(MembraneCorrection::Astm {
            modulus_pa,
            thickness_m: Some(t),
        }) = p.reduce.membrane
        else {
            panic!("{:?}", p.reduce.membrane);
        };
        assert!((modulus_pa - 1.4e6).abs() < 1e-6 && (t - 3e-4).abs() < 1e-12);
        // The written form of a profile resolves to the same profile.
        let back: AnalysisProfile = toml::from_str(&toml::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
        let raw = AnalysisProfile {
            reduce: ReduceOptions {
                zero: ZeroOffset::None,
                membrane: Some(MembraneCorrection::SeedEq15),
                ..ReduceOptions::default()
            },
            ..AnalysisProfile::default()
        };
        let text = toml::to_string(&raw).unwrap();
        assert_eq!(
            toml::from_str::<AnalysisProfile>(&text).unwrap(),
            raw,
            "{text}"
        );
        let err = toml::from_str::<AnalysisProfile>("membrane = \"rubber\"")
            .unwrap_err()
            .to_string();
        assert!(err.contains("analysis.membrane"), "{err}");
    }
}
