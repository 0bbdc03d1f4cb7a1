//! A study's plan: its axes, its points (the base scene with each combination of axis values
//! set, resolved, the preset applied), and its runs (every point at every packing seed).
//! `plan.json` in the output folder is the plan; a run needs nothing else, on this machine or
//! on a cluster node.

use super::file::{AxisFile, StudyFile};
use crate::error::{Error, Result};
use crate::scene::triaxial::fidelity::{Fidelity, Preset};
use crate::scene::triaxial::spec::{TriaxialFile, TriaxialSpec};
use serde::{Deserialize, Serialize};
use std::path::Path;
use toml::{Table, Value};

/// One swept axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Name, as in the study file.
    pub name: String,
    /// Unit of `x` as the values were written (`in`, `psi`; empty for plain numbers).
    pub unit: String,
    /// Whether `x` holds the values (numbers) or only their positions (words, variants).
    pub numeric: bool,
    /// Label of each level.
    pub labels: Vec<String>,
    /// Position of each level: the value in `unit` when numeric, else 0, 1, 2...
    pub x: Vec<f64>,
}

/// One point: a combination of axis levels and the scene it gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Level of each axis (index into its labels).
    pub levels: Vec<usize>,
    /// The point's resolved scene, every edit and the preset applied (its seed is the base's).
    pub spec: TriaxialSpec,
}

/// One run: a point at one packing seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// Index in [`Plan::runs`].
    pub index: usize,
    /// Index in [`Plan::points`].
    pub point: usize,
    /// Packing seed.
    pub seed: u64,
    /// Content hash of everything the run depends on (resolved scene and seed), hex.
    pub hash: String,
}

/// The plan of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The study's name.
    pub name: String,
    /// What it reproduces.
    pub title: String,
    /// The fidelity preset's name, if any.
    pub preset: Option<String>,
    /// The axes.
    pub axes: Vec<Axis>,
    /// The points, first axis outermost.
    pub points: Vec<Point>,
    /// The runs, point by point, seeds in order.
    pub runs: Vec<Run>,
}

impl Plan {
    /// The resolved spec of `run`: its point's at its seed.
    pub fn spec(&self, run: &Run) -> TriaxialSpec {
        let mut spec = self.points[run.point].spec.clone();
        spec.seed = run.seed;
        spec
    }

    /// A plan of one run of `spec` at `seed` (a calibration's evaluation on a backend).
    pub fn single(name: &str, spec: TriaxialSpec, seed: u64) -> Plan {
        let hash = run_hash(&spec, seed);
        Plan {
            name: name.to_string(),
            title: String::new(),
            preset: None,
            axes: Vec::new(),
            points: vec![Point {
                levels: Vec::new(),
                spec,
            }],
            runs: vec![Run {
                index: 0,
                point: 0,
                seed,
                hash,
            }],
        }
    }

    /// The points grouped by the levels of every axis but `axis`: each group holds the points
    /// along `axis` at one combination of the others, in level order.
    pub fn slices(&self, axis: usize) -> Vec<Vec<usize>> {
        let others = |p: usize| {
            let mut l = self.points[p].levels.clone();
            l.remove(axis);
            l
        };
        let mut slices: Vec<Vec<usize>> = Vec::new();
        for p in 0..self.points.len() {
            match slices.iter_mut().find(|s| others(s[0]) == others(p)) {
                Some(s) => s.push(p),
                None => slices.push(vec![p]),
            }
        }
        slices
    }

    /// `axis=label, ...` of a point's levels on every axis but `skip` (empty for one axis).
    pub fn slice_label(&self, point: usize, skip: usize) -> String {
        let levels = &self.points[point].levels;
        self.axes
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != skip)
            .map(|(i, a)| format!("{}={}", a.name, a.labels[levels[i]]))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// `axis=label, axis=label` of a point.
    pub fn point_label(&self, point: usize) -> String {
        let levels = &self.points[point].levels;
        self.axes
            .iter()
            .zip(levels)
            .map(|(a, &l)| format!("{}={}", a.name, a.labels[l]))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Reads the study file at `path` and builds its plan. Errors name the file and the field.
pub fn load(path: &Path) -> Result<(StudyFile, Plan)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let file: StudyFile = toml::from_str(&text).map_err(|e| Error::toml(path, &text, &e))?;
    let name = file.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map_or("study".into(), |s| s.to_string_lossy().into_owned())
    });
    let dir = path.parent().unwrap_or(Path::new("."));
    let plan = build(&file, name, &base_table(dir, &file)?)?;
    Ok((file, plan))
}

/// The base scene with `materials_from` and `[set]` applied.
fn base_table(dir: &Path, file: &StudyFile) -> Result<Table> {
    let scene = dir.join(&file.scene);
    let mut table = read_table(&scene)?;
    for (name, source) in &file.materials_from {
        let source = dir.join(source);
        let material = read_table(&source)?
            .get("materials")
            .and_then(|m| m.get(name))
            .cloned()
            .ok_or_else(|| {
                Error::parameter(
                    format!("materials_from.{name}"),
                    format!("{} defines no material `{name}`", source.display()),
                )
            })?;
        set_path(&mut table, &format!("materials.{name}"), material)
            .map_err(|m| Error::parameter(format!("materials_from.{name}"), m))?;
    }
    for (path, value) in &file.set {
        set_path(&mut table, path, value.clone())
            .map_err(|m| Error::parameter(format!("set.\"{path}\""), m))?;
    }
    Ok(table)
}

fn read_table(path: &Path) -> Result<Table> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    toml::from_str(&text).map_err(|e| Error::toml(path, &text, &e))
}

/// The plan of `file` over the base scene `base`.
fn build(file: &StudyFile, name: String, base: &Table) -> Result<Plan> {
    if file.axes.is_empty() {
        return Err(Error::parameter("axes", "a study needs at least one axis"));
    }
    if file.packings == 0 {
        return Err(Error::parameter("packings", "must be at least 1"));
    }
    let base_spec = resolve_point(base, "the base scene")?;
    if base_spec.packing.is_some() {
        return Err(Error::parameter(
            "scene",
            "the base scene reads its packing from a file; a study draws a packing per seed (remove specimen.packing)",
        ));
    }
    let mut axes = Vec::new();
    let mut edits = Vec::new();
    for (i, a) in file.axes.iter().enumerate() {
        let (axis, levels) = axis(a, i)?;
        axes.push(axis);
        edits.push(levels);
    }
    let mut set_paths: Vec<&str> = file.set.keys().map(String::as_str).collect();
    set_paths.extend(edits.iter().flatten().flatten().map(|(p, _)| p.as_str()));
    let (preset, fidelity) = preset_fidelity(file.fidelity.as_deref(), &set_paths)?;
    let mut plan = Plan {
        name,
        title: file.title.clone(),
        preset,
        axes,
        points: Vec::new(),
        runs: Vec::new(),
    };
    for levels in combinations(&edits.iter().map(Vec::len).collect::<Vec<_>>()) {
        let mut table = base.clone();
        for (axis, &level) in levels.iter().enumerate() {
            for (path, value) in &edits[axis][level] {
                set_path(&mut table, path, value.clone())
                    .map_err(|m| Error::parameter(format!("axes[{axis}] `{path}`"), m))?;
            }
        }
        let label = levels
            .iter()
            .zip(&plan.axes)
            .map(|(&l, a)| format!("{}={}", a.name, a.labels[l]))
            .collect::<Vec<_>>()
            .join(", ");
        let spec = keep_porosity(&mut table, &base_spec, &label)?;
        let spec = fidelity
            .apply(&spec)
            .map_err(|e| Error::parameter(format!("point {label}"), e.to_string()))?;
        plan.points.push(Point { levels, spec });
    }
    let seed0 = base_spec.seed;
    for point in 0..plan.points.len() {
        for k in 0..file.packings as u64 {
            let index = plan.runs.len();
            let seed = seed0 + k;
            let hash = run_hash(&plan.points[point].spec, seed);
            plan.runs.push(Run {
                index,
                point,
                seed,
                hash,
            });
        }
    }
    Ok(plan)
}

/// Every combination of levels for axes of `sizes` levels, the first axis outermost.
fn combinations(sizes: &[usize]) -> Vec<Vec<usize>> {
    sizes.iter().fold(vec![Vec::new()], |acc, &n| {
        acc.iter()
            .flat_map(|prefix| {
                (0..n).map(move |l| {
                    let mut next = prefix.clone();
                    next.push(l);
                    next
                })
            })
            .collect()
    })
}

/// The edits of each level of an axis: (path, value) pairs.
type Levels = Vec<Vec<(String, Value)>>;

/// Resolves `[[axes]]` entry `i`: its levels' labels, positions and edits.
fn axis(a: &AxisFile, i: usize) -> Result<(Axis, Levels)> {
    let field = |f: &str| format!("axes[{i}].{f}");
    let (labels, levels): (Vec<String>, Levels) = match (&a.path, a.variants.is_empty()) {
        (Some(path), true) => {
            if a.values.is_empty() {
                return Err(Error::parameter(field("values"), "give at least one value"));
            }
            let labels = match &a.labels {
                Some(l) if l.len() != a.values.len() => {
                    return Err(Error::parameter(
                        field("labels"),
                        format!("{} labels for {} values", l.len(), a.values.len()),
                    ));
                }
                Some(l) => l.clone(),
                None => a.values.iter().map(value_label).collect(),
            };
            let levels = a
                .values
                .iter()
                .map(|v| vec![(path.clone(), v.clone())])
                .collect();
            (labels, levels)
        }
        (None, false) => (
            a.variants.iter().map(|v| v.label.clone()).collect(),
            a.variants
                .iter()
                .map(|v| v.set.iter().map(|(p, x)| (p.clone(), x.clone())).collect())
                .collect(),
        ),
        _ => {
            return Err(Error::parameter(
                field("path"),
                "give either `path` with `values`, or `variants`",
            ));
        }
    };
    let numbers = if a.path.is_some() {
        numeric_values(&a.values)
    } else {
        let x: Option<Vec<f64>> = a.variants.iter().map(|v| v.x).collect();
        x.map(|x| (a.unit.clone(), x))
    };
    let (numeric, unit, x) = match numbers {
        Some((unit, x)) => (true, unit, x),
        None => (
            false,
            String::new(),
            (0..labels.len()).map(|k| k as f64).collect(),
        ),
    };
    let axis = Axis {
        name: a.name.clone(),
        unit,
        numeric,
        labels,
        x,
    };
    Ok((axis, levels))
}

/// A value as a label: strings without quotes, arrays joined by `/`.
fn value_label(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Array(items) => items.iter().map(value_label).collect::<Vec<_>>().join("/"),
        other => other.to_string(),
    }
}

/// The values as numbers in one unit: plain numbers, or quantities that all carry the same
/// unit text (`"0.5 in"`); `None` otherwise.
fn numeric_values(values: &[Value]) -> Option<(String, Vec<f64>)> {
    let mut unit: Option<String> = None;
    let mut x = Vec::new();
    for v in values {
        let (number, this_unit) = match v {
            Value::Integer(n) => (*n as f64, String::new()),
            Value::Float(f) => (*f, String::new()),
            Value::String(s) => {
                let (number, rest) = crate::units::split_number(s.trim());
                (number.parse().ok()?, rest.trim().to_string())
            }
            _ => return None,
        };
        if unit.get_or_insert_with(|| this_unit.clone()) != &this_unit {
            return None;
        }
        x.push(number);
    }
    Some((unit.unwrap_or_default(), x))
}

/// The preset's overrides minus the fields the study sets (`paths`), so an axis over the
/// strain rate is not overridden by the preset's rate.
fn preset_fidelity(name: Option<&str>, paths: &[&str]) -> Result<(Option<String>, Fidelity)> {
    let Some(name) = name else {
        return Ok((None, Fidelity::default()));
    };
    let mut f = name.parse::<Preset>()?.fidelity();
    let sets = |prefix: &str| paths.iter().any(|p| p.starts_with(prefix));
    if sets("loading.strain_rate") {
        // A study of the rate shears at the constant rates it sets.
        f.strain_rate = None;
        f.adaptive_rate = None;
    }
    if sets("loading.adaptive_rate") {
        f.adaptive_rate = None;
    }
    if ["specimen.radius", "specimen.particles", "specimen.porosity"]
        .iter()
        .any(|p| sets(p))
    {
        f.resolution = None;
    }
    if sets("numerics.damping") {
        f.damping = None;
    }
    if sets("numerics.density_scale") {
        f.density_scale = None;
    }
    if sets("numerics.timestep_safety") {
        f.timestep_safety = None;
    }
    if sets("loading.lateral") {
        f.lateral = None;
    }
    Ok((Some(name.to_string()), f))
}

/// Parses and validates a point's scene table.
fn resolve_point(table: &Table, label: &str) -> Result<TriaxialSpec> {
    let file: TriaxialFile = Value::Table(table.clone())
        .try_into()
        .map_err(|e: toml::de::Error| Error::parameter(label, e.message()))?;
    file.resolve()
        .map_err(|e| Error::parameter(label, e.to_string()))
}

/// Keeps the base scene's porosity where a point changes the specimen's size or radii and
/// the base gives a particle count: the count is replaced by the base's porosity. Returns
/// the point's resolved spec.
fn keep_porosity(table: &mut Table, base: &TriaxialSpec, label: &str) -> Result<TriaxialSpec> {
    let spec = resolve_point(table, &format!("point {label}"))?;
    let same = spec.diameter_m == base.diameter_m
        && spec.height_m == base.height_m
        && spec.radius_range_m == base.radius_range_m;
    let specimen = table.get_mut("specimen").and_then(Value::as_table_mut);
    let Some(specimen) = specimen.filter(|s| !same && s.contains_key("particles")) else {
        return Ok(spec);
    };
    let volume = std::f64::consts::PI * (0.5 * base.diameter_m).powi(2) * base.height_m;
    let (r_min, r_max) = base.radius_range_m;
    let solid =
        base.particles as f64 * crate::scene::triaxial::spec::mean_sphere_volume(r_min, r_max);
    specimen.remove("particles");
    specimen.insert("porosity".into(), Value::Float(1.0 - solid / volume));
    resolve_point(table, &format!("point {label}"))
}

/// Sets `path` (`a.b`, `layers[1].thickness`) in `table` to `value`, creating tables on the
/// way; an error says which segment does not fit.
pub fn set_path(table: &mut Table, path: &str, value: Value) -> std::result::Result<(), String> {
    let segments: Vec<&str> = path.split('.').collect();
    let mut here = table;
    for (k, segment) in segments.iter().enumerate() {
        let (key, index) = match segment.split_once('[') {
            Some((key, rest)) => {
                let i = rest
                    .strip_suffix(']')
                    .and_then(|n| n.parse::<usize>().ok())
                    .ok_or_else(|| format!("`{segment}` is not NAME[INDEX]"))?;
                (key, Some(i))
            }
            None => (*segment, None),
        };
        if key.is_empty() {
            return Err(format!("empty segment in `{path}`"));
        }
        let last = k + 1 == segments.len();
        let slot = match index {
            None if last => {
                here.insert(key.to_string(), value);
                return Ok(());
            }
            None => here
                .entry(key.to_string())
                .or_insert_with(|| Value::Table(Table::new())),
            Some(i) => {
                let array = here
                    .get_mut(key)
                    .and_then(Value::as_array_mut)
                    .ok_or_else(|| format!("`{key}` is not an array"))?;
                let len = array.len();
                let item = array
                    .get_mut(i)
                    .ok_or_else(|| format!("`{key}` has {len} entries, no [{i}]"))?;
                if last {
                    *item = value;
                    return Ok(());
                }
                item
            }
        };
        here = slot
            .as_table_mut()
            .ok_or_else(|| format!("`{segment}` is not a table"))?;
    }
    Err(format!("empty path `{path}`"))
}

/// FNV-1a (64 bit) of the run's resolved scene (as JSON) and seed, as 16 hex digits: stable
/// across builds and machines, so a result written on a cluster node is recognised here.
fn run_hash(spec: &TriaxialSpec, seed: u64) -> String {
    let scene = serde_json::to_string(spec).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in scene.bytes().chain(seed.to_le_bytes()) {
        h ^= u64::from(byte);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_path_walks_tables_and_arrays_and_names_what_does_not_fit() {
        let mut t: Table =
            toml::from_str("[a]\nb = 1\n[[layers]]\nx = 1\n[[layers]]\nx = 2\n").unwrap();
        set_path(&mut t, "a.b", Value::Integer(5)).unwrap();
        set_path(&mut t, "c.d", Value::Integer(6)).unwrap();
        set_path(&mut t, "layers[1].x", Value::Integer(7)).unwrap();
        assert_eq!(t["a"]["b"].as_integer(), Some(5));
        assert_eq!(t["c"]["d"].as_integer(), Some(6));
        assert_eq!(t["layers"][1]["x"].as_integer(), Some(7));
        assert!(
            set_path(&mut t, "a.b.c", Value::Integer(1))
                .unwrap_err()
                .contains("`b`")
        );
        assert!(
            set_path(&mut t, "layers[2].x", Value::Integer(1))
                .unwrap_err()
                .contains("[2]")
        );
    }

    #[test]
    fn combinations_put_the_first_axis_outermost() {
        assert_eq!(
            combinations(&[2, 3]),
            vec![
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 0],
                vec![1, 1],
                vec![1, 2]
            ]
        );
    }

    #[test]
    fn quantities_with_one_unit_are_numeric_and_words_are_not() {
        let v = |s: &str| Value::String(s.into());
        assert_eq!(
            numeric_values(&[v("0.5 in"), v("2 in")]),
            Some(("in".into(), vec![0.5, 2.0]))
        );
        assert_eq!(numeric_values(&[v("0.5 in"), v("20 mm")]), None);
        assert_eq!(numeric_values(&[v("servo"), v("membrane")]), None);
        assert_eq!(
            numeric_values(&[Value::Integer(2), Value::Float(4.5)]),
            Some((String::new(), vec![2.0, 4.5]))
        );
    }

    #[test]
    fn the_hash_changes_with_the_scene_and_the_seed() {
        let file: TriaxialFile =
            toml::from_str(include_str!("../../tests/fixtures/study_tiny_scene.toml")).unwrap();
        let spec = file.resolve().unwrap();
        let h = run_hash(&spec, 1);
        assert_eq!(h, run_hash(&spec.clone(), 1));
        assert_ne!(h, run_hash(&spec, 2));
        let faster = TriaxialSpec {
            strain_rate: 2.0 * spec.strain_rate,
            ..spec.clone()
        };
        assert_ne!(h, run_hash(&faster, 1));
    }
}
