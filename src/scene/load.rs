//! Reading a scene: TOML → [`Scene`], with the key path of every error.

use super::validate::validate;
use super::Scene;
use crate::error::{Error, Result};
use std::path::Path;

/// Parses and validates scene text. `origin` names the text in errors (a file name or
/// `<embedded default>`); `base_dir` resolves relative file names inside the scene.
pub fn parse_scene(text: &str, origin: &str, base_dir: &Path) -> Result<Scene> {
    parse_scene_with(text, origin, base_dir, |_| {})
}

/// Like [`parse_scene`], with `adjust` applied between parsing and validation (the
/// command-line overrides, e.g. `--allow-unstable`, which validation must see).
pub fn parse_scene_with(
    text: &str,
    origin: &str,
    base_dir: &Path,
    adjust: impl FnOnce(&mut Scene),
) -> Result<Scene> {
    let located = |message: &str, span: Option<std::ops::Range<usize>>| match span {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("{} ({origin}, line {line})", message.trim())
        }
        None => format!("{} ({origin})", message.trim()),
    };
    // A syntax error is found before any key is read: it belongs to the top level. Its
    // message does not quote the text (e.g. `duplicate key`): the span's text is added.
    let de = toml::Deserializer::parse(text).map_err(|e| {
        let quoted = e
            .span()
            .and_then(|s| text.get(s))
            .map(str::trim)
            .filter(|s| !s.is_empty() && !s.contains('\n') && s.chars().count() <= 40);
        let message = match quoted {
            Some(q) => format!("{} at `{q}`", e.message().trim()),
            None => e.message().to_string(),
        };
        Error::scene("<top level>", located(&message, e.span()))
    })?;
    let mut scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let reason = located(inner.message(), inner.span());
        let key = if path == "." || path.is_empty() {
            "<top level>".to_string()
        } else {
            path
        };
        Error::scene(key, reason)
    })?;
    adjust(&mut scene);
    validate(&mut scene, base_dir)?;
    Ok(scene)
}

/// Reads and validates a scene file.
pub fn load_scene(path: &Path) -> Result<Scene> {
    load_scene_with(path, |_| {})
}

/// Like [`load_scene`], with `adjust` applied before validation.
pub fn load_scene_with(path: &Path, adjust: impl FnOnce(&mut Scene)) -> Result<Scene> {
    let text = crate::io::read_text_file(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    parse_scene_with(&text, &path.display().to_string(), base, adjust)
}
