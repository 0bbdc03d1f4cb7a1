//! The specimen's boundaries, one controller each behind [`Boundary`]: the servo-controlled
//! lateral wall ([`servo_wall`], a displacement boundary), the flexible membrane
//! ([`membrane`], a stress boundary) and the platens ([`platens`]). Each file keeps its pure
//! law next to its controller; the servo law the wall and the platens share is here.

pub mod membrane;
pub mod platens;
pub mod servo_wall;

pub use membrane::{Membrane, membrane_forces, radially_inward};
pub use platens::{Platens, platen_speed};
pub use servo_wall::{ServoWall, cylinder_stress};

use crate::dem::{ContactLaw, World};
use crate::error::Result;

/// The specimen as the boundaries see it before a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Specimen {
    /// Platen gap, m.
    pub height_m: f64,
    /// Current radius, m (measured at the lateral boundary).
    pub radius_m: f64,
    /// Axial strain since the start of shearing (0 before it).
    pub axial_strain: f64,
}

/// The stage of the test a boundary acts in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stage {
    /// Isotropic consolidation: each boundary servo-controlled to its target stress.
    Consolidation,
    /// Shearing, `time_s` seconds after its start.
    Shear {
        /// Time since the start of shearing, s.
        time_s: f64,
        /// The strain rate of this step over the scene's `loading.strain_rate` (1 at a
        /// constant rate, above 1 while an adaptive rate is fast).
        rate_factor: f64,
    },
}

/// A boundary of the specimen.
pub trait Boundary<L: ContactLaw>: Send {
    /// Sets the boundary (wall velocities or particle forces) for the next step.
    fn control(&mut self, world: &mut World<L>, specimen: &Specimen, stage: Stage) -> Result<()>;
    /// The stress the boundary delivers to the specimen, Pa: the axial stress at the
    /// platens, the confinement at a lateral boundary.
    fn delivered_pa(&self, world: &World<L>, specimen: &Specimen) -> f64;
    /// Consolidation is over: shearing starts from the present state.
    fn start_shearing(&mut self, world: &mut World<L>);
}

/// A lateral boundary, where the specimen's radius is measured.
pub trait Lateral<L: ContactLaw>: Boundary<L> {
    /// The specimen's current radius, m.
    fn radius_m(&self, world: &World<L>) -> f64;
    /// The total membrane force over the lateral area, Pa (`None` but for a membrane).
    fn membrane_effective_pa(&self, _world: &World<L>, _specimen: &Specimen) -> Option<f64> {
        None
    }
}

/// Servo gain of Potyondy & Cundall (2004): the wall velocity per unit stress error,
/// `G = alpha A / (k_sum dt)`, with `k_sum` the summed normal stiffness of the wall's contacts
/// (k_n^w N_c) and `alpha` (< 1, typically 0.5) the relaxation factor, m/(s Pa).
/// Returns 0 when the wall touches nothing (then the servo has no stiffness to act on).
pub fn servo_gain(
    relaxation: f64,
    area_m2: f64,
    contact_stiffness_sum: f64,
    timestep_s: f64,
) -> f64 {
    if contact_stiffness_sum > 0.0 {
        relaxation * area_m2 / (contact_stiffness_sum * timestep_s)
    } else {
        0.0
    }
}

/// A servo-controlled wall's velocity (away from the specimen positive), m/s:
/// `G (sigma_measured - sigma_target) + feed` ([`ServoFeed`], 0 but for a faster adaptive
/// rate), clamped to `max_speed`. A wall that pushes harder than the target moves away.
pub fn servo_velocity(
    gain: f64,
    measured_pa: f64,
    target_pa: f64,
    feed: f64,
    max_speed: f64,
) -> f64 {
    (gain * (measured_pa - target_pa) + feed).clamp(-max_speed, max_speed)
}

/// Steps over which a servo's fed-forward velocity is averaged: long against the step-to-step
/// chatter of the wall's contacts (fed forward unaveraged, it raised the lag it was meant to
/// remove), short against a change of loading rate (hundreds of steps and more).
const FEED_SMOOTHING_STEPS: f64 = 20.0;

/// A servo's velocity fed forward while the loading runs faster than the scene's rate: its own
/// velocity averaged (exponentially) over about [`FEED_SMOOTHING_STEPS`] steps, of which it
/// carries `1 - 1 / rate_factor` into each step. A servo that follows the specimen at speed v
/// holds the stress error v / G; with the feed its error in a steady state is
/// v / (rate_factor G), the error it holds at the scene's rate, so a faster adaptive rate
/// confines the specimen as the constant rate does. Nothing is fed at the scene's rate.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ServoFeed {
    /// The averaged velocity, m/s.
    mean_velocity: f64,
}

impl ServoFeed {
    /// The velocity to add to this step's servo velocity, m/s.
    pub fn feed(&self, rate_factor: f64) -> f64 {
        if rate_factor > 1.0 {
            (1.0 - 1.0 / rate_factor) * self.mean_velocity
        } else {
            0.0
        }
    }

    /// Takes this step's velocity `v` (m/s) into the average.
    pub fn record(&mut self, v: f64) {
        self.mean_velocity += (v - self.mean_velocity) / FEED_SMOOTHING_STEPS;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall servo pressing on a surface that moves outward at `surface_speed`: the stress
    /// error after `steps` steps with the feed at `rate_factor` (stress rises with the
    /// overlap, k_sum (surface - wall) dt / A per step).
    fn follow(surface_speed: f64, rate_factor: f64, steps: usize) -> f64 {
        let (alpha, area, k_sum, dt, target) = (0.5, 1e-3, 4e7, 1e-7, 2e6);
        let gain = servo_gain(alpha, area, k_sum, dt);
        let (mut stress, mut feed) = (target, ServoFeed::default());
        for _ in 0..steps {
            let v = servo_velocity(gain, stress, target, feed.feed(rate_factor), f64::INFINITY);
            feed.record(v);
            stress += k_sum * (surface_speed - v) * dt / area;
        }
        stress - target
    }

    #[test]
    fn feed_keeps_the_scene_rates_error_at_a_faster_rate() {
        // Without the feed the error grows with the speed followed (v / G); with it a
        // surface up to eight times faster leaves the error of the scene's rate.
        let (u0, steps) = (1e-3, 2000);
        let base = follow(u0, 1.0, steps);
        let gain = servo_gain(0.5, 1e-3, 4e7, 1e-7);
        assert!(base > 0.0 && (base - u0 / gain).abs() < 1e-9 * base);
        assert!((follow(4.0 * u0, 1.0, steps) - 4.0 * base).abs() < 1e-9 * base);
        for factor in [2.0, 4.0, 8.0] {
            let fed = follow(factor * u0, factor, steps);
            assert!(
                (fed - base).abs() < 1e-6 * base,
                "{factor}: {fed} vs {base}"
            );
        }
        let mut feed = ServoFeed::default();
        feed.record(20.0);
        assert_eq!((feed.feed(1.0), feed.feed(4.0)), (0.0, 0.75));
    }

    #[test]
    fn servo_step_halves_the_error_at_relaxation_one_half() {
        // With k_sum = k N_c, one step of the gain velocity changes the wall stress by
        // k_sum * v * dt / A = alpha * error: the error shrinks by the factor (1 - alpha).
        let (alpha, area, k_sum, dt) = (0.5, 1e-3, 4e7, 1e-7);
        let g = servo_gain(alpha, area, k_sum, dt);
        let error = 1e5;
        let v = servo_velocity(g, 2e6 + error, 2e6, 0.0, f64::INFINITY);
        let stress_change = k_sum * v * dt / area;
        assert!((stress_change - alpha * error).abs() < 1e-6 * error);
        assert_eq!(servo_velocity(g, 3e6, 2e6, 0.0, 0.1), 0.1);
        assert_eq!(servo_gain(0.5, area, 0.0, dt), 0.0);
    }
}
