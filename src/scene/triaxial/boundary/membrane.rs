//! The flexible membrane (a stress boundary): inward pressure forces on the particles of the
//! outer ring (source study eq. 14-17), the pressure raised by the membrane's own stiffness
//! (source study eq. 15, [`eq15_membrane_correction_pa`]); the radius is the ring's mean radial
//! position, scaled to the specimen's.

use super::{Boundary, Lateral, Specimen, Stage};
use crate::analysis::reduce::eq15_membrane_correction_pa;
use crate::dem::{ContactLaw, Vec3, World};
use crate::error::Result;
use std::f64::consts::PI;

/// Source study eq. 14: the inward force on a membrane particle of radius `radius_m`,
/// `F = (P + sigma_bp) * 2 sqrt(3) r^2` (the particle's hexagonal tributary area), N.
pub fn membrane_force(pressure_pa: f64, correction_pa: f64, radius_m: f64) -> f64 {
    (pressure_pa + correction_pa) * 2.0 * 3f64.sqrt() * radius_m * radius_m
}

/// Source study eq. 16-17: the x and y components of a radially inward force of magnitude `force`
/// on a particle at (x, y) from the specimen axis. Zero on the axis itself.
pub fn radially_inward(x: f64, y: f64, force: f64) -> (f64, f64) {
    let r = x.hypot(y);
    if r == 0.0 {
        (0.0, 0.0)
    } else {
        (-x * force / r, -y * force / r)
    }
}

/// The membrane on a ring of particles.
#[derive(Debug, Clone)]
pub struct Membrane {
    ring: Vec<usize>,
    pressure_pa: f64,
    /// Mean radial centre position of the ring when `radius0` was the specimen's radius, m.
    rho0: f64,
    /// The specimen's radius at `rho0`, m.
    radius0: f64,
}

fn mean_rho<L: ContactLaw>(world: &World<L>, ring: &[usize]) -> f64 {
    let p = &world.particles.pos;
    ring.iter().map(|&q| p[q].x.hypot(p[q].y)).sum::<f64>() / ring.len().max(1) as f64
}

impl Membrane {
    /// The membrane at `pressure_pa` on the `ring` particles of a specimen of radius
    /// `radius_m` in `world`.
    pub fn new<L: ContactLaw>(
        world: &World<L>,
        ring: Vec<usize>,
        radius_m: f64,
        pressure_pa: f64,
    ) -> Self {
        let rho0 = mean_rho(world, &ring);
        Membrane {
            ring,
            pressure_pa,
            rho0,
            radius0: radius_m,
        }
    }

    fn radius<L: ContactLaw>(&self, world: &World<L>) -> f64 {
        self.radius0 * mean_rho(world, &self.ring) / self.rho0
    }
}

impl<L: ContactLaw> Boundary<L> for Membrane {
    fn control(&mut self, world: &mut World<L>, specimen: &Specimen, _stage: Stage) -> Result<()> {
        let correction =
            eq15_membrane_correction_pa(2.0 * specimen.radius_m, specimen.axial_strain);
        let p = &mut world.particles;
        for &q in &self.ring {
            let f = membrane_force(self.pressure_pa, correction, p.radius[q]);
            let (fx, fy) = radially_inward(p.pos[q].x, p.pos[q].y, f);
            p.ext_force[q] = Vec3::new(fx, fy, 0.0);
        }
        Ok(())
    }

    fn delivered_pa(&self, _world: &World<L>, specimen: &Specimen) -> f64 {
        self.pressure_pa
            + eq15_membrane_correction_pa(2.0 * specimen.radius_m, specimen.axial_strain)
    }

    fn start_shearing(&mut self, world: &mut World<L>) {
        let radius = self.radius(world);
        self.rho0 = mean_rho(world, &self.ring);
        self.radius0 = radius;
    }
}

impl<L: ContactLaw> Lateral<L> for Membrane {
    fn radius_m(&self, world: &World<L>) -> f64 {
        self.radius(world)
    }

    fn membrane_effective_pa(&self, world: &World<L>, specimen: &Specimen) -> Option<f64> {
        let total: f64 = self
            .ring
            .iter()
            .map(|&q| world.particles.ext_force[q].norm())
            .sum();
        Some(total / (2.0 * PI * specimen.radius_m * specimen.height_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn membrane_force_is_pressure_times_hexagon_area() {
        // A hexagon inscribing a circle of radius r has area 2 sqrt(3) r^2.
        let r = 6e-4;
        let hexagon = 6.0 * r * r / 3f64.sqrt();
        assert!((membrane_force(2e6, 0.0, r) - 2e6 * hexagon).abs() < 1e-9);
        let (fx, fy) = radially_inward(3.0, 4.0, 10.0);
        assert!((fx + 6.0).abs() < 1e-12 && (fy + 8.0).abs() < 1e-12);
        assert_eq!(radially_inward(0.0, 0.0, 10.0), (0.0, 0.0));
    }
}
