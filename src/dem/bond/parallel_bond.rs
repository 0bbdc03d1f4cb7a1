//! The parallel bond of Potyondy & Cundall (2004), PFC 4.0 semantics: a disk of cement of
//! radius R = lambda min(R_A, R_B) in the contact plane, with normal and shear stiffness per
//! unit area (N/m^3) acting in parallel with the contact. Force and moment are built
//! incrementally from zero at installation; the maximum tensile and shear stresses at the
//! periphery (beam theory) are checked against the strengths every step.

use super::CrackKind;
use crate::dem::math::{FrameRotation, Vec3};
use std::f64::consts::PI;

/// Material of a parallel bond (PFC 4.0 `pb_*` properties).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelBondParams {
    /// Normal stiffness per unit area `pb_kn` in N/m^3.
    pub kn: f64,
    /// Shear stiffness per unit area `pb_ks` in N/m^3.
    pub ks: f64,
    /// Radius multiplier `pb_radius` (dimensionless).
    pub radius_multiplier: f64,
    /// Mean normal (tensile) strength `pb_nstren` in Pa.
    pub tensile_strength: f64,
    /// Mean shear strength `pb_sstren` in Pa.
    pub shear_strength: f64,
    /// Standard deviation of the tensile strength in Pa (0: no scatter).
    pub tensile_std: f64,
    /// Standard deviation of the shear strength in Pa (0: no scatter).
    pub shear_std: f64,
}

/// Stiffnesses of parallel bonds (in a shared table: one entry per distinct kn, ks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondStiffness {
    /// Normal stiffness per unit area in N/m^3.
    pub kn: f64,
    /// Shear stiffness per unit area in N/m^3.
    pub ks: f64,
}

/// Strengths of parallel bonds, in a shared table: bonds installed without strength scatter
/// share the entry of their two strengths, a bond with scatter has its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondStrength {
    /// Tensile strength in Pa.
    pub tensile: f64,
    /// Shear strength in Pa.
    pub shear: f64,
}

/// One parallel bond and its state (88 B: the area and moments of inertia follow from the
/// radius, the stiffnesses and strengths sit in shared tables, the normal is the contact
/// slot's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelBond {
    /// First particle (A).
    pub i: u32,
    /// Second particle (B).
    pub j: u32,
    /// Index of the bond's strengths in [`World::bond_strengths`](crate::dem::World).
    pub strength_index: u32,
    /// Index of the bond's stiffnesses in [`World::bond_stiffness`](crate::dem::World).
    pub stiffness_index: u16,
    /// False once broken (then it carries nothing).
    pub intact: bool,
    /// Normal force on B in N, compression positive.
    pub normal_force: f64,
    /// Shear force on B in N (in the bond plane).
    pub shear_force: Vec3,
    /// Twisting moment on B about the normal in N m.
    pub twist_moment: f64,
    /// Bending moment on B in N m (in the bond plane).
    pub bending_moment: Vec3,
    /// Bond radius in m.
    pub radius: f64,
}

/// The result of one bond update.
#[derive(Debug, Clone, Copy, Default)]
pub struct BondOutcome {
    /// Force on B in N (A receives the opposite).
    pub force: Vec3,
    /// Moment on B in N m (A receives the opposite), lever arms not included.
    pub moment: Vec3,
    /// Strain energy held by the bond after the update in J.
    pub strain: f64,
    /// Strain energy released by a break in this step in J.
    pub released: f64,
    /// Failure in this step: kind, max tensile stress (Pa), max shear stress (Pa).
    pub crack: Option<(CrackKind, f64, f64)>,
}

impl ParallelBond {
    /// A new bond with zero force and moment between `i` and `j` (radii `ri`, `rj` in m),
    /// radius multiplier `radius_multiplier`, stiffnesses and strengths at `stiffness_index`
    /// and `strength_index` of the world's tables.
    pub fn new(
        (i, j): (u32, u32),
        (ri, rj): (f64, f64),
        radius_multiplier: f64,
        stiffness_index: u16,
        strength_index: u32,
    ) -> Self {
        ParallelBond {
            i,
            j,
            strength_index,
            stiffness_index,
            intact: true,
            normal_force: 0.0,
            shear_force: Vec3::zeros(),
            twist_moment: 0.0,
            bending_moment: Vec3::zeros(),
            radius: radius_multiplier * ri.min(rj),
        }
    }

    /// Cross-section area A = pi R^2 in m^2.
    #[inline]
    pub fn area(&self) -> f64 {
        PI * self.radius * self.radius
    }

    /// Bending moment of inertia I = pi R^4 / 4 in m^4 (the polar one is J = 2 I).
    #[inline]
    pub fn inertia(&self) -> f64 {
        let r2 = self.radius * self.radius;
        0.25 * PI * r2 * r2
    }

    /// Maximum tensile and shear stresses at the periphery in Pa:
    /// sigma = -F^n/A + |M^s| R / I, tau = |F^s|/A + |M^n| R / J.
    #[inline]
    pub fn peripheral_stresses(&self) -> (f64, f64) {
        let inv_a = 1.0 / self.area();
        let r_over_i = self.radius / self.inertia();
        let sigma = -self.normal_force * inv_a + self.bending_moment.norm() * r_over_i;
        let tau = self.shear_force.norm() * inv_a + self.twist_moment.abs() * (0.5 * r_over_i);
        (sigma, tau)
    }

    /// The failure mode, if the peripheral stresses reach strength `s` (tensile checked
    /// first): the comparisons of [`ParallelBond::peripheral_stresses`] rearranged so that a
    /// bond that holds costs one division and no square root.
    #[inline(always)]
    fn failure(&self, s: &BondStrength) -> Option<CrackKind> {
        let inv_r = 1.0 / self.radius;
        // 1/A = 1/(pi R^2) and R/I = 4/(pi R^3).
        let inv_a = inv_r * inv_r * (1.0 / PI);
        let r_over_i = 4.0 * inv_a * inv_r;
        // sigma >= s  <=>  |M^s| R/I >= s + F^n/A.
        let rhs = s.tensile + self.normal_force * inv_a;
        if rhs <= 0.0 || self.bending_moment.norm_squared() * (r_over_i * r_over_i) >= rhs * rhs {
            return Some(CrackKind::Tensile);
        }
        // tau >= s  <=>  |F^s|/A >= s - |M^n| R/J.
        let rhs = s.shear - self.twist_moment.abs() * (0.5 * r_over_i);
        if rhs <= 0.0 || self.shear_force.norm_squared() * (inv_a * inv_a) >= rhs * rhs {
            return Some(CrackKind::Shear);
        }
        None
    }

    /// Strain energy in J with stiffnesses `k`.
    pub fn strain_energy(&self, k: &BondStiffness) -> f64 {
        let (a, i) = (self.area(), self.inertia());
        let j = 2.0 * i;
        0.5 * (self.normal_force.powi(2) / (k.kn * a)
            + self.shear_force.norm_squared() / (k.ks * a)
            + self.twist_moment.powi(2) / (k.ks * j)
            + self.bending_moment.norm_squared() / (k.kn * i))
    }

    /// Translational and rotational stiffness the bond adds to each of its balls (N/m,
    /// N m/rad) with stiffnesses `k`.
    pub fn stiffness(&self, k: &BondStiffness) -> (f64, f64) {
        let (a, i) = (self.area(), self.inertia());
        ((k.kn * a).max(k.ks * a), (k.kn * i).max(k.ks * 2.0 * i))
    }

    /// Advances the bond by `dt` (s) with stiffnesses `k` and strengths `s`, given the frame
    /// rotation of this step (from the pair's last unit normal to the new one `n`, turned by
    /// the mean twist: the world shares it with the contact of the same pair), the velocity
    /// of B relative to A at the contact point (m/s) and the relative spin omega_B - omega_A
    /// (rad/s). The strain energy is evaluated only if `energy`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn update_in_frame(
        &mut self,
        (k, s): (&BondStiffness, &BondStrength),
        frame: &FrameRotation,
        n: Vec3,
        rel_vel: Vec3,
        rel_spin: Vec3,
        dt: f64,
        energy: bool,
    ) -> BondOutcome {
        if !self.intact {
            return BondOutcome::default();
        }
        self.shear_force = frame.apply(self.shear_force);
        self.bending_moment = frame.apply(self.bending_moment);
        let (a, i) = (self.area(), self.inertia());
        let j = 2.0 * i;
        let du_n = rel_vel.dot(&n) * dt;
        let du_s = (rel_vel - n * rel_vel.dot(&n)) * dt;
        let dth = rel_spin * dt;
        let dth_n = dth.dot(&n);
        let dth_s = dth - n * dth_n;
        self.normal_force -= k.kn * a * du_n;
        self.shear_force -= du_s * (k.ks * a);
        self.twist_moment -= k.ks * j * dth_n;
        self.bending_moment -= dth_s * (k.kn * i);
        if let Some(kind) = self.failure(s) {
            let (sigma, tau) = self.peripheral_stresses();
            // The trial force is never applied: what the bond held is released, less the
            // half step of work the trial force would have done (trapezoid bookkeeping).
            let trial_power = (n * self.normal_force + self.shear_force).dot(&rel_vel)
                + (n * self.twist_moment + self.bending_moment).dot(&rel_spin);
            let released = self.strain_energy(k) + 0.5 * trial_power * dt;
            self.intact = false;
            self.normal_force = 0.0;
            self.shear_force = Vec3::zeros();
            self.twist_moment = 0.0;
            self.bending_moment = Vec3::zeros();
            return BondOutcome {
                released,
                crack: Some((kind, sigma, tau)),
                ..BondOutcome::default()
            };
        }
        BondOutcome {
            force: n * self.normal_force + self.shear_force,
            moment: n * self.twist_moment + self.bending_moment,
            strain: if energy { self.strain_energy(k) } else { 0.0 },
            released: 0.0,
            crack: None,
        }
    }
}
