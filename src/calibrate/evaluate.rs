//! One evaluation of the cost: every (confining pressure, packing) run of one parameter set,
//! in parallel, through the run log (logged runs are replayed, new ones appended), then the
//! same analysis as the lab data and the weighted relative errors.

use super::config::Calibration;
use super::model::TriaxialModel;
use super::progress::Progress;
use super::runlog::{RunEntry, RunKey, RunLog};
use super::targets::{
    LabTargets, Response, analyze_model_curves, poisson_ratio, response_at, youngs_modulus,
};
use crate::analysis::properties::{PropertyOptions, test_properties};
use crate::analysis::result::{Analysis, Curve};
use crate::error::{Error, Result};
use crate::scene::triaxial::spec::TriaxialSpec;
use rayon::prelude::*;
use std::collections::{BTreeMap, HashSet};
use std::sync::Mutex;

/// One evaluated parameter set.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Free-parameter values, SI (config order).
    pub values: Vec<f64>,
    /// The simulated curves (pressure-major, then packing).
    pub curves: Vec<Curve>,
    /// Their analysis.
    pub analysis: Analysis,
    /// The response at the target pressures.
    pub response: Response,
    /// Signed relative errors: one per peak, then E and nu (weighted) when targeted.
    pub residuals: Vec<f64>,
    /// Largest absolute residual: the figure compared with the tolerance.
    pub score: f64,
    /// DEM runs used so far when this evaluation finished.
    pub runs_after: usize,
}

/// Why an evaluation did not happen.
#[derive(Debug)]
pub enum Refusal {
    /// The run or wall-time budget would be exceeded.
    Budget,
    /// A run or its analysis failed.
    Failed(Error),
}

impl From<Error> for Refusal {
    fn from(e: Error) -> Self {
        Refusal::Failed(e)
    }
}

/// The shared evaluator of both optimisers.
pub struct Evaluator<'a> {
    cal: &'a Calibration,
    lab: &'a LabTargets,
    model: &'a dyn TriaxialModel,
    pool: rayon::ThreadPool,
    log: Mutex<RunLog>,
    state: Mutex<State>,
    progress: &'a Progress,
}

#[derive(Default)]
struct State {
    used: HashSet<String>,
    wall_time_s: f64,
    history: Vec<Evaluation>,
}

impl<'a> Evaluator<'a> {
    /// An evaluator over an open run log; `workers` = 0 uses all cores.
    pub fn new(
        cal: &'a Calibration,
        lab: &'a LabTargets,
        model: &'a dyn TriaxialModel,
        log: RunLog,
        workers: usize,
        progress: &'a Progress,
    ) -> Result<Self> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(workers)
            .build()
            .map_err(|e| Error::parameter("--workers", e.to_string()))?;
        Ok(Evaluator {
            cal,
            lab,
            model,
            pool,
            log: Mutex::new(log),
            state: Mutex::new(State::default()),
            progress,
        })
    }

    /// Evaluates one parameter set (SI values, config order, inside the bounds).
    pub fn evaluate(&self, values: &[f64]) -> Result<Evaluation, Refusal> {
        let keys = self.keys(values, &self.cal.seeds);
        {
            let st = self.state();
            let new = keys.iter().filter(|k| !st.used.contains(&k.text())).count();
            let over_time = self
                .cal
                .max_wall_time_s
                .is_some_and(|limit| st.wall_time_s >= limit);
            if st.used.len() + new > self.cal.max_runs || (new > 0 && over_time) {
                return Err(Refusal::Budget);
            }
        }
        let (mut evaluation, entries, simulated) = self.run_keys(values, &keys)?;
        let mut st = self.state();
        for (key, entry) in keys.iter().zip(&entries) {
            if st.used.insert(key.text()) {
                st.wall_time_s += entry.wall_time_s;
            }
        }
        evaluation.runs_after = st.used.len();
        st.history.push(evaluation.clone());
        let best = st
            .history
            .iter()
            .map(|e| e.score)
            .fold(f64::INFINITY, f64::min);
        self.progress.update(st.used.len(), best, simulated);
        Ok(evaluation)
    }

    /// The same parameter set over other packings (`seeds`), outside the budget and the
    /// history: the packing scatter of a calibrated point. Runs are logged (and replayed on
    /// resume) like any other.
    pub fn over_packings(&self, values: &[f64], seeds: &[u64]) -> Result<Evaluation> {
        let (mut evaluation, _, _) = self.run_keys(values, &self.keys(values, seeds))?;
        evaluation.runs_after = self.state().used.len();
        Ok(evaluation)
    }

    /// Runs (or replays) every key of one parameter set in parallel and analyses the curves:
    /// the evaluation (`runs_after` left for the caller), the log entries, and how many runs
    /// were fresh.
    fn run_keys(
        &self,
        values: &[f64],
        keys: &[RunKey],
    ) -> Result<(Evaluation, Vec<RunEntry>, usize)> {
        let scene = self.cal.space.scene(values)?;
        let spec = scene.resolve()?;
        let runs: Vec<(RunEntry, bool)> = self.pool.install(|| {
            keys.par_iter()
                .map(|key| self.run_or_replay(&spec, key))
                .collect::<Result<Vec<_>>>()
        })?;
        let simulated = runs.iter().filter(|(_, fresh)| *fresh).count();
        let entries: Vec<RunEntry> = runs.into_iter().map(|(entry, _)| entry).collect();
        let curves: Vec<Curve> = entries.iter().map(|e| e.curve.clone()).collect();
        let analysis = analyze_model_curves(&curves)?;
        let response = response_at(&analysis, &self.lab.points);
        let residuals = self.residuals(&response)?;
        let score = residuals.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        let evaluation = Evaluation {
            values: values.to_vec(),
            curves,
            analysis,
            response,
            residuals,
            score,
            runs_after: 0,
        };
        Ok((evaluation, entries, simulated))
    }

    fn state(&self) -> std::sync::MutexGuard<'_, State> {
        self.state
            .lock()
            .expect("no panics while holding the state")
    }

    /// Every evaluation so far, in order.
    pub fn history(&self) -> Vec<Evaluation> {
        self.state().history.clone()
    }

    /// Distinct DEM runs used so far, and their summed wall time (s).
    pub fn usage(&self) -> (usize, f64) {
        let st = self.state();
        (st.used.len(), st.wall_time_s)
    }

    /// The run keys of one evaluation: pressure-major, then packing seed.
    fn keys(&self, values: &[f64], seeds: &[u64]) -> Vec<RunKey> {
        let params: BTreeMap<String, f64> = self
            .cal
            .space
            .names()
            .into_iter()
            .zip(values.iter().copied())
            .collect();
        self.lab
            .points
            .iter()
            .flat_map(|p| seeds.iter().map(move |&seed| (p.confining_pa, seed)))
            .map(|(confining_pa, seed)| RunKey {
                params: params.clone(),
                confining_pa,
                seed,
                fidelity: self.cal.fidelity.name().into(),
                model: self.model.name().to_string(),
            })
            .collect()
    }

    /// The logged run with this key, or a fresh one (appended to the log); `true` when fresh.
    fn run_or_replay(&self, spec: &TriaxialSpec, key: &RunKey) -> Result<(RunEntry, bool)> {
        if let Some(entry) = self.log.lock().expect("no panics holding the log").get(key) {
            return Ok((entry.clone(), false));
        }
        let mut spec = spec.clone();
        spec.confining_pa = key.confining_pa;
        spec.seed = key.seed;
        let run = self.model.run(&spec, key.confining_pa, key.seed)?;
        let props = test_properties(&run.curve, &PropertyOptions::default())?;
        let entry = RunEntry {
            key: key.clone(),
            peak_deviator_pa: props.peak.deviator_stress_pa,
            peak_sigma1_pa: props.peak.sigma1_pa,
            youngs_modulus_pa: youngs_modulus(&props),
            poisson_ratio: poisson_ratio(&props),
            wall_time_s: run.wall_time_s,
            curve: run.curve,
        };
        self.log
            .lock()
            .expect("no panics holding the log")
            .append(entry.clone())?;
        Ok((entry, true))
    }

    fn residuals(&self, dem: &Response) -> Result<Vec<f64>> {
        let mut r: Vec<f64> = dem
            .peaks_pa
            .iter()
            .zip(&self.lab.points)
            .map(|(d, l)| d / l.peak_sigma1_pa - 1.0)
            .collect();
        let lab = &self.lab.response;
        let pairs = [
            (
                "Young's modulus",
                self.cal.youngs_modulus_weight,
                lab.youngs_modulus_pa,
                dem.youngs_modulus_pa,
            ),
            (
                "Poisson's ratio",
                self.cal.poisson_ratio_weight,
                lab.poisson_ratio,
                dem.poisson_ratio,
            ),
        ];
        for (name, weight, lab, dem) in pairs {
            if weight == 0.0 {
                continue;
            }
            let Some(l) = lab.filter(|l| *l != 0.0) else {
                return Err(Error::analysis(
                    "calibration targets",
                    format!("{name} is a target but the lab tests do not give one"),
                ));
            };
            let Some(d) = dem else {
                return Err(Error::analysis(
                    "calibration",
                    format!("{name} is a target but a simulated curve does not give one"),
                ));
            };
            r.push(weight * (d / l - 1.0));
        }
        Ok(r)
    }
}
