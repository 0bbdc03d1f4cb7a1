//! The run log: one JSON line per DEM run (parameters, confining pressure, seed, fidelity,
//! peak, E, nu, wall time and the reduced curve), flushed and fsynced after every run.
//! On `--resume` the log is replayed: a run whose key is logged is not run again. A last line
//! cut short by a kill is dropped (with a warning) and the file is truncated before it.

use crate::analysis::AnalysisProfile;
use crate::analysis::result::Curve;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// File name of the run log inside the output folder.
pub const RUN_LOG_FILE: &str = "runs.jsonl";

/// What identifies a run: the same key gives the same result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunKey {
    /// Free-parameter values, SI, by name.
    pub params: BTreeMap<String, f64>,
    /// Confining pressure, Pa.
    pub confining_pa: f64,
    /// Packing seed.
    pub seed: u64,
    /// Fidelity label.
    pub fidelity: String,
    /// The model that ran it (`dem`, or `surrogate` for the test double).
    #[serde(default = "dem_model")]
    pub model: String,
    /// The analysis profile the curve was reduced and measured by, when not the default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis: Option<AnalysisProfile>,
}

fn dem_model() -> String {
    "dem".into()
}

impl RunKey {
    /// The key as canonical text (sorted names, round-trip floats).
    pub fn text(&self) -> String {
        serde_json::to_string(self).expect("a run key is plain data")
    }
}

/// One logged run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunEntry {
    /// The run's key.
    pub key: RunKey,
    /// Peak deviator stress, Pa.
    pub peak_deviator_pa: f64,
    /// Peak axial stress sigma1, Pa.
    pub peak_sigma1_pa: f64,
    /// Young's modulus (first method available), Pa.
    pub youngs_modulus_pa: Option<f64>,
    /// Poisson's ratio (first method available).
    pub poisson_ratio: Option<f64>,
    /// Wall time of the run, s.
    pub wall_time_s: f64,
    /// The reduced curve.
    pub curve: Curve,
}

/// The open run log.
#[derive(Debug)]
pub struct RunLog {
    path: PathBuf,
    file: File,
    entries: HashMap<String, RunEntry>,
    /// Fault injection for crash-recovery tests: abort the process (no unwinding, no flush,
    /// like a kill) right after this many runs were appended (`TRIAX_ABORT_AFTER_RUNS`).
    abort_after: Option<usize>,
    appended: usize,
}

/// The environment variable that makes a calibration abort after its Nth appended run.
pub const ABORT_AFTER_RUNS: &str = "TRIAX_ABORT_AFTER_RUNS";

impl RunLog {
    /// Opens `dir/runs.jsonl`: replays it with `resume`; without, starts it empty (an
    /// existing non-empty log is an error rather than being overwritten).
    /// Returns the log and warnings (a dropped, half-written last line).
    pub fn open(dir: &Path, resume: bool) -> Result<(RunLog, Vec<String>)> {
        let path = dir.join(RUN_LOG_FILE);
        let mut entries = HashMap::new();
        let mut warnings = Vec::new();
        if resume && !path.is_file() {
            warnings.push(format!(
                "--resume: {} holds no run log; starting a new calibration",
                dir.display()
            ));
        }
        if resume && path.is_file() {
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
            let mut valid_len = 0;
            let lines: Vec<&str> = text.split_inclusive('\n').collect();
            for (i, line) in lines.iter().enumerate() {
                let complete = line.ends_with('\n');
                match serde_json::from_str::<RunEntry>(line.trim_end()) {
                    Ok(entry) if complete => {
                        entries.insert(entry.key.text(), entry);
                        valid_len += line.len();
                    }
                    _ if i + 1 == lines.len() => warnings.push(format!(
                        "{}:{}: dropped a half-written last run (killed mid-write?); it will be run again",
                        path.display(),
                        i + 1
                    )),
                    Err(e) => {
                        return Err(Error::parse(
                            &path,
                            Some(i + 1),
                            Some(e.column()),
                            format!("not a run-log entry: {e}"),
                        ));
                    }
                    Ok(_) => unreachable!("only the last line can lack its newline"),
                }
            }
            let file = OpenOptions::new()
                .write(true)
                .open(&path)
                .map_err(|e| Error::io(&path, e))?;
            file.set_len(valid_len as u64)
                .map_err(|e| Error::io(&path, e))?;
            drop(file);
        } else {
            if path.is_file() && std::fs::metadata(&path).is_ok_and(|m| m.len() > 0) {
                return Err(Error::parameter(
                    "--out",
                    format!(
                        "{} already holds runs: pass --resume to continue them, or choose another folder",
                        path.display()
                    ),
                ));
            }
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            File::create(&path).map_err(|e| Error::io(&path, e))?;
        }
        let file = OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        Ok((
            RunLog {
                path,
                file,
                entries,
                abort_after: std::env::var(ABORT_AFTER_RUNS)
                    .ok()
                    .and_then(|v| v.parse().ok()),
                appended: 0,
            },
            warnings,
        ))
    }

    /// The logged run with this key.
    pub fn get(&self, key: &RunKey) -> Option<&RunEntry> {
        self.entries.get(&key.text())
    }

    /// Number of logged runs.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no run is logged.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Appends a run: one line, flushed and fsynced before returning.
    pub fn append(&mut self, entry: RunEntry) -> Result<()> {
        let mut line =
            serde_json::to_string(&entry).map_err(|e| Error::analysis("run log", e.to_string()))?;
        line.push('\n');
        let io = |e| Error::io(&self.path, e);
        self.file.write_all(line.as_bytes()).map_err(io)?;
        self.file.flush().map_err(io)?;
        self.file.sync_data().map_err(io)?;
        self.entries.insert(entry.key.text(), entry);
        self.appended += 1;
        if self.abort_after == Some(self.appended) {
            std::process::abort();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(seed: u64) -> RunEntry {
        RunEntry {
            key: RunKey {
                params: [("rock.friction".to_string(), 0.1 + 0.2)]
                    .into_iter()
                    .collect(),
                confining_pa: 2e6,
                seed,
                fidelity: "full".into(),
                model: "dem".into(),
                analysis: None,
            },
            peak_deviator_pa: 4e7,
            peak_sigma1_pa: 4.2e7,
            youngs_modulus_pa: Some(6e9),
            poisson_ratio: None,
            wall_time_s: 1.5,
            curve: Curve {
                source: "test".into(),
                confining_pressure_pa: 2e6,
                axial_strain: vec![0.0, 1e-3],
                deviator_stress_pa: vec![0.0, 4e7],
                radial_strain: None,
                volumetric_strain: None,
                ..Curve::default()
            },
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("triax-runlog-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn appended_runs_replay_exactly_and_are_never_overwritten() {
        let dir = scratch("replay");
        let (mut log, _) = RunLog::open(&dir, false).unwrap();
        log.append(entry(1)).unwrap();
        log.append(entry(2)).unwrap();
        drop(log);
        let (log, warnings) = RunLog::open(&dir, true).unwrap();
        assert!(warnings.is_empty());
        assert_eq!(log.len(), 2);
        // Float keys survive the JSON round trip bit for bit (0.1 + 0.2 is not 0.3).
        assert_eq!(log.get(&entry(2).key), Some(&entry(2)));
        assert!(
            log.get(&RunKey {
                seed: 3,
                ..entry(1).key
            })
            .is_none()
        );
        let err = RunLog::open(&dir, false).unwrap_err().to_string();
        assert!(err.contains("--resume"), "{err}");
        assert_eq!(RunLog::open(&dir, true).unwrap().0.len(), 2);
    }

    #[test]
    fn a_cut_last_line_is_dropped_and_the_file_truncated_before_it() {
        let dir = scratch("cut");
        let (mut log, _) = RunLog::open(&dir, false).unwrap();
        log.append(entry(1)).unwrap();
        drop(log);
        let path = dir.join(RUN_LOG_FILE);
        let whole = std::fs::read_to_string(&path).unwrap();
        let line = serde_json::to_string(&entry(2)).unwrap();
        std::fs::write(&path, format!("{whole}{}", &line[..line.len() / 3])).unwrap();
        let (mut log, warnings) = RunLog::open(&dir, true).unwrap();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].contains(":2:"), "{warnings:?}");
        assert_eq!(log.len(), 1);
        log.append(entry(3)).unwrap();
        drop(log);
        let (log, warnings) = RunLog::open(&dir, true).unwrap();
        assert!(warnings.is_empty());
        assert_eq!(log.len(), 2);
    }

    #[test]
    fn a_broken_line_in_the_middle_is_an_error_naming_it() {
        let dir = scratch("broken");
        let (mut log, _) = RunLog::open(&dir, false).unwrap();
        log.append(entry(1)).unwrap();
        drop(log);
        let path = dir.join(RUN_LOG_FILE);
        let whole = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, format!("{{\"oops\": 1}}\n{whole}")).unwrap();
        let err = RunLog::open(&dir, true).unwrap_err().to_string();
        assert!(err.contains(&format!("{}:1", path.display())), "{err}");
    }
}
