//! `gearscope params`: prints the parameter file (the built-in default, or the one given,
//! validated).

use crate::cli::ParamArgs;
use anyhow::Result;
use gearscope_core::params::DEFAULT_PARAMS_TOML;
use std::process::ExitCode;

pub(crate) fn print_params(a: ParamArgs) -> Result<ExitCode> {
    if a.params.is_none() && a.set.is_empty() {
        print!("{DEFAULT_PARAMS_TOML}");
    } else {
        print!("{}", a.load()?.to_toml_string());
    }
    Ok(ExitCode::SUCCESS)
}
