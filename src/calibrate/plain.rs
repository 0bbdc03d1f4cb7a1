//! The plain derivative-free baseline: argmin's Nelder-Mead over all free parameters, each
//! mapped to [0, 1] (in the log for log-scale parameters), minimising the same score as the
//! physics loop (the largest weighted relative error) through the same evaluator.

use super::Stop;
use super::evaluate::{Evaluator, Refusal};
use super::params::ParamSpace;
use crate::error::{Error, Result};
use argmin::core::{CostFunction, Executor, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use std::sync::Mutex;

/// Cost returned for a point that could not be evaluated during the simplex set-up
/// (argmin unwraps cost errors there); finite so the simplex arithmetic stays finite.
const PENALTY: f64 = 1e30;
/// Edge of the initial simplex, in unit coordinates.
const SIMPLEX_EDGE: f64 = 0.25;
/// Standard deviation of the simplex costs at which Nelder-Mead stops.
const SD_TOLERANCE: f64 = 1e-7;

struct Problem<'a> {
    ev: &'a Evaluator<'a>,
    space: &'a ParamSpace,
    /// Evaluations of the simplex set-up, after which errors may be returned to argmin.
    setup: usize,
    calls: &'a Mutex<usize>,
    refusal: &'a Mutex<Option<Refusal>>,
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let mut calls = self.calls.lock().expect("no panics holding the counter");
        *calls += 1;
        if self.refusal.lock().expect("no panics").is_some() {
            return stop_or_penalty(*calls, self.setup);
        }
        let values: Vec<f64> = u
            .iter()
            .zip(&self.space.free)
            .map(|(&u, p)| p.from_unit(u))
            .collect();
        match self.ev.evaluate(&values) {
            Ok(e) => Ok(e.score),
            Err(refusal) => {
                *self.refusal.lock().expect("no panics") = Some(refusal);
                stop_or_penalty(*calls, self.setup)
            }
        }
    }
}

fn stop_or_penalty(calls: usize, setup: usize) -> std::result::Result<f64, argmin::core::Error> {
    if calls <= setup {
        Ok(PENALTY)
    } else {
        Err(argmin::core::Error::msg("calibration stopped"))
    }
}

/// Runs Nelder-Mead from the template's values until the tolerance or the budget.
pub fn run(ev: &Evaluator, space: &ParamSpace, tolerance: f64) -> Result<Stop> {
    let x0: Vec<f64> = space
        .initial()?
        .iter()
        .zip(&space.free)
        .map(|(&v, p)| p.to_unit(v))
        .collect();
    let mut simplex = vec![x0.clone()];
    for i in 0..x0.len() {
        let mut vertex = x0.clone();
        vertex[i] += if x0[i] + SIMPLEX_EDGE <= 1.0 {
            SIMPLEX_EDGE
        } else {
            -SIMPLEX_EDGE
        };
        simplex.push(vertex);
    }
    let calls = Mutex::new(0);
    let refusal = Mutex::new(None);
    let problem = Problem {
        ev,
        space,
        setup: simplex.len(),
        calls: &calls,
        refusal: &refusal,
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(SD_TOLERANCE)
        .map_err(|e| Error::analysis("nelder-mead", e.to_string()))?;
    let outcome = Executor::new(problem, solver)
        .configure(|s| s.max_iters(u64::MAX).target_cost(tolerance))
        .run()
        .map(|r| r.state.termination_status.clone());
    match refusal.lock().expect("no panics").take() {
        Some(Refusal::Failed(e)) => return Err(e),
        Some(Refusal::Budget) => return Ok(Stop::BudgetExhausted),
        None => {}
    }
    let status = outcome.map_err(|e| Error::analysis("nelder-mead", e.to_string()))?;
    Ok(match status {
        TerminationStatus::Terminated(TerminationReason::TargetCostReached) => Stop::Converged,
        _ => Stop::Stalled,
    })
}
