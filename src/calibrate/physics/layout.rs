//! The search coordinates of the physics loop: the strength and stiffness levels, the
//! strength ratios and the shape parameters, and their map to and from parameter values.

use crate::calibrate::params::{ParamSpace, Role, Scale};

/// Finite-difference step of a logarithmic coordinate (a factor 1.28): large enough that the
/// response to a shape parameter stands out of the packing-to-packing roughness of a coarse
/// DEM (peaks move by a few percent between neighbouring parameter sets).
const FD_LOG_STEP: f64 = 0.25;
/// Finite-difference step of a linear coordinate, fraction of its range.
const FD_LINEAR_STEP: f64 = 0.1;

/// One search coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Coord {
    /// ln of the strength level (the first free strength).
    StrengthLevel,
    /// ln of the stiffness level (the first free stiffness); others keep their ratio to it.
    StiffnessLevel,
    /// ln(strength / strength level) of another free strength.
    StrengthRatio(usize),
    /// A shape parameter: ln(value) for log scale, (value - lower)/range for linear.
    Shape(usize),
}

/// How the free parameters map to coordinates.
pub(super) struct Layout {
    pub(super) coords: Vec<Coord>,
    strengths: Vec<usize>,
    stiffnesses: Vec<usize>,
    /// Template values (for the stiffness ratios and parameters left out).
    template: Vec<f64>,
}

impl Layout {
    pub(super) fn new(space: &ParamSpace, template: Vec<f64>, with_stiffness: bool) -> Layout {
        let of = |role| -> Vec<usize> {
            (0..space.free.len())
                .filter(|&i| space.free[i].path.role == role)
                .collect()
        };
        let strengths = of(Role::Strength);
        let stiffnesses = if with_stiffness {
            of(Role::Stiffness)
        } else {
            Vec::new()
        };
        let mut coords = Vec::new();
        if !strengths.is_empty() {
            coords.push(Coord::StrengthLevel);
        }
        if !stiffnesses.is_empty() {
            coords.push(Coord::StiffnessLevel);
        }
        coords.extend(strengths.iter().skip(1).map(|&i| Coord::StrengthRatio(i)));
        coords.extend(of(Role::Shape).into_iter().map(Coord::Shape));
        Layout {
            coords,
            strengths,
            stiffnesses,
            template,
        }
    }

    pub(super) fn to_coords(&self, space: &ParamSpace, v: &[f64]) -> Vec<f64> {
        self.coords
            .iter()
            .map(|c| match *c {
                Coord::StrengthLevel => v[self.strengths[0]].ln(),
                Coord::StiffnessLevel => v[self.stiffnesses[0]].ln(),
                Coord::StrengthRatio(i) => (v[i] / v[self.strengths[0]]).ln(),
                Coord::Shape(i) => {
                    let p = &space.free[i];
                    match p.scale {
                        Scale::Log => v[i].ln(),
                        Scale::Linear => (v[i] - p.lower) / (p.upper - p.lower),
                    }
                }
            })
            .collect()
    }

    /// Values for coordinates, clamped into the bounds.
    pub(super) fn to_values(&self, space: &ParamSpace, x: &[f64]) -> Vec<f64> {
        let mut v = self.template.clone();
        for (c, &xc) in self.coords.iter().zip(x) {
            match *c {
                Coord::StrengthLevel => v[self.strengths[0]] = xc.exp(),
                Coord::StiffnessLevel => {
                    let k0 = self.stiffnesses[0];
                    for &k in &self.stiffnesses {
                        v[k] = xc.exp() * self.template[k] / self.template[k0];
                    }
                }
                Coord::StrengthRatio(_) | Coord::Shape(_) => {}
            }
        }
        for (c, &xc) in self.coords.iter().zip(x) {
            match *c {
                Coord::StrengthRatio(i) => v[i] = v[self.strengths[0]] * xc.exp(),
                Coord::Shape(i) => {
                    let p = &space.free[i];
                    v[i] = match p.scale {
                        Scale::Log => xc.exp(),
                        Scale::Linear => p.lower + xc * (p.upper - p.lower),
                    }
                }
                Coord::StrengthLevel | Coord::StiffnessLevel => {}
            }
        }
        space
            .free
            .iter()
            .zip(&mut v)
            .for_each(|(p, x)| *x = p.clamp(*x));
        v
    }

    pub(super) fn fd_step(&self, space: &ParamSpace, j: usize) -> f64 {
        if self.is_linear(space, j) {
            FD_LINEAR_STEP
        } else {
            FD_LOG_STEP
        }
    }

    /// True for a coordinate on a linear scale (a fraction of its parameter's range);
    /// the others are logarithms.
    pub(super) fn is_linear(&self, space: &ParamSpace, j: usize) -> bool {
        matches!(self.coords[j], Coord::Shape(i) if space.free[i].scale == Scale::Linear)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::params::{FreeParam, ParamPath};
    use crate::scene::triaxial::spec::TriaxialFile;

    /// The Table 4.2 fixture scene with one line replaced (which must be there).
    fn fixture_with(line: &str, replacement: &str) -> String {
        let text = include_str!("../../../tests/fixtures/table_4_2_hydrostone.toml");
        assert!(text.contains(line), "the fixture has no `{line}`");
        text.replace(line, replacement)
    }

    #[test]
    fn coordinates_round_trip_and_stiffnesses_keep_their_ratio() {
        let scene: TriaxialFile = toml::from_str(&fixture_with(
            "shear_strength = 4e7",
            "shear_strength = 2e7",
        ))
        .unwrap();
        let free = |name: &str, lower: f64, upper: f64, scale| FreeParam {
            path: ParamPath::parse(name, "free").unwrap(),
            lower,
            upper,
            scale,
        };
        let space = ParamSpace {
            template: scene,
            free: vec![
                free("hydrostone.friction", 0.1, 2.0, Scale::Linear),
                free("hydrostone.kn", 1e6, 1e9, Scale::Log),
                free("hydrostone.parallel_bond.kn", 1e11, 1e14, Scale::Log),
                free(
                    "hydrostone.parallel_bond.normal_strength",
                    1e6,
                    1e9,
                    Scale::Log,
                ),
                free(
                    "hydrostone.parallel_bond.shear_strength",
                    1e6,
                    1e9,
                    Scale::Log,
                ),
            ],
        };
        let v0 = space.initial().unwrap();
        let layout = Layout::new(&space, v0.clone(), true);
        assert_eq!(
            layout.coords,
            vec![
                Coord::StrengthLevel,
                Coord::StiffnessLevel,
                Coord::StrengthRatio(4),
                Coord::Shape(0)
            ]
        );
        let x = layout.to_coords(&space, &v0);
        let back = layout.to_values(&space, &x);
        for (a, b) in v0.iter().zip(&back) {
            assert!((a / b - 1.0).abs() < 1e-12);
        }
        assert!((x[2] - 0.5f64.ln()).abs() < 1e-12, "shear/normal = 1/2");
        // Doubling the stiffness level doubles both stiffnesses.
        let mut x2 = x.clone();
        x2[1] += 2f64.ln();
        let v2 = layout.to_values(&space, &x2);
        assert!((v2[1] / v0[1] - 2.0).abs() < 1e-12 && (v2[2] / v0[2] - 2.0).abs() < 1e-12);
        // Out-of-bounds coordinates come back clamped.
        let mut x3 = x;
        x3[3] = 5.0;
        assert_eq!(layout.to_values(&space, &x3)[0], 2.0);
    }
}
