//! The study's tables, written with polars as CSV and Parquet: `results` (one row per run)
//! and `points` (mean, standard deviation, standard error and count per point).

use super::plan::Plan;
use super::result::{Measured, RunOutcome, RunResult};
use super::trend::PointStats;
use crate::analysis::stats::Stat;
use crate::atomic::write_atomically;
use crate::error::{Error, Result};
#[cfg(feature = "parquet")]
use polars::prelude::ParquetWriter;
use polars::prelude::{Column, CsvWriter, DataFrame, SerWriter};
use std::path::Path;

/// Writes `results.csv`, `points.csv` and (with the `parquet` feature) `results.parquet`
/// and `points.parquet` into `out`.
pub fn write_tables(
    out: &Path,
    plan: &Plan,
    results: &[RunResult],
    stats: &[PointStats],
) -> Result<()> {
    write_frame(out, "results", results_frame(plan, results)?)?;
    write_frame(out, "points", points_frame(plan, stats)?)
}

fn table_error(name: &str, e: impl std::fmt::Display) -> Error {
    Error::analysis(format!("table `{name}`"), e.to_string())
}

/// The axis columns of rows at `points`: the level label, and the value for numeric axes.
fn axis_columns(plan: &Plan, points: &[usize]) -> Vec<Column> {
    let mut columns = Vec::new();
    for (a, axis) in plan.axes.iter().enumerate() {
        let level = |&p: &usize| plan.points[p].levels[a];
        let labels: Vec<String> = points
            .iter()
            .map(|p| axis.labels[level(p)].clone())
            .collect();
        columns.push(Column::new(axis.name.as_str().into(), labels));
        if axis.numeric {
            let name = match axis.unit.as_str() {
                "" => format!("{}_value", axis.name),
                unit => format!("{}_{unit}", axis.name),
            };
            let x: Vec<f64> = points.iter().map(|p| axis.x[level(p)]).collect();
            columns.push(Column::new(name.into(), x));
        }
    }
    columns
}

fn results_frame(plan: &Plan, results: &[RunResult]) -> Result<DataFrame> {
    let measured: Vec<Option<&Measured>> = results
        .iter()
        .map(|r| match &r.outcome {
            RunOutcome::Ok(m) => Some(m.as_ref()),
            RunOutcome::Failed { .. } => None,
        })
        .collect();
    let f = |name: &str, get: fn(&Measured) -> Option<f64>| {
        let v: Vec<Option<f64>> = measured.iter().map(|m| m.and_then(get)).collect();
        Column::new(name.into(), v)
    };
    let u = |name: &str, get: fn(&Measured) -> u64| {
        let v: Vec<Option<u64>> = measured.iter().map(|m| m.map(get)).collect();
        Column::new(name.into(), v)
    };
    let points: Vec<usize> = results.iter().map(|r| r.point).collect();
    let mut columns = vec![
        Column::new("run".into(), ids(results.iter().map(|r| r.run))),
        Column::new("point".into(), ids(points.iter().copied())),
        Column::new(
            "seed".into(),
            results.iter().map(|r| r.seed).collect::<Vec<u64>>(),
        ),
    ];
    columns.extend(axis_columns(plan, &points));
    let status: Vec<&str> = measured
        .iter()
        .map(|m| if m.is_some() { "ok" } else { "failed" })
        .collect();
    columns.push(Column::new("status".into(), status));
    columns.extend([
        f("peak_deviator_Pa", |m| Some(m.peak_deviator_pa)),
        f("peak_sigma1_Pa", |m| Some(m.peak_sigma1_pa)),
        f("axial_strain_at_peak", |m| Some(m.axial_strain_at_peak)),
        f("youngs_modulus_Pa", |m| m.youngs_modulus_pa),
        f("poisson_ratio", |m| m.poisson_ratio),
        u("peak_at_record_end", |m| u64::from(m.peak_at_record_end)),
        u("cracks_tensile", |m| m.cracks_tensile as u64),
        u("cracks_shear", |m| m.cracks_shear as u64),
        u("particles", |m| m.particles as u64),
        f("porosity", |m| Some(m.porosity)),
        f("coordination_number", |m| Some(m.coordination_number)),
        f("bonds_per_ball", |m| Some(m.bonds_per_ball)),
        u("steps", |m| m.steps),
        f("wall_time_s", |m| Some(m.wall_time_s)),
        f("genesis_wall_time_s", |m| Some(m.genesis_wall_time_s)),
    ]);
    let errors: Vec<Option<String>> = results
        .iter()
        .map(|r| match &r.outcome {
            RunOutcome::Failed { error } => Some(error.clone()),
            RunOutcome::Ok(_) => None,
        })
        .collect();
    columns.push(Column::new("error".into(), errors));
    DataFrame::new(results.len(), columns).map_err(|e| table_error("results", e))
}

fn ids(values: impl Iterator<Item = usize>) -> Vec<u64> {
    values.map(|v| v as u64).collect()
}

/// Picks one statistic of a point.
type StatOf = fn(&PointStats) -> Option<Stat>;

fn points_frame(plan: &Plan, stats: &[PointStats]) -> Result<DataFrame> {
    let points: Vec<usize> = stats.iter().map(|s| s.point).collect();
    let mut columns = vec![Column::new("point".into(), ids(points.iter().copied()))];
    columns.extend(axis_columns(plan, &points));
    columns.push(Column::new(
        "runs_ok".into(),
        ids(stats.iter().map(|s| s.ok)),
    ));
    columns.push(Column::new(
        "runs_failed".into(),
        ids(stats.iter().map(|s| s.failed)),
    ));
    let quantities: [(&str, StatOf); 5] = [
        ("peak_deviator_Pa", |s| s.peak_deviator_pa),
        ("axial_strain_at_peak", |s| s.axial_strain_at_peak),
        ("youngs_modulus_Pa", |s| s.youngs_modulus_pa),
        ("poisson_ratio", |s| s.poisson_ratio),
        ("wall_time_s", |s| s.wall_time_s),
    ];
    for (name, get) in quantities {
        let of = |part: fn(&Stat) -> Option<f64>| -> Vec<Option<f64>> {
            stats
                .iter()
                .map(|s| get(s).and_then(|st| part(&st)))
                .collect()
        };
        columns.push(Column::new(
            format!("{name}_mean").into(),
            of(|s| Some(s.mean)),
        ));
        columns.push(Column::new(format!("{name}_sd").into(), of(|s| s.sd)));
        columns.push(Column::new(format!("{name}_se").into(), of(|s| s.se())));
    }
    DataFrame::new(stats.len(), columns).map_err(|e| table_error("points", e))
}

/// Writes `frame` as `NAME.csv` and (with the `parquet` feature, on by default)
/// `NAME.parquet` in `out`, each atomically.
fn write_frame(out: &Path, name: &str, mut frame: DataFrame) -> Result<()> {
    let mut csv = Vec::new();
    CsvWriter::new(&mut csv)
        .include_header(true)
        .finish(&mut frame)
        .map_err(|e| table_error(name, e))?;
    write_atomically(&out.join(format!("{name}.csv")), csv)?;
    write_parquet(out, name, frame)
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(_: &Path, _: &str, _: DataFrame) -> Result<()> {
    Ok(())
}

#[cfg(feature = "parquet")]
fn write_parquet(out: &Path, name: &str, mut frame: DataFrame) -> Result<()> {
    let mut parquet = Vec::new();
    ParquetWriter::new(&mut parquet)
        .finish(&mut frame)
        .map_err(|e| table_error(name, e))?;
    write_atomically(&out.join(format!("{name}.parquet")), parquet)
}
