//! The physics-informed loop. The scaling relations of the linear + parallel-bond model
//! (reference dem.md 3.4) fix two directions of the search without extra runs:
//! - peaks are homogeneous of degree one in (bond strengths, sigma3), so scaling every free
//!   strength by `exp(t)` changes sigma1 at fixed sigma3 by `d sigma1/dt = sigma1 - n sigma3`
//!   (Euler's relation, n the slope of the simulated envelope); the envelope's UCS scales with
//!   them (`d ln UCS/dt = 1`), its slope and so its friction coefficient do not;
//! - E is linear in the stiffnesses at fixed ratios, so `d ln E/d ln(stiffness level) = 1`,
//!   and the peaks do not depend on it.
//!
//! Only the shape coordinates (strength ratios, friction, kn/ks, ...) need finite
//! differences, one evaluation each. The loop then takes Levenberg-Marquardt steps,
//! updating the Jacobian with Broyden's rank-one formula after every evaluation;
//! a coordinate pushed against a bound is frozen and the step re-solved without it.
//! The free stiffnesses move together (their ratios stay at the template's values).

mod layout;

use super::Stop;

use super::evaluate::{Evaluation, Evaluator, Refusal};
use super::params::ParamSpace;
use super::targets::{LabTargets, Property, TargetWeights};
use crate::error::Result;
use layout::{Coord, Layout};
use nalgebra::{DMatrix, DVector};

/// Largest move of any coordinate in one iteration at the start (a log step of 0.5 is a
/// factor 1.65; on a linear coordinate half its range), and always on a linear coordinate.
/// [`next_cap`] grows and shrinks it: a target far away along a well-modelled direction
/// (Poisson's ratio through the bond's kn/ks, a factor 5 on the main job) is reached in fewer
/// evaluations, a poorly modelled one is approached in shorter steps.
const STEP_CAP: f64 = 0.5;
/// The largest the step cap of a logarithmic coordinate grows to (a factor 7.4).
const STEP_CAP_LIMIT: f64 = 2.0;
/// Marquardt damping (relative to the diagonal of J^T J): start, smallest, and the value
/// beyond which the loop gives up (the step has shrunk to nothing).
const DAMPING_START: f64 = 1e-2;
const DAMPING_MIN: f64 = 1e-6;
const DAMPING_MAX: f64 = 1e4;
/// The loop stalls after this many evaluations in a row that lower the best score by less
/// than [`STALL_IMPROVEMENT`] (relative).
const STALL_EVALUATIONS: usize = 4;
const STALL_IMPROVEMENT: f64 = 0.01;
/// Peak error above which the loop rescales the strength level before any finite difference.
const LEVEL_FIRST_ABOVE: f64 = 0.1;
/// Factor the damping grows by after a worse step and shrinks by after a better one.
const DAMPING_FACTOR: f64 = 10.0;
/// A step whose linear model lowers the squared residuals by less than this fraction is no
/// step: the Jacobian has no direction left that helps (a flat response, whose secant
/// update zeroed its column), and the loop stalls instead of spending runs on it.
const NO_PREDICTED_PROGRESS: f64 = 1e-6;

/// What the physics columns need to know about the residual layout.
struct Rows {
    lab_peaks: Vec<f64>,
    sigma3: Vec<f64>,
    /// Row and weight of the E residual, when E is a target.
    youngs_modulus: Option<(usize, f64)>,
    /// Row and weight of the UCS residual, when the UCS is a target.
    ucs: Option<(usize, f64)>,
}

impl Rows {
    fn of(lab: &LabTargets, weights: &TargetWeights) -> Rows {
        let lab_peaks: Vec<f64> = lab.points.iter().map(|p| p.peak_sigma1_pa).collect();
        let peaks = lab_peaks.len();
        Rows {
            youngs_modulus: weights.row(peaks, Property::YoungsModulus),
            ucs: weights.row(peaks, Property::Ucs),
            sigma3: lab.points.iter().map(|p| p.confining_pa).collect(),
            lab_peaks,
        }
    }
}

/// Sets the physics columns of the Jacobian from an evaluation.
fn physics_columns(layout: &Layout, rows: &Rows, e: &Evaluation, j: &mut DMatrix<f64>) {
    let slope = envelope_slope(e);
    for (c, coord) in layout.coords.iter().enumerate() {
        match coord {
            Coord::StrengthLevel => {
                for (i, (&lab, &s3)) in rows.lab_peaks.iter().zip(&rows.sigma3).enumerate() {
                    j[(i, c)] = (e.response.peaks_pa[i] - slope * s3) / lab;
                }
                // The envelope's intercept scales with the strengths (its slope does not).
                if let Some((row, w)) = rows.ucs {
                    j[(row, c)] = e.residuals[row] + w;
                }
            }
            Coord::StiffnessLevel => {
                if let Some((row, w)) = rows.youngs_modulus {
                    // residual w (E/E_lab - 1) with E linear in the level: derivative w E/E_lab.
                    j[(row, c)] = e.residuals[row] + w;
                }
            }
            Coord::StrengthRatio(_) | Coord::Shape(_) => {}
        }
    }
}

/// The change of ln(strength level) that best fits the lab peaks by homogeneity: with the
/// simulated envelope's slope `n`, scaling the strengths by `lambda` moves each simulated
/// peak to `lambda (sigma1 - n sigma3) + n sigma3`; `lambda` minimises the squared relative
/// errors (a linear least-squares problem). Zero when the peaks give no usable answer.
fn strength_level_step(lab_peaks: &[f64], sigma3: &[f64], peaks: &[f64], n: f64) -> f64 {
    let (mut aa, mut ab) = (0.0, 0.0);
    for ((&lab, &s3), &peak) in lab_peaks.iter().zip(sigma3).zip(peaks) {
        let (a, b) = ((peak - n * s3) / lab, n * s3 / lab);
        aa += a * a;
        ab += a * (1.0 - b);
    }
    let lambda = ab / aa;
    if aa > 0.0 && lambda > 0.0 && lambda.is_finite() {
        lambda.ln()
    } else {
        0.0
    }
}

/// The slope n of the simulated Mohr-Coulomb envelope (1 when there is none).
fn envelope_slope(e: &Evaluation) -> f64 {
    e.analysis
        .envelope
        .mohr_coulomb
        .as_ref()
        .map_or(1.0, |mc| mc.n)
}

/// The Levenberg-Marquardt step over the free coordinates, with no coordinate `c` moving
/// more than `caps[c]`: a coordinate with a `fixed` move takes it (0: it stays), and the
/// others are solved for the residuals that move leaves. A coordinate whose solved move
/// exceeds its cap is held at the cap (the furthest over first) and the others re-solved, so
/// that the levels, whose columns the physics knows, still take their full move beside a
/// capped shape coordinate (a held coordinate stays held). Returns the step and whether the
/// cap held a coordinate.
fn step(
    j: &DMatrix<f64>,
    r: &[f64],
    fixed: &[Option<f64>],
    damping: f64,
    caps: &[f64],
) -> (Vec<f64>, bool) {
    let mut fixed = fixed.to_vec();
    let mut capped = false;
    loop {
        let d = damped_solve(j, r, &fixed, damping);
        let over = (0..d.len())
            .filter(|&c| fixed[c].is_none() && d[c].abs() > caps[c])
            .max_by(|&a, &b| (d[a].abs() / caps[a]).total_cmp(&(d[b].abs() / caps[b])));
        let Some(c) = over else {
            return (d, capped);
        };
        fixed[c] = Some(caps[c].copysign(d[c]));
        capped = true;
    }
}

/// The step cap after a trial whose largest move was `largest_move`: doubled (up to
/// [`STEP_CAP_LIMIT`]) after a better trial that the cap held, kept after a better one it did
/// not hold, and half that largest move (at most [`STEP_CAP`]) after a worse trial, so the
/// next trial is shorter than the one that failed.
fn next_cap(cap: f64, better: bool, capped: bool, largest_move: f64) -> f64 {
    match (better, capped) {
        (true, true) => (2.0 * cap).min(STEP_CAP_LIMIT),
        (true, false) => cap,
        (false, _) => STEP_CAP.min(0.5 * largest_move),
    }
}

/// The damped least-squares move of the coordinates without a `fixed` move, for the
/// residuals `r` that the fixed moves leave (the fixed ones take theirs).
fn damped_solve(j: &DMatrix<f64>, r: &[f64], fixed: &[Option<f64>], damping: f64) -> Vec<f64> {
    let cols: Vec<usize> = (0..j.ncols()).filter(|&c| fixed[c].is_none()).collect();
    let mut d: Vec<f64> = fixed.iter().map(|f| f.unwrap_or(0.0)).collect();
    if cols.is_empty() {
        return d;
    }
    let sub = DMatrix::from_fn(j.nrows(), cols.len(), |i, k| j[(i, cols[k])]);
    let rv = DVector::from_column_slice(r) + j * DVector::from_column_slice(&d);
    let mut a = sub.transpose() * &sub;
    let scale = (0..a.nrows())
        .map(|i| a[(i, i)])
        .fold(0.0f64, f64::max)
        .max(1e-30);
    for i in 0..a.nrows() {
        a[(i, i)] += damping * a[(i, i)].max(1e-12 * scale);
    }
    let b = -(sub.transpose() * rv);
    if let Some(sol) = a.lu().solve(&b) {
        for (k, &c) in cols.iter().enumerate() {
            d[c] = sol[k];
        }
    }
    d
}

/// Broyden's rank-one update of the Jacobian after a step `dx` that changed the residuals by `dr`.
fn broyden(j: &mut DMatrix<f64>, dx: &[f64], dr: &[f64]) {
    let dx2 = norm2(dx);
    if dx2 == 0.0 {
        return;
    }
    let dxv = DVector::from_column_slice(dx);
    let y = DVector::from_column_slice(dr) - &*j * &dxv;
    *j += y * dxv.transpose() / dx2;
}

/// How the loop ended, and the Jacobian it ended with (residuals by coordinates), which a
/// refinement at a costlier preset starts from: `None` when the loop stopped before its
/// finite differences; shape columns the finite differences had not reached are zero.
pub struct LoopEnd {
    /// Why the loop stopped.
    pub stop: Stop,
    /// The last Jacobian.
    pub jacobian: Option<DMatrix<f64>>,
}

impl LoopEnd {
    fn without_jacobian(stop: Stop) -> LoopEnd {
        LoopEnd {
            stop,
            jacobian: None,
        }
    }
}

/// Runs the physics-informed loop from the template's values.
pub fn run(
    ev: &Evaluator,
    space: &ParamSpace,
    lab: &LabTargets,
    weights: &TargetWeights,
    tolerance: f64,
) -> Result<LoopEnd> {
    let v0 = space.initial()?;
    let mut search = match Search::start(ev, space, lab, weights, tolerance, &v0)? {
        Ok(search) => search,
        Err(stop) => return Ok(LoopEnd::without_jacobian(stop)),
    };
    if let Some(stop) = search.strength_level_first()? {
        return Ok(LoopEnd::without_jacobian(stop));
    }
    let m = search.layout.coords.len();
    let mut jac = DMatrix::zeros(search.best.residuals.len(), m);
    physics_columns(&search.layout, &search.rows, &search.best, &mut jac);
    if let Some(stop) = search.finite_differences(&mut jac)? {
        return Ok(LoopEnd {
            stop,
            jacobian: Some(jac),
        });
    }
    search.quasi_newton(jac)
}

/// Carries an answer to another evaluator (a costlier fidelity preset): evaluates `start`
/// there, which measures how far the answer transfers, then takes quasi-Newton steps from
/// the Jacobian `jacobian` of the earlier loop with its physics columns (strength and
/// stiffness levels) set anew from that evaluation, so no finite differences are run at
/// the costlier preset. Without a Jacobian the shape coordinates start with none (Broyden
/// updates learn them).
pub fn refine(
    ev: &Evaluator,
    space: &ParamSpace,
    lab: &LabTargets,
    weights: &TargetWeights,
    tolerance: f64,
    start: (&[f64], Option<DMatrix<f64>>),
) -> Result<LoopEnd> {
    let (values, jacobian) = start;
    let search = match Search::start(ev, space, lab, weights, tolerance, values)? {
        Ok(search) => search,
        Err(stop) => return Ok(LoopEnd { stop, jacobian }),
    };
    let shape = (search.best.residuals.len(), search.layout.coords.len());
    let mut jac = jacobian.unwrap_or_else(|| DMatrix::zeros(shape.0, shape.1));
    debug_assert_eq!(
        jac.shape(),
        shape,
        "the same space and targets at both presets"
    );
    physics_columns(&search.layout, &search.rows, &search.best, &mut jac);
    search.quasi_newton(jac)
}

/// Evaluates `values`: the evaluation, or the stop a refusal means (`on_budget` when the
/// budget ran out; a failed run is an error).
fn evaluate_or_stop(
    ev: &Evaluator,
    values: &[f64],
    on_budget: Stop,
) -> Result<std::result::Result<Evaluation, Stop>> {
    match ev.evaluate(values) {
        Ok(e) => Ok(Ok(e)),
        Err(Refusal::Budget) => Ok(Err(on_budget)),
        Err(Refusal::Failed(err)) => Err(err),
    }
}

/// The loop's state: the best evaluation so far and its coordinates.
struct Search<'a> {
    ev: &'a Evaluator<'a>,
    space: &'a ParamSpace,
    layout: Layout,
    rows: Rows,
    tolerance: f64,
    best: Evaluation,
    x: Vec<f64>,
}

impl<'a> Search<'a> {
    /// The search from one evaluation of `values` (the layout's template is the space's
    /// initial values, so the stiffness ratios stay the template's); `Err` with the stop when
    /// that evaluation already converged.
    fn start(
        ev: &'a Evaluator<'a>,
        space: &'a ParamSpace,
        lab: &'a LabTargets,
        weights: &TargetWeights,
        tolerance: f64,
        values: &[f64],
    ) -> Result<std::result::Result<Search<'a>, Stop>> {
        let layout = Layout::new(space, space.initial()?, weights.youngs_modulus > 0.0);
        let best = match ev.evaluate(values) {
            Ok(e) => e,
            Err(refusal) => return super::first_evaluation_refused(refusal).map(Err),
        };
        if best.score <= tolerance {
            return Ok(Err(Stop::Converged));
        }
        Ok(Ok(Search {
            ev,
            space,
            x: layout.to_coords(space, &best.values),
            layout,
            rows: Rows::of(lab, weights),
            tolerance,
            best,
        }))
    }
}

impl Search<'_> {
    /// The largest peak error of an evaluation.
    fn peak_error(&self, e: &Evaluation) -> f64 {
        e.residuals[..self.rows.lab_peaks.len()]
            .iter()
            .fold(0.0f64, |m, r| m.max(r.abs()))
    }

    /// The strength level first when the peaks are far off: homogeneity gives it in closed
    /// form, so the finite differences of the shape coordinates are taken near the right level
    /// instead of where the response is far from linear. Judged on the peaks alone: other
    /// targets (E, nu) may dominate the score. `Some` when the loop stops here.
    fn strength_level_first(&mut self) -> Result<Option<Stop>> {
        let level = self
            .layout
            .coords
            .iter()
            .position(|c| *c == Coord::StrengthLevel);
        let Some(c) = level.filter(|_| self.peak_error(&self.best) > LEVEL_FIRST_ABOVE) else {
            return Ok(None);
        };
        let mut probe = self.x.clone();
        let slope = envelope_slope(&self.best);
        let rows = &self.rows;
        probe[c] += strength_level_step(
            &rows.lab_peaks,
            &rows.sigma3,
            &self.best.response.peaks_pa,
            slope,
        );
        let values = self.layout.to_values(self.space, &probe);
        let e = match evaluate_or_stop(self.ev, &values, Stop::BudgetExhausted)? {
            Ok(e) => e,
            Err(stop) => return Ok(Some(stop)),
        };
        if self.peak_error(&e) < self.peak_error(&self.best) {
            self.x = self.layout.to_coords(self.space, &e.values);
            self.best = e;
        }
        Ok((self.best.score <= self.tolerance).then_some(Stop::Converged))
    }

    /// One finite-difference evaluation per shape coordinate, into the Jacobian's columns.
    /// `Some` when the loop stops here.
    fn finite_differences(&self, jac: &mut DMatrix<f64>) -> Result<Option<Stop>> {
        let (layout, space, x) = (&self.layout, self.space, &self.x);
        for c in 0..layout.coords.len() {
            if matches!(
                layout.coords[c],
                Coord::StrengthLevel | Coord::StiffnessLevel
            ) {
                continue;
            }
            let h = layout.fd_step(space, c);
            let mut probe = x.clone();
            probe[c] += h;
            let mut values = layout.to_values(space, &probe);
            if layout.to_coords(space, &values)[c] == x[c] {
                probe[c] = x[c] - h;
                values = layout.to_values(space, &probe);
            }
            let moved = layout.to_coords(space, &values)[c] - x[c];
            let e = match evaluate_or_stop(self.ev, &values, Stop::BudgetExhausted)? {
                Ok(e) => e,
                Err(stop) => return Ok(Some(stop)),
            };
            if e.score <= self.tolerance {
                return Ok(Some(Stop::Converged));
            }
            if moved != 0.0 {
                for i in 0..jac.nrows() {
                    jac[(i, c)] = (e.residuals[i] - self.best.residuals[i]) / moved;
                }
            }
        }
        Ok(None)
    }

    /// The step of one iteration (no logarithmic coordinate moving more than `cap`, no
    /// linear one more than [`STEP_CAP`] nor `cap`): a coordinate the step carries past its
    /// bound moves to the bound (stays, when it is there already), and the others are
    /// re-solved for that shorter move. Returns the step, whether a coordinate at its bound
    /// was pushed against it, and whether the cap held a coordinate.
    fn bounded_step(&self, jac: &DMatrix<f64>, damping: f64, cap: f64) -> (Vec<f64>, bool, bool) {
        let (layout, space, x) = (&self.layout, self.space, &self.x);
        let m = layout.coords.len();
        let caps: Vec<f64> = (0..m)
            .map(|c| {
                if layout.is_linear(space, c) {
                    cap.min(STEP_CAP)
                } else {
                    cap
                }
            })
            .collect();
        let mut fixed = vec![None; m];
        let (mut d, mut capped) = step(jac, &self.best.residuals, &fixed, damping, &caps);
        let clamped = layout.to_coords(space, &layout.to_values(space, &add(x, &d)));
        let mut pushed = false;
        for c in 0..m {
            if (clamped[c] - (x[c] + d[c])).abs() > 1e-12 {
                let to_bound = clamped[c] - x[c];
                pushed |= to_bound.abs() < 1e-12;
                fixed[c] = Some(to_bound);
            }
        }
        if fixed.iter().any(Option::is_some) {
            (d, capped) = step(jac, &self.best.residuals, &fixed, damping, &caps);
        }
        (d, pushed, capped)
    }

    /// Levenberg-Marquardt steps with Broyden updates until convergence, a stall or the budget.
    fn quasi_newton(mut self, mut jac: DMatrix<f64>) -> Result<LoopEnd> {
        let stop = self.iterate(&mut jac)?;
        Ok(LoopEnd {
            stop,
            jacobian: Some(jac),
        })
    }

    fn iterate(&mut self, jac: &mut DMatrix<f64>) -> Result<Stop> {
        let (mut damping, mut cap) = (DAMPING_START, STEP_CAP);
        let (mut progress_mark, mut stale) = (self.best.score, 0);
        loop {
            if self.best.score <= self.tolerance {
                return Ok(Stop::Converged);
            }
            let (d, pushed, capped) = self.bounded_step(jac, damping, cap);
            let values = self.layout.to_values(self.space, &add(&self.x, &d));
            let x_try = self.layout.to_coords(self.space, &values);
            let dx: Vec<f64> = x_try.iter().zip(&self.x).map(|(a, b)| a - b).collect();
            let largest_move = dx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let hopeless = predicted_reduction(jac, &self.best.residuals, &dx)
                <= NO_PREDICTED_PROGRESS * norm2(&self.best.residuals);
            if largest_move < 1e-12
                || hopeless
                || damping > DAMPING_MAX
                || stale >= STALL_EVALUATIONS
            {
                return Ok(blocked_or(pushed, Stop::Stalled));
            }
            let on_budget = blocked_or(pushed, Stop::BudgetExhausted);
            let e = match evaluate_or_stop(self.ev, &values, on_budget)? {
                Ok(e) => e,
                Err(stop) => return Ok(stop),
            };
            let dr: Vec<f64> = e
                .residuals
                .iter()
                .zip(&self.best.residuals)
                .map(|(a, b)| a - b)
                .collect();
            broyden(jac, &dx, &dr);
            let better = e.score < self.best.score;
            cap = next_cap(cap, better, capped, largest_move);
            if better {
                physics_columns(&self.layout, &self.rows, &e, jac);
                self.best = e;
                self.x = x_try;
                damping = (damping / DAMPING_FACTOR).max(DAMPING_MIN);
            } else {
                damping *= DAMPING_FACTOR;
            }
            if self.best.score < progress_mark * (1.0 - STALL_IMPROVEMENT) {
                progress_mark = self.best.score;
                stale = 0;
            } else {
                stale += 1;
            }
        }
    }
}

/// Why the loop stopped short: a bound the step pushed against, or `other`.
fn blocked_or(pushed: bool, other: Stop) -> Stop {
    if pushed {
        Stop::UnreachableWithinBounds
    } else {
        other
    }
}

/// How much the linear model `r + J dx` lowers the sum of squared residuals.
fn predicted_reduction(j: &DMatrix<f64>, r: &[f64], dx: &[f64]) -> f64 {
    let r = DVector::from_column_slice(r);
    let after = &r + j * DVector::from_column_slice(dx);
    r.norm_squared() - after.norm_squared()
}

/// The sum of squares of `v`.
fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + y).collect()
}

#[cfg(test)]
mod tests;
