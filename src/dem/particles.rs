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
    /// Applied external force in N (constant until changed, e.g. membrane pressure).
    pub ext_force: Vec<Vec3>,
    /// Applied external moment in N m.
    pub ext_torque: Vec<Vec3>,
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
        self.ext_force.push(Vec3::zeros());
        self.ext_torque.push(Vec3::zeros());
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
            *v = order.iter().map(|&o| v[o as usize]).collect();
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
        n * (7 * std::mem::size_of::<Vec3>() + 5 * std::mem::size_of::<f64>() + 4 + 4 + 1)
    }
}
