//! `triax analyze`: import load-frame records, derive properties and envelopes, print or report.

use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use triax::analysis::analyze;
use triax::analysis::profile::{AnalysisFile, AnalysisProfile};
use triax::analysis::reduce::{AreaCorrection, StrainMeasure};
use triax::analysis::result::{Analysis, Envelope, ModulusMethod};
use triax::labdata::{ImportOptions, import_path};
use triax::record::Record;
use triax::units::{
    Dimension, QuantityValue, StressUnits, parse_quantity, require_non_negative, require_positive,
};

/// Import load-frame records (files or folders) and derive peak, moduli, Poisson's ratio,
/// brittleness and failure envelopes.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// Record files (CSV, TSV, whitespace text) or folders of them.
    #[arg(required = true, value_name = "FILE_OR_DIR")]
    inputs: Vec<PathBuf>,
    /// Column-to-channel overrides, `SOURCE=channel,...` (SOURCE: header name or 0-based index),
    /// e.g. `--map 'Load=axial_force,2=axial_displacement'`.
    #[arg(long, value_name = "MAP")]
    map: Option<String>,
    /// Column unit overrides, `SOURCE=unit,...`, e.g. `--unit 'Load=kN,Disp=mm'`.
    #[arg(long, value_name = "UNITS")]
    unit: Option<String>,
    /// Specimen diameter where the file lacks it, with its unit (e.g. `1in`, `25.4 mm`).
    #[arg(long, value_name = "LENGTH")]
    diameter: Option<String>,
    /// Specimen height where the file lacks it, with its unit (e.g. `2in`).
    #[arg(long, value_name = "LENGTH")]
    height: Option<String>,
    /// Confining pressure where the file lacks it, with its unit (e.g. `300psi`).
    #[arg(long, value_name = "PRESSURE")]
    confining: Option<String>,
    /// Strain measure.
    #[arg(long, value_enum, default_value_t = StrainMeasure::Engineering)]
    strain: StrainMeasure,
    /// Cross-section area correction.
    #[arg(long, value_enum, default_value_t = AreaCorrection::None)]
    area: AreaCorrection,
    /// Membrane correction: `none`, `seed-eq15`, or the ASTM D4767 form with the membrane's
    /// modulus and optionally its thickness, `astm:<modulus>[:<thickness>]` (e.g.
    /// `astm:1.4MPa:0.3mm`; without a thickness, the file's metadata gives it).
    #[arg(long, default_value = "none", value_name = "CORRECTION")]
    membrane: String,
    /// Take the zero of strain and deviator at this sample of the analysed stage (0-based)
    /// instead of the auto-detected start of deviatoric loading.
    #[arg(long, value_name = "SAMPLE")]
    zero_at: Option<usize>,
    /// No zero offset at all: strains and deviator as recorded (not with --zero-at).
    #[arg(long, conflicts_with = "zero_at")]
    no_zero: bool,
    /// Subtract the deviator before loading as well (a known tare). By default it is kept
    /// (a seating load the specimen carried) unless it is negative (a load-cell offset).
    #[arg(long, conflicts_with = "no_zero")]
    zero_stress: bool,
    /// Stage to analyse (value of the stage channel); default: the stage with the largest
    /// deviator rise.
    #[arg(long)]
    stage: Option<i64>,
    /// User window for the `window` modulus method, as fractions of peak `LOW:HIGH` (e.g. `0.3:0.6`).
    #[arg(long, value_name = "LOW:HIGH")]
    window: Option<String>,
    /// Tensile strength, for the Hucka-Das B1/B2 brittleness indices (e.g. `600psi`).
    #[arg(long, value_name = "PRESSURE")]
    tensile_strength: Option<String>,
    /// Stress unit of the printed table (JSON is always SI).
    #[arg(long, value_enum, default_value_t = StressUnits::Mpa)]
    units: StressUnits,
    /// Print one JSON document (SI units) instead of the table.
    #[arg(long)]
    json: bool,
    /// Write SVG figures and summary.json into this folder.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
}

impl AnalyzeArgs {
    fn import_options(&self) -> Result<ImportOptions> {
        let length = |name: &str, v: &Option<String>| {
            v.as_deref()
                .map(|t| require_positive(name, parse_quantity(name, t, Dimension::Length)?))
                .transpose()
        };
        Ok(ImportOptions {
            map: self
                .map
                .as_deref()
                .map(ImportOptions::parse_map)
                .transpose()?
                .unwrap_or_default(),
            units: self
                .unit
                .as_deref()
                .map(ImportOptions::parse_units)
                .transpose()?
                .unwrap_or_default(),
            diameter_m: length("--diameter", &self.diameter)?,
            height_m: length("--height", &self.height)?,
            confining_pa: self
                .confining
                .as_deref()
                .map(|t| {
                    let p = parse_quantity("--confining", t, Dimension::Pressure)?;
                    require_non_negative("--confining", p)
                })
                .transpose()?,
        })
    }

    /// The analysis profile of the flags: the same keys and grammar as a calibration
    /// config's `[analysis]` table.
    fn profile(&self) -> Result<AnalysisProfile> {
        let file = AnalysisFile {
            strain: self.strain,
            area: self.area,
            membrane: Some(self.membrane.clone()),
            zero_at: self.zero_at,
            no_zero: self.no_zero,
            zero_stress: self.zero_stress,
            stage: self.stage,
            window: self.window.clone(),
            tensile_strength: self.tensile_strength.clone().map(QuantityValue::Text),
        };
        Ok(file.resolve(&|key| format!("--{}", key.replace('_', "-")))?)
    }
}

/// Runs `triax analyze`.
pub fn run(args: AnalyzeArgs) -> Result<()> {
    let import = args.import_options()?;
    let mut records = Vec::new();
    for input in &args.inputs {
        records.extend(import_path(input, &import)?);
    }
    let (curves, analysis) = analyze(&records, &args.profile()?)?;
    if let Some(dir) = &args.report {
        let written = triax::report::write_report(dir, &curves, &analysis, args.units)
            .with_context(|| format!("writing the report into {}", dir.display()))?;
        for path in written {
            eprintln!("wrote {}", path.display());
        }
    }
    for record in &records {
        eprint!("{}", import_report(record));
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&analysis)?);
    } else {
        print!("{}", table(&analysis, args.units));
    }
    Ok(())
}

/// What the importer did with one file, for standard error: which column became which channel
/// (unit, reason), the conventions applied and the import warnings.
fn import_report(record: &Record) -> String {
    let mut out = String::new();
    for note in &record.provenance {
        out += &format!(
            "{}: column `{}` -> {} [{}] ({})\n",
            record.source, note.column, note.channel, note.unit, note.reason
        );
    }
    for convention in &record.conventions {
        out += &format!("{}: convention: {convention}\n", record.source);
    }
    for warning in &record.warnings {
        out += &format!("{}: warning: {warning}\n", record.source);
    }
    out
}

/// The human-readable table of `triax analyze`.
pub fn table(analysis: &Analysis, units: StressUnits) -> String {
    let u = units.unit();
    let s = |pa: f64| format!("{:.1}", u.from_si(pa));
    let e_unit = match units {
        StressUnits::Psi => triax::units::Unit::parse("ksi").expect("ksi is a known unit"),
        StressUnits::Mpa => triax::units::Unit::parse("GPa").expect("GPa is a known unit"),
    };
    let mut out = String::new();
    if !analysis.tests.is_empty() {
        out += &format!(
            "{:<40} {:>10} {:>10} {:>10} {:>9} {:>10} {:>7} {:>10}\n",
            "test",
            format!("s3 ({u})"),
            format!("q ({u})"),
            format!("s1 ({u})"),
            "e_peak %",
            format!("E ({e_unit})"),
            "nu",
            format!("resid ({u})"),
        );
    }
    for t in &analysis.tests {
        let e = t
            .youngs_modulus
            .iter()
            .find(|m| m.method == ModulusMethod::LinearAuto)
            .map_or("-".into(), |m| {
                let e = e_unit.from_si(m.value_pa);
                if e < 100.0 {
                    format!("{e:.2}")
                } else {
                    format!("{e:.0}")
                }
            });
        let nu = t
            .poisson_ratio
            .iter()
            .find(|p| p.method == ModulusMethod::LinearAuto)
            .map_or("-".into(), |p| format!("{:.3}", p.value));
        let residual = t.residual.deviator_stress_pa.map_or("-".into(), s);
        out += &format!(
            "{:<40} {:>10} {:>10} {:>10} {:>9.3} {:>10} {:>7} {:>10}\n",
            t.source,
            s(t.confining_pressure_pa),
            s(t.peak.deviator_stress_pa),
            s(t.peak.sigma1_pa),
            100.0 * t.peak.axial_strain,
            e,
            nu,
            residual
        );
        for w in &t.warnings {
            out += &format!("  warning: {w}\n");
        }
    }
    out += &envelope_table(&analysis.envelope, units);
    out
}

/// The envelope lines of the table: Mohr-Coulomb (with its intervals and alternatives),
/// Hoek-Brown, and the fit warnings.
fn envelope_table(env: &Envelope, units: StressUnits) -> String {
    let u = units.unit();
    let s = |pa: f64| format!("{:.1}", u.from_si(pa));
    let mut out = String::new();
    if let Some(mc) = &env.mohr_coulomb {
        out += &format!(
            "\nMohr-Coulomb ({}): UCS {} {u}, n {:.3}, f {:.3}, phi {:.1} deg, c {} {u}, r2 {:.4}\n",
            mc.method,
            s(mc.ucs_pa),
            mc.n,
            mc.friction_coefficient,
            mc.friction_angle_deg,
            s(mc.cohesion_pa),
            mc.r2
        );
        if let (Some(ucs), Some(n)) = (mc.ucs_ci95_pa, mc.n_ci95) {
            out += &format!(
                "  95 % intervals: UCS [{}, {}] {u}, n [{:.3}, {:.3}]\n",
                s(ucs[0]),
                s(ucs[1]),
                n[0],
                n[1]
            );
        }
    }
    for mc in &env.mohr_coulomb_alternatives {
        out += &format!(
            "Mohr-Coulomb ({}): UCS {} {u}, f {:.3}, phi {:.1} deg\n",
            mc.method,
            s(mc.ucs_pa),
            mc.friction_coefficient,
            mc.friction_angle_deg
        );
    }
    for hb in env.hoek_brown.iter().chain(&env.hoek_brown_alternatives) {
        match (hb.sigma_ci_pa, hb.mi) {
            (Some(sci), Some(mi)) => {
                out += &format!(
                    "Hoek-Brown ({}): sigma_ci {} {u}, mi {:.2}\n",
                    hb.method,
                    s(sci),
                    mi
                )
            }
            _ => out += &format!("Hoek-Brown ({}): no values\n", hb.method),
        }
        for w in &hb.warnings {
            out += &format!("  warning: {w}\n");
        }
    }
    for w in &env.warnings {
        out += &format!("warning: {w}\n");
    }
    out
}
