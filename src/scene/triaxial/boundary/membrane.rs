//! The flexible membrane (a stress boundary): inward pressure forces on the particles of the
//! outer ring (source study eq. 14-17), the pressure raised by the membrane's own stiffness
//! (source study eq. 15, [`eq15_membrane_correction_pa`]); the radius is the ring's mean radial
//! position, scaled to the specimen's.
//!
//! Eq. 14 gives each ring particle the hexagon 2 sqrt(3) r^2 as its share of the lateral
//! area. A random surface layer is looser than a honeycomb, so those hexagons cover only about
//! 90 % of the lateral area at the presets' resolutions, and the membrane would carry 10 %
//! less than P. The shares are therefore kept in eq. 14's proportion (r^2) and scaled to tile
//! the lateral area 2 pi R H exactly: the ring carries P over the whole lateral area.

use super::{Boundary, Lateral, Specimen, Stage};
use crate::analysis::reduce::eq15_membrane_correction_pa;
use crate::dem::{ContactLaw, Vec3, World};
use crate::error::Result;
use std::f64::consts::PI;

/// Source study eq. 14 scaled to the lateral area: the inward force on each ring particle of
/// radius `radii_m[i]`, `F_i = p A r_i^2 / sum r_j^2` (eq. 14's share 2 sqrt(3) r_i^2 of the
/// surface, scaled so the shares sum to `area_m2`), N; the forces sum to `p A`.
pub fn membrane_forces(pressure_pa: f64, area_m2: f64, radii_m: &[f64]) -> Vec<f64> {
    let sum_r2: f64 = radii_m.iter().map(|r| r * r).sum();
    if sum_r2 <= 0.0 {
        return vec![0.0; radii_m.len()];
    }
    radii_m
        .iter()
        .map(|r| pressure_pa * area_m2 * r * r / sum_r2)
        .collect()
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
        let radii: Vec<f64> = self.ring.iter().map(|&q| p.radius[q]).collect();
        let area = 2.0 * PI * specimen.radius_m * specimen.height_m;
        let forces = membrane_forces(self.pressure_pa + correction, area, &radii);
        for (&q, f) in self.ring.iter().zip(forces) {
            let (fx, fy) = radially_inward(p.pos[q].x, p.pos[q].y, f);
            p.set_external_force(q, Vec3::new(fx, fy, 0.0));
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
            .map(|&q| world.particles.external_force(q).norm())
            .sum();
        Some(total / (2.0 * PI * specimen.radius_m * specimen.height_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn membrane_forces_keep_eq14_proportions_and_sum_to_pressure_times_area() {
        let radii = [5e-4, 1e-3, 7.5e-4];
        let f = membrane_forces(2e6, 3e-3, &radii);
        let total: f64 = f.iter().sum();
        assert!((total - 2e6 * 3e-3).abs() < 1e-9 * total);
        // Eq. 14's shares go as r^2: twice the radius, four times the force.
        assert!((f[1] / f[0] - 4.0).abs() < 1e-12);
        assert_eq!(membrane_forces(2e6, 3e-3, &[]), Vec::<f64>::new());
        let (fx, fy) = radially_inward(3.0, 4.0, 10.0);
        assert!((fx + 6.0).abs() < 1e-12 && (fy + 8.0).abs() < 1e-12);
        assert_eq!(radially_inward(0.0, 0.0, 10.0), (0.0, 0.0));
    }
}
