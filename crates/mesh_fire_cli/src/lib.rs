//! The `mesh-fire` command-line tool as a library: mesh loading, argument values and the
//! subcommands, so integration tests and other tools can call them directly.
//!
//! The command-line contract is `docs/cli.md` at the repository's root; `main.rs` only
//! parses arguments and turns every error into the one line `mesh-fire: error: …`.

pub mod burn;
pub mod load;
pub mod progress;
pub mod spec;
pub mod trace;

use std::path::Path;

use anyhow::{Context, Result};
use mesh_fire::Surface;

/// Loads a mesh file and builds its surface; defects go to `warn` as one line.
pub fn load_surface(path: &Path, warn: impl FnOnce(&str)) -> Result<Surface> {
    let mesh = load::load_mesh(path)?;
    let surface = Surface::from_mesh(&mesh).with_context(|| format!("{}", path.display()))?;
    if let Some(w) = surface.diagnostics().warning() {
        warn(&format!("{}: {w}", path.display()));
    }
    Ok(surface)
}

/// Writes `value` as JSON to `path` (only called once everything succeeded, so a failed
/// run leaves no output file). The text goes to a temporary file beside it first, renamed
/// over `path` once complete: a run killed while writing leaves the old file or none, never
/// half of one. `-` writes to standard output instead (a line).
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string(value)?;
    if path.as_os_str() == "-" {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        return writeln!(out, "{text}")
            .and_then(|()| out.flush())
            .context("cannot write to standard output");
    }
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = std::path::PathBuf::from(partial);
    let written = std::fs::write(&partial, text).and_then(|()| std::fs::rename(&partial, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written.with_context(|| format!("cannot write {}", path.display()))
}
