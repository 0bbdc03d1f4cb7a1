//! Scene descriptions (serde/TOML) and their builders. A scene file names its `kind`;
//! [`run_scene_file`] reads it, dispatches on the kind and writes the outputs. Kinds:
//! `free` (explicit particles, bonds and walls: [`free`]); `triaxial` (the triaxial test:
//! [`triaxial`], being built).

pub mod free;
mod output;
mod toml_error;
pub mod triaxial;

pub use output::SceneSummary;

use crate::error::{Error, Result};
use std::path::Path;

/// Reads the scene at `path`, runs it and writes `history.csv`, `contacts.csv`, `cracks.csv`
/// and `summary.json` into `out` (created if needed). `progress` shows a progress bar.
pub fn run_scene_file(path: &Path, out: &Path, progress: bool) -> Result<SceneSummary> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| toml_error::convert(path, &text, &e))?;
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
    match kind.as_str() {
        "free" => {
            let scene: free::FreeScene =
                toml::from_str(&text).map_err(|e| toml_error::convert(path, &text, &e))?;
            free::run(&scene, path, out, progress)
        }
        other => Err(Error::parse(
            path,
            None,
            None,
            format!("unknown scene kind `{other}` (known: free)"),
        )),
    }
}
