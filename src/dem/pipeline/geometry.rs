//! Geometry and relative motion of a ball-ball pair, shared by the contact pass and the
//! stiffness sums.

use crate::dem::law::Kinematics;
use crate::dem::math::Vec3;
use crate::dem::particles::ParticleSet;

/// Geometry of a ball-ball pair at the current positions.
#[derive(Clone, Copy)]
pub(super) struct PairGeometry {
    pub(super) kin: Kinematics,
    /// Contact point minus centre of A, and minus centre of B (m).
    pub(super) arm_a: Vec3,
    pub(super) arm_b: Vec3,
}

/// Relative velocity of B to A at the contact point of the previous step (normal `n_old`,
/// overlap `u_old`), with the current velocities.
#[inline]
pub(super) fn old_rel_vel(p: &ParticleSet, i: usize, j: usize, n_old: Vec3, u_old: f64) -> Vec3 {
    if !u_old.is_finite() {
        return Vec3::zeros();
    }
    let arm_a = n_old * (p.radius[i] - 0.5 * u_old);
    let arm_b = -n_old * (p.radius[j] - 0.5 * u_old);
    (p.vel[j] + p.spin[j].cross(&arm_b)) - (p.vel[i] + p.spin[i].cross(&arm_a))
}

/// The pair (`i`, `j`) at the current positions and velocities.
/// `need_radius`, `need_mass`: whether the effective radius and mass are wanted (each costs a
/// division; the linear law without a dashpot needs neither).
#[inline(always)]
pub(super) fn pair_geometry(
    p: &ParticleSet,
    i: usize,
    j: usize,
    need_radius: bool,
    need_mass: bool,
) -> PairGeometry {
    let d = p.pos[j] - p.pos[i];
    let dist = d.norm();
    let n = if dist > 0.0 { d / dist } else { Vec3::z() };
    let (ra, rb) = (p.radius[i], p.radius[j]);
    let overlap = ra + rb - dist;
    let arm_a = n * (ra - 0.5 * overlap);
    let arm_b = arm_a - d;
    let rel_vel = (p.vel[j] + p.spin[j].cross(&arm_b)) - (p.vel[i] + p.spin[i].cross(&arm_a));
    let (ma, mb) = (p.inertial_mass[i], p.inertial_mass[j]);
    PairGeometry {
        kin: Kinematics {
            normal: n,
            overlap,
            rel_vel,
            rel_vel_old: Vec3::zeros(),
            twist_rate: 0.5 * (p.spin[i] + p.spin[j]).dot(&n),
            r_eff: if need_radius {
                ra * rb / (ra + rb)
            } else {
                0.0
            },
            m_eff: if need_mass { ma * mb / (ma + mb) } else { 0.0 },
        },
        arm_a,
        arm_b,
    }
}
