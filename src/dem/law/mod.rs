//! Contact laws. A law supplies the stiffness model (normal force and shear stiffness from
//! the overlap); [`update_contact`] adds what all laws share, as in PFC 4.0: the incremental
//! shear force rotated with the contact plane, Coulomb slip, the optional normal dashpot and
//! the contact bond (tension allowed and slip disabled while bonded).
//!
//! The law is a type parameter of [`World`](super::World), so it is chosen once per scene and
//! monomorphised: no string or trait-object dispatch in the contact loop.

mod hertz;
mod linear;

pub use hertz::{HertzMindlin, HertzPair};
pub use linear::{Linear, LinearPair};

use super::bond::CrackKind;
use super::bond::contact_bond::ContactBond;
use super::material::{Material, Surface};
use super::math::{FrameRotation, Vec3};

/// A contact stiffness model (one per file). All methods are pure functions of the pair.
pub trait ContactLaw: Send + Sync + 'static {
    /// Pair properties, combined once per material pair from two surfaces.
    type Pair: Copy + Send + Sync + std::fmt::Debug;
    /// The law's name as written in scenes (`linear`, `hertz`).
    const NAME: &'static str;
    /// True if the normal spring can carry tension (needed by contact bonds).
    const TENSION: bool;
    /// True if the law uses the effective radius R* (otherwise it is not computed).
    const NEEDS_RADIUS: bool;
    /// Checks that material `m` has the properties the law needs (any validated material
    /// unless the law says otherwise); the error names the material.
    fn check_material(_m: &Material) -> crate::error::Result<()> {
        Ok(())
    }
    /// Checks a wall's normal stiffness `kn` (N/m; `field` names it): non-negative unless
    /// the law says otherwise (Hertz: 0 is a rigid wall).
    fn check_wall_stiffness(field: &str, kn: f64) -> crate::error::Result<()> {
        crate::dem::material::non_negative(field, kn)
    }
    /// Combines the two sides of a contact.
    fn pair(a: &Surface, b: &Surface) -> Self::Pair;
    /// Friction coefficient of the pair.
    fn friction(p: &Self::Pair) -> f64;
    /// Critical-damping ratio of the pair's normal dashpot.
    fn damping_ratio(p: &Self::Pair) -> f64;
    /// Elastic normal force in N (compression positive) and tangent normal stiffness in N/m at
    /// overlap `u` (m) for effective radius `r_eff` (m).
    fn normal(p: &Self::Pair, u: f64, r_eff: f64) -> (f64, f64);
    /// Tangent shear stiffness in N/m at overlap `u` (m).
    fn shear_stiffness(p: &Self::Pair, u: f64, r_eff: f64) -> f64;
    /// Normal strain energy in J stored at elastic normal force `f` (N).
    fn normal_energy(p: &Self::Pair, f: f64, r_eff: f64) -> f64;
    /// The pair as a linear pair without normal dashpot, if it is one: its contacts can be
    /// updated in SIMD lanes. `None` unless the law says otherwise.
    fn plain_linear(_p: &Self::Pair) -> Option<LinearPair> {
        None
    }
}

/// Stored state of one contact (ball-ball, or ball-wall with `j` the wall index).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// First particle (A).
    pub i: u32,
    /// Second particle (B), or the wall index for ball-wall contacts.
    pub j: u32,
    /// Unit normal from A to B at the last update.
    pub normal: Vec3,
    /// Shear force on B in N (lies in the contact plane).
    pub shear: Vec3,
    /// Overlap in m at the last update (negative: a gap; -inf: no force since the state was
    /// made or bonded). The elastic normal force follows from it
    /// ([`ContactState::normal_force`]).
    pub overlap: f64,
    /// The contact bond, if any: its index in the world's table of contact bonds
    /// ([`World::contact_bonds`](crate::dem::World)), so that the state stays 72 B.
    pub bond: Option<u32>,
}

impl ContactState {
    /// A fresh candidate contact with no history.
    pub fn new(i: u32, j: u32) -> Self {
        ContactState {
            i,
            j,
            normal: Vec3::zeros(),
            shear: Vec3::zeros(),
            overlap: f64::NEG_INFINITY,
            bond: None,
        }
    }

    /// True if the two touch or are bonded (the contact carries force).
    pub fn is_active(&self) -> bool {
        self.overlap > 0.0 || self.bond.is_some()
    }

    /// Elastic normal force on B along `normal` in N (compression positive) at the last
    /// update, for the contact's pair `p` and effective radius `r_eff` (m): the law's force
    /// at the stored overlap while the contact carries force (a bond's tension in a gap
    /// included), else 0.
    #[inline(always)]
    pub fn normal_force<L: ContactLaw>(&self, p: &L::Pair, r_eff: f64) -> f64 {
        if self.is_active() && self.overlap.is_finite() {
            L::normal(p, self.overlap, r_eff).0
        } else {
            0.0
        }
    }
}

/// Geometry and relative motion of one contact at the current step.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    /// Unit normal from A to B.
    pub normal: Vec3,
    /// Overlap in m (negative: gap).
    pub overlap: f64,
    /// Velocity of B relative to A at the contact point in m/s.
    pub rel_vel: Vec3,
    /// Velocity of B relative to A at the previous step's contact point (same velocities)
    /// in m/s: the force applied there did its work with it.
    pub rel_vel_old: Vec3,
    /// Mean spin of the pair about the normal in rad/s (rotates the shear force with the pair).
    pub twist_rate: f64,
    /// Effective radius R* in m (0 when the law does not use it).
    pub r_eff: f64,
    /// Effective (inertial) mass m* in kg (0 when the pair has no dashpot).
    pub m_eff: f64,
}

/// What one contact update produced.
#[derive(Debug, Clone, Copy, Default)]
pub struct Outcome {
    /// Total contact force on B in N (A receives the opposite).
    pub force: Vec3,
    /// Strain energy stored in the contact after the update in J.
    pub strain: f64,
    /// Energy dissipated by Coulomb slip in this step in J, booked directly as PFC does: the
    /// sliding force times the slip displacement, `F_max (|F_trial| - F_max) / k_s`.
    pub slip: f64,
    /// The rest of the contact's energy change in this step in J: work on the contact minus
    /// the change of its strain energy minus `slip` (what a contact-bond break releases, the
    /// strain left in a spring that opens within a step, and time-discretisation error).
    /// Booked apart so that the energy balance is a check of the slip and strain books.
    pub residual: f64,
    /// Energy dissipated by the normal dashpot in this step in J.
    pub viscous: f64,
    /// Set if a contact bond broke in this step: the kind, the tensile force (N, positive
    /// in tension) and the shear force magnitude (N) that broke it.
    pub crack: Option<(CrackKind, f64, f64)>,
}

/// Advances one contact by one step `dt` (s): PFC 4.0 force-displacement law with slip,
/// dashpot and contact bond (`st.bond` indexes `contact_bonds`). Updates `st` and returns
/// the force on B and the energy terms.
#[inline(always)]
pub fn update_contact<L: ContactLaw, const ENERGY: bool>(
    p: &L::Pair,
    k: &Kinematics,
    st: &mut ContactState,
    contact_bonds: &[ContactBond],
    dt: f64,
) -> Outcome {
    update_contact_in_frame::<L, ENERGY>(p, k, st, contact_bonds, dt, None)
}

/// [`update_contact`] with the frame rotation of this step (from `st.normal` to
/// `k.normal`, turned by the mean twist) given, when the caller already has it.
#[inline(always)]
pub fn update_contact_in_frame<L: ContactLaw, const ENERGY: bool>(
    p: &L::Pair,
    k: &Kinematics,
    st: &mut ContactState,
    contact_bonds: &[ContactBond],
    dt: f64,
    frame: Option<&FrameRotation>,
) -> Outcome {
    let n = k.normal;
    let (energy_old, work_old) = previous_books::<L, ENERGY>(p, k, st);
    if k.overlap <= 0.0 && st.bond.is_none() {
        // Apart (or just separated): the last force did its half-step of work, the strain is gone.
        *st = ContactState {
            normal: n,
            overlap: k.overlap,
            ..ContactState::new(st.i, st.j)
        };
        return Outcome {
            residual: energy_old - 0.5 * work_old * dt,
            ..Outcome::default()
        };
    }
    let fs_old = match frame {
        Some(f) => f.apply(st.shear),
        None => FrameRotation::new(st.normal, n, k.twist_rate * dt).apply(st.shear),
    };
    let ks = L::shear_stiffness(p, k.overlap.max(0.0), k.r_eff);

    let vn = k.rel_vel.dot(&n);
    let vs = k.rel_vel - n * vn;
    let (fn_el, kn_t) = L::normal(p, k.overlap, k.r_eff);
    let fs = fs_old - vs * (ks * dt);
    let zeta = L::damping_ratio(p);
    let f_visc = if zeta > 0.0 && kn_t > 0.0 {
        -2.0 * zeta * (k.m_eff * kn_t).sqrt() * vn
    } else {
        0.0
    };
    let mut trial = TrialForces { fn_el, f_visc, fs };
    let (crack, slip) = bond_or_slip::<L, ENERGY>(p, k, st, contact_bonds, ks, &mut trial);
    let TrialForces { fn_el, f_visc, fs } = trial;
    let force_new = n * fn_el + fs;
    let (strain, residual, viscous) = if ENERGY {
        let strain = L::normal_energy(p, fn_el, k.r_eff) + shear_energy(fs, ks);
        // Work of the elastic forces on the relative displacement (trapezoid over the step);
        // what goes neither into strain energy nor into slip is the residual.
        let work = 0.5 * (work_old + force_new.dot(&k.rel_vel)) * dt;
        (
            strain,
            -work - (strain - energy_old) - slip,
            -f_visc * vn * dt,
        )
    } else {
        (0.0, 0.0, 0.0)
    };
    st.normal = n;
    st.shear = fs;
    st.overlap = k.overlap;
    Outcome {
        force: force_new + n * f_visc,
        strain,
        slip,
        residual,
        viscous,
        crack,
    }
}

/// The forces of a contact in this step before the bond check and the slip limit: the
/// elastic and the viscous normal force (N, compression positive) and the shear force (N).
struct TrialForces {
    fn_el: f64,
    f_visc: f64,
    fs: Vec3,
}

/// The strain energy (J) stored at the last update and the work rate (W) of the force then
/// applied, in its own frame and at its own contact point: the work booked is the trapezoid
/// of the forces actually applied, so the energy books do not drift. Both 0 unless `ENERGY`.
#[inline(always)]
fn previous_books<L: ContactLaw, const ENERGY: bool>(
    p: &L::Pair,
    k: &Kinematics,
    st: &ContactState,
) -> (f64, f64) {
    if !ENERGY {
        return (0.0, 0.0);
    }
    let fn_old = st.normal_force::<L>(p, k.r_eff);
    let energy_old = if st.is_active() {
        let ks_old = L::shear_stiffness(p, st.overlap.max(0.0), k.r_eff);
        L::normal_energy(p, fn_old, k.r_eff) + shear_energy(st.shear, ks_old)
    } else {
        0.0
    };
    let work_old = (st.normal * fn_old + st.shear).dot(&k.rel_vel_old);
    (energy_old, work_old)
}

/// The contact bond's strength check (a break removes the bond); then, unbonded, no force
/// in a gap and the Coulomb limit on the shear force (shear stiffness `ks`). Returns the
/// crack, if the bond broke, and the slip energy (J; 0 unless `ENERGY`).
#[inline(always)]
fn bond_or_slip<L: ContactLaw, const ENERGY: bool>(
    p: &L::Pair,
    k: &Kinematics,
    st: &mut ContactState,
    contact_bonds: &[ContactBond],
    ks: f64,
    f: &mut TrialForces,
) -> (Option<(CrackKind, f64, f64)>, f64) {
    let mut crack = None;
    let mut slip = 0.0;
    if let Some(b) = st.bond {
        crack = contact_bonds[b as usize]
            .check(f.fn_el + f.f_visc, f.fs.norm())
            .map(|kind| (kind, -(f.fn_el + f.f_visc), f.fs.norm()));
        if crack.is_some() {
            st.bond = None;
        }
    }
    if st.bond.is_none() {
        if k.overlap <= 0.0 {
            f.fn_el = 0.0;
            f.f_visc = 0.0;
            f.fs = Vec3::zeros();
        } else {
            let f_max = L::friction(p) * (f.fn_el + f.f_visc).max(0.0);
            // Compare squares: no square root unless the contact slips.
            let mag2 = f.fs.norm_squared();
            if mag2 > f_max * f_max {
                let mag = mag2.sqrt();
                if ENERGY && ks > 0.0 {
                    slip = f_max * (mag - f_max) / ks;
                }
                f.fs *= f_max / mag;
            }
        }
    }
    (crack, slip)
}

#[inline]
fn shear_energy(fs: Vec3, ks: f64) -> f64 {
    if ks > 0.0 {
        0.5 * fs.norm_squared() / ks
    } else {
        0.0
    }
}
