//! Integration tests of `triax::report`: every figure is valid SVG with unit-bearing axis
//! labels and one legend entry per test, renders byte-identically, keeps each test's colour,
//! rejects empty and non-finite input with an error, and `write_report` writes what it returns.

use triax::analysis::envelope::fit_envelope;
use triax::analysis::regression::{LinearFit, student_t_975};
use triax::analysis::result::{
    Analysis, Brittleness, Curve, FailurePoint, Peak, Residual, TestResult,
};
use triax::report::envelope::{confidence_band, envelope_chart, envelope_fit, fit_label};
use triax::report::mohr::{mohr_chart, mohr_half_circle};
use triax::report::stress_strain::stress_strain_chart;
use triax::report::{
    Chart, FIGURE_FILES, HTML_FILE, Mark, SUMMARY_FILE, Series, TABLE_FILE,
    brittleness::brittleness_panels, brittleness_svg, envelope_svg, mohr_svg, series_chart,
    stress_strain_svg, write_report,
};
use triax::units::StressUnits;

const MPA: f64 = 1e6;
const SOURCES: [&str; 3] = ["sandstone_A_5MPa", "sandstone_B_10MPa", "sandstone_C_20MPa"];
/// (sigma3, sigma1) in MPa: sigma1 = 4 sigma3 + 60 with +-2 MPa scatter, so the fit has
/// residuals and the band a non-zero width.
const FAILURE_MPA: [(f64, f64); 3] = [(5.0, 82.0), (10.0, 98.0), (20.0, 142.0)];

/// A parabolic pre-peak curve to the peak, with radial strain -0.3 x axial.
fn curve(source: &str, sigma3_mpa: f64, peak_q_mpa: f64) -> Curve {
    let strain_at_peak = 0.01;
    let axial: Vec<f64> = (0..=40).map(|i| strain_at_peak * i as f64 / 40.0).collect();
    let q = axial
        .iter()
        .map(|e| peak_q_mpa * MPA * (1.0 - (1.0 - e / strain_at_peak).powi(2)))
        .collect();
    let radial: Vec<f64> = axial.iter().map(|e| -0.3 * e).collect();
    let volumetric = axial
        .iter()
        .zip(&radial)
        .map(|(a, r)| a + 2.0 * r)
        .collect();
    Curve {
        source: source.to_string(),
        confining_pressure_pa: sigma3_mpa * MPA,
        axial_strain: axial,
        deviator_stress_pa: q,
        radial_strain: Some(radial),
        volumetric_strain: Some(volumetric),
        ..Curve::default()
    }
}

fn curves() -> Vec<Curve> {
    SOURCES
        .iter()
        .zip(FAILURE_MPA)
        .map(|(s, (s3, s1))| curve(s, s3, s1 - s3))
        .collect()
}

fn index(name: &str, value: Option<f64>) -> Brittleness {
    Brittleness {
        name: name.to_string(),
        value,
        inputs: serde_json::Map::new(),
        reason: value.is_none().then(|| "no post-peak data".to_string()),
    }
}

fn test_result(k: usize) -> TestResult {
    let (s3, s1) = FAILURE_MPA[k];
    TestResult {
        source: SOURCES[k].to_string(),
        confining_pressure_pa: s3 * MPA,
        peak: Peak {
            deviator_stress_pa: (s1 - s3) * MPA,
            sigma1_pa: s1 * MPA,
            axial_strain: 0.01,
            index: 40,
            at_record_end: false,
            noise_pa: 0.0,
            smoothed_deviator_pa: (s1 - s3) * MPA,
        },
        residual: Residual {
            deviator_stress_pa: None,
            window: None,
            reason: Some("not reached".to_string()),
        },
        youngs_modulus: vec![],
        poisson_ratio: vec![],
        unloading_moduli: vec![],
        crack_damage_pa: None,
        // The second test has no post-peak data: its stress-drop index is missing.
        brittleness: vec![
            index(
                "stress_drop_bishop",
                (k != 1).then_some(0.2 + 0.1 * k as f64),
            ),
            index("rickman", Some(40.0 + 5.0 * k as f64)),
        ],
        corrections: vec![],
        channels: vec![],
        warnings: vec![],
    }
}

fn analysis() -> Analysis {
    let points: Vec<FailurePoint> = (0..3)
        .map(|k| FailurePoint {
            source: SOURCES[k].to_string(),
            sigma3_pa: FAILURE_MPA[k].0 * MPA,
            sigma1_pa: FAILURE_MPA[k].1 * MPA,
        })
        .collect();
    Analysis {
        tests: (0..3).map(test_result).collect(),
        envelope: fit_envelope(&points),
        units: "SI".to_string(),
    }
}

/// Valid SVG document, every expected text present, each test named exactly `per_test` times.
fn assert_figure(svg: &str, texts: &[&str], per_test: usize) {
    assert!(svg.starts_with("<svg"), "{}", &svg[..80.min(svg.len())]);
    assert!(svg.trim_end().ends_with("</svg>"));
    for text in texts {
        assert!(svg.contains(text), "missing `{text}`");
    }
    for source in SOURCES {
        assert_eq!(
            svg.matches(source).count(),
            per_test,
            "legend entries of {source}"
        );
    }
}

#[test]
fn stress_strain_figure_has_unit_labels_and_one_legend_entry_per_test() {
    let svg = stress_strain_svg(&curves(), StressUnits::Mpa).unwrap();
    assert_figure(
        &svg,
        &[
            "Deviator stress q (MPa)",
            "Strain (%)",
            "radial strain (dashed)",
        ],
        1,
    );
    let psi = stress_strain_svg(&curves(), StressUnits::Psi).unwrap();
    assert!(psi.contains("Deviator stress q (psi)") && !psi.contains("(MPa)"));
}

#[test]
fn stress_strain_figure_plots_percent_strain_and_display_unit_stress() {
    let chart = stress_strain_chart(&curves(), StressUnits::Psi).unwrap();
    // The last sample of test A: 1 % axial strain at q = 77 MPa = 77e6 / 6894.757... psi.
    let last = *chart.series[0].points.last().unwrap();
    assert!((last.0 - 1.0).abs() < 1e-12);
    assert!((last.1 - 77e6 / triax::units::PSI).abs() < 1e-6);
    // Radial strain -0.3 % plotted left of zero.
    assert!((chart.series[1].points.last().unwrap().0 + 0.3).abs() < 1e-12);
}

#[test]
fn envelope_figure_has_fit_band_and_points() {
    let svg = envelope_svg(&analysis(), StressUnits::Mpa).unwrap();
    assert_figure(
        &svg,
        &[
            "Confining stress σ3 (MPa)",
            "Axial stress at failure σ1 (MPa)",
            "Mohr-Coulomb fit",
            "95 % confidence band",
        ],
        1,
    );
    let psi = envelope_svg(&analysis(), StressUnits::Psi).unwrap();
    assert!(psi.contains("Confining stress σ3 (psi)") && !psi.contains("(MPa)"));
}

#[test]
fn fit_label_states_the_closed_form_parameters() {
    // Points exactly on sigma1 = 4 sigma3 + 60 MPa: n = 4, UCS = 60 MPa,
    // sin(phi) = (n-1)/(n+1) = 3/5, phi = 36.87 deg.
    let fit = LinearFit::fit(&[5e6, 10e6, 20e6], &[80e6, 100e6, 140e6]).unwrap();
    let label = fit_label(&fit, StressUnits::Mpa);
    // Four significant figures, trailing zeros dropped (units::sig4).
    for part in ["n = 4,", "UCS = 60 MPa", "φ = 36.9°", "R² = 1.000"] {
        assert!(label.contains(part), "{label} lacks {part}");
    }
    // 60 MPa = 8702 psi (60e6 / 6894.757).
    assert!(fit_label(&fit, StressUnits::Psi).contains("UCS = 8702 psi"));
}

#[test]
fn confidence_band_encloses_the_fit_and_narrows_toward_the_mean_sigma3() {
    let analysis = analysis();
    let fit = envelope_fit(&analysis.envelope.points).unwrap();
    let band = confidence_band(&fit, 0.0, 20e6, 201);
    assert_eq!(band.len(), 201);
    // Mean sigma3 = 35/3 MPa; the narrowest sample must be the one nearest to it.
    let x_mean = 35e6 / 3.0;
    let widths: Vec<f64> = band.iter().map(|s| s.high_pa - s.low_pa).collect();
    let narrowest = (0..band.len())
        .min_by(|&a, &b| widths[a].total_cmp(&widths[b]))
        .unwrap();
    let nearest = (0..band.len())
        .min_by(|&a, &b| {
            (band[a].sigma3_pa - x_mean)
                .abs()
                .total_cmp(&(band[b].sigma3_pa - x_mean).abs())
        })
        .unwrap();
    assert_eq!(narrowest, nearest);
    for (i, s) in band.iter().enumerate() {
        assert!(s.low_pa < s.fit_pa && s.fit_pa < s.high_pa, "sample {i}");
        // Closed form: half width t(0.975, n-2) s sqrt(1/n + (x - mean)^2 / Sxx); Sxx =
        // 350/3 MPa^2 for sigma3 = 5, 10, 20 MPa. Relative 1e-9 covers rounding only.
        let sxx = 350e12 / 3.0;
        let half = student_t_975(1).unwrap()
            * fit.residual_sd
            * (1.0 / 3.0 + (s.sigma3_pa - x_mean).powi(2) / sxx).sqrt();
        assert!(
            ((s.high_pa - s.fit_pa) - half).abs() <= 1e-9 * half,
            "sample {i}"
        );
        // Widening away from the mean on both sides.
        if i > 0 && s.sigma3_pa > x_mean && band[i - 1].sigma3_pa > x_mean {
            assert!(widths[i] > widths[i - 1]);
        }
    }
    // The chart draws the same numbers, in MPa, and its band brackets its fit line.
    let chart = envelope_chart(&analysis, StressUnits::Mpa).unwrap();
    let drawn = chart.band.unwrap();
    let line = &chart.series[0];
    assert_eq!(line.mark, Mark::Line);
    for &(x, low, high) in &drawn.points {
        let y = fit.predict(x * 1e6) / 1e6;
        assert!(low < y && y < high);
    }
    assert!((line.points[0].1 - fit.intercept / 1e6).abs() < 1e-9);
}

#[test]
fn mohr_figure_has_circles_envelope_and_labels() {
    let svg = mohr_svg(&analysis(), StressUnits::Mpa).unwrap();
    assert_figure(
        &svg,
        &[
            "Normal stress σ (MPa)",
            "Shear stress τ (MPa)",
            "Mohr-Coulomb envelope",
        ],
        1,
    );
    assert!(
        mohr_svg(&analysis(), StressUnits::Psi)
            .unwrap()
            .contains("Shear stress τ (psi)")
    );
}

#[test]
fn mohr_circles_and_envelope_follow_the_closed_forms() {
    // Every point of the circle through 20 and 142 lies at distance 61 from the centre 81.
    let circle = mohr_half_circle(20.0, 142.0, 121);
    assert_eq!(circle.first(), Some(&(142.0, 0.0)));
    assert!(
        (circle.last().unwrap().0 - 20.0).abs() < 1e-12 && circle.last().unwrap().1.abs() < 1e-12
    );
    for &(sigma, tau) in &circle {
        assert!(tau >= 0.0 && ((sigma - 81.0).hypot(tau) - 61.0).abs() < 1e-12);
    }
    let analysis = analysis();
    let mc = analysis.envelope.mohr_coulomb.as_ref().unwrap();
    let chart = mohr_chart(&analysis, StressUnits::Mpa).unwrap();
    assert!(chart.equal_aspect);
    let envelope = chart.series.last().unwrap();
    let [(s0, t0), (s1, t1)] = [envelope.points[0], envelope.points[1]];
    assert_eq!(s0, 0.0);
    assert!((t0 - mc.cohesion_pa / 1e6).abs() < 1e-9);
    let slope = (t1 - t0) / (s1 - s0);
    assert!((slope - mc.friction_angle_deg.to_radians().tan()).abs() < 1e-9);
}

#[test]
fn brittleness_figure_names_each_test_and_shows_missing_values_as_missing() {
    let svg = brittleness_svg(&analysis()).unwrap();
    assert_figure(
        &svg,
        &[
            "Bishop stress drop (qp − qr)/qp",
            "Stress drop (-)",
            "Rickman index (%)",
        ],
        1,
    );
    for k in 1..=3 {
        assert!(svg.contains(&format!("#{k} {}", SOURCES[k - 1])));
    }
    let panels = brittleness_panels(&analysis()).unwrap();
    assert_eq!(panels.len(), 2);
    // Test #2 lacks the stress-drop index: no bar (not a zero bar) and one "n/a" note.
    let bishop = &panels[0];
    assert!(bishop.series[1].points.is_empty());
    assert_eq!(bishop.series[0].points, vec![(0.0, 0.2)]);
    assert_eq!(bishop.notes.len(), 1);
    assert_eq!(bishop.notes[0].text, "n/a");
    assert!(panels[1].notes.is_empty());
}

#[test]
fn each_test_keeps_its_colour_in_every_figure() {
    let analysis = analysis();
    let colour_of = |chart: &Chart, name: &str| {
        chart
            .series
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.color)
            .unwrap()
    };
    let strain = stress_strain_chart(&curves(), StressUnits::Mpa).unwrap();
    let envelope = envelope_chart(&analysis, StressUnits::Mpa).unwrap();
    let mohr = mohr_chart(&analysis, StressUnits::Mpa).unwrap();
    let bars = &brittleness_panels(&analysis).unwrap()[1];
    for source in SOURCES {
        let colour = colour_of(&strain, source);
        assert_eq!(colour_of(&envelope, source), colour);
        assert_eq!(colour_of(&mohr, source), colour);
        assert_eq!(colour_of(bars, source), colour);
    }
    assert_ne!(
        colour_of(&strain, SOURCES[0]),
        colour_of(&strain, SOURCES[1])
    );
}

#[test]
fn figures_are_byte_identical_when_rendered_twice() {
    let (curves, analysis) = (curves(), analysis());
    let render = || {
        [
            stress_strain_svg(&curves, StressUnits::Psi).unwrap(),
            envelope_svg(&analysis, StressUnits::Psi).unwrap(),
            mohr_svg(&analysis, StressUnits::Psi).unwrap(),
            brittleness_svg(&analysis).unwrap(),
        ]
    };
    assert_eq!(render(), render());
}

#[test]
fn empty_input_gives_errors_not_panics() {
    let mut empty = analysis();
    empty.tests.clear();
    empty.envelope.points.clear();
    assert!(stress_strain_svg(&[], StressUnits::Mpa).is_err());
    assert!(envelope_svg(&empty, StressUnits::Mpa).is_err());
    assert!(mohr_svg(&empty, StressUnits::Mpa).is_err());
    assert!(brittleness_svg(&empty).is_err());
    let mut no_indices = analysis();
    no_indices
        .tests
        .iter_mut()
        .for_each(|t| t.brittleness.clear());
    let err = brittleness_svg(&no_indices).unwrap_err();
    assert!(err.to_string().contains("brittleness"), "{err}");
    assert!(series_chart(&Chart::default()).is_err());
}

#[test]
fn non_finite_values_give_errors_naming_the_series() {
    let mut bad = curves();
    bad[1].deviator_stress_pa[7] = f64::NAN;
    let err = stress_strain_svg(&bad, StressUnits::Mpa).unwrap_err();
    assert!(
        err.to_string().contains(SOURCES[1]) && err.to_string().contains("point 7"),
        "{err}"
    );

    let mut bad = analysis();
    bad.envelope.points[0].sigma1_pa = f64::INFINITY;
    assert!(envelope_svg(&bad, StressUnits::Mpa).is_err());

    let mut bad = analysis();
    bad.tests[2].peak.sigma1_pa = f64::NAN;
    assert!(mohr_svg(&bad, StressUnits::Mpa).is_err());

    let mut bad = analysis();
    bad.tests[0].brittleness[1].value = Some(f64::NAN);
    assert!(brittleness_svg(&bad).is_err());

    let chart = Chart {
        series: vec![Series::new(
            "probe",
            triax::report::palette::FIT_COLOR,
            Mark::Line,
            vec![(f64::NAN, 1.0)],
        )],
        ..Chart::default()
    };
    assert!(
        series_chart(&chart)
            .unwrap_err()
            .to_string()
            .contains("probe")
    );
}

#[test]
fn mismatched_curve_lengths_are_an_error_not_silently_truncated() {
    let mut bad = curves();
    bad[0].radial_strain.as_mut().unwrap().pop();
    let err = stress_strain_svg(&bad, StressUnits::Mpa).unwrap_err();
    assert!(err.to_string().contains("radial-strain"), "{err}");
}

#[test]
fn write_report_writes_the_files_it_returns() {
    let dir = std::env::temp_dir().join(format!("triax-report-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let analysis = analysis();
    let paths = write_report(&dir.join("nested"), &curves(), &analysis, StressUnits::Mpa).unwrap();
    let names: Vec<String> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    let expected: Vec<&str> = FIGURE_FILES
        .iter()
        .copied()
        .chain([SUMMARY_FILE, TABLE_FILE, HTML_FILE])
        .collect();
    assert_eq!(names, expected);
    // The HTML page holds every figure inline and the per-test table; the CSV one row a test.
    let html = std::fs::read_to_string(&paths[6]).unwrap();
    assert_eq!(html.matches("<svg").count(), 4);
    assert!(html.contains("<th>sigma1 peak (MPa)</th>"), "{html}");
    let csv = std::fs::read_to_string(&paths[5]).unwrap();
    assert_eq!(csv.lines().count(), 1 + analysis.tests.len(), "{csv}");
    for path in &paths[..4] {
        let text = std::fs::read_to_string(path).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{path:?}"
        );
    }
    let summary: Analysis =
        serde_json::from_str(&std::fs::read_to_string(&paths[4]).unwrap()).unwrap();
    assert_eq!(summary, analysis);
    std::fs::remove_dir_all(&dir).unwrap();
}
