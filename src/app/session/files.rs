//! What the export and parameter-file panels keep: the exports asked for, the parameter
//! file's path as typed, and the question whether to overwrite it.

use crate::app::state::ExportRequest;
use std::path::PathBuf;

/// Exports asked for, done after the UI pass with the GPU at hand.
#[derive(Default)]
pub(crate) struct ExportState {
    /// From the buttons and keys (a failure is a message).
    pub(crate) requests: Vec<ExportRequest>,
    /// From a script (a failure fails the run).
    pub(crate) scripted: Vec<ExportRequest>,
}

pub(crate) struct ParamFileState {
    pub(crate) path_text: String,
    /// The file that a save found there, waiting for "overwrite" or "keep the file".
    pub(crate) confirm_overwrite: Option<PathBuf>,
}
