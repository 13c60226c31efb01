//! A figure as plain data (panels of lines, point clouds, bands, surfaces, gears and text),
//! and the GPU pass that draws it into any target: the same `render` serves PNG export and,
//! later, the window.

use crate::overlay::{fitted_font, fitted_galley, MIN_TEXT_PT};
use crate::{
    axes_lines, draw_axes_3d, draw_axes_text, Axes3dSpec, AxesLines, AxesSpec, AxesStyle,
    AxisScale, GearPair, GearPose, GearRenderer, GearStyle, GpuContext, Line3d, LineRenderer,
    OffscreenTarget, OrbitCamera, Overlay, PassFormat, PixelRect, PlotView, PointCloud,
    PointColors, PointRenderer, Polyline, RenderError, Rgba, SurfaceGrid, SurfaceRenderer,
    Viewport,
};
use egui::{Align2, Color32, FontId, Pos2};

mod text;
mod vector;
use text::scene_text;
pub use text::{scene_text_boxes, text_layout_problems, TextBox};
pub use vector::scene_drawing;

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

/// A colour bar: the colours of values `range[0]..range[1]` (log10 of them when `log`), as
/// evenly spaced stops from the low end, named by `label` (its unit gets an SI prefix as an
/// axis's does).
#[derive(Debug, Clone)]
pub struct ColourBar {
    pub label: String,
    pub range: [f64; 2],
    pub log: bool,
    pub stops: Vec<Rgba>,
}

impl ColourBar {
    /// The surface's colour map (viridis) over `range`.
    pub fn viridis(label: String, range: [f64; 2], log: bool) -> ColourBar {
        ColourBar {
            label,
            range,
            log,
            stops: (0..64).map(|i| crate::viridis(i as f32 / 63.0)).collect(),
        }
    }

    fn colour_at(&self, t: f32) -> Rgba {
        let n = self.stops.len();
        if n == 0 {
            return [0.0, 0.0, 0.0, 0.0];
        }
        self.stops[((t.clamp(0.0, 1.0) * (n - 1) as f32).round() as usize).min(n - 1)]
    }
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
    /// A colour bar at the right of the plot.
    pub colour_bar: Option<ColourBar>,
    /// Names written on the plot at data points (a line's end: direct labels instead of a
    /// legend), each on a veil and moved clear of the others.
    pub end_labels: Vec<([f64; 2], String, Rgba)>,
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
    /// Move the camera so that the box fills the panel (figures); false keeps it as given
    /// (the window's orbit).
    pub fit_camera: bool,
    /// A colour bar of the heights, at the right of the box.
    pub colour_bar: Option<ColourBar>,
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
    /// A key for the whole figure, under its title (marks that every panel shares), so
    /// that no panel carries one over its data.
    pub legend: Vec<(String, Rgba)>,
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

/// Text sizes [pt] and the target's pixels per point. Every gap and margin of a scene is a
/// multiple of the tick size (`em`, 1 at the screen's 12 pt), so a print figure keeps the
/// screen's proportions at its own sizes, and a point is 1/72 inch at the chosen dpi.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Typography {
    pub pixels_per_point: f32,
    pub tick_pt: f32,
    pub label_pt: f32,
    pub panel_title_pt: f32,
    pub figure_title_pt: f32,
    /// Legends, marker labels, notes in panels.
    pub small_pt: f32,
    /// The run-settings line at the bottom (when shown).
    pub note_pt: f32,
    pub show_note: bool,
    /// Factor on the scene's line widths and marker sizes (given in screen pixels = pt).
    pub mark_scale: f32,
    /// A plot's margins inside its panel (left, top, right, bottom) [em].
    pub plot_insets_em: [f32; 4],
}

impl Typography {
    /// The screen's sizes: 1 pt a pixel up to 1280 × 800, more beyond.
    pub fn screen(size_px: [u32; 2]) -> Typography {
        Typography {
            pixels_per_point: pixels_per_point(size_px),
            tick_pt: 12.0,
            label_pt: 13.5,
            panel_title_pt: 16.0,
            figure_title_pt: 16.0,
            small_pt: 11.0,
            note_pt: 10.0,
            show_note: true,
            mark_scale: 1.0,
            plot_insets_em: [78.0, 26.0, 14.0, 46.0],
        }
    }

    /// A journal's sizes at `dpi`: 7 pt ticks, 8 pt axis names, 8.5 pt panel titles, 9 pt
    /// figure title, 6.5 pt legends; the settings line only when `show_note`.
    pub fn print(dpi: f32, show_note: bool) -> Typography {
        Typography {
            pixels_per_point: dpi / 72.0,
            tick_pt: 7.0,
            label_pt: 8.0,
            panel_title_pt: 8.5,
            figure_title_pt: 9.0,
            small_pt: 6.5,
            note_pt: 6.0,
            show_note,
            mark_scale: 0.5,
            // Room at the right for half of the last tick label.
            plot_insets_em: [78.0, 26.0, 24.0, 46.0],
        }
    }

    /// The spacing unit (see the type's note).
    pub fn em(&self) -> f32 {
        (self.tick_pt / 12.0).max(0.1)
    }

    /// The light axes style at these sizes.
    pub fn axes_style(&self) -> AxesStyle {
        AxesStyle {
            line_pt: self.mark_scale,
            ..AxesStyle::light().sized(self.tick_pt, self.label_pt, self.panel_title_pt)
        }
    }
}
/// Width kept free at each end of the title line [pt] (the app's export button sits there).
pub const TITLE_CORNER_PT: f32 = 50.0;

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
                Prepared::Waterfall { bar, .. } => {
                    g.surface.paint(pass);
                    if bar.is_some() {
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

/// Each panel's rectangle [px]: its share of the figure below the title (and above the
/// settings line when shown).
fn panel_rects(scene: &Scene, size: [u32; 2], typo: &Typography) -> Vec<PixelRect> {
    let (w, h) = (size[0] as f32, size[1] as f32);
    let (ppp, em) = (typo.pixels_per_point, typo.em());
    // A print title wider than the figure wraps: room for its extra lines (estimated at half
    // an em a character, at the smallest size it may take).
    let title_width = w / ppp - 2.0 * TITLE_CORNER_PT * em;
    let est = scene.title.chars().count() as f32 * 0.5 * MIN_TEXT_PT.min(typo.figure_title_pt);
    let extra_lines = if typo.mark_scale < 1.0 {
        (est / title_width.max(1.0)).ceil().max(1.0) - 1.0
    } else {
        0.0
    };
    // The figure's key under the title.
    let key_lines = key_lines(&scene.legend, typo, w / ppp - 16.0 * em);
    let top = (TITLE_SPACE_PT * em
        + extra_lines * 1.25 * MIN_TEXT_PT
        + key_lines * 1.3 * typo.small_pt.max(MIN_TEXT_PT))
        * ppp;
    let bottom = if typo.show_note {
        NOTE_SPACE_PT * em * ppp
    } else {
        4.0 * em * ppp
    };
    let avail_h = h - top - bottom;
    scene
        .panels
        .iter()
        .map(|panel| {
            let [x0, y0, x1, y1] = panel.area;
            PixelRect::new(
                x0 * w,
                top + y0 * avail_h,
                (x1 - x0) * w,
                (y1 - y0) * avail_h,
            )
        })
        .collect()
}

/// Text scale: 1 point per pixel up to 1280 px wide, larger beyond (paper-size PNGs).
pub fn pixels_per_point(size: [u32; 2]) -> f32 {
    (size[0] as f32 / 1280.0)
        .max(size[1] as f32 / 800.0)
        .max(1.0)
}

enum Prepared {
    Plot {
        view: PlotView,
        panel: PixelRect,
        bar: Option<PixelRect>,
        /// Room above the plot for a key [pt] (the scene's largest, so plots side by side
        /// keep one height).
        key_room_pt: f32,
    },
    Waterfall {
        viewport: Viewport,
        camera: OrbitCamera,
        /// The colour bar's rectangle [px], when shown.
        bar: Option<PixelRect>,
        panel: PixelRect,
    },
    Gears {
        view: PlotView,
        panel: PixelRect,
    },
}

fn axes_spec<'a>(
    title: &'a str,
    x: &'a str,
    y: &'a str,
    y_log: bool,
    typo: &Typography,
    panel: PixelRect,
) -> AxesSpec<'a> {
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
        style: typo.axes_style(),
        title_room_pt: Some((
            panel.x_px / typo.pixels_per_point + 4.0 * typo.em(),
            panel.right_px() / typo.pixels_per_point - 4.0 * typo.em(),
        )),
        key_room_pt: 0.0,
    }
}

/// A plot's axes: its names and scales, and room above it for its key.
fn plot_spec<'a>(
    p: &'a Plot2d,
    typo: &Typography,
    panel: PixelRect,
    key_room_pt: f32,
) -> AxesSpec<'a> {
    AxesSpec {
        key_room_pt,
        ..axes_spec(&p.title, &p.x_label, &p.y_label, p.y_log, typo, panel)
    }
}

/// The room kept above every plot of `scene` for a key [pt]: the largest any of them needs.
fn scene_key_room_pt(scene: &Scene, rects: &[PixelRect], typo: &Typography) -> f32 {
    scene
        .panels
        .iter()
        .zip(rects)
        .map(|(panel, rect)| match &panel.kind {
            PanelKind::Plot(p) => key_room_pt(p, *rect, typo),
            _ => 0.0,
        })
        .fold(0.0, f32::max)
}

/// Height [pt] of a plot's key (its legend, as one centred line of coloured names, wrapped
/// to the plot's width) with its gaps: the key sits between the panel's title and the plot,
/// never over the data.
fn key_room_pt(p: &Plot2d, panel: PixelRect, typo: &Typography) -> f32 {
    if p.legend.is_empty() {
        return 0.0;
    }
    let plot = plot_area(panel, typo, 0.0);
    let lines = key_lines(&p.legend, typo, plot.width_px / typo.pixels_per_point);
    lines * 1.25 * typo.small_pt.max(MIN_TEXT_PT) + 4.0 * typo.em()
}

/// Lines a key (`text::key_galley`: names three spaces apart at the small size) wraps into at
/// `width_pt`, estimated at half an em a character; 0 for no key.
fn key_lines(entries: &[(String, Rgba)], typo: &Typography, width_pt: f32) -> f32 {
    if entries.is_empty() {
        return 0.0;
    }
    let chars: usize = entries.iter().map(|(l, _)| l.chars().count() + 3).sum();
    let size = typo.small_pt.max(MIN_TEXT_PT);
    (chars as f32 * 0.5 * size / width_pt.max(1.0))
        .ceil()
        .max(1.0)
}

/// A cell grid as filled rectangles [px], one per run of equal colour along each row,
/// clipped to the plot `vr` (shared by the GPU and vector output).
fn cell_runs(view: &PlotView, vr: PixelRect, grid: &CellGrid) -> Vec<(PixelRect, Rgba)> {
    let nx = grid.x_edges.len().saturating_sub(1);
    let ny = grid.y_edges.len().saturating_sub(1);
    let mut out = Vec::new();
    if nx == 0 || ny == 0 || grid.colors.len() != nx * ny {
        return out;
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
        for (a, b, c) in runs {
            out.push((PixelRect::new(a.min(b), lo, (a - b).abs(), hi - lo), c));
        }
    }
    out
}

/// A cell grid as horizontal 1-px lines, one per pixel row and run of equal colour (the line
/// renderer has round caps, so wide lines would bulge past their cells).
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
            // 1.6 px: neighbouring rows overlap, so anti-aliasing never shows the
            // background through a cell.
            out.push((vec![[a, y], [b.max(a), y]], c, 1.6));
            y += 1.0;
        }
    }
}

/// The plot area of a panel: room for tick labels, axis titles and a key of `key_room_pt`.
fn plot_area(rect: PixelRect, typo: &Typography, key_room_pt: f32) -> PixelRect {
    let s = typo.em() * typo.pixels_per_point;
    let [l, t, r, b] = typo.plot_insets_em;
    rect.inset(
        l * s,
        t * s + key_room_pt * typo.pixels_per_point,
        r * s,
        b * s,
    )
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
            g.clouds.prepare(dev, q, &view, &clouds)?;
            Ok(geometry)
        }
        (
            PanelKind::Waterfall(wf),
            Prepared::Waterfall {
                viewport,
                camera,
                bar,
                ..
            },
        ) => {
            let (viewport, camera) = (*viewport, *camera);
            // The colour bar as 1-px rows of its colours.
            let mut bar_lines: Vec<(Vec<[f32; 2]>, Rgba, f32)> = Vec::new();
            if let (Some(b), Some(cb)) = (bar, &wf.colour_bar) {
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
            let edges = crate::unit_box_edges();
            let mut lines: Vec<Line3d<'_>> = rows
                .iter()
                .map(|s| Line3d {
                    points: s,
                    color: [1.0, 1.0, 1.0, 0.55],
                    width_px: 1.0 * mark,
                })
                .collect();
            lines.extend(edges.iter().map(|e| Line3d {
                points: e,
                color: [0.45, 0.45, 0.5, 0.9],
                width_px: 1.0 * mark,
            }));
            lines.extend(wf.order_lines.iter().map(|(pts, _, c)| Line3d {
                points: pts,
                color: *c,
                width_px: 1.6 * mark,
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

/// Rows between two slice lines drawn on a waterfall's surface: about 25 slices however
/// fine the surface, fewer in a small panel so that they stay about 10 pt apart (denser,
/// they would hide the surface under them).
fn slice_step(n_rows: usize, viewport: &Viewport, typo: &Typography) -> usize {
    let height_pt = viewport.height_px as f32 / typo.pixels_per_point;
    let slices = (height_pt / 10.0).clamp(5.0, 25.0) as usize;
    (n_rows / slices).max(1)
}

/// `area` less a strip at its right for a colour bar (the bar, its tick labels and its name),
/// and the bar's rectangle; `s` is pixels per em.
fn with_bar_room(area: PixelRect, bar: bool, s: f32) -> (PixelRect, Option<PixelRect>) {
    if !bar {
        return (area, None);
    }
    let inner = area.inset(0.0, 0.0, 64.0 * s, 0.0);
    let h = (0.8 * inner.height_px)
        .min(inner.height_px - 4.0 * s)
        .max(0.0);
    let bar = PixelRect::new(
        inner.right_px() + 10.0 * s,
        inner.y_px + 0.5 * (inner.height_px - h),
        9.0 * s,
        h,
    );
    (inner, Some(bar))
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

/// Where a panel's data goes: its viewport and data-to-pixel view (no GPU needed).
fn panel_geometry(
    rect: PixelRect,
    size: [u32; 2],
    typo: &Typography,
    kind: &PanelKind,
    key_room_pt: f32,
) -> Prepared {
    match kind {
        PanelKind::Plot(p) => {
            let s = typo.em() * typo.pixels_per_point;
            let area = plot_area(rect, typo, key_room_pt);
            let (area, bar) = with_bar_room(area, p.colour_bar.is_some(), s);
            let viewport = Viewport::new(area, size);
            Prepared::Plot {
                view: PlotView::new(viewport, p.x_range, p.y_range),
                panel: rect,
                bar,
                key_room_pt,
            }
        }
        PanelKind::Waterfall(wf) => {
            let s = typo.em() * typo.pixels_per_point;
            let (inner, bar) = with_bar_room(
                rect.inset(20.0 * s, 28.0 * s, 20.0 * s, 8.0 * s),
                wf.colour_bar.is_some(),
                s,
            );
            let viewport = Viewport::new(inner, size);
            // Room around the box for the tick labels and axis names.
            let camera = if wf.fit_camera {
                wf.camera.fitted(&viewport, 0.72)
            } else {
                wf.camera
            };
            Prepared::Waterfall {
                viewport,
                camera,
                bar,
                panel: rect,
            }
        }
        PanelKind::Gears(gv) => {
            let viewport = Viewport::new(plot_area(rect, typo, 0.0), size);
            Prepared::Gears {
                view: PlotView::equal_aspect(viewport, gv.centre_m, gv.width_m),
                panel: rect,
            }
        }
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
