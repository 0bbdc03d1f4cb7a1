//! Monitors of a running test: the unbalanced-force ratio and the inertial number
//! (quasi-static), the confinement statistics and the peak tracker of the shear stage.

use crate::dem::{ContactLaw, World};

/// Unbalanced-force ratio: mean magnitude of the particles' unbalanced forces over the mean
/// magnitude of the contact forces (ball-ball and ball-wall contacts carrying force), as YADE's
/// `unbalancedForce()`. About 1e-2 or less is a quasi-static state. Infinite without contacts.
pub fn unbalanced_ratio<L: ContactLaw>(world: &World<L>) -> f64 {
    let p = &world.particles;
    if p.is_empty() {
        return 0.0;
    }
    let unbalanced = p.force.iter().map(|f| f.norm()).sum::<f64>() / p.len() as f64;
    let (mut sum, mut n) = (0.0, 0usize);
    for set in [&world.contacts, &world.wall_contacts] {
        for (st, f) in set.states.iter().zip(&set.forces) {
            if st.is_active() {
                sum += f.force.norm();
                n += 1;
            }
        }
    }
    if n == 0 || sum == 0.0 {
        f64::INFINITY
    } else {
        unbalanced / (sum / n as f64)
    }
}

/// Largest inertial number of a quasi-static test: GDR MiDi (2004), "On dense granular flows",
/// Eur. Phys. J. E 14, 341-365, place the quasi-static regime at I below about 1e-3.
pub const QUASI_STATIC_INERTIAL_NUMBER: f64 = 1e-3;

/// The warning for a test whose largest inertial number `i_max` exceeds the quasi-static
/// criterion [`QUASI_STATIC_INERTIAL_NUMBER`]; `None` when it does not.
pub fn quasi_static_warning(i_max: f64) -> Option<String> {
    (i_max > QUASI_STATIC_INERTIAL_NUMBER).then(|| {
        format!(
            "not quasi-static: the inertial number reaches {i_max:.2e}, above {QUASI_STATIC_INERTIAL_NUMBER:e} (GDR MiDi 2004); lower the strain rate"
        )
    })
}

/// Inertial number `I = strain_rate d sqrt(rho / p)` (GDR MiDi 2004) for a strain rate (1/s),
/// mean particle diameter `d` (m), particle (inertial) density `rho` (kg/m^3) and mean stress
/// `p` (Pa); quasi-static for I below about 1e-3. Zero when `p` is not positive.
pub fn inertial_number(
    strain_rate: f64,
    diameter_m: f64,
    density: f64,
    mean_stress_pa: f64,
) -> f64 {
    if mean_stress_pa > 0.0 {
        strain_rate * diameter_m * (density / mean_stress_pa).sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertial_number_by_hand() {
        // 10/s, d = 1.25 mm, rho = 2650, p = 2.07 MPa: 10 * 1.25e-3 * sqrt(2650 / 2.07e6) = 4.47e-4.
        let i = inertial_number(10.0, 1.25e-3, 2650.0, 2.07e6);
        assert!((i - 10.0 * 1.25e-3 * (2650.0f64 / 2.07e6).sqrt()).abs() < 1e-15);
        assert!((i - 4.47e-4).abs() < 1e-6);
        assert_eq!(inertial_number(10.0, 1e-3, 2650.0, 0.0), 0.0);
    }

    #[test]
    fn the_quasi_static_warning_fires_only_above_1e_3() {
        let w = quasi_static_warning(2.5e-3).unwrap();
        assert!(w.contains("2.50e-3") && w.contains("1e-3"), "{w}");
        assert_eq!(quasi_static_warning(1e-3), None);
        assert_eq!(quasi_static_warning(4e-4), None);
    }
}

/// The confinement applied during shearing (from the strain the protocol counts it at).
#[derive(Default)]
pub(super) struct ConfinementStats {
    err2: f64,
    n: u64,
    sum: f64,
}

impl ConfinementStats {
    /// Takes the confinement applied, `confining`, against `target` (Pa).
    pub(super) fn add(&mut self, confining: f64, target: f64) {
        if target > 0.0 {
            self.err2 += ((confining - target) / target).powi(2);
        }
        self.sum += confining;
        self.n += 1;
    }

    /// RMS of (confinement - target) / target, `None` for a zero target or no samples.
    pub(super) fn rms_relative_error(&self, target: f64) -> Option<f64> {
        (target > 0.0 && self.n > 0).then(|| (self.err2 / self.n as f64).sqrt())
    }

    /// Mean confinement applied, Pa (`target` without samples).
    pub(super) fn mean(&self, target: f64) -> f64 {
        if self.n > 0 {
            self.sum / self.n as f64
        } else {
            target
        }
    }
}

/// The peak deviator so far and whether the curve has dropped far enough past it to stop.
pub(super) struct PeakTracker {
    /// Largest deviator so far, Pa.
    pub(super) q_peak: f64,
    /// Axial strain at it.
    pub(super) strain_at_peak: f64,
}

impl PeakTracker {
    /// No peak yet.
    pub(super) fn new() -> Self {
        PeakTracker {
            q_peak: f64::NEG_INFINITY,
            strain_at_peak: 0.0,
        }
    }

    /// Takes deviator `q` at `strain`; true if it is a new peak.
    pub(super) fn take(&mut self, q: f64, strain: f64) -> bool {
        let new = q > self.q_peak;
        if new {
            (self.q_peak, self.strain_at_peak) = (q, strain);
        }
        new
    }

    /// True once deviator `q` at `strain` is the fraction `drop` below the peak, at least
    /// `past` axial strain beyond it.
    pub(super) fn dropped(&self, q: f64, strain: f64, drop: f64, past: f64) -> bool {
        self.q_peak > 0.0 && q < (1.0 - drop) * self.q_peak && strain >= self.strain_at_peak + past
    }
}
