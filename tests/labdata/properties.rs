//! Property tests: arbitrary bytes never panic and every error names the file and a line;
//! random well-formed tables import to exactly the values written.

use proptest::prelude::*;
use std::path::Path;
use triax::labdata::{ImportOptions, import_bytes};
use triax::record::Channel;
use triax::units::Unit;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn arbitrary_bytes_never_panic_and_errors_name_a_line(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        if let Err(e) = import_bytes(Path::new("fuzz.csv"), &bytes, &ImportOptions::default()) {
            let text = e.to_string();
            // "fuzz.csv:<line>" with a number after the colon.
            let rest = text.strip_prefix("fuzz.csv:");
            prop_assert!(rest.is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit())), "{}", text);
        }
    }

    #[test]
    fn near_tables_never_panic(rows in proptest::collection::vec(
        proptest::collection::vec(prop_oneof![
            Just("1".to_string()), Just("-2,5".to_string()), Just("".to_string()), Just("NaN".to_string()),
            Just("x".to_string()), Just("\"3\"".to_string()), Just("q (kPa)".to_string()), Just("Ex (E)".to_string())
        ], 1..5), 0..12),
        sep in prop_oneof![Just(","), Just(";"), Just("\t"), Just(" ")]) {
        let text: String = rows.iter().map(|r| r.join(sep) + "\n").collect();
        if let Err(e) = import_bytes(Path::new("near.csv"), text.as_bytes(), &ImportOptions::default()) {
            let text = e.to_string();
            prop_assert!(text.strip_prefix("near.csv:").is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit())), "{}", text);
        }
    }

    #[test]
    fn well_formed_tables_import_to_the_values_written(
        values in proptest::collection::vec((-1e6f64..1e6, -0.5f64..0.5), 2..40),
        sep in 0usize..4,
        comma in any::<bool>(),
        stress_unit in prop_oneof![Just("kPa"), Just("psi"), Just("MPa"), Just("Pa")],
        strain_unit in prop_oneof![Just("%"), Just("fraction"), Just("microstrain")],
    ) {
        let separator = ["\t", ";", ",", "  "][sep];
        // A decimal comma cannot share a bare comma separator.
        let comma = comma && separator != ",";
        let cell = |v: f64| {
            let t = format!("{v:e}");
            if comma { t.replace('.', ",") } else { t }
        };
        let mut text = format!("q ({stress_unit}){separator}Axial Strain ({strain_unit})\n");
        for (q, e) in &values {
            text.push_str(&format!("{}{separator}{}\n", cell(*q), cell(*e)));
        }
        let record = import_bytes(Path::new("t.csv"), text.as_bytes(), &ImportOptions::default())
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let qu = Unit::parse(stress_unit).unwrap();
        let eu = Unit::parse(strain_unit).unwrap();
        // A column recorded compression-negative is flipped, by the documented rule computed
        // here from the values written; the conventions say so exactly when it is.
        let q = record.channel(Channel::DeviatorStress).unwrap();
        let e = record.channel(Channel::AxialStrain).unwrap();
        prop_assert_eq!(q.len(), values.len());
        let sq = documented_sign(values.iter().map(|v| v.0));
        let se = documented_sign(values.iter().map(|v| v.1));
        for (channel, sign) in [("deviator_stress", sq), ("axial_strain", se)] {
            let flipped = record.conventions.iter().any(|c| c.starts_with(channel) && c.contains("flipped"));
            prop_assert_eq!(flipped, sign < 0.0, "{}: {:?}", channel, record.conventions);
        }
        for (i, (vq, ve)) in values.iter().enumerate() {
            let wq = sq * qu.to_si(*vq);
            let we = se * eu.to_si(*ve);
            prop_assert!((q[i] - wq).abs() <= 1e-12 * wq.abs(), "{} vs {}", q[i], wq);
            prop_assert!((e[i] - we).abs() <= 1e-12 * we.abs(), "{} vs {}", e[i], we);
        }
    }
}

/// The sign docs/import.md gives an axial column: -1 when the value furthest from the first
/// lies below it (recorded compression-negative), else +1.
fn documented_sign(column: impl Iterator<Item = f64>) -> f64 {
    let column: Vec<f64> = column.collect();
    let far = column
        .iter()
        .map(|v| v - column[0])
        .fold(0.0f64, |far, d| if d.abs() > far.abs() { d } else { far });
    if far < 0.0 { -1.0 } else { 1.0 }
}

/// 1 M rows x 5 columns import completely (the speed is measured by `cargo bench --bench
/// pipeline`, not asserted here).
#[test]
fn a_million_rows_import_completely() {
    let mut text = String::from("Time (s),Load (lbf),Disp (in),Pc (psi),Radial Strain (%)\n");
    for i in 0..1_000_000u32 {
        let t = f64::from(i) * 0.01;
        text.push_str(&format!("{t},{},{},300,{}\n", t * 3.5, t * 1e-5, -t * 1e-4));
    }
    let opts = ImportOptions {
        diameter_m: Some(0.0254),
        height_m: Some(0.0508),
        ..ImportOptions::default()
    };
    let record = import_bytes(Path::new("big.csv"), text.as_bytes(), &opts).unwrap();
    assert_eq!(record.len(), 1_000_000);
    let last = record.channel(Channel::AxialForce).unwrap()[999_999];
    assert!((last / (9999.99 * 3.5 * triax::units::LBF) - 1.0).abs() < 1e-12);
}
