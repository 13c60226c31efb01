//! A scene's text: the figures' typeface ([`fonts`]), the figure title and key, each panel's
//! axes text, keys, direct labels and colour bars, all through one egui frame; and that frame
//! laid out without a GPU, to check sizes and overlaps before anything is rendered
//! ([`text_layout_problems`], [`axes_ticks`]).

use std::sync::Arc;

use super::*;
use crate::overlay::{layout_axes, rich_job};
use crate::vector::{Drawing, Item};

/// DejaVu Sans, the figures' typeface (a regular weight: egui's default, Ubuntu Light, prints
/// too thin at 7 pt), with the Greek, subscripts, minus sign and key marks the figures use.
/// Licence and source: `assets/fonts/`.
pub const DEJAVU_SANS_TTF: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
/// DejaVu Sans Bold, for panel letters "(a)".
pub const DEJAVU_SANS_BOLD_TTF: &[u8] =
    include_bytes!("../../../../assets/fonts/DejaVuSans-Bold.ttf");
/// The typeface's family name, as an SVG or PDF asks for it.
pub const FONT_FAMILY_NAME: &str = "DejaVu Sans";
/// egui's names of the two faces.
const REGULAR_FACE: &str = "DejaVu Sans";
const BOLD_FACE: &str = "DejaVu Sans Bold";

/// The egui family of bold text (defined by [`fonts`]).
pub fn bold_family() -> egui::FontFamily {
    egui::FontFamily::Name(BOLD_FACE.into())
}

/// egui's fonts for figures and the window alike (so that screen and print agree): DejaVu
/// Sans first in the proportional family, then egui's defaults as fallbacks; a family for
/// bold ([`bold_family`]); monospace keeps Hack first.
pub fn fonts() -> egui::FontDefinitions {
    let mut defs = egui::FontDefinitions::default();
    defs.font_data.insert(
        REGULAR_FACE.to_owned(),
        Arc::new(egui::FontData::from_static(DEJAVU_SANS_TTF)),
    );
    defs.font_data.insert(
        BOLD_FACE.to_owned(),
        Arc::new(egui::FontData::from_static(DEJAVU_SANS_BOLD_TTF)),
    );
    let fallbacks: Vec<String> = defs
        .families
        .get(&egui::FontFamily::Proportional)
        .cloned()
        .unwrap_or_default();
    let proportional: Vec<String> = std::iter::once(REGULAR_FACE.to_owned())
        .chain(fallbacks.iter().cloned())
        .collect();
    let bold: Vec<String> = [BOLD_FACE, REGULAR_FACE]
        .into_iter()
        .map(str::to_owned)
        .chain(fallbacks)
        .collect();
    defs.families
        .insert(egui::FontFamily::Proportional, proportional);
    defs.families.insert(bold_family(), bold);
    if let Some(mono) = defs.families.get_mut(&egui::FontFamily::Monospace) {
        let at = mono.len().min(1);
        mono.insert(at, REGULAR_FACE.to_owned());
    }
    defs
}

/// The dark ink of figure text (keys, labels, notes).
const INK: Color32 = Color32::from_rgb(20, 20, 24);

/// The marks a key entry may begin with (a marker's shape, a line, a band): drawn in the
/// entry's colour, the rest of the entry in ink. An entry without one gets ■.
pub const KEY_MARKS: [char; 7] = ['●', '■', '▲', '▼', '◆', '━', '▬'];

/// Every text of a scene (title, settings line, each panel's axes, keys and labels).
pub(super) fn scene_text(
    ui: &mut egui::Ui,
    scene: &Scene,
    prepared: &[Prepared],
    size: [u32; 2],
    typo: &Typography,
) {
    let (w, h) = (size[0] as f32, size[1] as f32);
    let (ppp, em) = (typo.pixels_per_point, typo.em());
    let painter = ui.painter();
    let mut key_top = KEY_TOP_EM * em;
    if typo.show_title {
        // Centred between two corners kept free (the app puts a button in one), and set
        // smaller rather than cut where a narrow view cannot hold it.
        let title_width = w / ppp - 2.0 * TITLE_CORNER_PT * em;
        let t = typo.figure_title_pt;
        let galley = if typo.show_note && t >= 16.0 {
            // The screen's rule: one line, shrunk to 11 pt at most.
            let font = fitted_font(painter, &scene.title, t, t * 11.0 / 16.0, title_width);
            painter.layout_job(rich_job(painter, &scene.title, font.size, INK))
        } else {
            fitted_galley(painter, &scene.title, t, title_width, INK)
        };
        let g = galley.rect;
        key_top = 8.0 * em + g.height() + 2.0 * em;
        painter.galley(
            Pos2::new(
                w / ppp * 0.5 - 0.5 * (g.min.x + g.max.x),
                8.0 * em - g.min.y,
            ),
            galley,
            INK,
        );
    }
    if !scene.legend.is_empty() {
        let key = key_galley(painter, &scene.legend, typo, w / ppp - 16.0 * em);
        let k = key.rect;
        painter.galley(
            Pos2::new(w / ppp * 0.5 - 0.5 * (k.min.x + k.max.x), key_top - k.min.y),
            key,
            INK,
        );
    }
    if typo.show_note {
        let n = typo.note_pt;
        let note = typeset(&scene.note);
        painter.text(
            Pos2::new(8.0 * em, h / ppp - 4.0 * em),
            Align2::LEFT_BOTTOM,
            &note,
            fitted_font(painter, &note, n, n * 0.8, w / ppp - 16.0 * em),
            Color32::from_rgb(70, 70, 80),
        );
    }
    for (panel, prep) in scene.panels.iter().zip(prepared) {
        panel_text(ui, panel, prep, typo);
    }
}

/// One text of a laid-out scene: what it says, its size and where it lies.
#[derive(Debug, Clone, PartialEq)]
pub struct TextBox {
    pub text: String,
    /// The largest font size in it [pt].
    pub size_pt: f32,
    /// Its ink's bounding box [pt]: left, top, right, bottom.
    pub rect_pt: [f32; 4],
}

/// Every text of `scene` as it is laid out at `size` with `typo` (and the scene's one
/// prefix per quantity, [`Typography::for_scene`]), without a GPU: the same egui frame the
/// renderer paints (for checks of sizes and overlaps before rendering).
pub fn scene_text_boxes(scene: &Scene, size: [u32; 2], typo: &Typography) -> Vec<TextBox> {
    let typo = typo.for_scene(scene);
    let shapes = scene_overlay_shapes(scene, size, &typo);
    let mut boxes = Vec::new();
    fn collect(shape: &egui::Shape, out: &mut Vec<TextBox>) {
        match shape {
            egui::Shape::Vec(v) => v.iter().for_each(|s| collect(s, out)),
            egui::Shape::Text(t) => {
                let text = t.galley.job.text.clone();
                if text.trim().is_empty() {
                    return;
                }
                let r = t.visual_bounding_rect();
                out.push(TextBox {
                    text,
                    size_pt: t
                        .galley
                        .job
                        .sections
                        .iter()
                        .map(|s| s.format.font_id.size)
                        .fold(0.0, f32::max),
                    rect_pt: [r.min.x, r.min.y, r.max.x, r.max.y],
                });
            }
            _ => {}
        }
    }
    for clipped in &shapes {
        collect(&clipped.shape, &mut boxes);
    }
    boxes
}

/// The shapes of the overlay's egui frame for `scene` at `size` (coordinates in points),
/// laid out without a GPU: the text, veils and marks the renderer paints over the data.
pub(super) fn scene_overlay_shapes(
    scene: &Scene,
    size: [u32; 2],
    typo: &Typography,
) -> Vec<egui::epaint::ClippedShape> {
    let rects = panel_rects(scene, size, typo);
    let key_room = scene_key_room_pt(scene, &rects, typo);
    let prepared: Vec<Prepared> = scene
        .panels
        .iter()
        .zip(rects)
        .map(|(panel, rect)| panel_geometry(rect, size, typo, &panel.kind, key_room))
        .collect();
    let ctx = egui::Context::default();
    // The renderer's typeface (before the first frame, so that it lays out every text).
    ctx.set_fonts(fonts());
    let ppp = typo.pixels_per_point;
    let size_pt = egui::Vec2::new(size[0] as f32, size[1] as f32) / ppp;
    let mut raw = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(Pos2::ZERO, size_pt)),
        ..Default::default()
    };
    raw.viewports
        .entry(egui::ViewportId::ROOT)
        .or_default()
        .native_pixels_per_point = Some(ppp);
    let mut output = ctx.run_ui(raw, |ui| {
        egui::CentralPanel::no_frame().show(ui, |ui| scene_text(ui, scene, &prepared, size, typo));
    });
    // Nothing is painted: the font atlas's updates are dropped on purpose.
    output.textures_delta.clear();
    output.shapes
}

/// A key entry's mark (in the entry's colour) and the rest of its label (in ink): the
/// label's own leading mark ([`KEY_MARKS`]), else `default_mark`.
fn split_key_mark(label: &str, default_mark: char) -> (char, &str) {
    let mut chars = label.chars();
    match chars.next() {
        Some(c) if KEY_MARKS.contains(&c) => (c, chars.as_str().trim_start()),
        _ => (default_mark, label),
    }
}

/// A colour as it shows on white paper (a translucent band's tint), opaque.
fn on_white(c: Rgba) -> Color32 {
    let a = c[3].clamp(0.0, 1.0);
    let mix = |k: usize| c[k] * a + (1.0 - a);
    color32([mix(0), mix(1), mix(2), 1.0])
}

/// Appends one key entry to `job`: its mark in its colour, a no-break space, its label in
/// ink (so that a wrapped key never parts a mark from its name).
fn append_entry(
    job: &mut egui::text::LayoutJob,
    label: &str,
    color: Rgba,
    font: &FontId,
    default_mark: char,
) {
    let label = typeset(label);
    let (mark, rest) = split_key_mark(&label, default_mark);
    job.append(
        &mark.to_string(),
        0.0,
        egui::TextFormat::simple(font.clone(), on_white(color)),
    );
    job.append(
        &format!("\u{a0}{rest}"),
        0.0,
        egui::TextFormat::simple(font.clone(), INK),
    );
}

/// A key: its entries (a mark in the entry's colour, the label in ink) on one centred line
/// at the small size, four spaces apart, wrapped at `width_pt`.
fn key_galley(
    painter: &egui::Painter,
    entries: &[(String, Rgba)],
    typo: &Typography,
    width_pt: f32,
) -> Arc<egui::Galley> {
    let font = FontId::proportional(typo.small_pt.max(MIN_TEXT_PT));
    let mut job = egui::text::LayoutJob::default();
    for (i, (label, c)) in entries.iter().enumerate() {
        if i > 0 {
            job.append("    ", 0.0, egui::TextFormat::simple(font.clone(), INK));
        }
        append_entry(&mut job, label, *c, &font, '■');
    }
    job.wrap.max_width = width_pt;
    job.halign = egui::Align::Center;
    painter.layout_job(job)
}

fn color32(c: Rgba) -> Color32 {
    crate::color32(c)
}

/// The axes spec of a gear view (a length scale: no grid).
fn gears_spec<'a>(gv: &'a GearsView, typo: &Typography, panel: PixelRect) -> AxesSpec<'a> {
    AxesSpec {
        style: AxesStyle {
            grid: None,
            ..typo.axes_style()
        },
        ..axes_spec(&gv.title, "x [m]", "y [m]", false, typo, panel)
    }
}

/// Axis text, markers' labels, keys and notes of one panel.
fn panel_text(ui: &mut egui::Ui, panel: &Panel, prep: &Prepared, typo: &Typography) {
    let (ppp, em, small) = (typo.pixels_per_point, typo.em(), typo.small_pt);
    match (&panel.kind, prep) {
        (
            PanelKind::Plot(p),
            Prepared::Plot {
                view,
                panel,
                bar,
                key_room_pt,
                ..
            },
        ) => {
            let spec = plot_spec(p, typo, *panel, *key_room_pt);
            if let (Some(b), Some(cb)) = (bar, &p.colour_bar) {
                colour_bar_text(ui.painter(), b, cb, &spec.style, typo);
            }
            if !p.end_labels.is_empty() {
                let r = view.viewport.rect();
                let within = egui::Rect::from_min_max(
                    Pos2::new(r.x_px / ppp, r.y_px / ppp),
                    Pos2::new(r.right_px() / ppp, r.bottom_px() / ppp),
                );
                let at = p
                    .end_labels
                    .iter()
                    .map(|(xy, label, c)| {
                        let px = view.data_to_px(xy[0], xy[1]);
                        (
                            Pos2::new(px[0] / ppp, px[1] / ppp - 2.0 * em),
                            label.as_str(),
                            *c,
                        )
                    })
                    .collect();
                direct_labels(ui.painter(), at, Some(within), typo);
            }
            draw_axes_text(ui, view, &spec);
            let vr = view.viewport.rect();
            let painter = ui.painter();
            marker_labels(painter, p, view, typo);
            if !p.legend.is_empty() {
                // The key: one centred line of entries over the plot, wrapped to its width,
                // in the room `plot_spec` keeps under the title.
                let key = key_galley(painter, &p.legend, typo, vr.width_px / ppp);
                let k = key.rect;
                let centre_x = (vr.x_px + 0.5 * vr.width_px) / ppp;
                let top = vr.y_px / ppp - spec.key_room_pt + 1.5 * em;
                painter.galley(
                    Pos2::new(centre_x - 0.5 * (k.min.x + k.max.x), top - k.min.y),
                    key,
                    INK,
                );
            }
        }
        (PanelKind::Waterfall(wf), Prepared::Waterfall(w)) => {
            let (viewport, camera) = (&w.viewport, &w.camera);
            // The text stays in the panel, left of a colour bar, which names the amplitude
            // (the vertical axis keeps its ticks).
            let names = WaterfallNames::of(wf);
            let spec = names.spec(wf, typo, waterfall_bounds(w.panel, w.bar, typo));
            draw_axes_3d(ui, camera, viewport, &spec);
            let painter = ui.painter();
            if let (Some(b), Some(cb)) = (&w.bar, &wf.colour_bar) {
                colour_bar_text(painter, b, cb, &spec.style, typo);
            }
            // Order-line names at the lines' far ends.
            let ends: Vec<(Pos2, &str, Rgba)> = wf
                .order_lines
                .iter()
                .filter_map(|(pts, label, c)| {
                    let px = camera.project(viewport, glam::Vec3::from(*pts.last()?))?;
                    Some((
                        Pos2::new(px[0] / ppp, px[1] / ppp - 2.0 * em),
                        label.as_str(),
                        *c,
                    ))
                })
                .collect();
            direct_labels(painter, ends, None, typo);
        }
        (PanelKind::Gears(gv), Prepared::Gears { view, panel, .. }) => {
            let spec = gears_spec(gv, typo, *panel);
            draw_axes_text(ui, view, &spec);
            let vr = view.viewport.rect();
            let painter = ui.painter();
            // The first half of the notes down from the view's top left, the rest up from its
            // bottom left: the gears fill the middle.
            let wrap = (vr.width_px / ppp - 12.0 * em).max(24.0 * em);
            let font = FontId::proportional(small);
            let galleys: Vec<Arc<egui::Galley>> = gv
                .notes
                .iter()
                .map(|n| painter.layout(typeset(n), font.clone(), INK, wrap))
                .collect();
            let (top, bottom) = galleys.split_at(galleys.len().div_ceil(2));
            let x = vr.x_px / ppp + 6.0 * em;
            let mut y = vr.y_px / ppp + 4.0 * em;
            for galley in top {
                let height = galley.size().y;
                painter.galley(Pos2::new(x, y), galley.clone(), INK);
                y += height;
            }
            let mut y = vr.bottom_px() / ppp - 4.0 * em;
            for galley in bottom.iter().rev() {
                y -= galley.size().y;
                painter.galley(Pos2::new(x, y), galley.clone(), INK);
            }
        }
        _ => {}
    }
}

/// The size of a marker's label [pt] (the small size).
pub(super) fn marker_label_pt(typo: &Typography) -> f32 {
    typo.small_pt.max(MIN_TEXT_PT)
}

/// The markers' names (f_m, 2f_m …) in ink, each centred over the top end of its line in the
/// row kept above the plot (never over the data), moved right past the one before where
/// they would meet.
fn marker_labels(painter: &egui::Painter, p: &Plot2d, view: &PlotView, typo: &Typography) {
    let (ppp, em) = (typo.pixels_per_point, typo.em());
    let vr = view.viewport.rect();
    let font = FontId::proportional(marker_label_pt(typo));
    let mut at: Vec<(f32, &Marker)> = p
        .markers
        .iter()
        .filter(|m| !m.label.trim().is_empty())
        .map(|m| (view.data_to_px(m.x, p.y_range[0])[0], m))
        .filter(|(x, _)| *x >= vr.x_px && *x <= vr.right_px())
        .collect();
    at.sort_by(|a, b| a.0.total_cmp(&b.0));
    let bottom = vr.y_px / ppp - 1.0 * em;
    let mut last_right = f32::NEG_INFINITY;
    for (x_px, m) in at {
        let galley = painter.layout_no_wrap(typeset(&m.label), font.clone(), INK);
        let s = galley.size();
        let left = (x_px / ppp - 0.5 * s.x).max(last_right + 1.5 * em);
        painter.galley(Pos2::new(left, bottom - s.y), galley, INK);
        last_right = left + s.x;
    }
}

/// Names at points [pt] (bottom centre), each a mark in its colour and the name in ink (as a
/// key's entries) on a veil, moved up past those already placed that it would overlap, and
/// kept inside `within` [pt].
fn direct_labels(
    painter: &egui::Painter,
    mut at: Vec<(Pos2, &str, Rgba)>,
    within: Option<egui::Rect>,
    typo: &Typography,
) {
    let em = typo.em();
    let font = FontId::proportional(typo.small_pt.max(MIN_TEXT_PT));
    let mut placed: Vec<egui::Rect> = Vec::new();
    at.sort_by(|a, b| a.0.x.total_cmp(&b.0.x));
    for (p, label, c) in at {
        let mut job = egui::text::LayoutJob::default();
        append_entry(&mut job, label, c, &font, '━');
        let galley = painter.layout_job(job);
        let mut r = Align2::CENTER_BOTTOM.anchor_size(p, galley.size());
        if let Some(w) = within {
            let w = w.shrink(1.5 * em);
            let dx = (w.left() - r.left()).max(0.0) + (w.right() - r.right()).min(0.0);
            let dy = (w.top() - r.top()).max(0.0) + (w.bottom() - r.bottom()).min(0.0);
            r = r.translate(egui::vec2(dx, dy));
        }
        let mut tries = 0;
        while let Some(hit) = placed.iter().find(|q| q.expand(0.5 * em).intersects(r)) {
            // Below the one it meets when there is no room above.
            let up = hit.top() - 1.0 * em - r.bottom();
            let down = hit.bottom() + 1.0 * em - r.top();
            let room_up = within.is_none_or(|w| r.top() + up >= w.top());
            r = r.translate(egui::vec2(0.0, if room_up { up } else { down }));
            tries += 1;
            if tries > 20 {
                break;
            }
        }
        painter.rect_filled(
            r.expand(1.0 * em),
            1.5 * em,
            Color32::from_rgba_unmultiplied(255, 255, 255, 210),
        );
        painter.galley(r.min, galley, INK);
        placed.push(r);
    }
}

/// A colour bar's ticks as laid out: (value, y [pt], label) each, and the bar's name with its
/// prefix. 4 to 6 where their labels fit the bar's height, as an axis's.
fn colour_bar_ticks(
    bar: &PixelRect,
    cb: &ColourBar,
    st: &AxesStyle,
    typo: &Typography,
) -> (Vec<(f64, f32, String)>, String) {
    let ppp = typo.pixels_per_point;
    let (top, bottom) = (bar.y_px / ppp, bar.bottom_px() / ppp);
    let scale = if cb.log {
        AxisScale::Log10
    } else {
        AxisScale::Linear
    };
    let room = TickRoom {
        length_pt: bottom - top,
        font_pt: st.font_size_pt,
        side_by_side: false,
    };
    let (ticks, label) = fitted_axis_ticks(cb.range, scale, &cb.label, room, &st.prefixes);
    let span = cb.range[1] - cb.range[0];
    let ticks = ticks
        .into_iter()
        .filter_map(|(v, text)| {
            let u = ((v - cb.range[0]) / span) as f32;
            (-1e-4..=1.0001)
                .contains(&u)
                .then_some((v, bottom - u * (bottom - top), text))
        })
        .collect();
    (ticks, label)
}

/// The colour bar's frame, ticks (those of the amplitude axis) and name.
fn colour_bar_text(
    painter: &egui::Painter,
    bar: &PixelRect,
    cb: &ColourBar,
    st: &AxesStyle,
    typo: &Typography,
) {
    let (ppp, em) = (typo.pixels_per_point, typo.em());
    let r = egui::Rect::from_min_max(
        Pos2::new(bar.x_px / ppp, bar.y_px / ppp),
        Pos2::new(bar.right_px() / ppp, bar.bottom_px() / ppp),
    );
    let stroke = egui::Stroke::new(st.line_pt, st.axis);
    painter.rect_stroke(r, 0.0, stroke, egui::StrokeKind::Middle);
    let (ticks, label) = colour_bar_ticks(bar, cb, st, typo);
    let font = FontId::proportional(st.font_size_pt);
    let mut widest: f32 = 0.0;
    for (_, y, text) in ticks {
        painter.line_segment(
            [Pos2::new(r.right(), y), Pos2::new(r.right() + 3.0 * em, y)],
            stroke,
        );
        let t = painter.text(
            Pos2::new(r.right() + 5.0 * em, y),
            Align2::LEFT_CENTER,
            text,
            font.clone(),
            st.text,
        );
        widest = widest.max(t.width());
    }
    // The name reads upwards beside the labels.
    let galley = crate::overlay::fitted_galley(
        painter,
        &label,
        st.label_size_pt,
        r.height() + 30.0 * em,
        st.text,
    );
    let g = galley.rect;
    let x = r.right() + 5.0 * em + widest + 4.0 * em;
    let pos = Pos2::new(x - g.min.y, r.center().y + 0.5 * (g.min.x + g.max.x));
    painter.add(egui::Shape::Text(
        egui::epaint::TextShape::new(pos, galley, st.text).with_angle(-std::f32::consts::FRAC_PI_2),
    ));
}

/// Which axis of a panel an [`AxisTicks`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisKind {
    /// The horizontal axis of a plot or gear view.
    X,
    /// The vertical axis of a plot or gear view.
    Y,
    /// A colour bar (of a plot or a waterfall).
    ColourBar,
}

/// One axis's ticks as they are laid out (for checks: counts, formats, prefixes).
#[derive(Debug, Clone, PartialEq)]
pub struct AxisTicks {
    /// The panel's index in the scene.
    pub panel: usize,
    pub axis: AxisKind,
    /// The axis of a gear view (a length scale beside the drawing).
    pub gears: bool,
    /// Logarithmic (labels are powers of ten).
    pub log: bool,
    /// The axis name as the scene gives it ("time t [s]").
    pub scene_label: String,
    /// The axis name as written, with its unit's prefix ("time t [ms]").
    pub label: String,
    /// (position along the axis [pt]: x of an x axis, y otherwise, label) of each tick.
    pub ticks: Vec<(f32, String)>,
}

/// Every 2-D axis and colour bar of `scene` with its ticks as laid out at `size` with `typo`
/// (and the scene's one prefix per quantity, [`Typography::for_scene`]); the 3-D waterfall's
/// axes are not included. No GPU needed.
pub fn axes_ticks(scene: &Scene, size: [u32; 2], typo: &Typography) -> Vec<AxisTicks> {
    let typo = &typo.for_scene(scene);
    let rects = panel_rects(scene, size, typo);
    let key_room = scene_key_room_pt(scene, &rects, typo);
    let mut out = Vec::new();
    for (i, (panel, rect)) in scene.panels.iter().zip(rects).enumerate() {
        let prep = panel_geometry(rect, size, typo, &panel.kind, key_room);
        match (&panel.kind, &prep) {
            (
                PanelKind::Plot(p),
                Prepared::Plot {
                    view,
                    bar,
                    key_room_pt,
                    ..
                },
            ) => {
                let spec = plot_spec(p, typo, rect, *key_room_pt);
                out.extend(plot_axes_ticks(i, &spec, view, false, typo));
                if let (Some(b), Some(cb)) = (bar, &p.colour_bar) {
                    out.push(colour_bar_axis_ticks(i, b, cb, typo));
                }
            }
            (PanelKind::Gears(gv), Prepared::Gears { view, .. }) => {
                let spec = gears_spec(gv, typo, rect);
                out.extend(plot_axes_ticks(i, &spec, view, true, typo));
            }
            (PanelKind::Waterfall(wf), Prepared::Waterfall(w)) => {
                if let (Some(b), Some(cb)) = (&w.bar, &wf.colour_bar) {
                    out.push(colour_bar_axis_ticks(i, b, cb, typo));
                }
            }
            _ => {}
        }
    }
    out
}

/// The x and y axes of panel `panel` (a plot, or a gear view when `gears`), as laid out.
fn plot_axes_ticks(
    panel: usize,
    spec: &AxesSpec<'_>,
    view: &PlotView,
    gears: bool,
    typo: &Typography,
) -> [AxisTicks; 2] {
    let layout = layout_axes(view, spec, typo.pixels_per_point);
    [
        AxisTicks {
            panel,
            axis: AxisKind::X,
            gears,
            log: spec.x_scale == AxisScale::Log10,
            scene_label: spec.x_label.to_string(),
            label: layout.x_label,
            ticks: layout.x_ticks,
        },
        AxisTicks {
            panel,
            axis: AxisKind::Y,
            gears,
            log: spec.y_scale == AxisScale::Log10,
            scene_label: spec.y_label.to_string(),
            label: layout.y_label,
            ticks: layout.y_ticks,
        },
    ]
}

/// The colour bar of panel `panel` at `bar` [px], as laid out.
fn colour_bar_axis_ticks(
    panel: usize,
    bar: &PixelRect,
    cb: &ColourBar,
    typo: &Typography,
) -> AxisTicks {
    let (ticks, label) = colour_bar_ticks(bar, cb, &typo.axes_style(), typo);
    AxisTicks {
        panel,
        axis: AxisKind::ColourBar,
        gears: false,
        log: cb.log,
        scene_label: cb.label.clone(),
        label,
        ticks: ticks.into_iter().map(|(_, y, t)| (y, t)).collect(),
    }
}

/// What is wrong with the text of `scene` laid out at `size`: text smaller than
/// `min_size_pt`, text outside the canvas, texts whose ink overlaps (by more than 0.3 pt
/// each way), and text over the data (a line, marks, a surface or a gear: what a panel
/// paints inside its plot; bands and cells under the data do not count). Empty when the
/// layout is clean.
pub fn text_layout_problems(
    scene: &Scene,
    size: [u32; 2],
    typo: &Typography,
    min_size_pt: f32,
) -> Vec<String> {
    let boxes = scene_text_boxes(scene, size, typo);
    let (w, h) = (
        size[0] as f32 / typo.pixels_per_point,
        size[1] as f32 / typo.pixels_per_point,
    );
    let mut problems = Vec::new();
    for b in &boxes {
        if b.size_pt < min_size_pt - 1e-3 {
            problems.push(format!(
                "\"{}\" is {:.1} pt (< {min_size_pt} pt)",
                b.text, b.size_pt
            ));
        }
        let [l, t, r, btm] = b.rect_pt;
        if l < -0.5 || t < -0.5 || r > w + 0.5 || btm > h + 0.5 {
            problems.push(format!("\"{}\" runs off the canvas ({l:.1}, {t:.1}, {r:.1}, {btm:.1} in {w:.1} × {h:.1} pt)", b.text));
        }
    }
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            let x = a.rect_pt[2].min(b.rect_pt[2]) - a.rect_pt[0].max(b.rect_pt[0]);
            let y = a.rect_pt[3].min(b.rect_pt[3]) - a.rect_pt[1].max(b.rect_pt[1]);
            if x > SLACK_PT && y > SLACK_PT {
                problems.push(format!("\"{}\" overlaps \"{}\"", a.text, b.text));
            }
        }
    }
    let drawing = super::scene_drawing(scene, size, &typo.for_scene(scene));
    problems.extend(
        texts_over_data(&drawing, &boxes)
            .into_iter()
            .map(|b| format!("\"{}\" lies over the data of a panel", b.text)),
    );
    problems
}

/// How far two inks may meet before they count as overlapping [pt].
const SLACK_PT: f32 = 0.3;

/// The boxes of `boxes` whose ink (less [`SLACK_PT`] each side) covers data of `drawing`:
/// a stroke, a filled path or region, or a dot painted inside a clip (a panel's plot area),
/// within that clip.
fn texts_over_data<'b>(drawing: &Drawing, boxes: &'b [TextBox]) -> Vec<&'b TextBox> {
    let inks: Vec<[f32; 4]> = boxes
        .iter()
        .map(|b| {
            let [l, t, r, btm] = b.rect_pt;
            [l + SLACK_PT, t + SLACK_PT, r - SLACK_PT, btm - SLACK_PT]
        })
        .collect();
    let mut covered = vec![false; boxes.len()];
    let mut clips: Vec<[f32; 4]> = Vec::new();
    for item in &drawing.items {
        match item {
            Item::BeginClip { rect_pt } => {
                clips.push(*rect_pt);
                continue;
            }
            Item::EndClip => {
                clips.pop();
                continue;
            }
            _ => {}
        }
        let Some(&clip) = clips.last() else {
            continue;
        };
        let Some(bounds) = data_bounds(item) else {
            continue;
        };
        for (k, ink) in inks.iter().enumerate() {
            if covered[k] {
                continue;
            }
            // The part of the ink the clip shows, tested exactly where it is near the item.
            let Some(area) = intersection(*ink, clip) else {
                continue;
            };
            if intersection(area, bounds).is_some() {
                covered[k] = covers(item, area);
            }
        }
    }
    boxes
        .iter()
        .zip(covered)
        .filter_map(|(b, c)| c.then_some(b))
        .collect()
}

/// The overlap of two rectangles (left, top, right, bottom), if they meet.
fn intersection(a: [f32; 4], b: [f32; 4]) -> Option<[f32; 4]> {
    let r = [
        a[0].max(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].min(b[3]),
    ];
    (r[0] <= r[2] && r[1] <= r[3]).then_some(r)
}

/// A path that paints something: its points, whether it is closed and fills its inside, and
/// its stroke's half width [pt] (0 without one).
struct PaintedPath<'a> {
    points: &'a Vec<[f32; 2]>,
    closed: bool,
    filled: bool,
    half_stroke_pt: f32,
}

impl<'a> PaintedPath<'a> {
    /// None for other items and for paths with neither a visible fill nor a stroke.
    fn of(item: &'a Item) -> Option<PaintedPath<'a>> {
        let Item::Path {
            points,
            closed,
            fill,
            stroke,
        } = item
        else {
            return None;
        };
        let filled = *closed && fill.is_some_and(|c| c[3] > 0.0);
        (filled || stroke.is_some()).then(|| PaintedPath {
            points,
            closed: *closed,
            filled,
            half_stroke_pt: stroke.map_or(0.0, |s| 0.5 * s.width_pt),
        })
    }
}

/// The bounding box of what a data item paints (its stroke's half width included); None
/// for items that are no data (rectangles: bands and cells; text).
fn data_bounds(item: &Item) -> Option<[f32; 4]> {
    fn grown<'p>(points: impl Iterator<Item = &'p [f32; 2]>, by: f32) -> Option<[f32; 4]> {
        let mut b = [
            f32::INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NEG_INFINITY,
        ];
        for p in points.filter(|p| p[0].is_finite() && p[1].is_finite()) {
            b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
        }
        (b[0] <= b[2]).then_some([b[0] - by, b[1] - by, b[2] + by, b[3] + by])
    }
    if let Some(path) = PaintedPath::of(item) {
        return grown(path.points.iter(), path.half_stroke_pt);
    }
    match item {
        Item::Region { rings, .. } => grown(rings.iter().flatten(), 0.0),
        Item::Dots {
            centres,
            diameter_pt,
            ..
        } => grown(centres.iter(), 0.5 * diameter_pt),
        _ => None,
    }
}

/// Whether `item` paints anything inside `r`.
fn covers(item: &Item, r: [f32; 4]) -> bool {
    let grown = |by: f32| [r[0] - by, r[1] - by, r[2] + by, r[3] + by];
    let centre = [0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3])];
    if let Some(path) = PaintedPath::of(item) {
        let edge = grown(path.half_stroke_pt);
        return ring_edges(path.points, path.closed).any(|(a, b)| segment_meets(a, b, edge))
            || (path.filled && inside_rings(centre, std::slice::from_ref(path.points)));
    }
    match item {
        Item::Region { rings, .. } => {
            rings
                .iter()
                .any(|ring| ring_edges(ring, true).any(|(a, b)| segment_meets(a, b, r)))
                || inside_rings(centre, rings)
        }
        Item::Dots {
            centres,
            diameter_pt,
            ..
        } => {
            let g = grown(0.5 * diameter_pt);
            centres
                .iter()
                .any(|c| c[0] >= g[0] && c[0] <= g[2] && c[1] >= g[1] && c[1] <= g[3])
        }
        _ => false,
    }
}

/// The segments of a polyline (closed: back to its start), finite ones only.
fn ring_edges(
    points: &[[f32; 2]],
    closed: bool,
) -> impl Iterator<Item = ([f32; 2], [f32; 2])> + '_ {
    let closing = (closed && points.len() > 2).then(|| (points[points.len() - 1], points[0]));
    points
        .windows(2)
        .map(|w| (w[0], w[1]))
        .chain(closing)
        .filter(|(a, b)| a.iter().chain(b.iter()).all(|v| v.is_finite()))
}

/// Whether the segment a–b meets the rectangle `r` (Liang–Barsky clipping).
fn segment_meets(a: [f32; 2], b: [f32; 2], r: [f32; 4]) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-dx, a[0] - r[0]),
        (dx, r[2] - a[0]),
        (-dy, a[1] - r[1]),
        (dy, r[3] - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Whether `p` lies inside `rings` by the even-odd rule.
fn inside_rings(p: [f32; 2], rings: &[Vec<[f32; 2]>]) -> bool {
    let mut inside = false;
    for ring in rings {
        for (a, b) in ring_edges(ring, true) {
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if x > p[0] {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_meet_the_rectangles_they_cross() {
        let r = [0.0, 0.0, 10.0, 10.0];
        assert!(segment_meets([-5.0, 5.0], [15.0, 5.0], r));
        assert!(segment_meets([2.0, 2.0], [3.0, 3.0], r));
        assert!(!segment_meets([-5.0, -1.0], [15.0, -1.0], r));
        assert!(!segment_meets([11.0, -5.0], [20.0, 5.0], r));
        assert!(segment_meets([-5.0, 5.0], [5.0, -5.0], r));
    }

    #[test]
    fn a_point_inside_a_ring_with_a_hole() {
        let outer = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        let hole = vec![[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]];
        let rings = [outer, hole];
        assert!(inside_rings([2.0, 2.0], &rings));
        assert!(!inside_rings([5.0, 5.0], &rings));
        assert!(!inside_rings([12.0, 5.0], &rings));
    }

    #[test]
    fn key_entries_keep_their_mark_or_get_a_square() {
        assert_eq!(split_key_mark("● contact lost", '■'), ('●', "contact lost"));
        assert_eq!(split_key_mark("━ δ(t)", '■'), ('━', "δ(t)"));
        assert_eq!(split_key_mark("period-1", '■'), ('■', "period-1"));
        // A translucent band's swatch is its tint on white, opaque.
        assert_eq!(
            on_white([0.0, 0.0, 0.0, 0.5]),
            Color32::from_rgb(128, 128, 128)
        );
    }
}
