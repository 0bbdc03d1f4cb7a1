//! Vector type and the two rotations the contact update needs.

/// A 3-vector of f64 (SI units of whatever it holds).
pub type Vec3 = nalgebra::Vector3<f64>;

/// Volume of a sphere of radius `radius` (m), m^3.
pub fn sphere_volume(radius: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
}

/// Mass of a sphere of `density` (kg/m^3) and `radius` (m), kg. Evaluated left to right
/// from the density (not as density times [`sphere_volume`]): the last bit of every mass,
/// and so of every trajectory, depends on that order.
pub fn sphere_mass(density: f64, radius: f64) -> f64 {
    density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
}

/// Moment of inertia of a solid sphere of `mass` (kg) and `radius` (m), kg m^2: 2/5 m r^2,
/// evaluated left to right as written.
pub fn sphere_inertia(mass: f64, radius: f64) -> f64 {
    0.4 * mass * radius * radius
}

/// The frame rotation of one contact over one step, applied to the stored in-plane vectors
/// (shear force, bond shear force and bending moment). Two exact rotations (lengths kept to
/// rounding, which keeps the stored vectors objective):
/// 1. the smallest rotation taking the old unit normal `a` to the new one `b`, by Rodrigues'
///    formula without normalising the axis `c = a x b`:
///    `R f = (a.b) f + c x f + (c.f) c / (1 + a.b)`;
/// 2. a turn about `b` by the pair's mean spin times the step, in Cayley form
///    (cos, sin) = ((1 - t^2), 2t) / (1 + t^2) with t = angle/2: a rotation by
///    2 atan(angle/2), the angle to within angle^3/12 (about 1e-13 rad for the per-step
///    angles of a stable run), with no sin/cos call.
#[derive(Debug, Clone, Copy)]
pub struct FrameRotation {
    n: Vec3,
    s: f64,
    c: Vec3,
    inv_1ps: f64,
    cos: f64,
    sin: f64,
    reversed: bool,
}

impl FrameRotation {
    /// From unit normal `from` to unit normal `to`, then by `angle` (rad) about `to`.
    #[inline]
    pub fn new(from: Vec3, to: Vec3, angle: f64) -> Self {
        let s = from.dot(&to);
        let t = 0.5 * angle;
        let inv = 1.0 / (1.0 + t * t);
        FrameRotation {
            n: to,
            s,
            c: from.cross(&to),
            inv_1ps: 1.0 / (1.0 + s),
            cos: (1.0 - t * t) * inv,
            sin: 2.0 * t * inv,
            reversed: s <= -0.999_999,
        }
    }

    /// The rotated `f` (a vector in the old contact plane).
    #[inline]
    pub fn apply(&self, f: Vec3) -> Vec3 {
        let g = if self.reversed {
            f - self.n * f.dot(&self.n)
        } else {
            f * self.s + self.c.cross(&f) + self.c * (self.c.dot(&f) * self.inv_1ps)
        };
        g * self.cos + self.n.cross(&g) * self.sin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_to_normal_rotation_maps_a_onto_b_and_keeps_lengths() {
        let a = Vec3::new(1.0, 0.0, 0.0);
        let b = Vec3::new(0.6, 0.8, 0.0);
        let r = FrameRotation::new(a, b, 0.0);
        // The in-plane direction y turns with the normal; the axis direction z stays.
        assert!((r.apply(Vec3::y()) - Vec3::new(-0.8, 0.6, 0.0)).norm() < 1e-15);
        let g = r.apply(Vec3::new(0.0, 2.0, 3.0));
        assert!((g.norm() - 13.0_f64.sqrt()).abs() < 1e-14);
        assert!((g.z - 3.0).abs() < 1e-15 && g.dot(&b).abs() < 1e-15);
    }

    #[test]
    fn twist_is_an_exact_rotation_close_to_the_angle() {
        let n = Vec3::z();
        // The Cayley turn by 2 tan(phi/2) is exactly phi.
        let phi = std::f64::consts::FRAC_PI_2;
        let g = FrameRotation::new(n, n, 2.0 * (phi / 2.0).tan()).apply(Vec3::x());
        assert!((g - Vec3::y()).norm() < 1e-15);
        // Small angles: the turn matches the angle to angle^3/12, the length to rounding.
        let a = 1e-3;
        let h = FrameRotation::new(n, n, a).apply(Vec3::x());
        assert!((h.y.atan2(h.x) - a).abs() < a.powi(3) / 12.0 * 1.01 + 1e-18);
        assert!((h.norm() - 1.0).abs() < 1e-15);
    }
}
