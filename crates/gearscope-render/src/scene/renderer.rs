//! The GPU pass of a scene: per-panel renderers, prepared from the layout of `mod.rs` and
//! painted into any target, with the overlay's text on top.

use super::*;

/// Per-panel GPU state.
struct PanelGpu {
    grid: LineRenderer,
    frame: LineRenderer,
    bands: LineRenderer,
    lines: LineRenderer,
    clouds: PointRenderer,
    surface: SurfaceRenderer,
    gears: GearRenderer,
}

/// Draws [`Scene`]s. Holds the pipelines of up to `max_panels` panels, reused figure after
/// figure.
pub struct SceneRenderer {
    format: PassFormat,
    panels: Vec<PanelGpu>,
    overlay: Overlay,
}

impl SceneRenderer {
    pub fn new(
        gpu: &GpuContext,
        format: PassFormat,
        max_panels: usize,
    ) -> Result<Self, RenderError> {
        let mut panels = Vec::with_capacity(max_panels);
        for _ in 0..max_panels {
            panels.push(PanelGpu {
                grid: LineRenderer::new(&gpu.device, format)?,
                frame: LineRenderer::new(&gpu.device, format)?,
                bands: LineRenderer::new(&gpu.device, format)?,
                lines: LineRenderer::new(&gpu.device, format)?,
                clouds: PointRenderer::new(&gpu.device, format)?,
                surface: SurfaceRenderer::new(&gpu.device, format)?,
                gears: GearRenderer::new(&gpu.device, format)?,
            });
        }
        Ok(SceneRenderer {
            format,
            panels,
            overlay: Overlay::new(&gpu.device, format),
        })
    }

    pub fn format(&self) -> PassFormat {
        self.format
    }

    /// Draws `scene` into `target` and returns the image.
    pub fn render_to_image(
        &mut self,
        gpu: &GpuContext,
        target: &OffscreenTarget,
        scene: &Scene,
    ) -> Result<image::RgbaImage, RenderError> {
        self.render_to_target(gpu, target, scene)?;
        target.read_rgba(gpu)
    }

    /// Draws `scene` into `target` and submits, without reading it back: for targets that
    /// are displayed as textures (the app's views).
    pub fn render_to_target(
        &mut self,
        gpu: &GpuContext,
        target: &OffscreenTarget,
        scene: &Scene,
    ) -> Result<(), RenderError> {
        let typo = Typography::screen(target.size_px());
        self.render_to_target_with(gpu, target, scene, &typo)
    }

    /// [`Self::render_to_target`] with the given typography (print figures).
    pub fn render_to_target_with(
        &mut self,
        gpu: &GpuContext,
        target: &OffscreenTarget,
        scene: &Scene,
        typo: &Typography,
    ) -> Result<(), RenderError> {
        let size = target.size_px();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let prepared = self.prepare(gpu, &mut encoder, size, typo, scene)?;
        {
            let mut pass = target.begin_pass(&mut encoder, WHITE).forget_lifetime();
            self.paint(&prepared, &mut pass);
        }
        gpu.queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Uploads everything the scene needs and runs the overlay's egui frame.
    fn prepare(
        &mut self,
        gpu: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        size: [u32; 2],
        typo: &Typography,
        scene: &Scene,
    ) -> Result<Vec<Prepared>, RenderError> {
        if scene.panels.len() > self.panels.len() {
            return Err(RenderError::InvalidInput(format!(
                "a scene of {} panels on a renderer made for {}",
                scene.panels.len(),
                self.panels.len()
            )));
        }
        // One SI prefix per quantity across the figure (idempotent).
        let typo = &typo.for_scene(scene);
        let ppp = typo.pixels_per_point;
        let mut prepared = Vec::with_capacity(scene.panels.len());
        let rects = panel_rects(scene, size, typo);
        let key_room = scene_key_room_pt(scene, &rects, typo);
        for ((panel, gpu_panel), rect) in scene.panels.iter().zip(self.panels.iter_mut()).zip(rects)
        {
            prepared.push(prepare_panel(
                gpu,
                gpu_panel,
                rect,
                size,
                typo,
                &panel.kind,
                key_room,
            )?);
        }
        let prep_ref = &prepared;
        self.overlay
            .prepare(&gpu.device, &gpu.queue, encoder, size, ppp, |ui| {
                scene_text(ui, scene, prep_ref, size, typo)
            })?;
        Ok(prepared)
    }

    fn paint(&self, prepared: &[Prepared], pass: &mut wgpu::RenderPass<'static>) {
        for (p, g) in prepared.iter().zip(&self.panels) {
            match p {
                Prepared::Plot { .. } => {
                    g.bands.paint(pass);
                    g.grid.paint(pass);
                    g.lines.paint(pass);
                    g.clouds.paint(pass);
                    g.frame.paint(pass);
                }
                Prepared::Waterfall(w) => {
                    g.surface.paint(pass);
                    if w.bar.is_some() {
                        g.bands.paint(pass);
                    }
                }
                Prepared::Gears { .. } => {
                    g.gears.paint(pass);
                    g.frame.paint(pass);
                }
            }
        }
        self.overlay.paint(pass);
    }
}

/// A cell grid as horizontal lines exactly 1 px wide through the centres of the pixel rows
/// of each run of equal colour (the line renderer has round caps, so wide lines would bulge
/// past their cells). The runs' edges are whole pixels (`cell_runs`), so each pixel of a
/// cell is covered once and fully: no row of a cell differs from the next, and neighbouring
/// cells meet without a seam (lines wider than a pixel would blend their anti-aliased edges
/// into faint bands).
fn cell_lines(
    view: &PlotView,
    vr: PixelRect,
    grid: &CellGrid,
    out: &mut Vec<(Vec<[f32; 2]>, Rgba, f32)>,
) {
    for (r, c) in cell_runs(view, vr, grid) {
        let (a, b) = (r.x_px + 0.5, r.right_px() - 0.5);
        let mut y = r.y_px + 0.5;
        while y < r.bottom_px() {
            out.push((vec![[a, y], [b.max(a), y]], c, 1.0));
            y += 1.0;
        }
    }
}

fn prepare_panel(
    gpu: &GpuContext,
    g: &mut PanelGpu,
    rect: PixelRect,
    size: [u32; 2],
    typo: &Typography,
    kind: &PanelKind,
    key_room_pt: f32,
) -> Result<Prepared, RenderError> {
    let (dev, q) = (&gpu.device, &gpu.queue);
    let ppp = typo.pixels_per_point;
    // Data lines and markers are sized in pt (screen pixels), scaled for print.
    let mark = ppp * typo.mark_scale;
    let geometry = panel_geometry(rect, size, typo, kind, key_room_pt);
    match (kind, &geometry) {
        (PanelKind::Plot(p), Prepared::Plot { view, .. }) => {
            let (view, viewport) = (*view, view.viewport);
            let spec = plot_spec(p, typo, rect, key_room_pt);
            let al = axes_lines(&view, &spec, ppp);
            let pixels = PlotView::pixels(size);
            g.grid
                .prepare(dev, q, &pixels, &AxesLines::polylines(&al.grid))?;
            g.frame
                .prepare(dev, q, &pixels, &AxesLines::polylines(&al.frame))?;
            // Bands and markers as wide / thin lines in pixel space (clipped to the plot).
            let vr = viewport.rect();
            let mut band_lines: Vec<(Vec<[f32; 2]>, Rgba, f32)> = Vec::new();
            for b in &p.bands {
                let ya = view.data_to_px(p.x_range[0], b.y0)[1].clamp(vr.y_px, vr.bottom_px());
                let yb = view.data_to_px(p.x_range[0], b.y1)[1].clamp(vr.y_px, vr.bottom_px());
                // A filled band as a stack of 1-px lines (the line renderer has round caps, so
                // one wide line would bulge past the plot).
                let (lo, hi) = (ya.min(yb), ya.max(yb));
                let mut y = lo + 0.5;
                while y < hi {
                    band_lines.push((
                        vec![[vr.x_px + 1.0, y], [vr.right_px() - 1.0, y]],
                        b.color,
                        1.2,
                    ));
                    y += 1.0;
                }
            }
            if let Some(grid) = &p.cells {
                cell_lines(&view, vr, grid, &mut band_lines);
            }
            if let (Prepared::Plot { bar: Some(b), .. }, Some(cb)) = (&geometry, &p.colour_bar) {
                colour_bar_lines(b, cb, &mut band_lines);
            }
            for m in &p.markers {
                let x = view.data_to_px(m.x, p.y_range[0])[0];
                if x >= vr.x_px && x <= vr.right_px() {
                    band_lines.push((vec![[x, vr.y_px], [x, vr.bottom_px()]], m.color, 1.0 * mark));
                }
            }
            g.bands
                .prepare(dev, q, &pixels, &pixel_polylines(&band_lines))?;
            let polys: Vec<Polyline<'_>> = p
                .lines
                .iter()
                .map(|l| Polyline {
                    points: &l.points,
                    color: l.color,
                    width_px: l.width_px * mark,
                })
                .collect();
            g.lines.prepare(dev, q, &view, &polys)?;
            let clouds: Vec<PointCloud<'_>> = p
                .clouds
                .iter()
                .map(|c| PointCloud {
                    points: &c.points,
                    colors: PointColors::Uniform(c.color),
                    diameter_px: c.diameter_px * mark,
                })
                .collect();
            let shapes: Vec<MarkerShape> = p.clouds.iter().map(|c| c.shape).collect();
            g.clouds.prepare_shaped(dev, q, &view, &clouds, &shapes)?;
            Ok(geometry)
        }
        (PanelKind::Waterfall(wf), Prepared::Waterfall(w)) => {
            let (viewport, camera) = (w.viewport, w.camera);
            // The colour bar as 1-px rows of its colours.
            let mut bar_lines: Vec<(Vec<[f32; 2]>, Rgba, f32)> = Vec::new();
            if let (Some(b), Some(cb)) = (&w.bar, &wf.colour_bar) {
                colour_bar_lines(b, cb, &mut bar_lines);
            }
            g.bands.prepare(
                dev,
                q,
                &PlotView::pixels(size),
                &pixel_polylines(&bar_lines),
            )?;
            g.surface.set_max_columns(wf.n_freqs);
            g.surface.set_grid(
                dev,
                q,
                &SurfaceGrid {
                    n_params: wf.n_params,
                    n_freqs: wf.n_freqs,
                    heights: &wf.heights,
                },
            )?;
            let step = slice_step(wf.n_params, &viewport, typo);
            let rows = g.surface.row_lines(step);
            // The far walls' edges and the amplitude grid on them (nothing in front of the
            // surface), the slices on it, the order lines.
            let frame = waterfall_frame_lines(wf, w, typo);
            let mut lines: Vec<Line3d<'_>> = frame
                .iter()
                .map(|l| Line3d {
                    points: &l.ends,
                    color: l.color,
                    width_px: l.width_pt * mark,
                })
                .collect();
            lines.extend(rows.iter().map(|s| Line3d {
                points: s,
                color: SLICE_COLOR,
                width_px: 1.0 * mark,
            }));
            lines.extend(wf.order_lines.iter().map(|(pts, _, c)| Line3d {
                points: pts,
                color: *c,
                width_px: ORDER_LINE_PT * mark,
            }));
            g.surface.set_lines(dev, q, &lines)?;
            g.surface.prepare(q, &viewport, &camera);
            Ok(geometry)
        }
        (PanelKind::Gears(gv), Prepared::Gears { view, .. }) => {
            let view = *view;
            g.gears
                .prepare(dev, q, &view, &gv.pair, &gv.pose, &gv.style)?;
            let spec = AxesSpec {
                style: AxesStyle {
                    grid: None,
                    ..typo.axes_style()
                },
                ..axes_spec(&gv.title, "x [m]", "y [m]", false, typo, rect)
            };
            let al = axes_lines(&view, &spec, ppp);
            let pixels = PlotView::pixels(size);
            g.frame
                .prepare(dev, q, &pixels, &AxesLines::polylines(&al.frame))?;
            Ok(geometry)
        }
        _ => Ok(geometry),
    }
}

/// Pixel-space lines (points, colour, width) as the line renderer takes them.
fn pixel_polylines(lines: &[(Vec<[f32; 2]>, Rgba, f32)]) -> Vec<Polyline<'_>> {
    lines
        .iter()
        .map(|(pts, c, w)| Polyline {
            points: pts,
            color: *c,
            width_px: *w,
        })
        .collect()
}

/// The colour bar's rows (1-px lines of its colours) into `out`.
fn colour_bar_lines(bar: &PixelRect, cb: &ColourBar, out: &mut Vec<(Vec<[f32; 2]>, Rgba, f32)>) {
    let mut y = bar.y_px + 0.5;
    while y < bar.bottom_px() {
        let t = (bar.bottom_px() - y) / bar.height_px.max(1.0);
        out.push((
            vec![[bar.x_px, y], [bar.right_px(), y]],
            cb.colour_at(t),
            1.6,
        ));
        y += 1.0;
    }
}

/// Renders `scene` at `size` on a fresh offscreen target (PNG export path).
pub fn render_scene(
    gpu: &GpuContext,
    renderer: &mut SceneRenderer,
    scene: &Scene,
    size: [u32; 2],
) -> Result<image::RgbaImage, RenderError> {
    render_scene_with(gpu, renderer, scene, size, &Typography::screen(size))
}

/// [`render_scene`] with the given typography.
pub fn render_scene_with(
    gpu: &GpuContext,
    renderer: &mut SceneRenderer,
    scene: &Scene,
    size: [u32; 2],
    typo: &Typography,
) -> Result<image::RgbaImage, RenderError> {
    let target = OffscreenTarget::with_format(gpu, size, renderer.format())?;
    renderer.render_to_target_with(gpu, &target, scene, typo)?;
    target.read_rgba(gpu)
}
