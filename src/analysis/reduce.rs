//! Reduction of a canonical [`Record`] to a stress-strain [`Curve`]: stage selection, zero
//! offset at the start of deviatoric loading, strain measure, area and membrane corrections.
//! Every step applied is written into [`Curve::corrections`]. Formulas: `docs/analysis.md`.

pub use crate::analysis::membrane::{
    MembraneCorrection, eq15_membrane_correction_pa, membrane_correction_pa,
};

use crate::analysis::result::Curve;
use crate::analysis::zero::{zero_at, zero_index};
use crate::record::{Channel, Record};
use crate::units::{Dimension, show};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// How axial and radial strains are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum StrainMeasure {
    /// Engineering strain dL/L0 (ASTM D7012 rock default).
    #[default]
    Engineering,
    /// True (Hencky) strain -ln(1 - e_eng).
    True,
}

/// Cross-sectional area correction applied to the deviator stress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum AreaCorrection {
    /// Initial area A0 (ASTM D7012 rock default).
    #[default]
    None,
    /// Right cylinder at constant volume: A = A0 / (1 - ea) (ASTM D4767).
    RightCylinder,
    /// Drained: A = A0 (1 - ev) / (1 - ea) (ASTM D7181, BS 1377-8); needs volumetric strain.
    Drained,
}

/// Where the zero of strain and deviator is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ZeroOffset {
    /// Auto-detected start of deviatoric loading (first rise of q above 2 % of its range).
    #[default]
    Auto,
    /// The sample with this index (0-based, within the selected stage).
    Index(usize),
    /// No zeroing: the values as recorded.
    None,
}

/// Options of [`reduce`]. The default is the rock default (D7012): engineering strain,
/// initial area, no membrane correction, auto zero, auto stage.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReduceOptions {
    /// Strain measure.
    pub strain: StrainMeasure,
    /// Area correction.
    pub area: AreaCorrection,
    /// Membrane correction, if any.
    pub membrane: Option<MembraneCorrection>,
    /// Zero offset.
    pub zero: ZeroOffset,
    /// Also subtract the deviator before loading (a tare the user knows of); by default it
    /// is kept unless negative (a load-cell offset): it is load the specimen carried.
    pub zero_stress: bool,
    /// Stage to analyse (value of the `stage` channel); `None` picks the stage with the largest
    /// deviator rise.
    pub stage: Option<i64>,
}

/// A channel of the selected rows, if the record has it.
type Take<'a> = dyn Fn(Channel) -> Option<Vec<f64>> + 'a;

/// Reduces one record to its shear-stage stress-strain curve.
pub fn reduce(record: &Record, opts: &ReduceOptions) -> Result<Curve> {
    let ctx = format!("reduce {}", record.source);
    let mut notes = Vec::new();
    check_channels(record, &ctx)?;
    let rows = select_stage(record, opts.stage, &mut notes, &ctx)?;
    if rows.len() < 2 {
        return Err(Error::analysis(
            &ctx,
            "fewer than 2 samples in the shear stage",
        ));
    }
    let take = |c: Channel| {
        record
            .channel(c)
            .map(|v| rows.iter().map(|&i| v[i]).collect())
    };
    let d0 = record.specimen.diameter_m;
    let l0 = record.specimen.height_m;

    let mut q: Vec<f64> = deviator(&take, d0, &mut notes, &ctx)?;
    let mut ea: Vec<f64> = axial_strain(&take, l0, &mut notes, &ctx)?;
    let mut er: Option<Vec<f64>> = radial_strain(&take, d0, &mut notes, &ctx)?;
    let mut ev: Option<Vec<f64>> = volumetric_strain(&take, (d0, l0), &ea, &er, &mut notes, &ctx)?;
    let sigma3 = confining(record, &take, &q, &mut notes);
    let start = zero_index(&q, opts.zero, &ctx)?;
    if let Some(start) = start {
        zero_at(
            start,
            opts,
            &mut q,
            [Some(&mut ea), er.as_mut(), ev.as_mut()],
            &mut notes,
        );
    }

    if opts.strain == StrainMeasure::True {
        notes.push("true (Hencky) strain: e = -ln(1 - e_eng)".into());
    }
    // Area and membrane corrections use the engineering strains; the measure is applied last.
    apply_area(&mut q, &ea, ev.as_deref(), opts.area, &mut notes, &ctx)?;
    if let Some(m) = opts.membrane {
        apply_membrane(&mut q, &ea, record, m, &mut notes, &ctx)?;
    }
    if opts.strain == StrainMeasure::True {
        for v in [Some(&mut ea), er.as_mut()].into_iter().flatten() {
            to_true_strain(v, &ctx)?;
        }
        if let (Some(ev), Some(er)) = (ev.as_mut(), &er) {
            *ev = ea.iter().zip(er).map(|(a, r)| a + 2.0 * r).collect();
        }
    }
    Ok(Curve {
        source: record.source.clone(),
        confining_pressure_pa: sigma3,
        axial_strain: ea,
        deviator_stress_pa: q,
        radial_strain: er,
        volumetric_strain: ev,
        corrections: record.conventions.iter().cloned().chain(notes).collect(),
        provenance: record.provenance.clone(),
        warnings: record.warnings.clone(),
    })
}

/// Every channel has one finite value per sample.
fn check_channels(record: &Record, ctx: &str) -> Result<()> {
    let n = record.len();
    for (c, v) in &record.channels {
        if v.len() != n {
            return Err(Error::analysis(
                ctx,
                format!("channel {c} has {} samples, others {n}", v.len()),
            ));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::analysis(
                ctx,
                format!("channel {c}, sample {i}: non-finite value {}", v[i]),
            ));
        }
    }
    Ok(())
}

/// The axial strain: the channel, or the axial displacement over L0.
fn axial_strain(
    take: &Take,
    l0: Option<f64>,
    notes: &mut Vec<String>,
    ctx: &str,
) -> Result<Vec<f64>> {
    match (take(Channel::AxialStrain), take(Channel::AxialDisplacement)) {
        (Some(e), _) => Ok(e),
        (None, Some(d)) => {
            let l0 = positive(l0, "height_m", ctx)?;
            notes.push(format!(
                "axial strain = axial displacement / L0 (L0 = {l0} m)"
            ));
            Ok(d.iter().map(|x| x / l0).collect())
        }
        _ => Err(Error::analysis(
            ctx,
            "no axial_strain or axial_displacement channel",
        )),
    }
}

/// The radial strain: the channel, the radial displacement over D0/2, or none.
fn radial_strain(
    take: &Take,
    d0: Option<f64>,
    notes: &mut Vec<String>,
    ctx: &str,
) -> Result<Option<Vec<f64>>> {
    match (
        take(Channel::RadialStrain),
        take(Channel::RadialDisplacement),
    ) {
        (Some(e), _) => Ok(Some(e)),
        (None, Some(d)) => {
            let r0 = positive(d0, "diameter_m", ctx)? / 2.0;
            notes.push(format!(
                "radial strain = radial displacement / (D0/2) (D0/2 = {r0} m)"
            ));
            Ok(Some(d.iter().map(|x| x / r0).collect()))
        }
        _ => Ok(None),
    }
}

/// The volumetric strain: volume change over V0 (specimen `(D0, L0)`), ea + 2 er, or none.
fn volumetric_strain(
    take: &Take,
    (d0, l0): (Option<f64>, Option<f64>),
    ea: &[f64],
    er: &Option<Vec<f64>>,
    notes: &mut Vec<String>,
    ctx: &str,
) -> Result<Option<Vec<f64>>> {
    Ok(match (take(Channel::VolumeChange), er) {
        (Some(dv), _) => {
            let v0 = std::f64::consts::PI / 4.0
                * positive(d0, "diameter_m", ctx)?.powi(2)
                * positive(l0, "height_m", ctx)?;
            notes.push(format!(
                "volumetric strain = volume change / V0 (V0 = {v0:e} m^3)"
            ));
            Some(dv.iter().map(|x| x / v0).collect())
        }
        (None, Some(er)) => Some(ea.iter().zip(er).map(|(a, r)| a + 2.0 * r).collect()),
        (None, None) => None,
    })
}

/// A positive finite specimen dimension, or an error naming it.
fn positive(value: Option<f64>, name: &str, ctx: &str) -> Result<f64> {
    match value {
        Some(v) if v.is_finite() && v > 0.0 => Ok(v),
        Some(v) => Err(Error::parameter(
            name,
            format!("{ctx}: must be > 0, got {v}"),
        )),
        None => Err(Error::parameter(
            name,
            format!("{ctx}: specimen {name} is needed"),
        )),
    }
}

/// The rows of the stage to analyse.
fn select_stage(
    record: &Record,
    wanted: Option<i64>,
    notes: &mut Vec<String>,
    ctx: &str,
) -> Result<Vec<usize>> {
    let Some(stage) = record.channel(Channel::Stage) else {
        if let Some(s) = wanted {
            return Err(Error::parameter(
                "stage",
                format!("{ctx}: stage {s} requested but the record has no stage channel"),
            ));
        }
        return Ok((0..record.len()).collect());
    };
    let q = record
        .channel(Channel::DeviatorStress)
        .or(record.channel(Channel::AxialStress))
        .or(record.channel(Channel::AxialForce));
    // Stages in order of appearance with their first row and deviator rise.
    let mut stages: Vec<(i64, Vec<usize>)> = Vec::new();
    for (i, &s) in stage.iter().enumerate() {
        let s = s.round() as i64;
        match stages.iter_mut().find(|(id, _)| *id == s) {
            Some((_, rows)) => rows.push(i),
            None => stages.push((s, vec![i])),
        }
    }
    let rise = |rows: &[usize]| {
        q.map_or(0.0, |q| {
            let first = q[rows[0]];
            rows.iter().map(|&i| q[i] - first).fold(0.0, f64::max)
        })
    };
    let (id, rows) = match wanted {
        Some(s) => stages.into_iter().find(|(id, _)| *id == s).ok_or_else(|| {
            Error::parameter("stage", format!("{ctx}: no stage {s} in the record"))
        })?,
        None => {
            let best = (0..stages.len())
                .max_by(|&a, &b| rise(&stages[a].1).total_cmp(&rise(&stages[b].1)))
                .unwrap_or(0);
            stages.swap_remove(best)
        }
    };
    notes.push(format!(
        "stage {id} analysed ({}; {} rows)",
        if wanted.is_some() {
            "user choice"
        } else {
            "largest deviator rise"
        },
        rows.len()
    ));
    Ok(rows)
}

/// The deviator stress q: the deviator channel, sigma1 - sigma3, or F / A0.
fn deviator(
    take: &dyn Fn(Channel) -> Option<Vec<f64>>,
    d0: Option<f64>,
    notes: &mut Vec<String>,
    ctx: &str,
) -> Result<Vec<f64>> {
    if let Some(q) = take(Channel::DeviatorStress) {
        return Ok(q);
    }
    if let (Some(s1), Some(s3)) = (take(Channel::AxialStress), take(Channel::ConfiningPressure)) {
        notes.push("deviator = axial stress - confining pressure".into());
        return Ok(s1.iter().zip(&s3).map(|(a, b)| a - b).collect());
    }
    if let Some(f) = take(Channel::AxialForce) {
        let d0 = positive(d0, "diameter_m", ctx)?;
        let a0 = std::f64::consts::PI / 4.0 * d0 * d0;
        notes.push(format!("deviator = axial force / A0 (A0 = {a0:e} m^2)"));
        return Ok(f.iter().map(|x| x / a0).collect());
    }
    Err(Error::analysis(
        ctx,
        "no deviator_stress, axial_stress + confining_pressure or axial_force channel",
    ))
}

/// Confining pressure during shearing (effective when pore pressure is recorded), Pa.
fn confining(
    record: &Record,
    take: &dyn Fn(Channel) -> Option<Vec<f64>>,
    q: &[f64],
    notes: &mut Vec<String>,
) -> f64 {
    let peak = (0..q.len()).max_by(|&a, &b| q[a].total_cmp(&q[b]).then(b.cmp(&a)));
    let given = record
        .confining_pressure_pa
        .filter(|_| record.confining_pressure_given);
    let mut sigma3 = match (
        given,
        take(Channel::ConfiningPressure),
        record.confining_pressure_pa,
        peak,
    ) {
        (Some(p), Some(_), _, _) => {
            notes.push(format!(
                "confining pressure = the given value ({}), not the recorded channel",
                show(p, Dimension::Pressure)
            ));
            p
        }
        (_, Some(s3), _, Some(p)) => {
            notes.push(format!(
                "confining pressure = the channel at the peak deviator ({})",
                show(s3[p], Dimension::Pressure)
            ));
            s3[p]
        }
        (_, _, Some(p), _) => p,
        _ => {
            notes.push("confining pressure unknown: 0 Pa assumed".into());
            0.0
        }
    };
    if let (Some(u), Some(p)) = (take(Channel::PorePressure), peak) {
        sigma3 -= u[p];
        notes.push(format!(
            "effective confining pressure sigma3' = sigma3 - u at the peak (u = {})",
            show(u[p], Dimension::Pressure)
        ));
    }
    sigma3
}

/// Divides q by the area ratio A/A0.
fn apply_area(
    q: &mut [f64],
    ea: &[f64],
    ev: Option<&[f64]>,
    area: AreaCorrection,
    notes: &mut Vec<String>,
    ctx: &str,
) -> Result<()> {
    let ratio = |i: usize| -> f64 {
        match area {
            AreaCorrection::None => 1.0,
            AreaCorrection::RightCylinder => 1.0 - ea[i],
            AreaCorrection::Drained => (1.0 - ea[i]) / (1.0 - ev.map_or(0.0, |v| v[i])),
        }
    };
    match area {
        AreaCorrection::None => {
            notes.push("stress on the initial area A0".into());
            return Ok(());
        }
        AreaCorrection::RightCylinder => notes.push("area correction A = A0/(1 - ea)".into()),
        AreaCorrection::Drained => {
            if ev.is_none() {
                return Err(Error::parameter(
                    "area",
                    format!("{ctx}: the drained area correction needs volumetric strain"),
                ));
            }
            notes.push("area correction A = A0 (1 - ev)/(1 - ea)".into())
        }
    }
    for (i, qi) in q.iter_mut().enumerate() {
        let r = ratio(i);
        if !(r.is_finite() && r > 0.0) {
            return Err(Error::analysis(
                ctx,
                format!("area correction undefined at sample {i} (strain reaches 100 %)"),
            ));
        }
        *qi *= r;
    }
    Ok(())
}

/// Subtracts the membrane correction from q.
fn apply_membrane(
    q: &mut [f64],
    ea: &[f64],
    record: &Record,
    m: MembraneCorrection,
    notes: &mut Vec<String>,
    ctx: &str,
) -> Result<()> {
    let d = positive(record.specimen.diameter_m, "diameter_m", ctx)?;
    let t = match m {
        MembraneCorrection::Astm {
            modulus_pa,
            thickness_m,
        } => {
            if !(modulus_pa.is_finite() && modulus_pa > 0.0) {
                return Err(Error::parameter(
                    "membrane_modulus",
                    format!("{ctx}: must be > 0, got {modulus_pa}"),
                ));
            }
            let t = positive(
                thickness_m.or(record.specimen.membrane_thickness_m),
                "membrane_thickness_m",
                ctx,
            )?;
            notes.push(format!("membrane correction dq = 4 Em tm ea / D (Em = {modulus_pa:e} Pa, tm = {t:e} m, D = {d:e} m)"));
            t
        }
        MembraneCorrection::SeedEq15 => {
            notes.push(format!("membrane correction (source study eq. 15) dq = (0.038/D - 0.0017 ea% ^2 + 0.1295 |ea%| + 0.0517) kPa (D = {d:e} m)"));
            0.0
        }
    };
    for (qi, &e) in q.iter_mut().zip(ea) {
        *qi -= membrane_correction_pa(m, d, t, e);
    }
    Ok(())
}

/// Converts engineering strains to true strains in place.
fn to_true_strain(v: &mut [f64], ctx: &str) -> Result<()> {
    for (i, x) in v.iter_mut().enumerate() {
        if *x >= 1.0 {
            return Err(Error::analysis(
                ctx,
                format!("strain reaches 100 % at sample {i}: no true strain"),
            ));
        }
        *x = -(1.0 - *x).ln();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn true_strain_refuses_full_compression() {
        let mut v = [0.0, 0.5, 1.0];
        assert!(to_true_strain(&mut v, "t").is_err());
        let mut ok = [0.5];
        to_true_strain(&mut ok, "t").unwrap();
        assert!((ok[0] - 2f64.ln()).abs() < 1e-15);
    }
}
