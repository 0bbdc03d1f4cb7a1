//! Particle data as a struct of arrays: one contiguous vector per quantity.

use super::math::{Vec3, sphere_inertia, sphere_mass};

/// Bit masks for [`ParticleSet::fixity`]: a set bit holds that velocity (or spin) component
/// at its prescribed value; the particle still moves with it.
pub mod fix {
    /// Translational velocity x, y, z.
    pub const VX: u8 = 1;
    /// Translational velocity y.
    pub const VY: u8 = 2;
    /// Translational velocity z.
    pub const VZ: u8 = 4;
    /// All three velocity components.
    pub const VELOCITY: u8 = VX | VY | VZ;
    /// Spin x.
    pub const WX: u8 = 8;
    /// Spin y.
    pub const WY: u8 = 16;
    /// Spin z.
    pub const WZ: u8 = 32;
    /// All three spin components.
    pub const SPIN: u8 = WX | WY | WZ;
}

/// Spheres: state, properties and loads, indexed by particle number.
#[derive(Debug, Clone, Default)]
pub struct ParticleSet {
    /// Centre positions in m.
    pub pos: Vec<Vec3>,
    /// Velocities in m/s (half a step behind/ahead of positions, leapfrog).
    pub vel: Vec<Vec3>,
    /// Angular velocities in rad/s.
    pub spin: Vec<Vec3>,
    /// Unbalanced force of the last step (contacts, bonds, walls, external, gravity) in N.
    pub force: Vec<Vec3>,
    /// Unbalanced moment of the last step in N m.
    pub torque: Vec<Vec3>,
    /// Radii in m.
    pub radius: Vec<f64>,
    /// Gravitational (true) mass in kg.
    pub mass: Vec<f64>,
    /// True moment of inertia (2/5 m r^2) in kg m^2.
    pub inertia: Vec<f64>,
    /// Inertial mass used by the law of motion (differs from `mass` under density scaling) in kg.
    pub inertial_mass: Vec<f64>,
    /// Inertial moment of inertia used by the law of motion in kg m^2.
    pub inertial_inertia: Vec<f64>,
    /// Material index of each particle.
    pub material: Vec<u32>,
    /// Fixity bits (see [`fix`]).
    pub fixity: Vec<u8>,
    /// Applied external force in N (constant until changed, e.g. membrane pressure); empty
    /// until a particle gets one, so a scene without external loads carries no array (read
    /// and set it through [`Self::external_force`] and [`Self::set_external_force`]).
    pub(in crate::dem) ext_force: Vec<Vec3>,
    /// Applied external moment in N m; empty until a particle gets one.
    pub(in crate::dem) ext_torque: Vec<Vec3>,
    /// Index the particle had when it was added (stable across spatial sorting); outputs
    /// name particles by it.
    pub id: Vec<u32>,
}

impl ParticleSet {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Adds a sphere at rest: position (m), radius (m), density (kg/m^3), material index.
    /// Returns its index.
    pub fn add(&mut self, pos: Vec3, radius: f64, density: f64, material: u32) -> usize {
        let mass = sphere_mass(density, radius);
        let inertia = sphere_inertia(mass, radius);
        self.pos.push(pos);
        self.vel.push(Vec3::zeros());
        self.spin.push(Vec3::zeros());
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.inertial_mass.push(mass);
        self.inertial_inertia.push(inertia);
        self.material.push(material);
        self.fixity.push(0);
        for loads in [&mut self.ext_force, &mut self.ext_torque] {
            if !loads.is_empty() {
                loads.push(Vec3::zeros());
            }
        }
        self.id.push(self.pos.len() as u32 - 1);
        self.pos.len() - 1
    }

    /// Sets the radius (m) of particle `q` with its true and inertial mass and moment of
    /// inertia from `density` (kg/m^3).
    pub(crate) fn set_radius(&mut self, q: usize, radius: f64, density: f64) {
        let mass = sphere_mass(density, radius);
        let inertia = sphere_inertia(mass, radius);
        self.radius[q] = radius;
        self.mass[q] = mass;
        self.inertia[q] = inertia;
        self.inertial_mass[q] = mass;
        self.inertial_inertia[q] = inertia;
    }

    /// The external force on particle `q` in N (zero unless set).
    #[inline(always)]
    pub fn external_force(&self, q: usize) -> Vec3 {
        self.ext_force.get(q).copied().unwrap_or_else(Vec3::zeros)
    }

    /// The external moment on particle `q` in N m (zero unless set).
    #[inline(always)]
    pub fn external_torque(&self, q: usize) -> Vec3 {
        self.ext_torque.get(q).copied().unwrap_or_else(Vec3::zeros)
    }

    /// Sets the external force on particle `q` (N); it stays until changed.
    pub fn set_external_force(&mut self, q: usize, force: Vec3) {
        set_load(&mut self.ext_force, self.pos.len(), q, force);
    }

    /// Sets the external moment on particle `q` (N m); it stays until changed.
    pub fn set_external_torque(&mut self, q: usize, torque: Vec3) {
        set_load(&mut self.ext_torque, self.pos.len(), q, torque);
    }

    /// Largest radius in m (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius in m (infinite when empty).
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Reorders the particles: new particle k is old particle `order[k]`.
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            if !v.is_empty() {
                *v = order.iter().map(|&o| v[o as usize]).collect();
            }
        }
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.spin, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inertia, order);
        apply(&mut self.inertial_mass, order);
        apply(&mut self.inertial_inertia, order);
        apply(&mut self.material, order);
        apply(&mut self.fixity, order);
        apply(&mut self.ext_force, order);
        apply(&mut self.ext_torque, order);
        apply(&mut self.id, order);
    }

    /// Current index of each original id (inverse of `id`).
    pub fn index_of_ids(&self) -> Vec<u32> {
        let mut inv = vec![0u32; self.len()];
        for (k, &id) in self.id.iter().enumerate() {
            inv[id as usize] = k as u32;
        }
        inv
    }

    /// Bytes held by this set's vectors (their lengths, not capacities).
    pub fn memory_bytes(&self) -> usize {
        let n = self.len();
        let loads = self.ext_force.len() + self.ext_torque.len();
        n * (5 * std::mem::size_of::<Vec3>() + 5 * std::mem::size_of::<f64>() + 4 + 4 + 1)
            + loads * std::mem::size_of::<Vec3>()
    }
}

/// Sets entry `q` of a sparse load array of `n` particles, allocating it (zeros) on the
/// first non-zero load.
fn set_load(loads: &mut Vec<Vec3>, n: usize, q: usize, load: Vec3) {
    if loads.is_empty() {
        // Only +0 in every component is what an unallocated entry reads as (a -0 is kept).
        if load.iter().all(|c| c.to_bits() == 0) {
            return;
        }
        *loads = vec![Vec3::zeros(); n];
    }
    loads[q] = load;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn three() -> ParticleSet {
        let mut p = ParticleSet::default();
        for k in 0..3 {
            p.add(Vec3::new(k as f64, 0.0, 0.0), 0.1, 1000.0, 0);
        }
        p
    }

    #[test]
    fn external_loads_take_memory_only_once_one_is_applied() {
        let mut p = three();
        let bare = p.memory_bytes();
        // A zero load is no load: nothing is allocated.
        p.set_external_force(1, Vec3::zeros());
        assert_eq!(p.memory_bytes(), bare);
        assert_eq!(p.external_force(1), Vec3::zeros());
        p.set_external_force(1, Vec3::new(0.0, 2.0, 0.0));
        assert_eq!(p.memory_bytes(), bare + 3 * std::mem::size_of::<Vec3>());
        assert_eq!(p.external_force(1), Vec3::new(0.0, 2.0, 0.0));
        assert_eq!(p.external_force(0), Vec3::zeros());
        assert_eq!(p.external_torque(1), Vec3::zeros());
        // Later particles get a (zero) entry; a reordering carries the loads along.
        p.add(Vec3::new(3.0, 0.0, 0.0), 0.1, 1000.0, 0);
        p.set_external_torque(3, Vec3::new(0.0, 0.0, 5.0));
        p.permute(&[3, 1, 2, 0]);
        assert_eq!(p.external_force(1), Vec3::new(0.0, 2.0, 0.0));
        assert_eq!(p.external_torque(0), Vec3::new(0.0, 0.0, 5.0));
        assert_eq!(p.external_force(3), Vec3::zeros());
        assert_eq!(p.external_torque(3), Vec3::zeros());
        // A negative zero is kept as given (a sum with it can differ in the sign of zero).
        let mut q = three();
        q.set_external_force(0, Vec3::new(-0.0, 0.0, 0.0));
        assert!(q.external_force(0).x.is_sign_negative());
    }
}
