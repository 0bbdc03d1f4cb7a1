//! The motion pass: each particle gathers its unbalanced force and moment in a fixed order
//! (A's share of the ball-ball contacts, summed by the contact pass, plus the external load,
//! its wall contacts in slot order and its B ends in CSR order), then local damping and the
//! leapfrog update of velocity, spin and position, with the stability check.

use super::CHUNK;
use crate::dem::contacts::ContactSet;
use crate::dem::damping::local_damping;
use crate::dem::law::ContactLaw;
use crate::dem::math::Vec3;
use crate::dem::params::Params;
use crate::dem::team::Team;
use crate::dem::world::World;
use std::ops::Range;

/// How many offending particles an unstable-motion error names.
const BAD_SHOWN: usize = 8;

/// Per-chunk partial sums of the particle pass.
#[derive(Debug, Default, Clone)]
pub(super) struct MotionSums {
    pub(super) kinetic: f64,
    pub(super) damping_mid: f64,
    pub(super) damping_pending: f64,
    pub(super) external_mid: f64,
    pub(super) external_pending: f64,
    pub(super) max_disp2: f64,
    /// First few particles (indices) whose motion is unstable (see [`runaway`]).
    pub(super) bad: Vec<usize>,
}

impl MotionSums {
    /// Adds one particle's (kinetic energy, damping work midpoint and pending, external
    /// work midpoint and pending); without `ENERGY` the works are zero and only the kinetic
    /// energy is added.
    #[inline(always)]
    fn add<const ENERGY: bool>(&mut self, sum: (f64, f64, f64, f64, f64)) {
        self.kinetic += sum.0;
        if !ENERGY {
            return;
        }
        self.damping_mid += sum.1;
        self.damping_pending += sum.2;
        self.external_mid += sum.3;
        self.external_pending += sum.4;
    }

    /// The chunks' sums added in chunk order (the first [`BAD_SHOWN`] bad particles kept).
    pub(super) fn merge(parts: Vec<MotionSums>) -> MotionSums {
        let mut total = MotionSums::default();
        for s in parts {
            total.kinetic += s.kinetic;
            total.damping_mid += s.damping_mid;
            total.damping_pending += s.damping_pending;
            total.external_mid += s.external_mid;
            total.external_pending += s.external_pending;
            total.max_disp2 = total.max_disp2.max(s.max_disp2);
            total.bad.extend(s.bad);
            total.bad.truncate(BAD_SHOWN);
        }
        total
    }
}

/// What every chunk of the pass reads.
struct Shared<'a> {
    params: Params,
    contacts: &'a ContactSet,
    walls: &'a ContactSet,
    ref_pos: &'a [nalgebra::Vector3<f32>],
    mass: &'a [f64],
    radius: &'a [f64],
    im: &'a [f64],
    ii: &'a [f64],
    fixity: &'a [u8],
    /// External force and moment (empty: none applied).
    ext_f: &'a [Vec3],
    ext_t: &'a [Vec3],
    dt: f64,
}

/// One chunk's state vectors (its first particle is `q0`).
struct Chunk<'a> {
    q0: usize,
    pos: &'a mut [Vec3],
    vel: &'a mut [Vec3],
    spin: &'a mut [Vec3],
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
}

impl<L: ContactLaw> World<L> {
    /// Runs the pass over the particles of chunks `chunks` (all of them:
    /// `0..n.div_ceil(CHUNK)`).
    pub(super) fn motion_pass<const ENERGY: bool>(
        &mut self,
        team: &Team,
        dt: f64,
        chunks: Range<usize>,
    ) -> MotionSums {
        let p = &mut self.particles;
        let n = p.len();
        let range = (chunks.start * CHUNK).min(n)..(chunks.end * CHUNK).min(n);
        let shared = Shared {
            params: self.params,
            contacts: &self.contacts,
            walls: &self.wall_contacts,
            ref_pos: &self.pipeline.ref_pos,
            mass: &p.mass,
            radius: &p.radius,
            im: &p.inertial_mass,
            ii: &p.inertial_inertia,
            fixity: &p.fixity,
            ext_f: &p.ext_force,
            ext_t: &p.ext_torque,
            dt,
        };
        let pieces: Vec<_> = p.pos[range.clone()]
            .chunks_mut(CHUNK)
            .zip(p.vel[range.clone()].chunks_mut(CHUNK))
            .zip(p.spin[range.clone()].chunks_mut(CHUNK))
            .zip(p.force[range.clone()].chunks_mut(CHUNK))
            .zip(p.torque[range].chunks_mut(CHUNK))
            .enumerate()
            .map(|(k, ((((pos, vel), spin), force), torque))| Chunk {
                q0: (chunks.start + k) * CHUNK,
                pos,
                vel,
                spin,
                force,
                torque,
            })
            .collect();
        let parts: Vec<MotionSums> = team.map(pieces, |_, mut chunk| {
            let mut s = MotionSums::default();
            for k in 0..chunk.pos.len() {
                shared.move_particle::<ENERGY>(&mut chunk, k, &mut s);
            }
            s
        });
        MotionSums::merge(parts)
    }
}

impl Shared<'_> {
    /// Gathers, damps and moves particle `k` of chunk `c`, adding to `s`.
    #[inline(always)]
    fn move_particle<const ENERGY: bool>(&self, c: &mut Chunk, k: usize, s: &mut MotionSums) {
        let (params, dt) = (self.params, self.dt);
        let q = c.q0 + k;
        let zero = Vec3::zeros();
        let ext_t = self.ext_t.get(q).copied().unwrap_or(zero);
        let f_ext = self.ext_f.get(q).copied().unwrap_or(zero) + params.gravity * self.mass[q];
        // A's share of the ball-ball contacts was summed by the contact pass.
        let mut f = c.force[k] + f_ext;
        let mut t = c.torque[k] + ext_t;
        for w in &self.walls.forces[self.walls.slots_of(q)] {
            f -= w.force;
            t += w.torque;
        }
        for &slot in self.contacts.csr.of(q) {
            let b = &self.contacts.forces[slot as usize];
            f += b.force;
            t += b.torque;
        }
        c.force[k] = f;
        c.torque[k] = t;
        let fx = self.fixity[q];
        let lin = advance::<ENERGY>(
            &mut c.vel[k],
            f,
            f_ext,
            self.im[q],
            fx,
            params.local_damping,
            dt,
        );
        let mut sum = lin;
        if params.rotation {
            let rot = advance::<ENERGY>(
                &mut c.spin[k],
                t,
                ext_t,
                self.ii[q],
                fx >> 3,
                params.local_damping,
                dt,
            );
            sum.0 += rot.0;
            if ENERGY {
                sum.1 += rot.1;
                sum.2 += rot.2;
                sum.3 += rot.3;
                sum.4 += rot.4;
            }
        }
        s.add::<ENERGY>(sum);
        c.pos[k] += c.vel[k] * dt;
        if s.bad.len() < BAD_SHOWN && runaway(c.pos[k], c.vel[k], c.spin[k], self.radius[q], dt) {
            s.bad.push(q);
        }
        let d2 = self.ref_pos.get(q).map_or(f64::INFINITY, |r| {
            (c.pos[k] - r.cast::<f64>()).norm_squared()
        });
        s.max_disp2 = s.max_disp2.max(d2);
    }
}

/// True if a particle's new state is unstable: a NaN or infinity anywhere makes the sum
/// non-finite (so does an overflow of the sum itself, which only a state near f64::MAX can
/// cause), and a move longer than the radius `r` (m) in one step `dt` (s) is no physical
/// motion but a timestep beyond the stability limit (it would also skip contacts).
#[inline(always)]
fn runaway(pos: Vec3, vel: Vec3, spin: Vec3, r: f64, dt: f64) -> bool {
    !(pos + vel + spin).sum().is_finite() || (vel * dt).norm_squared() > r * r
}

/// Leapfrog update of one velocity-like vector `v` under unbalanced load `f` (of which
/// `f_ext` is external), inertia `m`, fixity bits `fx` (low three), local damping `alpha`.
/// Returns (kinetic energy 1/2 m v-.v+, damping work midpoint and pending, external plus
/// constraint work midpoint and pending); the works are 0 unless `ENERGY`.
#[inline(always)]
fn advance<const ENERGY: bool>(
    v: &mut Vec3,
    f: Vec3,
    f_ext: Vec3,
    m: f64,
    fx: u8,
    alpha: f64,
    dt: f64,
) -> (f64, f64, f64, f64, f64) {
    let v_old = *v;
    let mut f_d = if alpha > 0.0 {
        local_damping(f, v_old, alpha)
    } else {
        Vec3::zeros()
    };
    let mut v_new = v_old + (f + f_d) * (dt / m);
    let mut f_c = Vec3::zeros();
    if fx & 7 != 0 {
        for k in 0..3 {
            if fx & (1 << k) != 0 {
                f_d[k] = 0.0;
                v_new[k] = v_old[k];
                f_c[k] = -f[k];
            }
        }
    }
    *v = v_new;
    if !ENERGY {
        return (0.5 * m * v_old.dot(&v_new), 0.0, 0.0, 0.0, 0.0);
    }
    let mean = (v_old + v_new) * (0.5 * dt);
    let half_new = v_new * (0.5 * dt);
    let supplied = f_ext + f_c;
    (
        0.5 * m * v_old.dot(&v_new),
        f_d.dot(&mean),
        f_d.dot(&half_new),
        supplied.dot(&mean),
        supplied.dot(&half_new),
    )
}
