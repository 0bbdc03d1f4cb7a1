//! The fidelity table: per setting, the mean and scatter (SD over packings) of wall time, peak
//! deviator, E and nu, and their errors against the reference; the rate-halving changes; the
//! Pareto front of |peak error| against wall time. Written as `fidelity.csv`, `fidelity.md`
//! and `fidelity.svg` (error against wall time, log x, the front marked).

use super::{Metrics, Outcome};
pub use crate::analysis::stats::Stat;
use crate::error::{Error, Result};
use crate::report::fidelity::{CostPoint, fidelity_svg};
use crate::scene::triaxial::fidelity::resolution;
use crate::scene::triaxial::measure::QUASI_STATIC_INERTIAL_NUMBER;
use crate::scene::triaxial::spec::{LateralBoundary, TriaxialSpec};
use crate::scene::triaxial::{RATE_CHECK_TOLERANCE, output::write};
use std::fmt::Write as _;
use std::path::Path;

/// One row: a setting of the ladder.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// `base`, `reference` or the axis.
    pub axis: String,
    /// The setting.
    pub label: String,
    /// The first earlier setting with the same spec (its runs are shared), if any.
    pub same_as: Option<String>,
    /// Index of the spec in [`Outcome::specs`].
    pub spec: usize,
    /// Specimen diameter over mean particle diameter.
    pub resolution: f64,
    /// Particles.
    pub particles: usize,
    /// Axial strain rate, 1/s.
    pub strain_rate: f64,
    /// Density scaling factor.
    pub density_scale: f64,
    /// Local damping coefficient.
    pub damping: f64,
    /// Timestep safety factor.
    pub timestep_safety: f64,
    /// Lateral boundary.
    pub lateral: LateralBoundary,
    /// Packings that ran to the end.
    pub packings: usize,
    /// Largest inertial number over its packings.
    pub inertial_number_max: Option<f64>,
    /// Wall time per run (consolidation and shearing), s.
    pub wall_time_s: Option<Stat>,
    /// Particle-steps per second of wall time.
    pub particle_steps_per_s: Option<f64>,
    /// Peak deviator stress, Pa.
    pub peak_deviator_pa: Option<Stat>,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: Option<Stat>,
    /// Poisson's ratio.
    pub poisson_ratio: Option<Stat>,
    /// Relative error of the peak against the reference (per packing seed, then mean and SD).
    pub peak_error: Option<Stat>,
    /// Relative error of E against the reference.
    pub youngs_modulus_error: Option<Stat>,
    /// Relative error of nu against the reference.
    pub poisson_ratio_error: Option<Stat>,
    /// On the Pareto front of |mean peak error| against mean wall time.
    pub pareto: bool,
}

/// Two settings that differ only in a halved strain rate.
#[derive(Debug, Clone, PartialEq)]
pub struct RateHalving {
    /// Label of the faster setting.
    pub from: String,
    /// Label of the slower one.
    pub to: String,
    /// Resolution of both.
    pub resolution: f64,
    /// The faster rate, 1/s.
    pub from_rate: f64,
    /// Largest inertial number at the faster rate.
    pub from_inertial_number: Option<f64>,
    /// Relative peak change (slow - fast) / fast, per seed, then mean and SD.
    pub peak_change: Option<Stat>,
}

/// The table of a ladder.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Rows in ladder order (the base first, the reference second).
    pub rows: Vec<Row>,
    /// Every pair of settings whose rates differ by two.
    pub rate_halvings: Vec<RateHalving>,
    /// Failed runs (setting, seed, message).
    pub warnings: Vec<String>,
    /// Packing seeds.
    pub seeds: Vec<u64>,
}

/// Per seed: the metrics of spec `i` (`None` for a failed run).
fn by_seed(outcome: &Outcome, i: usize) -> Vec<Option<&Metrics>> {
    outcome
        .seeds
        .iter()
        .map(|&seed| {
            outcome
                .runs
                .iter()
                .find(|r| r.spec == i && r.seed == seed)
                .and_then(|r| r.metrics.as_ref().ok())
        })
        .collect()
}

/// Relative changes x / y - 1 per seed where both ran and y is not zero.
fn relative(
    x: &[Option<&Metrics>],
    y: &[Option<&Metrics>],
    f: fn(&Metrics) -> Option<f64>,
) -> Option<Stat> {
    let e: Vec<f64> = x
        .iter()
        .zip(y)
        .filter_map(|(a, b)| {
            let (a, b) = (f((*a)?)?, f((*b)?)?);
            (b != 0.0).then(|| a / b - 1.0)
        })
        .collect();
    Stat::of(&e)
}

fn stat(m: &[Option<&Metrics>], f: fn(&Metrics) -> Option<f64>) -> Option<Stat> {
    let v: Vec<f64> = m.iter().filter_map(|x| f((*x)?)).collect();
    Stat::of(&v)
}

fn peak(m: &Metrics) -> Option<f64> {
    Some(m.peak_deviator_pa)
}
fn modulus(m: &Metrics) -> Option<f64> {
    m.youngs_modulus_pa
}
fn poisson(m: &Metrics) -> Option<f64> {
    m.poisson_ratio
}
fn wall(m: &Metrics) -> Option<f64> {
    Some(m.wall_time_s)
}

/// Whether two specs differ only in their strain rate, which is halved from `a` to `b`.
fn halved(a: &TriaxialSpec, b: &TriaxialSpec) -> bool {
    let mut a2 = a.clone();
    a2.strain_rate = b.strain_rate;
    a2 == *b && (a.strain_rate - 2.0 * b.strain_rate).abs() <= 1e-12 * a.strain_rate
}

/// Aggregates a ladder's runs. Errors when no reference run succeeded.
pub fn table(outcome: &Outcome) -> Result<Table> {
    let reference = by_seed(outcome, outcome.setting_spec[1]);
    if reference.iter().all(Option::is_none) {
        return Err(Error::analysis(
            "fidelity table",
            "every reference run failed, so no error can be computed",
        ));
    }
    let mut warnings = Vec::new();
    for r in &outcome.runs {
        if let Err(e) = &r.metrics {
            let label = outcome
                .setting_spec
                .iter()
                .position(|&s| s == r.spec)
                .map_or("?", |k| outcome.ladder.settings[k].label.as_str());
            warnings.push(format!("setting `{label}`, seed {}: {e}", r.seed));
        }
    }
    let mut rows: Vec<Row> = (0..outcome.ladder.settings.len())
        .map(|k| row(outcome, k, &reference))
        .collect();
    mark_pareto(&mut rows);
    let rate_halvings = rate_halvings(outcome, &rows);
    Ok(Table {
        rows,
        rate_halvings,
        warnings,
        seeds: outcome.seeds.clone(),
    })
}

/// The row of setting `k`, its errors against `reference` (the reference's runs by seed).
fn row(outcome: &Outcome, k: usize, reference: &[Option<&Metrics>]) -> Row {
    let setting = &outcome.ladder.settings[k];
    let i = outcome.setting_spec[k];
    let spec = &outcome.specs[i];
    let m = by_seed(outcome, i);
    let ok: Vec<&Metrics> = m.iter().flatten().copied().collect();
    let same_as = outcome.setting_spec[..k]
        .iter()
        .position(|&j| j == i)
        .map(|j| outcome.ladder.settings[j].label.clone());
    let steps_per_s: Vec<f64> = ok
        .iter()
        .filter(|x| x.wall_time_s > 0.0)
        .map(|x| x.particles as f64 * x.steps as f64 / x.wall_time_s)
        .collect();
    Row {
        axis: setting.axis.clone(),
        label: setting.label.clone(),
        same_as,
        spec: i,
        resolution: resolution(spec),
        particles: spec.particles,
        strain_rate: spec.strain_rate,
        density_scale: spec.numerics.density_scale,
        damping: spec.numerics.damping,
        timestep_safety: spec.numerics.timestep_safety,
        lateral: spec.lateral,
        packings: ok.len(),
        inertial_number_max: ok.iter().map(|x| x.inertial_number_max).reduce(f64::max),
        wall_time_s: stat(&m, wall),
        particle_steps_per_s: Stat::of(&steps_per_s).map(|s| s.mean),
        peak_deviator_pa: stat(&m, peak),
        youngs_modulus_pa: stat(&m, modulus),
        poisson_ratio: stat(&m, poisson),
        peak_error: relative(&m, reference, peak),
        youngs_modulus_error: relative(&m, reference, modulus),
        poisson_ratio_error: relative(&m, reference, poisson),
        pareto: false,
    }
}

/// Every pair of distinct rows where one halves the other's rate at the same settings, by
/// resolution and then decreasing rate.
fn rate_halvings(outcome: &Outcome, rows: &[Row]) -> Vec<RateHalving> {
    let mut rate_halvings = Vec::new();
    for (a, ra) in rows.iter().enumerate() {
        for rb in &rows[a + 1..] {
            for (fast, slow) in [(ra, rb), (rb, ra)] {
                if fast.same_as.is_none()
                    && slow.same_as.is_none()
                    && halved(&outcome.specs[fast.spec], &outcome.specs[slow.spec])
                {
                    rate_halvings.push(RateHalving {
                        from: fast.label.clone(),
                        to: slow.label.clone(),
                        resolution: fast.resolution,
                        from_rate: fast.strain_rate,
                        from_inertial_number: fast.inertial_number_max,
                        peak_change: relative(
                            &by_seed(outcome, slow.spec),
                            &by_seed(outcome, fast.spec),
                            peak,
                        ),
                    });
                }
            }
        }
    }
    rate_halvings.sort_by(|a, b| {
        (a.resolution, -a.from_rate)
            .partial_cmp(&(b.resolution, -b.from_rate))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    rate_halvings
}

/// Marks the rows on the Pareto front: no other row has a smaller or equal mean wall time and
/// |mean peak error| with one of them smaller. Rows sharing an earlier row's spec are skipped.
fn mark_pareto(rows: &mut [Row]) {
    let point = |r: &Row| match (r.same_as.is_none(), r.wall_time_s, r.peak_error) {
        (true, Some(w), Some(e)) => Some((w.mean, e.mean.abs())),
        _ => None,
    };
    let points: Vec<Option<(f64, f64)>> = rows.iter().map(point).collect();
    for (k, row) in rows.iter_mut().enumerate() {
        let Some((w, e)) = points[k] else { continue };
        row.pareto = !points
            .iter()
            .flatten()
            .any(|&(w2, e2)| w2 <= w && e2 <= e && (w2 < w || e2 < e));
    }
}

fn lateral_name(l: LateralBoundary) -> &'static str {
    match l {
        LateralBoundary::Servo => "servo",
        LateralBoundary::Membrane => "membrane",
    }
}

fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:e}"))
}

/// `fidelity.csv`: one line per setting, SI (headers name the unit), errors as fractions.
pub fn csv(table: &Table) -> String {
    let mut out = String::from(
        "axis,setting,same_as,particles,resolution_D_over_d,strain_rate_per_s,density_scale,damping,timestep_safety,lateral,packings,inertial_number_max,wall_time_s_mean,wall_time_s_sd,particle_steps_per_s,peak_deviator_Pa_mean,peak_deviator_Pa_sd,youngs_modulus_Pa_mean,youngs_modulus_Pa_sd,poisson_ratio_mean,poisson_ratio_sd,peak_error_mean,peak_error_sd,youngs_modulus_error_mean,youngs_modulus_error_sd,poisson_ratio_error_mean,poisson_ratio_error_sd,pareto\n",
    );
    let pair =
        |s: Option<Stat>| format!("{},{}", cell(s.map(|s| s.mean)), cell(s.and_then(|s| s.sd)));
    for r in &table.rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{:e},{:e},{:e},{:e},{:e},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.axis,
            r.label,
            r.same_as.as_deref().unwrap_or(""),
            r.particles,
            r.resolution,
            r.strain_rate,
            r.density_scale,
            r.damping,
            r.timestep_safety,
            lateral_name(r.lateral),
            r.packings,
            cell(r.inertial_number_max),
            pair(r.wall_time_s),
            cell(r.particle_steps_per_s),
            pair(r.peak_deviator_pa),
            pair(r.youngs_modulus_pa),
            pair(r.poisson_ratio),
            pair(r.peak_error),
            pair(r.youngs_modulus_error),
            pair(r.poisson_ratio_error),
            r.pareto
        );
    }
    out
}

/// `value ± sd` scaled by `factor` with `decimals`, or `-`.
fn pm(s: Option<Stat>, factor: f64, decimals: usize) -> String {
    match s {
        None => "-".into(),
        Some(Stat { mean, sd: None, .. }) => format!("{:.decimals$}", mean * factor),
        Some(Stat {
            mean, sd: Some(sd), ..
        }) => {
            format!("{:.decimals$} ± {:.decimals$}", mean * factor, sd * factor)
        }
    }
}

/// One row of the `fidelity.md` table.
fn markdown_row(r: &Row) -> String {
    let setting = match &r.same_as {
        Some(s) => format!("{} (= {s})", r.label),
        None => r.label.clone(),
    };
    format!(
        "| {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
        r.axis,
        setting,
        r.particles,
        r.resolution,
        r.strain_rate,
        r.density_scale,
        r.damping,
        r.timestep_safety,
        lateral_name(r.lateral),
        r.inertial_number_max
            .map_or("-".into(), |i| format!("{i:.1e}")),
        pm(r.wall_time_s, 1.0, 1),
        pm(r.peak_deviator_pa, 1e-6, 2),
        pm(r.peak_error, 100.0, 2),
        pm(r.youngs_modulus_pa, 1e-9, 3),
        pm(r.youngs_modulus_error, 100.0, 2),
        pm(r.poisson_ratio, 1.0, 3),
        pm(r.poisson_ratio_error, 100.0, 2),
        if r.pareto { "yes" } else { "" }
    )
}

/// `fidelity.md`: how it was made (`command`), the table, the rate halvings, the front.
pub fn markdown(table: &Table, command: &str) -> String {
    let mut out = String::from("# Fidelity: speed against accuracy\n\n");
    let _ = writeln!(
        out,
        "Generated by `{command}`; packing seeds {:?}. Errors are against the `reference` row, per packing seed (the same seed gives the same packing at the same resolution), then mean ± SD over the seeds. Wall time is consolidation and shearing of one run on one core (genesis excluded: it is cached per packing, as in a calibration). E and nu come from the scene's analysis profile (`analysis::properties`, the lab curves' code; first of linear_auto, tangent_50, secant_50).\n",
        table.seeds
    );
    out.push_str("| axis | setting | balls | D/d | rate 1/s | density x | damping | safety | lateral | max I | wall s | peak q MPa | peak error % | E GPa | E error % | nu | nu error % | Pareto |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &table.rows {
        out.push_str(&markdown_row(r));
    }
    let _ = writeln!(
        out,
        "\nQuasi-static criterion: max I below {QUASI_STATIC_INERTIAL_NUMBER:e} (GDR MiDi 2004).\n\n## Rate halving\n\nSettings that differ only by a halved strain rate; the change is (slow - fast) / fast of the peak deviator per seed, mean ± SD. Rate-independent means under {} %.\n",
        100.0 * RATE_CHECK_TOLERANCE
    );
    if table.rate_halvings.is_empty() {
        out.push_str("None in this ladder.\n");
    } else {
        out.push_str("| D/d | from | to | max I at the faster rate | peak change % | under 1 % |\n|---|---|---|---|---|---|\n");
        for h in &table.rate_halvings {
            let under = h.peak_change.map_or("-", |c| {
                if c.mean.abs() < RATE_CHECK_TOLERANCE {
                    "yes"
                } else {
                    "no"
                }
            });
            let _ = writeln!(
                out,
                "| {:.2} | {} | {} | {} | {} | {under} |",
                h.resolution,
                h.from,
                h.to,
                h.from_inertial_number
                    .map_or("-".into(), |i| format!("{i:.1e}")),
                pm(h.peak_change, 100.0, 2)
            );
        }
    }
    let front: Vec<&str> = table
        .rows
        .iter()
        .filter(|r| r.pareto)
        .map(|r| r.label.as_str())
        .collect();
    let _ = writeln!(
        out,
        "\n## Pareto front (|peak error| against wall time)\n\n{}",
        front.join(", ")
    );
    if !table.warnings.is_empty() {
        out.push_str("\n## Failed runs\n\n");
        for w in &table.warnings {
            let _ = writeln!(out, "- {w}");
        }
    }
    out
}

/// The points of `fidelity.svg`: one per distinct spec with a wall time and a peak error.
pub fn cost_points(table: &Table) -> Vec<CostPoint> {
    table
        .rows
        .iter()
        .filter(|r| r.same_as.is_none())
        .filter_map(|r| {
            Some(CostPoint {
                group: r.axis.clone(),
                label: r.label.clone(),
                wall_time_s: r.wall_time_s?.mean,
                error: r.peak_error?.mean,
                pareto: r.pareto,
            })
        })
        .collect()
}

/// Writes `fidelity.csv`, `fidelity.md` and `fidelity.svg` into `dir` (created).
pub fn write_all(dir: &Path, table: &Table, command: &str) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    write(&dir.join("fidelity.csv"), &csv(table))?;
    write(&dir.join("fidelity.md"), &markdown(table, command))?;
    write(
        &dir.join("fidelity.svg"),
        &fidelity_svg(&cost_points(table))?,
    )
}
