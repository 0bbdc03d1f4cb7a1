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
        ..Curve::default()
    }
}

/// Walks the polyline through `knots` (strain, value), `per_segment` equal steps per segment;
/// strain need not be monotonic (unload-reload loops).
pub fn path(knots: &[(f64, f64)], per_segment: usize) -> Vec<(f64, f64)> {
    let mut out = vec![knots[0]];
    for w in knots.windows(2) {
        for k in 1..=per_segment {
            let t = k as f64 / per_segment as f64;
            out.push((
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            ));
        }
    }
    out
}
