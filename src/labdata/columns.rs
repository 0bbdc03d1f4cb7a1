//! Column names: splitting a header into name and unit, and the alias table that maps
//! common load-frame column names to canonical channels.

use crate::record::Channel;
use crate::units::Unit;

/// Splits a header such as `Load (lbf)`, `Axial Strain [%]`, `q_kPa`, `q/kPa` or `Time(s)` into its
/// name and unit text. The unit is `None` when the header carries none.
pub(crate) fn split_name_unit(header: &str) -> (String, Option<String>) {
    let h = header.trim().trim_end_matches(':').trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if let Some(body) = h.strip_suffix(close)
            && let Some(start) = body.rfind(open)
        {
            let name = body[..start].trim();
            if !name.is_empty() {
                return (name.to_string(), Some(body[start + 1..].trim().to_string()));
            }
        }
    }
    for separator in ['_', '/'] {
        if let Some((name, unit)) = h.rsplit_once(separator)
            && !name.trim().is_empty()
            && Unit::parse(unit.trim()).is_ok()
        {
            return (name.trim().to_string(), Some(unit.trim().to_string()));
        }
    }
    (h.to_string(), None)
}

/// Lower-case letters and digits only: the form in which names are compared.
pub(crate) fn normalise_name(name: &str) -> String {
    name.chars()
        .filter(char::is_ascii_alphanumeric)
        .collect::<String>()
        .to_ascii_lowercase()
}

/// Known column names (normalised) for each channel.
pub(crate) const ALIASES: &[(Channel, &[&str])] = &[
    (
        Channel::Time,
        &[
            "time",
            "t",
            "runningtime",
            "elapsedtime",
            "testtime",
            "totaltime",
            "timesincestartoftest",
            "zeit",
        ],
    ),
    (
        Channel::AxialForce,
        &[
            "load",
            "force",
            "axialforce",
            "axialload",
            "f",
            "loadcell",
            "kraft",
            "deviatorload",
        ],
    ),
    (
        Channel::AxialDisplacement,
        &[
            "displacement",
            "disp",
            "extension",
            "axialdisplacement",
            "xa",
            "stroke",
            "position",
            "crosshead",
            "weg",
        ],
    ),
    (
        Channel::AxialStress,
        &["axialstress", "sigma1", "sig1", "s1", "totalaxialstress"],
    ),
    (
        Channel::DeviatorStress,
        &[
            "sigd",
            "deviatorstress",
            "deviator",
            "q",
            "devstress",
            "differentialstress",
            "deviatoricstress",
        ],
    ),
    (
        Channel::AxialStrain,
        &[
            "axialstrain",
            "ex",
            "ea",
            "epsa",
            "strain",
            "ez",
            "epsaxial",
        ],
    ),
    (
        Channel::ConfiningPressure,
        &[
            "pc",
            "confiningpressure",
            "confining",
            "radialpressure",
            "cellpressure",
            "sigma3",
            "sig3",
            "s3",
            "confiningstress",
        ],
    ),
    (
        Channel::PorePressure,
        &["porepressure", "pwp", "u", "pp", "porewaterpressure"],
    ),
    (
        Channel::RadialStrain,
        &[
            "radialstrain",
            "ey",
            "er",
            "epsr",
            "lateralstrain",
            "circumferentialstrain",
        ],
    ),
    (
        Channel::RadialDisplacement,
        &["radialdisplacement", "ya", "lateraldisplacement"],
    ),
    (
        Channel::VolumeChange,
        &["volumechange", "dv", "volumetricchange", "deltav"],
    ),
    (
        Channel::Stage,
        &["stage", "stagenumber", "stageno", "stagenr", "step"],
    ),
];

/// The channel a column name (already split from its unit) is an alias of, with the alias.
pub(crate) fn channel_for(name: &str) -> Option<(Channel, &'static str)> {
    let key = normalise_name(name);
    ALIASES.iter().find_map(|(channel, names)| {
        names
            .iter()
            .find(|&&alias| alias == key)
            .map(|&alias| (*channel, alias))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_out_of_headers() {
        let cases = [
            ("Load (lbf)", "Load", Some("lbf")),
            ("Axial Strain [%]", "Axial Strain", Some("%")),
            ("q_kPa", "q", Some("kPa")),
            ("Time(s)", "Time", Some("s")),
            ("Pc_psi", "Pc", Some("psi")),
            (
                "Specific Gravity (kN/m³):",
                "Specific Gravity",
                Some("kN/m³"),
            ),
            ("Stage Number", "Stage Number", None),
            ("axial_strain_fraction", "axial_strain", Some("fraction")),
        ];
        for (header, name, unit) in cases {
            let (n, u) = split_name_unit(header);
            assert_eq!((n.as_str(), u.as_deref()), (name, unit), "{header}");
        }
    }

    #[test]
    fn aliases_cover_the_issue_examples() {
        let cases = [
            ("Load", Channel::AxialForce),
            ("SigD", Channel::DeviatorStress),
            ("Ex", Channel::AxialStrain),
            ("Pc", Channel::ConfiningPressure),
            ("Axial Strain", Channel::AxialStrain),
            ("q", Channel::DeviatorStress),
            ("Axial Force", Channel::AxialForce),
            ("Deviator Stress", Channel::DeviatorStress),
            ("Radial Pressure", Channel::ConfiningPressure),
            ("Stage Number", Channel::Stage),
            ("Extension", Channel::AxialDisplacement),
            ("Running Time", Channel::Time),
            ("deviator_stress", Channel::DeviatorStress),
            ("volume_change", Channel::VolumeChange),
        ];
        for (name, channel) in cases {
            assert_eq!(channel_for(name).map(|(c, _)| c), Some(channel), "{name}");
        }
        assert_eq!(channel_for("Eff. Axial Stress"), None);
    }

    #[test]
    fn every_canonical_name_is_an_alias_of_its_channel() {
        for c in Channel::ALL {
            assert_eq!(channel_for(c.name()).map(|(ch, _)| ch), Some(c), "{c}");
        }
    }
}
