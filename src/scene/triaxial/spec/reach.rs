//! What validation can refuse before a run starts: a timestep so small the test would never
//! end (a stiffness like 1e300 N/m), and a confinement the specimen's contacts cannot carry
//! (overlaps beyond half a particle radius), each naming the parameter at fault.

use super::{Law, TriaxialSpec};
use crate::error::{Error, Result};
use std::f64::consts::PI;

/// Most DEM steps a test may need by the validation estimate (about a year of computing at
/// 3e4 steps/s for a small specimen): beyond it the scene is refused.
pub const MAX_STEPS: f64 = 1e12;

/// Largest mean contact overlap, as a fraction of the mean radius, the confinement may need.
pub const MAX_OVERLAP: f64 = 0.5;

/// Refuses a linear-law scene whose estimated timestep would need more than [`MAX_STEPS`]
/// steps, or whose confinement would need overlaps beyond [`MAX_OVERLAP`] of the radius.
pub fn check(spec: &TriaxialSpec) -> Result<()> {
    if spec.law != Law::Linear {
        return Ok(());
    }
    let (r_min, r_max) = spec.radius_range_m;
    let r_mean = 0.5 * (r_min + r_max);
    // The stiffest contact (ball spring plus parallel bond) and the lightest ball set the step:
    // dt = safety sqrt(m / k), the single-contact bound of PFC's estimate.
    let stiffness = |r: f64| {
        spec.materials
            .iter()
            .map(move |m| (m, contact_stiffness(m, r)))
    };
    let no_material = || Error::parameter("materials", "no material");
    let (stiffest, k_max) = stiffness(r_max)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(no_material)?;
    let lightest = spec
        .materials
        .iter()
        .map(|m| m.material.density)
        .fold(f64::INFINITY, f64::min)
        * spec.numerics.density_scale
        * 4.0
        / 3.0
        * PI
        * r_min.powi(3);
    let dt = spec.numerics.timestep_safety * (lightest / k_max).sqrt();
    let steps = spec.axial_strain_limit / spec.strain_rate / dt;
    if !(dt > 0.0 && steps.is_finite() && steps <= MAX_STEPS) {
        return Err(Error::parameter(
            format!("materials.{}.kn", stiffest.material.name),
            format!(
                "a contact stiffness of {k_max:.3e} N/m on balls of {lightest:.3e} kg gives a timestep of about {dt:.3e} s: the test to {} strain at {}/s would need {steps:.1e} steps (at most {MAX_STEPS:.0e})",
                spec.axial_strain_limit, spec.strain_rate
            ),
        ));
    }
    // Under the confinement P a mean contact carries about P (2 r)^2, so its overlap is
    // 4 P r^2 / k; the softest material yields first.
    let (softest, k_min) = stiffness(r_mean)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(no_material)?;
    let reachable = MAX_OVERLAP * k_min / (4.0 * r_mean);
    if spec.confining_pa > reachable {
        return Err(Error::parameter(
            "loading.confining",
            format!(
                "{:.3e} Pa would press the contacts of `{}` (stiffness {k_min:.3e} N/m) to overlaps beyond {MAX_OVERLAP} of the mean radius: at most about {reachable:.3e} Pa",
                spec.confining_pa, softest.material.name
            ),
        ));
    }
    Ok(())
}

/// Normal stiffness of a contact between two balls of `m` of radius `r`: the two ball springs
/// in series (kn / 2) plus the parallel bond's pb_kn * pi (lambda r)^2, N/m.
fn contact_stiffness(m: &super::MaterialSpec, r: f64) -> f64 {
    let bond = m
        .parallel_bond
        .as_ref()
        .map_or(0.0, |b| b.kn * PI * (b.radius_multiplier * r).powi(2));
    0.5 * m.material.kn + bond
}
