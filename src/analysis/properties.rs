//! Per-test properties of a reduced [`Curve`]: peak, residual, Young's modulus and Poisson's
//! ratio by the ASTM D7012 methods, unloading moduli of unload-reload loops, crack damage and
//! the per-test brittleness indices. Algorithms: `docs/analysis.md`.

use crate::analysis::brittleness::{self, BrittlenessInputs};
use crate::analysis::loops::{find_loops, loading_branch, unloading_moduli};
use crate::analysis::regression::LinearFit;
use crate::analysis::result::{
    Curve, Modulus, ModulusMethod, Peak, Poisson, Residual, TestResult, Window, WindowBasis,
};
use crate::analysis::stats::noise_sd;
use crate::units::{Dimension, show};
use crate::{Error, Result};

/// Options of [`test_properties`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PropertyOptions {
    /// User modulus window `(lower, upper)` as fractions of the peak deviator (0..1); adds
    /// the `window` method when given.
    pub modulus_window: Option<(f64, f64)>,
    /// Tensile strength sigma_t, Pa (positive), for the Hucka-Das B1/B2 indices.
    pub tensile_strength_pa: Option<f64>,
}

/// Window of the tangent modulus: fractions of peak around 50 %.
const TANGENT_WINDOW: (f64, f64) = (0.45, 0.55);
/// Width of the candidate windows of `linear_auto`, fraction of peak.
const AUTO_WIDTH: f64 = 0.2;
/// Step of the candidate windows and of their extension, fraction of peak.
const AUTO_STEP: f64 = 0.05;
/// r^2 a window must reach to count as linear.
const AUTO_R2: f64 = 0.995;
/// Relative slope change allowed when extending the linear window.
const AUTO_SLOPE_TOL: f64 = 0.02;
/// The residual window: this last fraction of the post-peak strain range.
const RESIDUAL_TAIL: f64 = 0.1;
/// Largest deviator change across the residual window, fraction of peak, for a residual.
const RESIDUAL_FLAT: f64 = 0.02;

/// Computes everything derived from one curve.
pub fn test_properties(curve: &Curve, opts: &PropertyOptions) -> Result<TestResult> {
    let ctx = format!("properties {}", curve.source);
    validate(curve, opts, &ctx)?;
    let q = &curve.deviator_stress_pa;
    let ea = &curve.axial_strain;
    let mut warnings = Vec::new();
    let peak = peak(curve, &ctx, &mut warnings)?;
    let (peak_idx, qp) = (peak.index, peak.deviator_stress_pa);
    let loops = find_loops(q, ea, peak_idx, qp);
    let loading = loading_branch(peak_idx, &loops);
    let branch = Branch {
        curve,
        rows: &loading,
        qp,
    };

    let (youngs, poisson) = moduli(&branch, opts, &mut warnings);
    if curve.radial_strain.is_none() {
        warnings.push("no radial strain: no Poisson's ratio".into());
    }

    let unloading_moduli = unloading_moduli(curve, &loops, &mut warnings);

    let residual = residual(curve, peak_idx, qp);
    let crack_damage_pa = crack_damage(curve, &loading, peak_idx, &mut warnings);

    let elastic = youngs
        .iter()
        .find(|m| m.method == ModulusMethod::LinearAuto)
        .or(youngs.first());
    let nu = elastic.and_then(|e| poisson.iter().find(|p| p.method == e.method));
    let onset = residual
        .deviator_stress_pa
        .map(|qr| residual_onset(curve, peak_idx, qr));
    let inputs = BrittlenessInputs {
        peak_deviator_pa: qp,
        strain_at_peak: ea[peak_idx],
        confining_pressure_pa: curve.confining_pressure_pa,
        modulus: elastic.map(|m| (m.value_pa, m.method)),
        unloading_modulus_pa: unloading_moduli.first().map(|m| m.value_pa),
        poisson: nu.map(|p| p.value),
        residual: residual
            .deviator_stress_pa
            .zip(onset)
            .map(|(qr, i)| (qr, ea[i])),
        energy_to_peak_j_per_m3: energy(curve, &loading),
        tensile_strength_pa: opts.tensile_strength_pa,
    };
    Ok(TestResult {
        source: curve.source.clone(),
        confining_pressure_pa: curve.confining_pressure_pa,
        peak,
        residual,
        youngs_modulus: youngs,
        poisson_ratio: poisson,
        unloading_moduli,
        crack_damage_pa,
        brittleness: brittleness::per_test(&inputs),
        corrections: curve.corrections.clone(),
        channels: curve.provenance.clone(),
        warnings: curve.warnings.iter().cloned().chain(warnings).collect(),
    })
}

/// The peak: the largest deviator (the first of equals), with a warning when it is the last
/// sample; an error when the deviator never rises.
fn peak(curve: &Curve, ctx: &str, warnings: &mut Vec<String>) -> Result<Peak> {
    let q = &curve.deviator_stress_pa;
    let peak_idx = (0..q.len())
        .max_by(|&a, &b| q[a].total_cmp(&q[b]).then(b.cmp(&a)))
        .unwrap_or(0);
    let qp = q[peak_idx];
    let q_min = q.iter().copied().fold(f64::INFINITY, f64::min);
    if qp <= 0.0 || qp - q_min <= 1e-9 * qp.abs() {
        return Err(Error::analysis(
            ctx,
            "the deviator stress never rises (constant or non-positive): no peak",
        ));
    }
    let peak = Peak {
        deviator_stress_pa: qp,
        sigma1_pa: qp + curve.confining_pressure_pa,
        axial_strain: curve.axial_strain[peak_idx],
        index: peak_idx,
        at_record_end: peak_idx + 1 == q.len(),
        noise_pa: noise_sd(q),
        smoothed_deviator_pa: smoothed_peak(q),
    };
    if peak.at_record_end {
        warnings.push(
            "the peak is the last sample: the record ends before failure, so the true peak may be higher".into(),
        );
    }
    let excess = (qp - peak.smoothed_deviator_pa) / qp;
    if excess > NOISY_PEAK_EXCESS {
        warnings.push(format!(
            "the recorded maximum is {:.1} % above the smoothed peak {}: load noise (sd {}) raises a recorded maximum; the peak is the recorded maximum (ASTM D7012), peak.smoothed_deviator_pa the noise-averaged one",
            100.0 * excess,
            show(peak.smoothed_deviator_pa, Dimension::Pressure),
            show(peak.noise_pa, Dimension::Pressure)
        ));
    }
    Ok(peak)
}

/// Above this fraction of the peak, the recorded maximum's excess over the smoothed peak is
/// reported as noise.
const NOISY_PEAK_EXCESS: f64 = 0.01;

/// The largest centred moving mean of `q` over 2h + 1 samples, h = n / 200 within 2..=25
/// (a window short against the peak's width on records of hundreds to thousands of samples).
pub fn smoothed_peak(q: &[f64]) -> f64 {
    let h = (q.len() / 200).clamp(2, 25);
    if q.len() < 2 * h + 1 {
        return q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }
    let width = (2 * h + 1) as f64;
    let mut sum: f64 = q[..2 * h + 1].iter().sum();
    let mut best = sum;
    for i in 2 * h + 1..q.len() {
        sum += q[i] - q[i - 2 * h - 1];
        best = best.max(sum);
    }
    best / width
}

/// Young's modulus and Poisson's ratio by each method, with a warning for each that fails.
fn moduli(
    branch: &Branch,
    opts: &PropertyOptions,
    warnings: &mut Vec<String>,
) -> (Vec<Modulus>, Vec<Poisson>) {
    let frac = |lower, upper| Window {
        basis: WindowBasis::FractionOfPeak,
        lower,
        upper,
    };
    let (t_lo, t_hi) = TANGENT_WINDOW;
    let mut tried = vec![
        (
            ModulusMethod::Tangent50,
            frac(t_lo, t_hi),
            branch.tangent50(),
        ),
        (ModulusMethod::Secant50, frac(0.0, 0.5), branch.secant50()),
    ];
    match branch.linear_auto() {
        Some((lo, hi, fit)) => tried.push((ModulusMethod::LinearAuto, frac(lo, hi), Some(fit))),
        None => warnings.push("linear_auto modulus: no window with enough samples".into()),
    }
    if let Some((lo, hi)) = opts.modulus_window {
        tried.push((
            ModulusMethod::Window,
            frac(lo, hi),
            branch.window_fit(lo, hi),
        ));
    }
    let mut youngs = Vec::new();
    let mut poisson = Vec::new();
    for (method, window, fit) in tried {
        let Some((e, nu)) = fit else {
            warnings.push(format!(
                "{method:?} modulus: too few samples or no positive slope in {:.0}-{:.0} % of peak",
                window.lower * 100.0,
                window.upper * 100.0
            ));
            continue;
        };
        youngs.push(Modulus {
            method,
            window,
            value_pa: e,
        });
        if let Some(value) = nu {
            poisson.push(Poisson {
                method,
                window,
                value,
            });
        }
    }
    (youngs, poisson)
}

/// Checks lengths, finiteness and the options.
fn validate(curve: &Curve, opts: &PropertyOptions, ctx: &str) -> Result<()> {
    let n = curve.axial_strain.len();
    if n < 3 {
        return Err(Error::analysis(
            ctx,
            format!("{n} samples: at least 3 are needed"),
        ));
    }
    let same = |v: &Option<Vec<f64>>| v.as_ref().is_none_or(|v| v.len() == n);
    if curve.deviator_stress_pa.len() != n
        || !same(&curve.radial_strain)
        || !same(&curve.volumetric_strain)
    {
        return Err(Error::analysis(
            ctx,
            "curve channels have different lengths",
        ));
    }
    let all = curve
        .axial_strain
        .iter()
        .chain(&curve.deviator_stress_pa)
        .chain(curve.radial_strain.iter().flatten())
        .chain(curve.volumetric_strain.iter().flatten());
    if all.clone().any(|v| !v.is_finite()) || !curve.confining_pressure_pa.is_finite() {
        return Err(Error::analysis(ctx, "non-finite value in the curve"));
    }
    if let Some((lo, hi)) = opts.modulus_window
        && !(0.0 <= lo && lo < hi && hi <= 1.0)
    {
        return Err(Error::parameter(
            "modulus_window",
            format!("need 0 <= lower < upper <= 1 (fractions of peak), got ({lo}, {hi})"),
        ));
    }
    if let Some(t) = opts.tensile_strength_pa
        && !(t.is_finite() && t > 0.0)
    {
        return Err(Error::parameter(
            "tensile_strength",
            format!("must be > 0 Pa, got {t}"),
        ));
    }
    Ok(())
}

/// A least-squares fit over a window of the loading branch.
#[derive(Debug, Clone, Copy, PartialEq)]
struct WindowFit {
    /// Slope dq/dea, Pa.
    e: f64,
    /// -d er/d ea, when radial strain exists.
    nu: Option<f64>,
    /// r^2 of the q-ea fit.
    r2: f64,
}

/// The loading branch with the peak it is scaled by.
struct Branch<'a> {
    curve: &'a Curve,
    rows: &'a [usize],
    qp: f64,
}

impl Branch<'_> {
    /// Least-squares E and nu over the samples with q in [lo, hi] * peak.
    fn window_fit(&self, lo: f64, hi: f64) -> Option<(f64, Option<f64>)> {
        self.fit(lo, hi).map(|f| (f.e, f.nu))
    }

    /// E, nu and r^2 of the window fit; `None` with fewer than 3 samples or a non-positive E.
    /// The window is the run of loading samples between the positions where q reaches `lo`
    /// and `hi` of peak (see [`Branch::position`]): samples are chosen by their place on the
    /// curve, not by their own (noisy) q, which would bias the slope towards zero.
    fn fit(&self, lo: f64, hi: f64) -> Option<WindowFit> {
        let q = &self.curve.deviator_stress_pa;
        let sel = &self.rows[self.position(lo)..=self.position(hi)];
        if sel.len() < 3 {
            return None;
        }
        let x: Vec<f64> = sel.iter().map(|&i| self.curve.axial_strain[i]).collect();
        let y: Vec<f64> = sel.iter().map(|&i| q[i]).collect();
        let fit = LinearFit::fit(&x, &y)?;
        if fit.slope <= 0.0 {
            return None;
        }
        let nu = self.curve.radial_strain.as_ref().and_then(|er| {
            let r: Vec<f64> = sel.iter().map(|&i| er[i]).collect();
            LinearFit::fit(&x, &r).map(|f| -f.slope)
        });
        Some(WindowFit {
            e: fit.slope,
            nu,
            r2: fit.r2,
        })
    }

    /// The place in the loading branch where q reaches `fraction` of peak: midway between the
    /// first sample at or above that level and the one after the last sample below it (the
    /// same sample on a monotonic curve; the middle of the noisy crossing otherwise).
    fn position(&self, fraction: f64) -> usize {
        let last = self.rows.len() - 1;
        if fraction <= 0.0 {
            return 0;
        }
        if fraction >= 1.0 {
            return last;
        }
        let q = &self.curve.deviator_stress_pa;
        let level = fraction * self.qp;
        let first = self
            .rows
            .iter()
            .position(|&i| q[i] >= level)
            .unwrap_or(last);
        let after_below = self
            .rows
            .iter()
            .rposition(|&i| q[i] < level)
            .map_or(first, |p| (p + 1).min(last));
        (first + after_below) / 2
    }

    /// Tangent at 50 % of peak: slope over 45-55 %, else the two samples around 50 %.
    fn tangent50(&self) -> Option<(f64, Option<f64>)> {
        self.window_fit(TANGENT_WINDOW.0, TANGENT_WINDOW.1)
            .or_else(|| {
                let (a, b) = self.crossing(0.5)?;
                let c = self.curve;
                let de = c.axial_strain[b] - c.axial_strain[a];
                let e = (c.deviator_stress_pa[b] - c.deviator_stress_pa[a]) / de;
                let nu = c.radial_strain.as_ref().map(|r| -(r[b] - r[a]) / de);
                (de > 0.0 && e > 0.0).then_some((e, nu))
            })
    }

    /// Secant from the origin of the zeroed curve to the point at 50 % of peak.
    fn secant50(&self) -> Option<(f64, Option<f64>)> {
        let (a, b) = self.crossing(0.5)?;
        let c = self.curve;
        let (qa, qb) = (c.deviator_stress_pa[a], c.deviator_stress_pa[b]);
        let t = (0.5 * self.qp - qa) / (qb - qa);
        let lerp = |v: &[f64]| v[a] + t * (v[b] - v[a]);
        let e50 = lerp(&c.axial_strain);
        let nu = c.radial_strain.as_deref().map(|r| -lerp(r) / e50);
        (e50 > 0.0).then(|| (0.5 * self.qp / e50, nu))
    }

    /// The consecutive loading samples (a, b) where q first reaches `fraction` of peak.
    fn crossing(&self, fraction: f64) -> Option<(usize, usize)> {
        let q = &self.curve.deviator_stress_pa;
        let level = fraction * self.qp;
        self.rows
            .windows(2)
            .find(|w| q[w[0]] < level && q[w[1]] >= level)
            .map(|w| (w[0], w[1]))
    }

    /// `linear_auto`: among the windows of 20 % of peak (lower bound 0, 5, ... 80 %), the one of
    /// maximal slope with r^2 >= 0.995 (the most linear one if none is), then extended by 5 %
    /// steps on either side while the slope stays within 2 % and r^2 >= 0.995.
    fn linear_auto(&self) -> Option<(f64, f64, (f64, Option<f64>))> {
        let steps = ((1.0 - AUTO_WIDTH) / AUTO_STEP).round() as usize;
        let candidates: Vec<(f64, f64, WindowFit)> = (0..=steps)
            .filter_map(|k| {
                let lo = k as f64 * AUTO_STEP;
                let hi = lo + AUTO_WIDTH;
                self.fit(lo, hi).map(|f| (lo, hi, f))
            })
            .collect();
        let linear = candidates.iter().filter(|c| c.2.r2 >= AUTO_R2);
        let best = linear
            .max_by(|a, b| a.2.e.total_cmp(&b.2.e))
            .or_else(|| candidates.iter().max_by(|a, b| a.2.r2.total_cmp(&b.2.r2)))?;
        let (mut lo, mut hi, mut fit) = *best;
        let slope0 = fit.e;
        // A step is taken only while the added segment is itself as steep as the seed window
        // (so the crack-closure toe and pre-peak yielding stay out) and the widened window
        // stays linear.
        let segment_agrees = |a: f64, b: f64| {
            self.fit(a, b)
                .is_some_and(|seg| (seg.e - slope0).abs() <= AUTO_SLOPE_TOL * slope0)
        };
        let accept =
            |f: &WindowFit| f.r2 >= AUTO_R2 && (f.e - slope0).abs() <= AUTO_SLOPE_TOL * slope0;
        loop {
            let down = (lo >= AUTO_STEP - 1e-12 && segment_agrees(lo - AUTO_STEP, lo))
                .then(|| self.fit(lo - AUTO_STEP, hi))
                .flatten()
                .filter(accept);
            let up = (hi <= 1.0 - AUTO_STEP + 1e-12 && segment_agrees(hi, hi + AUTO_STEP))
                .then(|| self.fit(lo, hi + AUTO_STEP))
                .flatten()
                .filter(accept);
            match (down, up) {
                (Some(f), _) => {
                    lo -= AUTO_STEP;
                    fit = f;
                }
                (None, Some(f)) => {
                    hi += AUTO_STEP;
                    fit = f;
                }
                (None, None) => break,
            }
        }
        let round = |v: f64| (v * 100.0).round() / 100.0;
        Some((round(lo), round(hi), (fit.e, fit.nu)))
    }
}

/// Residual: the mean deviator over the last 10 % of the post-peak strain range, when the
/// deviator changes by less than 2 % of peak across it and the curve has dropped from the peak.
fn residual(curve: &Curve, peak_idx: usize, qp: f64) -> Residual {
    let not_reached = |reason: String| Residual {
        deviator_stress_pa: None,
        window: None,
        reason: Some(reason),
    };
    let q = &curve.deviator_stress_pa;
    let ea = &curve.axial_strain;
    let n = q.len();
    if n - peak_idx < 4 {
        return not_reached("no post-peak part: the record ends at the peak".into());
    }
    let (e_peak, e_end) = (ea[peak_idx], ea[n - 1]);
    let from = e_end - RESIDUAL_TAIL * (e_end - e_peak);
    let start = (peak_idx + 1..n)
        .find(|&i| ea[i] >= from)
        .unwrap_or(n - 3)
        .min(n - 3);
    let tail_q = &q[start..];
    let tail_e = &ea[start..];
    let mean = tail_q.iter().sum::<f64>() / tail_q.len() as f64;
    if mean > (1.0 - RESIDUAL_FLAT) * qp {
        return not_reached(format!(
            "no softening: the record ends within {} % of the peak",
            RESIDUAL_FLAT * 100.0
        ));
    }
    let change = LinearFit::fit(tail_e, tail_q)
        .map_or(0.0, |f| f.slope * (tail_e[tail_e.len() - 1] - tail_e[0]));
    if change.abs() > RESIDUAL_FLAT * qp {
        return not_reached(format!(
            "the record ends while the deviator is still changing ({:.1} % of peak over the last {} % of the post-peak strain)",
            100.0 * change / qp,
            RESIDUAL_TAIL * 100.0
        ));
    }
    Residual {
        deviator_stress_pa: Some(mean),
        window: Some(Window {
            basis: WindowBasis::AxialStrain,
            lower: tail_e[0],
            upper: e_end,
        }),
        reason: None,
    }
}

/// The first post-peak sample at or below the residual stress.
fn residual_onset(curve: &Curve, peak_idx: usize, qr: f64) -> usize {
    let q = &curve.deviator_stress_pa;
    (peak_idx + 1..q.len())
        .find(|&i| q[i] <= qr)
        .unwrap_or(q.len() - 1)
}

/// Crack-damage threshold: q at the volumetric-strain maximum (reversal) before the peak.
fn crack_damage(
    curve: &Curve,
    loading: &[usize],
    peak_idx: usize,
    warnings: &mut Vec<String>,
) -> Option<f64> {
    let Some(ev) = &curve.volumetric_strain else {
        warnings.push("no volumetric strain: no crack-damage threshold".into());
        return None;
    };
    let top = loading
        .iter()
        .copied()
        .max_by(|&a, &b| ev[a].total_cmp(&ev[b]).then(b.cmp(&a)))?;
    if top >= peak_idx || ev[top] <= ev[peak_idx] {
        warnings.push(
            "no volumetric-strain reversal before the peak: no crack-damage threshold".into(),
        );
        return None;
    }
    Some(curve.deviator_stress_pa[top])
}

/// Strain energy density to the peak along the loading branch (trapezoids), J/m^3.
fn energy(curve: &Curve, loading: &[usize]) -> f64 {
    let (q, e) = (&curve.deviator_stress_pa, &curve.axial_strain);
    loading
        .windows(2)
        .map(|w| 0.5 * (q[w[0]] + q[w[1]]) * (e[w[1]] - e[w[0]]))
        .sum()
}
