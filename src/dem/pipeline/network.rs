//! The stable timestep of the whole contact network. Leapfrog is stable while
//! dt < 2 / omega_max, omega_max^2 the largest eigenvalue of M^-1 K: K the tangent stiffness
//! of every contact, bond and ball-wall contact at the current positions, M the inertial
//! masses and inertias (walls are prescribed: infinitely heavy). Power iteration in the M
//! inner product estimates omega_max^2 from below, warm-started at each refresh from the
//! previous refresh's mode (mixed with a fresh start so that a new stiff spot is not missed).
//! In a packing this limit is well above the per-ball estimate of [`crate::dem::timestep`];
//! the per-ball sums are not a bound, though: they leave out the coupling of a bond's shear
//! stiffness with the balls' rotations, so with a bond's ks near its kn they exceed the limit.

use super::geometry::pair_geometry;
use crate::dem::law::ContactLaw;
use crate::dem::math::Vec3;
use crate::dem::world::World;

/// Power iterations at the first estimate, and at each later (warm-started) refresh.
pub const FIRST_ITERATIONS: usize = 60;
pub const REFRESH_ITERATIONS: usize = 8;
/// Weight of the fresh start mixed into the warm start (relative, in the M norm).
const FRESH_WEIGHT: f64 = 0.3;
/// Marks a spring whose second end is a wall.
const WALL: u32 = u32::MAX;

/// A linearised contact, bond or ball-wall contact between balls `i` and `j`.
#[derive(Debug, Clone, Copy)]
struct Spring {
    i: u32,
    j: u32,
    normal: Vec3,
    /// Contact point minus the centre of `i`, and of `j`, in m.
    arm_i: Vec3,
    arm_j: Vec3,
    /// Normal and shear stiffness at the contact point, N/m.
    kn: f64,
    ks: f64,
    /// Bending and twisting stiffness of a bond, N m/rad.
    k_bend: f64,
    k_twist: f64,
}

/// Displacements and rotations of every ball (one mode of the network).
type Mode = Vec<[Vec3; 2]>;

/// The mode kept between refreshes for the warm start, in single precision (a starting
/// vector needs no more): 24 B per ball instead of 48.
pub(super) type StoredMode = Vec<[nalgebra::Vector3<f32>; 2]>;

impl Spring {
    /// Adds this spring's share of K x to `y`.
    #[inline]
    fn apply(&self, x: &[[Vec3; 2]], y: &mut [[Vec3; 2]]) {
        let (i, j) = (self.i as usize, self.j as usize);
        let [ui, ti] = x[i];
        let (uj, tj) = if self.j == WALL {
            (Vec3::zeros(), Vec3::zeros())
        } else {
            (x[j][0], x[j][1])
        };
        let n = self.normal;
        let d = (uj + tj.cross(&self.arm_j)) - (ui + ti.cross(&self.arm_i));
        let dn = d.dot(&n);
        let f = n * (self.kn * dn) + (d - n * dn) * self.ks;
        let dt = tj - ti;
        let tn = dt.dot(&n);
        let m = (dt - n * tn) * self.k_bend + n * (self.k_twist * tn);
        y[i][0] -= f;
        y[i][1] -= self.arm_i.cross(&f) + m;
        if self.j != WALL {
            y[j][0] += f;
            y[j][1] += self.arm_j.cross(&f) + m;
        }
    }
}

/// The inertia of every ball's degrees of freedom: inertial masses and inertias (0 where
/// rotation is off) and the fixity bits ([`crate::dem::fix`]; a fixed component never moves).
struct Inertia<'a> {
    mass: &'a [f64],
    inertia: &'a [f64],
    fixity: &'a [u8],
}

impl Inertia<'_> {
    /// Zeroes the fixed components of `x` (and the rotations where there is no inertia).
    fn constrain(&self, x: &mut [[Vec3; 2]]) {
        for ((v, &fx), &i) in x.iter_mut().zip(self.fixity).zip(self.inertia) {
            let [u, t] = v;
            for (k, (uk, tk)) in u.iter_mut().zip(t.iter_mut()).enumerate() {
                if fx & (1 << k) != 0 {
                    *uk = 0.0;
                }
                if fx & (8 << k) != 0 || i <= 0.0 {
                    *tk = 0.0;
                }
            }
        }
    }

    /// x^T M x.
    fn norm2(&self, x: &[[Vec3; 2]]) -> f64 {
        x.iter()
            .zip(self.mass.iter().zip(self.inertia))
            .map(|([u, t], (&m, &i))| m * u.norm_squared() + i * t.norm_squared())
            .sum()
    }

    /// Scales `x` to unit M norm; false when it has none.
    fn normalise(&self, x: &mut [[Vec3; 2]]) -> bool {
        let n2 = self.norm2(x);
        if !(n2 > 0.0 && n2.is_finite()) {
            return false;
        }
        let s = 1.0 / n2.sqrt();
        for v in x.iter_mut() {
            v[0] *= s;
            v[1] *= s;
        }
        true
    }

    /// x = M^-1 y on the free components.
    fn solve(&self, y: &[[Vec3; 2]], x: &mut [[Vec3; 2]]) {
        for ((v, w), (&m, &i)) in x.iter_mut().zip(y).zip(self.mass.iter().zip(self.inertia)) {
            v[0] = w[0] / m;
            v[1] = if i > 0.0 { w[1] / i } else { Vec3::zeros() };
        }
        self.constrain(x);
    }
}

/// A deterministic start in [-1, 1]^6 per ball, from the ball's id.
fn fresh_start(ids: &[u32]) -> Mode {
    let unit = |h: u64| (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
    ids.iter()
        .map(|&id| {
            let mut h = [0.0; 6];
            for (k, v) in h.iter_mut().enumerate() {
                let mut z = (u64::from(id) << 3 | k as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                *v = unit(z ^ (z >> 31));
            }
            [Vec3::new(h[0], h[1], h[2]), Vec3::new(h[3], h[4], h[5])]
        })
        .collect()
}

/// Power iteration for the largest eigenvalue of M^-1 K from `x` (left at the last iterate,
/// unit M norm); the largest Rayleigh quotient met (1/s^2), 0 without stiffness.
fn largest_eigenvalue(springs: &[Spring], dofs: &Inertia, x: &mut Mode, iterations: usize) -> f64 {
    dofs.constrain(x);
    if !dofs.normalise(x) {
        return 0.0;
    }
    let mut y: Mode = vec![[Vec3::zeros(); 2]; x.len()];
    let mut best = 0.0f64;
    for _ in 0..iterations {
        y.iter_mut().for_each(|v| *v = [Vec3::zeros(); 2]);
        for s in springs {
            s.apply(x, &mut y);
        }
        let rq: f64 = x
            .iter()
            .zip(&y)
            .map(|(a, b)| a[0].dot(&b[0]) + a[1].dot(&b[1]))
            .sum();
        best = best.max(rq);
        dofs.solve(&y, x);
        if !dofs.normalise(x) {
            break;
        }
    }
    best
}

impl<L: ContactLaw> World<L> {
    /// Every contact that carries force (touching or contact-bonded), every intact parallel
    /// bond and every touching ball-wall contact, linearised at the current positions.
    fn springs(&self) -> Vec<Spring> {
        let p = &self.particles;
        let mut out = Vec::with_capacity(self.contacts.states.len() + self.bonds.len());
        for (i, j, g, kn, ks) in self.loaded_contacts() {
            out.push(Spring {
                i: i as u32,
                j: j as u32,
                normal: g.kin.normal,
                arm_i: g.arm_a,
                arm_j: g.arm_b,
                kn,
                ks,
                k_bend: 0.0,
                k_twist: 0.0,
            });
        }
        for b in self.bonds.iter().filter(|b| b.intact) {
            let g = pair_geometry(p, b.i as usize, b.j as usize, false, false);
            let k = &self.bond_stiffness[b.stiffness_index as usize];
            let (a, inertia) = (b.area(), b.inertia());
            out.push(Spring {
                i: b.i,
                j: b.j,
                normal: g.kin.normal,
                arm_i: g.arm_a,
                arm_j: g.arm_b,
                kn: k.kn * a,
                ks: k.ks * a,
                k_bend: k.kn * inertia,
                k_twist: k.ks * 2.0 * inertia,
            });
        }
        for c in &self.wall_contacts.states {
            let i = c.i as usize;
            if let Some(t) = self.wall_touch(i, c.j as usize) {
                out.push(Spring {
                    i: c.i,
                    j: WALL,
                    normal: t.normal,
                    arm_i: t.normal * (p.radius[i] - 0.5 * t.overlap),
                    arm_j: Vec3::zeros(),
                    kn: t.kn,
                    ks: t.ks,
                    k_bend: 0.0,
                    k_twist: 0.0,
                });
            }
        }
        out
    }

    /// The critical timestep 2 / omega_max of the linearised network in s, by power
    /// iteration: [`FIRST_ITERATIONS`] the first time, then [`REFRESH_ITERATIONS`] from the
    /// last mode mixed with a fresh start; never above the per-ball step of a ball without
    /// contacts (infinite only without particles).
    pub fn network_critical_timestep(&mut self) -> f64 {
        let springs = self.springs();
        let p = &self.particles;
        let no_rotation = vec![0.0; if self.params.rotation { 0 } else { p.len() }];
        let dofs = Inertia {
            mass: &p.inertial_mass,
            inertia: if self.params.rotation {
                &p.inertial_inertia
            } else {
                &no_rotation
            },
            fixity: &p.fixity,
        };
        let mut x = fresh_start(&p.id);
        let warm = std::mem::take(&mut self.pipeline.mode);
        let iterations = if warm.len() == x.len() {
            dofs.constrain(&mut x);
            dofs.normalise(&mut x);
            for (v, w) in x.iter_mut().zip(&warm) {
                v[0] = w[0].cast::<f64>() + v[0] * FRESH_WEIGHT;
                v[1] = w[1].cast::<f64>() + v[1] * FRESH_WEIGHT;
            }
            REFRESH_ITERATIONS
        } else {
            FIRST_ITERATIONS
        };
        let lambda = largest_eigenvalue(&springs, &dofs, &mut x, iterations);
        self.pipeline.mode = x
            .iter()
            .map(|v| [v[0].cast::<f32>(), v[1].cast::<f32>()])
            .collect();
        let network = if lambda > 0.0 {
            2.0 / lambda.sqrt()
        } else {
            f64::INFINITY
        };
        network.min(self.free_ball_step(&springs))
    }

    /// The smallest per-ball critical step of the balls no spring touches, with the stiffness
    /// the per-ball estimate gives them (as if touching their twin): a free ball that meets
    /// another before the next refresh must be stable too. Infinite when every ball is held.
    fn free_ball_step(&self, springs: &[Spring]) -> f64 {
        let mut held = vec![false; self.particles.len()];
        for s in springs {
            held[s.i as usize] = true;
            if s.j != WALL {
                held[s.j as usize] = true;
            }
        }
        (0..held.len())
            .filter(|&q| !held[q])
            .map(|q| self.ball_critical_step(q, self.twin_stiffness(q)))
            .fold(f64::INFINITY, f64::min)
    }
}
