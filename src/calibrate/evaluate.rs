//! One evaluation of the cost: every (confining pressure, packing) run of one parameter set,
//! in parallel on the caller's pool, through the run log (logged runs are replayed, new ones
//! appended), then the lab data's analysis (the calibration's profile) and the weighted
//! relative errors.

use super::config::Calibration;
use super::model::TriaxialModel;
use super::runlog::{RunEntry, RunKey, RunLog};
use super::targets::{LabTargets, Property, Response, response_at};
use crate::analysis::properties::test_properties;
use crate::analysis::result::{Analysis, Curve, TestResult};
use crate::analysis::select::{poisson_ratio, youngs_modulus};
use crate::analysis::{AnalysisProfile, analyze_tests};
use crate::error::{Error, Result};
use crate::progress::{Observer, Silent};
use crate::scene::triaxial::spec::TriaxialSpec;
use crate::study::runner::run_jobs;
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
    /// Signed relative errors: one per peak, then E, nu, UCS and the friction coefficient
    /// (weighted) when targeted.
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
    pool: &'a rayon::ThreadPool,
    log: Mutex<RunLog>,
    state: Mutex<State>,
    observer: &'a dyn Observer,
}

/// The DEM runs an evaluator has used.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Usage {
    /// Distinct runs used (replayed ones included).
    pub runs: usize,
    /// How many of them came from the run log rather than being simulated in this call.
    pub replayed: usize,
    /// Their summed wall time (logged times for replayed ones), s.
    pub run_time_s: f64,
}

impl std::ops::Add for Usage {
    type Output = Usage;

    fn add(self, other: Usage) -> Usage {
        Usage {
            runs: self.runs + other.runs,
            replayed: self.replayed + other.replayed,
            run_time_s: self.run_time_s + other.run_time_s,
        }
    }
}

#[derive(Default)]
struct State {
    used: HashSet<String>,
    simulated: usize,
    wall_time_s: f64,
    history: Vec<Evaluation>,
}

impl<'a> Evaluator<'a> {
    /// An evaluator over an open run log, running on `pool` and reporting the runs used
    /// (out of the budget) and the best error to `observer`.
    pub fn new(
        cal: &'a Calibration,
        lab: &'a LabTargets,
        model: &'a dyn TriaxialModel,
        log: RunLog,
        pool: &'a rayon::ThreadPool,
        observer: &'a dyn Observer,
    ) -> Self {
        Evaluator {
            cal,
            lab,
            model,
            pool,
            log: Mutex::new(log),
            state: Mutex::new(State::default()),
            observer,
        }
    }

    /// Evaluates one parameter set (SI values, config order, inside the bounds).
    pub fn evaluate(&self, values: &[f64]) -> Result<Evaluation, Refusal> {
        let keys = self.keys(values, &self.lab_pressures(), &self.cal.seeds);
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
        st.simulated += simulated;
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
        let used = st.used.len() as u64;
        if simulated == 0 {
            self.observer.replayed(used);
        }
        self.observer
            .advance(used, &format!("best error {:.2} %", 100.0 * best));
        Ok(evaluation)
    }

    /// The same parameter set over other packings (`seeds`), outside the budget and the
    /// history: the packing scatter of a calibrated point. Runs are logged (and replayed on
    /// resume) like any other.
    pub fn over_packings(&self, values: &[f64], seeds: &[u64]) -> Result<Evaluation> {
        let keys = self.keys(values, &self.lab_pressures(), seeds);
        let (mut evaluation, _, _) = self.run_keys(values, &keys)?;
        evaluation.runs_after = self.state().used.len();
        Ok(evaluation)
    }

    /// The peak sigma1 (Pa) of each packing (`seeds`) of one parameter set at confining
    /// pressure `confining_pa`: a prediction outside the fit, the budget and the history.
    /// Runs are logged (and replayed on resume) like any other.
    pub fn predict(&self, values: &[f64], confining_pa: f64, seeds: &[u64]) -> Result<Vec<f64>> {
        let keys = self.keys(values, &[confining_pa], seeds);
        let runs = self.run_all(values, &keys)?;
        Ok(runs.iter().map(|(entry, _)| entry.peak_sigma1_pa).collect())
    }

    /// Runs (or replays) every key of one parameter set in parallel: each run's log entry,
    /// with the properties its model derived when it was fresh.
    fn run_all(
        &self,
        values: &[f64],
        keys: &[RunKey],
    ) -> Result<Vec<(RunEntry, Option<TestResult>)>> {
        let scene = self.cal.space.scene(values)?;
        let mut spec = scene.resolve()?;
        spec.analysis = self.cal.analysis;
        run_jobs(
            self.pool,
            keys,
            |_| 0.0,
            &Silent,
            |key| self.run_or_replay(&spec, key),
        )
        .into_iter()
        .collect()
    }

    /// Runs (or replays) every key of one parameter set and analyses the curves: the
    /// evaluation (`runs_after` left for the caller), the log entries, and how many runs
    /// were fresh.
    fn run_keys(
        &self,
        values: &[f64],
        keys: &[RunKey],
    ) -> Result<(Evaluation, Vec<RunEntry>, usize)> {
        let runs = self.run_all(values, keys)?;
        let simulated = runs.iter().filter(|(_, fresh)| fresh.is_some()).count();
        let props = &self.cal.analysis.properties;
        let mut entries = Vec::with_capacity(runs.len());
        let mut tests = Vec::with_capacity(runs.len());
        for (entry, fresh) in runs {
            tests.push(match fresh {
                Some(t) => t,
                None => test_properties(&entry.curve, props)?,
            });
            entries.push(entry);
        }
        let curves: Vec<Curve> = entries.iter().map(|e| e.curve.clone()).collect();
        let analysis = analyze_tests(tests, props);
        let response = response_at(&analysis, &self.lab.points);
        let residuals = self.residuals(&analysis, &response)?;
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

    /// The run log, for the next stage.
    pub fn into_log(self) -> RunLog {
        self.log
            .into_inner()
            .expect("no panics while holding the log")
    }

    /// Every evaluation so far, in order.
    pub fn history(&self) -> Vec<Evaluation> {
        self.state().history.clone()
    }

    /// The DEM runs used so far.
    pub fn usage(&self) -> Usage {
        let st = self.state();
        Usage {
            runs: st.used.len(),
            replayed: st.used.len() - st.simulated.min(st.used.len()),
            run_time_s: st.wall_time_s,
        }
    }

    /// The confining pressures of the fitted lab targets, Pa.
    fn lab_pressures(&self) -> Vec<f64> {
        self.lab.points.iter().map(|p| p.confining_pa).collect()
    }

    /// The run keys of one parameter set at `pressures` (Pa): pressure-major, then packing
    /// seed.
    fn keys(&self, values: &[f64], pressures: &[f64], seeds: &[u64]) -> Vec<RunKey> {
        let params: BTreeMap<String, f64> = self
            .cal
            .space
            .names()
            .into_iter()
            .zip(values.iter().copied())
            .collect();
        pressures
            .iter()
            .flat_map(|&p| seeds.iter().map(move |&seed| (p, seed)))
            .map(|(confining_pa, seed)| RunKey {
                params: params.clone(),
                confining_pa,
                seed,
                fidelity: self.cal.fidelity.name().into(),
                model: self.model.name().to_string(),
                analysis: (self.cal.analysis != AnalysisProfile::default())
                    .then_some(self.cal.analysis),
            })
            .collect()
    }

    /// The logged run with this key, or a fresh one (appended to the log) with the
    /// properties its model derived.
    fn run_or_replay(
        &self,
        spec: &TriaxialSpec,
        key: &RunKey,
    ) -> Result<(RunEntry, Option<TestResult>)> {
        if let Some(entry) = self.log.lock().expect("no panics holding the log").get(key) {
            return Ok((entry.clone(), None));
        }
        let mut spec = spec.clone();
        spec.confining_pa = key.confining_pa;
        spec.seed = key.seed;
        let run = self.model.run(&spec, key.confining_pa, key.seed)?;
        let props = run.properties;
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
        Ok((entry, Some(props)))
    }

    fn residuals(&self, analysis: &Analysis, dem: &Response) -> Result<Vec<f64>> {
        let mut r: Vec<f64> = dem
            .peaks_pa
            .iter()
            .zip(&self.lab.points)
            .map(|(d, l)| d / l.peak_sigma1_pa - 1.0)
            .collect();
        let (lab, w) = (&self.lab.response, &self.cal.weights);
        let (lab_mc, dem_mc) = (
            self.lab.analysis.envelope.mohr_coulomb.as_ref(),
            analysis.envelope.mohr_coulomb.as_ref(),
        );
        for p in Property::ALL {
            let weight = w.weight(p);
            if weight == 0.0 {
                continue;
            }
            let (name, lab, dem) = match p {
                Property::YoungsModulus => (
                    "Young's modulus",
                    lab.youngs_modulus_pa,
                    dem.youngs_modulus_pa,
                ),
                Property::PoissonRatio => ("Poisson's ratio", lab.poisson_ratio, dem.poisson_ratio),
                Property::Ucs => (
                    "the envelope's UCS",
                    lab_mc.map(|m| m.ucs_pa),
                    dem_mc.map(|m| m.ucs_pa),
                ),
                Property::FrictionCoefficient => (
                    "the envelope's friction coefficient",
                    lab_mc.map(|m| m.friction_coefficient),
                    dem_mc.map(|m| m.friction_coefficient),
                ),
            };
            let Some(l) = lab.filter(|l| *l != 0.0) else {
                return Err(Error::analysis(
                    "calibration targets",
                    format!("{name} is a target but the lab tests do not give one"),
                ));
            };
            let Some(d) = dem else {
                return Err(Error::analysis(
                    "calibration",
                    format!("{name} is a target but the simulated tests do not give one"),
                ));
            };
            r.push(weight * (d / l - 1.0));
        }
        Ok(r)
    }
}
