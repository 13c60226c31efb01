//! The app's files: fresh export names that never overwrite, the remembered window state,
//! parameter files.

use super::state::*;
use gearscope_core::files::{reserve_fresh, write_file, FileError, WritePolicy};
use gearscope_core::params::Params;
use std::path::{Path, PathBuf};

/// `dir/stem.ext` if free, else the first free `dir/stem-N.ext` (N = 1, 2, …), reserved by
/// creating it exclusively: exports never overwrite a file, even with two windows exporting
/// into one folder at once.
pub fn fresh_path(dir: &Path, stem: &str, ext: &str) -> Result<PathBuf, FileError> {
    let mut set = reserve_fresh(dir, stem, &[ext])?;
    Ok(set.remove(0))
}

/// Paths of one export set sharing one stem (PNG plus CSV beside it), all reserved: the number
/// is chosen so that none of the files existed.
pub fn fresh_export_set(dir: &Path, stem: &str, exts: &[&str]) -> Result<Vec<PathBuf>, FileError> {
    reserve_fresh(dir, stem, exts)
}

/// Where the window state lives: `$XDG_CONFIG_HOME/gearscope/window-state.json`, else
/// `~/.config/gearscope/window-state.json`; None without either variable.
pub fn state_file_path() -> Option<PathBuf> {
    state_file_path_from(
        std::env::var_os("XDG_CONFIG_HOME").map(PathBuf::from),
        std::env::var_os("HOME").map(PathBuf::from),
    )
}

pub fn state_file_path_from(xdg: Option<PathBuf>, home: Option<PathBuf>) -> Option<PathBuf> {
    let base = xdg
        .filter(|p| p.is_absolute())
        .or_else(|| home.map(|h| h.join(".config")))?;
    Some(base.join("gearscope").join("window-state.json"))
}

/// Loads the remembered state; a missing file gives the defaults, a corrupt one the defaults
/// and a message saying why (never an error: the app must start).
pub fn load_state(path: &Path) -> (AppState, Option<String>) {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return (AppState::default(), None),
        Err(e) => {
            return (
                AppState::default(),
                Some(format!(
                    "cannot read {}: {e}; using defaults",
                    path.display()
                )),
            )
        }
    };
    match serde_json::from_str::<AppState>(&text) {
        Ok(mut s) => {
            let fixed = s.sanitize();
            let msg =
                (!fixed.is_empty()).then(|| format!("{}: {}", path.display(), fixed.join("; ")));
            (s, msg)
        }
        Err(e) => (
            AppState::default(),
            Some(format!(
                "{} is not a valid window-state file ({e}); using defaults",
                path.display()
            )),
        ),
    }
}

/// Saves the state atomically (creating the folder).
pub fn save_state(path: &Path, state: &AppState) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let text = serde_json::to_string_pretty(state).map_err(std::io::Error::other)?;
    // The app's own state file: replaced on every save.
    write_file(path, WritePolicy { force: true }, |w| {
        w.write_all(text.as_bytes())
    })
    .map_err(std::io::Error::other)
}

/// Saves the parameter file atomically. Refuses to replace an existing file unless
/// `overwrite` (the UI asks first).
pub fn save_params(path: &Path, params: &Params, overwrite: bool) -> Result<(), FileError> {
    let text = params.to_toml_string();
    write_file(path, WritePolicy { force: overwrite }, |w| {
        w.write_all(text.as_bytes())
    })
}
