//! The canonical test record: what the importer produces from a load-frame file and what a
//! triaxial simulation produces from the DEM. Both then go through the same analysis code.
//!
//! Every channel is stored in SI (Pa, N, m, m^3, s, strain as a fraction) with compression
//! positive. Radial strain is negative when the specimen bulges (extension negative).

use crate::units::Dimension;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// A canonical measurement channel. The snake_case names are the command-line identifiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Elapsed time, s.
    Time,
    /// Axial force on the specimen, N (compression positive).
    AxialForce,
    /// Axial shortening of the specimen, m (shortening positive).
    AxialDisplacement,
    /// Total axial stress sigma1, Pa.
    AxialStress,
    /// Deviator stress q = sigma1 - sigma3, Pa.
    DeviatorStress,
    /// Axial strain, fraction (shortening positive).
    AxialStrain,
    /// Confining (cell) pressure sigma3, Pa.
    ConfiningPressure,
    /// Pore pressure, Pa.
    PorePressure,
    /// Radial strain, fraction (extension negative).
    RadialStrain,
    /// Radial displacement, m (outward negative, matching radial strain).
    RadialDisplacement,
    /// Specimen volume change, m^3 (contraction positive).
    VolumeChange,
    /// Test stage number (dimensionless label).
    Stage,
}

impl Channel {
    /// All channels, in canonical column order.
    pub const ALL: [Channel; 12] = [
        Channel::Time,
        Channel::AxialForce,
        Channel::AxialDisplacement,
        Channel::AxialStress,
        Channel::DeviatorStress,
        Channel::AxialStrain,
        Channel::ConfiningPressure,
        Channel::PorePressure,
        Channel::RadialStrain,
        Channel::RadialDisplacement,
        Channel::VolumeChange,
        Channel::Stage,
    ];

    /// The command-line identifier (`axial_force`, `confining_pressure`...).
    pub fn name(self) -> &'static str {
        match self {
            Channel::Time => "time",
            Channel::AxialForce => "axial_force",
            Channel::AxialDisplacement => "axial_displacement",
            Channel::AxialStress => "axial_stress",
            Channel::DeviatorStress => "deviator_stress",
            Channel::AxialStrain => "axial_strain",
            Channel::ConfiningPressure => "confining_pressure",
            Channel::PorePressure => "pore_pressure",
            Channel::RadialStrain => "radial_strain",
            Channel::RadialDisplacement => "radial_displacement",
            Channel::VolumeChange => "volume_change",
            Channel::Stage => "stage",
        }
    }

    /// The physical dimension of the channel; `None` for the stage label.
    pub fn dimension(self) -> Option<Dimension> {
        match self {
            Channel::Time => Some(Dimension::Time),
            Channel::AxialForce => Some(Dimension::Force),
            Channel::AxialDisplacement | Channel::RadialDisplacement => Some(Dimension::Length),
            Channel::AxialStress
            | Channel::DeviatorStress
            | Channel::ConfiningPressure
            | Channel::PorePressure => Some(Dimension::Pressure),
            Channel::AxialStrain | Channel::RadialStrain => Some(Dimension::Strain),
            Channel::VolumeChange => Some(Dimension::Volume),
            Channel::Stage => None,
        }
    }

    /// The column header triax writes for this channel in canonical CSV (`name_unit`).
    pub fn csv_header(self) -> String {
        match self.dimension() {
            Some(d) => format!("{}_{}", self.name(), d.si_symbol()),
            None => self.name().to_string(),
        }
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Channel {
    type Err = crate::Error;

    fn from_str(s: &str) -> crate::Result<Self> {
        let key = s.trim().to_lowercase();
        Channel::ALL
            .into_iter()
            .find(|c| c.name() == key)
            .ok_or_else(|| {
                crate::Error::parameter(
                    "channel",
                    format!(
                        "unknown channel `{}`; channels are: {}",
                        s.trim(),
                        Channel::ALL.map(Channel::name).join(", ")
                    ),
                )
            })
    }
}

/// Specimen geometry and other per-test metadata, SI.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Specimen {
    /// Initial diameter D0, m.
    pub diameter_m: Option<f64>,
    /// Initial height L0, m.
    pub height_m: Option<f64>,
    /// Membrane thickness, m (for the membrane correction).
    pub membrane_thickness_m: Option<f64>,
}

/// How one canonical channel was obtained from the source: the provenance the importer reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelSource {
    /// The canonical channel.
    pub channel: Channel,
    /// The source column (its header, or `#<index>` for files with no header), or
    /// `derived` / `simulated` for channels not read from a column.
    pub column: String,
    /// The unit the source values were in (canonical symbol).
    pub unit: String,
    /// Why this column became this channel (alias match, `--map`, units row...).
    pub reason: String,
}

/// One test's canonical record: channels in SI with their provenance and metadata.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Where the record came from (file path, with the stage if split, or the scene).
    pub source: String,
    /// Specimen geometry.
    pub specimen: Specimen,
    /// Nominal confining pressure from metadata or the command line, Pa.
    pub confining_pressure_pa: Option<f64>,
    /// Whether the user gave `confining_pressure_pa` (command line or sidecar): it then wins
    /// over a recorded confining-pressure channel as the test's sigma3.
    #[serde(default)]
    pub confining_pressure_given: bool,
    /// Key/value metadata found in the file, verbatim.
    pub metadata: BTreeMap<String, String>,
    /// The channels, SI, all of the same length.
    pub channels: BTreeMap<Channel, Vec<f64>>,
    /// How each channel was obtained.
    pub provenance: Vec<ChannelSource>,
    /// Conventions applied (sign conventions, zeroing) stated in words.
    pub conventions: Vec<String>,
    /// Warnings raised while importing (duplicated rows, constant columns...).
    pub warnings: Vec<String>,
}

impl Record {
    /// The channel's samples, if present.
    pub fn channel(&self, channel: Channel) -> Option<&[f64]> {
        self.channels.get(&channel).map(Vec::as_slice)
    }

    /// Number of samples (rows).
    pub fn len(&self) -> usize {
        self.channels.values().next().map_or(0, Vec::len)
    }

    /// Whether the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes the record as canonical CSV (`time_s,axial_strain_fraction,...`), the format
    /// `triax analyze` reads back without any mapping.
    pub fn to_canonical_csv(&self) -> String {
        let channels: Vec<Channel> = self.channels.keys().copied().collect();
        let mut out = String::new();
        if let Some(d) = self.specimen.diameter_m {
            out.push_str(&format!("# diameter_m = {d:e}\n"));
        }
        if let Some(h) = self.specimen.height_m {
            out.push_str(&format!("# height_m = {h:e}\n"));
        }
        if let Some(p) = self.confining_pressure_pa {
            out.push_str(&format!("# confining_pressure_pa = {p:e}\n"));
        }
        let header: Vec<String> = channels.iter().map(|c| c.csv_header()).collect();
        out.push_str(&header.join(","));
        out.push('\n');
        for row in 0..self.len() {
            let cells: Vec<String> = channels
                .iter()
                .map(|c| format!("{:e}", self.channels[c][row]))
                .collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_names_round_trip() {
        for c in Channel::ALL {
            assert_eq!(c.name().parse::<Channel>().unwrap(), c);
        }
        let err = "load".parse::<Channel>().unwrap_err().to_string();
        assert!(err.contains("load") && err.contains("axial_force"), "{err}");
    }

    #[test]
    fn csv_headers_carry_si_units() {
        assert_eq!(Channel::DeviatorStress.csv_header(), "deviator_stress_Pa");
        assert_eq!(Channel::AxialStrain.csv_header(), "axial_strain_fraction");
        assert_eq!(Channel::Stage.csv_header(), "stage");
    }
}
