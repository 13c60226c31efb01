//! A figure as plain data (panels of lines, point clouds, bands, surfaces, gears and text),
//! and the GPU pass that draws it into any target: the same `render` serves PNG export and,
//! later, the window.

use crate::{
    axes_lines, draw_axes_3d, draw_axes_text, Axes3dSpec, AxesLines, AxesSpec, AxesStyle,
    AxisScale, GearPair, GearPose, GearRenderer, GearStyle, GpuContext, Line3d, LineRenderer,
    OffscreenTarget, OrbitCamera, Overlay, PassFormat, PixelRect, PlotView, PointCloud,
    PointColors, PointRenderer, Polyline, RenderError, Rgba, SurfaceGrid, SurfaceRenderer,
    Viewport,
};
use egui::{Align2, Color32, FontId, Pos2};

pub const WHITE: Rgba = [1.0, 1.0, 1.0, 1.0];

/// A line in data coordinates.
#[derive(Debug, Clone)]
pub struct Line {
    pub points: Vec<[f32; 2]>,
    pub color: Rgba,
    pub width_px: f32,
}

/// A point cloud in data coordinates.
#[derive(Debug, Clone)]
pub struct Cloud {
    pub points: Vec<[f32; 2]>,
    pub color: Rgba,
    pub diameter_px: f32,
}

/// A horizontal band y0..y1 across the plot (e.g. the backlash gap ±b).
#[derive(Debug, Clone)]
pub struct Band {
    pub y0: f64,
    pub y1: f64,
    pub color: Rgba,
}

/// A vertical marker line with a label at the top (e.g. f_m).
#[derive(Debug, Clone)]
pub struct Marker {
    pub x: f64,
    pub label: String,
    pub color: Rgba,
}

/// A grid of filled cells in data coordinates (a regime map): cell (i, j) spans
/// x_edges[i]..x_edges[i+1] by y_edges[j]..y_edges[j+1]; `colors` is row-major (j, then i);
/// a colour with alpha 0 leaves its cell empty.
#[derive(Debug, Clone)]
pub struct CellGrid {
    pub x_edges: Vec<f64>,
    pub y_edges: Vec<f64>,
    pub colors: Vec<Rgba>,
}

#[derive(Debug, Clone)]
pub struct Plot2d {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: [f64; 2],
    pub y_range: [f64; 2],
    pub y_log: bool,
    pub bands: Vec<Band>,
    pub lines: Vec<Line>,
    pub clouds: Vec<Cloud>,
    pub markers: Vec<Marker>,
    pub legend: Vec<(String, Rgba)>,
    /// Filled cells under everything else (regime maps).
    pub cells: Option<CellGrid>,
}

#[derive(Debug, Clone)]
pub struct Waterfall3d {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub z_label: String,
    pub x_range: [f64; 2],
    /// Amplitude range; log10 of it when `y_log`.
    pub y_range: [f64; 2],
    pub y_log: bool,
    pub z_range: [f64; 2],
    /// Heights in 0..1, row-major (n_params rows of n_freqs).
    pub heights: Vec<f32>,
    pub n_params: usize,
    pub n_freqs: usize,
    /// Extra 3-D lines in the unit box (order lines), with a label at their far end.
    pub order_lines: Vec<(Vec<[f32; 3]>, String, Rgba)>,
    pub camera: OrbitCamera,
}

#[derive(Debug, Clone)]
pub struct GearsView {
    pub title: String,
    pub pair: GearPair,
    pub pose: GearPose,
    pub style: GearStyle,
    pub centre_m: [f64; 2],
    pub width_m: f64,
    pub notes: Vec<String>,
}

#[derive(Debug, Clone)]
pub enum PanelKind {
    Plot(Plot2d),
    Waterfall(Waterfall3d),
    Gears(GearsView),
}

/// A panel occupies a fraction of the figure: [x0, y0, x1, y1] in 0..1 (y down).
#[derive(Debug, Clone)]
pub struct Panel {
    pub area: [f32; 4],
    pub kind: PanelKind,
}

#[derive(Debug, Clone)]
pub struct Scene {
    pub title: String,
    /// Small print at the bottom: definitions, settings.
    pub note: String,
    pub panels: Vec<Panel>,
}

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

const TITLE_SPACE_PT: f32 = 30.0;
const NOTE_SPACE_PT: f32 = 18.0;
/// Width kept free at each end of the title line [pt] (the app's export button sits there).
pub const TITLE_CORNER_PT: f32 = 50.0;

/// The proportional font of `size_pt` that fits `text` into `max_width_pt`, shrunk to no less
/// than `min_size_pt`.
fn fitted_font(
    painter: &egui::Painter,
    text: &str,
    size_pt: f32,
    min_size_pt: f32,
    max_width_pt: f32,
) -> FontId {
    let width = painter
        .layout_no_wrap(
            text.to_owned(),
            FontId::proportional(size_pt),
            Color32::BLACK,
        )
        .size()
        .x;
    if width <= max_width_pt || width <= 0.0 {
        return FontId::proportional(size_pt);
    }
    FontId::proportional((size_pt * max_width_pt / width).max(min_size_pt))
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
        let size = target.size_px();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let ppp = pixels_per_point(size);
        let prepared = self.prepare(gpu, &mut encoder, size, ppp, scene)?;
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
        ppp: f32,
        scene: &Scene,
    ) -> Result<Vec<Prepared>, RenderError> {
        if scene.panels.len() > self.panels.len() {
            return Err(RenderError::InvalidInput(format!(
                "a scene of {} panels on a renderer made for {}",
                scene.panels.len(),
                self.panels.len()
            )));
        }
        let (w, h) = (size[0] as f32, size[1] as f32);
        let top = TITLE_SPACE_PT * ppp;
        let bottom = NOTE_SPACE_PT * ppp;
        let mut prepared = Vec::with_capacity(scene.panels.len());
        for (panel, gpu_panel) in scene.panels.iter().zip(self.panels.iter_mut()) {
            let [x0, y0, x1, y1] = panel.area;
            let avail_h = h - top - bottom;
            let rect = PixelRect::new(
                x0 * w,
                top + y0 * avail_h,
                (x1 - x0) * w,
                (y1 - y0) * avail_h,
            );
            prepared.push(prepare_panel(gpu, gpu_panel, rect, size, ppp, &panel.kind)?);
        }
        let title = scene.title.clone();
        let note = scene.note.clone();
        let panels = &scene.panels;
        let prep_ref = &prepared;
        self.overlay
            .prepare(&gpu.device, &gpu.queue, encoder, size, ppp, |ui| {
                let painter = ui.painter();
                // Centred between two corners kept free (the app puts a button in one), and
                // set smaller rather than cut where a narrow view cannot hold it.
                let title_width = w / ppp - 2.0 * TITLE_CORNER_PT;
                painter.text(
                    Pos2::new(w / ppp * 0.5, 8.0),
                    Align2::CENTER_TOP,
                    &title,
                    fitted_font(painter, &title, 16.0, 11.0, title_width),
                    Color32::from_rgb(20, 20, 24),
                );
                painter.text(
                    Pos2::new(8.0, h / ppp - 4.0),
                    Align2::LEFT_BOTTOM,
                    &note,
                    fitted_font(painter, &note, 10.0, 8.0, w / ppp - 16.0),
                    Color32::from_rgb(70, 70, 80),
                );
                for (panel, prep) in panels.iter().zip(prep_ref) {
                    panel_text(ui, panel, prep, ppp);
                }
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
                Prepared::Waterfall { .. } => g.surface.paint(pass),
                Prepared::Gears { .. } => {
                    g.gears.paint(pass);
                    g.frame.paint(pass);
                }
            }
        }
        self.overlay.paint(pass);
    }
}

/// Text scale: 1 point per pixel up to 1280 px wide, larger beyond (paper-size PNGs).
pub fn pixels_per_point(size: [u32; 2]) -> f32 {
    (size[0] as f32 / 1280.0)
        .max(size[1] as f32 / 800.0)
        .max(1.0)
}

enum Prepared {
    Plot { view: PlotView },
    Waterfall { viewport: Viewport },
    Gears { view: PlotView },
}

fn axes_spec<'a>(title: &'a str, x: &'a str, y: &'a str, y_log: bool) -> AxesSpec<'a> {
    AxesSpec {
        title,
        x_label: x,
        y_label: y,
        x_scale: AxisScale::Linear,
        y_scale: if y_log {
            AxisScale::Log10
        } else {
            AxisScale::Linear
        },
        style: AxesStyle::light(),
    }
}

/// A cell grid as horizontal 1-px lines, one per pixel row and run of equal colour (the line
/// renderer has round caps, so wide lines would bulge past their cells).
fn cell_lines(
    view: &PlotView,
    vr: PixelRect,
    grid: &CellGrid,
    out: &mut Vec<(Vec<[f32; 2]>, Rgba, f32)>,
) {
    let nx = grid.x_edges.len().saturating_sub(1);
    let ny = grid.y_edges.len().saturating_sub(1);
    if nx == 0 || ny == 0 || grid.colors.len() != nx * ny {
        return;
    }
    let (x0, y0) = (grid.x_edges[0], grid.y_edges[0]);
    let x_px: Vec<f32> = grid
        .x_edges
        .iter()
        .map(|&x| view.data_to_px(x, y0)[0].clamp(vr.x_px, vr.right_px()))
        .collect();
    for j in 0..ny {
        let ya = view.data_to_px(x0, grid.y_edges[j])[1].clamp(vr.y_px, vr.bottom_px());
        let yb = view.data_to_px(x0, grid.y_edges[j + 1])[1].clamp(vr.y_px, vr.bottom_px());
        let (lo, hi) = (ya.min(yb), ya.max(yb));
        // Runs of equal colour along the row.
        let mut runs: Vec<(f32, f32, Rgba)> = Vec::new();
        for i in 0..nx {
            let c = grid.colors[j * nx + i];
            if c[3] <= 0.0 {
                continue;
            }
            match runs.last_mut() {
                Some(r) if r.2 == c && (r.1 - x_px[i]).abs() < 0.01 => r.1 = x_px[i + 1],
                _ => runs.push((x_px[i], x_px[i + 1], c)),
            }
        }
        let mut y = lo + 0.5;
        while y < hi {
            for &(a, b, c) in &runs {
                let (a, b) = (a.min(b) + 0.5, a.max(b) - 0.5);
                // 1.6 px: neighbouring rows overlap, so anti-aliasing never shows the
                // background through a cell.
                out.push((vec![[a, y], [b.max(a), y]], c, 1.6));
            }
            y += 1.0;
        }
    }
}

/// The plot area of a panel: room for tick labels and axis titles.
fn plot_area(rect: PixelRect, ppp: f32) -> PixelRect {
    rect.inset(78.0 * ppp, 26.0 * ppp, 14.0 * ppp, 46.0 * ppp)
}

fn prepare_panel(
    gpu: &GpuContext,
    g: &mut PanelGpu,
    rect: PixelRect,
    size: [u32; 2],
    ppp: f32,
    kind: &PanelKind,
) -> Result<Prepared, RenderError> {
    let (dev, q) = (&gpu.device, &gpu.queue);
    match kind {
        PanelKind::Plot(p) => {
            let viewport = Viewport::new(plot_area(rect, ppp), size);
            let view = PlotView::new(viewport, p.x_range, p.y_range);
            let spec = axes_spec(&p.title, &p.x_label, &p.y_label, p.y_log);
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
            for m in &p.markers {
                let x = view.data_to_px(m.x, p.y_range[0])[0];
                if x >= vr.x_px && x <= vr.right_px() {
                    band_lines.push((vec![[x, vr.y_px], [x, vr.bottom_px()]], m.color, 1.0 * ppp));
                }
            }
            let band_polys: Vec<Polyline<'_>> = band_lines
                .iter()
                .map(|(pts, c, w)| Polyline {
                    points: pts,
                    color: *c,
                    width_px: *w,
                })
                .collect();
            g.bands.prepare(dev, q, &pixels, &band_polys)?;
            let polys: Vec<Polyline<'_>> = p
                .lines
                .iter()
                .map(|l| Polyline {
                    points: &l.points,
                    color: l.color,
                    width_px: l.width_px * ppp,
                })
                .collect();
            g.lines.prepare(dev, q, &view, &polys)?;
            let clouds: Vec<PointCloud<'_>> = p
                .clouds
                .iter()
                .map(|c| PointCloud {
                    points: &c.points,
                    colors: PointColors::Uniform(c.color),
                    diameter_px: c.diameter_px * ppp,
                })
                .collect();
            g.clouds.prepare(dev, q, &view, &clouds)?;
            Ok(Prepared::Plot { view })
        }
        PanelKind::Waterfall(wf) => {
            let viewport = Viewport::new(
                rect.inset(20.0 * ppp, 28.0 * ppp, 20.0 * ppp, 8.0 * ppp),
                size,
            );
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
            let step = (wf.n_params / 40).max(1);
            let rows = g.surface.row_lines(step);
            let edges = crate::unit_box_edges();
            let mut lines: Vec<Line3d<'_>> = rows
                .iter()
                .map(|s| Line3d {
                    points: s,
                    color: [1.0, 1.0, 1.0, 0.55],
                    width_px: 1.0 * ppp,
                })
                .collect();
            lines.extend(edges.iter().map(|e| Line3d {
                points: e,
                color: [0.45, 0.45, 0.5, 0.9],
                width_px: 1.0 * ppp,
            }));
            lines.extend(wf.order_lines.iter().map(|(pts, _, c)| Line3d {
                points: pts,
                color: *c,
                width_px: 1.6 * ppp,
            }));
            g.surface.set_lines(dev, q, &lines)?;
            g.surface.prepare(q, &viewport, &wf.camera);
            Ok(Prepared::Waterfall { viewport })
        }
        PanelKind::Gears(gv) => {
            let viewport = Viewport::new(plot_area(rect, ppp), size);
            let view = PlotView::equal_aspect(viewport, gv.centre_m, gv.width_m);
            g.gears
                .prepare(dev, q, &view, &gv.pair, &gv.pose, &gv.style)?;
            let spec = AxesSpec {
                style: AxesStyle {
                    grid: None,
                    ..AxesStyle::light()
                },
                ..axes_spec(&gv.title, "x [m]", "y [m]", false)
            };
            let al = axes_lines(&view, &spec, ppp);
            let pixels = PlotView::pixels(size);
            g.frame
                .prepare(dev, q, &pixels, &AxesLines::polylines(&al.frame))?;
            Ok(Prepared::Gears { view })
        }
    }
}

fn color32(c: Rgba) -> Color32 {
    crate::color32(c)
}

/// Axis text, markers' labels, legends and notes of one panel.
fn panel_text(ui: &mut egui::Ui, panel: &Panel, prep: &Prepared, ppp: f32) {
    match (&panel.kind, prep) {
        (PanelKind::Plot(p), Prepared::Plot { view }) => {
            let spec = axes_spec(&p.title, &p.x_label, &p.y_label, p.y_log);
            draw_axes_text(ui, view, &spec);
            let vr = view.viewport.rect();
            let painter = ui.painter();
            for m in &p.markers {
                let x = view.data_to_px(m.x, p.y_range[0])[0];
                if x >= vr.x_px && x <= vr.right_px() {
                    painter.text(
                        Pos2::new(x / ppp + 2.0, vr.y_px / ppp + 2.0),
                        Align2::LEFT_TOP,
                        &m.label,
                        FontId::proportional(10.0),
                        color32(m.color),
                    );
                }
            }
            // Below the markers' labels where one is shown, wrapped to the plot's width so
            // that a narrow plot does not push it over the tick labels.
            let marker_shown = p.markers.iter().any(|m| {
                let x = view.data_to_px(m.x, p.y_range[0])[0];
                x >= vr.x_px && x <= vr.right_px()
            });
            let mut y = vr.y_px / ppp + if marker_shown { 16.0 } else { 4.0 };
            let wrap = (vr.width_px / ppp - 12.0).max(24.0);
            for (label, c) in &p.legend {
                let galley =
                    painter.layout(label.clone(), FontId::proportional(11.0), color32(*c), wrap);
                let size = galley.size();
                let at = Pos2::new(vr.right_px() / ppp - 6.0 - size.x, y);
                // A veil under the text keeps it legible over the curves.
                painter.rect_filled(
                    egui::Rect::from_min_size(at, size).expand(1.5),
                    2.0,
                    Color32::from_rgba_unmultiplied(255, 255, 255, 190),
                );
                painter.galley(at, galley, color32(*c));
                y += size.y + 2.0;
            }
        }
        (PanelKind::Waterfall(wf), Prepared::Waterfall { viewport }) => {
            let spec = Axes3dSpec {
                title: &wf.title,
                x_label: &wf.x_label,
                y_label: &wf.y_label,
                z_label: &wf.z_label,
                x_range: wf.x_range,
                y_range: wf.y_range,
                z_range: wf.z_range,
                y_scale: if wf.y_log {
                    AxisScale::Log10
                } else {
                    AxisScale::Linear
                },
                style: AxesStyle::light(),
            };
            draw_axes_3d(ui, &wf.camera, viewport, &spec);
            let painter = ui.painter();
            for (pts, label, c) in &wf.order_lines {
                if let Some(end) = pts.last() {
                    if let Some(px) = wf.camera.project(viewport, glam::Vec3::from(*end)) {
                        painter.text(
                            Pos2::new(px[0] / ppp, px[1] / ppp - 2.0),
                            Align2::CENTER_BOTTOM,
                            label,
                            FontId::proportional(11.0),
                            color32(*c),
                        );
                    }
                }
            }
        }
        (PanelKind::Gears(gv), Prepared::Gears { view }) => {
            let spec = AxesSpec {
                style: AxesStyle {
                    grid: None,
                    ..AxesStyle::light()
                },
                ..axes_spec(&gv.title, "x [m]", "y [m]", false)
            };
            draw_axes_text(ui, view, &spec);
            let vr = view.viewport.rect();
            let painter = ui.painter();
            let mut y = vr.y_px / ppp + 4.0;
            let wrap = (vr.width_px / ppp - 12.0).max(24.0);
            let ink = Color32::from_rgb(30, 30, 36);
            for n in &gv.notes {
                let galley = painter.layout(n.clone(), FontId::proportional(11.0), ink, wrap);
                let height = galley.size().y;
                painter.galley(Pos2::new(vr.x_px / ppp + 6.0, y), galley, ink);
                y += height;
            }
        }
        _ => {}
    }
}

/// Renders `scene` at `size` on a fresh offscreen target (PNG export path).
pub fn render_scene(
    gpu: &GpuContext,
    renderer: &mut SceneRenderer,
    scene: &Scene,
    size: [u32; 2],
) -> Result<image::RgbaImage, RenderError> {
    let target = OffscreenTarget::with_format(gpu, size, renderer.format())?;
    renderer.render_to_image(gpu, &target, scene)
}
