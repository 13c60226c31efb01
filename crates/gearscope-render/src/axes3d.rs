//! Tick labels and axis names of the 3-D waterfall, projected with the surface's camera and
//! painted with the egui overlay; and their layout without egui (text extents estimated from
//! their length), with which a figure's camera is fitted to its panel.

use egui::{Align2, FontId, Pos2, Rect, Stroke, Vec2};
use glam::Vec3;

use crate::overlay::*;
use crate::surface::near_sides;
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

/// How many tick labels an axis of the box aims for: a reader takes values off 4 to 6 (fewer
/// only where the edge is too short to hold them apart).
pub const TICKS_3D: std::ops::RangeInclusive<usize> = MIN_TICKS..=MAX_TICKS;

/// Estimated height of a line of text [em of its font].
const LINE_EM: f32 = 1.2;

/// The estimated size [pt] of `text` set in one line at `size_pt` (its characters' advances,
/// [`label_width_em`], and a little to spare).
pub(crate) fn text_size(text: &str, size_pt: f32) -> Vec2 {
    Vec2::new((label_width_em(text) + 0.2) * size_pt, LINE_EM * size_pt)
}

/// A text of the 3-D axes as laid out: at `pos` [pt] with `anchor`, or centred on `pos` and
/// reading upwards when `upright`; `rect` is its estimated extent [pt].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PlacedText {
    pub text: String,
    pub pos: Pos2,
    pub anchor: Align2,
    pub size_pt: f32,
    pub upright: bool,
    pub rect: Rect,
}

/// One axis of the box as laid out.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Axis3dLayout {
    /// The axis name with the SI prefix its ticks use.
    pub name: Option<PlacedText>,
    pub ticks: Vec<PlacedText>,
    /// Tick marks [pt].
    pub marks: Vec<[Pos2; 2]>,
    /// Where along its edge (0..1) each tick of the chosen step lies, labelled or not.
    pub fractions: Vec<f32>,
}

/// The axes text of a 3-D panel as laid out (estimated extents).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout3d {
    /// Frequency (box x), amplitude (box y), parameter (box z); an axis whose edge is behind
    /// the camera or whose range is empty is left out.
    pub axes: Vec<(usize, Axis3dLayout)>,
    pub title: Option<PlacedText>,
    /// The box's corners [pt] (those in front of the camera).
    pub corners: Vec<Pos2>,
}

impl Layout3d {
    /// Every text but the title.
    pub fn axis_texts(&self) -> impl Iterator<Item = &PlacedText> {
        self.axes
            .iter()
            .flat_map(|(_, a)| a.ticks.iter().chain(a.name.iter()))
    }

    /// The box's outline [pt]: its projected corners' bounding box.
    pub fn box_rect(&self) -> Option<Rect> {
        let first = self.corners.first()?;
        Some(
            self.corners
                .iter()
                .fold(Rect::from_min_max(*first, *first), |r, p| {
                    r.union(Rect::from_min_max(*p, *p))
                }),
        )
    }
}

/// The ticks of one axis: of the "nice" steps, the one whose labels (those at places along
/// the edge, 0..1, that `keep` keeps: not where another axis's labels are) number closest to
/// 5 within [`TICKS_3D`] and that `fits` (labels that do not collide), else the nearest count
/// that fits; with the labels kept, the name (with the ticks' SI prefix) and every tick's
/// place along the edge.
fn choose_ticks(
    range: [f64; 2],
    scale: AxisScale,
    label: &str,
    keep: impl Fn(f32, &str) -> bool,
    fits: impl Fn(&[(f32, String)]) -> bool,
) -> (Vec<(f32, String)>, String, Vec<f32>) {
    let span = range[1] - range[0];
    let mut candidates: Vec<(Vec<(f32, String)>, String, Vec<f32>)> = Vec::new();
    for target in 2..=12 {
        let (ticks, name) = labelled_axis_ticks(range, scale, target, label);
        let placed: Vec<(f32, String)> = ticks
            .into_iter()
            .map(|(v, text)| (((v - range[0]) / span) as f32, text))
            .filter(|(u, _)| (-1e-4..=1.0001).contains(u))
            .collect();
        let fractions: Vec<f32> = placed.iter().map(|(u, _)| u.clamp(0.0, 1.0)).collect();
        let kept: Vec<(f32, String)> = placed
            .into_iter()
            .filter(|(u, t)| keep(*u, t.as_str()))
            .collect();
        if !kept.is_empty() && !candidates.iter().any(|c| c.0 == kept) {
            candidates.push((kept, name, fractions));
        }
    }
    let key = |n: usize| (usize::from(!TICKS_3D.contains(&n)), n.abs_diff(5), n);
    candidates.sort_by_key(|c| key(c.0.len()));
    let chosen = candidates.iter().position(|c| fits(&c.0)).or_else(|| {
        // Nothing fits: the fewest labels.
        candidates
            .iter()
            .enumerate()
            .min_by_key(|(_, c)| c.0.len())
            .map(|(i, _)| i)
    });
    match chosen {
        Some(i) => candidates.swap_remove(i),
        None => (Vec::new(), label.to_string(), Vec::new()),
    }
}

/// The axes text of the box seen by `camera` in `viewport`: ticks along the edges of the
/// floor nearest the viewer (frequency in front, the parameter at the near side) and up the
/// vertical edge behind that side (the amplitude), each axis named beyond its tick labels
/// (the amplitude reading upwards), the title at the top of the bounds. `ppp` is pixels per
/// point.
pub(crate) fn layout_axes_3d(
    camera: &OrbitCamera,
    viewport: &Viewport,
    spec: &Axes3dSpec<'_>,
    ppp: f32,
) -> Layout3d {
    let st = &spec.style;
    let em = st.em();
    let (font_pt, name_pt) = (st.font_size_pt, st.label_size_pt);
    let (x_side, z_front) = near_sides(camera.eye_in_box());
    let project = |p: Vec3| camera.project(viewport, p).map(|q| px_to_pt(ppp, q));
    let corners: Vec<Pos2> = (0..8)
        .filter_map(|i| {
            project(Vec3::new(
                (i & 1) as f32,
                ((i >> 1) & 1) as f32,
                ((i >> 2) & 1) as f32,
            ))
        })
        .collect();
    let mut layout = Layout3d {
        axes: Vec::new(),
        title: None,
        corners,
    };
    let centre = project(Vec3::splat(0.5));
    // (index, direction, fixed point of the edge, data range, scale, name), in the order they
    // are laid out: where two labelled edges meet, the later axis leaves out a tick label
    // that would run into the earlier one's.
    let axes = [
        (
            0,
            Vec3::X,
            Vec3::new(0.0, 0.0, z_front),
            spec.x_range,
            AxisScale::Linear,
            spec.x_label,
        ),
        (
            2,
            Vec3::Z,
            Vec3::new(x_side, 0.0, 0.0),
            spec.z_range,
            AxisScale::Linear,
            spec.z_label,
        ),
        (
            1,
            Vec3::Y,
            Vec3::new(x_side, 0.0, 1.0 - z_front),
            spec.y_range,
            spec.y_scale,
            spec.y_label,
        ),
    ];
    // The texts placed so far [pt].
    let mut taken: Vec<Rect> = Vec::new();
    let clear_of =
        |r: Rect, taken: &[Rect]| !taken.iter().any(|q| q.expand(0.5 * em).intersects(r));
    for (index, dir, origin, range, scale, label) in axes {
        let span = range[1] - range[0];
        if !(span.abs() > 0.0 && span.is_finite()) {
            continue;
        }
        let (Some(a), Some(b), Some(centre)) = (project(origin), project(origin + dir), centre)
        else {
            continue;
        };
        let mid = Pos2::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y));
        // Outward in screen space: away from the box centre, perpendicular to the edge.
        let along = (b - a).normalized();
        let mut out = Vec2::new(-along.y, along.x);
        if out.dot(mid - centre) < 0.0 {
            out = -out;
        }
        let anchor = anchor_for(out);
        let tick_at = |u: f32, text: &str| -> Option<PlacedText> {
            let p = project(origin + dir * u)?;
            let pos = p + out * 8.0 * em;
            Some(PlacedText {
                text: text.to_string(),
                pos,
                anchor,
                size_pt: font_pt,
                upright: false,
                rect: anchor.anchor_size(pos, text_size(text, font_pt)),
            })
        };
        let keep = |u: f32, text: &str| tick_at(u, text).is_some_and(|t| clear_of(t.rect, &taken));
        // Labels that keep a gap of an em between neighbours.
        let fits = |ticks: &[(f32, String)]| {
            let rects: Vec<Rect> = ticks
                .iter()
                .filter_map(|(u, t)| tick_at(*u, t.as_str()).map(|p| p.rect))
                .collect();
            rects
                .windows(2)
                .all(|w| !w[0].expand(0.5 * em).intersects(w[1].expand(0.5 * em)))
        };
        let (ticks, name, fractions) = choose_ticks(range, scale, label, keep, fits);
        let mut axis = Axis3dLayout {
            name: None,
            ticks: Vec::new(),
            marks: Vec::new(),
            fractions,
        };
        for (u, text) in &ticks {
            if let (Some(p), Some(t)) = (project(origin + dir * *u), tick_at(*u, text.as_str())) {
                axis.marks.push([p, p + out * 5.0 * em]);
                axis.ticks.push(t);
            }
        }
        taken.extend(axis.ticks.iter().map(|t| t.rect));
        // How far the tick labels reach out from their anchors.
        let reach = axis
            .ticks
            .iter()
            .map(|t| out.x.abs() * t.rect.width() + out.y.abs() * t.rect.height())
            .fold(0.0f32, f32::max);
        if !name.is_empty() {
            // Beyond the tick labels, moved further out while it meets any text placed.
            let upright = dir == Vec3::Y;
            let size = text_size(&name, name_pt);
            let place = |offset: f32| {
                if upright {
                    // The vertical axis is named upwards beside its tick labels, centred on it,
                    // set smaller (then wrapped) where it is longer than the edge and a bit.
                    let length = size.x.min((b - a).length() + 20.0 * em);
                    let shrunk =
                        (name_pt * length / size.x.max(1e-3)).max(MIN_TEXT_PT.min(name_pt));
                    let lines = (size.x * shrunk / name_pt / length.max(1e-3))
                        .ceil()
                        .max(1.0);
                    let thick = lines * LINE_EM * shrunk;
                    let pos = mid + out * (offset + 0.5 * thick);
                    (pos, Rect::from_center_size(pos, Vec2::new(thick, length)))
                } else {
                    let pos = mid + out * offset;
                    (pos, anchor.anchor_size(pos, size))
                }
            };
            let mut offset = 8.0 * em + reach + 4.0 * em;
            let (mut pos, mut rect) = place(offset);
            for _ in 0..20 {
                if clear_of(rect.expand(0.5 * em), &taken) {
                    break;
                }
                offset += 2.0 * em;
                (pos, rect) = place(offset);
            }
            taken.push(rect);
            axis.name = Some(PlacedText {
                text: name,
                pos,
                anchor: if upright {
                    Align2::CENTER_CENTER
                } else {
                    anchor
                },
                size_pt: name_pt,
                upright,
                rect,
            });
        }
        layout.axes.push((index, axis));
    }
    if !spec.title.is_empty() {
        let t = st.title_size_pt;
        let r = viewport.rect();
        // At the top of the bounds (the panel), else above the view.
        let (pos, anchor) = match spec.bounds_pt {
            Some(b) => (
                Pos2::new(b.center().x, b.top() + 2.0 * em),
                Align2::CENTER_TOP,
            ),
            None => (
                Pos2::new(
                    (r.x_px + 0.5 * r.width_px) / ppp,
                    (r.y_px / ppp - 4.0 * em).max(t),
                ),
                Align2::CENTER_BOTTOM,
            ),
        };
        let mut size = text_size(spec.title, t);
        if let Some(b) = spec.bounds_pt {
            size.x = size.x.min(b.width());
        }
        layout.title = Some(PlacedText {
            text: spec.title.to_string(),
            pos,
            anchor,
            size_pt: t,
            upright: false,
            rect: anchor.anchor_size(pos, size),
        });
    }
    layout
}

/// Height [pt] a panel keeps above a fitted box for its title (`title_pt` high).
pub(crate) fn title_room_pt(title: &str, title_pt: f32, em: f32) -> f32 {
    if title.is_empty() {
        2.0 * em
    } else {
        2.0 * em + LINE_EM * title_pt + 4.0 * em
    }
}

/// Tick labels and axis names along the box edges nearest the viewer and the title (see
/// [`layout_axes_3d`]), projected with the same camera and viewport as the
/// [`super::SurfaceRenderer`].
pub fn draw_axes_3d(
    ui: &egui::Ui,
    camera: &OrbitCamera,
    viewport: &Viewport,
    spec: &Axes3dSpec<'_>,
) {
    let ppp = ui.ctx().pixels_per_point();
    let painter = ui.painter();
    let st = &spec.style;
    let stroke = Stroke::new(st.line_pt, st.axis);
    let layout = layout_axes_3d(camera, viewport, spec, ppp);
    for (_, axis) in &layout.axes {
        for m in &axis.marks {
            painter.line_segment(*m, stroke);
        }
        for t in &axis.ticks {
            painter.text(
                t.pos,
                t.anchor,
                &t.text,
                FontId::proportional(t.size_pt),
                st.text,
            );
        }
        if let Some(name) = &axis.name {
            if name.upright {
                upright_text(painter, name, st.text);
            } else {
                text_inside(
                    painter,
                    spec.bounds_pt,
                    name.pos,
                    name.anchor,
                    &name.text,
                    FontId::proportional(name.size_pt),
                    st.text,
                    true,
                );
            }
        }
    }
    if let Some(title) = &layout.title {
        // Set smaller to fit the bounds, centred on its place inside them.
        let (l, r) = spec.bounds_pt.map_or(
            (viewport.rect().x_px / ppp, viewport.rect().right_px() / ppp),
            |b| (b.left(), b.right()),
        );
        let galley = fitted_galley(painter, &title.text, title.size_pt, r - l, st.text);
        let g = galley.rect;
        let left = (title.pos.x - 0.5 * g.width()).clamp(l, (r - g.width()).max(l));
        let top = if title.anchor == Align2::CENTER_TOP {
            title.pos.y
        } else {
            title.pos.y - g.height()
        };
        painter.galley(Pos2::new(left - g.min.x, top - g.min.y), galley, st.text);
    }
}

/// `t` reading upwards, centred on its place, fitted to its estimated length.
fn upright_text(painter: &egui::Painter, t: &PlacedText, color: egui::Color32) {
    let galley = fitted_galley(painter, &t.text, t.size_pt, t.rect.height(), color);
    let g = galley.rect;
    // Turning by −90° about the galley's origin maps (x, y) to (y, −x).
    let pos = Pos2::new(
        t.pos.x - 0.5 * g.height() - g.min.y,
        t.pos.y + 0.5 * (g.min.x + g.max.x),
    );
    painter.add(egui::Shape::Text(
        egui::epaint::TextShape::new(pos, galley, color).with_angle(-std::f32::consts::FRAC_PI_2),
    ));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(style: AxesStyle) -> Axes3dSpec<'static> {
        Axes3dSpec {
            title: "(a) title",
            x_label: "f [Hz]",
            y_label: "amplitude [dB re 1 µm]",
            z_label: "b [m]",
            x_range: [0.0, 47_746.0],
            y_range: [-28.3, 31.7],
            z_range: [2e-5, 1e-4],
            y_scale: AxisScale::Linear,
            style,
            bounds_pt: None,
        }
    }

    #[test]
    fn every_axis_of_a_roomy_box_has_four_to_six_ticks() {
        let viewport = Viewport::new(crate::PixelRect::new(0.0, 0.0, 600.0, 500.0), [600, 500]);
        let camera = OrbitCamera::default().fitted(&viewport, 0.6);
        let style = AxesStyle::light().sized(7.0, 8.0, 8.5);
        let layout = layout_axes_3d(&camera, &viewport, &spec(style), 1.0);
        assert_eq!(layout.axes.len(), 3);
        for (i, axis) in &layout.axes {
            let n = axis.ticks.len();
            assert!(
                TICKS_3D.contains(&n),
                "axis {i}: {n} ticks {:?}",
                axis.ticks
            );
            assert!(axis.name.is_some(), "axis {i} unnamed");
        }
        // The b axis reads in µm, its ticks one step apart.
        let (_, z) = layout.axes.iter().find(|(i, _)| *i == 2).expect("z axis");
        assert_eq!(z.name.as_ref().map(|n| n.text.as_str()), Some("b [µm]"));
    }

    #[test]
    fn far_edges_leave_out_the_near_top_corner() {
        let eye = OrbitCamera::default().eye_in_box();
        let edges = crate::surface::far_box_edges(eye);
        assert_eq!(edges.len(), 9);
        // No edge ends at the top corner nearest the eye (x = 1, y = 1, z = 1).
        assert!(!edges.iter().flatten().any(|p| *p == [1.0, 1.0, 1.0]));
    }

    #[test]
    fn a_fitted_box_lands_in_the_rectangle_asked_for() {
        let viewport = Viewport::new(crate::PixelRect::new(0.0, 0.0, 400.0, 300.0), [400, 300]);
        let ndc = [-0.2, -0.9, 0.9, 0.5];
        let cam = OrbitCamera {
            box_scale: Vec3::new(1.0, 1.4, 1.0),
            ..OrbitCamera::default()
        }
        .fitted_into(&viewport, ndc);
        let m = cam.view_proj(viewport.aspect());
        let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        for i in 0..8 {
            let p = Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32);
            let c = m * p.extend(1.0);
            let n = c.truncate() / c.w;
            (x0, x1, y0, y1) = (x0.min(n.x), x1.max(n.x), y0.min(n.y), y1.max(n.y));
        }
        let tol = 0.02;
        assert!(x0 >= ndc[0] - tol && x1 <= ndc[2] + tol, "x {x0}..{x1}");
        assert!(y0 >= ndc[1] - tol && y1 <= ndc[3] + tol, "y {y0}..{y1}");
        // It binds on one side pair and is centred on the other.
        let binds_x = (x1 - x0 - (ndc[2] - ndc[0])).abs() < tol;
        let binds_y = (y1 - y0 - (ndc[3] - ndc[1])).abs() < tol;
        assert!(binds_x || binds_y, "x {x0}..{x1}, y {y0}..{y1}");
        assert!((0.5 * (x0 + x1) - 0.35).abs() < tol && (0.5 * (y0 + y1) + 0.2).abs() < tol);
    }
}
