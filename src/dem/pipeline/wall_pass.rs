//! The wall pass: ball-wall contacts in fixed chunks, each force left in the contact's
//! record for the motion pass; then each wall's measurements (force, radial force, contact
//! count, stiffness sum), summed serially in contact order.

use super::{CHUNK, PassSums};
use crate::dem::bond::contact_bond::ContactBond;
use crate::dem::bond::{BondType, Crack, to_array};
use crate::dem::contacts::PairForce;
use crate::dem::law::{ContactLaw, ContactState, Kinematics, update_contact};
use crate::dem::math::Vec3;
use crate::dem::particles::ParticleSet;
use crate::dem::team::Team;
use crate::dem::walls::{Wall, WallShape};
use crate::dem::world::World;

/// What every chunk of the pass reads.
struct Shared<'a, L: ContactLaw> {
    p: &'a ParticleSet,
    walls: &'a [Wall],
    wall_pairs: &'a [L::Pair],
    contact_bonds: &'a [ContactBond],
    /// Number of materials (the row length of `wall_pairs`).
    nm: usize,
    time: f64,
    step: u64,
    dt: f64,
}

impl<L: ContactLaw> World<L> {
    /// Runs the pass over the world's ball-wall contacts and measures the walls.
    pub(super) fn wall_pass<const ENERGY: bool>(&mut self, team: &Team, dt: f64) -> PassSums {
        let shared = Shared::<L> {
            p: &self.particles,
            walls: &self.walls,
            wall_pairs: &self.pipeline.wall_pairs,
            contact_bonds: &self.contact_bonds,
            nm: self.materials.len(),
            time: self.time,
            step: self.step_count,
            dt,
        };
        let chunks: Vec<_> = self
            .wall_contacts
            .states
            .chunks_mut(CHUNK)
            .zip(self.wall_contacts.forces.chunks_mut(CHUNK))
            .collect();
        let parts: Vec<PassSums> = team.map(chunks, |_, (states, forces)| {
            let mut sums = PassSums::default();
            for (st, out) in states.iter_mut().zip(forces.iter_mut()) {
                shared.update::<ENERGY>(st, out, &mut sums);
            }
            sums
        });
        self.measure_walls();
        PassSums::merge(parts)
    }

    /// Per-wall measurements, summed serially in contact order (deterministic).
    fn measure_walls(&mut self) {
        let p = &self.particles;
        let nm = self.materials.len();
        for w in &mut self.walls {
            w.force = Vec3::zeros();
            w.radial_force = 0.0;
            w.contact_count = 0;
            w.stiffness_sum = 0.0;
        }
        for (st, f) in self
            .wall_contacts
            .states
            .iter()
            .zip(&self.wall_contacts.forces)
        {
            if !st.is_active() {
                continue;
            }
            let w = &mut self.walls[st.j as usize];
            w.force += f.force;
            if matches!(w.shape, WallShape::Cylinder { .. }) {
                w.radial_force += f.force.dot(&st.normal);
            }
            if st.overlap > 0.0 {
                w.contact_count += 1;
                let i = st.i as usize;
                let r_eff = w.effective_radius(p.radius[i]);
                w.stiffness_sum += L::normal(
                    &self.pipeline.wall_pairs[st.j as usize * nm + p.material[i] as usize],
                    st.overlap,
                    r_eff,
                )
                .1;
            }
        }
    }
}

impl<L: ContactLaw> Shared<'_, L> {
    /// Updates one ball-wall contact, writes its force record and adds its energy terms
    /// (and crack) to `sums`.
    #[inline(always)]
    fn update<const ENERGY: bool>(
        &self,
        st: &mut ContactState,
        out: &mut PairForce,
        sums: &mut PassSums,
    ) {
        let p = self.p;
        let (i, w) = (st.i as usize, st.j as usize);
        let wall = &self.walls[w];
        let (n, dist) = wall.geometry(p.pos[i]);
        let r = p.radius[i];
        let overlap = r - dist;
        if overlap <= 0.0 && st.bond.is_none() && st.overlap <= 0.0 {
            // Apart now and at the last update: the record is already zero.
            return;
        }
        let arm = n * (r - 0.5 * overlap);
        let arm_old = st.normal * (r - 0.5 * st.overlap);
        let kin = Kinematics {
            normal: n,
            overlap,
            rel_vel: wall.surface_velocity(n) - (p.vel[i] + p.spin[i].cross(&arm)),
            rel_vel_old: if ENERGY && st.overlap.is_finite() {
                wall.surface_velocity(st.normal) - (p.vel[i] + p.spin[i].cross(&arm_old))
            } else {
                Vec3::zeros()
            },
            twist_rate: 0.5 * p.spin[i].dot(&n),
            r_eff: wall.effective_radius(r),
            m_eff: p.inertial_mass[i],
        };
        let pair = &self.wall_pairs[w * self.nm + p.material[i] as usize];
        let o = update_contact::<L, ENERGY>(pair, &kin, st, self.contact_bonds, self.dt);
        *out = PairForce {
            force: o.force,
            torque: arm.cross(&(-o.force)),
        };
        sums.add_contact::<ENERGY>(&o);
        if let Some((kind, tensile, shear)) = o.crack {
            sums.cracks.push(Crack {
                kind,
                bond: BondType::Contact,
                position: to_array(p.pos[i] + arm),
                time: self.time,
                step: self.step,
                particles: [p.id[i], u32::MAX],
                tensile,
                shear,
            });
        }
    }
}
