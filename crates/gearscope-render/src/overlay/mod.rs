//! Text and axes on top of a rendered scene, with egui + egui-wgpu.
//!
//! The overlay runs one egui frame with a transparent central panel (`Frame::NONE`). It can
//! be painted in two ways:
//! - [`Overlay::prepare`] + [`Overlay::paint`] inside the scene pass, after the primitives
//!   (the overlay is then created for the scene's [`PassFormat`], MSAA and depth included).
//!   On a software adapter this saves a whole extra load/store pass over the target;
//! - [`Overlay::render`]: its own pass with `LoadOp::Load` on a resolved single-sample
//!   target (the overlay must then be created for `PassFormat { sample_count: 1, depth:
//!   None, .. }`).
//!
//! For one-shot images use the painter (`ui.painter()`), which draws on the first frame; an
//! `egui::Window` is invisible on its first frame (sizing pass) and needs a second one.
//!
//! The tick maths (positions, labels, SI prefixes) and the typesetting of text (subscripts,
//! the minus sign) are plain arithmetic, in `overlay/ticks.rs`. Text is set in the figures'
//! typeface (DejaVu Sans, [`crate::scene::fonts`]); a title's panel letter "(a)" in bold.

use std::f32::consts::FRAC_PI_2;
use std::time::Instant;

use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke, StrokeKind, Vec2};

use super::{PassFormat, PixelRect, PlotView, RenderError};

mod ticks;
use ticks::thin_x_ticks;
pub use ticks::{
    fitted_axis_ticks, format_tick, label_width_em, labelled_axis_ticks, nice_ticks, si_prefix,
    si_text, typeset, AxisScale, PrefixPlan, TickRoom, MAX_TICKS, MIN_TICKS,
};

/// An egui frame ready to paint.
struct PreparedFrame {
    primitives: Vec<egui::ClippedPrimitive>,
    screen: egui_wgpu::ScreenDescriptor,
}

/// egui context + renderer for overlays in passes of one [`PassFormat`].
pub struct Overlay {
    ctx: egui::Context,
    renderer: egui_wgpu::Renderer,
    format: PassFormat,
    frame: Option<PreparedFrame>,
    /// Textures egui freed in the last frame: destroyed at the start of the next one, after
    /// the commands that used them were submitted.
    pending_free: Vec<egui::TextureId>,
    start: Instant,
}

impl Overlay {
    /// `format.color` should be non-sRGB (`Rgba8Unorm`/`Bgra8Unorm`): egui blends in gamma
    /// space, like the other primitives.
    pub fn new(device: &wgpu::Device, format: PassFormat) -> Self {
        let renderer = egui_wgpu::Renderer::new(
            device,
            format.color,
            egui_wgpu::RendererOptions {
                msaa_samples: format.sample_count,
                depth_stencil_format: format.depth,
                // Reproducible figures: no dithering noise.
                dithering: false,
                predictable_texture_filtering: false,
            },
        );
        let ctx = egui::Context::default();
        // The figures' typeface (set before the first frame, so that it lays out every text).
        ctx.set_fonts(crate::scene::fonts());
        Self {
            ctx,
            renderer,
            format,
            frame: None,
            pending_free: Vec::new(),
            start: Instant::now(),
        }
    }

    pub fn context(&self) -> &egui::Context {
        &self.ctx
    }

    /// Runs `ui_fn` for one egui frame over a target of `size_px` and uploads its textures
    /// and buffers (before the pass that paints it begins).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        size_px: [u32; 2],
        pixels_per_point: f32,
        mut ui_fn: impl FnMut(&mut egui::Ui),
    ) -> Result<(), RenderError> {
        if !(pixels_per_point > 0.0 && pixels_per_point.is_finite()) {
            return Err(RenderError::InvalidInput(format!(
                "pixels_per_point = {pixels_per_point}"
            )));
        }
        for id in self.pending_free.drain(..) {
            self.renderer.free_texture(&id);
        }
        let size_pt = Vec2::new(size_px[0] as f32, size_px[1] as f32) / pixels_per_point;
        let mut raw = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, size_pt)),
            time: Some(self.start.elapsed().as_secs_f64()),
            ..Default::default()
        };
        raw.viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .native_pixels_per_point = Some(pixels_per_point);

        let mut output = self.ctx.run_ui(raw, |ui| {
            egui::CentralPanel::no_frame().show(ui, |ui| ui_fn(ui));
        });

        // Every delta must be applied (egui asserts on dropped deltas in debug builds).
        for (id, deltas) in output.textures_delta.set.drain() {
            for delta in &deltas {
                self.renderer.update_texture(device, queue, id, delta);
            }
        }
        self.pending_free.extend(output.textures_delta.free.drain());

        let shapes = std::mem::take(&mut output.shapes);
        let primitives = self.ctx.tessellate(shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size_px,
            pixels_per_point: output.pixels_per_point,
        };
        super::gpu_scope(device, "uploading the egui overlay", || {
            let user_cmds =
                self.renderer
                    .update_buffers(device, queue, encoder, &primitives, &screen);
            if !user_cmds.is_empty() {
                queue.submit(user_cmds);
            }
        })?;
        self.frame = Some(PreparedFrame { primitives, screen });
        Ok(())
    }

    /// Paints the prepared frame into `pass` (a pass of this overlay's format; egui-wgpu
    /// needs it `'static`: use `RenderPass::forget_lifetime`).
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'static>) {
        if let Some(f) = &self.frame {
            self.renderer.render(pass, &f.primitives, &f.screen);
        }
    }

    /// [`Self::prepare`] and paint in a pass of its own into `target` (single-sample, already
    /// holding the scene: loaded, not cleared); recorded into `encoder`, the caller submits.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size_px: [u32; 2],
        pixels_per_point: f32,
        ui_fn: impl FnMut(&mut egui::Ui),
    ) -> Result<(), RenderError> {
        if self.format.sample_count != 1 || self.format.depth.is_some() {
            return Err(RenderError::InvalidInput(format!(
                "Overlay::render paints a single-sample target without depth; this overlay \
                 was created for {:?} (use prepare + paint in the scene pass)",
                self.format
            )));
        }
        self.prepare(device, queue, encoder, size_px, pixels_per_point, ui_fn)?;
        super::gpu_scope(device, "painting the egui overlay", || {
            let mut pass =
                super::begin_color_pass(encoder, "egui overlay", target, wgpu::LoadOp::Load)
                    // egui-wgpu wants a 'static pass; the encoder is not touched until it ends.
                    .forget_lifetime();
            self.paint(&mut pass);
        })
    }
}

/// Converts an [`super::Rgba`] (sRGB floats, straight alpha) into an egui colour.
pub fn color32(c: super::Rgba) -> Color32 {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    Color32::from_rgba_unmultiplied(q(c[0]), q(c[1]), q(c[2]), q(c[3]))
}

/// Colours and sizes (egui points) of axes, labels and titles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxesStyle {
    pub text: Color32,
    pub axis: Color32,
    pub grid: Option<Color32>,
    pub font_size_pt: f32,
    pub label_size_pt: f32,
    pub title_size_pt: f32,
    /// Width of the frame, ticks and grid [pt].
    pub line_pt: f32,
    /// The largest magnitude of each quantity across the figure, so that every axis of one
    /// quantity gets one SI prefix (empty: each axis chooses its own).
    pub prefixes: PrefixPlan,
}

impl AxesStyle {
    /// The spacing unit: gaps, tick lengths and tick density scale with the tick font
    /// (1 at the screen's 12 pt, so print sizes keep the screen's proportions).
    pub fn em(&self) -> f32 {
        (self.font_size_pt / 12.0).max(0.1)
    }

    /// The same colours with the sizes [pt] of print or screen typography.
    pub fn sized(self, tick_pt: f32, label_pt: f32, title_pt: f32) -> Self {
        Self {
            font_size_pt: tick_pt,
            label_size_pt: label_pt,
            title_size_pt: title_pt,
            ..self
        }
    }

    /// Dark text on a light background.
    pub fn light() -> Self {
        Self {
            text: Color32::from_gray(25),
            axis: Color32::from_gray(40),
            grid: Some(Color32::from_rgba_unmultiplied(0, 0, 0, 28)),
            font_size_pt: 12.0,
            label_size_pt: 13.5,
            title_size_pt: 16.0,
            line_pt: 1.0,
            prefixes: PrefixPlan::default(),
        }
    }

    /// Light text on a dark background.
    pub fn dark() -> Self {
        Self {
            text: Color32::from_gray(225),
            axis: Color32::from_gray(190),
            grid: Some(Color32::from_rgba_unmultiplied(255, 255, 255, 30)),
            ..Self::light()
        }
    }
}

/// Titles and scales of a 2-D axes box.
#[derive(Clone, Copy, Debug)]
pub struct AxesSpec<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: AxisScale,
    pub y_scale: AxisScale,
    pub style: AxesStyle,
    /// Left and right ends [pt] of the room the title may use (the panel's width); None:
    /// the plot's width. A title too wide for it is set smaller, down to 6 pt, then wrapped.
    pub title_room_pt: Option<(f32, f32)>,
    /// Height [pt] kept free between the title and the plot (for a key there).
    pub key_room_pt: f32,
}

/// The smallest text size a figure uses [pt] (what a journal prints legibly).
pub const MIN_TEXT_PT: f32 = 6.0;

/// The bold font of `size_pt` when the painter's context has the figures' fonts
/// ([`crate::scene::fonts`]; a context with egui's defaults has no bold face).
fn bold_font(painter: &egui::Painter, size_pt: f32) -> Option<FontId> {
    let family = crate::scene::bold_family();
    painter
        .ctx()
        .fonts(|f| f.definitions().families.contains_key(&family))
        .then(|| FontId::new(size_pt, family))
}

/// Length [bytes] of the panel letter that begins `text`: "(a)", "(b2)" (then a space or the
/// end of the text).
pub(crate) fn panel_letter_len(text: &str) -> Option<usize> {
    let rest = text.strip_prefix('(')?;
    let close = rest.find(')')?;
    let letter = &rest[..close];
    let after = &rest[close + 1..];
    ((1..=3).contains(&letter.len())
        && letter.chars().all(|c| c.is_ascii_alphanumeric())
        && (after.is_empty() || after.starts_with(' ')))
    .then_some(close + 2)
}

/// One line of `text` as a figure sets it: typeset ([`typeset`]: subscripts, minus signs)
/// at `size_pt`, a leading panel letter "(a)" in bold.
pub(crate) fn rich_job(
    painter: &egui::Painter,
    text: &str,
    size_pt: f32,
    color: Color32,
) -> egui::text::LayoutJob {
    let text = typeset(text);
    let regular = egui::TextFormat::simple(FontId::proportional(size_pt), color);
    let mut job = egui::text::LayoutJob::default();
    match (panel_letter_len(&text), bold_font(painter, size_pt)) {
        (Some(n), Some(bold)) => {
            job.append(&text[..n], 0.0, egui::TextFormat::simple(bold, color));
            job.append(&text[n..], 0.0, regular);
        }
        _ => job.append(&text, 0.0, regular),
    }
    job
}

/// The proportional font of `size_pt` that fits `text` (as [`rich_job`] sets it) into
/// `max_width_pt`, shrunk to no less than `min_size_pt`.
pub(crate) fn fitted_font(
    painter: &egui::Painter,
    text: &str,
    size_pt: f32,
    min_size_pt: f32,
    max_width_pt: f32,
) -> FontId {
    let width = painter
        .layout_job(rich_job(painter, text, size_pt, Color32::BLACK))
        .size()
        .x;
    if width <= max_width_pt || width <= 0.0 {
        return FontId::proportional(size_pt);
    }
    FontId::proportional((size_pt * max_width_pt / width).max(min_size_pt))
}

/// The usual plot area inside a target of `size_px`, leaving margins (egui points scaled by
/// `pixels_per_point`) for tick labels, axis labels and the title.
pub fn plot_rect(size_px: [u32; 2], pixels_per_point: f32) -> PixelRect {
    let s = pixels_per_point;
    PixelRect::full(size_px).inset(78.0 * s, 40.0 * s, 24.0 * s, 56.0 * s)
}

pub(crate) fn px_to_pt(ppp: f32, p: [f32; 2]) -> Pos2 {
    Pos2::new(p[0] / ppp, p[1] / ppp)
}

/// `text` at `size_pt` made to fit `width_pt` (typeset, a panel letter in bold: see
/// [`rich_job`]): set smaller, down to [`MIN_TEXT_PT`], then wrapped at that width with its
/// lines centred (x = 0 is then the centre of the galley; a text that fits is laid out as
/// one left-aligned line, as `layout_no_wrap` does).
pub(crate) fn fitted_galley(
    painter: &egui::Painter,
    text: &str,
    size_pt: f32,
    width_pt: f32,
    color: Color32,
) -> std::sync::Arc<egui::Galley> {
    let min = MIN_TEXT_PT.min(size_pt);
    let font = fitted_font(painter, text, size_pt, min, width_pt);
    let one_line = painter.layout_job(rich_job(painter, text, font.size, color));
    if one_line.size().x <= width_pt + 0.01 || !text.contains(' ') {
        return one_line;
    }
    let mut job = rich_job(painter, text, font.size, color);
    job.wrap.max_width = width_pt.max(10.0);
    job.halign = egui::Align::Center;
    painter.layout_job(job)
}

/// A title's galley at `font` (its panel letter in bold, typeset): for titles placed by
/// their own rules (the 3-D view's).
pub fn title_galley(
    painter: &egui::Painter,
    text: &str,
    font: &FontId,
    color: Color32,
) -> std::sync::Arc<egui::Galley> {
    painter.layout_job(rich_job(painter, text, font.size, color))
}

/// Text rotated 90° counter-clockwise (reading upwards), centred on `centre` (a wrapped
/// text's extra lines go to the left), fitted to `max_len_pt` along its length.
fn vertical_text(
    painter: &egui::Painter,
    centre: Pos2,
    text: &str,
    size_pt: f32,
    max_len_pt: f32,
    color: Color32,
) {
    let galley = fitted_galley(painter, text, size_pt, max_len_pt, color);
    let rows = galley.rows.len().max(1) as f32;
    let centre = Pos2::new(
        centre.x - 0.5 * galley.rect.height() * (rows - 1.0) / rows,
        centre.y,
    );
    let g = galley.rect;
    // Rotating by −90° about the galley's origin maps (x, y) to (y, −x): the text lies in
    // [0, h] × [−max.x, −min.x] relative to that point.
    let pos = Pos2::new(
        centre.x - 0.5 * g.height() - g.min.y,
        centre.y + 0.5 * (g.min.x + g.max.x),
    );
    painter.add(egui::Shape::Text(
        egui::epaint::TextShape::new(pos, galley, color).with_angle(-FRAC_PI_2),
    ));
}

/// A galley placed with its top centre at `top_centre`, shifted to stay within `l..r`.
fn place_centred(
    painter: &egui::Painter,
    galley: std::sync::Arc<egui::Galley>,
    top_centre: Pos2,
    (l, r): (f32, f32),
    color: Color32,
) {
    let g = galley.rect;
    let left = (top_centre.x - 0.5 * g.width()).clamp(l, (r - g.width()).max(l));
    painter.galley(
        Pos2::new(left - g.min.x, top_centre.y - g.min.y),
        galley,
        color,
    );
}

/// Tick length outside the plot frame, in egui points.
const TICK_LEN_PT: f32 = 5.0;

/// Tick positions of a 2-D axes box, in egui points, with their labels.
pub(crate) struct AxesLayout {
    pub(crate) rect: Rect,
    /// (x [pt], label) of each x tick.
    pub(crate) x_ticks: Vec<(f32, String)>,
    /// (y [pt], label) of each y tick.
    pub(crate) y_ticks: Vec<(f32, String)>,
    /// The axis labels with the SI prefix their ticks use.
    pub(crate) x_label: String,
    pub(crate) y_label: String,
}

/// Where the ticks of a 2-D axes box go: 4 to 6 an axis where their labels fit
/// ([`fitted_axis_ticks`]), prefixes as the style's plan says.
pub(crate) fn layout_axes(view: &PlotView, spec: &AxesSpec<'_>, ppp: f32) -> AxesLayout {
    let r = view.viewport.rect();
    let rect = Rect::from_min_max(
        px_to_pt(ppp, [r.x_px, r.y_px]),
        px_to_pt(ppp, [r.right_px(), r.bottom_px()]),
    );
    let st = &spec.style;
    let room = |length_pt: f32, side_by_side: bool| TickRoom {
        length_pt,
        font_pt: st.font_size_pt,
        side_by_side,
    };
    let (x_ticks, x_label) = fitted_axis_ticks(
        view.x_range,
        spec.x_scale,
        spec.x_label,
        room(rect.width(), true),
        &st.prefixes,
    );
    let (y_ticks, y_label) = fitted_axis_ticks(
        view.y_range,
        spec.y_scale,
        spec.y_label,
        room(rect.height(), false),
        &st.prefixes,
    );
    let x_ticks = x_ticks
        .into_iter()
        .map(|(v, label)| (px_to_pt(ppp, view.data_to_px(v, view.y_range[0])).x, label))
        .filter(|(x, _)| *x >= rect.left() - 0.5 && *x <= rect.right() + 0.5)
        .collect();
    let x_ticks = thin_x_ticks(x_ticks, spec.style.font_size_pt);
    let y_ticks = y_ticks
        .into_iter()
        .map(|(v, label)| (px_to_pt(ppp, view.data_to_px(view.x_range[0], v)).y, label))
        .filter(|(y, _)| *y >= rect.top() - 0.5 && *y <= rect.bottom() + 0.5)
        .collect();
    AxesLayout {
        rect,
        x_ticks,
        y_ticks,
        x_label,
        y_label,
    }
}

/// Draws the frame, grid, ticks, tick labels, axis labels and title of a 2-D plot whose
/// data area is `view` (the same view the line/point renderers used), all with egui.
///
/// On a software adapter egui's long grid lines are costly (every anti-aliased edge is
/// rasterised on the CPU); [`axes_lines`] + [`draw_axes_text`] draw the same with the
/// [`super::LineRenderer`] for the lines.
pub fn draw_axes(ui: &egui::Ui, view: &PlotView, spec: &AxesSpec<'_>) {
    let ppp = ui.ctx().pixels_per_point();
    let layout = layout_axes(view, spec, ppp);
    let painter = ui.painter();
    let st = &spec.style;
    let rect = layout.rect;
    let axis_stroke = Stroke::new(1.0, st.axis);
    for (x, _) in &layout.x_ticks {
        if let Some(grid) = st.grid {
            painter.vline(*x, rect.y_range(), Stroke::new(1.0, grid));
        }
        painter.vline(
            *x,
            rect.bottom()..=rect.bottom() + TICK_LEN_PT * st.em(),
            axis_stroke,
        );
    }
    for (y, _) in &layout.y_ticks {
        if let Some(grid) = st.grid {
            painter.hline(rect.x_range(), *y, Stroke::new(1.0, grid));
        }
        painter.hline(
            rect.left() - TICK_LEN_PT * st.em()..=rect.left(),
            *y,
            axis_stroke,
        );
    }
    painter.rect_stroke(rect, 0.0, axis_stroke, StrokeKind::Middle);
    paint_axes_text(painter, &layout, spec);
}

/// The text of [`draw_axes`] only (tick labels, axis labels, title); pair it with
/// [`axes_lines`].
pub fn draw_axes_text(ui: &egui::Ui, view: &PlotView, spec: &AxesSpec<'_>) {
    let layout = layout_axes(view, spec, ui.ctx().pixels_per_point());
    paint_axes_text(ui.painter(), &layout, spec);
}

/// A polyline of an axes box in target pixels (y down), for a [`super::LineRenderer`]
/// prepared with [`PlotView::pixels`].
#[derive(Clone, Debug, PartialEq)]
pub struct PixelPolyline {
    pub points_px: Vec<[f32; 2]>,
    pub color: super::Rgba,
    pub width_px: f32,
}

/// The lines of [`draw_axes`] as pixel-space polylines, centred on pixel rows/columns so
/// 1-px lines stay crisp: the grid (draw it under the data) and the frame with its tick
/// marks (draw it over the data).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AxesLines {
    pub grid: Vec<PixelPolyline>,
    pub frame: Vec<PixelPolyline>,
}

impl AxesLines {
    /// As [`super::Polyline`]s for [`super::LineRenderer::prepare`].
    pub fn polylines(lines: &[PixelPolyline]) -> Vec<super::Polyline<'_>> {
        lines
            .iter()
            .map(|l| super::Polyline {
                points: &l.points_px,
                color: l.color,
                width_px: l.width_px,
            })
            .collect()
    }
}

/// See [`AxesLines`].
pub fn axes_lines(view: &PlotView, spec: &AxesSpec<'_>, pixels_per_point: f32) -> AxesLines {
    let ppp = pixels_per_point;
    let layout = layout_axes(view, spec, ppp);
    let st = &spec.style;
    let rgba = |c: Color32| {
        let [r, g, b, a] = c.to_srgba_unmultiplied();
        [r, g, b, a].map(|v| f32::from(v) / 255.0)
    };
    let width_px = (st.line_pt * ppp).round().max(1.0);
    // Pixel centre for odd widths, pixel edge for even ones.
    let snap = |v_pt: f32| {
        let v = v_pt * ppp;
        if width_px as u32 % 2 == 1 {
            v.floor() + 0.5
        } else {
            v.round()
        }
    };
    let (l, r, t, b) = (
        snap(layout.rect.left()),
        snap(layout.rect.right()),
        snap(layout.rect.top()),
        snap(layout.rect.bottom()),
    );
    let tick = TICK_LEN_PT * st.em() * ppp;
    let line = |points_px: Vec<[f32; 2]>, c: Color32| PixelPolyline {
        points_px,
        color: rgba(c),
        width_px,
    };
    let mut out = AxesLines::default();
    if let Some(grid) = st.grid {
        out.grid.extend(
            layout
                .x_ticks
                .iter()
                .map(|(x, _)| line(vec![[snap(*x), t], [snap(*x), b]], grid)),
        );
        out.grid.extend(
            layout
                .y_ticks
                .iter()
                .map(|(y, _)| line(vec![[l, snap(*y)], [r, snap(*y)]], grid)),
        );
    }
    out.frame.extend(
        layout
            .x_ticks
            .iter()
            .map(|(x, _)| line(vec![[snap(*x), b], [snap(*x), b + tick]], st.axis)),
    );
    out.frame.extend(
        layout
            .y_ticks
            .iter()
            .map(|(y, _)| line(vec![[l - tick, snap(*y)], [l, snap(*y)]], st.axis)),
    );
    out.frame
        .push(line(vec![[l, t], [r, t], [r, b], [l, b], [l, t]], st.axis));
    out
}

fn paint_axes_text(painter: &egui::Painter, layout: &AxesLayout, spec: &AxesSpec<'_>) {
    let st = &spec.style;
    let rect = layout.rect;
    let font = FontId::proportional(st.font_size_pt);
    let em = st.em();
    let tick_len = TICK_LEN_PT * em;
    for (x, label) in &layout.x_ticks {
        painter.text(
            Pos2::new(*x, rect.bottom() + tick_len + 2.0 * em),
            Align2::CENTER_TOP,
            label,
            font.clone(),
            st.text,
        );
    }
    let mut y_label_width: f32 = 0.0;
    for (y, label) in &layout.y_ticks {
        let r = painter.text(
            Pos2::new(rect.left() - tick_len - 3.0 * em, *y),
            Align2::RIGHT_CENTER,
            label,
            font.clone(),
            st.text,
        );
        y_label_width = y_label_width.max(r.width());
    }
    let room = spec.title_room_pt.unwrap_or((rect.left(), rect.right()));
    if !layout.x_label.is_empty() {
        let y = rect.bottom() + tick_len + 4.0 * em + st.font_size_pt + 6.0 * em;
        let galley = fitted_galley(
            painter,
            &layout.x_label,
            st.label_size_pt,
            room.1 - room.0,
            st.text,
        );
        place_centred(
            painter,
            galley,
            Pos2::new(rect.center().x, y),
            room,
            st.text,
        );
    }
    if !layout.y_label.is_empty() {
        let x =
            rect.left() - tick_len - 6.0 * em - y_label_width - 4.0 * em - 0.5 * st.label_size_pt;
        vertical_text(
            painter,
            Pos2::new(x, rect.center().y),
            &layout.y_label,
            st.label_size_pt,
            rect.height() + 10.0 * em,
            st.text,
        );
    }
    if !spec.title.is_empty() {
        // Centred over the plot, kept inside the room.
        let galley = fitted_galley(
            painter,
            spec.title,
            st.title_size_pt,
            room.1 - room.0,
            st.text,
        );
        let top = rect.top() - 8.0 * em - spec.key_room_pt - galley.rect.height();
        place_centred(
            painter,
            galley,
            Pos2::new(rect.center().x, top),
            room,
            st.text,
        );
    }
}
