//! `triax fit`: failure envelopes from a table of peaks.

use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use triax::analysis::envelope::fit_envelope;
use triax::analysis::result::Analysis;
use triax::labdata::read_failure_table;
use triax::units::StressUnits;

/// Fit Mohr-Coulomb and Hoek-Brown envelopes to a table of (sigma3, sigma1) or
/// (confining, peak deviator) pairs, with units in the header (e.g. `sigma3 (MPa),sigma1 (MPa)`
/// or `Pc (psi),q_peak (psi)`); a pore-pressure column gives effective stresses.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// The table of peaks (CSV, TSV or whitespace text).
    #[arg(value_name = "PEAKS")]
    peaks: PathBuf,
    /// Stress unit of the printed table (JSON is always SI).
    #[arg(long, value_enum, default_value_t = StressUnits::Mpa)]
    units: StressUnits,
    /// Print the envelope as one JSON document (SI units).
    #[arg(long)]
    json: bool,
}

/// Runs `triax fit`.
pub fn run(args: FitArgs) -> Result<()> {
    let points = read_failure_table(&args.peaks)?;
    let analysis = Analysis {
        tests: Vec::new(),
        envelope: fit_envelope(&points),
        units: "SI".into(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&analysis)?);
    } else {
        print!("{}", super::analyze::table(&analysis, args.units));
    }
    Ok(())
}
