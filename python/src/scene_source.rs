//! Where a scene comes from: a file, TOML text, or JSON text (a Python dict passed
//! through `json.dumps`) turned into TOML text. Parsing and validation are the
//! library's own ([`sph_op::scene::parse_scene`], [`sph_op::scene::load_scene`]), so
//! every error names the same key path as `sph-op step`.

use crate::errors::{to_py, SphOpError};
use pyo3::prelude::*;
use sph_op::scene::{load_scene, parse_scene, Scene, DEFAULT_SCENE};
use std::path::{Path, PathBuf};

/// A scene to load, as the Python layer passes it.
#[derive(Debug, Clone)]
pub enum SceneSource {
    /// A TOML file.
    File(PathBuf),
    /// TOML text; `origin` names it in error messages.
    Text {
        /// The TOML.
        toml: String,
        /// Its name in messages, e.g. `<TOML string>`.
        origin: String,
    },
    /// The embedded default scene of `sph-op step`.
    Default,
}

impl SceneSource {
    /// Parses and validates the scene (relative file names inside TOML text resolve
    /// against the current directory, inside a file against the file's folder).
    pub fn load(&self) -> sph_op::Result<Scene> {
        match self {
            SceneSource::File(p) => load_scene(p),
            SceneSource::Text { toml, origin } => parse_scene(toml, origin, Path::new(".")),
            SceneSource::Default => {
                parse_scene(DEFAULT_SCENE, "<embedded default scene>", Path::new("."))
            }
        }
    }

    /// The files the run reads (none may lie inside its output folder).
    pub fn inputs(&self) -> Vec<PathBuf> {
        match self {
            SceneSource::File(p) => vec![p.clone()],
            _ => Vec::new(),
        }
    }
}

/// TOML text of a scene given as JSON text (from a Python dict).
///
/// `json` must hold a JSON object; it is read with serde_json and written with the
/// `toml` crate, so integers stay integers, floats floats, lists arrays and lists of
/// objects arrays of tables. JSON `null` has no TOML form and is refused.
#[pyfunction]
pub fn toml_from_json(json: &str) -> PyResult<String> {
    let value: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| SphOpError::new_err(format!("scene dict: not valid JSON: {e}")))?;
    if !value.is_object() {
        return Err(SphOpError::new_err(
            "scene dict: the scene must be a mapping of keys to values",
        ));
    }
    toml::to_string(&value).map_err(|e| {
        SphOpError::new_err(format!(
            "scene dict: cannot be written as TOML ({e}); a value is None or of a type \
             TOML has no form for"
        ))
    })
}

/// Loads `source` into a validated scene, or the `SphOpError` of its first problem.
pub fn load(source: &SceneSource) -> PyResult<Scene> {
    source.load().map_err(to_py)
}
