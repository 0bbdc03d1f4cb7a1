//! Flat contact storage: contact states sorted by their key (i, j), one force record per
//! contact, and a CSR adjacency through which each particle gathers its contacts' forces in
//! a fixed order (deterministic whatever the thread count: no atomics, no racing sums).

use super::law::ContactState;
use super::math::Vec3;
use std::cmp::Ordering;

/// Force and moments one interaction (contact or bond) applies, written by the force pass.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairForce {
    /// Force on B in N (A receives the opposite).
    pub force: Vec3,
    /// Moment on A in N m.
    pub torque_i: Vec3,
    /// Moment on B in N m.
    pub torque_j: Vec3,
}

/// Compressed adjacency: for particle p, `entries[offsets[p]..offsets[p+1]]` lists
/// `slot << 1 | side` (side 0: the particle is A, 1: it is B), in slot order.
#[derive(Debug, Clone, Default)]
pub struct Csr {
    /// Start of each particle's entries (length n + 1).
    pub offsets: Vec<u32>,
    /// Slot and side of each entry.
    pub entries: Vec<u32>,
}

impl Csr {
    /// Builds the adjacency of `n` particles from slot keys; `two_sided` false lists only A.
    pub fn build(
        &mut self,
        n: usize,
        keys: impl Iterator<Item = (u32, u32)> + Clone,
        two_sided: bool,
    ) {
        self.offsets.clear();
        self.offsets.resize(n + 1, 0);
        for (i, j) in keys.clone() {
            self.offsets[i as usize + 1] += 1;
            if two_sided {
                self.offsets[j as usize + 1] += 1;
            }
        }
        for p in 0..n {
            self.offsets[p + 1] += self.offsets[p];
        }
        self.entries.clear();
        self.entries.resize(self.offsets[n] as usize, 0);
        let mut fill: Vec<u32> = self.offsets[..n].to_vec();
        for (slot, (i, j)) in keys.enumerate() {
            let s = slot as u32;
            self.entries[fill[i as usize] as usize] = s << 1;
            fill[i as usize] += 1;
            if two_sided {
                self.entries[fill[j as usize] as usize] = (s << 1) | 1;
                fill[j as usize] += 1;
            }
        }
    }

    /// The entries of particle `p`.
    #[inline]
    pub fn of(&self, p: usize) -> &[u32] {
        &self.entries[self.offsets[p] as usize..self.offsets[p + 1] as usize]
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        4 * (self.offsets.len() + self.entries.len())
    }
}

/// Sums the force and moment that `forces` apply to particle `p` through its CSR entries.
#[inline(always)]
pub fn gather(csr: &Csr, forces: &[PairForce], p: usize, f: &mut Vec3, t: &mut Vec3) {
    for &e in csr.of(p) {
        let c = &forces[(e >> 1) as usize];
        if e & 1 == 0 {
            *f -= c.force;
            *t += c.torque_i;
        } else {
            *f += c.force;
            *t += c.torque_j;
        }
    }
}

/// Candidate contacts (neighbour pairs within the skin, or ball-wall pairs) with their
/// history, sorted by key, plus their forces and the adjacency.
#[derive(Debug, Clone, Default)]
pub struct ContactSet {
    /// Contact states, sorted by (i, j).
    pub states: Vec<ContactState>,
    /// Force record of each contact from the last step.
    pub forces: Vec<PairForce>,
    /// Adjacency for the gather.
    pub csr: Csr,
}

impl ContactSet {
    /// Number of candidate contacts.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// True if there are no candidates.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Number of contacts carrying force (touching or bonded).
    pub fn active_count(&self) -> usize {
        self.states.iter().filter(|c| c.is_active()).count()
    }

    /// Replaces the candidate list by `keys` (sorted, unique), carrying over the history of
    /// contacts that stay and keeping every bonded contact even if it left the list. One
    /// sorted merge, no hashing. `two_sided` as in [`Csr::build`].
    pub fn rebuild(&mut self, keys: &[(u32, u32)], n_particles: usize, two_sided: bool) {
        let old = std::mem::take(&mut self.states);
        let mut merged = Vec::with_capacity(keys.len() + 16);
        let (mut a, mut b) = (0, 0);
        loop {
            let order = match (old.get(a), keys.get(b)) {
                (Some(c), Some(k)) => (c.i, c.j).cmp(k),
                (Some(_), None) => Ordering::Less,
                (None, Some(_)) => Ordering::Greater,
                (None, None) => break,
            };
            match order {
                Ordering::Equal => {
                    merged.push(old[a]);
                    a += 1;
                    b += 1;
                }
                Ordering::Less => {
                    if old[a].bond.is_some() {
                        merged.push(old[a]);
                    }
                    a += 1;
                }
                Ordering::Greater => {
                    merged.push(ContactState::new(keys[b].0, keys[b].1));
                    b += 1;
                }
            }
        }
        self.states = merged;
        self.forces.clear();
        self.forces.resize(self.states.len(), PairForce::default());
        self.csr.build(
            n_particles,
            self.states.iter().map(|c| (c.i, c.j)),
            two_sided,
        );
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.states.len() * std::mem::size_of::<ContactState>()
            + self.forces.len() * std::mem::size_of::<PairForce>()
            + self.csr.memory_bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rebuild_keeps_history_and_bonds() {
        let mut set = ContactSet::default();
        set.rebuild(&[(0, 1), (1, 2)], 4, true);
        set.states[0].shear = Vec3::new(1.0, 0.0, 0.0);
        set.states[1].bond = Some(crate::dem::bond::contact_bond::ContactBond {
            normal_strength: 1.0,
            shear_strength: 1.0,
        });
        // (1,2) leaves the candidate list but is bonded; (2,3) is new.
        set.rebuild(&[(0, 1), (2, 3)], 4, true);
        let keys: Vec<_> = set.states.iter().map(|c| (c.i, c.j)).collect();
        assert_eq!(keys, vec![(0, 1), (1, 2), (2, 3)]);
        assert_eq!(set.states[0].shear.x, 1.0);
        assert!(set.states[1].bond.is_some());
        // Particle 1 is B of slot 0 and A of slot 1.
        assert_eq!(set.csr.of(1), &[1, 2]);
        assert_eq!(set.csr.of(3), &[5]);
    }
}
