//! The start of deviatoric loading and what is zeroed there: strains always, the deviator
//! only when what it carried before loading is a load-cell offset beyond its noise or the
//! user asks (`docs/analysis.md`, section 1, step 5).

use crate::analysis::reduce::{ReduceOptions, ZeroOffset};
use crate::analysis::stats::{median, noise_sd};
use crate::units::{Dimension, show};
use crate::{Error, Result};

/// Fraction of the deviator range that marks the start of deviatoric loading.
const LOADING_START_FRACTION: f64 = 0.02;

/// How many standard errors below zero the median deviator before loading must sit to be a
/// load-cell offset rather than noise (three: a false offset on one record in about 700).
const OFFSET_SIGNIFICANCE: f64 = 3.0;

/// The standard error of a median of m normal samples is sqrt(pi / 2) sigma / sqrt(m).
const MEDIAN_SE_FACTOR: f64 = 1.2533;

/// Drops the samples before `start` and takes the strains' zero there. The deviator before
/// loading (its median up to `start`) is load the specimen carried (a seating load: ASTM
/// D7012's strength is the largest load over the initial area) and is kept, unless it is
/// negative beyond its noise (a load-cell offset: a specimen in compression carries no
/// tension) or `opts.zero_stress` asks for it to go; a negative median within
/// [`OFFSET_SIGNIFICANCE`] standard errors is noise and nothing is removed. Either way a note
/// gives its size against the peak.
pub(super) fn zero_at(
    start: usize,
    opts: &ReduceOptions,
    q: &mut Vec<f64>,
    strains: [Option<&mut Vec<f64>>; 3],
    notes: &mut Vec<String>,
) {
    notes.push(match opts.zero {
        ZeroOffset::Index(_) => format!("zero offset at sample {start} (user choice)"),
        _ => format!(
            "zero offset at sample {start}: start of deviatoric loading (first rise above {} % of the deviator range)",
            LOADING_START_FRACTION * 100.0
        ),
    });
    let shift = |v: &mut Vec<f64>, v0: f64| {
        v.drain(..start);
        v.iter_mut().for_each(|x| *x -= v0);
    };
    let q0 = deviator_offset(q, start, opts.zero_stress, notes);
    shift(q, q0);
    for (k, v) in strains.into_iter().flatten().enumerate() {
        let v0 = v[start];
        if v0 != 0.0 {
            let name = ["axial strain", "radial strain", "volumetric strain"][k];
            notes.push(format!("{name} offset {v0:.4e} removed"));
        }
        shift(v, v0);
    }
}

/// The deviator offset to subtract (see [`zero_at`]), with a note on what the record carried
/// before loading. The level is the median up to `start`, not the start sample alone: that
/// sample is the last minimum, so on a noisy record it is a noise extreme.
fn deviator_offset(q: &[f64], start: usize, zero_stress: bool, notes: &mut Vec<String>) -> f64 {
    let q0 = median(&q[..=start]);
    let peak = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let share = if peak > 0.0 { 100.0 * q0 / peak } else { 0.0 };
    let se = MEDIAN_SE_FACTOR * noise_sd(q) / ((start + 1) as f64).sqrt();
    let before = format!(
        "deviator before loading {} ({share:.2} % of the peak)",
        show(q0, Dimension::Pressure)
    );
    let (offset, why) = if zero_stress {
        (q0, "removed: zero_stress requested".to_string())
    } else if q0 < -OFFSET_SIGNIFICANCE * se {
        (
            q0,
            "removed: negative beyond its noise, a load-cell offset".into(),
        )
    } else if q0 < 0.0 {
        let band = show(se, Dimension::Pressure);
        (
            0.0,
            format!("within its noise (standard error {band}): no offset removed"),
        )
    } else if q0 == 0.0 {
        (0.0, "nothing to remove".into())
    } else {
        (0.0, "kept: load the specimen carried".into())
    };
    notes.push(format!("{before} {why}"));
    offset
}

/// The index where deviatoric loading starts, or `None` for no zeroing.
pub(super) fn zero_index(q: &[f64], zero: ZeroOffset, ctx: &str) -> Result<Option<usize>> {
    match zero {
        ZeroOffset::None => Ok(None),
        ZeroOffset::Index(i) if i + 1 < q.len() => Ok(Some(i)),
        ZeroOffset::Index(i) => Err(Error::parameter(
            "zero",
            format!(
                "{ctx}: zero index {i} leaves fewer than 2 of the {} samples",
                q.len()
            ),
        )),
        ZeroOffset::Auto => {
            let (lo, hi) = q
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                    (l.min(v), h.max(v))
                });
            let threshold = q[0] + LOADING_START_FRACTION * (hi - lo);
            let Some(rise) = q.iter().position(|&v| v > threshold) else {
                return Ok(Some(0));
            };
            // The last minimum before the rise is where loading starts.
            let start = (0..=rise)
                .rev()
                .min_by(|&a, &b| q[a].total_cmp(&q[b]))
                .unwrap_or(0);
            Ok(Some(start.min(q.len() - 2)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_zero_is_the_last_minimum_before_the_rise() {
        // Seating wobble (range 100): the rise above q[0] + 2 is at index 5, the last minimum
        // before it at index 3.
        let q = [1.0, 1.5, 0.8, 0.5, 0.9, 10.0, 50.0, 100.0];
        assert_eq!(zero_index(&q, ZeroOffset::Auto, "t").unwrap(), Some(3));
        assert_eq!(zero_index(&q, ZeroOffset::None, "t").unwrap(), None);
        assert!(zero_index(&q, ZeroOffset::Index(7), "t").is_err());
    }

    #[test]
    fn a_negative_level_before_loading_is_an_offset_only_beyond_its_noise() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        // 20 samples before loading with noise sd 1, then a ramp to 1000.
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let noise = Normal::new(0.0, 1.0).unwrap();
        let mut record = |level: f64| -> Vec<f64> {
            let mut q: Vec<f64> = (0..20).map(|_| level + noise.sample(&mut rng)).collect();
            q.extend((1..=200).map(|i| 5.0 * i as f64 + noise.sample(&mut rng)));
            q
        };
        // The median of 20 samples has a standard error of about 0.28: a level of -0.2 is
        // noise, -5 (18 standard errors) an offset; asked for, even noise is removed.
        let mut notes = Vec::new();
        let quiet = record(-0.2);
        assert_eq!(deviator_offset(&quiet, 19, false, &mut notes), 0.0);
        assert!(notes[0].contains("within its noise"), "{notes:?}");
        assert_eq!(
            deviator_offset(&quiet, 19, true, &mut notes),
            median(&quiet[..20])
        );
        let tare = record(-5.0);
        let q0 = deviator_offset(&tare, 19, false, &mut notes);
        assert!((q0 + 5.0).abs() < 1.0, "{q0}");
        assert!(notes[2].contains("load-cell offset"), "{notes:?}");
    }
}
