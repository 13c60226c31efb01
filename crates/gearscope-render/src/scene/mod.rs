//! A figure as plain data (panels of lines, point clouds, bands, surfaces, gears and text), and
//! the GPU pass that draws it into any target: the same `render` serves PNG export and the
//! window.
//!
//! - `data.rs`: the plain data ([`Scene`], [`Panel`], [`Plot2d`], …);
//! - this file: where everything goes (typography, panel rectangles, plot geometry), shared
//!   by the GPU pass, the text and the vector output;
//! - `renderer.rs`: the GPU pass ([`SceneRenderer`]);
//! - `text.rs`: the text, one egui frame; `vector.rs`: the scene as a vector drawing.

use crate::overlay::{fitted_font, fitted_galley, MIN_TEXT_PT};
use crate::{
    axes_lines, draw_axes_3d, draw_axes_text, Axes3dSpec, AxesLines, AxesSpec, AxesStyle,
    AxisScale, GearRenderer, GpuContext, Line3d, LineRenderer, OffscreenTarget, OrbitCamera,
    Overlay, PassFormat, PixelRect, PlotView, PointCloud, PointColors, PointRenderer, Polyline,
    RenderError, Rgba, SurfaceGrid, SurfaceRenderer, Viewport,
};
use egui::{Align2, Color32, FontId, Pos2};

mod data;
mod renderer;
mod text;
mod vector;
pub use data::{
    Band, CellGrid, Cloud, ColourBar, GearsView, Line, Marker, Panel, PanelKind, Plot2d, Scene,
    Waterfall3d, WHITE,
};
pub use renderer::{render_scene, render_scene_with, SceneRenderer};
use text::scene_text;
pub use text::{scene_text_boxes, text_layout_problems, TextBox};
pub use vector::scene_drawing;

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
