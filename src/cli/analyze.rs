//! `triax analyze`: import load-frame records, derive properties and envelopes, print or report.

use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use triax::analysis::analyze;
use triax::analysis::profile::{AnalysisFile, AnalysisProfile};
use triax::analysis::reduce::{AreaCorrection, StrainMeasure};
use triax::analysis::result::Analysis;
use triax::labdata::{ImportOptions, import_path};
use triax::record::Record;
use triax::report::tables;
use triax::units::{
    Dimension, QuantityValue, StressUnits, parse_non_negative, parse_positive, restate_pressures,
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
    #[arg(long, value_enum, ignore_case = true, default_value_t = StrainMeasure::Engineering)]
    strain: StrainMeasure,
    /// Cross-section area correction.
    #[arg(long, value_enum, ignore_case = true, default_value_t = AreaCorrection::None)]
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
    #[arg(long, value_enum, ignore_case = true, default_value_t = StressUnits::Mpa)]
    units: StressUnits,
    /// Print one JSON document (SI units) instead of the table.
    #[arg(long)]
    json: bool,
    /// Write SVG figures and summary.json into this folder.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Standard error: the importer's warnings only (no per-file summary line).
    #[arg(long, short, conflicts_with = "verbose")]
    quiet: bool,
    /// Standard error: every column's channel, unit and reason, and every convention applied.
    #[arg(long, short)]
    verbose: bool,
}

impl AnalyzeArgs {
    fn import_options(&self) -> Result<ImportOptions> {
        let length = |name: &str, v: &Option<String>| {
            v.as_deref()
                .map(|t| parse_positive(name, t, Dimension::Length))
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
                .map(|t| parse_non_negative("--confining", t, Dimension::Pressure))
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
        let imported = import_path(input, &import)?;
        for why in &imported.skipped {
            eprintln!("warning: skipped {why}");
        }
        records.extend(imported.records);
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
        eprint!(
            "{}",
            restate_pressures(&import_report(record, args.verbosity()), args.units.unit())
        );
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&analysis)?);
    } else {
        print!("{}", table(&analysis, args.units));
    }
    Ok(())
}

/// How much of the importer's report goes to standard error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verbosity {
    Quiet,
    Normal,
    Verbose,
}

impl AnalyzeArgs {
    fn verbosity(&self) -> Verbosity {
        match (self.quiet, self.verbose) {
            (true, _) => Verbosity::Quiet,
            (_, true) => Verbosity::Verbose,
            _ => Verbosity::Normal,
        }
    }
}

/// What the importer did with one file, for standard error: one line of channels and units
/// (verbose: each column's channel, unit and reason, and the conventions applied), then the
/// import warnings.
fn import_report(record: &Record, verbosity: Verbosity) -> String {
    let mut out = String::new();
    match verbosity {
        Verbosity::Quiet => {}
        Verbosity::Normal => {
            let channels: Vec<String> = record
                .provenance
                .iter()
                .map(|n| match (n.column.as_str(), n.unit.as_str()) {
                    ("derived", _) => format!("{} (derived)", n.channel),
                    (column, "") => format!("{} `{column}`", n.channel),
                    (column, unit) => format!("{} `{column}` [{unit}]", n.channel),
                })
                .collect();
            out += &format!(
                "{}: {} rows; {} (--verbose for why)\n",
                record.source,
                record.len(),
                channels.join(", ")
            );
        }
        Verbosity::Verbose => {
            for note in &record.provenance {
                out += &format!(
                    "{}: column `{}` -> {} [{}] ({})\n",
                    record.source, note.column, note.channel, note.unit, note.reason
                );
            }
            for convention in &record.conventions {
                out += &format!("{}: convention: {convention}\n", record.source);
            }
        }
    }
    for warning in &record.warnings {
        out += &format!("{}: warning: {warning}\n", record.source);
    }
    out
}

/// The human-readable table of `triax analyze`: the per-test table, what its E and nu are,
/// and the envelopes.
pub fn table(analysis: &Analysis, units: StressUnits) -> String {
    let mut out = String::new();
    if !analysis.tests.is_empty() {
        out += &tables::test_table(analysis, units).text();
        for t in &analysis.tests {
            for w in &t.warnings {
                let w = restate_pressures(w, units.unit());
                out += &format!("warning ({}): {w}\n", t.source);
            }
        }
        out += tables::MODULUS_NOTE;
        out += "\n\n";
    }
    for line in tables::envelope_lines(&analysis.envelope, units) {
        out += &line;
        out.push('\n');
    }
    out
}
