//! Synthetic load-frame records: a documented generator for testing pipelines (the source study's
//! raw records are not public). See `docs/synth.md`.
//!
//! The shear-stage deviator stress q follows, in axial strain from the start of shear:
//! 1. crack closure: `q = E e^2 / (2 e_c)` up to `e_c` (concave up, slope rising to E);
//! 2. the linear portion, slope exactly E, up to `q = yield_fraction * q_peak`;
//! 3. pre-peak yielding, a parabola whose slope falls from E to 0 at the peak;
//! 4. post-peak softening, a half cosine down to `residual_fraction * q_peak`;
//! 5. a residual plateau.
//!
//! The peak obeys Mohr-Coulomb exactly before noise: `sigma1 = n sigma3 + UCS`,
//! `n = (f + sqrt(1 + f^2))^2`. Radial strain is `-nu q / E` (extension negative) minus
//! `dilatancy` times the inelastic axial strain (the strain beyond the linear portion's
//! line, zero up to yield); a dilatancy above 0.5 makes the specimen dilate as it yields, so
//! the volumetric strain (compaction positive) peaks before the stress does and falls through
//! the peak and the softening, as a brittle rock's. A hydrostatic stage (stage 1) ramps the
//! cell pressure before shear (stage 2). Noise is Gaussian on the load, seeded
//! (`Xoshiro256PlusPlus`).

use crate::error::{Error, Result};
use crate::record::{Channel, ChannelSource, Record, Specimen};
use crate::units::{INCH, LBF, PSI};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;

mod presets;
pub use presets::{PRESETS, preset, preset_readme, write_preset};

/// Parameters of one synthetic triaxial test.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthSpec {
    /// Unconfined compressive strength, Pa.
    pub ucs_pa: f64,
    /// Mohr-Coulomb friction coefficient f = tan(phi), dimensionless.
    pub friction_coefficient: f64,
    /// Young's modulus of the linear portion, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio of the linear portion, dimensionless.
    pub poisson_ratio: f64,
    /// Confining pressure sigma3 during shear, Pa.
    pub confining_pa: f64,
    /// Specimen diameter, m.
    pub diameter_m: f64,
    /// Specimen height, m.
    pub height_m: f64,
    /// Number of shear-stage rows.
    pub rows: usize,
    /// Number of hydrostatic-stage rows before shear (0: no hydrostatic stage).
    pub hydrostatic_rows: usize,
    /// Standard deviation of the load noise, as a fraction of the peak load.
    pub noise_fraction: f64,
    /// Seed of the noise generator.
    pub seed: u64,
    /// Axial strain of the crack-closure (concave-up) part, fraction.
    pub crack_closure_strain: f64,
    /// End of the linear portion, as a fraction of the peak deviator stress.
    pub yield_fraction: f64,
    /// Residual deviator stress as a fraction of the peak (1: a plateau, no softening).
    pub residual_fraction: f64,
    /// Axial strain over which the stress softens from peak to residual, fraction.
    pub softening_strain: f64,
    /// Length of the residual plateau in axial strain, fraction.
    pub residual_strain: f64,
    /// Radial extension per unit inelastic axial strain (dilatancy), dimensionless: above 0.5
    /// the inelastic strain increases the volume, below it compacts it.
    pub dilatancy: f64,
    /// Axial strain rate during shear, 1/s.
    pub strain_rate_per_s: f64,
}

impl Default for SynthSpec {
    /// Hydrostone (source study section 3.2) at 300 psi, 1 in x 2 in.
    fn default() -> Self {
        SynthSpec {
            ucs_pa: 5846.0 * PSI,
            friction_coefficient: 0.56,
            youngs_modulus_pa: 900_000.0 * PSI,
            poisson_ratio: 0.28,
            confining_pa: 300.0 * PSI,
            diameter_m: INCH,
            height_m: 2.0 * INCH,
            rows: 1500,
            hydrostatic_rows: 60,
            noise_fraction: 5e-4,
            seed: 1,
            crack_closure_strain: 8e-4,
            yield_fraction: 0.75,
            residual_fraction: 0.45,
            softening_strain: 4e-3,
            residual_strain: 4e-3,
            dilatancy: 1.0,
            strain_rate_per_s: 1e-5,
        }
    }
}

impl SynthSpec {
    /// Mohr-Coulomb slope n = (f + sqrt(1 + f^2))^2.
    pub fn n(&self) -> f64 {
        let f = self.friction_coefficient;
        (f + (1.0 + f * f).sqrt()).powi(2)
    }

    /// Peak axial stress sigma1 = n sigma3 + UCS, Pa.
    pub fn peak_axial_stress_pa(&self) -> f64 {
        self.n() * self.confining_pa + self.ucs_pa
    }

    /// Peak deviator stress sigma1 - sigma3, Pa.
    pub fn peak_deviator_pa(&self) -> f64 {
        self.peak_axial_stress_pa() - self.confining_pa
    }

    /// Specimen cross-section A0 = pi D^2 / 4, m^2.
    pub fn area_m2(&self) -> f64 {
        std::f64::consts::PI * self.diameter_m * self.diameter_m / 4.0
    }

    /// Checks that the parameters give a valid curve; errors name the parameter.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("ucs", self.ucs_pa),
            ("modulus", self.youngs_modulus_pa),
            ("diameter", self.diameter_m),
            ("height", self.height_m),
            ("crack_closure_strain", self.crack_closure_strain),
            ("softening_strain", self.softening_strain),
            ("strain_rate", self.strain_rate_per_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::parameter(
                    name,
                    format!("must be positive and finite, got {v}"),
                ));
            }
        }
        let ranges = [
            ("friction", self.friction_coefficient, 0.0, 10.0),
            ("poisson", self.poisson_ratio, 0.0, 0.5),
            ("confining", self.confining_pa, 0.0, f64::MAX),
            ("noise", self.noise_fraction, 0.0, 0.1),
            ("yield_fraction", self.yield_fraction, 0.0, 1.0),
            ("residual_fraction", self.residual_fraction, 0.0, 1.0),
            ("residual_strain", self.residual_strain, 0.0, 1.0),
            ("dilatancy", self.dilatancy, 0.0, 10.0),
        ];
        for (name, v, lo, hi) in ranges {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(Error::parameter(
                    name,
                    format!("must lie in [{lo}, {hi}], got {v}"),
                ));
            }
        }
        if self.rows < 20 {
            return Err(Error::parameter(
                "rows",
                format!("need at least 20 shear rows, got {}", self.rows),
            ));
        }
        let closure_stress = self.youngs_modulus_pa * self.crack_closure_strain / 2.0;
        if closure_stress >= self.yield_fraction * self.peak_deviator_pa() {
            return Err(Error::parameter(
                "crack_closure_strain",
                "the crack-closure part reaches the end of the linear portion; use a smaller strain",
            ));
        }
        Ok(())
    }

    /// Ends of the five shear segments in axial strain from the start of shear, fraction.
    fn breakpoints(&self) -> [f64; 5] {
        let e = self.youngs_modulus_pa;
        let qp = self.peak_deviator_pa();
        let qc = e * self.crack_closure_strain / 2.0;
        let qy = self.yield_fraction * qp;
        let ec = self.crack_closure_strain;
        let ey = ec + (qy - qc) / e;
        let ep = ey + 2.0 * (qp - qy) / e;
        let es = ep + self.softening_strain;
        [ec, ey, ep, es, es + self.residual_strain]
    }

    /// Deviator stress at shear strain `x`, Pa (before noise).
    pub fn deviator_at(&self, x: f64) -> f64 {
        let e = self.youngs_modulus_pa;
        let qp = self.peak_deviator_pa();
        let [ec, ey, ep, es, _] = self.breakpoints();
        let qc = e * ec / 2.0;
        let qy = self.yield_fraction * qp;
        let qr = self.residual_fraction * qp;
        if x <= ec {
            e * x * x / (2.0 * ec)
        } else if x <= ey {
            qc + e * (x - ec)
        } else if x <= ep {
            let d = ep - ey;
            let u = x - ey;
            qy + e * u - e * u * u / (2.0 * d)
        } else if x <= es {
            qr + (qp - qr) * (1.0 + (std::f64::consts::PI * (x - ep) / (es - ep)).cos()) / 2.0
        } else {
            qr
        }
    }

    /// Shear strains sampled: each segment gets rows in proportion to its length and ends
    /// exactly on its breakpoint (so the peak is a sample).
    fn shear_strains(&self) -> Vec<f64> {
        let ends = self.breakpoints();
        let total = ends[4];
        let mut out = vec![0.0];
        let mut start = 0.0;
        for end in ends {
            let n = ((self.rows as f64 * (end - start) / total).round() as usize).max(2);
            out.extend((1..=n).map(|k| start + (end - start) * k as f64 / n as f64));
            start = end;
        }
        out
    }

    /// Start (`ec`) and end (`ey`) of the linear portion, in shear strain.
    pub fn linear_portion(&self) -> (f64, f64) {
        let b = self.breakpoints();
        (b[0], b[1])
    }

    /// Inelastic axial strain at shear strain `x`: how far `x` lies beyond the linear
    /// portion's line `q = q_c + E (x - e_c)` at the stress it carries. Zero up to yield; it
    /// grows through yielding and faster still as the stress softens (the elastic strain
    /// recovers while the specimen keeps shortening).
    pub fn inelastic_strain(&self, x: f64) -> f64 {
        let [ec, ey, ..] = self.breakpoints();
        if x <= ey {
            return 0.0;
        }
        let e = self.youngs_modulus_pa;
        x - ec - (self.deviator_at(x) - e * ec / 2.0) / e
    }
}

/// One generated sample, SI.
struct Sample {
    time: f64,
    force: f64,
    displacement: f64,
    confining: f64,
    radial_strain: f64,
    stage: f64,
}

fn samples(spec: &SynthSpec) -> Vec<Sample> {
    let e = spec.youngs_modulus_pa;
    let nu = spec.poisson_ratio;
    let hydro_strain = |p: f64| p * (1.0 - 2.0 * nu) / e;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(spec.seed);
    let sd = spec.noise_fraction * spec.peak_deviator_pa() * spec.area_m2();
    let noise = Normal::new(0.0, sd)
        .unwrap_or_else(|_| Normal::new(0.0, 0.0).expect("zero spread is valid"));
    let ramp_s = 60.0;
    let mut out = Vec::new();
    for k in 0..spec.hydrostatic_rows {
        let frac = k as f64 / spec.hydrostatic_rows as f64;
        let p = spec.confining_pa * frac;
        out.push(Sample {
            time: ramp_s * frac,
            force: noise.sample(&mut rng),
            displacement: hydro_strain(p) * spec.height_m,
            confining: p,
            radial_strain: hydro_strain(p),
            stage: 1.0,
        });
    }
    let e0 = hydro_strain(spec.confining_pa);
    let t0 = if spec.hydrostatic_rows > 0 {
        ramp_s
    } else {
        0.0
    };
    for x in spec.shear_strains() {
        let q = spec.deviator_at(x);
        out.push(Sample {
            time: t0 + x / spec.strain_rate_per_s,
            force: q * spec.area_m2() + noise.sample(&mut rng),
            displacement: (e0 + x) * spec.height_m,
            confining: spec.confining_pa,
            radial_strain: e0 - nu * q / e - spec.dilatancy * spec.inelastic_strain(x),
            stage: 2.0,
        });
    }
    out
}

/// The synthetic test as a canonical SI record: the channels of the load-frame file
/// (time, axial force, axial displacement, confining pressure, radial strain, stage) plus
/// deviator stress F/A0 and axial strain d/L0, as the importer derives them.
pub fn synth_record(spec: &SynthSpec) -> Record {
    let s = samples(spec);
    let column = |f: fn(&Sample) -> f64| s.iter().map(f).collect::<Vec<f64>>();
    let area = spec.area_m2();
    let mut record = Record {
        source: format!("synthetic (seed {})", spec.seed),
        specimen: Specimen {
            diameter_m: Some(spec.diameter_m),
            height_m: Some(spec.height_m),
            membrane_thickness_m: None,
        },
        confining_pressure_pa: Some(spec.confining_pa),
        ..Record::default()
    };
    let channels = [
        (Channel::Time, column(|s| s.time)),
        (Channel::AxialForce, column(|s| s.force)),
        (Channel::AxialDisplacement, column(|s| s.displacement)),
        (Channel::ConfiningPressure, column(|s| s.confining)),
        (Channel::RadialStrain, column(|s| s.radial_strain)),
        (Channel::Stage, column(|s| s.stage)),
        (
            Channel::DeviatorStress,
            column(|s| s.force).iter().map(|f| f / area).collect(),
        ),
        (
            Channel::AxialStrain,
            column(|s| s.displacement)
                .iter()
                .map(|d| d / spec.height_m)
                .collect(),
        ),
    ];
    for (channel, values) in channels {
        record.channels.insert(channel, values);
        record.provenance.push(ChannelSource {
            channel,
            column: "simulated".into(),
            unit: channel.dimension().map_or("", |d| d.si_symbol()).into(),
            reason: "triax::labdata::synth generator".into(),
        });
    }
    record
        .conventions
        .push("compression positive; radial extension negative".into());
    record
        .conventions
        .push("axial_force is the piston (deviatoric) load: deviator = F/A0".into());
    record
}

/// The load-frame style text file: metadata block, then a tab-separated table with time (s),
/// load (lbf), displacement (in), confining (psi), radial strain (%) and stage.
pub fn write_load_frame_file(spec: &SynthSpec) -> String {
    let mut out = String::new();
    out.push_str(
        "# GENERATED synthetic load-frame record (triax::labdata::synth); not measured data\n",
    );
    out.push_str(&format!(
        "Specimen ID: synthetic-{}psi-seed{}\n",
        fmt_g(spec.confining_pa / PSI),
        spec.seed
    ));
    out.push_str(&format!("Diameter: {} in\n", fmt_g(spec.diameter_m / INCH)));
    out.push_str(&format!("Height: {} in\n", fmt_g(spec.height_m / INCH)));
    out.push_str(&format!(
        "Confining pressure: {} psi\n",
        fmt_g(spec.confining_pa / PSI)
    ));
    out.push_str(&format!("Strain rate: {:e} 1/s\n", spec.strain_rate_per_s));
    out.push_str(&format!(
        "Generator: UCS {} psi, f {}, E {} psi, nu {}, noise {}, seed {}\n",
        fmt_g(spec.ucs_pa / PSI),
        spec.friction_coefficient,
        fmt_g(spec.youngs_modulus_pa / PSI),
        spec.poisson_ratio,
        spec.noise_fraction,
        spec.seed
    ));
    out.push_str(
        "Time (s)\tLoad (lbf)\tDisplacement (in)\tConfining (psi)\tRadial Strain (%)\tStage\n",
    );
    for s in samples(spec) {
        out.push_str(&format!(
            "{:.3}\t{:.4}\t{:.9}\t{:.4}\t{:.7}\t{}\n",
            s.time,
            s.force / LBF,
            s.displacement / INCH,
            s.confining / PSI,
            s.radial_strain * 100.0,
            s.stage
        ));
    }
    out
}

/// A number without trailing zeros (`300`, `0.5`).
fn fmt_g(v: f64) -> String {
    let t = format!("{v:.6}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deviator stress and volumetric strain `ea + 2 er` (compaction positive) of the shear
    /// stage, noiseless.
    fn shear_stage(spec: &SynthSpec) -> (Vec<f64>, Vec<f64>) {
        let record = synth_record(&SynthSpec {
            noise_fraction: 0.0,
            ..spec.clone()
        });
        let channel = |c| record.channel(c).unwrap();
        let (q, ea, er) = (
            channel(Channel::DeviatorStress),
            channel(Channel::AxialStrain),
            channel(Channel::RadialStrain),
        );
        let stage = channel(Channel::Stage);
        let rows = (0..q.len()).filter(|&i| stage[i] == 2.0);
        rows.map(|i| (q[i], ea[i] + 2.0 * er[i])).unzip()
    }

    fn largest(values: &[f64]) -> usize {
        (0..values.len())
            .max_by(|&a, &b| values[a].total_cmp(&values[b]))
            .unwrap()
    }

    #[test]
    fn brittle_presets_compact_then_dilate_through_the_peak_and_the_softening() {
        for name in ["hydrostone", "layered_half_in"] {
            for (file, spec) in preset(name).unwrap() {
                let (q, ev) = shear_stage(&spec);
                let (peak, most) = (largest(&q), largest(&ev));
                // Compaction up to a reversal between yield (the onset of dilatancy) and the
                // peak stress.
                let reversal = q[most] / q[peak];
                assert!(
                    most < peak && reversal > spec.yield_fraction && reversal < 0.95,
                    "{file}: reversal at {reversal} of the peak"
                );
                // From there the volume only grows, through the peak and the softening...
                let rises = ev[most..].windows(2).filter(|w| w[1] > w[0]).count();
                assert_eq!(rises, 0, "{file}: compacts again after the reversal");
                // ...and the specimen ends dilated beyond its initial volume by more than it
                // had compacted.
                let end = *ev.last().unwrap();
                assert!(
                    end < -ev[most],
                    "{file}: {end} at the end, {} at most",
                    ev[most]
                );
            }
        }
    }

    #[test]
    fn the_inelastic_strain_is_zero_to_yield_and_grows_after() {
        let spec = SynthSpec::default();
        let (_, yield_end) = spec.linear_portion();
        let [.., peak, softened, end] = spec.breakpoints();
        assert_eq!(spec.inelastic_strain(0.5 * yield_end), 0.0);
        assert_eq!(spec.inelastic_strain(yield_end), 0.0);
        // At the peak the yielding parabola has left half its strain behind the line:
        // u - (q_p - q_y)/E with u = 2 (q_p - q_y)/E.
        let half = (spec.peak_deviator_pa() * (1.0 - spec.yield_fraction)) / spec.youngs_modulus_pa;
        assert!((spec.inelastic_strain(peak) - half).abs() < 1e-12 * half);
        // On the residual plateau it grows one for one with the axial strain.
        let plateau = spec.inelastic_strain(end) - spec.inelastic_strain(softened);
        assert!((plateau - (end - softened)).abs() < 1e-12);
    }
}
