//! `gearscope gui` (the default command): the interactive window.

use crate::cli::GuiArgs;
use anyhow::{bail, Context, Result};
use gearscope_core::files::check_writable;
use std::process::ExitCode;

/// `gearscope gui`: the window, with the remembered state unless automated or told not to.
pub(crate) fn gui(a: GuiArgs) -> Result<ExitCode> {
    use gearscope::app::script::{check_script, parse_script};
    use gearscope::app::state::{load_state, state_file_path};
    let automated = a.frames.is_some() || a.bench_ui;
    if a.screenshot.is_some() && a.frames.is_none() {
        bail!("--screenshot needs --frames N (the screenshot is taken after the last frame)");
    }
    // The screenshot is PNG: a name that says another format would hold the wrong bytes.
    if let Some(path) = &a.screenshot {
        let png = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if !png {
            bail!(
                "--screenshot {}: the screenshot is written as PNG: name a .png file",
                path.display()
            );
        }
    }
    if a.frames == Some(0) {
        bail!("--frames = 0 is out of range: allowed 1 or more");
    }
    let state_file = if a.no_state { None } else { state_file_path() };
    let mut messages = Vec::new();
    let (mut state, msg) = match (&state_file, automated) {
        // Automated runs start from the defaults so that they are reproducible.
        (Some(path), false) => load_state(path),
        _ => (Default::default(), None),
    };
    messages.extend(msg);
    if a.params.params.is_some() || a.params.preset.is_some() || !a.params.set.is_empty() {
        // A reduced set (`--preset ks1990`) brings its own Ω, step and sweep; the remembered
        // gear pair's are kept aside, not applied to it.
        state.use_params(a.params.load()?);
        if let Some(p) = &a.params.params {
            state.last_params_file = Some(p.clone());
        }
    }
    if let Some(w) = a.omega {
        let speed = gearscope::app::state::speed_quantity(&state.params);
        state
            .set_slider(speed, w)
            .map_err(|e| anyhow::anyhow!("--omega: {e}"))?;
    }
    if a.bench_ui {
        state.layout.window_size_px = [1280, 800];
    }
    let script = a
        .script
        .iter()
        .map(|s| parse_script(s))
        .collect::<Result<Vec<_>, _>>()?;
    check_script(&state, &script).context("--script")?;
    if let Some(frames) = a.frames {
        if let Some(late) = script.iter().find(|s| s.frame >= frames) {
            bail!(
                "--script: frame={} is never reached: --frames {frames} runs frames 0 to {}",
                late.frame,
                frames.saturating_sub(1)
            );
        }
    }
    let write_policy = a.output.policy();
    if let Some(path) = &a.screenshot {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        check_writable(path, write_policy)?;
    }
    let opts = gearscope::app::GuiOptions {
        state,
        state_file: if automated { None } else { state_file },
        frames: a.frames,
        screenshot: a.screenshot,
        script,
        bench: a.bench_ui,
        messages,
        write_policy,
    };
    if let Some(report) = gearscope::app::run(opts)? {
        print!("{report}");
    }
    Ok(ExitCode::SUCCESS)
}
