//! Which material a particle belongs to: the layer containing its centre. Interfaces are the
//! planes z = z_k, or with roughness (amplitude A, wavelength w) the surfaces
//! z = z_k + A sin(2 pi x / w) (source study 5.5.2).

use super::spec::Layer;
use crate::dem::Vec3;

/// Material index of a particle centred at `x` (m, bottom platen at z = 0).
pub fn material_at(layers: &[Layer], roughness_m: Option<(f64, f64)>, x: Vec3) -> usize {
    let shift = roughness_m.map_or(0.0, |(a, w)| a * (std::f64::consts::TAU * x.x / w).sin());
    // Layer k holds the points above interface k (the bottom of layer k, shifted) and below
    // interface k + 1; the first layer extends down and the last one up without limit.
    let above = |k: usize| x.z >= layers[k].bottom_m + shift;
    let k = (1..layers.len()).rev().find(|&k| above(k)).unwrap_or(0);
    layers[k].material
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stack() -> Vec<Layer> {
        vec![
            Layer {
                material: 3,
                bottom_m: 0.0,
                top_m: 1.0,
            },
            Layer {
                material: 5,
                bottom_m: 1.0,
                top_m: 2.0,
            },
        ]
    }

    #[test]
    fn smooth_interface_splits_at_its_height() {
        let l = stack();
        assert_eq!(material_at(&l, None, Vec3::new(0.0, 0.0, 0.99)), 3);
        assert_eq!(material_at(&l, None, Vec3::new(0.0, 0.0, 1.01)), 5);
        // Outside the specimen: the nearest end layer.
        assert_eq!(material_at(&l, None, Vec3::new(0.0, 0.0, -0.1)), 3);
        assert_eq!(material_at(&l, None, Vec3::new(0.0, 0.0, 2.5)), 5);
    }

    #[test]
    fn rough_interface_follows_the_sine() {
        let l = stack();
        let rough = Some((0.2, 4.0));
        // At x = w/4 the interface is raised by A to z = 1.2; at x = 3w/4 lowered to 0.8.
        assert_eq!(material_at(&l, rough, Vec3::new(1.0, 0.0, 1.1)), 3);
        assert_eq!(material_at(&l, rough, Vec3::new(1.0, 0.0, 1.25)), 5);
        assert_eq!(material_at(&l, rough, Vec3::new(3.0, 0.0, 0.9)), 5);
        assert_eq!(material_at(&l, rough, Vec3::new(3.0, 0.0, 0.75)), 3);
    }
}
