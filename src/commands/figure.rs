//! `gearscope figure`: one of the paper's figures (or `all`), rendered headlessly to PNG, SVG
//! or PDF, with CSV and JSON beside it.

use crate::cli::FigureArgs;
use anyhow::{bail, Context, Result};
use gearscope_core::files::{check_distinct, check_file_name, check_writable};
use gearscope_core::params::echo_f64;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub(crate) fn figure(a: FigureArgs) -> Result<ExitCode> {
    use gearscope::figures::{
        build, render_figure, scene::SceneRenderer, FigureData, FigureError, FigureFiles,
        FigureKind, FigureSettings, ImageFormat,
    };
    let p = a.params.load()?;
    let kinds: Vec<FigureKind> = if a.name == "all" {
        FigureKind::ALL.to_vec()
    } else {
        match FigureKind::ALL.iter().find(|k| k.name() == a.name) {
            Some(k) => vec![*k],
            None => bail!(
                "unknown figure `{}`; allowed: {}, all",
                a.name,
                FigureKind::ALL
                    .iter()
                    .map(|k| k.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    };
    for (name, v, lo, hi) in [
        ("--width", a.width, 64, 8192),
        ("--height", a.height, 64, 8192),
    ] {
        if !(lo..=hi).contains(&v) {
            bail!("{name} = {v} is out of range: allowed {lo} to {hi} pixels");
        }
    }
    // Formats: --format, else the one figure's --out extension, else PNG.
    let mut formats: Vec<ImageFormat> = Vec::new();
    for f in &a.format {
        if !formats.contains(f) {
            formats.push(*f);
        }
    }
    // One figure into a file (not a directory) names its format by the extension.
    let single_file = a.name != "all" && !a.out.is_dir();
    if single_file {
        // `x.png/` names a directory: refused, not written as x.png.
        check_file_name(&a.out)?;
    }
    let out_format = single_file.then(|| ImageFormat::of_path(&a.out)).flatten();
    if single_file && out_format.is_none() {
        bail!(
            "--out {}: a figure is written as a .png, .svg or .pdf file (its .csv and .json go beside it) or into a directory",
            a.out.display()
        );
    }
    match (out_format, formats.is_empty()) {
        (Some(f), true) => formats.push(f),
        (Some(f), false) if !formats.contains(&f) => bail!(
            "--out {} is a .{} file but --format asks for {}: name a file of one of them, or a directory",
            a.out.display(),
            f.extension(),
            formats.iter().map(|f| f.extension()).collect::<Vec<_>>().join(", ")
        ),
        (None, true) => formats.push(ImageFormat::Png),
        _ => {}
    }
    let mut print = match &a.size {
        Some(text) => Some(gearscope::figures::PrintSize::parse(text, a.dpi, a.footer)?),
        // A vector figure has a physical size: the two-column one unless told (and then
        // every format of the run has it, so they share one layout).
        None if formats.iter().any(|f| f.is_vector()) => {
            if formats.contains(&ImageFormat::Png) {
                eprintln!(
                    "note: a vector format without --size: every format at two-column size (170x105mm; the PNG at 300 dpi, not --width × --height)"
                );
            }
            Some(gearscope::figures::PrintSize::parse(
                "two-column",
                a.dpi,
                a.footer,
            )?)
        }
        None => None,
    };
    if a.no_title {
        match print.as_mut() {
            Some(p) => p.title = false,
            None => bail!(
                "--no-title sets a figure for a journal's page: give --size too (one-column, two-column or WIDTHxHEIGHTmm), or a vector --format"
            ),
        }
    }
    if !(a.time.is_finite() && a.time >= 0.0) {
        bail!(
            "--time = {} is out of range: allowed a finite time >= 0 s",
            echo_f64(a.time)
        );
    }
    if !(a.exaggeration.is_finite() && (1.0..=1000.0).contains(&a.exaggeration)) {
        bail!(
            "--exaggeration = {} is out of range: allowed 1 to 1000",
            echo_f64(a.exaggeration)
        );
    }
    if let Some(n) = a.section_points {
        if !(1..=1000).contains(&n) {
            bail!("--section-points = {n} is out of range: allowed 1 to 1000 points per parameter value");
        }
    }
    let map_cells = a.map_cells.as_deref().map(parse_map_cells).transpose()?;
    if let Some(f) = a.f_max {
        if !(f.is_finite() && f > 0.0) {
            bail!(
                "--f-max = {} is out of range: allowed a finite frequency > 0 Hz",
                echo_f64(f)
            );
        }
    }
    if !(a.dt.is_finite() && a.dt > 0.0) {
        bail!(
            "--dt = {} is out of range: allowed a finite step > 0 s",
            echo_f64(a.dt)
        );
    }
    // A step longer than the mesh period at the fastest speed of the figures asked for is
    // refused now, not after the others are computed (each run checks it too).
    let omega_top = gearscope::figures::paper_sweep(&gearscope_core::params::OMEGA)
        .range
        .1;
    // Only the figures that run the gear pair take --dt (the stiffness figure runs nothing,
    // the Kahraman–Singh one its oscillator at that model's own step).
    let fastest = kinds
        .iter()
        .filter(|k| k.runs_gear_pair())
        .map(|k| {
            let sweeps_omega = k
                .axis()
                .is_some_and(|q| q.key == gearscope_core::params::OMEGA.key)
                || matches!(k, FigureKind::MapOmegaB | FigureKind::MapOmegaEr);
            if sweeps_omega {
                omega_top
            } else {
                a.omega
            }
        })
        .fold(0.0, f64::max);
    let mesh_period = std::f64::consts::TAU / (f64::from(p.gear.z1) * fastest);
    if a.dt > mesh_period {
        bail!(
            "--dt = {} is out of range: allowed a step of at most the mesh period 2π/(z1·ω) = {mesh_period:e} s at the fastest speed of these figures (ω = {} rad/s, z1 = {})",
            echo_f64(a.dt),
            echo_f64(fastest),
            p.gear.z1
        );
    }
    let policy = a.output.policy();
    // Where the files go, checked before any work: `all` writes one set (a directory, complete
    // or not at all); one figure writes NAME.<format> with NAME.csv and NAME.json beside it.
    let single_stem: Option<PathBuf> = if a.name == "all" {
        if a.out.is_dir() && !policy.force {
            bail!("{} exists: pass --force to replace it", a.out.display());
        }
        if a.out.exists() && !a.out.is_dir() {
            bail!(
                "--out {} is not a directory (figure all writes one)",
                a.out.display()
            );
        }
        None
    } else {
        let stem = if a.out.is_dir() {
            // An existing directory: the figure goes in as NAME.<format>.
            a.out.join(&a.name)
        } else {
            // Every other check has passed: the folder may be created now.
            if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            a.out.with_extension("")
        };
        let paths = FigureFiles::paths(&stem, &formats);
        let names: Vec<String> = paths
            .iter()
            .map(|p| {
                let ext = p.extension().map(|e| e.to_string_lossy().to_uppercase());
                format!("the {}", ext.unwrap_or_default())
            })
            .collect();
        let named: Vec<(&str, &Path)> = names
            .iter()
            .zip(&paths)
            .map(|(n, p)| (n.as_str(), p.as_path()))
            .collect();
        check_distinct(&named)?;
        for f in &paths {
            check_writable(f, policy)?;
        }
        Some(stem)
    };
    // The GPU only for PNG: vector figures need no adapter.
    let mut raster = if formats.contains(&ImageFormat::Png) {
        let gpu = gearscope_render::GpuContext::new_headless()?;
        if a.verbose {
            eprintln!("adapter: {}", gpu.adapter_info());
        }
        let format = gearscope_render::PassFormat::figure(gpu.recommended_sample_count());
        let renderer = SceneRenderer::new(&gpu, format, 4)?;
        Some((gpu, renderer))
    } else {
        None
    };
    let settings = FigureSettings {
        quality: a.quality,
        omega: a.omega,
        time: a.time,
        method: a.method,
        dt: a.dt,
        exaggeration: a.exaggeration,
        amplitude: if a.log_amplitude {
            gearscope::figures::AmplitudeScale::Log
        } else {
            a.amplitude
        },
        waterfall_view: a.view,
        f_max_hz: a.f_max,
        section: a.section,
        section_points: a.section_points,
        map_cells,
        lyapunov: a.lyapunov,
        print_width_mm: print.as_ref().map(|p| p.width_mm),
    };
    let mut data = FigureData::new(&p, settings);
    let start = std::time::Instant::now();
    let mut set = match single_stem {
        None => Some(gearscope_core::files::OutputSet::create(
            &a.out,
            policy,
            "figures.json",
        )?),
        Some(_) => None,
    };
    let bar = super::progress::bar(kinds.len() as u64, "figures");
    // Figures a run of which diverged: not drawn, named at the end (exit code 3).
    let mut diverged: Vec<(&str, String)> = Vec::new();
    for kind in &kinds {
        bar.set_message(kind.name());
        let t0 = std::time::Instant::now();
        let fig = match build(*kind, &mut data) {
            Ok(fig) => fig,
            Err(e @ FigureError::Diverged { .. }) => {
                diverged.push((kind.name(), e.to_string()));
                bar.inc(1);
                continue;
            }
            Err(e) => {
                // The core's advice names other commands' flags: these are the figure's.
                let e = e.with_advice(
                    "a longer --dt, or --quality draft",
                    "fewer --section-points, a longer --dt, or --quality draft",
                );
                return Err(
                    anyhow::Error::new(e).context(format!("computing figure {}", kind.name()))
                );
            }
        };
        let compute = t0.elapsed().as_secs_f64();
        let files = render_figure(
            raster.as_mut().map(|(g, r)| (&*g, r)),
            &fig,
            &data,
            [a.width, a.height],
            print,
            &formats,
        )
        .with_context(|| format!("rendering figure {}", kind.name()))?;
        match (&mut set, &single_stem) {
            (Some(set), _) => files.write_into(set, kind.name())?,
            (None, Some(stem)) => files.write(stem, policy)?,
            (None, None) => unreachable!("either a set or one file"),
        }
        if a.verbose {
            bar.suspend(|| {
                eprintln!(
                    "{:<18} compute {compute:7.2} s  render {:6.1} ms",
                    kind.name(),
                    files.render_s * 1e3,
                )
            });
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let drawn: Vec<&str> = kinds
        .iter()
        .map(|k| k.name())
        .filter(|n| !diverged.iter().any(|(d, _)| d == n))
        .collect();
    // A set of no figure is not written (it would replace an earlier one with nothing).
    if let Some(set) = set.filter(|_| !drawn.is_empty()) {
        let mut manifest = serde_json::json!({
            "figures": &drawn,
            "version": env!("CARGO_PKG_VERSION"),
            "commit": gearscope::figures::COMMIT,
        });
        if let (false, Some(m)) = (diverged.is_empty(), manifest.as_object_mut()) {
            let list: Vec<serde_json::Value> = diverged
                .iter()
                .map(|(name, why)| serde_json::json!({ "figure": name, "reason": why }))
                .collect();
            m.insert("diverged".into(), list.into());
        }
        set.commit(manifest)?;
    }
    if !diverged.is_empty() {
        for (name, why) in &diverged {
            eprintln!("figure {name} not drawn: {why}");
        }
        if drawn.is_empty() {
            eprintln!("no figure written: every one asked for has a run that diverged");
        } else {
            eprintln!(
                "{} of {} figures written -> {}; the others have a run that diverged",
                drawn.len(),
                kinds.len(),
                a.out.display()
            );
        }
        return Ok(ExitCode::from(crate::EXIT_DIVERGED));
    }
    // The files as written: `--out x.PDF` writes x.pdf.
    let shown = match &single_stem {
        Some(stem) => FigureFiles::paths(stem, &formats)
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        None => a.out.display().to_string(),
    };
    eprintln!(
        "{} figure(s) in {:.1} s -> {shown}",
        kinds.len(),
        start.elapsed().as_secs_f64(),
    );
    Ok(ExitCode::SUCCESS)
}

/// `--map-cells NXxNY`: the regime maps' cells across (ω) and up.
fn parse_map_cells(text: &str) -> anyhow::Result<[usize; 2]> {
    let cells = text
        .split_once(['x', 'X'])
        .and_then(|(nx, ny)| Some([nx.trim().parse().ok()?, ny.trim().parse().ok()?]));
    match cells {
        Some([nx, ny]) if (2..=256).contains(&nx) && (2..=256).contains(&ny) => Ok([nx, ny]),
        _ => bail!(
            "--map-cells = {text} is out of range: allowed NXxNY with each 2 to 256 cells (e.g. 30x18)"
        ),
    }
}
