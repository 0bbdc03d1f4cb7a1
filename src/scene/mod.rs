//! Scene descriptions (serde/TOML) and their builders. A scene file names its `kind`;
//! [`run_scene_file`] reads it, dispatches on the kind and writes the outputs. Kinds:
//! `free` (explicit particles, bonds and walls: [`free`]); `triaxial` (the triaxial test:
//! [`triaxial`]). [`simulate`] runs either.

pub mod free;
pub mod material;
pub mod memory;
mod output;
pub mod packing;
pub mod triaxial;

pub use output::SceneSummary;

use crate::error::{Error, Result};
use crate::progress::Observer;
use std::path::Path;

/// What [`simulate`] ran, by scene kind.
#[derive(Debug, Clone)]
pub enum SceneOutcome {
    /// A `free` scene's summary.
    Free(Box<SceneSummary>),
    /// A `triaxial` scene's summary.
    Triaxial(Box<triaxial::TriaxialSummary>),
}

/// Reads the scene at `path`, dispatches on its `kind` and writes its outputs into `out`
/// (created if needed): `free` as [`run_scene_file`], `triaxial` as [`triaxial::run_file`]
/// with `options`. A `free` scene refuses the triaxial options (fidelity override, rate
/// check); it reports its steps to `options.observer`.
pub fn simulate(path: &Path, out: &Path, options: &triaxial::RunOptions) -> Result<SceneOutcome> {
    let (text, kind) = read_kind(path)?;
    match kind.as_str() {
        "triaxial" => triaxial::run_file(path, &text, out, options)
            .map(|s| SceneOutcome::Triaxial(Box::new(s))),
        _ if options.fidelity.is_some() || options.check_rate => Err(Error::parse(
            path,
            None,
            None,
            format!(
                "a `{kind}` scene has no fidelity settings or strain rate (they apply to triaxial scenes)"
            ),
        )),
        _ => run_free(path, &text, &kind, out, options.observer)
            .map(|s| SceneOutcome::Free(Box::new(s))),
    }
}

/// Reads the `free` scene at `path`, runs it and writes `history.csv`, `contacts.csv`,
/// `cracks.csv` and `summary.json` into `out` (created if needed), reporting its steps to
/// `observer`. Other kinds are refused (use [`simulate`]).
pub fn run_scene_file(path: &Path, out: &Path, observer: &dyn Observer) -> Result<SceneSummary> {
    let (text, kind) = read_kind(path)?;
    run_free(path, &text, &kind, out, observer)
}

/// The file's text and its `kind`.
fn read_kind(path: &Path) -> Result<(String, String)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| Error::toml(path, &text, &e))?;
    let kind = match table.get("kind") {
        Some(toml::Value::String(k)) => k.clone(),
        Some(_) => return Err(Error::parse(path, None, None, "`kind` must be a string")),
        None => {
            return Err(Error::parse(
                path,
                None,
                None,
                "missing `kind` (e.g. kind = \"free\")",
            ));
        }
    };
    Ok((text, kind))
}

fn run_free(
    path: &Path,
    text: &str,
    kind: &str,
    out: &Path,
    observer: &dyn Observer,
) -> Result<SceneSummary> {
    match kind {
        "free" => {
            let scene: free::FreeScene =
                toml::from_str(text).map_err(|e| Error::toml(path, text, &e))?;
            free::run(&scene, path, out, observer)
        }
        other => Err(Error::parse(
            path,
            None,
            None,
            format!("unknown scene kind `{other}` (known: free, triaxial)"),
        )),
    }
}
