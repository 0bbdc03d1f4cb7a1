//! Which source column becomes which channel, in which unit, and why.

use super::columns::{channel_for, normalise_name, split_name_unit};
use super::header::{Layout, unit_text};
use super::options::{ColumnRef, ImportOptions};
use crate::error::{Error, Result};
use crate::record::Channel;
use crate::units::{Dimension, Unit};
use std::path::Path;

/// One source column assigned to a channel.
#[derive(Debug, Clone)]
pub(crate) struct Assigned {
    /// 0-based source column.
    pub index: usize,
    /// The column's label (header text, or `#<index>`).
    pub label: String,
    /// The channel it feeds.
    pub channel: Channel,
    /// Its unit (`None` only for the stage label).
    pub unit: Option<Unit>,
    /// Why: how the channel and the unit were chosen.
    pub reason: String,
}

/// Column labels: header cells, or `#0`, `#1`... for files without a header.
pub(crate) fn labels(layout: &Layout) -> Vec<String> {
    match &layout.header {
        Some((_, cells)) => cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                if c.is_empty() {
                    format!("#{i}")
                } else {
                    c.clone()
                }
            })
            .collect(),
        None => (0..layout.sniffed.columns)
            .map(|i| format!("#{i}"))
            .collect(),
    }
}

/// Finds the column a [`ColumnRef`] names; the error names the file, its header line and
/// `parameter`.
fn find(
    column: &ColumnRef,
    labels: &[String],
    parameter: &str,
    (path, header_line): (&Path, usize),
) -> Result<usize> {
    let found = match column {
        ColumnRef::Index(i) => (*i < labels.len()).then_some(*i),
        ColumnRef::Name(n) => labels.iter().position(|l| {
            l.eq_ignore_ascii_case(n)
                || split_name_unit(l).0.eq_ignore_ascii_case(n)
                || normalise_name(l) == normalise_name(n)
        }),
    };
    found.ok_or_else(|| {
        Error::parse(
            path,
            Some(header_line),
            None,
            format!(
                "`{parameter}` names column {column}, which the file lacks; columns are: {}",
                labels.join(", ")
            ),
        )
    })
}

/// Assigns channels and units to columns. Explicit mappings win over aliases; the first
/// column with a given alias wins over later ones (a warning names the others).
pub(crate) fn assign(
    path: &Path,
    layout: &Layout,
    opts: &ImportOptions,
    warnings: &mut Vec<String>,
) -> Result<Vec<Assigned>> {
    let labels = labels(layout);
    let header_line = layout
        .header
        .as_ref()
        .map_or(layout.data_start + 1, |h| h.0);
    let mut chosen: Vec<(usize, Channel, String)> = Vec::new();
    for (column, channel) in &opts.map {
        let index = find(column, &labels, "--map", (path, header_line))?;
        chosen.retain(|(i, c, _)| *i != index && c != channel);
        chosen.push((
            index,
            *channel,
            format!("mapped to {channel} by --map/sidecar ({column})"),
        ));
    }
    let mut unused = Vec::new();
    for (index, label) in labels.iter().enumerate() {
        if chosen.iter().any(|(i, ..)| *i == index) {
            continue;
        }
        let name = split_name_unit(label).0;
        match channel_for(&name) {
            Some((channel, _)) if chosen.iter().any(|(_, c, _)| *c == channel) => warnings.push(format!(
                "column `{label}` also looks like {channel}; ignored (an earlier column or --map supplies it)"
            )),
            Some((channel, alias)) => chosen.push((
                index,
                channel,
                format!("header name `{name}` is a known name (`{alias}`) for {channel}"),
            )),
            None => unused.push(format!("`{label}`")),
        }
    }
    if !unused.is_empty() {
        warnings.push(format!(
            "columns not imported (no known channel name; use --map to import them): {}",
            unused.join(", ")
        ));
    }
    chosen.sort_by_key(|(i, ..)| *i);
    let source = Source {
        path,
        layout,
        opts,
        labels: &labels,
        header_line,
    };
    chosen
        .into_iter()
        .map(|(index, channel, reason)| {
            let label = labels[index].clone();
            let (unit, why) = source.unit_for(index, channel, warnings)?;
            Ok(Assigned {
                index,
                label,
                channel,
                unit,
                reason: format!("{reason}; {why}"),
            })
        })
        .collect()
}

/// What the unit lookup needs to know about the file and the options.
struct Source<'a> {
    path: &'a Path,
    layout: &'a Layout,
    opts: &'a ImportOptions,
    labels: &'a [String],
    header_line: usize,
}

impl Source<'_> {
    /// The unit of column `index` for `channel`: `--unit`, then the units row, then the header.
    fn unit_for(
        &self,
        index: usize,
        channel: Channel,
        warnings: &mut Vec<String>,
    ) -> Result<(Option<Unit>, String)> {
        let Source {
            path,
            layout,
            opts,
            labels,
            header_line,
        } = *self;
        let Some(dimension) = channel.dimension() else {
            return Ok((None, "no unit (a stage label)".into()));
        };
        let label = &labels[index];
        for (column, unit) in &opts.units {
            if find(column, labels, "--unit", (path, header_line))? == index {
                return self
                    .check(header_line, index, unit.symbol, dimension)
                    .map(|u| (Some(u), format!("unit `{}` from --unit/sidecar", u.symbol)));
            }
        }
        let from_row = layout.units_row.as_ref().and_then(|(line, cells)| {
            cells
                .get(index)
                .and_then(|c| unit_text(c))
                .map(|u| (*line, u, "units row"))
        });
        let from_header = split_name_unit(label).1.map(|u| (header_line, u, "header"));
        match from_row.or(from_header) {
            Some((line, text, place)) => self
                .check(line, index, &text, dimension)
                .map(|u| (Some(u), format!("unit `{}` from the {place}", u.symbol))),
            None if matches!(dimension, Dimension::Strain | Dimension::Time) => {
                let unit = Unit::si(dimension);
                warnings.push(format!(
                    "column `{label}` has no unit; read in {}",
                    unit.symbol
                ));
                Ok((
                    Some(unit),
                    format!("no unit given: read in {}", unit.symbol),
                ))
            }
            None => Err(Error::parse(
                path,
                Some(header_line),
                Some(index + 1),
                format!(
                    "column `{label}` ({channel}) has no unit; give one with --unit '{index}=UNIT'"
                ),
            )),
        }
    }

    /// Parses a unit and checks its dimension, naming the column on failure.
    fn check(&self, line: usize, index: usize, text: &str, dim: Dimension) -> Result<Unit> {
        let (path, label) = (self.path, &self.labels[index]);
        let unit = Unit::parse(text).map_err(|e| {
            Error::parse(
                path,
                Some(line),
                Some(index + 1),
                format!("column `{label}`: {e}"),
            )
        })?;
        if unit.dimension != dim {
            return Err(Error::parse(
                path,
                Some(line),
                Some(index + 1),
                format!(
                    "column `{label}`: unit `{}` is a {}, but this channel needs a {dim}",
                    unit.symbol, unit.dimension
                ),
            ));
        }
        Ok(unit)
    }
}
