//! Spatial reordering: particles renumbered in the cell order of the neighbour grid, with
//! the contact and bond histories following them.

use crate::dem::law::ContactLaw;
use crate::dem::neighbors::cell_order;
use crate::dem::world::World;

impl<L: ContactLaw> World<L> {
    /// Renumbers the particles in the cell order of the neighbour grid, so that neighbours
    /// sit close in memory; contact and bond histories follow them. `particles.id` keeps each
    /// particle's original index (outputs and crack logs use it). Call it once after building
    /// a packing, before referring to particles by index.
    pub fn sort_spatially(&mut self) {
        let n = self.particles.len();
        if n == 0 {
            return;
        }
        let order = cell_order(&self.particles.pos, &self.particles.radius, self.skin());
        let mut new_of_old = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            new_of_old[o as usize] = k as u32;
        }
        self.particles.permute(&order);
        self.pipeline.forget_mode();
        for c in &mut self.contacts.states {
            let (a, b) = (new_of_old[c.i as usize], new_of_old[c.j as usize]);
            (c.i, c.j) = (a.min(b), a.max(b));
            if a > b {
                // A and B swap: the normal and the force on B change sign.
                c.normal = -c.normal;
                c.shear = -c.shear;
            }
        }
        self.contacts.reindex(n, true);
        for c in &mut self.wall_contacts.states {
            c.i = new_of_old[c.i as usize];
        }
        self.wall_contacts.reindex(n, false);
        for b in &mut self.bonds {
            let (x, y) = (new_of_old[b.i as usize], new_of_old[b.j as usize]);
            (b.i, b.j) = (x.min(y), x.max(y));
            if x > y {
                b.shear_force = -b.shear_force;
                b.bending_moment = -b.bending_moment;
            }
        }
        self.bonds_changed();
    }
}
