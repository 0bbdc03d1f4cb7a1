//! Global parameters of a world (PFC 4.0 defaults) and their validation.

use super::damping::DEFAULT_LOCAL_DAMPING;
use super::math::Vec3;
use super::timestep::{DEFAULT_SAFETY, TimestepMode};
use crate::error::{Error, Result};

/// Global parameters of a world (PFC 4.0 defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Gravitational acceleration in m/s^2.
    pub gravity: Vec3,
    /// Local damping coefficient alpha (PFC default 0.7; 0 = off).
    pub local_damping: f64,
    /// Timestep choice.
    pub timestep: TimestepMode,
    /// Verlet skin in m; `None`: 0.2 times the smallest radius.
    pub skin: Option<f64>,
    /// Integrate rotations (false: spins stay as given and moments are ignored).
    pub rotation: bool,
    /// Keep the energy books (contact strain, slip, works); off saves some time per step.
    pub track_energy: bool,
    /// Update the contacts that allow it (linear law, no dashpot, no contact bond, at most
    /// one intact parallel bond, no energy books) four at a time in SIMD lanes where the CPU
    /// has AVX2 (x86-64). The results are the same to the bit either way; false: always one
    /// contact at a time.
    pub simd: bool,
    /// Threads that run a step's passes; `None`: as many as the rayon pool the world is
    /// stepped in. Results do not depend on it.
    pub threads: Option<usize>,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            gravity: Vec3::zeros(),
            local_damping: DEFAULT_LOCAL_DAMPING,
            timestep: TimestepMode::Auto {
                safety: DEFAULT_SAFETY,
            },
            skin: None,
            rotation: true,
            track_energy: true,
            simd: true,
            threads: None,
        }
    }
}

impl Params {
    /// Checks the safety factor (in (0, 1]), a given timestep (positive and finite), the
    /// local damping coefficient (in [0, 1)) and the thread count (at least 1); the error
    /// names the parameter.
    pub fn validate(&self) -> Result<()> {
        if self.threads == Some(0) {
            return Err(Error::parameter("threads", "must be at least 1"));
        }
        match self.timestep {
            TimestepMode::Auto { safety }
            | TimestepMode::Network { safety }
            | TimestepMode::Scaled { safety, .. }
                if !(safety > 0.0 && safety <= 1.0) =>
            {
                return Err(Error::parameter(
                    "safety",
                    format!("{safety} is outside (0, 1]"),
                ));
            }
            _ => {}
        }
        if let TimestepMode::Fixed { dt }
        | TimestepMode::Unchecked { dt }
        | TimestepMode::Scaled { dt, .. } = self.timestep
            && !(dt > 0.0 && dt.is_finite())
        {
            return Err(Error::parameter(
                "timestep",
                format!("must be positive, got {dt}"),
            ));
        }
        if !(0.0..1.0).contains(&self.local_damping) {
            return Err(Error::parameter("local_damping", "must be in [0, 1)"));
        }
        Ok(())
    }
}
