//! `triax fit`: failure envelopes from a table of peaks.

use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use triax::analysis::envelope::fit_envelope;
use triax::analysis::result::Analysis;
use triax::labdata::read_failure_table;
use triax::units::{Dimension, StressUnits, Unit};

/// Fit Mohr-Coulomb and Hoek-Brown envelopes to a table of (sigma3, sigma1) or
/// (confining, peak deviator) pairs, with units in the header (e.g. `sigma3 (MPa),sigma1 (MPa)`
/// or `Pc (psi),q_peak (psi)`); a pore-pressure column gives effective stresses, a sample-id
/// column (`id`, `sample`, `specimen`, `test`, `name`) names the points.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// The table of peaks (CSV, TSV or whitespace text).
    #[arg(value_name = "PEAKS")]
    peaks: PathBuf,
    /// Pressure unit of stress columns whose header names none (e.g. `psi`, `MPa`).
    #[arg(long, value_name = "UNIT")]
    unit: Option<String>,
    /// Stress unit of the printed table (JSON is always SI).
    #[arg(long, value_enum, ignore_case = true, default_value_t = StressUnits::Mpa)]
    units: StressUnits,
    /// Print the envelope as one JSON document (SI units).
    #[arg(long)]
    json: bool,
    /// Write the envelope figure, summary.json, tests.csv and report.html into this folder.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
}

/// Runs `triax fit`.
pub fn run(args: FitArgs) -> Result<()> {
    let unit = args
        .unit
        .as_deref()
        .map(|u| Unit::parse_as(u, Dimension::Pressure))
        .transpose()
        .context("parameter `--unit`")?;
    let points = read_failure_table(&args.peaks, unit)?;
    let u = args.units.unit();
    eprintln!("{}: {} points", args.peaks.display(), points.len());
    for p in &points {
        eprintln!(
            "  {}: sigma3 {}, sigma1 {}",
            p.source,
            u.show(p.sigma3_pa),
            u.show(p.sigma1_pa)
        );
    }
    let analysis = Analysis {
        tests: Vec::new(),
        envelope: fit_envelope(&points),
        units: "SI".into(),
    };
    if let Some(dir) = &args.report {
        let written = triax::report::write_report(dir, &[], &analysis, args.units)
            .with_context(|| format!("writing the report into {}", dir.display()))?;
        for path in written {
            eprintln!("wrote {}", path.display());
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&analysis)?);
    } else {
        print!("{}", super::analyze::table(&analysis, args.units));
    }
    Ok(())
}
