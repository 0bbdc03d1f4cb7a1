//! PFC local (non-viscous) damping: each component of the unbalanced force (or moment) is
//! reduced by alpha |F| against the sign of the velocity component (PFC default alpha = 0.7).

use super::math::Vec3;

/// PFC's default local-damping coefficient.
pub const DEFAULT_LOCAL_DAMPING: f64 = 0.7;

/// Damping force `-alpha |F_k| sign(v_k)` per component for unbalanced force `f` and
/// velocity `v` (the mid-step velocity, as in PFC).
#[inline]
pub fn local_damping(f: Vec3, v: Vec3, alpha: f64) -> Vec3 {
    Vec3::new(
        -alpha * f.x.abs() * sign(v.x),
        -alpha * f.y.abs() * sign(v.y),
        -alpha * f.z.abs() * sign(v.z),
    )
}

#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_opposes_velocity_with_force_magnitude() {
        let d = local_damping(Vec3::new(-2.0, 3.0, 5.0), Vec3::new(1.0, -1.0, 0.0), 0.7);
        assert_eq!(d, Vec3::new(-1.4, 0.7 * 3.0, 0.0));
    }
}
