//! Fidelity: the numerical settings that trade speed for accuracy (resolution, strain rate,
//! density scaling, damping, timestep safety, lateral boundary) as one override of a resolved
//! [`TriaxialSpec`], and the named presets `fast`, `balanced`, `accurate` built from it.
//! Everything else (materials, geometry, confinement, output) stays the scene's. The measured
//! error and cost of each preset are in `docs/fidelity.md`.

use super::rate::AdaptiveRate;
use super::spec::{LateralBoundary, TriaxialSpec, mean_sphere_volume};
use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// Settings to override; `None` keeps the scene's value.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Fidelity {
    /// Resolution: specimen diameter over mean particle diameter (dimensionless). The radius
    /// ratio and the porosity of the scene are kept, so the particle count follows.
    pub resolution: Option<f64>,
    /// Axial strain rate, 1/s.
    pub strain_rate: Option<f64>,
    /// Density (inertial mass) scaling factor, 1 = none.
    pub density_scale: Option<f64>,
    /// Local damping coefficient, [0, 1).
    pub damping: Option<f64>,
    /// Timestep safety factor on the critical timestep, (0, 1].
    pub timestep_safety: Option<f64>,
    /// Lateral boundary.
    pub lateral: Option<LateralBoundary>,
    /// How the strain rate follows the specimen (`loading.adaptive_rate`).
    pub adaptive_rate: Option<AdaptiveRate>,
}

/// Resolution of a spec: specimen diameter over mean particle diameter (radii uniform in
/// `radius_range_m`, so the mean diameter is r_min + r_max).
pub fn resolution(spec: &TriaxialSpec) -> f64 {
    spec.diameter_m / (spec.radius_range_m.0 + spec.radius_range_m.1)
}

impl Fidelity {
    /// The spec with these settings applied. Errors name the setting (`fidelity.resolution`...).
    pub fn apply(&self, spec: &TriaxialSpec) -> Result<TriaxialSpec> {
        let mut out = spec.clone();
        if let Some(res) = self.resolution {
            rescale(&mut out, res)?;
        }
        if let Some(rate) = self.strain_rate {
            out.strain_rate = positive("fidelity.strain_rate", rate)?;
        }
        if let Some(scale) = self.density_scale {
            out.numerics.density_scale = positive("fidelity.density_scale", scale)?;
        }
        if let Some(damping) = self.damping {
            if !(0.0..1.0).contains(&damping) {
                return Err(Error::parameter(
                    "fidelity.damping",
                    format!("{damping} is outside [0, 1)"),
                ));
            }
            out.numerics.damping = damping;
        }
        if let Some(safety) = self.timestep_safety {
            if !(safety > 0.0 && safety <= 1.0) {
                return Err(Error::parameter(
                    "fidelity.timestep_safety",
                    format!("{safety} is outside (0, 1]"),
                ));
            }
            out.numerics.timestep_safety = safety;
        }
        if let Some(lateral) = self.lateral {
            out.lateral = lateral;
        }
        if let Some(rate) = self.adaptive_rate {
            out.adaptive_rate = rate.validated("fidelity.adaptive_rate")?;
        }
        Ok(out)
    }
}

fn positive(name: &str, v: f64) -> Result<f64> {
    crate::units::require_positive(name, v)
}

/// Sets the radii for `res` (= D / mean d) at the scene's radius ratio, and the count that
/// keeps the scene's solid volume (so its porosity).
fn rescale(spec: &mut TriaxialSpec, res: f64) -> Result<()> {
    let res = positive("fidelity.resolution", res)?;
    if (res - resolution(spec)).abs() <= 1e-9 * res {
        return Ok(());
    }
    if let Some(file) = &spec.packing {
        return Err(Error::parameter(
            "fidelity.resolution",
            format!("the scene reads its packing from {file}, so its resolution is fixed"),
        ));
    }
    let (r_min, r_max) = spec.radius_range_m;
    let ratio = r_max / r_min;
    let new_min = spec.diameter_m / res / (1.0 + ratio);
    let new_max = ratio * new_min;
    if 4.0 * new_max >= spec.diameter_m.min(spec.height_m) {
        return Err(Error::parameter(
            "fidelity.resolution",
            format!(
                "{res} gives particles of radius {new_max:e} m, too large for the specimen (need 4 r_max < min(D, H))"
            ),
        ));
    }
    let count = (spec.particles as f64 * mean_sphere_volume(r_min, r_max)
        / mean_sphere_volume(new_min, new_max))
    .round() as usize;
    if count < 10 {
        return Err(Error::parameter(
            "fidelity.resolution",
            format!("{res} gives {count} particles (at least 10)"),
        ));
    }
    spec.radius_range_m = (new_min, new_max);
    spec.particles = count;
    Ok(())
}

/// A named fidelity preset, ordered by cost (`Fast < Balanced < Accurate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Preset {
    /// Coarse and quick: about 900 balls on the 1 in x 2 in specimen.
    Fast,
    /// The calibration default: about 1800 balls at 10/s (one hydrostone run at 300 psi: about
    /// 4 s of one core, docs/fidelity.md).
    Balanced,
    /// The source study's Table 4.1 resolution (15102 balls) at 2.5/s: the fidelity reference (the rate
    /// halvings of the hydrostone peak are in docs/fidelity.md).
    Accurate,
}

/// One row of the preset table.
struct PresetRow {
    preset: Preset,
    name: &'static str,
    /// D / mean d.
    resolution: f64,
    /// 1/s.
    strain_rate: f64,
    density_scale: f64,
    damping: f64,
    timestep_safety: f64,
    /// The adaptive rate's `fast_factor` (1: constant rate).
    fast_factor: f64,
    /// The adaptive rate's `onset_cracks`: the fraction of the bonds whose breaking ends the
    /// fast start.
    onset_cracks: f64,
}

/// The presets. Resolution 20.32 is Table 4.1's mean diameter 1.25 mm on the 1 in specimen;
/// each rate keeps the inertial number I = rate d sqrt(rho / p) below 1e-3 at 300 psi
/// (fast and balanced about 8e-4, accurate about 1e-4). Damping, safety and density scale are
/// PFC's defaults: the fidelity ladder (reports/fidelity_hydrostone_300psi.md) shows what
/// changing them does.
const PRESETS: [PresetRow; 3] = [
    PresetRow {
        preset: Preset::Fast,
        name: "fast",
        resolution: 8.0,
        strain_rate: 8.0,
        density_scale: 1.0,
        damping: 0.7,
        timestep_safety: 0.8,
        fast_factor: 2.0,
        onset_cracks: 1e-3,
    },
    PresetRow {
        preset: Preset::Balanced,
        name: "balanced",
        resolution: 10.0,
        strain_rate: 10.0,
        density_scale: 1.0,
        damping: 0.7,
        timestep_safety: 0.8,
        fast_factor: 2.0,
        onset_cracks: 1e-3,
    },
    PresetRow {
        preset: Preset::Accurate,
        name: "accurate",
        resolution: 20.32,
        strain_rate: 2.5,
        density_scale: 1.0,
        damping: 0.7,
        timestep_safety: 0.8,
        fast_factor: 2.0,
        onset_cracks: 1e-2,
    },
];

/// The presets' adaptive rate is fast again once the deviator is this far below its peak.
const PRESET_RESUME_DROP: f64 = 0.05;

impl Preset {
    /// Every preset, fastest first.
    pub const ALL: [Preset; 3] = [Preset::Fast, Preset::Balanced, Preset::Accurate];

    fn row(self) -> &'static PresetRow {
        PRESETS
            .iter()
            .find(|r| r.preset == self)
            .expect("every preset has a row")
    }

    /// The preset's name (`fast`, `balanced`, `accurate`).
    pub fn name(self) -> &'static str {
        self.row().name
    }

    /// The settings it overrides (the lateral boundary stays the scene's).
    pub fn fidelity(self) -> Fidelity {
        let r = self.row();
        Fidelity {
            resolution: Some(r.resolution),
            strain_rate: Some(r.strain_rate),
            density_scale: Some(r.density_scale),
            damping: Some(r.damping),
            timestep_safety: Some(r.timestep_safety),
            lateral: None,
            adaptive_rate: Some(AdaptiveRate {
                fast_factor: r.fast_factor,
                onset_cracks: r.onset_cracks,
                resume_drop: Some(PRESET_RESUME_DROP),
                ..AdaptiveRate::default()
            }),
        }
    }

    /// The spec with the preset applied.
    pub fn apply(self, spec: &TriaxialSpec) -> Result<TriaxialSpec> {
        self.fidelity().apply(spec)
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = Error;

    fn from_str(s: &str) -> Result<Preset> {
        PRESETS
            .iter()
            .find(|r| r.name == s)
            .map(|r| r.preset)
            .ok_or_else(|| {
                let names: Vec<&str> = PRESETS.iter().map(|r| r.name).collect();
                Error::parameter(
                    "fidelity",
                    format!("unknown preset `{s}` (valid: {})", names.join(", ")),
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hydrostone() -> TriaxialSpec {
        let text = std::fs::read_to_string("scenes/hydrostone_300psi.toml").unwrap();
        super::super::read_scene(std::path::Path::new("scenes/h.toml"), &text).unwrap()
    }

    #[test]
    fn accurate_on_the_table_4_1_scene_is_the_scene() {
        let spec = hydrostone();
        let acc = Preset::Accurate.apply(&spec).unwrap();
        // 20.32 = 25.4 mm / 1.25 mm exactly, so radii and count are the scene's; its numerics
        // are the preset's already, and only the rate differs (10/s in the scene).
        assert_eq!(acc.particles, 15102);
        assert_eq!(acc.strain_rate, 2.5);
        assert_eq!(
            TriaxialSpec {
                strain_rate: spec.strain_rate,
                adaptive_rate: spec.adaptive_rate,
                ..acc.clone()
            },
            spec
        );
        assert!(acc.adaptive_rate.is_adaptive() && acc.adaptive_rate.resume_drop.is_some());
        let fast = Preset::Fast.apply(&spec).unwrap();
        assert_eq!(fast.strain_rate, 8.0);
        assert!(fast.particles < 1000);
    }

    #[test]
    fn balanced_halves_the_resolution_at_the_same_porosity() {
        let spec = hydrostone();
        let b = Preset::Balanced.apply(&spec).unwrap();
        assert!((resolution(&b) - 10.0).abs() < 1e-12);
        // Radius ratio kept: 750/500.
        assert!((b.radius_range_m.1 / b.radius_range_m.0 - 1.5).abs() < 1e-12);
        // Same solid volume: N' = N (d/d')^3 = 15102 (10 / 20.32)^3 = 1800 (uniform radii
        // scale every moment by the same factor).
        let expected = 15102.0 * (10.0f64 / 20.32).powi(3);
        assert!(
            (b.particles as f64 - expected).abs() <= 0.5,
            "{}",
            b.particles
        );
        // Everything but the overridden numerics is the scene's.
        assert_eq!(
            (&b.materials, b.confining_pa, b.lateral, &b.output),
            (
                &spec.materials,
                spec.confining_pa,
                spec.lateral,
                &spec.output
            )
        );
        assert_eq!(b.numerics.genesis_kn, spec.numerics.genesis_kn);
        assert_eq!((b.numerics.damping, b.numerics.timestep_safety), (0.7, 0.8));
    }

    #[test]
    fn unknown_presets_and_bad_settings_are_named() {
        let err = "fastest".parse::<Preset>().unwrap_err().to_string();
        assert!(
            err.contains("fastest") && err.contains("fast, balanced, accurate"),
            "{err}"
        );
        for p in Preset::ALL {
            assert_eq!(p.name().parse::<Preset>().unwrap(), p);
        }
        let spec = hydrostone();
        let coarse = Fidelity {
            resolution: Some(2.0),
            ..Fidelity::default()
        };
        let err = coarse.apply(&spec).unwrap_err().to_string();
        assert!(err.contains("fidelity.resolution"), "{err}");
        let damped = Fidelity {
            damping: Some(1.0),
            ..Fidelity::default()
        };
        assert!(
            damped
                .apply(&spec)
                .unwrap_err()
                .to_string()
                .contains("fidelity.damping")
        );
        let mut packed = spec.clone();
        packed.packing = Some("p.txt".into());
        let err = Preset::Fast.apply(&packed).unwrap_err().to_string();
        assert!(err.contains("p.txt"), "{err}");
    }
}
