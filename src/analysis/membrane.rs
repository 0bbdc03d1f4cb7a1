//! Membrane corrections of the deviator stress: the ASTM D4767 / BS 1377-8 elastic form and
//! the source study's eq. 15 (which also loads a simulated membrane). Formulas:
//! `docs/analysis.md`.

/// Membrane correction subtracted from the deviator stress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MembraneCorrection {
    /// BS 1377-8 / ASTM D4767: dq = 4 Em tm ea / D.
    Astm {
        /// Membrane Young's modulus Em, Pa (about 1.4e6 Pa for latex).
        modulus_pa: f64,
        /// Membrane thickness tm, m; `None` takes the specimen's.
        thickness_m: Option<f64>,
    },
    /// The source study's eq. 15: dq = (0.038/D - 0.0017 ea^2 + 0.1295 |ea| + 0.0517) kPa with
    /// D in m and ea in percent (BS 1377-8 chart units; see `docs/analysis.md`).
    SeedEq15,
}

/// The membrane correction dq at axial strain `ea` (fraction), Pa.
pub fn membrane_correction_pa(
    m: MembraneCorrection,
    diameter_m: f64,
    thickness_m: f64,
    ea: f64,
) -> f64 {
    match m {
        MembraneCorrection::Astm { modulus_pa, .. } => {
            4.0 * modulus_pa * thickness_m * ea / diameter_m
        }
        MembraneCorrection::SeedEq15 => eq15_membrane_correction_pa(diameter_m, ea),
    }
}

/// Membrane correction stress sigma_bp of the source study's eq. 15, Pa: the same number
/// corrects a lab curve and loads a simulated membrane.
///
/// The study writes `sigma_bp = 0.038/D - 0.0017 eps^2 + 0.1295 |eps| + 0.0517` with D the
/// mean specimen diameter in metres, after BS 1377-8 (1990). It states no units for sigma_bp
/// or eps; the BS 1377-8 correction chart it follows gives kPa against axial strain in
/// percent, and that is how triax reads it: `axial_strain` (a fraction) is converted to
/// percent and the result from kPa to Pa. Never negative: a membrane does not pull the
/// specimen outward. For a 1 in specimen at 1 % strain this is about 1.7 kPa (0.25 psi),
/// under 0.1 % of a 300 psi confinement.
pub fn eq15_membrane_correction_pa(diameter_m: f64, axial_strain: f64) -> f64 {
    let eps_percent = 100.0 * axial_strain;
    let kpa = 0.038 / diameter_m - 0.0017 * eps_percent * eps_percent
        + 0.1295 * eps_percent.abs()
        + 0.0517;
    1e3 * kpa.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_eq_15_by_hand() {
        // D = 0.0254 m, eps = 3 % (where a missing square or a strain left as a fraction
        // changes the number): 0.038/0.0254 - 0.0017 * 9 + 0.1295 * 3 + 0.0517 kPa.
        let expected = 1e3 * (0.038 / 0.0254 - 0.0017 * 9.0 + 0.1295 * 3.0 + 0.0517);
        let got = eq15_membrane_correction_pa(0.0254, 0.03);
        assert!((got - expected).abs() < 1e-9, "{got} against {expected}");
        // Symmetric in the sign of strain.
        assert_eq!(
            eq15_membrane_correction_pa(0.0254, -0.03),
            eq15_membrane_correction_pa(0.0254, 0.03)
        );
        // At 100 % strain the quadratic is negative (-17 + 12.95 + 0.05 + 1.5 kPa): clamped.
        assert_eq!(eq15_membrane_correction_pa(0.0254, 1.0), 0.0);
        // Through the reduction's correction type, the same number.
        assert_eq!(
            membrane_correction_pa(MembraneCorrection::SeedEq15, 0.0254, 0.0, 0.03),
            got
        );
    }
}
