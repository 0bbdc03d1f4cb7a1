//! Particle data as a struct of arrays: one contiguous vector per quantity.

use super::math::Vec3;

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
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        let inertia = 0.4 * mass * radius * radius;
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
        self.pos.len() - 1
    }

    /// Largest radius in m (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius in m (infinite when empty).
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Bytes held by this set's vectors (their lengths, not capacities).
    pub fn memory_bytes(&self) -> usize {
        let n = self.len();
        n * (7 * std::mem::size_of::<Vec3>() + 5 * std::mem::size_of::<f64>() + 4 + 1)
    }
}
