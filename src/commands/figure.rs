//! `gearscope figure`: one of the paper's figures (or `all`), rendered headlessly to PNG, SVG
//! or PDF, with CSV and JSON beside it.

use super::common::quiet_xdg_runtime_dir;
use crate::cli::FigureArgs;
use anyhow::{bail, Context, Result};
use gearscope_core::files::{check_distinct, check_writable};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub(crate) fn figure(a: FigureArgs) -> Result<ExitCode> {
    use gearscope::figures::{
        build, render_figure, scene::SceneRenderer, FigureData, FigureFiles, FigureKind,
        FigureSettings, ImageFormat,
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
    let print = match &a.size {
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
    if !(a.time.is_finite() && a.time >= 0.0) {
        bail!(
            "--time = {} is out of range: allowed a finite time >= 0 s",
            a.time
        );
    }
    if !(a.exaggeration.is_finite() && (1.0..=1000.0).contains(&a.exaggeration)) {
        bail!(
            "--exaggeration = {} is out of range: allowed 1 to 1000",
            a.exaggeration
        );
    }
    if let Some(n) = a.section_points {
        if !(1..=1000).contains(&n) {
            bail!("--section-points = {n} is out of range: allowed 1 to 1000 points per parameter value");
        }
    }
    if let Some(f) = a.f_max {
        if !(f.is_finite() && f > 0.0) {
            bail!("--f-max = {f} is out of range: allowed a finite frequency > 0 Hz");
        }
    }
    if !(a.dt.is_finite() && a.dt > 0.0) {
        bail!(
            "--dt = {} is out of range: allowed a finite step > 0 s",
            a.dt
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
        quiet_xdg_runtime_dir();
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
        lyapunov: a.lyapunov,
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
    for kind in &kinds {
        let t0 = std::time::Instant::now();
        let fig =
            build(*kind, &mut data).with_context(|| format!("computing figure {}", kind.name()))?;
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
            eprintln!(
                "{:<18} compute {compute:7.2} s  render {:6.1} ms",
                kind.name(),
                files.render_s * 1e3,
            );
        }
    }
    if let Some(set) = set {
        let manifest = serde_json::json!({
            "figures": kinds.iter().map(|k| k.name()).collect::<Vec<_>>(),
            "version": env!("CARGO_PKG_VERSION"),
            "commit": gearscope::figures::COMMIT,
        });
        set.commit(manifest)?;
    }
    eprintln!(
        "{} figure(s) in {:.1} s -> {}",
        kinds.len(),
        start.elapsed().as_secs_f64(),
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
