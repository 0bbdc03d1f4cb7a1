//! Integration tests of `triax::analysis`: envelopes against published peak tables, the
//! reduction and property formulas against hand calculations, and bad or extreme input.

mod envelope;
mod extreme;
mod properties;
mod reduce;

use triax::analysis::result::Curve;

/// A curve through the given (strain, deviator Pa) samples, no radial strain.
pub fn curve(points: &[(f64, f64)], sigma3: f64) -> Curve {
    Curve {
        source: "synthetic".into(),
        confining_pressure_pa: sigma3,
        axial_strain: points.iter().map(|p| p.0).collect(),
        deviator_stress_pa: points.iter().map(|p| p.1).collect(),
        radial_strain: None,
        volumetric_strain: None,
        corrections: Vec::new(),
    }
}

/// Samples a piecewise-linear function of strain through `knots` at `n` equal steps.
pub fn sample(knots: &[(f64, f64)], n: usize) -> Vec<(f64, f64)> {
    let (e0, e1) = (knots[0].0, knots[knots.len() - 1].0);
    (0..=n)
        .map(|k| {
            let e = e0 + (e1 - e0) * k as f64 / n as f64;
            let seg = knots.windows(2).find(|w| e <= w[1].0).unwrap_or(&knots[knots.len() - 2..]);
            let t = (e - seg[0].0) / (seg[1].0 - seg[0].0);
            (e, seg[0].1 + t * (seg[1].1 - seg[0].1))
        })
        .collect()
}
