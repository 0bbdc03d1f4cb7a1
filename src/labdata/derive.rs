//! Derived channels: deviator stress and axial strain when the file records only force,
//! total axial stress or displacement. Raw channels are kept untouched.

use crate::error::{Error, Result};
use crate::record::{Channel, ChannelSource, Record};

fn add(record: &mut Record, channel: Channel, values: Vec<f64>, reason: String) {
    record.channels.insert(channel, values);
    record.provenance.push(ChannelSource {
        channel,
        column: "derived".into(),
        unit: channel.dimension().map_or("", |d| d.si_symbol()).into(),
        reason,
    });
}

/// Adds `deviator_stress` and `axial_strain` when missing; errors (at `line`, naming the
/// missing channels and the columns found) when neither can be had.
pub(crate) fn derive(
    record: &mut Record,
    path: &std::path::Path,
    line: usize,
    columns: &str,
) -> Result<()> {
    let mut missing = Vec::new();
    if record.channels.contains_key(&Channel::AxialForce) {
        record.conventions.push(
            "axial_force is the piston (deviatoric) load: deviator = F/A0 (ASTM D7012: sigma1 = sigma3 + P/A0)".into(),
        );
    }
    if !record.channels.contains_key(&Channel::DeviatorStress) {
        let sigma3: Option<Vec<f64>> = record
            .channel(Channel::ConfiningPressure)
            .map(<[f64]>::to_vec)
            .or_else(|| record.confining_pressure_pa.map(|p| vec![p; record.len()]));
        if let (Some(s1), Some(s3)) = (record.channel(Channel::AxialStress), &sigma3) {
            let q = s1.iter().zip(s3).map(|(a, b)| a - b).collect();
            add(
                record,
                Channel::DeviatorStress,
                q,
                "axial_stress - confining_pressure".into(),
            );
        } else if let (Some(f), Some(d)) = (
            record.channel(Channel::AxialForce),
            record.specimen.diameter_m,
        ) {
            let area = std::f64::consts::PI * d * d / 4.0;
            let q = f.iter().map(|f| f / area).collect();
            add(
                record,
                Channel::DeviatorStress,
                q,
                format!("axial_force / A0, A0 = pi D0^2/4 with D0 = {d} m"),
            );
        } else {
            missing.push("deviator stress (needs a deviator_stress column, or axial_stress with a confining pressure, or axial_force with --diameter)");
        }
    }
    if !record.channels.contains_key(&Channel::AxialStrain) {
        if let (Some(x), Some(h)) = (
            record.channel(Channel::AxialDisplacement),
            record.specimen.height_m,
        ) {
            let e = x.iter().map(|x| x / h).collect();
            add(
                record,
                Channel::AxialStrain,
                e,
                format!(
                    "axial_displacement / L0 with L0 = {h} m (engineering strain, not yet zeroed)"
                ),
            );
        } else {
            missing.push(
                "axial strain (needs an axial_strain column, or axial_displacement with --height)",
            );
        }
    }
    if missing.is_empty() {
        return Ok(());
    }
    Err(Error::parse(
        path,
        Some(line),
        None,
        format!(
            "cannot get {}; columns found: {columns}",
            missing.join(" and ")
        ),
    ))
}
