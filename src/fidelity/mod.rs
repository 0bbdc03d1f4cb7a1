//! `triax fidelity`: one triaxial scene at a ladder of numerical settings, one axis at a time
//! around a base (resolution, strain rate, density scaling, damping, timestep safety, lateral
//! boundary, the presets), each against the reference (the most accurate setting), over
//! several packings. Every run is the scene's test through [`crate::scene::triaxial`], its
//! curve reduced and measured by the scene's analysis profile (the lab curves' code), the
//! runs queued on the caller's pool by [`crate::study::runner`]. [`table`] aggregates and
//! writes `fidelity.csv`, `fidelity.md` and `fidelity.svg`.

pub mod table;

use crate::analysis::select::{poisson_ratio, youngs_modulus};
use crate::error::{Error, Result};
use crate::progress::Observer;
use crate::scene::triaxial::fidelity::{Fidelity, Preset, resolution};
use crate::scene::triaxial::genesis::PackingCache;
use crate::scene::triaxial::spec::{LateralBoundary, TriaxialSpec};
use crate::study::runner::{run_jobs, run_test};
use std::fmt;
use std::str::FromStr;

/// One axis of the ladder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Specimen diameter over mean particle diameter.
    Resolution,
    /// Axial strain rate (and the inertial number it implies).
    Rate,
    /// Density (inertial mass) scaling.
    Density,
    /// Local damping coefficient.
    Damping,
    /// Timestep safety factor.
    Safety,
    /// Rigid servo wall against membrane.
    Lateral,
    /// The named presets.
    Presets,
}

impl Axis {
    /// Every axis, in table order.
    pub const ALL: [Axis; 7] = [
        Axis::Resolution,
        Axis::Rate,
        Axis::Density,
        Axis::Damping,
        Axis::Safety,
        Axis::Lateral,
        Axis::Presets,
    ];

    /// The axis name used by `--axes` and in the table.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Resolution => "resolution",
            Axis::Rate => "rate",
            Axis::Density => "density",
            Axis::Damping => "damping",
            Axis::Safety => "safety",
            Axis::Lateral => "lateral",
            Axis::Presets => "presets",
        }
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Axis {
    type Err = Error;

    fn from_str(s: &str) -> Result<Axis> {
        Axis::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Axis::ALL.iter().map(|a| a.name()).collect();
                Error::parameter(
                    "axes",
                    format!("unknown axis `{s}` (valid: {})", names.join(", ")),
                )
            })
    }
}

/// One setting of the ladder: a name and the override it applies to the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// `base`, `reference` or the axis name.
    pub axis: String,
    /// What differs from the base (e.g. `D/d 14`, `rate 5/s`).
    pub label: String,
    /// The override.
    pub fidelity: Fidelity,
}

/// The ladder: the base, the reference, and the settings along the axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Ladder {
    /// Settings in table order; the first is the base and the second the reference.
    pub settings: Vec<Setting>,
}

impl Ladder {
    /// A ladder around `base` against `reference`, with `steps` along each axis.
    pub fn new(base: Fidelity, reference: Fidelity, steps: Vec<(Axis, String, Fidelity)>) -> Self {
        let mut settings = vec![
            Setting {
                axis: "base".into(),
                label: "base".into(),
                fidelity: base,
            },
            Setting {
                axis: "reference".into(),
                label: "reference".into(),
                fidelity: reference,
            },
        ];
        settings.extend(steps.into_iter().map(|(axis, label, fidelity)| Setting {
            axis: axis.name().into(),
            label,
            fidelity,
        }));
        Ladder { settings }
    }

    /// The standard ladder: base `balanced`, reference `accurate`, and along each of `axes`:
    /// D/d 8, 12; the base rate x2, /2, /4 and the reference's x2, /2 (its own rate check);
    /// density scale 10, 100; damping 0.3, 0.5; timestep safety 0.5, 0.95; servo and membrane;
    /// the three presets.
    pub fn standard(axes: &[Axis]) -> Self {
        let base = Preset::Balanced.fidelity();
        let reference = Preset::Accurate.fidelity();
        let steps = axes
            .iter()
            .flat_map(|&axis| {
                axis_steps(axis, base, reference)
                    .into_iter()
                    .map(move |(label, f)| (axis, label, f))
            })
            .collect();
        Ladder::new(base, reference, steps)
    }
}

/// The standard settings along one axis around `base` (the rate axis also around
/// `reference`), labelled.
fn axis_steps(axis: Axis, base: Fidelity, reference: Fidelity) -> Vec<(String, Fidelity)> {
    let at_rate = |f: Fidelity, factor: f64| {
        let rate = f.strain_rate.expect("every preset sets the strain rate") * factor;
        (
            rate,
            Fidelity {
                strain_rate: Some(rate),
                ..f
            },
        )
    };
    match axis {
        Axis::Resolution => [8.0, 12.0]
            .map(|r| {
                let f = Fidelity {
                    resolution: Some(r),
                    ..base
                };
                (format!("D/d {r}"), f)
            })
            .to_vec(),
        Axis::Rate => {
            let mut steps = Vec::new();
            for f in [2.0, 0.5, 0.25] {
                let (rate, setting) = at_rate(base, f);
                steps.push((format!("rate {rate}/s"), setting));
            }
            for f in [2.0, 0.5] {
                let (rate, setting) = at_rate(reference, f);
                steps.push((format!("reference at {rate}/s"), setting));
            }
            steps
        }
        Axis::Density => [10.0, 100.0]
            .map(|d| {
                let f = Fidelity {
                    density_scale: Some(d),
                    ..base
                };
                (format!("density x{d}"), f)
            })
            .to_vec(),
        Axis::Damping => [0.3, 0.5]
            .map(|d| {
                let f = Fidelity {
                    damping: Some(d),
                    ..base
                };
                (format!("damping {d}"), f)
            })
            .to_vec(),
        Axis::Safety => [0.5, 0.95]
            .map(|s| {
                let f = Fidelity {
                    timestep_safety: Some(s),
                    ..base
                };
                (format!("safety {s}"), f)
            })
            .to_vec(),
        Axis::Lateral => [
            ("servo", LateralBoundary::Servo),
            ("membrane", LateralBoundary::Membrane),
        ]
        .map(|(name, l)| {
            let f = Fidelity {
                lateral: Some(l),
                ..base
            };
            (name.to_string(), f)
        })
        .to_vec(),
        Axis::Presets => Preset::ALL
            .iter()
            .map(|p| (format!("preset {p}"), p.fidelity()))
            .collect(),
    }
}

/// One run: a setting's spec at one packing seed, and what it measured or why it failed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Index into the unique specs ([`Outcome::specs`]).
    pub spec: usize,
    /// Packing seed.
    pub seed: u64,
    /// The measurements, or the error message of a failed run.
    pub metrics: std::result::Result<Metrics, String>,
}

/// What one run measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Particles.
    pub particles: usize,
    /// Consolidation and shearing steps.
    pub steps: u64,
    /// Wall-clock time of consolidation, shearing and analysis (genesis excluded: it is
    /// cached per packing, as in a calibration), s.
    pub wall_time_s: f64,
    /// Peak deviator stress, Pa.
    pub peak_deviator_pa: f64,
    /// Young's modulus (first of linear_auto, tangent_50, secant_50), Pa.
    pub youngs_modulus_pa: Option<f64>,
    /// Poisson's ratio (same method order).
    pub poisson_ratio: Option<f64>,
    /// Largest inertial number over shearing.
    pub inertial_number_max: f64,
}

/// Everything the ladder ran.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The ladder.
    pub ladder: Ladder,
    /// The distinct specs (settings that resolve to the same spec share one).
    pub specs: Vec<TriaxialSpec>,
    /// For each setting, its index into `specs`.
    pub setting_spec: Vec<usize>,
    /// The packing seeds: the scene's seed, +1, +2...
    pub seeds: Vec<u64>,
    /// Every run, spec-major then seed.
    pub runs: Vec<RunResult>,
}

/// A relative cost estimate (steps x particles) used to start long runs first.
fn cost_estimate(spec: &TriaxialSpec) -> f64 {
    let r = spec.radius_range_m.0 + spec.radius_range_m.1;
    // Steps ~ 1 / (rate dt), dt ~ sqrt(m / k) ~ r^1.5 sqrt(density scale) safety.
    spec.particles as f64
        / (spec.strain_rate
            * r.powf(1.5)
            * spec.numerics.density_scale.sqrt()
            * spec.numerics.timestep_safety)
}

/// Runs `ladder` on `scene` over `packings` seeds, each run on one worker of `pool`, long
/// runs first; `observer` hears the runs done. Results do not depend on the pool size (wall
/// times aside).
pub fn run_ladder(
    scene: &TriaxialSpec,
    ladder: Ladder,
    packings: usize,
    pool: &rayon::ThreadPool,
    observer: &dyn Observer,
) -> Result<Outcome> {
    if packings == 0 {
        return Err(Error::parameter("packings", "must be at least 1"));
    }
    let mut specs: Vec<TriaxialSpec> = Vec::new();
    let mut setting_spec = Vec::new();
    for s in &ladder.settings {
        let mut spec = s
            .fidelity
            .apply(scene)
            .map_err(|e| Error::parameter(format!("setting `{}`", s.label), e.to_string()))?;
        spec.numerics.threads = 1;
        let index = match specs.iter().position(|x| *x == spec) {
            Some(i) => i,
            None => {
                specs.push(spec);
                specs.len() - 1
            }
        };
        setting_spec.push(index);
    }
    let seeds: Vec<u64> = (0..packings as u64).map(|k| scene.seed + k).collect();
    let jobs: Vec<(usize, u64)> = (0..specs.len())
        .flat_map(|i| seeds.iter().map(move |&s| (i, s)))
        .collect();
    let packing_cache = PackingCache::default();
    observer.start(jobs.len() as u64, "runs");
    let runs = run_jobs(
        pool,
        &jobs,
        |&(i, _)| cost_estimate(&specs[i]),
        observer,
        |&(i, seed)| RunResult {
            spec: i,
            seed,
            metrics: run_one(&specs[i], seed, &packing_cache).map_err(|e| e.to_string()),
        },
    );
    observer.finish("");
    Ok(Outcome {
        ladder,
        specs,
        setting_spec,
        seeds,
        runs,
    })
}

fn run_one(spec: &TriaxialSpec, seed: u64, packings: &PackingCache) -> Result<Metrics> {
    let outcome = run_test(spec, seed, packings).map_err(|e| {
        Error::analysis(
            format!(
                "fidelity run (D/d {:.2}, rate {}/s, seed {seed})",
                resolution(spec),
                spec.strain_rate
            ),
            e.to_string(),
        )
    })?;
    let test = &outcome.properties;
    let s = &outcome.summary;
    Ok(Metrics {
        particles: s.particles,
        steps: s.steps,
        wall_time_s: s.wall_time_s - s.genesis.wall_time_s,
        peak_deviator_pa: test.peak.deviator_stress_pa,
        youngs_modulus_pa: youngs_modulus(test),
        poisson_ratio: poisson_ratio(test),
        inertial_number_max: s.inertial_number_max,
    })
}

#[cfg(test)]
mod tests {
    use super::table::{Stat, csv, markdown, table};
    use super::*;
    use crate::progress::Silent;

    fn tiny() -> TriaxialSpec {
        let text = crate::scene::triaxial::tests::TINY;
        crate::scene::triaxial::read_scene(std::path::Path::new("tiny.toml"), text).unwrap()
    }

    /// The tiny scene's default settings against half its rate, plus the same slow rate and
    /// a damping step: three distinct specs.
    fn small_ladder() -> Ladder {
        let base = Fidelity::default();
        let slow = Fidelity {
            strain_rate: Some(10.0),
            ..base
        };
        let damped = Fidelity {
            damping: Some(0.5),
            ..base
        };
        let steps = vec![
            (Axis::Rate, "rate 10/s".into(), slow),
            (Axis::Damping, "damping 0.5".into(), damped),
        ];
        Ladder::new(base, slow, steps)
    }

    #[test]
    fn the_table_holds_the_error_arithmetic_of_its_runs() {
        let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
        let outcome = run_ladder(&tiny(), small_ladder(), 2, &pool, &Silent).unwrap();
        // base, reference (= rate 10/s), damping 0.5: three distinct specs, two seeds each.
        assert_eq!(outcome.specs.len(), 3);
        assert_eq!(outcome.setting_spec, vec![0, 1, 1, 2]);
        assert_eq!(outcome.seeds, vec![3, 4]);
        assert_eq!(outcome.runs.len(), 6);
        let peak = |spec: usize, seed: u64| {
            let r = outcome
                .runs
                .iter()
                .find(|r| r.spec == spec && r.seed == seed)
                .unwrap();
            r.metrics.as_ref().unwrap().peak_deviator_pa
        };
        let t = table(&outcome).unwrap();
        // The reference against itself: exactly zero, no scatter.
        let zero = t.rows[1].peak_error.unwrap();
        assert_eq!((zero.mean, zero.sd), (0.0, Some(0.0)));
        assert_eq!(t.rows[2].same_as.as_deref(), Some("reference"));
        // The base's error by hand: per seed base / reference - 1, then mean and SD.
        let e: Vec<f64> = [3, 4]
            .iter()
            .map(|&s| peak(0, s) / peak(1, s) - 1.0)
            .collect();
        let expected = Stat::of(&e).unwrap();
        let got = t.rows[0].peak_error.unwrap();
        // Same operations in the same order: equal to rounding.
        assert!((got.mean - expected.mean).abs() < 1e-15);
        assert!((got.sd.unwrap() - (e[0] - e[1]).abs() / 2f64.sqrt()).abs() < 1e-12);
        // Base -> reference halves the rate: one halving, (slow - fast) / fast = the same
        // ratios as the error.
        assert_eq!(t.rate_halvings.len(), 1);
        let h = &t.rate_halvings[0];
        assert_eq!(
            (h.from.as_str(), h.to.as_str(), h.from_rate),
            ("base", "reference", 20.0)
        );
        let change: Vec<f64> = [3, 4]
            .iter()
            .map(|&s| peak(1, s) / peak(0, s) - 1.0)
            .collect();
        assert!((h.peak_change.unwrap().mean - Stat::of(&change).unwrap().mean).abs() < 1e-15);
        // The reference has no error, so it is on the front; a duplicate row never is.
        assert!(t.rows[1].pareto && !t.rows[2].pareto);
        assert!(
            t.rows
                .iter()
                .all(|r| r.packings == 2 && r.wall_time_s.is_some())
        );
        let text = csv(&t);
        assert_eq!(text.lines().count(), 1 + t.rows.len());
        assert!(
            text.lines()
                .nth(3)
                .unwrap()
                .starts_with("rate,rate 10/s,reference,")
        );
        let md = markdown(&t, "triax fidelity tiny.toml");
        assert!(md.contains("| rate | rate 10/s (= reference) |"), "{md}");
    }

    #[test]
    fn axes_parse_by_name_and_unknown_ones_list_the_valid() {
        assert_eq!("rate".parse::<Axis>().unwrap(), Axis::Rate);
        let err = "speed".parse::<Axis>().unwrap_err().to_string();
        assert!(
            err.contains("speed") && err.contains("resolution, rate"),
            "{err}"
        );
        let ladder = Ladder::standard(&[Axis::Rate]);
        let labels: Vec<&str> = ladder.settings.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "base",
                "reference",
                "rate 20/s",
                "rate 5/s",
                "rate 2.5/s",
                "reference at 5/s",
                "reference at 1.25/s"
            ]
        );
    }
}
