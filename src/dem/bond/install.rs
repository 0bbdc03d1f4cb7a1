//! Bond installation: contact bonds and parallel bonds at the contacts between two
//! materials (strengths drawn from truncated normal distributions), or between two given
//! touching particles.

use super::contact_bond::ContactBond;
use super::parallel_bond::{BondStiffness, BondStrength, ParallelBond, ParallelBondParams};
use crate::dem::law::{ContactLaw, ContactState};
use crate::dem::material::{non_negative, positive};
use crate::dem::world::World;
use crate::error::{Error, Result};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

impl<L: ContactLaw> World<L> {
    /// Installs contact bonds at every contact (gap <= `gap` m) between a ball of material
    /// `a` and one of material `b`. Returns how many were installed.
    pub fn install_contact_bonds(
        &mut self,
        a: usize,
        b: usize,
        bond: ContactBond,
        gap: f64,
    ) -> Result<usize> {
        require_tension::<L>()?;
        self.prepare()?;
        let mut count = 0;
        for idx in 0..self.contacts.states.len() {
            let c = self.contacts.states[idx];
            if self.pair_matches(c.i, c.j, a, b) && self.gap(c.i, c.j) <= gap {
                bond_state(
                    &mut self.contacts.states[idx],
                    self.contact_bonds.len() as u32,
                );
                self.contact_bonds.push(bond);
                count += 1;
            }
        }
        Ok(count)
    }

    /// Installs a contact bond between particles `i` and `j` (which need not touch).
    pub fn add_contact_bond(&mut self, i: usize, j: usize, bond: ContactBond) -> Result<()> {
        require_tension::<L>()?;
        self.check_pair(i, j)?;
        self.prepare()?;
        let key = (i.min(j) as u32, i.max(j) as u32);
        let index = self.contact_bonds.len() as u32;
        self.contact_bonds.push(bond);
        match self
            .contacts
            .states
            .binary_search_by(|c| (c.i, c.j).cmp(&key))
        {
            Ok(idx) => bond_state(&mut self.contacts.states[idx], index),
            Err(idx) => {
                let mut c = ContactState::new(key.0, key.1);
                bond_state(&mut c, index);
                self.contacts.states.insert(idx, c);
                let keys: Vec<_> = self.contacts.states.iter().map(|c| (c.i, c.j)).collect();
                self.contacts.rebuild(&keys, self.particles.len(), true);
            }
        }
        Ok(())
    }

    /// Installs parallel bonds at every contact (gap <= `gap` m) between materials `a` and
    /// `b`, strengths drawn from normal distributions (truncated to positive values) with
    /// `seed`. Returns how many were installed.
    pub fn install_parallel_bonds(
        &mut self,
        a: usize,
        b: usize,
        params: &ParallelBondParams,
        gap: f64,
        seed: u64,
    ) -> Result<usize> {
        validate_bond_params(params)?;
        self.prepare()?;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let stiffness = self.stiffness_index(params)?;
        let pairs: Vec<(u32, u32)> = self
            .contacts
            .states
            .iter()
            .filter(|c| self.pair_matches(c.i, c.j, a, b) && self.gap(c.i, c.j) <= gap)
            .map(|c| (c.i, c.j))
            .collect();
        // Without scatter every bond of the call shares one entry of the strength table.
        let scatter = params.tensile_std > 0.0 || params.shear_std > 0.0;
        let shared = match scatter {
            true => None,
            false => Some(self.shared_strength_index(mean_strength(params))?),
        };
        for &(i, j) in &pairs {
            let strength = match shared {
                Some(at) => at,
                None => self.push_strength(BondStrength {
                    tensile: draw(&mut rng, params.tensile_strength, params.tensile_std),
                    shear: draw(&mut rng, params.shear_strength, params.shear_std),
                })?,
            };
            let p = &self.particles;
            self.bonds.push(ParallelBond::new(
                (i, j),
                (p.radius[i as usize], p.radius[j as usize]),
                params.radius_multiplier,
                stiffness,
                strength,
            ));
        }
        self.bonds_changed();
        Ok(pairs.len())
    }

    /// Installs one parallel bond between `i` and `j` with the mean strengths. Returns its
    /// index in `bonds` (kept sorted by pair, so valid until the next bond is added).
    pub fn add_parallel_bond(
        &mut self,
        i: usize,
        j: usize,
        params: &ParallelBondParams,
    ) -> Result<usize> {
        validate_bond_params(params)?;
        self.check_pair(i, j)?;
        let stiffness = self.stiffness_index(params)?;
        let strength = self.shared_strength_index(mean_strength(params))?;
        let p = &self.particles;
        let (a, b) = (i.min(j), i.max(j));
        let key = (a as u32, b as u32);
        // After the bonds of the same or smaller keys: `bonds` stays sorted.
        let at = self.bonds.partition_point(|b| (b.i, b.j) <= key);
        self.bonds.insert(
            at,
            ParallelBond::new(
                key,
                (p.radius[a], p.radius[b]),
                params.radius_multiplier,
                stiffness,
                strength,
            ),
        );
        self.pipeline.invalidate_neighbors();
        Ok(at)
    }

    /// Index of `params`' stiffnesses in [`World::bond_stiffness`], added if new.
    fn stiffness_index(&mut self, params: &ParallelBondParams) -> Result<u16> {
        let k = BondStiffness {
            kn: params.kn,
            ks: params.ks,
        };
        table_index(
            &mut self.bond_stiffness,
            k,
            true,
            "parallel-bond stiffnesses",
        )
    }

    /// Index of strengths `s` in [`World::bond_strengths`], shared with an equal entry.
    fn shared_strength_index(&mut self, s: BondStrength) -> Result<u32> {
        table_index(&mut self.bond_strengths, s, true, "parallel-bond strengths")
    }

    /// Adds strengths `s` to [`World::bond_strengths`]; returns their index.
    fn push_strength(&mut self, s: BondStrength) -> Result<u32> {
        table_index(
            &mut self.bond_strengths,
            s,
            false,
            "parallel-bond strengths",
        )
    }

    /// Restores the order of `bonds` (stable, by key) and asks for a rebuild, which gives
    /// every intact bond a contact slot.
    pub(in crate::dem) fn bonds_changed(&mut self) {
        self.bonds.sort_by_key(|b| (b.i, b.j));
        self.pipeline.invalidate_neighbors();
    }

    fn check_pair(&self, i: usize, j: usize) -> Result<()> {
        let n = self.particles.len();
        if i >= n || j >= n || i == j {
            return Err(Error::parameter(
                "bonds",
                format!("bad particle pair ({i}, {j}) for {n} particles"),
            ));
        }
        // A bond spans touching particles: a gap above 1 % of the smaller radius is a mistake.
        let gap = self.gap(i as u32, j as u32);
        let r_min = self.particles.radius[i].min(self.particles.radius[j]);
        if gap > 0.01 * r_min {
            return Err(Error::parameter(
                "bonds",
                format!(
                    "particles {i} and {j} are {gap:e} m apart: a bond needs touching particles"
                ),
            ));
        }
        Ok(())
    }

    fn pair_matches(&self, i: u32, j: u32, a: usize, b: usize) -> bool {
        let (mi, mj) = (
            self.particles.material[i as usize] as usize,
            self.particles.material[j as usize] as usize,
        );
        (mi, mj) == (a, b) || (mi, mj) == (b, a)
    }
}

/// Gives contact state `c` the contact bond at `index` of the world's table. An unbonded
/// state last updated in a gap carried no force then: its overlap is forgotten (as in a fresh
/// state), so that the force derived from it stays 0 until the bonded update.
fn bond_state(c: &mut ContactState, index: u32) {
    if c.overlap <= 0.0 && c.bond.is_none() {
        c.overlap = f64::NEG_INFINITY;
    }
    c.bond = Some(index);
}

/// Contact bonds need a normal spring that carries tension.
fn require_tension<L: ContactLaw>() -> Result<()> {
    if !L::TENSION {
        return Err(Error::parameter(
            "bonds",
            format!(
                "contact bonds need a law with tension; `{}` has none",
                L::NAME
            ),
        ));
    }
    Ok(())
}

/// The mean strengths of `params`.
fn mean_strength(params: &ParallelBondParams) -> BondStrength {
    BondStrength {
        tensile: params.tensile_strength,
        shear: params.shear_strength,
    }
}

/// Index of `entry` in a shared bond table, as the index type `I`: an equal entry's if
/// `share`, else (or if none) that of `entry` appended. A table that would outgrow `I` is an
/// error naming `what`, and is left as it was.
fn table_index<T: PartialEq, I: TryFrom<usize>>(
    table: &mut Vec<T>,
    entry: T,
    share: bool,
    what: &str,
) -> Result<I> {
    let found = if share {
        table.iter().position(|t| *t == entry)
    } else {
        None
    };
    let at = found.unwrap_or(table.len());
    let index = I::try_from(at).map_err(|_| {
        Error::parameter(
            "bonds",
            format!(
                "more distinct {what} than a {} index counts (the most a world holds)",
                std::any::type_name::<I>()
            ),
        )
    })?;
    if found.is_none() {
        table.push(entry);
    }
    Ok(index)
}

/// A strength drawn from the normal distribution (`mean`, `std`) truncated to positive
/// values (`mean` itself when `std` is 0).
fn draw(rng: &mut rand_xoshiro::Xoshiro256PlusPlus, mean: f64, std: f64) -> f64 {
    if std <= 0.0 {
        return mean;
    }
    let normal = Normal::new(mean, std).expect("std checked positive");
    loop {
        let x = normal.sample(rng);
        if x > 0.0 {
            return x;
        }
    }
}

/// Checks parallel-bond parameters; the error names the parameter as scenes write it.
fn validate_bond_params(p: &ParallelBondParams) -> Result<()> {
    positive("pb_kn", p.kn)?;
    positive("pb_ks", p.ks)?;
    positive("pb_radius", p.radius_multiplier)?;
    positive("pb_nstren", p.tensile_strength)?;
    positive("pb_sstren", p.shear_strength)?;
    non_negative("pb_nstren_std", p.tensile_std)?;
    non_negative("pb_sstren_std", p.shear_std)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strengths_follow_the_normal_truncated_at_zero() {
        // Mean 1, sd 1, truncated at 0 (alpha = -1): the closed-form mean is
        // 1 + phi(1) / Phi(1) = 1.28760 and the sd sqrt(1 - 0.28760 - 0.28760^2) = 0.79353.
        // Clamping at zero would give a mean of 1.0833, |x| 1.1666, no truncation 1.
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        let n = 40_000;
        let x: Vec<f64> = (0..n).map(|_| draw(&mut rng, 1.0, 1.0)).collect();
        assert!(x.iter().all(|&v| v > 0.0));
        let mean = x.iter().sum::<f64>() / n as f64;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        // Standard errors: 0.0040 for the mean, about 0.003 for the sd; 4 of each.
        assert!((mean - 1.28760).abs() < 0.016, "mean {mean}");
        assert!((sd - 0.79353).abs() < 0.012, "sd {sd}");
        assert_eq!(draw(&mut rng, 2.5e6, 0.0), 2.5e6);
    }

    /// Five touching balls in a row, bonded with strength sd `std` (Pa).
    fn bonded_row(std: f64) -> World<crate::dem::Linear> {
        let m = crate::dem::Material::linear("m", 1000.0, 1e5, 1e5, 0.5);
        let mut w = World::new(vec![m], crate::dem::Params::default()).unwrap();
        for k in 0..5 {
            w.add_particle(crate::dem::Vec3::new(0.02 * k as f64, 0.0, 0.0), 0.01, 0)
                .unwrap();
        }
        let params = ParallelBondParams {
            kn: 1e9,
            ks: 1e9,
            radius_multiplier: 1.0,
            tensile_strength: 1e6,
            shear_strength: 2e6,
            tensile_std: std,
            shear_std: std,
        };
        assert_eq!(w.install_parallel_bonds(0, 0, &params, 1e-6, 3).unwrap(), 4);
        w
    }

    #[test]
    fn bonds_share_their_strengths_unless_they_scatter() {
        let mean = BondStrength {
            tensile: 1e6,
            shear: 2e6,
        };
        let w = bonded_row(0.0);
        assert_eq!(w.bond_strengths, vec![mean]);
        assert!(w.bonds.iter().all(|b| b.strength_index == 0));
        let w = bonded_row(1e5);
        // Drawn per bond in installation order, tensile before shear, from the call's seed.
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
        let drawn: Vec<BondStrength> = (0..4)
            .map(|_| BondStrength {
                tensile: draw(&mut rng, 1e6, 1e5),
                shear: draw(&mut rng, 2e6, 1e5),
            })
            .collect();
        assert_eq!(w.bond_strengths, drawn);
        let mut indices: Vec<u32> = w.bonds.iter().map(|b| b.strength_index).collect();
        indices.sort();
        assert_eq!(indices, vec![0, 1, 2, 3]);
        assert!(
            w.bond_strengths
                .iter()
                .all(|s| *s != mean && s.tensile > 0.0)
        );
    }
}
