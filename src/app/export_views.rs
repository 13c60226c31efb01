//! Exports from the window: a view, the whole window, the waterfall, the trajectory, each
//! rendered offscreen (the headless figure path) and written under a fresh name.

use super::export;
use super::gfx::Gfx;
use super::scenes;
use super::session::Core;
use super::state::{fresh_export_set, ExportRequest, Layout, ViewKind};
use super::views::build_view_scene;
use anyhow::{anyhow, Context as _, Result};
use gearscope_core::files::{forget_temporary, write_file, WritePolicy};
use gearscope_render::scene::{render_scene, scene_drawing, Scene, SceneRenderer, Typography};
use gearscope_render::{encode_png, vector, PassFormat};
use std::path::{Path, PathBuf};

// --- exports ----------------------------------------------------------------------------------

/// The layout of the visible views as [x0, y0, x1, y1] fractions (for the whole-window export).
pub(super) fn view_rects(layout: &Layout, visible: &[ViewKind]) -> Vec<(ViewKind, [f32; 4])> {
    let (top, bottom) = Layout::rows(visible);
    let split = if bottom.is_empty() {
        1.0
    } else {
        layout.row_split
    };
    let mut out = Vec::new();
    for (row, (y0, y1)) in [(top, (0.0, split)), (bottom, (split, 1.0))] {
        let total: f32 = row.iter().map(|v| layout.weights[v.index()]).sum();
        let mut x = 0.0;
        for v in row {
            let w = layout.weights[v.index()] / total.max(1e-6);
            out.push((v, [x, y0, x + w, y1]));
            x += w;
        }
    }
    out
}

pub(super) fn process_exports(gfx: &mut Gfx, core: &mut Core) {
    let scripted = std::mem::take(&mut core.exports.scripted);
    for r in scripted {
        match export_one(gfx, core, r) {
            Ok(paths) => {
                for p in &paths {
                    eprintln!("gearscope gui: exported {}", p.display());
                }
            }
            Err(e) => {
                let why = format!("frame {}: export failed: {e:#}", core.frame);
                core.push_message(why.clone());
                core.script_failures.push(why);
            }
        }
    }
    let requests = std::mem::take(&mut core.exports.requests);
    for r in requests {
        match export_one(gfx, core, r) {
            Ok(paths) => core.push_message(format!(
                "exported {}",
                paths
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            Err(e) => core.push_message(format!("export failed: {e:#}")),
        }
    }
}

/// Writes one export set `dir/STEM[-N].EXT` under fresh names (reserved exclusively, so two
/// windows exporting at once never write one file); on an error no placeholder is left.
pub(super) fn save_export(
    dir: &Path,
    stem: &str,
    files: &[(&str, Vec<u8>)],
) -> Result<Vec<PathBuf>> {
    let exts: Vec<&str> = files.iter().map(|(e, _)| *e).collect();
    let paths = fresh_export_set(dir, stem, &exts)?;
    for (path, (_, bytes)) in paths.iter().zip(files) {
        if let Err(e) = write_file(path, WritePolicy { force: true }, |w| w.write_all(bytes)) {
            for p in &paths {
                let _ = std::fs::remove_file(p);
                forget_temporary(p);
            }
            return Err(e.into());
        }
    }
    for p in &paths {
        forget_temporary(p);
    }
    Ok(paths)
}

pub(super) fn export_one(gfx: &mut Gfx, core: &mut Core, r: ExportRequest) -> Result<Vec<PathBuf>> {
    core.state.export.validate()?;
    let dir = core.state.export.dir.clone();
    // The folder is made only inside one that exists (`mkdir`, not `mkdir -p`): a mistyped
    // export.dir must not create folders anywhere.
    if !dir.is_dir() {
        let parent = dir
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !parent.is_dir() {
            return Err(anyhow!(
                "export.dir = {}: the folder {} does not exist, and only the last folder of \
                 the path is created: create it, or choose another export.dir",
                dir.display(),
                parent.display()
            ));
        }
        match std::fs::create_dir(&dir) {
            Ok(()) => {}
            // Another window made it meanwhile.
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && dir.is_dir() => {}
            Err(e) => {
                return Err(e)
                    .with_context(|| format!("creating the export folder {}", dir.display()))
            }
        }
    }
    let size = [core.state.export.width_px, core.state.export.height_px];
    let snap = core.sim.snapshot.clone();
    let renderer = match gfx.export_renderer.as_mut() {
        Some(r) => r,
        None => {
            let format = PassFormat::figure(gfx.gpu.recommended_sample_count());
            gfx.export_renderer
                .insert(SceneRenderer::new(&gfx.gpu, format, 12)?)
        }
    };
    let vector = core.state.export.vector;
    // The PNG, and with `vector` the SVG and PDF of the same layout.
    let mut render_images = |scene: &Scene| -> Result<Vec<(&'static str, Vec<u8>)>> {
        let img = render_scene(&gfx.gpu, renderer, scene, size)?;
        let mut files = vec![("png", encode_png(&img)?)];
        if vector {
            let drawing = scene_drawing(scene, size, &Typography::screen(size));
            files.push(("svg", vector::to_svg(&drawing, true).into_bytes()));
            files.push(("pdf", vector::svg_to_pdf(&vector::to_svg(&drawing, false))?));
        }
        Ok(files)
    };
    match r {
        ExportRequest::View(kind) => {
            let view_px = size.map(|v| v as f32);
            let scene =
                build_view_scene(core, kind, snap.as_deref(), view_px).ok_or_else(|| {
                    anyhow!("nothing to export yet: the simulation has not published")
                })?;
            save_export(&dir, kind.file_stem(), &render_images(&scene)?)
        }
        ExportRequest::Window => {
            let visible = core.state.visible_views();
            let mut parts = Vec::new();
            for (kind, rect) in view_rects(&core.state.layout, &visible) {
                let view_px = [
                    (rect[2] - rect[0]) * size[0] as f32,
                    (rect[3] - rect[1]) * size[1] as f32,
                ];
                if let Some(scene) = build_view_scene(core, kind, snap.as_deref(), view_px) {
                    parts.push((kind, scene, rect));
                }
            }
            let (title, note) = match snap.as_deref() {
                Some(s) => (scenes::window_title(s), scenes::window_note(s)),
                None => ("gearscope".into(), String::new()),
            };
            let scene = scenes::compose(title, note, &parts);
            save_export(&dir, "window", &render_images(&scene)?)
        }
        ExportRequest::WaterfallPngCsv => {
            let s = snap.ok_or_else(|| anyhow!("no waterfall yet"))?;
            let scene = scenes::waterfall_scene(&s.waterfall, core.views.camera);
            let mut files = render_images(&scene)?;
            files.push(("csv", export::waterfall_csv(&s.waterfall).into_bytes()));
            save_export(&dir, "waterfall", &files)
        }
        ExportRequest::TrajectoryCsv => {
            let s = snap.ok_or_else(|| anyhow!("no trajectory yet"))?;
            let files = [
                ("csv", export::trajectory_csv(&s).into_bytes()),
                ("spectrum.csv", export::spectrum_csv(&s).into_bytes()),
            ];
            save_export(&dir, "trajectory", &files)
        }
    }
}
