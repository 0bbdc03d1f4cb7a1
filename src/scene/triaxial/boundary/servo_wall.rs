//! The rigid cylindrical wall servo-controlled to the confining stress (a displacement
//! boundary): its radial velocity follows the stress error at the Potyondy & Cundall (2004)
//! gain, capped, and a servo that stays at its cap or lets the radius run away fails. While an
//! adaptive rate shears faster than the scene's rate, the wall carries part of its averaged
//! velocity forward ([`ServoFeed`]) so that the confinement lags as at the scene's rate.

use super::{Boundary, Lateral, ServoFeed, Specimen, Stage, servo_gain, servo_velocity};
use crate::dem::{ContactLaw, WallId, WallShape, World};
use crate::error::{Error, Result};
use std::f64::consts::PI;

/// Consecutive steps at the speed limit that mean the servo cannot reach its target.
const SATURATION_STEPS: u64 = 4000;

/// The radial stress a cylindrical wall of radius `radius_m` and height `height_m` carries
/// when its contacts push outward with the total radial force `radial_force_n`, Pa.
pub fn cylinder_stress(radial_force_n: f64, radius_m: f64, height_m: f64) -> f64 {
    radial_force_n / (2.0 * PI * radius_m * height_m)
}

/// The lateral servo wall.
#[derive(Debug, Clone)]
pub struct ServoWall {
    wall: WallId,
    target_pa: f64,
    relaxation: f64,
    max_speed: f64,
    /// Radius at assembly, m: the servo diverges outside half and twice of it.
    radius0: f64,
    /// Consecutive steps at the speed limit.
    saturated: u64,
    /// The velocity fed forward at a faster rate (averaged from the start of shearing).
    feed: ServoFeed,
}

impl ServoWall {
    /// The servo of cylinder `wall` (initially of radius `radius_m`) to `target_pa` with the
    /// gain's relaxation factor and a speed limit (m/s).
    pub fn new(
        wall: WallId,
        radius_m: f64,
        target_pa: f64,
        relaxation: f64,
        max_speed: f64,
    ) -> Self {
        ServoWall {
            wall,
            target_pa,
            relaxation,
            max_speed,
            radius0: radius_m,
            saturated: 0,
            feed: ServoFeed::default(),
        }
    }

    fn check_saturation(&mut self, v: f64, measured: f64) -> Result<()> {
        if v.abs() >= self.max_speed {
            self.saturated += 1;
        } else {
            self.saturated = 0;
        }
        if self.saturated >= SATURATION_STEPS {
            return Err(Error::Numerical {
                message: format!(
                    "the servo of wall `lateral` saturates: {SATURATION_STEPS} steps at its speed limit {:e} m/s with the wall stress at {measured:e} Pa against a target of {:e} Pa (the confining stress cannot be reached)",
                    self.max_speed, self.target_pa
                ),
            });
        }
        Ok(())
    }
}

fn wall_radius<L: ContactLaw>(world: &World<L>, wall: WallId) -> f64 {
    match world.wall(wall).shape {
        WallShape::Cylinder { radius, .. } => radius,
        WallShape::Plane { .. } => 0.0,
    }
}

impl<L: ContactLaw> Boundary<L> for ServoWall {
    fn control(&mut self, world: &mut World<L>, specimen: &Specimen, stage: Stage) -> Result<()> {
        let target = self.target_pa;
        let measured = Boundary::<L>::delivered_pa(self, world, specimen);
        let (r, h) = (specimen.radius_m, specimen.height_m);
        let gain = servo_gain(
            self.relaxation,
            2.0 * PI * r * h,
            world.wall(self.wall).stiffness_sum,
            world.timestep(),
        );
        let feed = match stage {
            Stage::Shear { rate_factor, .. } => self.feed.feed(rate_factor),
            Stage::Consolidation => 0.0,
        };
        let v = servo_velocity(gain, measured, target, feed, self.max_speed);
        world.wall_mut(self.wall).radial_velocity = v;
        self.feed.record(v);
        self.check_saturation(v, measured)?;
        if r < 0.5 * self.radius0 || r > 2.0 * self.radius0 {
            return Err(Error::Numerical {
                message: format!(
                    "the servo of wall `lateral` diverges: its radius is {r:e} m (initially {:e} m) with the wall stress at {measured:e} Pa against a target of {target:e} Pa",
                    self.radius0
                ),
            });
        }
        Ok(())
    }

    fn delivered_pa(&self, world: &World<L>, specimen: &Specimen) -> f64 {
        cylinder_stress(
            world.wall(self.wall).radial_force,
            specimen.radius_m,
            specimen.height_m,
        )
    }

    fn start_shearing(&mut self, _world: &mut World<L>) {
        self.saturated = 0;
        self.feed = ServoFeed::default();
    }
}

impl<L: ContactLaw> Lateral<L> for ServoWall {
    fn radius_m(&self, world: &World<L>) -> f64 {
        wall_radius(world, self.wall)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_stress_is_force_over_lateral_area() {
        let s = cylinder_stress(2.0 * PI * 0.0127 * 0.0508 * 2e6, 0.0127, 0.0508);
        assert!((s - 2e6).abs() < 1e-6);
    }
}
