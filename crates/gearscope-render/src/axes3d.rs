//! Tick labels and axis names of the 3-D waterfall, projected with the surface's camera and
//! painted with the egui overlay.

use egui::{Align2, FontId, Pos2, Stroke, Vec2};
use glam::Vec3;

use crate::overlay::*;
use crate::{OrbitCamera, Viewport};

/// Labels of the 3-D waterfall axes: real data ranges of the unit box's x (frequency),
/// y (amplitude) and z (parameter) edges.
#[derive(Clone, Copy, Debug)]
pub struct Axes3dSpec<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub z_label: &'a str,
    pub x_range: [f64; 2],
    pub y_range: [f64; 2],
    pub z_range: [f64; 2],
    pub y_scale: AxisScale,
    pub style: AxesStyle,
    /// Where the text must stay [pt] (the panel, less a colour bar); None: the whole view.
    pub bounds_pt: Option<egui::Rect>,
}

/// Tick labels and axis names along the unit-box edges nearest the viewer, projected with
/// the same camera and viewport as the [`super::SurfaceRenderer`].
pub fn draw_axes_3d(
    ui: &egui::Ui,
    camera: &OrbitCamera,
    viewport: &Viewport,
    spec: &Axes3dSpec<'_>,
) {
    let ppp = ui.ctx().pixels_per_point();
    let painter = ui.painter();
    let st = &spec.style;
    let font = FontId::proportional(st.font_size_pt);
    let label_font = FontId::proportional(st.label_size_pt);
    let stroke = Stroke::new(1.0, st.axis);
    let em = st.em();
    let eye = camera.eye();
    // Edges on the viewer's side: the front (z towards the eye) and the side (x towards it).
    let z_front = if eye.z >= 0.5 { 1.0 } else { 0.0 };
    let x_side = if eye.x >= 0.5 { 1.0 } else { 0.0 };
    let project = |p: Vec3| camera.project(viewport, p).map(|q| px_to_pt(ppp, q));
    let Some(centre) = project(Vec3::splat(0.5)) else {
        return;
    };

    // (axis direction, fixed point of the edge, data range, scale, label, corner): ticks
    // within 4 % of `corner` (in 0..1 along the edge) are left out, because the edge meets
    // another labelled edge there and the labels would collide.
    let axes = [
        (
            Vec3::X,
            Vec3::new(0.0, 0.0, z_front),
            spec.x_range,
            AxisScale::Linear,
            spec.x_label,
            None,
        ),
        (
            Vec3::Z,
            Vec3::new(x_side, 0.0, 0.0),
            spec.z_range,
            AxisScale::Linear,
            spec.z_label,
            Some(z_front),
        ),
        (
            Vec3::Y,
            Vec3::new(x_side, 0.0, 1.0 - z_front),
            spec.y_range,
            spec.y_scale,
            spec.y_label,
            Some(0.0),
        ),
    ];
    for (dir, origin, range, scale, label, corner) in axes {
        let span = range[1] - range[0];
        if !(span.abs() > 0.0 && span.is_finite()) {
            continue;
        }
        let (Some(a), Some(b)) = (project(origin), project(origin + dir)) else {
            continue;
        };
        let mid = Pos2::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y));
        // Outward in screen space: away from the box centre, perpendicular to the edge.
        let along = (b - a).normalized();
        let mut out = Vec2::new(-along.y, along.x);
        if out.dot(mid - centre) < 0.0 {
            out = -out;
        }
        let edge_len = (b - a).length();
        let target = ((edge_len / (80.0 * em)).round() as usize).clamp(2, 8);
        let (ticks, label) = labelled_axis_ticks(range, scale, target, label);
        let label = label.as_str();
        for (v, text) in ticks {
            let u = ((v - range[0]) / span) as f32;
            if !(-1e-4..=1.0001).contains(&u) || corner.is_some_and(|c| (u - c).abs() < 0.04) {
                continue;
            }
            let Some(p) = project(origin + dir * u) else {
                continue;
            };
            painter.line_segment([p, p + out * 5.0 * em], stroke);
            let anchor = anchor_for(out);
            painter.text(p + out * 8.0 * em, anchor, text, font.clone(), st.text);
        }
        if !label.is_empty() {
            // The vertical axis is named above its top end (beside it, the name would run
            // into the tick labels or off the view); the others beside their middle.
            // (Above the end nothing is beside it, so it may shift rather than wrap.)
            let (pos, anchor, wrap) = if dir == Vec3::Y {
                (b - Vec2::new(0.0, 8.0 * em), Align2::CENTER_BOTTOM, false)
            } else {
                (
                    mid + out * (22.0 * em + st.font_size_pt),
                    anchor_for(out),
                    true,
                )
            };
            text_inside(
                painter,
                spec.bounds_pt,
                pos,
                anchor,
                label,
                label_font.clone(),
                st.text,
                wrap,
            );
        }
    }
    if !spec.title.is_empty() {
        // Above the viewport when the margin has room, else inside its top edge.
        let r = viewport.rect();
        let room = r.y_px / ppp >= st.title_size_pt + 12.0 * em;
        let (y_px, anchor) = if room {
            (r.y_px - 8.0 * em * ppp, Align2::CENTER_BOTTOM)
        } else {
            (r.y_px + 8.0 * em * ppp, Align2::CENTER_TOP)
        };
        // Centred on the view, inside the bounds, set smaller to fit them.
        let (l, rt) = spec
            .bounds_pt
            .map_or((r.x_px / ppp, r.right_px() / ppp), |b| {
                (b.left(), b.right())
            });
        let size = fitted_font(
            painter,
            spec.title,
            st.title_size_pt,
            MIN_TEXT_PT.min(st.title_size_pt),
            rt - l,
        );
        let galley = painter.layout_no_wrap(spec.title.to_string(), size, st.text);
        let w = galley.size().x;
        let centre = (r.x_px + 0.5 * r.width_px) / ppp;
        let left = (centre - 0.5 * w).clamp(l, (rt - w).max(l));
        let y = y_px / ppp;
        let top = if anchor == Align2::CENTER_BOTTOM {
            y - galley.size().y
        } else {
            y
        };
        painter.galley(Pos2::new(left, top), galley, st.text);
    }
}

/// Like `painter.text`, but kept inside the painter's clip rectangle (axis names of a rotated
/// 3-D box would otherwise run off the view): wrapped into the room at its side if `wrap`,
/// then shifted as little as needed.
#[allow(clippy::too_many_arguments)]
fn text_inside(
    painter: &egui::Painter,
    bounds: Option<egui::Rect>,
    pos: Pos2,
    anchor: Align2,
    text: &str,
    font: FontId,
    color: egui::Color32,
    wrap: bool,
) {
    let clip = bounds.unwrap_or(painter.clip_rect()).shrink(2.0);
    let mut galley = painter.layout_no_wrap(text.to_owned(), font.clone(), color);
    let mut rect = anchor.anchor_size(pos, galley.size());
    // Where it would run off the side, wrap it into the room it has (a shift alone would push
    // it onto the tick labels beside it), then shift what still does not fit.
    let room = if rect.right() > clip.right() {
        clip.right() - rect.left().max(clip.left())
    } else if rect.left() < clip.left() {
        rect.right().min(clip.right()) - clip.left()
    } else {
        f32::INFINITY
    };
    if wrap && room.is_finite() && text.contains(' ') {
        let wrapped = painter.layout(text.to_owned(), font, color, room.max(30.0));
        let wrapped_rect = anchor.anchor_size(pos, wrapped.size());
        if wrapped.size().x < galley.size().x {
            galley = wrapped;
            rect = wrapped_rect;
        }
    }
    let dx = (clip.left() - rect.left()).max(0.0) + (clip.right() - rect.right()).min(0.0);
    let dy = (clip.top() - rect.top()).max(0.0) + (clip.bottom() - rect.bottom()).min(0.0);
    painter.galley(rect.min + Vec2::new(dx, dy), galley, color);
}

/// Text anchor so that text placed at `p + out·d` extends away from the axis.
fn anchor_for(out: Vec2) -> Align2 {
    // The same rule on each axis: the text starts on the side the direction points to.
    let align = |d: f32| {
        if d > 0.5 {
            egui::Align::Min
        } else if d < -0.5 {
            egui::Align::Max
        } else {
            egui::Align::Center
        }
    };
    Align2([align(out.x), align(out.y)])
}
