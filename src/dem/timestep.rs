//! Timestep control (PFC 4.0): the critical step of each ball is min(sqrt(m/k_tran),
//! sqrt(I/k_rot)) with k_tran and k_rot the sums of its contact and bond stiffnesses; the
//! step is a safety factor (default 0.8) times the smallest. The critical step of the actual
//! network (2 / omega_max, by power iteration) is larger in a packing, and a safety factor
//! times it takes fewer steps. Alternatively the user fixes the
//! step, or fixes it and scales inertial masses so that every ball is stable (density scaling).

/// PFC's default timestep safety factor.
pub const DEFAULT_SAFETY: f64 = 0.8;

/// How the world chooses its timestep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimestepMode {
    /// Safety factor times the critical step, re-evaluated at every neighbour-list rebuild.
    Auto {
        /// Safety factor (0 < f <= 1).
        safety: f64,
    },
    /// Safety factor times the critical step of the whole linearised network (power
    /// iteration, warm-started) over sqrt(1 + local damping), re-evaluated at every
    /// neighbour-list rebuild. Local damping alpha adds alpha |F| along the force in the
    /// half of each oscillation where the velocity opposes it, so leapfrog with damping is
    /// stable only below 2 / (omega_max sqrt(1 + alpha)).
    Network {
        /// Safety factor (0 < f <= 1).
        safety: f64,
    },
    /// A fixed step in s; stepping fails if it exceeds the critical step.
    Fixed {
        /// Step in s.
        dt: f64,
    },
    /// A fixed step in s that is not checked against the critical step (for stability
    /// studies only: an unstable step blows up and is reported as a numerical error).
    Unchecked {
        /// Step in s.
        dt: f64,
    },
    /// A fixed step in s with inertial masses raised where needed so that each ball's
    /// critical step is at least dt / safety (quasi-static runs only).
    Scaled {
        /// Step in s.
        dt: f64,
        /// Safety factor (0 < f <= 1).
        safety: f64,
    },
}

impl Default for TimestepMode {
    fn default() -> Self {
        TimestepMode::Auto {
            safety: DEFAULT_SAFETY,
        }
    }
}

/// Critical step in s of one ball with inertial mass `m` (kg), inertia `i` (kg m^2) and
/// stiffness sums `k_tran` (N/m), `k_rot` (N m/rad); infinite without stiffness.
#[inline]
pub fn critical_step(m: f64, i: f64, k_tran: f64, k_rot: f64) -> f64 {
    let t = if k_tran > 0.0 {
        (m / k_tran).sqrt()
    } else {
        f64::INFINITY
    };
    let r = if k_rot > 0.0 {
        (i / k_rot).sqrt()
    } else {
        f64::INFINITY
    };
    t.min(r)
}

/// Inertial mass and inertia that make a ball with true `m`, `i` stable at step `dt` with
/// `safety`: max(true, k (dt/safety)^2).
#[inline]
pub fn scaled_inertia(m: f64, i: f64, k_tran: f64, k_rot: f64, dt: f64, safety: f64) -> (f64, f64) {
    let s = (dt / safety).powi(2);
    (m.max(k_tran * s), i.max(k_rot * s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn critical_step_is_sqrt_m_over_k() {
        assert_eq!(critical_step(4.0, 1.0, 1.0, 0.0), 2.0);
        assert_eq!(critical_step(4.0, 1.0, 1.0, 4.0), 0.5);
        let (m, _) = scaled_inertia(1.0, 1.0, 100.0, 0.0, 0.8, 0.8);
        // scaled mass makes sqrt(m/k) = dt/safety = 1
        assert_eq!(critical_step(m, 1.0, 100.0, 0.0), 1.0);
    }
}
