//! Timestep control of a world: per-ball stiffness sums of the current contacts and bonds,
//! the critical timestep they give, and the step chosen by [`TimestepMode`] at every
//! neighbour rebuild (the per-ball formulas are in [`crate::dem::timestep`]).

use super::geometry::{PairGeometry, pair_geometry};
use crate::dem::law::ContactLaw;
use crate::dem::math::Vec3;
use crate::dem::timestep::{TimestepMode, critical_step, scaled_inertia};
use crate::dem::world::World;
use crate::error::{Error, Result};

/// A touching ball-wall contact: the unit normal from the ball towards the wall, the overlap
/// (m) and the tangent normal and shear stiffnesses (N/m).
pub(super) struct WallTouch {
    pub(super) normal: Vec3,
    pub(super) overlap: f64,
    pub(super) kn: f64,
    pub(super) ks: f64,
}

impl<L: ContactLaw> World<L> {
    /// The ball-ball contacts that carry force (touching or contact-bonded), in slot order:
    /// the pair (`i`, `j`), its geometry and its tangent normal and shear stiffness (N/m).
    pub(super) fn loaded_contacts(
        &self,
    ) -> impl Iterator<Item = (usize, usize, PairGeometry, f64, f64)> + '_ {
        let p = &self.particles;
        let nm = self.materials.len();
        self.contacts.states.iter().filter_map(move |c| {
            let (i, j) = (c.i as usize, c.j as usize);
            let g = pair_geometry(p, i, j, L::NEEDS_RADIUS, false);
            if g.kin.overlap <= 0.0 && c.bond.is_none() {
                return None;
            }
            let pair = &self.pipeline.pairs[p.material[i] as usize * nm + p.material[j] as usize];
            let kn = L::normal(pair, g.kin.overlap, g.kin.r_eff).1;
            let ks = L::shear_stiffness(pair, g.kin.overlap, g.kin.r_eff);
            Some((i, j, g, kn, ks))
        })
    }

    /// Ball `i` against wall `w`, if they touch.
    pub(super) fn wall_touch(&self, i: usize, w: usize) -> Option<WallTouch> {
        let p = &self.particles;
        let wall = &self.walls[w];
        let (normal, dist) = wall.geometry(p.pos[i]);
        let overlap = p.radius[i] - dist;
        if overlap <= 0.0 {
            return None;
        }
        let r_eff = wall.effective_radius(p.radius[i]);
        let pair = &self.pipeline.wall_pairs[w * self.materials.len() + p.material[i] as usize];
        Some(WallTouch {
            normal,
            overlap,
            kn: L::normal(pair, overlap, r_eff).1,
            ks: L::shear_stiffness(pair, overlap, r_eff),
        })
    }

    /// Per-ball translational and rotational stiffness sums of the current contacts and bonds
    /// (a ball without any gets its own material's stiffness, as if touching its twin).
    pub fn stiffness_sums(&self) -> Vec<(f64, f64)> {
        let p = &self.particles;
        let mut k = vec![(0.0, 0.0); p.len()];
        for (i, j, g, kn, ks) in self.loaded_contacts() {
            let kt = kn.max(ks);
            k[i].0 += kt;
            k[j].0 += kt;
            k[i].1 += ks * g.arm_a.norm_squared();
            k[j].1 += ks * g.arm_b.norm_squared();
        }
        for c in &self.wall_contacts.states {
            let i = c.i as usize;
            if let Some(t) = self.wall_touch(i, c.j as usize) {
                k[i].0 += t.kn.max(t.ks);
                k[i].1 += t.ks * (p.radius[i] - 0.5 * t.overlap).powi(2);
            }
        }
        for b in self.bonds.iter().filter(|b| b.intact) {
            let (t, r) = b.stiffness(&self.bond_stiffness[b.stiffness_index as usize]);
            for q in [b.i as usize, b.j as usize] {
                k[q].0 += t;
                k[q].1 += r;
            }
        }
        for (q, kq) in k.iter_mut().enumerate() {
            if kq.0 == 0.0 {
                *kq = self.twin_stiffness(q);
            }
        }
        k
    }

    /// The stiffness sums a ball without contacts is given: its own material's, as if it
    /// touched its twin on two sides at an overlap of 1 % of its radius.
    pub(super) fn twin_stiffness(&self, q: usize) -> (f64, f64) {
        let p = &self.particles;
        let m = p.material[q] as usize;
        let pair = &self.pipeline.pairs[m * self.materials.len() + m];
        let r = p.radius[q];
        let u = 0.01 * r;
        (
            2.0 * L::normal(pair, u, 0.5 * r).1,
            2.0 * L::shear_stiffness(pair, u, 0.5 * r) * r * r,
        )
    }

    /// The per-ball critical step of ball `q` with stiffness sums `(kt, kr)` (its inertial
    /// mass and inertia; no rotational limit where rotation is off).
    pub(super) fn ball_critical_step(&self, q: usize, (kt, kr): (f64, f64)) -> f64 {
        let p = &self.particles;
        let ii = if self.params.rotation {
            p.inertial_inertia[q]
        } else {
            f64::INFINITY
        };
        critical_step(p.inertial_mass[q], ii, kt, kr)
    }

    /// The critical timestep in s (smallest per-ball estimate, safety factor not applied),
    /// with the index of the ball that sets it.
    pub fn critical_timestep(&self) -> (f64, usize) {
        let mut best = (f64::INFINITY, 0);
        for (q, &k) in self.stiffness_sums().iter().enumerate() {
            let t = self.ball_critical_step(q, k);
            if t < best.0 {
                best = (t, q);
            }
        }
        best
    }

    /// Chooses the timestep (and, for [`TimestepMode::Scaled`], the inertial masses).
    pub(super) fn update_timestep(&mut self) -> Result<()> {
        if self.particles.is_empty() {
            self.pipeline.dt = match self.params.timestep {
                TimestepMode::Fixed { dt }
                | TimestepMode::Unchecked { dt }
                | TimestepMode::Scaled { dt, .. } => dt,
                TimestepMode::Auto { .. } | TimestepMode::Network { .. } => 0.0,
            };
            return Ok(());
        }
        match self.params.timestep {
            TimestepMode::Auto { safety } => {
                let (t, _) = self.critical_timestep();
                if !t.is_finite() {
                    return Err(Error::Numerical {
                        message: "no stiffness anywhere: cannot choose an automatic timestep"
                            .into(),
                    });
                }
                self.pipeline.dt = safety * t;
            }
            TimestepMode::Network { safety } => {
                let t = self.network_critical_timestep();
                if !t.is_finite() {
                    return Err(Error::Numerical {
                        message: "no stiffness anywhere: cannot choose a network timestep".into(),
                    });
                }
                // Local damping adds up to alpha |F| along the force while the velocity
                // opposes it: the stiffest mode then sees (1 + alpha) K.
                self.pipeline.dt = safety * t / (1.0 + self.params.local_damping).sqrt();
            }
            TimestepMode::Fixed { dt } => {
                let (t, q) = self.critical_timestep();
                if dt > t {
                    return Err(Error::parameter(
                        "timestep",
                        format!(
                            "{dt:e} s exceeds the critical timestep {t:e} s (set by particle {}) at step {}",
                            self.particles.id[q], self.step_count
                        ),
                    ));
                }
                self.pipeline.dt = dt;
            }
            TimestepMode::Unchecked { dt } => self.pipeline.dt = dt,
            TimestepMode::Scaled { dt, safety } => {
                let sums = self.stiffness_sums();
                let p = &mut self.particles;
                for (q, &(kt, kr)) in sums.iter().enumerate() {
                    let (m, i) = scaled_inertia(p.mass[q], p.inertia[q], kt, kr, dt, safety);
                    p.inertial_mass[q] = m;
                    p.inertial_inertia[q] = i;
                }
                self.pipeline.dt = dt;
            }
        }
        Ok(())
    }
}
