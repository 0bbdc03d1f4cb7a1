//! The axial strain rate during shearing: the scene's `loading.strain_rate` throughout, or an
//! adaptive rate that shears `fast_factor` times faster while the bonded specimen is intact,
//! returns to the scene's rate once its bonds start to break (the damage that makes a peak
//! rate-dependent) and, with `resume_drop`, speeds up again once the deviator has fallen that
//! far below its peak. Each change of rate (the rise at the start included) is a half-cosine in
//! axial strain, so the platens never jump in speed.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// `[loading.adaptive_rate]`: how the loading rate follows the specimen (a `fast_factor` of 1,
/// the default, is the constant rate of source study eq. 17).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveRate {
    /// Multiple of `loading.strain_rate` while the specimen is intact (and after the peak,
    /// with `resume_drop`); 1 keeps the rate constant.
    #[serde(default = "one")]
    pub fast_factor: f64,
    /// Fraction of the bonds installed whose breaking during shearing ends the fast start
    /// (at least one bond).
    #[serde(default = "default_onset_cracks")]
    pub onset_cracks: f64,
    /// Drop of the deviator below its peak (fraction) from which the rate is fast again; the
    /// rate returns to the scene's if the deviator climbs back within half of it. `None`: the
    /// rate stays at the scene's after the onset.
    pub resume_drop: Option<f64>,
    /// Axial strain over which each change of rate is made (fraction).
    #[serde(default = "default_transition_strain")]
    pub transition_strain: f64,
}

fn one() -> f64 {
    1.0
}
fn default_onset_cracks() -> f64 {
    1e-3
}
fn default_transition_strain() -> f64 {
    1e-3
}

impl Default for AdaptiveRate {
    fn default() -> Self {
        AdaptiveRate {
            fast_factor: 1.0,
            onset_cracks: default_onset_cracks(),
            resume_drop: None,
            transition_strain: default_transition_strain(),
        }
    }
}

impl AdaptiveRate {
    /// The constant rate.
    pub fn constant() -> Self {
        Self::default()
    }

    /// True unless the rate is constant.
    pub fn is_adaptive(&self) -> bool {
        self.fast_factor != 1.0
    }

    /// Checks the settings; errors name the key under `key` (`loading.adaptive_rate`).
    pub fn validated(self, key: &str) -> Result<Self> {
        let bad = |name: &str, why: String| Err(Error::parameter(format!("{key}.{name}"), why));
        if !(self.fast_factor.is_finite() && self.fast_factor >= 1.0) {
            return bad("fast_factor", format!("{} is below 1", self.fast_factor));
        }
        if !(self.onset_cracks.is_finite() && (0.0..1.0).contains(&self.onset_cracks)) {
            return bad(
                "onset_cracks",
                format!("{} is outside [0, 1)", self.onset_cracks),
            );
        }
        if let Some(d) = self.resume_drop
            && !(d > 0.0 && d < 1.0)
        {
            return bad("resume_drop", format!("{d} is outside (0, 1)"));
        }
        if !(self.transition_strain.is_finite() && self.transition_strain >= 0.0) {
            return bad(
                "transition_strain",
                format!("{} is negative", self.transition_strain),
            );
        }
        Ok(self)
    }
}

/// Where the loading stands.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Before the onset of damage.
    Intact,
    /// At the scene's rate, from the onset (or back from `AfterPeak`).
    Damaging,
    /// Past the peak by `resume_drop`.
    AfterPeak,
}

/// A change of rate under way: from `from` to `to` (1/s) over the transition strain from
/// axial strain `at`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Change {
    from: f64,
    to: f64,
    at: f64,
}

/// How the rate acted during a run: the factor it used and where it changed (axial strains,
/// fractions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RateHistory {
    /// Multiple of the scene's rate while the specimen was intact: the setting's, or 1 where
    /// damage cannot be sensed.
    pub fast_factor: f64,
    /// Axial strain at which the rate fell to the scene's (the onset of damage), each time.
    pub slowed_at_strain: Vec<f64>,
    /// Axial strain at which the rate rose again after the peak, each time.
    pub fast_again_at_strain: Vec<f64>,
}

impl Default for RateHistory {
    fn default() -> Self {
        RateHistory {
            fast_factor: 1.0,
            slowed_at_strain: Vec::new(),
            fast_again_at_strain: Vec::new(),
        }
    }
}

/// The rate controller of one shear stage.
#[derive(Debug, Clone)]
pub struct RateSchedule {
    settings: AdaptiveRate,
    scene_rate: f64,
    /// Bonds that must break before the onset.
    onset_bonds: usize,
    phase: Phase,
    change: Change,
    history: RateHistory,
}

impl RateSchedule {
    /// The schedule at the scene's rate `scene_rate` (1/s) for a specimen with `bonds`
    /// installed: without bonds there is no damage to sense, so the rate is the scene's
    /// throughout.
    pub fn new(settings: AdaptiveRate, scene_rate: f64, bonds: usize) -> Self {
        let settings = if bonds > 0 {
            settings
        } else {
            AdaptiveRate::constant()
        };
        let to = settings.fast_factor * scene_rate;
        RateSchedule {
            settings,
            scene_rate,
            onset_bonds: ((settings.onset_cracks * bonds as f64).ceil() as usize).max(1),
            phase: Phase::Intact,
            change: Change {
                from: scene_rate,
                to,
                at: 0.0,
            },
            history: RateHistory {
                fast_factor: settings.fast_factor,
                ..RateHistory::default()
            },
        }
    }

    /// The rate at axial strain `strain`, 1/s.
    pub fn rate(&self, strain: f64) -> f64 {
        let Change { from, to, at } = self.change;
        let width = self.settings.transition_strain;
        let w = if width > 0.0 {
            ((strain - at) / width).clamp(0.0, 1.0)
        } else {
            1.0
        };
        from + (to - from) * 0.5 * (1.0 - (PI * w).cos())
    }

    /// Takes the state at a sample: `cracks` broken since shearing started, deviator `q` and
    /// the peak deviator so far `q_peak` (Pa) at axial strain `strain`.
    pub fn update(&mut self, strain: f64, cracks: usize, q: f64, q_peak: f64) {
        if !self.settings.is_adaptive() {
            return;
        }
        let fast = self.settings.fast_factor * self.scene_rate;
        let next = match self.phase {
            Phase::Intact if cracks >= self.onset_bonds => Some(Phase::Damaging),
            Phase::Damaging => self
                .settings
                .resume_drop
                .filter(|&d| q_peak > 0.0 && q < (1.0 - d) * q_peak)
                .map(|_| Phase::AfterPeak),
            Phase::AfterPeak => self
                .settings
                .resume_drop
                .filter(|&d| q >= (1.0 - 0.5 * d) * q_peak)
                .map(|_| Phase::Damaging),
            Phase::Intact => None,
        };
        if let Some(phase) = next {
            let to = match phase {
                Phase::AfterPeak => {
                    self.history.fast_again_at_strain.push(strain);
                    fast
                }
                _ => {
                    self.history.slowed_at_strain.push(strain);
                    self.scene_rate
                }
            };
            self.change = Change {
                from: self.rate(strain),
                to,
                at: strain,
            };
            self.phase = phase;
        }
    }

    /// Where the rate changed so far.
    pub fn history(&self) -> &RateHistory {
        &self.history
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn adaptive(resume: Option<f64>) -> AdaptiveRate {
        AdaptiveRate {
            fast_factor: 4.0,
            onset_cracks: 0.01,
            resume_drop: resume,
            transition_strain: 1e-3,
        }
    }

    #[test]
    fn constant_rate_never_changes() {
        let mut s = RateSchedule::new(AdaptiveRate::constant(), 2.5, 1000);
        s.update(0.01, 500, 1.0, 2.0);
        assert_eq!(s.rate(0.0), 2.5);
        assert_eq!(s.rate(0.02), 2.5);
        assert!(s.history().slowed_at_strain.is_empty());
    }

    #[test]
    fn without_bonds_the_rate_is_the_scenes() {
        let mut s = RateSchedule::new(adaptive(Some(0.05)), 2.5, 0);
        s.update(0.01, 0, 80.0, 100.0);
        assert_eq!((s.rate(0.0), s.rate(0.02)), (2.5, 2.5));
    }

    #[test]
    fn slows_at_the_onset_and_speeds_up_after_the_peak() {
        // 1000 bonds at 1 %: the onset is the tenth broken bond.
        let mut s = RateSchedule::new(adaptive(Some(0.1)), 2.0, 1000);
        // The rise from the scene's rate over the transition strain.
        assert_eq!((s.rate(0.0), s.rate(0.001)), (2.0, 8.0));
        s.update(0.004, 9, 50.0, 50.0);
        assert_eq!(s.rate(0.004), 8.0, "nine cracks are not the onset");
        s.update(0.005, 10, 60.0, 60.0);
        assert_eq!(
            s.rate(0.005),
            8.0,
            "the change starts where the onset is seen"
        );
        assert!((s.rate(0.0055) - 5.0).abs() < 1e-12, "half way: the mean");
        assert_eq!(s.rate(0.006), 2.0);
        s.update(0.008, 300, 91.0, 100.0);
        assert_eq!(s.rate(0.01), 2.0, "a 9 % drop is not yet past the peak");
        s.update(0.01, 400, 89.0, 100.0);
        assert_eq!(s.rate(0.011), 8.0);
        // Back within half the drop of the peak: the scene's rate again, from the present one.
        s.update(0.0105, 420, 95.0, 100.0);
        assert_eq!(s.rate(0.0115), 2.0);
        let h = s.history();
        assert_eq!(h.slowed_at_strain, vec![0.005, 0.0105]);
        assert_eq!(h.fast_again_at_strain, vec![0.01]);
    }

    #[test]
    fn settings_are_checked_by_name() {
        let bad = AdaptiveRate {
            fast_factor: 0.5,
            ..AdaptiveRate::default()
        };
        let err = bad.validated("loading.adaptive_rate").unwrap_err();
        assert!(
            err.to_string()
                .contains("loading.adaptive_rate.fast_factor")
        );
        let bad = AdaptiveRate {
            resume_drop: Some(1.5),
            ..adaptive(None)
        };
        let err = bad.validated("loading.adaptive_rate").unwrap_err();
        assert!(err.to_string().contains("resume_drop"));
    }
}
