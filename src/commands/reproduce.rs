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
    if let Some(out) = &a.out {
        check_writable(out, policy)?;
    }
    let start = std::time::Instant::now();
    // The core's advice on a run too large names other commands' flags.
    let reports = gearscope::reproduce::compare(&p, a.quality).map_err(|e| {
        e.with_advice(
            "--quality draft, or other parameters",
            "--quality draft, or other parameters",
        )
    })?;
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
    let written_to = match &a.out {
        Some(out) => {
            gearscope_core::files::write_file(out, policy, |w| w.write_all(text.as_bytes()))?;
            out.display().to_string()
        }
        None => {
            use std::io::Write;
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(text.as_bytes())
                .and_then(|_| stdout.flush())
                .context("writing the report to standard output")?;
            "standard output".into()
        }
    };
    let rows: Vec<_> = reports.iter().flat_map(|r| &r.rows).collect();
    let agree = rows
        .iter()
        .filter(|r| r.verdict == gearscope::reproduce::Verdict::Agree)
        .count();
    eprintln!(
        "{} statements, {agree} agree, in {:.1} s -> {}",
        rows.len(),
        start.elapsed().as_secs_f64(),
        written_to
    );
    // A statement whose run diverged has no finding and no verdict: named, and exit 3.
    let diverged: Vec<_> = rows
        .iter()
        .filter(|r| r.verdict == gearscope::reproduce::Verdict::Diverged)
        .collect();
    if !diverged.is_empty() {
        for r in &diverged {
            eprintln!("not compared: {}: {}", r.statement, r.gearscope);
        }
        eprintln!(
            "{} of {} statements not compared: a run they read diverged",
            diverged.len(),
            rows.len()
        );
        return Ok(ExitCode::from(crate::EXIT_DIVERGED));
    }
    Ok(ExitCode::SUCCESS)
}
