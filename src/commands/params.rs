//! `gearscope params`: prints the parameter file (the built-in default, or the one given,
//! validated).

use crate::cli::ParamArgs;
use anyhow::Result;
use gearscope_core::params::{DEFAULT_PARAMS_TOML, PRESETS};
use std::process::ExitCode;

pub(crate) fn print_params(a: ParamArgs) -> Result<ExitCode> {
    // A built-in set unchanged is printed as it is written, with its comments.
    let preset = PRESETS
        .iter()
        .find(|(name, _)| a.preset.as_deref() == Some(*name));
    if a.is_default() {
        print!("{DEFAULT_PARAMS_TOML}");
    } else if let (Some((_, text)), None, true) = (preset, &a.params, a.set.is_empty()) {
        print!("{text}");
    } else {
        print!("{}", a.load()?.to_toml_string());
    }
    Ok(ExitCode::SUCCESS)
}
