//! Flat contact storage: contact states sorted by their key (i, j), one force record per
//! contact, the slot range of each particle as A (the states are sorted by i) and a CSR
//! adjacency listing each particle's slots as B. The force pass sums the A ends of a
//! particle's slots as it goes; the B ends are gathered afterwards through the CSR, in slot
//! order: fixed orders whatever the thread count (no atomics, no racing sums).

use super::law::ContactState;
use super::math::Vec3;
use std::cmp::Ordering;

/// What the force pass leaves for the particle that gathers a contact afterwards: B of a
/// ball-ball contact (A's share is summed in the pass), the ball of a ball-wall contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairForce {
    /// Force on B in N (A receives the opposite; for a ball-wall contact B is the wall).
    pub force: Vec3,
    /// Moment in N m on the gathering particle: on B of a ball-ball contact, on the ball
    /// (A) of a ball-wall contact.
    pub torque: Vec3,
}

/// Compressed adjacency: for particle p, `entries[offsets[p]..offsets[p+1]]` lists the
/// slots where p is B, in slot order.
#[derive(Debug, Clone, Default)]
pub struct Csr {
    /// Start of each particle's entries (length n + 1).
    pub offsets: Vec<u32>,
    /// Slot of each entry.
    pub entries: Vec<u32>,
    fill: Vec<u32>,
}

impl Csr {
    /// Builds the B-end adjacency of `n` particles from the slot keys (i, j), listing j.
    pub fn build(&mut self, n: usize, keys: impl Iterator<Item = (u32, u32)> + Clone) {
        self.offsets.clear();
        self.offsets.resize(n + 1, 0);
        for (_, j) in keys.clone() {
            self.offsets[j as usize + 1] += 1;
        }
        for p in 0..n {
            self.offsets[p + 1] += self.offsets[p];
        }
        self.entries.clear();
        self.entries.resize(self.offsets[n] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.offsets[..n]);
        for (slot, (_, j)) in keys.enumerate() {
            let at = &mut self.fill[j as usize];
            self.entries[*at as usize] = slot as u32;
            *at += 1;
        }
    }

    /// The slots where particle `p` is B.
    #[inline]
    pub fn of(&self, p: usize) -> &[u32] {
        &self.entries[self.offsets[p] as usize..self.offsets[p + 1] as usize]
    }

    /// Bytes held (lengths).
    pub fn memory_bytes(&self) -> usize {
        4 * (self.offsets.len() + self.entries.len())
    }
}

/// Candidate contacts (neighbour pairs within the skin, or ball-wall pairs) with their
/// history, sorted by key, plus their force records and adjacency.
#[derive(Debug, Clone, Default)]
pub struct ContactSet {
    /// Contact states, sorted by (i, j); ball-ball keys have i < j (the one-thread step
    /// moves a chunk's balls once the slots of later chunks can no longer read them).
    pub states: Vec<ContactState>,
    /// Force record of each contact from the last step (see [`PairForce`]).
    pub forces: Vec<PairForce>,
    /// Slots of particle p as A: `starts[p]..starts[p + 1]` (length n + 1).
    pub starts: Vec<u32>,
    /// Slots of each particle as B (ball-ball sets only; empty for ball-wall sets).
    pub csr: Csr,
    spare: Vec<ContactState>,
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

    /// The slots where particle `p` is A.
    #[inline]
    pub fn slots_of(&self, p: usize) -> std::ops::Range<usize> {
        self.starts[p] as usize..self.starts[p + 1] as usize
    }

    /// Re-sorts the states by key after their keys were edited in place (a renumbering, a
    /// removed wall) and rebuilds the slots from them, history kept; `index_b` as in
    /// [`ContactSet::rebuild`].
    pub fn reindex(&mut self, n_particles: usize, index_b: bool) {
        self.states.sort_by_key(|c| (c.i, c.j));
        let keys: Vec<_> = self.states.iter().map(|c| (c.i, c.j)).collect();
        self.rebuild(&keys, n_particles, index_b);
    }

    /// Replaces the candidate list by `keys` (sorted, unique), carrying over the history of
    /// contacts that stay and keeping every bonded contact even if it left the list. One
    /// sorted merge, no hashing, into reused buffers. `index_b`: also list the B ends in
    /// [`ContactSet::csr`] (ball-ball sets).
    pub fn rebuild(&mut self, keys: &[(u32, u32)], n_particles: usize, index_b: bool) {
        let old = std::mem::take(&mut self.states);
        let mut merged = std::mem::take(&mut self.spare);
        merged.clear();
        merged.reserve(keys.len() + 16);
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
        debug_assert!(
            !index_b || merged.iter().all(|c| c.i < c.j),
            "a ball-ball key with i >= j"
        );
        self.states = merged;
        self.spare = old;
        self.forces.clear();
        self.forces.resize(self.states.len(), PairForce::default());
        self.starts.clear();
        self.starts.resize(n_particles + 1, 0);
        for c in &self.states {
            self.starts[c.i as usize + 1] += 1;
        }
        for p in 0..n_particles {
            self.starts[p + 1] += self.starts[p];
        }
        if index_b {
            self.csr
                .build(n_particles, self.states.iter().map(|c| (c.i, c.j)));
        } else {
            self.csr = Csr::default();
        }
    }

    /// Bytes held (lengths; the rebuild's spare buffer not counted).
    pub fn memory_bytes(&self) -> usize {
        self.states.len() * std::mem::size_of::<ContactState>()
            + self.forces.len() * std::mem::size_of::<PairForce>()
            + 4 * self.starts.len()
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
        set.states[1].bond = Some(0);
        // (1,2) leaves the candidate list but is bonded; (2,3) is new.
        set.rebuild(&[(0, 1), (2, 3)], 4, true);
        let keys: Vec<_> = set.states.iter().map(|c| (c.i, c.j)).collect();
        assert_eq!(keys, vec![(0, 1), (1, 2), (2, 3)]);
        assert_eq!(set.states[0].shear.x, 1.0);
        assert!(set.states[1].bond.is_some());
        // Particle 1 is B of slot 0 and A of slot 1; particle 3 is B of slot 2.
        assert_eq!(set.csr.of(1), &[0]);
        assert_eq!(set.slots_of(1), 1..2);
        assert_eq!(set.csr.of(3), &[2]);
        assert_eq!(set.slots_of(3), 3..3);
    }
}
