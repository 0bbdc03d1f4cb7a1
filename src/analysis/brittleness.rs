//! Named brittleness indices (formulas and sources in `docs/brittleness.md`). An index that
//! cannot be computed carries `value: None` and the reason; every index lists its inputs.

use crate::analysis::result::{Brittleness, ModulusMethod, MohrCoulomb};
use crate::units::PSI;
use serde_json::{Map, Value, json};

/// What the per-test indices are computed from (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrittlenessInputs {
    /// Peak deviator stress, Pa.
    pub peak_deviator_pa: f64,
    /// Axial strain at the peak, fraction.
    pub strain_at_peak: f64,
    /// Confining pressure sigma3, Pa.
    pub confining_pressure_pa: f64,
    /// Pre-peak Young's modulus, Pa, and its method.
    pub modulus: Option<(f64, ModulusMethod)>,
    /// Unloading modulus of the first loop, Pa.
    pub unloading_modulus_pa: Option<f64>,
    /// Poisson's ratio by the modulus's method.
    pub poisson: Option<f64>,
    /// Residual deviator stress, Pa, and the axial strain where it is first reached.
    pub residual: Option<(f64, f64)>,
    /// Strain energy density to the peak, J/m^3.
    pub energy_to_peak_j_per_m3: f64,
    /// Tensile strength, Pa.
    pub tensile_strength_pa: Option<f64>,
}

/// Builds one index from its inputs: `Ok(value)` or `Err(reason)`.
fn index(name: &str, inputs: Map<String, Value>, value: Result<f64, String>) -> Brittleness {
    match value {
        Ok(v) if v.is_finite() => Brittleness {
            name: name.into(),
            value: Some(v),
            inputs,
            reason: None,
        },
        Ok(v) => Brittleness {
            name: name.into(),
            value: None,
            inputs,
            reason: Some(format!("not finite ({v})")),
        },
        Err(reason) => Brittleness {
            name: name.into(),
            value: None,
            inputs,
            reason: Some(reason),
        },
    }
}

/// Turns `json!({...})` into a map.
fn map(v: Value) -> Map<String, Value> {
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

const NO_RESIDUAL: &str = "no residual strength reached (see residual.reason)";

/// The per-test indices: stress drop (Bishop), Meng Bd, Hucka-Das strain and energy ratios,
/// Tarasov-Potvin K and A, Hucka-Das B1 and B2 (unconfined tests with a tensile strength),
/// Rickman, strain at peak.
pub fn per_test(x: &BrittlenessInputs) -> Vec<Brittleness> {
    let qp = x.peak_deviator_pa;
    let ep = x.strain_at_peak;
    let mut out = residual_indices(x);
    out.extend(hucka_das_ratios(x));
    out.extend(tarasov_potvin(x));
    let unconfined = x.confining_pressure_pa.abs() <= 1e-9 * qp;
    let ucs = match (x.tensile_strength_pa, unconfined) {
        (None, _) => Err("no tensile strength given (--tensile-strength)".to_string()),
        (Some(_), true) => Ok(qp),
        (Some(_), false) => Err(format!(
            "confined test (sigma3 = {}): its peak is not the UCS; the Mohr-Coulomb UCS \
             replaces it when an envelope can be fitted over several tests",
            crate::units::show(x.confining_pressure_pa, crate::units::Dimension::Pressure)
        )),
    };
    let ucs_source = if unconfined {
        "peak_deviator_unconfined"
    } else {
        "none"
    };
    out.extend(tensile_indices(ucs, ucs_source, x.tensile_strength_pa));
    out.push(rickman(x.modulus.map(|m| m.0), x.poisson));
    out.push(index(
        "strain_at_peak",
        map(json!({"strain_at_peak": ep})),
        Ok(ep),
    ));
    out
}

/// Post-peak modulus M: chord from the peak to the residual onset (signed: < 0 for Class I
/// softening, > 0 for Class II snap-back), with the residual (deviator, strain).
fn post_peak(x: &BrittlenessInputs) -> Option<(f64, f64, f64)> {
    let (qp, ep) = (x.peak_deviator_pa, x.strain_at_peak);
    x.residual.map(|(qr, er)| (qr, er, (qr - qp) / (er - ep)))
}

/// The post-peak modulus, or why there is none.
fn post_peak_modulus(x: &BrittlenessInputs) -> Result<f64, String> {
    match post_peak(x) {
        None => Err(NO_RESIDUAL.to_string()),
        // er < ep is a Class II snap-back (M > 0): allowed.
        Some((_, er, m)) if er != x.strain_at_peak && m.is_finite() && m != 0.0 => Ok(m),
        Some(_) => Err("post-peak drop at constant strain: post-peak modulus undefined".into()),
    }
}

/// The stress drop (Bishop) and Meng's Bd, from the residual.
fn residual_indices(x: &BrittlenessInputs) -> Vec<Brittleness> {
    let qp = x.peak_deviator_pa;
    let ep = x.strain_at_peak;
    let drop = x.residual.map(|(qr, _)| (qp - qr) / qp);
    let res_inputs = json!({
        "peak_deviator_pa": qp,
        "residual_deviator_pa": x.residual.map(|r| r.0),
        "strain_at_peak": ep,
        "strain_at_residual": x.residual.map(|r| r.1),
    });
    vec![
        index(
            "stress_drop_bishop",
            map(res_inputs.clone()),
            drop.ok_or(NO_RESIDUAL.into()),
        ),
        index(
            "meng_bd",
            map(res_inputs),
            post_peak_modulus(x).map(|m| drop.unwrap_or(0.0) * (m.abs() / 1e6).log10() / 10.0),
        ),
    ]
}

/// The Hucka-Das strain and energy ratios (elastic over total).
fn hucka_das_ratios(x: &BrittlenessInputs) -> Vec<Brittleness> {
    let qp = x.peak_deviator_pa;
    let ep = x.strain_at_peak;
    let elastic = x.unloading_modulus_pa.or(x.modulus.map(|m| m.0));
    let elastic_src = if x.unloading_modulus_pa.is_some() {
        "unloading"
    } else {
        "pre-peak"
    };
    let method = x.modulus.map(|m| format!("{:?}", m.1));
    let strain_inputs = json!({
        "peak_deviator_pa": qp, "strain_at_peak": ep, "elastic_modulus_pa": elastic,
        "elastic_modulus_source": elastic_src, "modulus_method": method,
        "energy_to_peak_j_per_m3": x.energy_to_peak_j_per_m3,
    });
    let need_e = || {
        elastic
            .filter(|e| *e > 0.0)
            .ok_or_else(|| "no Young's modulus".to_string())
    };
    vec![
        index(
            "hucka_das_strain_ratio",
            map(strain_inputs.clone()),
            need_e().and_then(|e| {
                (ep > 0.0)
                    .then(|| qp / e / ep)
                    .ok_or("strain at peak is not positive".into())
            }),
        ),
        index(
            "hucka_das_energy_ratio",
            map(strain_inputs),
            need_e().and_then(|e| {
                (x.energy_to_peak_j_per_m3 > 0.0)
                    .then(|| qp * qp / (2.0 * e) / x.energy_to_peak_j_per_m3)
                    .ok_or("energy to peak is not positive".into())
            }),
        ),
    ]
}

/// Tarasov-Potvin K and A, from the pre-peak and post-peak moduli.
fn tarasov_potvin(x: &BrittlenessInputs) -> Vec<Brittleness> {
    let method = x.modulus.map(|m| format!("{:?}", m.1));
    let tp_inputs = map(json!({
        "modulus_pa": x.modulus.map(|m| m.0), "modulus_method": method,
        "post_peak_modulus_pa": post_peak(x).map(|p| p.2),
    }));
    let e_pre = x
        .modulus
        .map(|m| m.0)
        .ok_or_else(|| "no Young's modulus".to_string());
    vec![
        index(
            "tarasov_potvin_k",
            tp_inputs.clone(),
            e_pre
                .clone()
                .and_then(|e| post_peak_modulus(x).map(|m| (m - e) / m)),
        ),
        index(
            "tarasov_potvin_a",
            tp_inputs,
            e_pre.and_then(|e| post_peak_modulus(x).map(|m| e / m)),
        ),
    ]
}

/// Hucka-Das B1 = sigma_c/sigma_t and B2 = (sigma_c - sigma_t)/(sigma_c + sigma_t).
pub fn tensile_indices(
    ucs: Result<f64, String>,
    ucs_source: &str,
    tensile_pa: Option<f64>,
) -> [Brittleness; 2] {
    let inputs = map(
        json!({"ucs_pa": ucs.as_ref().ok(), "ucs_source": ucs_source, "tensile_strength_pa": tensile_pa}),
    );
    let pair = ucs.and_then(|c| {
        tensile_pa
            .map(|t| (c, t))
            .ok_or_else(|| "no tensile strength given".to_string())
    });
    [
        index(
            "hucka_das_b1",
            inputs.clone(),
            pair.clone().map(|(c, t)| c / t),
        ),
        index("hucka_das_b2", inputs, pair.map(|(c, t)| (c - t) / (c + t))),
    ]
}

/// Rickman et al. (2008): 50 [(E_Mpsi - 1)/7 + (nu - 0.4)/(0.15 - 0.4)], E in Mpsi. Values
/// outside E 1-8 Mpsi or nu 0.15-0.40 are extrapolated, and the inputs say so.
pub fn rickman(e_pa: Option<f64>, nu: Option<f64>) -> Brittleness {
    let e_mpsi = e_pa.map(|e| e / (PSI * 1e6));
    let extrapolated = e_mpsi
        .zip(nu)
        .map(|(e, v)| !(1.0..=8.0).contains(&e) || !(0.15..=0.4).contains(&v));
    let inputs = map(
        json!({"youngs_modulus_mpsi": e_mpsi, "poisson_ratio": nu, "extrapolated": extrapolated}),
    );
    let value = match (e_mpsi, nu) {
        (Some(e), Some(v)) => Ok(50.0 * ((e - 1.0) / 7.0 + (v - 0.4) / (0.15 - 0.4))),
        (None, _) => Err("no Young's modulus".into()),
        (_, None) => Err("no Poisson's ratio (no radial strain)".into()),
    };
    index("rickman", inputs, value)
}

/// sin(phi) from a Mohr-Coulomb fit.
pub fn sin_phi(mc: Option<&MohrCoulomb>) -> Brittleness {
    let inputs = map(json!({
        "friction_angle_deg": mc.map(|m| m.friction_angle_deg),
        "envelope_method": mc.map(|m| m.method.clone()),
    }));
    index(
        "sin_phi",
        inputs,
        mc.map(|m| m.friction_angle_deg.to_radians().sin())
            .ok_or_else(|| "no Mohr-Coulomb envelope".into()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rickman_matches_a_hand_calculation() {
        // E = 4.5 Mpsi, nu = 0.275: 50 (3.5/7 + (-0.125)/(-0.25)) = 50 (0.5 + 0.5) = 50.
        let b = rickman(Some(4.5e6 * PSI), Some(0.275));
        assert!((b.value.unwrap() - 50.0).abs() < 1e-9);
        assert_eq!(b.inputs["extrapolated"], json!(false));
        // Off the midpoint, where inverting either normalisation changes the number:
        // E = 2.4 Mpsi, nu = 0.35: 50 (1.4/7 + (-0.05)/(-0.25)) = 50 (0.2 + 0.2) = 20
        // (with (8 - E)/7 it would be 50, with (nu - 0.15)/0.25 also 50).
        let b = rickman(Some(2.4e6 * PSI), Some(0.35));
        assert!((b.value.unwrap() - 20.0).abs() < 1e-9, "{:?}", b.value);
        // Either input outside Rickman's ranges makes the value an extrapolation.
        for (e_mpsi, nu) in [(4.5, 0.45), (9.0, 0.3)] {
            let b = rickman(Some(e_mpsi * 1e6 * PSI), Some(nu));
            assert_eq!(
                b.inputs["extrapolated"],
                json!(true),
                "E {e_mpsi} Mpsi, nu {nu}"
            );
        }
        let none = rickman(Some(1e10), None);
        assert!(none.value.is_none() && none.reason.unwrap().contains("Poisson"));
    }

    #[test]
    fn tensile_indices_need_a_tensile_strength() {
        let [b1, b2] = tensile_indices(Ok(100e6), "test", Some(10e6));
        assert!((b1.value.unwrap() - 10.0).abs() < 1e-12);
        assert!((b2.value.unwrap() - 90.0 / 110.0).abs() < 1e-12);
        let [b1, _] = tensile_indices(Ok(100e6), "test", None);
        assert!(b1.value.is_none() && b1.reason.is_some());
    }
}
