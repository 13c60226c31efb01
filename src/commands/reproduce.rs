//! `gearscope reproduce`: the paper's statements beside what gearscope computes, as one
//! Markdown file (the statements and the comparison: the library's [`gearscope::reproduce`]).

use crate::cli::ReproduceArgs;
use anyhow::{Context, Result};
use gearscope_core::files::check_writable;
use std::process::ExitCode;

/// `gearscope reproduce`: the comparison with the paper, written as one Markdown file.
pub(crate) fn reproduce(a: ReproduceArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let policy = a.output.policy();
    check_writable(&a.out, policy)?;
    let start = std::time::Instant::now();
    let reports = gearscope::reproduce::compare(&p, a.quality)?;
    let quality = match a.quality {
        gearscope::figures::Quality::Paper => "paper",
        gearscope::figures::Quality::Draft => "draft",
    };
    let command = if a.params.is_default() {
        format!("gearscope reproduce --quality {quality}")
    } else {
        format!("gearscope reproduce --quality {quality} (with other parameters)")
    };
    let text = gearscope::reproduce::markdown(&reports, a.quality, &command, a.params.is_default());
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    gearscope_core::files::write_file(&a.out, policy, |w| w.write_all(text.as_bytes()))?;
    let rows: Vec<_> = reports.iter().flat_map(|r| &r.rows).collect();
    let agree = rows
        .iter()
        .filter(|r| r.verdict == gearscope::reproduce::Verdict::Agree)
        .count();
    eprintln!(
        "{} statements, {agree} agree, in {:.1} s -> {}",
        rows.len(),
        start.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
