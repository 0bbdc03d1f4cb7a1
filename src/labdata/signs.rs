//! Sign conventions: compression positive on the axial channels, radial extension negative.

use crate::record::{Channel, Record};

/// The change from the first sample at the sample that departs furthest from it, with
/// that sample's index.
fn excursion(values: &[f64]) -> Option<(usize, f64)> {
    let first = *values.first()?;
    values
        .iter()
        .enumerate()
        .map(|(i, v)| (i, v - first))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
}

fn flip(record: &mut Record, channel: Channel) {
    if let Some(v) = record.channels.get_mut(&channel) {
        v.iter_mut().for_each(|x| *x = -*x);
    }
}

/// Normalises signs in place and states each decision in `record.conventions`.
pub(crate) fn normalise(record: &mut Record) {
    const AXIAL: [Channel; 5] = [
        Channel::AxialForce,
        Channel::AxialDisplacement,
        Channel::AxialStress,
        Channel::DeviatorStress,
        Channel::AxialStrain,
    ];
    for channel in AXIAL {
        let Some((_, change)) = record.channel(channel).and_then(excursion) else {
            continue;
        };
        if change < 0.0 {
            flip(record, channel);
            record.conventions.push(format!(
                "{channel}: recorded with compression negative; sign flipped to compression positive"
            ));
        } else {
            record
                .conventions
                .push(format!("{channel}: compression positive, as recorded"));
        }
    }
    let peak_row = AXIAL
        .iter()
        .rev()
        .find_map(|&c| record.channel(c).and_then(excursion))
        .map(|(i, _)| i);
    for channel in [Channel::RadialStrain, Channel::RadialDisplacement] {
        let (Some(row), Some(values)) = (peak_row, record.channel(channel)) else {
            continue;
        };
        if values[row] - values[0] > 0.0 {
            flip(record, channel);
            record.conventions.push(format!(
                "{channel}: recorded with extension positive (it grows positive while the specimen shortens); sign flipped to extension negative"
            ));
        } else {
            record
                .conventions
                .push(format!("{channel}: extension negative, as recorded"));
        }
    }
    if record.channels.contains_key(&Channel::VolumeChange) {
        record
            .conventions
            .push("volume_change: taken as recorded (contraction positive assumed)".into());
    }
}
