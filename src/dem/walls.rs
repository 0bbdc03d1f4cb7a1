//! Rigid kinematic walls: planes (platens) and the inside of cylinders (lateral walls).
//! Walls move with a prescribed (or servo-set) velocity and are undamped; the force the
//! balls exert on each wall, its contact count and its summed contact stiffness are measured
//! every step for servo control.

use super::material::Surface;
use super::math::Vec3;

/// Geometry of a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallShape {
    /// An infinite plane through `point` (m); balls live on the side `normal` points to.
    Plane {
        /// A point of the plane in m.
        point: Vec3,
        /// Unit normal towards the balls.
        normal: Vec3,
    },
    /// The inside of an infinite circular cylinder.
    Cylinder {
        /// A point on the axis in m.
        point: Vec3,
        /// Unit axis direction.
        axis: Vec3,
        /// Radius in m.
        radius: f64,
    },
}

/// A wall's handle in its world ([`super::World::add_wall`]); it survives the removal of
/// other walls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct WallId(pub(crate) u32);

/// One wall, its motion and what it measured in the last step.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name (for outputs and errors).
    pub name: String,
    /// Geometry; moved by the world each step.
    pub shape: WallShape,
    /// Translation velocity in m/s to apply in the next step.
    pub velocity: Vec3,
    /// Rate of change of the cylinder radius in m/s (positive: expanding) for the next step.
    pub radial_velocity: f64,
    /// Contact properties (stiffness in N/m, friction; Hertz: rigid if no shear modulus).
    pub surface: Surface,
    /// Force exerted by the balls on the wall in the last step in N.
    pub force: Vec3,
    /// Cylinder: sum of the outward radial components of the ball forces in N (0 for planes).
    pub radial_force: f64,
    /// Number of balls touching the wall in the last step.
    pub contact_count: usize,
    /// Sum of the normal contact stiffnesses of its contacts in the last step in N/m.
    pub stiffness_sum: f64,
    pub(crate) last_velocity: Vec3,
    pub(crate) last_radial_velocity: f64,
}

impl Wall {
    /// A wall at rest.
    pub fn new(name: &str, shape: WallShape, surface: Surface) -> Self {
        Wall {
            name: name.to_string(),
            shape,
            velocity: Vec3::zeros(),
            radial_velocity: 0.0,
            surface,
            force: Vec3::zeros(),
            radial_force: 0.0,
            contact_count: 0,
            stiffness_sum: 0.0,
            last_velocity: Vec3::zeros(),
            last_radial_velocity: 0.0,
        }
    }

    /// Unit normal from a ball centred at `x` towards the wall, and the distance (m) from
    /// the centre to the wall surface (negative once the centre has crossed it).
    #[inline]
    pub fn geometry(&self, x: Vec3) -> (Vec3, f64) {
        match self.shape {
            WallShape::Plane { point, normal } => (-normal, (x - point).dot(&normal)),
            WallShape::Cylinder {
                point,
                axis,
                radius,
            } => {
                let d = x - point;
                let radial = d - axis * d.dot(&axis);
                let rho = radial.norm();
                let e_r = if rho > 0.0 {
                    radial / rho
                } else {
                    axis.cross(&Vec3::x()).normalize()
                };
                (e_r, radius - rho)
            }
        }
    }

    /// Velocity in m/s of the wall surface point where unit normal `n` points, during the
    /// last move (used by the contact update of this step).
    #[inline]
    pub(crate) fn surface_velocity(&self, n: Vec3) -> Vec3 {
        match self.shape {
            WallShape::Plane { .. } => self.last_velocity,
            WallShape::Cylinder { .. } => self.last_velocity + n * self.last_radial_velocity,
        }
    }

    /// Effective radius for a ball of radius `r` (m): r on a plane, r R/(R - r) inside a cylinder.
    #[inline]
    pub(crate) fn effective_radius(&self, r: f64) -> f64 {
        match self.shape {
            WallShape::Plane { .. } => r,
            WallShape::Cylinder { radius, .. } => r * radius / (radius - r).max(1e-12 * radius),
        }
    }

    /// Moves the wall by its velocities over `dt` (s); returns the distance moved (m).
    pub(crate) fn advance(&mut self, dt: f64) -> f64 {
        self.last_velocity = self.velocity;
        self.last_radial_velocity = self.radial_velocity;
        match &mut self.shape {
            WallShape::Plane { point, .. } => *point += self.velocity * dt,
            WallShape::Cylinder { point, radius, .. } => {
                *point += self.velocity * dt;
                *radius += self.radial_velocity * dt;
            }
        }
        (self.velocity.norm() + self.radial_velocity.abs()) * dt
    }

    /// Work in J done by the wall on the balls during its coming move, midpoint form (see
    /// [`super::energy`]): ball force on the wall times the mean of the last and next
    /// surface velocities. Returns (midpoint work, the half still pending).
    pub(crate) fn work_terms(&self, dt: f64) -> (f64, f64) {
        let on_balls = -self.force;
        let next = on_balls.dot(&self.velocity) - self.radial_force * self.radial_velocity;
        let last =
            on_balls.dot(&self.last_velocity) - self.radial_force * self.last_radial_velocity;
        (0.5 * (next + last) * dt, 0.5 * next * dt)
    }
}
