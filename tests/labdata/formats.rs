//! Each format quirk imports to the values written, with provenance naming column and unit.

use super::{assert_channel, import, import_with};
use triax::labdata::{ColumnRef, ImportOptions};
use triax::record::Channel;
use triax::units::{INCH, LBF, PSI};

const D: &str = "# diameter = 1 in\n# height = 2 in\n";

#[test]
fn comma_semicolon_tab_and_whitespace_give_the_same_record() {
    let texts = [
        "Time (s),Load (lbf),Disp (in)\n0,0,0\n1,100,0.001\n2,200,0.002\n",
        "Time (s);Load (lbf);Disp (in)\n0;0;0\n1;100;0,001\n2;200;0,002\n",
        "Time (s)\tLoad (lbf)\tDisp (in)\n0\t0\t0\n1\t100\t0.001\n2\t200\t0.002\n",
        "Time(s)   Load(lbf)  Disp(in)\n 0   0    0\n 1  100  0.001\n 2  200  0.002\n",
    ];
    for text in texts {
        let r = import(&format!("{D}{text}"));
        assert_channel(&r, Channel::AxialForce, &[0.0, 100.0 * LBF, 200.0 * LBF]);
        assert_channel(
            &r,
            Channel::AxialDisplacement,
            &[0.0, 0.001 * INCH, 0.002 * INCH],
        );
        assert_channel(&r, Channel::AxialStrain, &[0.0, 0.0005, 0.001]);
        let area = std::f64::consts::PI * INCH * INCH / 4.0;
        assert_channel(
            &r,
            Channel::DeviatorStress,
            &[0.0, 100.0 * LBF / area, 200.0 * LBF / area],
        );
    }
}

#[test]
fn decimal_comma_bom_crlf_and_quoted_numbers() {
    let text = "\u{feff}\"Time (s)\";\"SigD (psi)\";\"Ex (E)\"\r\n\"0\";\"0,0\";\"0,0\"\r\n\"1\";\"1500,5\";\"0,0015\"\r\n";
    let r = import(text);
    assert_channel(&r, Channel::DeviatorStress, &[0.0, 1500.5 * PSI]);
    assert_channel(&r, Channel::AxialStrain, &[0.0, 0.0015]);
    assert!(
        r.warnings.iter().any(|w| w.contains("byte-order mark")),
        "{:?}",
        r.warnings
    );
    assert!(
        r.conventions
            .iter()
            .any(|c| c.contains("semicolon") && c.contains("comma"))
    );
}

#[test]
fn quoted_decimal_comma_in_a_comma_file() {
    let r = import("q (kPa),Axial Strain (%)\n\"0,0\",\"0,0\"\n\"12,5\",\"0,25\"\n");
    assert_channel(&r, Channel::DeviatorStress, &[0.0, 12_500.0]);
    assert_channel(&r, Channel::AxialStrain, &[0.0, 0.0025]);
}

#[test]
fn latin1_gds_file_with_two_field_block_and_stages() {
    let mut bytes =
        b"\"Initial Height (mm)\",\"76\"\n\"Initial Diameter (mm)\",\"38\"\n\"Cell No.:\",\"3\"\n"
            .to_vec();
    bytes.extend_from_slice(b"\"Stage Number\",\"Time since start of test (s)\",\"Radial Pressure (kPa)\",\"Axial Displacement (mm)\",\"Deviator Stress (kPa)\",\"Volume Change (mm\xB3)\"\n");
    bytes.extend_from_slice(b"\"1\",\"0\",\"100\",\"0\",\"0\",\"0\"\n\"2\",\"10\",\"100\",\"0.76\",\"50\",\"12\"\n\"2\",\"20\",\"100\",\"1.52\",\"90\",\"30\"\n");
    let r = import_with(&bytes, &ImportOptions::default());
    assert!((r.specimen.height_m.unwrap() - 0.076).abs() < 1e-15);
    assert!((r.specimen.diameter_m.unwrap() - 0.038).abs() < 1e-15);
    assert_eq!(r.metadata["Cell No."], "3");
    assert_channel(&r, Channel::Stage, &[1.0, 2.0, 2.0]);
    assert_channel(&r, Channel::ConfiningPressure, &[1e5; 3]);
    assert_channel(&r, Channel::VolumeChange, &[0.0, 12e-9, 30e-9]);
    assert_channel(&r, Channel::AxialStrain, &[0.0, 0.01, 0.02]);
    let vol = r
        .provenance
        .iter()
        .find(|p| p.channel == Channel::VolumeChange)
        .unwrap();
    assert_eq!(
        (vol.column.as_str(), vol.unit.as_str()),
        ("Volume Change (mm³)", "mm3")
    );
    assert!(r.warnings.iter().any(|w| w.contains("Latin-1")));
}

#[test]
fn bluehill_units_row_and_parameter_block() {
    let text = "Specimen label : S1\nDiameter : 25.4 mm\nLength : 50.8 mm\n\"Results Table 1\"\n\"Time\",\"Extension\",\"Load\"\n\"(s)\",\"(mm)\",\"(kN)\"\n\"0.0\",\"0.0\",\"0.0\"\n\"1.0\",\"0.0508\",\"1.5\"\n";
    let r = import(text);
    assert_channel(&r, Channel::AxialForce, &[0.0, 1500.0]);
    assert_channel(&r, Channel::AxialStrain, &[0.0, 0.001]);
    assert_eq!(r.metadata["Specimen label"], "S1");
    let load = r
        .provenance
        .iter()
        .find(|p| p.channel == Channel::AxialForce)
        .unwrap();
    assert_eq!(load.unit, "kN");
    assert!(load.reason.contains("units row"), "{}", load.reason);
}

#[test]
fn mts_running_time_with_compression_negative() {
    let text = "\u{feff}Test: T1\nRun: 3\n\n\"Running Time \",\"Axial Force \",\"Axial Displacement \"\n\"s\",\"kN\",\"mm\"\n0,0,0\n1,-2,-0.05\n2,-4,-0.1\n";
    let opts = ImportOptions {
        diameter_m: Some(0.05),
        height_m: Some(0.1),
        ..ImportOptions::default()
    };
    let r = import_with(text.as_bytes(), &opts);
    assert_channel(&r, Channel::Time, &[0.0, 1.0, 2.0]);
    assert_channel(&r, Channel::AxialForce, &[0.0, 2000.0, 4000.0]);
    assert_channel(&r, Channel::AxialStrain, &[0.0, 0.0005, 0.001]);
    assert!(
        r.conventions
            .iter()
            .any(|c| c.contains("axial_force") && c.contains("flipped"))
    );
}

#[test]
fn no_header_with_map_and_units_by_index() {
    let opts = ImportOptions {
        map: ImportOptions::parse_map("0=time,1=deviator_stress,2=axial_strain").unwrap(),
        units: ImportOptions::parse_units("1=MPa,2=%").unwrap(),
        ..ImportOptions::default()
    };
    let r = import_with(b"0 0 0\n1 10 0.1\n2 20 0.2\n", &opts);
    assert_channel(&r, Channel::DeviatorStress, &[0.0, 1e7, 2e7]);
    assert_channel(&r, Channel::AxialStrain, &[0.0, 0.001, 0.002]);
    let q = r
        .provenance
        .iter()
        .find(|p| p.channel == Channel::DeviatorStress)
        .unwrap();
    assert_eq!(q.column, "#1");
    assert!(
        q.reason.contains("--map") && q.reason.contains("--unit"),
        "{}",
        q.reason
    );
}

#[test]
fn map_by_name_overrides_aliases() {
    let opts = ImportOptions {
        map: vec![(ColumnRef::Name("Kraft".into()), Channel::AxialForce)],
        diameter_m: Some(0.05),
        height_m: Some(0.1),
        ..ImportOptions::default()
    };
    let r = import_with(
        "Zeit;Kraft (N);Weg (mm)\n0;0;0\n1;5;0,1\n".as_bytes(),
        &opts,
    );
    assert_channel(&r, Channel::AxialForce, &[0.0, 5.0]);
    assert_channel(&r, Channel::AxialDisplacement, &[0.0, 1e-4]);
}

#[test]
fn key_value_metadata_block_gives_specimen_and_confining() {
    let text = "Specimen ID: H-300\nDiameter: 1 in\nHeight = 2 in\nConfining pressure: 300 psi\nStrain rate: 1e-5 1/s\nTime (s)\tLoad (lbf)\tDisp (in)\n0\t0\t0\n1\t10\t0.001\n";
    let r = import(text);
    assert!((r.specimen.diameter_m.unwrap() - INCH).abs() < 1e-18);
    assert!((r.specimen.height_m.unwrap() - 2.0 * INCH).abs() < 1e-18);
    assert!((r.confining_pressure_pa.unwrap() - 300.0 * PSI).abs() < 1e-9);
    assert_eq!(r.metadata["Strain rate"], "1e-5 1/s");
    assert_eq!(r.metadata["Specimen ID"], "H-300");
}

#[test]
fn command_line_values_win_over_the_file() {
    let text = "Diameter: 1 in\nHeight: 2 in\nLoad (lbf),Disp (in)\n0,0\n10,0.001\n";
    let opts = ImportOptions {
        diameter_m: Some(0.05),
        ..ImportOptions::default()
    };
    let r = import_with(text.as_bytes(), &opts);
    assert_eq!(r.specimen.diameter_m, Some(0.05));
}

#[test]
fn a_given_confining_pressure_wins_over_the_recorded_channel_with_a_warning() {
    let text = "Diameter: 1 in\nHeight: 2 in\nTime (s),Load (lbf),Disp (in),Confining (psi)\n0,0,0,300\n1,1000,0.001,300\n2,2000,0.002,301\n3,1500,0.003,300\n";
    let opts = ImportOptions {
        confining_pa: Some(1000.0 * PSI),
        ..ImportOptions::default()
    };
    let r = import_with(text.as_bytes(), &opts);
    assert!(r.confining_pressure_given);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("the given confining pressure 6.895 MPa")
                && w.contains("`Confining (psi)` records 2.068 MPa")),
        "{:?}",
        r.warnings
    );
    let profile = triax::analysis::profile::AnalysisProfile::default();
    let (_, a) = triax::analysis::analyze(&[r], &profile).unwrap();
    assert!((a.tests[0].confining_pressure_pa / PSI - 1000.0).abs() < 1e-9);
    // Without the flag the recorded channel gives sigma3, with no warning.
    let r = import(text);
    assert!(
        !r.confining_pressure_given && r.warnings.is_empty(),
        "{:?}",
        r.warnings
    );
    let (_, a) = triax::analysis::analyze(&[r], &profile).unwrap();
    assert!((a.tests[0].confining_pressure_pa / PSI - 301.0).abs() < 1e-9);
}

#[test]
fn a_folder_skips_files_that_hold_no_table_but_not_broken_tables() {
    let dir = std::env::temp_dir().join(format!("triax_mixed_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("a.csv"), "q (kPa),Axial Strain (%)\n0,0\n1,0.1\n").unwrap();
    std::fs::write(
        dir.join("notes.txt"),
        "Tested on Monday by J.\nSee the log book.\n",
    )
    .unwrap();
    std::fs::write(dir.join("empty.csv"), "").unwrap();
    let imported = triax::labdata::import_path(&dir, &ImportOptions::default()).unwrap();
    assert_eq!(imported.records.len(), 1);
    assert_eq!(imported.skipped.len(), 2, "{:?}", imported.skipped);
    assert!(
        imported
            .skipped
            .iter()
            .any(|s| s.contains("notes.txt:1:") && s.contains("no table"))
    );
    // A table with a bad cell is still an error: data are never dropped silently.
    std::fs::write(
        dir.join("b.csv"),
        "q (kPa),Axial Strain (%)\n0,0\n1,0.1\n2,oops\n3,0.3\n4,0.4\n",
    )
    .unwrap();
    let e = triax::labdata::import_path(&dir, &ImportOptions::default()).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(e.to_string().contains("b.csv:4:2"), "{e}");
}

#[test]
fn sidecar_toml_supplies_geometry_and_map() {
    let dir = std::env::temp_dir().join(format!("triax_sidecar_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("test1.csv");
    std::fs::write(&file, "a,b,c\n0,0,0\n1,50,0.001\n").unwrap();
    std::fs::write(
        dir.join("test1.csv.toml"),
        "diameter = \"1 in\"\nheight = \"2 in\"\nconfining = \"300 psi\"\n[map]\na = \"time\"\nb = \"axial_force\"\nc = \"axial_displacement\"\n[units]\na = \"s\"\nb = \"lbf\"\nc = \"in\"\n",
    )
    .unwrap();
    std::fs::write(dir.join("README.md"), "not data").unwrap();
    let records = triax::labdata::import_path(&dir, &ImportOptions::default())
        .unwrap()
        .records;
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(records.len(), 1);
    let r = &records[0];
    assert_channel(r, Channel::AxialForce, &[0.0, 50.0 * LBF]);
    assert_channel(r, Channel::AxialStrain, &[0.0, 0.0005]);
    assert!((r.confining_pressure_pa.unwrap() - 300.0 * PSI).abs() < 1e-9);
}

#[test]
fn stage_marker_lines_number_the_blocks() {
    let text =
        "q (kPa),Axial Strain (%)\n--- Stage 1 ---\n0,0\n1,0.1\n--- Stage 2 ---\n2,0.2\n3,0.3\n";
    let r = import(text);
    assert_channel(&r, Channel::Stage, &[1.0, 1.0, 2.0, 2.0]);
    assert_channel(&r, Channel::DeviatorStress, &[0.0, 1e3, 2e3, 3e3]);
}

#[test]
fn aliases_and_units_are_reported_in_provenance() {
    let text = "Time (s)\tPc (psi)\tSigD (psi)\tEx (E)\tEy (E)\n0\t300\t0\t0\t0\n1\t300\t1000\t0.001\t-0.0003\n";
    let r = import(text);
    let expect = [
        (Channel::ConfiningPressure, "Pc (psi)", "psi"),
        (Channel::DeviatorStress, "SigD (psi)", "psi"),
        (Channel::AxialStrain, "Ex (E)", "fraction"),
        (Channel::RadialStrain, "Ey (E)", "fraction"),
    ];
    for (channel, column, unit) in expect {
        let p = r.provenance.iter().find(|p| p.channel == channel).unwrap();
        assert_eq!((p.column.as_str(), p.unit.as_str()), (column, unit));
        assert!(
            p.reason.contains("known name") && p.reason.contains("header"),
            "{}",
            p.reason
        );
    }
    assert_channel(&r, Channel::ConfiningPressure, &[300.0 * PSI; 2]);
}

#[test]
fn radial_strain_logged_extension_positive_is_converted() {
    let text = "q_kPa,Axial Strain [%],Radial Strain [%]\n0,0,0\n100,0.1,0.03\n200,0.2,0.06\n";
    let r = import(text);
    assert_channel(&r, Channel::RadialStrain, &[0.0, -0.0003, -0.0006]);
    assert!(
        r.conventions
            .iter()
            .any(|c| c.contains("radial_strain") && c.contains("flipped"))
    );
    let kept = import("q_kPa,Axial Strain [%],Radial Strain [%]\n0,0,0\n100,0.1,-0.03\n");
    assert_channel(&kept, Channel::RadialStrain, &[0.0, -0.0003]);
    assert!(
        kept.conventions
            .iter()
            .any(|c| c.contains("radial_strain") && c.contains("as recorded"))
    );
}

#[test]
fn canonical_csv_round_trips() {
    let text = "# diameter = 1 in\n# height = 2 in\n# confining = 300 psi\nTime (s),Load (lbf),Disp (in),Pc (psi),Radial Strain (%),Stage\n0,0,0,300,0,1\n1,100.5,0.001,300,-0.01,2\n2,200.25,0.0025,300,-0.03,2\n";
    let first = import(text);
    let again = import(&first.to_canonical_csv());
    assert_eq!(
        first.channels.keys().collect::<Vec<_>>(),
        again.channels.keys().collect::<Vec<_>>()
    );
    for (channel, values) in &first.channels {
        assert_channel(&again, *channel, values);
    }
    assert_eq!(again.specimen, first.specimen);
    assert!(
        (again.confining_pressure_pa.unwrap() - first.confining_pressure_pa.unwrap()).abs() < 1e-6
    );
}

#[test]
fn peak_tables_give_failure_points() {
    let dir = std::env::temp_dir().join(format!("triax_peaks_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = dir.join("a.csv");
    std::fs::write(&a, "sigma3 (MPa),sigma1 (MPa)\n0,40\n10,80\n").unwrap();
    let b = dir.join("b.csv");
    std::fs::write(&b, "Pc_psi;q_peak_psi;u_psi\n300;6000,5;100\n").unwrap();
    let pa = triax::labdata::read_failure_table(&a, None).unwrap();
    let pb = triax::labdata::read_failure_table(&b, None).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(pa.len(), 2);
    assert!((pa[1].sigma3_pa - 1e7).abs() < 1e-6 && (pa[1].sigma1_pa - 8e7).abs() < 1e-6);
    // sigma3' = 300 - 100 psi; sigma1' = 300 + 6000.5 - 100 psi
    assert!((pb[0].sigma3_pa - 200.0 * PSI).abs() < 1e-6);
    assert!((pb[0].sigma1_pa - 6200.5 * PSI).abs() < 1e-6);
    assert!(pb[0].source.contains("effective"));
}

#[test]
fn peak_tables_name_their_samples_and_take_a_unit_for_bare_columns() {
    let dir = std::env::temp_dir().join(format!("triax_peaks_ids_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("p.csv");
    std::fs::write(
        &path,
        "Sample ID,sigma3,sigma1\nH-1,300,7000\nH-2,1000,9500\n",
    )
    .unwrap();
    let bare = triax::labdata::read_failure_table(&path, None)
        .unwrap_err()
        .to_string();
    let unit = triax::units::Unit::parse("psi").unwrap();
    let points = triax::labdata::read_failure_table(&path, Some(unit)).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        bare.contains("p.csv:1:2") && bare.contains("--unit MPa"),
        "{bare}"
    );
    assert!((points[1].sigma1_pa - 9500.0 * PSI).abs() < 1e-6);
    assert!(
        points[0].source.ends_with("p.csv:2 H-1"),
        "{}",
        points[0].source
    );
}

#[test]
fn peak_tables_speak_the_importers_vocabulary_total_or_effective() {
    let dir = std::env::temp_dir().join(format!("triax_peaks_vocab_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Unit suffixes after an underscore, total and effective columns side by side (the
    // effective ones are used as they stand): sigma3' = 10 - 2, sigma1' = 8 + 50 MPa.
    let effective = dir.join("effective.csv");
    std::fs::write(
        &effective,
        "confining_pressure_MPa,pore_pressure_MPa,peak_deviatoric_stress_MPa,sigma3_eff_MPa,sigma1_eff_MPa\n10,2,50,8,58\n20,2,80,18,98\n",
    )
    .unwrap();
    // Units after a slash and in brackets, a peak qualifier, total stresses less the pore
    // pressure: sigma3' = 10 - 2, sigma1' = 10 + 50 - 2 MPa.
    let total = dir.join("total.csv");
    std::fs::write(
        &total,
        "sigma3/MPa,peak deviatoric stress [MPa],u/MPa\n10,50,2\n",
    )
    .unwrap();
    let pe = triax::labdata::read_failure_table(&effective, None).unwrap();
    let pt = triax::labdata::read_failure_table(&total, None).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(pe.len(), 2);
    assert!((pe[0].sigma3_pa - 8e6).abs() < 1e-6, "{:?}", pe[0]);
    assert!((pe[0].sigma1_pa - 58e6).abs() < 1e-6, "{:?}", pe[0]);
    assert!((pe[1].sigma1_pa - 98e6).abs() < 1e-6, "{:?}", pe[1]);
    assert!(
        pe[0].source.contains("`sigma3_eff_MPa`") && pe[0].source.contains("`sigma1_eff_MPa`"),
        "the choice of columns is stated: {}",
        pe[0].source
    );
    assert!((pt[0].sigma3_pa - 8e6).abs() < 1e-6, "{:?}", pt[0]);
    assert!((pt[0].sigma1_pa - 58e6).abs() < 1e-6, "{:?}", pt[0]);
    assert!(pt[0].source.contains("sigma - u"), "{}", pt[0].source);
}

#[test]
fn deviator_is_derived_from_total_axial_stress() {
    let r = import(
        "Axial Stress (kPa),Radial Pressure (kPa),Axial Strain (%)\n100,100,0\n350,100,0.5\n",
    );
    assert_channel(&r, Channel::DeviatorStress, &[0.0, 250e3]);
    let q = r
        .provenance
        .iter()
        .find(|p| p.channel == Channel::DeviatorStress)
        .unwrap();
    assert_eq!(q.column, "derived");
    // Without a confining column, the nominal confining pressure from the metadata is used.
    let r = import("Confining pressure: 1 MPa\nsigma1 (MPa),Ex (E)\n1,0\n3,0.001\n");
    assert_channel(&r, Channel::DeviatorStress, &[0.0, 2e6]);
}
