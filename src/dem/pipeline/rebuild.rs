//! Pair tables (the law's properties of every material pair and wall-material pair, with the
//! friction overrides) and the neighbour rebuild: candidate contacts within the Verlet skin,
//! ball-wall candidates, the reference positions, and the timestep.

use super::CHUNK;
use crate::dem::law::ContactLaw;
use crate::dem::world::World;
use crate::error::Result;

impl<L: ContactLaw> World<L> {
    /// Recombines the pair tables from the materials, the walls' surfaces and the friction
    /// overrides.
    pub(super) fn refresh_pairs(&mut self) {
        let nm = self.materials.len();
        let pipe = &mut self.pipeline;
        pipe.pairs.clear();
        for a in 0..nm {
            for b in 0..nm {
                let mut sa = self.materials[a].surface();
                let mut sb = self.materials[b].surface();
                for &(x, y, mu) in &self.friction_overrides {
                    if (x as usize, y as usize) == (a, b) || (x as usize, y as usize) == (b, a) {
                        sa.friction = mu;
                        sb.friction = mu;
                    }
                }
                pipe.pairs.push(L::pair(&sa, &sb));
            }
        }
        pipe.wall_pairs.clear();
        for w in &self.walls {
            for m in &self.materials {
                pipe.wall_pairs.push(L::pair(&m.surface(), &w.surface));
            }
        }
        pipe.stale_pairs = false;
    }

    /// The Verlet skin in m ([`Params::skin`](crate::dem::Params::skin)).
    pub(super) fn skin(&self) -> f64 {
        self.params
            .skin
            .unwrap_or_else(|| 0.2 * self.particles.min_radius())
    }

    /// New candidate lists (ball-ball, keeping a slot for every intact bond, and ball-wall),
    /// the reference positions, and the timestep.
    pub(super) fn rebuild(&mut self) -> Result<()> {
        let skin = self.skin();
        let team = self.team();
        let p = &self.particles;
        let mut keys = crate::dem::neighbors::candidate_pairs(&team, &p.pos, &p.radius, skin);
        if !self.bonds.is_empty() {
            // Every intact bond keeps a contact slot, wherever its balls have gone.
            keys.extend(self.bonds.iter().filter(|b| b.intact).map(|b| (b.i, b.j)));
            keys.sort_unstable();
            keys.dedup();
        }
        self.contacts.rebuild(&keys, p.len(), true);
        let walls = &self.walls;
        // Ball-wall candidates, in fixed chunks so the order never depends on threads.
        let chunks: Vec<_> = p.pos.chunks(CHUNK).zip(p.radius.chunks(CHUNK)).collect();
        let wall_keys: Vec<(u32, u32)> = team
            .map(chunks, |c, (pos, rad)| {
                let mut keys = Vec::new();
                for (k, (&x, &r)) in pos.iter().zip(rad).enumerate() {
                    for (w, wall) in walls.iter().enumerate() {
                        if wall.geometry(x).1 - r < skin {
                            keys.push(((c * CHUNK + k) as u32, w as u32));
                        }
                    }
                }
                keys
            })
            .concat();
        self.wall_contacts.rebuild(&wall_keys, p.len(), false);
        self.pipeline.keep_reference_positions(&self.particles.pos);
        self.pipeline.wall_travel = 0.0;
        self.pipeline.rebuild_due = false;
        self.pipeline.lanes_pay = true;
        self.update_timestep()
    }
}
