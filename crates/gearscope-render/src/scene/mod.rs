//! A figure as plain data (panels of lines, point clouds, bands, surfaces, gears and text), and
//! the GPU pass that draws it into any target: the same `render` serves PNG export and the
//! window.
//!
//! - `data.rs`: the plain data ([`Scene`], [`Panel`], [`Plot2d`], …);
//! - this file: where everything goes (typography, panel rectangles, plot geometry), shared
//!   by the GPU pass, the text and the vector output;
//! - `renderer.rs`: the GPU pass ([`SceneRenderer`]);
//! - `text.rs`: the text, one egui frame; `vector.rs`: the scene as a vector drawing.

pub use crate::overlay::{
    fitted_axis_ticks, label_width_em, labelled_axis_ticks, si_prefix, title_galley, typeset,
    PrefixPlan, TickRoom, MAX_TICKS, MIN_TICKS,
};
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
    Band, CellGrid, Cloud, ColourBar, GearsView, Line, Marker, MarkerShape, Panel, PanelKind,
    Plot2d, Scene, Waterfall3d, WHITE,
};
pub use renderer::{render_scene, render_scene_with, SceneRenderer};
pub use text::{
    axes_ticks, bold_family, fonts, scene_text_boxes, text_layout_problems, AxisKind, AxisTicks,
    TextBox, DEJAVU_SANS_BOLD_TTF, DEJAVU_SANS_TTF, FONT_FAMILY_NAME, KEY_MARKS,
};
use text::{marker_label_pt, scene_text};
pub use vector::scene_drawing;

const TITLE_SPACE_PT: f32 = 30.0;
const NOTE_SPACE_PT: f32 = 18.0;
/// Top of the figure's key when there is no title [em].
const KEY_TOP_EM: f32 = 4.0;
/// Width of a key's or title's character, on average [em of its size] (DejaVu Sans), for
/// the estimates of how many lines they wrap into.
const CHAR_WIDTH_EM: f32 = 0.56;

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
    /// The figure title at the top (false: none and no room kept for it, for journals that
    /// set captions themselves: `figure --no-title`).
    pub show_title: bool,
    /// One SI prefix per quantity across the figure's panels ([`Typography::for_scene`]);
    /// empty: each axis chooses its own.
    pub prefixes: PrefixPlan,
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
            show_title: true,
            prefixes: PrefixPlan::default(),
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
            show_title: true,
            prefixes: PrefixPlan::default(),
            mark_scale: 0.5,
            // Room at the right for half of the last tick label.
            plot_insets_em: [78.0, 26.0, 24.0, 46.0],
        }
    }

    /// The spacing unit (see the type's note).
    pub fn em(&self) -> f32 {
        (self.tick_pt / 12.0).max(0.1)
    }

    /// The light axes style at these sizes (with this typography's prefixes).
    pub fn axes_style(&self) -> AxesStyle {
        AxesStyle {
            line_pt: self.mark_scale,
            prefixes: self.prefixes,
            ..AxesStyle::light().sized(self.tick_pt, self.label_pt, self.panel_title_pt)
        }
    }

    /// This typography with one SI prefix per quantity across `scene`'s panels: every axis
    /// (and colour bar) of one label ("time t [s]") is written with the prefix of the
    /// largest magnitude any of them reaches, so a figure never mixes ms and s for one
    /// quantity. Every layout of a scene (GPU, vector, text checks) starts from it.
    pub fn for_scene(&self, scene: &Scene) -> Typography {
        let mut prefixes = PrefixPlan::default();
        for panel in &scene.panels {
            match &panel.kind {
                PanelKind::Plot(p) => {
                    prefixes.include(&p.x_label, p.x_range);
                    if !p.y_log {
                        prefixes.include(&p.y_label, p.y_range);
                    }
                    if let Some(cb) = p.colour_bar.as_ref().filter(|cb| !cb.log) {
                        prefixes.include(&cb.label, cb.range);
                    }
                }
                PanelKind::Waterfall(wf) => {
                    prefixes.include(&wf.x_label, wf.x_range);
                    prefixes.include(&wf.z_label, wf.z_range);
                    if !wf.y_log {
                        prefixes.include(&wf.y_label, wf.y_range);
                    }
                }
                PanelKind::Gears(_) => {}
            }
        }
        Typography { prefixes, ..*self }
    }
}
/// Width kept free at each end of the title line [pt] (the app's export button sits there).
pub const TITLE_CORNER_PT: f32 = 50.0;

/// Each panel's rectangle [px]: its share of the figure below the title and key (and above
/// the settings line when shown).
fn panel_rects(scene: &Scene, size: [u32; 2], typo: &Typography) -> Vec<PixelRect> {
    let (w, h) = (size[0] as f32, size[1] as f32);
    let (ppp, em) = (typo.pixels_per_point, typo.em());
    // A print title wider than the figure wraps: room for its extra lines (estimated from
    // its characters, at the smallest size it may take).
    let title_width = w / ppp - 2.0 * TITLE_CORNER_PT * em;
    let est =
        scene.title.chars().count() as f32 * CHAR_WIDTH_EM * MIN_TEXT_PT.min(typo.figure_title_pt);
    let extra_lines = if typo.mark_scale < 1.0 {
        (est / title_width.max(1.0)).ceil().max(1.0) - 1.0
    } else {
        0.0
    };
    // The figure's key under the title (at the top without one).
    let key_lines = key_lines(&scene.legend, typo, w / ppp - 16.0 * em);
    let key_pt = key_lines * 1.3 * typo.small_pt.max(MIN_TEXT_PT);
    let top = if typo.show_title {
        (TITLE_SPACE_PT * em + extra_lines * 1.25 * MIN_TEXT_PT + key_pt) * ppp
    } else if key_lines > 0.0 {
        ((KEY_TOP_EM + 1.0) * em + key_pt) * ppp
    } else {
        4.0 * em * ppp
    };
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

/// Each panel's rectangle [pt] (left, top, right, bottom) as `scene` is laid out at `size`
/// with `typo`: its share of the figure below the title and key.
pub fn panel_rects_pt(scene: &Scene, size: [u32; 2], typo: &Typography) -> Vec<[f32; 4]> {
    let ppp = typo.pixels_per_point;
    panel_rects(scene, size, typo)
        .into_iter()
        .map(|r| {
            [
                r.x_px / ppp,
                r.y_px / ppp,
                r.right_px() / ppp,
                r.bottom_px() / ppp,
            ]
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
    Waterfall(WaterfallPanel),
    Gears {
        view: PlotView,
        panel: PixelRect,
    },
}

/// A waterfall panel as laid out: the box's viewport and camera, its colour bar and the
/// whole panel [px].
struct WaterfallPanel {
    viewport: Viewport,
    camera: OrbitCamera,
    /// The colour bar's rectangle [px], when shown.
    bar: Option<PixelRect>,
    panel: PixelRect,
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

/// A plot's axes: its names and scales, and room above it for the scene's keys
/// (`key_room_pt`) and its markers' names.
fn plot_spec<'a>(
    p: &'a Plot2d,
    typo: &Typography,
    panel: PixelRect,
    key_room_pt: f32,
) -> AxesSpec<'a> {
    AxesSpec {
        key_room_pt: key_room_pt + marker_row_pt(p, typo),
        ..axes_spec(&p.title, &p.x_label, &p.y_label, p.y_log, typo, panel)
    }
}

/// Height [pt] of the row over a plot for its markers' names (fₘ, 2fₘ: never over the data),
/// with its gap; 0 without named markers. Plots side by side in a figure are alike (their
/// markers too), so they keep one height.
fn marker_row_pt(p: &Plot2d, typo: &Typography) -> f32 {
    if p.markers.iter().any(|m| !m.label.trim().is_empty()) {
        1.25 * marker_label_pt(typo) + 2.0 * typo.em()
    } else {
        0.0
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

/// Height [pt] of a plot's key (its legend, as one centred line of entries, wrapped to the
/// plot's width) with its gaps: the key sits between the panel's title and the plot, never
/// over the data.
fn key_room_pt(p: &Plot2d, panel: PixelRect, typo: &Typography) -> f32 {
    if p.legend.is_empty() {
        return 0.0;
    }
    let plot = plot_area(panel, typo, 0.0);
    let lines = key_lines(&p.legend, typo, plot.width_px / typo.pixels_per_point);
    lines * 1.25 * typo.small_pt.max(MIN_TEXT_PT) + 4.0 * typo.em()
}

/// Lines a key (`text::key_galley`: a mark, a space and a name per entry, four spaces apart,
/// at the small size) wraps into at `width_pt`, estimated from its characters; 0 for no key.
fn key_lines(entries: &[(String, Rgba)], typo: &Typography, width_pt: f32) -> f32 {
    if entries.is_empty() {
        return 0.0;
    }
    let chars: usize = entries.iter().map(|(l, _)| l.chars().count() + 5).sum();
    let size = typo.small_pt.max(MIN_TEXT_PT);
    (chars as f32 * CHAR_WIDTH_EM * size / width_pt.max(1.0))
        .ceil()
        .max(1.0)
}

/// A cell grid as filled rectangles [px], one per run of equal colour along each row,
/// clipped to the plot `vr` (shared by the GPU and vector output). Every edge is snapped to
/// a whole pixel, so that neighbouring cells share their edge exactly: the GPU fills whole
/// pixel rows and columns, never half a pixel twice (which showed as faint bands).
fn cell_runs(view: &PlotView, vr: PixelRect, grid: &CellGrid) -> Vec<(PixelRect, Rgba)> {
    let nx = grid.x_edges.len().saturating_sub(1);
    let ny = grid.y_edges.len().saturating_sub(1);
    let mut out = Vec::new();
    if nx == 0 || ny == 0 || grid.colors.len() != nx * ny {
        return out;
    }
    // A pixel coordinate on the pixel grid, inside lo..hi (themselves snapped).
    let snap = |v: f32, lo: f32, hi: f32| v.round().clamp(lo.round(), hi.round());
    let (x0, y0) = (grid.x_edges[0], grid.y_edges[0]);
    let x_px: Vec<f32> = grid
        .x_edges
        .iter()
        .map(|&x| snap(view.data_to_px(x, y0)[0], vr.x_px, vr.right_px()))
        .collect();
    for j in 0..ny {
        let ya = snap(
            view.data_to_px(x0, grid.y_edges[j])[1],
            vr.y_px,
            vr.bottom_px(),
        );
        let yb = snap(
            view.data_to_px(x0, grid.y_edges[j + 1])[1],
            vr.y_px,
            vr.bottom_px(),
        );
        let (lo, hi) = (ya.min(yb), ya.max(yb));
        if hi <= lo {
            // Thinner than half a pixel: its neighbours cover it.
            continue;
        }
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
        // A run narrower than half a pixel snaps to nothing: its neighbours cover it.
        for (a, b, c) in runs.into_iter().filter(|r| (r.1 - r.0).abs() >= 1.0) {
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
            let area = plot_area(rect, typo, key_room_pt + marker_row_pt(p, typo));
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
            // A fitted box and its text fill the panel below its title; the window's orbit
            // keeps room around the box for them.
            let margins = if wf.fit_camera {
                let title = crate::axes3d::title_room_pt(&wf.title, typo.panel_title_pt, typo.em());
                [4.0 * s, title * typo.pixels_per_point, 4.0 * s, 4.0 * s]
            } else {
                [20.0 * s, 28.0 * s, 20.0 * s, 8.0 * s]
            };
            let (inner, bar) = with_bar_room(
                rect.inset(margins[0], margins[1], margins[2], margins[3]),
                wf.colour_bar.is_some(),
                s,
            );
            let viewport = Viewport::new(inner, size);
            let camera = if wf.fit_camera {
                fit_waterfall_camera(wf, &viewport, waterfall_bounds(rect, bar, typo), typo)
            } else {
                wf.camera
            };
            Prepared::Waterfall(WaterfallPanel {
                viewport,
                camera,
                bar,
                panel: rect,
            })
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

/// Where a waterfall panel's text stays [pt]: the panel, left of its colour bar (as the text
/// pass draws it).
fn waterfall_bounds(panel: PixelRect, bar: Option<PixelRect>, typo: &Typography) -> egui::Rect {
    let ppp = typo.pixels_per_point;
    let right = bar.map_or(panel.right_px(), |b| b.x_px - 4.0 * typo.em() * ppp);
    egui::Rect::from_min_max(
        Pos2::new(panel.x_px / ppp, panel.y_px / ppp),
        Pos2::new(right / ppp, panel.bottom_px() / ppp),
    )
}

/// A waterfall panel's names as the text pass writes them: typeset, and the vertical axis
/// unnamed where a colour bar names the amplitude.
struct WaterfallNames {
    title: String,
    x: String,
    y: String,
    z: String,
}

impl WaterfallNames {
    fn of(wf: &Waterfall3d) -> WaterfallNames {
        WaterfallNames {
            title: crate::overlay::typeset(&wf.title),
            x: crate::overlay::typeset(&wf.x_label),
            y: if wf.colour_bar.is_some() {
                String::new()
            } else {
                crate::overlay::typeset(&wf.y_label)
            },
            z: crate::overlay::typeset(&wf.z_label),
        }
    }

    /// The axes of `wf` with these names, their text kept inside `bounds` [pt].
    fn spec(&self, wf: &Waterfall3d, typo: &Typography, bounds: egui::Rect) -> Axes3dSpec<'_> {
        Axes3dSpec {
            title: &self.title,
            x_label: &self.x,
            y_label: &self.y,
            z_label: &self.z,
            x_range: wf.x_range,
            y_range: wf.y_range,
            z_range: wf.z_range,
            y_scale: if wf.y_log {
                AxisScale::Log10
            } else {
                AxisScale::Linear
            },
            style: typo.axes_style(),
            bounds_pt: Some(bounds),
        }
    }
}

/// The axes text of a laid-out waterfall panel (estimated extents).
fn waterfall_layout(
    wf: &Waterfall3d,
    w: &WaterfallPanel,
    typo: &Typography,
) -> crate::axes3d::Layout3d {
    let names = WaterfallNames::of(wf);
    let spec = names.spec(wf, typo, waterfall_bounds(w.panel, w.bar, typo));
    crate::axes3d::layout_axes_3d(&w.camera, &w.viewport, &spec, typo.pixels_per_point)
}

/// Where the text pass puts the order lines' names [pt], with their veils (estimated
/// extents): bottom-centre 2 em above each line's last point, from left to right, each moved
/// up past those it would meet.
fn order_label_rects(
    wf: &Waterfall3d,
    viewport: &Viewport,
    camera: &OrbitCamera,
    typo: &Typography,
) -> Vec<egui::Rect> {
    let (ppp, em) = (typo.pixels_per_point, typo.em());
    let size = typo.small_pt.max(MIN_TEXT_PT);
    let mut at: Vec<(Pos2, &str)> = wf
        .order_lines
        .iter()
        .filter_map(|(pts, label, _)| {
            let last = glam::Vec3::from(*pts.last()?);
            let px = camera
                .project(viewport, last)
                .filter(|_| last.is_finite())?;
            Some((
                Pos2::new(px[0] / ppp, px[1] / ppp - 2.0 * em),
                label.as_str(),
            ))
        })
        .collect();
    at.sort_by(|a, b| a.0.x.total_cmp(&b.0.x));
    let mut placed: Vec<egui::Rect> = Vec::new();
    for (p, label) in at {
        // The name follows a line mark in the line's colour ("━ fₘ").
        let text = format!("━\u{a0}{}", crate::overlay::typeset(label));
        let mut r = Align2::CENTER_BOTTOM.anchor_size(p, crate::axes3d::text_size(&text, size));
        for _ in 0..20 {
            let Some(hit) = placed.iter().find(|q| q.expand(0.5 * em).intersects(r)) else {
                break;
            };
            let up = hit.top() - 1.0 * em - r.bottom();
            r = r.translate(egui::vec2(0.0, up));
        }
        placed.push(r);
    }
    placed.into_iter().map(|r| r.expand(1.0 * em)).collect()
}

/// The slices drawn on a waterfall's surface (every few spectra): white, half covering.
const SLICE_COLOR: Rgba = [1.0, 1.0, 1.0, 0.55];
/// Width of a waterfall's order lines [pt at the screen's scale, as a line's `width_px`].
const ORDER_LINE_PT: f32 = 1.2;

/// A straight line of a waterfall's frame in box coordinates, `width_pt` wide (at the
/// screen's scale): the edges of the far walls and the amplitude grid on them.
/// `on_floor` lines lie on the floor, where the surface may lie on them too (they are drawn
/// over it there); the others stand on the walls behind the surface.
struct FrameLine {
    ends: [[f32; 3]; 2],
    color: Rgba,
    width_pt: f32,
    on_floor: bool,
}

/// The frame of a waterfall panel: the edges of the floor, the back wall and the far side
/// wall (none in front of the surface: they would cross the ridges), and light lines on the
/// two walls at the amplitude axis's ticks to read heights against.
fn waterfall_frame_lines(
    wf: &Waterfall3d,
    w: &WaterfallPanel,
    typo: &Typography,
) -> Vec<FrameLine> {
    let eye = w.camera.eye_in_box();
    let mut out: Vec<FrameLine> = crate::surface::far_box_edges(eye)
        .into_iter()
        .map(|ends| FrameLine {
            on_floor: ends[0][1] == 0.0 && ends[1][1] == 0.0,
            ends,
            color: [0.45, 0.45, 0.5, 0.9],
            width_pt: 1.0,
        })
        .collect();
    let layout = waterfall_layout(wf, w, typo);
    let heights: Vec<f32> = layout
        .axes
        .iter()
        .filter(|(axis, _)| *axis == 1)
        .flat_map(|(_, a)| a.fractions.iter().copied())
        .filter(|h| (0.01..0.99).contains(h))
        .collect();
    out.extend(
        crate::surface::far_wall_grid(eye, &heights)
            .into_iter()
            .map(|ends| FrameLine {
                ends,
                color: [0.72, 0.72, 0.76, 0.85],
                width_pt: 0.6,
                on_floor: false,
            }),
    );
    out
}

/// Stretches of the box (width along the frequency, height) a fitted waterfall tries: the one
/// whose box and text fill the panel best, with 4 to 6 ticks on each axis, is kept.
const BOX_WIDTHS: [f32; 4] = [1.0, 1.35, 1.7, 2.1];
const BOX_HEIGHTS: [f32; 6] = [1.0, 0.85, 1.2, 0.7, 1.45, 0.55];

/// The camera of a fitted waterfall: its view direction, with the distance, target and box
/// stretch at which the box, its axes' text and the order lines' names fill `viewport` (the
/// panel below its title) as fully as they can without running out of it.
fn fit_waterfall_camera(
    wf: &Waterfall3d,
    viewport: &Viewport,
    bounds: egui::Rect,
    typo: &Typography,
) -> OrbitCamera {
    let ppp = typo.pixels_per_point;
    let names = WaterfallNames::of(wf);
    let spec = names.spec(wf, typo, bounds);
    let vr = viewport.rect();
    let room = egui::Rect::from_min_max(
        Pos2::new(vr.x_px / ppp, vr.y_px / ppp),
        Pos2::new(vr.right_px() / ppp, vr.bottom_px() / ppp),
    );
    if room.width() < 1.0 || room.height() < 1.0 {
        return wf.camera.fitted(viewport, 0.72);
    }
    // A rectangle [pt] in normalised device coordinates of the viewport (y up).
    let to_ndc = |r: egui::Rect| {
        let x = |v: f32| (v - room.left()) / room.width() * 2.0 - 1.0;
        let y = |v: f32| 1.0 - (v - room.top()) / room.height() * 2.0;
        [x(r.left()), y(r.bottom()), x(r.right()), y(r.top())]
    };
    // The box's outline and everything drawn with it [pt].
    let extent = |cam: &OrbitCamera| -> Option<(egui::Rect, egui::Rect)> {
        let layout = crate::axes3d::layout_axes_3d(cam, viewport, &spec, ppp);
        let outline = layout.box_rect()?;
        let all = layout
            .axis_texts()
            .map(|t| t.rect)
            .chain(order_label_rects(wf, viewport, cam, typo))
            .fold(outline, |a, r| a.union(r));
        Some((outline, all))
    };
    let mut best: Option<(f32, OrbitCamera)> = None;
    let stretches = BOX_WIDTHS
        .iter()
        .flat_map(|&w| BOX_HEIGHTS.iter().map(move |&h| (w, h)));
    for (width, height) in stretches {
        let start = OrbitCamera {
            box_scale: glam::Vec3::new(width, height, 1.0),
            ..wf.camera
        };
        let mut cam = start.fitted_into(viewport, to_ndc(room.shrink2(room.size() * 0.15)));
        // The text's reach beyond the box is nearly the same at any size: give the box the
        // room less that reach, and again, until it settles.
        for _ in 0..5 {
            let Some((outline, all)) = extent(&cam) else {
                break;
            };
            let target = egui::Rect::from_min_max(
                Pos2::new(
                    room.left() + (outline.left() - all.left()),
                    room.top() + (outline.top() - all.top()),
                ),
                Pos2::new(
                    room.right() - (all.right() - outline.right()),
                    room.bottom() - (all.bottom() - outline.bottom()),
                ),
            );
            if target.width() < 0.2 * room.width() || target.height() < 0.2 * room.height() {
                break;
            }
            cam = start.fitted_into(viewport, to_ndc(target));
        }
        let Some((_, all)) = extent(&cam) else {
            continue;
        };
        // The share of the room filled, less four times what runs out of it, less for each
        // tick an axis has too few or too many (a short edge holds fewer labels apart), and a
        // little for a box far from a cube.
        let inside = all.intersect(room);
        let inside_area = if inside.is_positive() {
            inside.area()
        } else {
            0.0
        };
        let (fewest, most) = (
            *crate::axes3d::TICKS_3D.start(),
            *crate::axes3d::TICKS_3D.end(),
        );
        let off_ticks: usize = crate::axes3d::layout_axes_3d(&cam, viewport, &spec, ppp)
            .axes
            .iter()
            .map(|(_, a)| {
                let n = a.ticks.len();
                fewest.saturating_sub(n) + n.saturating_sub(most)
            })
            .sum();
        let score = (inside_area - 4.0 * (all.area() - inside_area)) / room.area()
            - 0.15 * off_ticks as f32
            - 0.03 * (width.ln().abs() + height.ln().abs());
        if best.is_none_or(|(s, _)| score > s + 0.005) {
            best = Some((score, cam));
        }
    }
    best.map_or_else(|| wf.camera.fitted(viewport, 0.72), |(_, cam)| cam)
}

/// A 3-D axis of a laid-out waterfall panel: its name and tick labels as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisLabels {
    /// The box axis: 0 = x (frequency), 1 = y (amplitude), 2 = z (the swept parameter).
    pub axis: usize,
    /// The axis name, with the SI prefix of its ticks; empty when unnamed.
    pub name: String,
    pub ticks: Vec<String>,
}

/// Where a panel's parts lie once laid out, in points (left, top, right, bottom; y down): for
/// checks of a figure's layout.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLayout {
    /// The panel's share of the figure.
    pub panel_pt: [f32; 4],
    /// Where the data go: a plot's frame, or a 3-D box's projected corners' bounding box.
    pub data_pt: [f32; 4],
    pub colour_bar_pt: Option<[f32; 4]>,
    /// A 3-D waterfall's axes (those drawn); empty for other panels.
    pub axes_3d: Vec<AxisLabels>,
    /// A 3-D waterfall's box corners as projected; empty for other panels.
    pub box_corners_pt: Vec<[f32; 2]>,
}

/// The layout of every panel of `scene` at `size` with `typo`, as the renderer and the vector
/// output lay it out.
pub fn panel_layouts(scene: &Scene, size: [u32; 2], typo: &Typography) -> Vec<PanelLayout> {
    let ppp = typo.pixels_per_point;
    let pt = |r: PixelRect| {
        [
            r.x_px / ppp,
            r.y_px / ppp,
            r.right_px() / ppp,
            r.bottom_px() / ppp,
        ]
    };
    let rects = panel_rects(scene, size, typo);
    let key_room = scene_key_room_pt(scene, &rects, typo);
    scene
        .panels
        .iter()
        .zip(rects)
        .map(|(panel, rect)| {
            let mut out = PanelLayout {
                panel_pt: pt(rect),
                data_pt: pt(rect),
                colour_bar_pt: None,
                axes_3d: Vec::new(),
                box_corners_pt: Vec::new(),
            };
            match (
                &panel.kind,
                panel_geometry(rect, size, typo, &panel.kind, key_room),
            ) {
                (_, Prepared::Plot { view, bar, .. }) => {
                    out.data_pt = pt(view.viewport.rect());
                    out.colour_bar_pt = bar.map(pt);
                }
                (PanelKind::Waterfall(wf), Prepared::Waterfall(w)) => {
                    let layout = waterfall_layout(wf, &w, typo);
                    if let Some(r) = layout.box_rect() {
                        out.data_pt = [r.left(), r.top(), r.right(), r.bottom()];
                    }
                    out.colour_bar_pt = w.bar.map(pt);
                    out.box_corners_pt = layout.corners.iter().map(|p| [p.x, p.y]).collect();
                    out.axes_3d = layout
                        .axes
                        .iter()
                        .map(|(axis, a)| AxisLabels {
                            axis: *axis,
                            name: a.name.as_ref().map_or(String::new(), |n| n.text.clone()),
                            ticks: a.ticks.iter().map(|t| t.text.clone()).collect(),
                        })
                        .collect();
                }
                (_, Prepared::Gears { view, .. }) => out.data_pt = pt(view.viewport.rect()),
                _ => {}
            }
            out
        })
        .collect()
}
