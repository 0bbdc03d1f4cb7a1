//! Failure envelopes over several (sigma3, sigma1) points: Mohr-Coulomb by least squares of
//! sigma1 on sigma3 (source study eq. 5-6), tangent to the Mohr circles (s-t regression) and through
//! the origin; Hoek-Brown by Hoek's linear regression and by non-linear least squares
//! (Nelder-Mead). Degenerate data give warnings and `None`, never a silent number.

use crate::analysis::regression::{LinearFit, student_t_975};
use crate::analysis::result::{Envelope, FailurePoint, HoekBrown, MohrCoulomb};
use crate::units::{Dimension, show, sig4};
use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;

/// Mohr-Coulomb slope n from the friction coefficient f: n = (f + sqrt(1 + f^2))^2 (eq. 6).
pub fn n_from_friction(f: f64) -> f64 {
    (f + (1.0 + f * f).sqrt()).powi(2)
}

/// Friction coefficient f = tan(phi) = (n - 1)/(2 sqrt n), the inverse of [`n_from_friction`].
pub fn friction_from_n(n: f64) -> f64 {
    (n - 1.0) / (2.0 * n.sqrt())
}

/// Friction angle phi = asin((n - 1)/(n + 1)), degrees.
pub fn friction_angle_deg(n: f64) -> f64 {
    ((n - 1.0) / (n + 1.0)).asin().to_degrees()
}

/// A failure point from a table row, in effective stress when the pore pressure u is given:
/// sigma3' = sigma3 - u, sigma1' = sigma1 - u (Pa).
pub fn failure_point(
    source: &str,
    sigma3_pa: f64,
    sigma1_pa: f64,
    pore_pressure_pa: Option<f64>,
) -> FailurePoint {
    let u = pore_pressure_pa.unwrap_or(0.0);
    FailurePoint {
        source: source.into(),
        sigma3_pa: sigma3_pa - u,
        sigma1_pa: sigma1_pa - u,
    }
}

/// Fits every envelope to the points (sigma3, sigma1 in Pa).
pub fn fit_envelope(points: &[FailurePoint]) -> Envelope {
    let mut env = Envelope {
        points: points.to_vec(),
        mohr_coulomb: None,
        mohr_coulomb_alternatives: Vec::new(),
        hoek_brown: None,
        hoek_brown_alternatives: Vec::new(),
        warnings: Vec::new(),
    };
    let w = &mut env.warnings;
    let good: Vec<&FailurePoint> = points
        .iter()
        .filter(|p| {
            let ok = p.sigma3_pa.is_finite() && p.sigma1_pa.is_finite();
            if !ok {
                w.push(format!(
                    "{}: non-finite point left out of the fits",
                    p.source
                ));
            }
            ok
        })
        .collect();
    let s3: Vec<f64> = good.iter().map(|p| p.sigma3_pa).collect();
    let s1: Vec<f64> = good.iter().map(|p| p.sigma1_pa).collect();
    if good.len() < 2 {
        w.push(format!(
            "{} test(s): an envelope needs at least 2 tests at different confining pressures",
            good.len()
        ));
        return env;
    }
    if distinct_confinements(&s3, &s1, w) < 2 {
        return env;
    }
    env.mohr_coulomb = mc_least_squares(&s3, &s1, w);
    env.mohr_coulomb_alternatives = [
        mc_tangent_to_circles(&s3, &s1, w),
        mc_through_origin(&s3, &s1, w),
    ]
    .into_iter()
    .flatten()
    .collect();
    cohesion_warning(&env.mohr_coulomb, w);
    if good.len() < 5 {
        w.push(format!(
            "{} tests: Hoek recommends at least 5 for a Hoek-Brown fit",
            good.len()
        ));
    }
    let linear = hb_linear(&s3, &s1);
    let start = linear.sigma_ci_pa.zip(linear.mi);
    env.hoek_brown_alternatives = vec![hb_nonlinear(&s3, &s1, start)];
    env.hoek_brown = Some(linear);
    env
}

/// Confining pressures closer than this fraction of the largest stress are replicates of one
/// confinement: over such a spread, friction (n of 2 to 10) moves sigma1 by 1 to 5 % of its
/// value, within the scatter of replicate peaks, so it cannot determine the slope.
pub const REPLICATE_SPREAD: f64 = 0.005;

/// The number of distinct confining pressures (groups of sigma3 within [`REPLICATE_SPREAD`]
/// of the largest stress), warning about replicates, and that no envelope follows from one.
fn distinct_confinements(s3: &[f64], s1: &[f64], w: &mut Vec<String>) -> usize {
    let scale = s3.iter().chain(s1).fold(0.0f64, |m, v| m.max(v.abs()));
    let tolerance = REPLICATE_SPREAD * scale;
    let mut sorted = s3.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut groups: Vec<Vec<f64>> = Vec::new();
    for v in sorted {
        match groups.last_mut() {
            Some(g) if v - g[g.len() - 1] <= tolerance => g.push(v),
            _ => groups.push(vec![v]),
        }
    }
    let shown = |v: f64| show(v, Dimension::Pressure);
    for g in groups.iter().filter(|g| g.len() > 1) {
        w.push(format!(
            "{} tests at about the same sigma3 ({} to {}): replicates of one confinement",
            g.len(),
            shown(g[0]),
            shown(g[g.len() - 1])
        ));
    }
    if groups.len() < 2 {
        w.push(format!(
            "all tests at about the same confining pressure: no envelope (sigma3 {} to {}, a spread under {} % of the largest stress {}, does not determine a slope; test other confining pressures)",
            shown(groups[0][0]),
            shown(groups[0][groups[0].len() - 1]),
            100.0 * REPLICATE_SPREAD,
            shown(scale)
        ));
    }
    groups.len()
}

/// Warns that the through-origin line assumes no cohesion when the least-squares fit finds
/// a UCS above zero (beyond its 95 % interval when it has one).
fn cohesion_warning(least_squares: &Option<MohrCoulomb>, w: &mut Vec<String>) {
    let Some(mc) = least_squares else { return };
    let cohesive = match mc.ucs_ci95_pa {
        Some([low, _]) => low > 0.0,
        None => mc.ucs_pa > 0.0,
    };
    if cohesive {
        w.push(format!(
            "through_origin assumes a cohesionless material (UCS 0), but the least-squares UCS is {}{}: use it for sands and gouges, not for this rock",
            show(mc.ucs_pa, Dimension::Pressure),
            if mc.ucs_ci95_pa.is_some() { ", its 95 % interval above zero" } else { "" }
        ));
    }
}

/// Builds a Mohr-Coulomb result from UCS and n; `None` (with a warning) when n <= 0.
fn mohr_coulomb(
    method: &str,
    ucs: f64,
    n: f64,
    r2: f64,
    w: &mut Vec<String>,
) -> Option<MohrCoulomb> {
    if !(n > 0.0 && n.is_finite() && ucs.is_finite()) {
        w.push(format!(
            "{method}: slope n = {} is not positive: no Mohr-Coulomb parameters",
            sig4(n)
        ));
        return None;
    }
    if n < 1.0 {
        w.push(format!(
            "{method}: n = {} < 1 gives a negative friction angle",
            sig4(n)
        ));
    }
    if ucs < 0.0 {
        w.push(format!(
            "{method}: negative UCS ({}) gives a negative cohesion",
            show(ucs, Dimension::Pressure)
        ));
    }
    Some(MohrCoulomb {
        method: method.into(),
        ucs_pa: ucs,
        n,
        friction_coefficient: friction_from_n(n),
        friction_angle_deg: friction_angle_deg(n),
        cohesion_pa: ucs / (2.0 * n.sqrt()),
        ucs_ci95_pa: None,
        n_ci95: None,
        ucs_se_pa: None,
        n_se: None,
        friction_angle_ci95_deg: None,
        r2,
    })
}

/// Least squares of sigma1 on sigma3: sigma1 = n sigma3 + UCS, with Student-t intervals.
fn mc_least_squares(s3: &[f64], s1: &[f64], w: &mut Vec<String>) -> Option<MohrCoulomb> {
    let fit = LinearFit::fit(s3, s1)?;
    if fit.n == 2 {
        w.push(
            "Mohr-Coulomb from 2 tests: the line passes through both points (r2 = 1 says \
             nothing), no standard errors or confidence intervals; test a third confining pressure"
                .into(),
        );
    }
    let mut mc = mohr_coulomb(
        "least_squares_sigma1_sigma3",
        fit.intercept,
        fit.slope,
        fit.r2,
        w,
    )?;
    mc.ucs_ci95_pa = fit.intercept_ci95();
    mc.ucs_se_pa = fit.intercept_se();
    mc.n_se = fit.slope_se();
    set_n_interval(&mut mc, fit.slope_ci95());
    Some(mc)
}

/// Regression in s-t space: t = a + s tan(alpha), sin(phi) = tan(alpha), c = a / cos(phi).
fn mc_tangent_to_circles(s3: &[f64], s1: &[f64], w: &mut Vec<String>) -> Option<MohrCoulomb> {
    let s: Vec<f64> = s3.iter().zip(s1).map(|(a, b)| 0.5 * (a + b)).collect();
    let t: Vec<f64> = s3.iter().zip(s1).map(|(a, b)| 0.5 * (b - a)).collect();
    let fit = LinearFit::fit(&s, &t)?;
    let sin_phi = fit.slope;
    if !(sin_phi > -1.0 && sin_phi < 1.0) {
        w.push(format!(
            "tangent_to_circles: tan(alpha) = {} outside (-1, 1): no friction angle",
            sig4(sin_phi)
        ));
        return None;
    }
    let cos_phi = (1.0 - sin_phi * sin_phi).sqrt();
    let c = fit.intercept / cos_phi;
    let n = (1.0 + sin_phi) / (1.0 - sin_phi);
    mohr_coulomb("tangent_to_circles", 2.0 * c * n.sqrt(), n, fit.r2, w)
}

/// Line through the origin sigma1 = n sigma3 (cohesionless), n = sum(s3 s1)/sum(s3^2);
/// r^2 = 1 - SSE/SST (centred, clamped at 0); interval with N - 1 degrees of freedom.
fn mc_through_origin(s3: &[f64], s1: &[f64], w: &mut Vec<String>) -> Option<MohrCoulomb> {
    let sxx: f64 = s3.iter().map(|x| x * x).sum();
    if sxx <= 0.0 {
        return None;
    }
    let n = s3.iter().zip(s1).map(|(x, y)| x * y).sum::<f64>() / sxx;
    let sse: f64 = s3.iter().zip(s1).map(|(x, y)| (y - n * x).powi(2)).sum();
    let mean = s1.iter().sum::<f64>() / s1.len() as f64;
    let sst: f64 = s1.iter().map(|y| (y - mean).powi(2)).sum();
    let r2 = if sst > 0.0 {
        (1.0 - sse / sst).max(0.0)
    } else {
        1.0
    };
    let mut mc = mohr_coulomb("through_origin", 0.0, n, r2, w)?;
    let dof = s3.len() - 1;
    if dof >= 2 {
        let se = (sse / dof as f64 / sxx).sqrt();
        mc.n_se = Some(se);
        let interval = student_t_975(dof).map(|t| [n - t * se, n + t * se]);
        set_n_interval(&mut mc, interval);
    }
    Some(mc)
}

/// Sets the n interval and maps it to the friction angle (monotonic in n; a lower bound
/// below 0 is clamped to n = 0, phi = -90 deg).
fn set_n_interval(mc: &mut MohrCoulomb, interval: Option<[f64; 2]>) {
    mc.n_ci95 = interval;
    mc.friction_angle_ci95_deg =
        interval.map(|[lo, hi]| [friction_angle_deg(lo.max(0.0)), friction_angle_deg(hi)]);
}

/// Hoek's linear regression: y = (sigma1 - sigma3)^2 on x = sigma3, y = sigma_ci^2 + mi sigma_ci x.
fn hb_linear(s3: &[f64], s1: &[f64]) -> HoekBrown {
    let mut hb = HoekBrown {
        method: "hoek_linear_regression".into(),
        sigma_ci_pa: None,
        mi: None,
        warnings: Vec::new(),
    };
    let y: Vec<f64> = s3.iter().zip(s1).map(|(a, b)| (b - a).powi(2)).collect();
    let Some(fit) = LinearFit::fit(s3, &y) else {
        hb.warnings
            .push("regression impossible (sigma3 all equal)".into());
        return hb;
    };
    if fit.intercept <= 0.0 {
        hb.warnings.push(format!(
            "negative sigma_ci^2 intercept (-({})^2): the data are linear in this sigma3 range, Hoek-Brown is ill-conditioned",
            show(fit.intercept.abs().sqrt(), Dimension::Pressure)
        ));
        return hb;
    }
    let sci = fit.intercept.sqrt();
    let mi = fit.slope / sci;
    if mi <= 0.0 {
        hb.warnings.push(format!(
            "mi = {} is not positive: strength falls with confinement",
            sig4(mi)
        ));
        return hb;
    }
    range_warning(s3, sci, &mut hb.warnings);
    hb.sigma_ci_pa = Some(sci);
    hb.mi = Some(mi);
    hb
}

/// Warns when sigma3 leaves Hoek's recommended range 0 <= sigma3 <= 0.5 sigma_ci.
fn range_warning(s3: &[f64], sci: f64, w: &mut Vec<String>) {
    let max = s3.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max > 0.5 * sci {
        w.push(format!(
            "sigma3 up to {} exceeds 0.5 sigma_ci = {} (Hoek's recommended range)",
            show(max, Dimension::Pressure),
            show(0.5 * sci, Dimension::Pressure)
        ));
    }
}

/// Sum of squared sigma1 residuals of the intact Hoek-Brown criterion, in units of `scale`.
struct HbCost<'a> {
    s3: &'a [f64],
    s1: &'a [f64],
    scale: f64,
}

impl CostFunction for HbCost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let (sci, mi) = (p[0], p[1]);
        if sci.is_nan() || sci <= 0.0 {
            return Ok(f64::MAX);
        }
        Ok(self
            .s3
            .iter()
            .zip(self.s1)
            .map(|(&a, &b)| {
                let x = a / self.scale;
                let inner = (mi * x / sci + 1.0).max(0.0);
                (b / self.scale - x - sci * inner.sqrt()).powi(2)
            })
            .sum())
    }
}

/// Largest credible mi (Hoek's tables stop near 35); beyond it the fit has drifted.
const MI_MAX: f64 = 100.0;

/// Non-linear least squares of sigma1 (vertical residuals) by Nelder-Mead, from the linear
/// regression's values when they exist.
fn hb_nonlinear(s3: &[f64], s1: &[f64], start: Option<(f64, f64)>) -> HoekBrown {
    let mut hb = HoekBrown {
        method: "nonlinear_least_squares".into(),
        sigma_ci_pa: None,
        mi: None,
        warnings: Vec::new(),
    };
    let scale = s1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale <= 0.0 {
        hb.warnings.push("all sigma1 are zero".into());
        return hb;
    }
    let (sci0, mi0) = start.map_or((0.5, 10.0), |(s, m)| (s / scale, m));
    let simplex = vec![
        vec![sci0, mi0],
        vec![sci0 * 1.2, mi0],
        vec![sci0, mi0 * 1.2],
    ];
    let run = NelderMead::new(simplex)
        .with_sd_tolerance(1e-14)
        .map_err(|e| e.to_string())
        .and_then(|solver| {
            Executor::new(HbCost { s3, s1, scale }, solver)
                .configure(|s| s.max_iters(5000))
                .run()
                .map_err(|e| e.to_string())
        });
    let best = match run {
        Ok(res) => res.state().best_param.clone(),
        Err(e) => {
            hb.warnings.push(format!("Nelder-Mead failed: {e}"));
            return hb;
        }
    };
    let Some([sci, mi]) = best.as_deref().and_then(|b| <[f64; 2]>::try_from(b).ok()) else {
        hb.warnings
            .push("Nelder-Mead returned no parameters".into());
        return hb;
    };
    let sci = sci * scale;
    if !(sci > 1e-3 * scale && mi > 0.0 && mi <= MI_MAX && sci.is_finite()) {
        hb.warnings.push(format!(
            "the fit drifts (sigma_ci = {}, mi = {}): the data are linear in this sigma3 range, Hoek-Brown is ill-conditioned",
            show(sci, Dimension::Pressure),
            sig4(mi)
        ));
        return hb;
    }
    range_warning(s3, sci, &mut hb.warnings);
    hb.sigma_ci_pa = Some(sci);
    hb.mi = Some(mi);
    hb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pore_pressure_shifts_both_stresses() {
        let p = failure_point("row 1", 10e6, 50e6, Some(2e6));
        assert_eq!((p.sigma3_pa, p.sigma1_pa), (8e6, 48e6));
        assert_eq!(failure_point("row 2", 10e6, 50e6, None).sigma3_pa, 10e6);
    }

    #[test]
    fn friction_relations_invert_each_other() {
        // phi = 30 deg: n = (1 + 0.5)/(1 - 0.5) = 3, f = tan 30 = 1/sqrt(3).
        assert!((friction_angle_deg(3.0) - 30.0).abs() < 1e-12);
        assert!((friction_from_n(3.0) - 1.0 / 3f64.sqrt()).abs() < 1e-15);
        for f in [0.1, 0.56, 1.0, 2.0] {
            assert!((friction_from_n(n_from_friction(f)) - f).abs() < 1e-12);
        }
    }
}
