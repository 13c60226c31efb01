//! `gearscope merge`: joins the shards of a map ([`super::map`]) into map.csv, map.json and the
//! figures, or those of a sweep ([`super::sweep`]) into its files.

use super::map::{merge_dir, SPEC_FILE};
use super::sweep::{merge_sweep, shards_dir, SWEEP_SPEC_FILE};
use crate::cli::MergeArgs;
use anyhow::{bail, Result};
use std::process::ExitCode;

pub(crate) fn merge(a: MergeArgs) -> Result<ExitCode> {
    // One canonical place: `./s/../s` finds `s.shards` whether or not `s` exists yet.
    let dir = gearscope_core::files::canonical_path(&a.dir)?;
    // A map directory, a sweep's shard directory, or a sweep's output (its shards beside it).
    let diverged = if dir.join(SPEC_FILE).exists() {
        merge_dir(&dir, a.no_figures)?
    } else if dir.join(SWEEP_SPEC_FILE).exists() {
        merge_sweep(&dir)?
    } else if shards_dir(&dir).join(SWEEP_SPEC_FILE).exists() {
        merge_sweep(&shards_dir(&dir))?
    } else {
        bail!(
            "{} holds no map ({SPEC_FILE}) and no sweep shards ({SWEEP_SPEC_FILE})",
            a.dir.display()
        );
    };
    Ok(if diverged > 0 {
        ExitCode::from(crate::EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    })
}
