//! Vector type and the two rotations the contact update needs.

/// A 3-vector of f64 (SI units of whatever it holds).
pub type Vec3 = nalgebra::Vector3<f64>;

/// Rotates `f` by the smallest rotation that takes unit vector `from` to unit vector `to`.
///
/// Rodrigues' formula written without normalising the axis `c = from x to`:
/// `R f = (from.to) f + c x f + (c.f) c / (1 + from.to)`. Lengths are preserved exactly (up
/// to rounding), which keeps stored shear forces and bond vectors objective.
#[inline]
pub fn rotate_between(f: Vec3, from: Vec3, to: Vec3) -> Vec3 {
    let s = from.dot(&to);
    if s <= -0.999_999 {
        // Normal reversed within one step: nothing sensible to carry, keep the plane part.
        return f - to * f.dot(&to);
    }
    let c = from.cross(&to);
    f * s + c.cross(&f) + c * (c.dot(&f) / (1.0 + s))
}

/// Rotates `f`, assumed perpendicular to unit `axis`, by about `angle` (rad) about `axis`.
///
/// Uses the Cayley form (cos, sin) = ((1 - t^2), 2t) / (1 + t^2) with t = angle/2: an exact
/// rotation (length kept to rounding) by 2 atan(angle/2), i.e. the angle to within angle^3/12,
/// about 1e-13 rad for the per-step angles of a stable simulation; no sin/cos call.
#[inline]
pub fn rotate_in_plane(f: Vec3, axis: Vec3, angle: f64) -> Vec3 {
    let t = 0.5 * angle;
    let inv = 1.0 / (1.0 + t * t);
    f * ((1.0 - t * t) * inv) + axis.cross(&f) * (2.0 * t * inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotate_between_maps_from_onto_to_and_keeps_length() {
        let a = Vec3::new(1.0, 0.0, 0.0);
        let b = Vec3::new(0.6, 0.8, 0.0);
        // The rotated `from` must be `to` exactly (to rounding).
        assert!((rotate_between(a, a, b) - b).norm() < 1e-15);
        let f = Vec3::new(0.0, 2.0, 3.0);
        let g = rotate_between(f, a, b);
        assert!((g.norm() - f.norm()).abs() < 1e-14);
        // The axis component (z, perpendicular to both) is untouched.
        assert!((g.z - 3.0).abs() < 1e-15);
        assert!(g.dot(&b).abs() < 1e-15);
    }

    #[test]
    fn rotate_in_plane_quarter_turn() {
        let n = Vec3::new(0.0, 0.0, 1.0);
        let f = Vec3::new(1.0, 0.0, 0.0);
        // The Cayley form turns by 2 atan(angle/2): angle = 2 tan(phi/2) turns by phi.
        let phi: f64 = std::f64::consts::FRAC_PI_2;
        let g = rotate_in_plane(f, n, 2.0 * (phi / 2.0).tan());
        assert!((g - Vec3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        // Small angles: the rotation angle matches to angle^3/12.
        let a = 1e-3;
        let h = rotate_in_plane(f, n, a);
        assert!((h.y.atan2(h.x) - a).abs() < a.powi(3) / 12.0 * 1.01 + 1e-18);
        assert!((h.norm() - 1.0).abs() < 1e-15);
    }
}
