//! A TEST DOUBLE for the DEM: a closed-form map from parallel-bond micro-properties to a
//! stress-strain curve, for testing the calibration loop without the DEM. It is not a rock
//! model and its numbers mean nothing physically; the CLI offers it only as
//! `--model surrogate`, labelled for testing.
//!
//! It obeys the exact invariances of the linear + parallel-bond model (reference dem.md 3.4):
//! - peaks are homogeneous of degree one in (bond strengths, sigma3) and independent of the
//!   stiffnesses: sigma1 = sigma3 + U sqrt(1 + m sigma3 / U), a Hoek-Brown-like curved
//!   envelope with U = sigma_n F(tau/sigma, mu) and m = M(tau/sigma, mu);
//! - E is linear in the contact moduli E_c = kn/(4 R) and E_bond = pb_kn 2 R lambda^2
//!   (so with k proportional to R, scaling all lengths changes nothing);
//! - Poisson's ratio depends on kn/ks only;
//! - each packing seed scales the peak by a fixed factor within +-1 % (packing scatter).
//!
//! The curve itself is drawn by [`crate::labdata::synth`], then reduced and measured by the
//! spec's analysis profile, so it goes through the same analysis as the lab data.

use super::model::{ModelRun, TriaxialModel};
use crate::analysis::properties::test_properties;
use crate::analysis::reduce::reduce;
use crate::error::{Error, Result};
use crate::labdata::synth::{SynthSpec, synth_record};
use crate::scene::triaxial::spec::TriaxialSpec;

/// Relative half-width of the seed-dependent peak scatter.
const PEAK_SCATTER: f64 = 0.01;

/// The closed-form stand-in model (see the module documentation).
#[derive(Debug, Clone, Copy, Default)]
pub struct Surrogate;

/// What the surrogate predicts for one scene, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurrogateResponse {
    /// Envelope intercept U, Pa.
    pub ucs_pa: f64,
    /// Envelope curvature constant m, dimensionless.
    pub m: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
}

impl SurrogateResponse {
    /// Peak sigma1 at `sigma3_pa` before packing scatter, Pa.
    pub fn peak_sigma1_pa(&self, sigma3_pa: f64) -> f64 {
        sigma3_pa + self.ucs_pa * (1.0 + self.m * sigma3_pa / self.ucs_pa).sqrt()
    }
}

impl Surrogate {
    /// The closed-form response of the specimen's bottom-layer material.
    pub fn response(spec: &TriaxialSpec) -> Result<SurrogateResponse> {
        let material = spec
            .layers
            .first()
            .and_then(|l| spec.materials.get(l.material))
            .ok_or_else(|| Error::parameter("materials", "the scene has no material"))?;
        let pb = material.parallel_bond.as_ref().ok_or_else(|| {
            Error::parameter(
                format!("materials.{}.parallel_bond", material.material.name),
                "the surrogate needs a bonded material",
            )
        })?;
        let ratio = pb.shear_strength_pa / pb.normal_strength_pa;
        let mu = material.material.friction;
        let strength_factor = (2.0 * ratio / (1.0 + ratio)).powf(0.6) * (0.8 + 0.36 * mu);
        let n0 = 1.0 + 2.5 * mu.powf(0.7) * ratio.powf(0.4);
        let radius = 0.5 * (spec.radius_range_m.0 + spec.radius_range_m.1);
        let e_ball = material.material.kn / (4.0 * radius);
        let e_bond = pb.kn * 2.0 * radius * pb.radius_multiplier.powi(2);
        let kn_over_ks = material.material.kn / material.material.ks;
        Ok(SurrogateResponse {
            ucs_pa: pb.normal_strength_pa * strength_factor,
            m: 2.0 * (n0 - 1.0),
            youngs_modulus_pa: 0.45 * (e_ball + e_bond),
            poisson_ratio: 0.05 + 0.4 * (kn_over_ks - 1.0) / (kn_over_ks + 4.0),
        })
    }
}

/// A fixed factor in [1 - PEAK_SCATTER, 1 + PEAK_SCATTER] from the seed (SplitMix64).
fn scatter_factor(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    let unit = (z >> 11) as f64 / (1u64 << 53) as f64;
    1.0 + PEAK_SCATTER * (2.0 * unit - 1.0)
}

impl TriaxialModel for Surrogate {
    fn name(&self) -> &'static str {
        "surrogate"
    }

    fn run(&self, spec: &TriaxialSpec, confining_pa: f64, seed: u64) -> Result<ModelRun> {
        let start = std::time::Instant::now();
        let r = Surrogate::response(spec)?;
        let q = (r.peak_sigma1_pa(confining_pa) - confining_pa) * scatter_factor(seed);
        // friction 0 makes synth's Mohr-Coulomb peak sigma1 = sigma3 + UCS, so its "UCS" is
        // the deviator peak we want at this confining pressure.
        let synth = SynthSpec {
            ucs_pa: q,
            friction_coefficient: 0.0,
            youngs_modulus_pa: r.youngs_modulus_pa,
            poisson_ratio: r.poisson_ratio,
            confining_pa,
            diameter_m: spec.diameter_m,
            height_m: spec.height_m,
            rows: 400,
            hydrostatic_rows: 0,
            noise_fraction: 0.0,
            seed,
            ..SynthSpec::default()
        };
        synth.validate()?;
        let mut record = synth_record(&synth);
        record.source = format!("surrogate sigma3={confining_pa:.0} Pa seed={seed}");
        let curve = reduce(&record, &spec.analysis.reduce)?;
        let properties = test_properties(&curve, &spec.analysis.properties)?;
        Ok(ModelRun {
            curve,
            properties,
            wall_time_s: start.elapsed().as_secs_f64(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scatter_stays_within_one_percent_and_depends_on_the_seed() {
        let f: Vec<f64> = (0..64).map(scatter_factor).collect();
        assert!(f.iter().all(|x| (x - 1.0).abs() <= PEAK_SCATTER));
        assert!(f.windows(2).any(|w| w[0] != w[1]));
    }

    #[test]
    fn envelope_is_homogeneous_of_degree_one() {
        // sigma1(s U, s sigma3) = s sigma1(U, sigma3): scale strengths and sigma3 together.
        let r = SurrogateResponse {
            ucs_pa: 40e6,
            m: 3.0,
            youngs_modulus_pa: 1e10,
            poisson_ratio: 0.25,
        };
        let scaled = SurrogateResponse {
            ucs_pa: 2.5 * r.ucs_pa,
            ..r
        };
        let a = r.peak_sigma1_pa(5e6);
        let b = scaled.peak_sigma1_pa(2.5 * 5e6);
        assert!((b / a - 2.5).abs() < 1e-12);
    }
}
