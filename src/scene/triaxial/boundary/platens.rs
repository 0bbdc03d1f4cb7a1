//! The two platens: servo-controlled to the axial target during consolidation, then driven
//! toward each other at the speed of source study eq. 17 (half-cosine start) during shearing,
//! at the strain rate the protocol sets for each step.

use super::{Boundary, Specimen, Stage, servo_gain, servo_velocity};
use crate::dem::{ContactLaw, Vec3, WallId, WallShape, World};
use crate::error::Result;
use std::f64::consts::PI;

/// Source study eq. 17 with a smooth start: each platen's speed `v0 = L0 strain_rate / 2`, reached
/// through a half-cosine ramp over `ramp_s` seconds, m/s.
pub fn platen_speed(initial_length_m: f64, strain_rate: f64, time_s: f64, ramp_s: f64) -> f64 {
    let full = 0.5 * initial_length_m * strain_rate;
    if ramp_s <= 0.0 || time_s >= ramp_s {
        full
    } else {
        full * 0.5 * (1.0 - (PI * time_s.max(0.0) / ramp_s).cos())
    }
}

/// The bottom and top platens.
#[derive(Debug, Clone)]
pub struct Platens {
    walls: [WallId; 2],
    /// Axial stress the consolidation servo aims at, Pa.
    target_pa: f64,
    relaxation: f64,
    max_speed: f64,
    strain_rate: f64,
    ramp_s: f64,
    /// Platen gap at the start of shearing, m.
    initial_height_m: f64,
    /// Speed of each platen set for the current step of shearing, m/s.
    speed: f64,
}

impl Platens {
    /// The platens `[bottom, top]`: servo-controlled to `target_pa` at the gain's relaxation
    /// factor and speed limit (m/s) during consolidation, then sheared at `strain_rate` (1/s)
    /// after a ramp of `ramp_s` seconds.
    pub fn new(
        walls: [WallId; 2],
        target_pa: f64,
        relaxation: f64,
        max_speed: f64,
        strain_rate: f64,
        ramp_s: f64,
    ) -> Self {
        Platens {
            walls,
            target_pa,
            relaxation,
            max_speed,
            strain_rate,
            ramp_s,
            initial_height_m: 0.0,
            speed: 0.0,
        }
    }

    /// Platen gap, m.
    pub fn height_m<L: ContactLaw>(&self, world: &World<L>) -> f64 {
        let z = |w: WallId| match world.wall(w).shape {
            WallShape::Plane { point, .. } => point.z,
            WallShape::Cylinder { .. } => 0.0,
        };
        let [bottom, top] = self.walls;
        z(top) - z(bottom)
    }

    /// Mean platen force, N.
    pub fn axial_force_n<L: ContactLaw>(&self, world: &World<L>) -> f64 {
        let [bottom, top] = self.walls;
        0.5 * (world.wall(bottom).force.z.abs() + world.wall(top).force.z.abs())
    }

    /// The axial stress of consolidation, Pa.
    pub fn target_pa(&self) -> f64 {
        self.target_pa
    }

    /// Speed of each platen in the current step of shearing, m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The axial strain rate of the shearing steps from now on, 1/s.
    pub fn set_strain_rate(&mut self, strain_rate: f64) {
        self.strain_rate = strain_rate;
    }

    /// The axial strain rate of the current step of shearing, 1/s.
    pub fn strain_rate(&self) -> f64 {
        self.strain_rate
    }
}

impl<L: ContactLaw> Boundary<L> for Platens {
    fn control(&mut self, world: &mut World<L>, specimen: &Specimen, stage: Stage) -> Result<()> {
        let [bottom, top] = self.walls;
        match stage {
            Stage::Consolidation => {
                let r = specimen.radius_m;
                let area = PI * r * r;
                for (w, sign) in [(bottom, -1.0), (top, 1.0)] {
                    let wall = world.wall(w);
                    let measured = wall.force.z.abs() / area;
                    let gain =
                        servo_gain(self.relaxation, area, wall.stiffness_sum, world.timestep());
                    let v = servo_velocity(gain, measured, self.target_pa, 0.0, self.max_speed);
                    world.wall_mut(w).velocity = Vec3::new(0.0, 0.0, sign * v);
                }
            }
            Stage::Shear { time_s, .. } => {
                let l0 = self.initial_height_m;
                self.speed = platen_speed(l0, self.strain_rate, time_s, self.ramp_s);
                world.wall_mut(bottom).velocity = Vec3::new(0.0, 0.0, self.speed);
                world.wall_mut(top).velocity = Vec3::new(0.0, 0.0, -self.speed);
            }
        }
        Ok(())
    }

    fn delivered_pa(&self, world: &World<L>, specimen: &Specimen) -> f64 {
        let r = specimen.radius_m;
        self.axial_force_n(world) / (PI * r * r)
    }

    fn start_shearing(&mut self, world: &mut World<L>) {
        for w in self.walls {
            world.wall_mut(w).velocity = Vec3::zeros();
        }
        self.initial_height_m = self.height_m(world);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platen_speed_matches_eq_17_after_the_ramp() {
        // L0 = 2 in, rate 0.1/s: v0 = 0.5 * 0.0508 * 0.1 = 2.54 mm/s (6 in/min for both platens).
        let v0 = platen_speed(0.0508, 0.1, 1.0, 0.01);
        assert!((v0 - 2.54e-3).abs() < 1e-15);
        assert_eq!(platen_speed(0.0508, 0.1, 0.0, 0.01), 0.0);
        assert!((platen_speed(0.0508, 0.1, 0.005, 0.01) - 0.5 * v0).abs() < 1e-15);
        assert!(
            (v0 / 0.0254 * 60.0 - 6.0).abs() < 1e-12,
            "seed: 6 in/min per platen"
        );
    }
}
