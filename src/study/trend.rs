//! Per-point statistics over the packings, and each axis's trend of the peak: its slope
//! with a 95 % confidence interval, the change from the first level to the last, and
//! whether the trend and every step of it stand out of the packing scatter.

use super::plan::Plan;
use super::result::{RunOutcome, RunResult};
use crate::analysis::regression::LinearFit;
use crate::analysis::stats::Stat;
use serde::Serialize;

/// A step or change "stands out of the scatter" when it exceeds this many standard errors
/// (about a 95 % two-sided test for a normal difference).
pub const SCATTER_FACTOR: f64 = 2.0;

/// The statistics of one point over its packings.
#[derive(Debug, Clone, PartialEq)]
pub struct PointStats {
    /// Index in the plan's points.
    pub point: usize,
    /// Runs that finished and were measured.
    pub ok: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Peak deviator stress, Pa.
    pub peak_deviator_pa: Option<Stat>,
    /// Axial strain at the peak.
    pub axial_strain_at_peak: Option<Stat>,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: Option<Stat>,
    /// Poisson's ratio.
    pub poisson_ratio: Option<Stat>,
    /// Wall time of a run, s.
    pub wall_time_s: Option<Stat>,
}

/// The statistics of every point of `plan` from `results`.
pub fn point_stats(plan: &Plan, results: &[RunResult]) -> Vec<PointStats> {
    (0..plan.points.len())
        .map(|point| {
            let here: Vec<&RunResult> = results.iter().filter(|r| r.point == point).collect();
            let measured: Vec<_> = here
                .iter()
                .filter_map(|r| match &r.outcome {
                    RunOutcome::Ok(m) => Some(m),
                    RunOutcome::Failed { .. } => None,
                })
                .collect();
            let stat = |f: &dyn Fn(&super::result::Measured) -> Option<f64>| {
                Stat::of(&measured.iter().filter_map(|m| f(m)).collect::<Vec<_>>())
            };
            PointStats {
                point,
                ok: measured.len(),
                failed: here.len() - measured.len(),
                peak_deviator_pa: stat(&|m| Some(m.peak_deviator_pa)),
                axial_strain_at_peak: stat(&|m| Some(m.axial_strain_at_peak)),
                youngs_modulus_pa: stat(&|m| m.youngs_modulus_pa),
                poisson_ratio: stat(&|m| m.poisson_ratio),
                wall_time_s: stat(&|m| Some(m.wall_time_s)),
            }
        })
        .collect()
}

/// The trend of the peak deviator along one axis, the other axes held at one combination.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trend {
    /// The axis.
    pub axis: String,
    /// The other axes' levels (`name=label, ...`), empty for a one-axis study.
    pub slice: String,
    /// Unit of the axis values (empty for plain numbers and for words).
    pub unit: String,
    /// Levels with at least one measured run.
    pub levels: usize,
    /// Measured runs.
    pub runs: usize,
    /// Least-squares slope of the peaks on the axis value, Pa per unit (numeric axes).
    pub slope_pa_per_unit: Option<f64>,
    /// Its 95 % confidence interval (at least 3 runs).
    pub slope_ci95_pa_per_unit: Option<[f64; 2]>,
    /// Mean peak at the last level minus the first, Pa.
    pub change_pa: f64,
    /// Standard error of `change_pa` (at least 2 packings at both ends).
    pub change_se_pa: Option<f64>,
    /// `change_pa` over the first level's mean peak.
    pub change_relative: f64,
    /// `increasing`, `decreasing`, or `flat` (not beyond the scatter).
    pub direction: &'static str,
    /// Numeric axes: the slope's interval excludes zero; words: the change exceeds
    /// [`SCATTER_FACTOR`] standard errors.
    pub beyond_scatter: bool,
    /// Every step between consecutive levels goes the trend's way by more than
    /// [`SCATTER_FACTOR`] standard errors.
    pub monotonic: bool,
}

/// The trends of every axis of `plan`, one per combination of the other axes' levels.
pub fn trends(plan: &Plan, stats: &[PointStats], results: &[RunResult]) -> Vec<Trend> {
    let mut out = Vec::new();
    for a in 0..plan.axes.len() {
        for points in plan.slices(a) {
            let slice = plan.slice_label(points[0], a);
            out.push(trend_of(plan, a, &points, stats, results, slice));
        }
    }
    out
}

/// The trend along axis `a` over `points` (one per level, in level order).
fn trend_of(
    plan: &Plan,
    a: usize,
    points: &[usize],
    stats: &[PointStats],
    results: &[RunResult],
    slice: String,
) -> Trend {
    let axis = &plan.axes[a];
    let x_of = |p: usize| axis.x[plan.points[p].levels[a]];
    let peaks: Vec<(f64, Stat)> = points
        .iter()
        .filter_map(|&p| stats[p].peak_deviator_pa.map(|s| (x_of(p), s)))
        .collect();
    let (xs, ys): (Vec<f64>, Vec<f64>) = results
        .iter()
        .filter(|r| points.contains(&r.point))
        .filter_map(|r| match &r.outcome {
            RunOutcome::Ok(m) => Some((x_of(r.point), m.peak_deviator_pa)),
            RunOutcome::Failed { .. } => None,
        })
        .unzip();
    let fit = axis.numeric.then(|| LinearFit::fit(&xs, &ys)).flatten();
    let ci = fit.and_then(|f| f.slope_ci95());
    let (first, last) = match (peaks.first(), peaks.last()) {
        (Some(f), Some(l)) => (f.1, l.1),
        _ => return empty_trend(axis, slice, xs.len()),
    };
    let change = last.mean - first.mean;
    let change_se = combined_se(&first, &last);
    let beyond = if axis.numeric {
        ci.is_some_and(|[lo, hi]| lo > 0.0 || hi < 0.0)
    } else {
        change_se.is_some_and(|se| change.abs() > SCATTER_FACTOR * se)
    };
    let sign = match (axis.numeric, fit) {
        (true, Some(f)) => f.slope.signum(),
        _ => change.signum(),
    };
    let monotonic = beyond
        && peaks.len() > 1
        && peaks.windows(2).all(|w| {
            let step = w[1].1.mean - w[0].1.mean;
            combined_se(&w[0].1, &w[1].1).is_some_and(|se| step * sign > SCATTER_FACTOR * se)
        });
    Trend {
        axis: axis.name.clone(),
        slice,
        unit: axis.unit.clone(),
        levels: peaks.len(),
        runs: xs.len(),
        slope_pa_per_unit: fit.map(|f| f.slope),
        slope_ci95_pa_per_unit: ci,
        change_pa: change,
        change_se_pa: change_se,
        change_relative: if first.mean != 0.0 {
            change / first.mean
        } else {
            0.0
        },
        direction: match (beyond, sign > 0.0) {
            (false, _) => "flat",
            (true, true) => "increasing",
            (true, false) => "decreasing",
        },
        beyond_scatter: beyond,
        monotonic,
    }
}

fn empty_trend(axis: &super::plan::Axis, slice: String, runs: usize) -> Trend {
    Trend {
        axis: axis.name.clone(),
        slice,
        unit: axis.unit.clone(),
        levels: 0,
        runs,
        slope_pa_per_unit: None,
        slope_ci95_pa_per_unit: None,
        change_pa: 0.0,
        change_se_pa: None,
        change_relative: 0.0,
        direction: "flat",
        beyond_scatter: false,
        monotonic: false,
    }
}

/// Standard error of the difference of two independent means.
fn combined_se(a: &Stat, b: &Stat) -> Option<f64> {
    Some(a.se()?.hypot(b.se()?))
}
