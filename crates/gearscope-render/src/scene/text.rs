//! A scene's text: the figure title and key, each panel's axes text, legends, direct labels
//! and colour bars, all through one egui frame; and that frame laid out without a GPU, to
//! check sizes and overlaps before anything is rendered.

use super::*;

/// Every text of a scene (title, settings line, each panel's axes, legends and labels).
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
    // Centred between two corners kept free (the app puts a button in one), and set smaller
    // rather than cut where a narrow view cannot hold it.
    let title_width = w / ppp - 2.0 * TITLE_CORNER_PT * em;
    let ink = Color32::from_rgb(20, 20, 24);
    let t = typo.figure_title_pt;
    let galley = if typo.show_note && t >= 16.0 {
        // The screen's rule: one line, shrunk to 11 pt at most.
        painter.layout_no_wrap(
            scene.title.clone(),
            fitted_font(painter, &scene.title, t, t * 11.0 / 16.0, title_width),
            ink,
        )
    } else {
        fitted_galley(painter, &scene.title, t, title_width, ink)
    };
    let g = galley.rect;
    let title_bottom = 8.0 * em + g.height();
    painter.galley(
        Pos2::new(
            w / ppp * 0.5 - 0.5 * (g.min.x + g.max.x),
            8.0 * em - g.min.y,
        ),
        galley,
        ink,
    );
    if !scene.legend.is_empty() {
        let key = key_galley(painter, &scene.legend, typo, w / ppp - 16.0 * em);
        let k = key.rect;
        painter.galley(
            Pos2::new(
                w / ppp * 0.5 - 0.5 * (k.min.x + k.max.x),
                title_bottom + 2.0 * em - k.min.y,
            ),
            key,
            ink,
        );
    }
    if typo.show_note {
        let n = typo.note_pt;
        painter.text(
            Pos2::new(8.0 * em, h / ppp - 4.0 * em),
            Align2::LEFT_BOTTOM,
            &scene.note,
            fitted_font(painter, &scene.note, n, n * 0.8, w / ppp - 16.0 * em),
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

/// Every text of `scene` as it is laid out at `size` with `typo`, without a GPU: the same
/// egui frame the renderer paints (for checks of sizes and overlaps before rendering).
pub fn scene_text_boxes(scene: &Scene, size: [u32; 2], typo: &Typography) -> Vec<TextBox> {
    let shapes = scene_overlay_shapes(scene, size, typo);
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

/// A key: one centred line of coloured names at the small size, wrapped at `width_pt`.
fn key_galley(
    painter: &egui::Painter,
    entries: &[(String, Rgba)],
    typo: &Typography,
    width_pt: f32,
) -> std::sync::Arc<egui::Galley> {
    let size = typo.small_pt.max(MIN_TEXT_PT);
    let mut job = egui::text::LayoutJob::default();
    for (i, (label, c)) in entries.iter().enumerate() {
        let text = if i == 0 {
            label.clone()
        } else {
            format!("   {label}")
        };
        job.append(
            &text,
            0.0,
            egui::TextFormat::simple(FontId::proportional(size), color32(*c)),
        );
    }
    job.wrap.max_width = width_pt;
    job.halign = egui::Align::Center;
    painter.layout_job(job)
}

fn color32(c: Rgba) -> Color32 {
    crate::color32(c)
}

/// Axis text, markers' labels, legends and notes of one panel.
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
            for m in &p.markers {
                let x = view.data_to_px(m.x, p.y_range[0])[0];
                if x >= vr.x_px && x <= vr.right_px() {
                    painter.text(
                        Pos2::new(x / ppp + 2.0 * em, vr.y_px / ppp + 2.0 * em),
                        Align2::LEFT_TOP,
                        &m.label,
                        FontId::proportional((small * 10.0 / 11.0).max(MIN_TEXT_PT)),
                        color32(m.color),
                    );
                }
            }
            if !p.legend.is_empty() {
                // The key: one centred line of coloured names over the plot, wrapped to its
                // width, in the room `plot_spec` keeps under the title.
                let key = key_galley(painter, &p.legend, typo, vr.width_px / ppp);
                let k = key.rect;
                let centre_x = (vr.x_px + 0.5 * vr.width_px) / ppp;
                let top = vr.y_px / ppp - spec.key_room_pt + 1.5 * em;
                painter.galley(
                    Pos2::new(centre_x - 0.5 * (k.min.x + k.max.x), top - k.min.y),
                    key,
                    Color32::BLACK,
                );
            }
        }
        (
            PanelKind::Waterfall(wf),
            Prepared::Waterfall {
                viewport,
                camera,
                bar,
                panel,
            },
        ) => {
            // The text stays in the panel, left of a colour bar, which names the amplitude
            // (the vertical axis keeps its ticks).
            let right = bar.map_or(panel.right_px(), |b| b.x_px - 4.0 * em * ppp);
            let bounds = egui::Rect::from_min_max(
                Pos2::new(panel.x_px / ppp, panel.y_px / ppp),
                Pos2::new(right / ppp, panel.bottom_px() / ppp),
            );
            let spec = Axes3dSpec {
                title: &wf.title,
                x_label: &wf.x_label,
                y_label: if wf.colour_bar.is_some() {
                    ""
                } else {
                    &wf.y_label
                },
                z_label: &wf.z_label,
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
            };
            draw_axes_3d(ui, camera, viewport, &spec);
            let painter = ui.painter();
            if let (Some(b), Some(cb)) = (bar, &wf.colour_bar) {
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
        (PanelKind::Gears(gv), Prepared::Gears { view, panel }) => {
            let spec = AxesSpec {
                style: AxesStyle {
                    grid: None,
                    ..typo.axes_style()
                },
                ..axes_spec(&gv.title, "x [m]", "y [m]", false, typo, *panel)
            };
            draw_axes_text(ui, view, &spec);
            let vr = view.viewport.rect();
            let painter = ui.painter();
            let mut y = vr.y_px / ppp + 4.0 * em;
            let wrap = (vr.width_px / ppp - 12.0 * em).max(24.0 * em);
            let ink = Color32::from_rgb(30, 30, 36);
            for n in &gv.notes {
                let galley = painter.layout(n.clone(), FontId::proportional(small), ink, wrap);
                let height = galley.size().y;
                painter.galley(Pos2::new(vr.x_px / ppp + 6.0 * em, y), galley, ink);
                y += height;
            }
        }
        _ => {}
    }
}

/// Names at points [pt] (bottom centre), on veils, each moved up past those already placed
/// that it would overlap, and kept inside `within` [pt].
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
        let galley = painter.layout_no_wrap(label.to_string(), font.clone(), color32(c));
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
        painter.galley(r.min, galley, color32(c));
        placed.push(r);
    }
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
    let target = ((r.height() / (40.0 * em)).round() as usize).clamp(2, 8);
    let scale = if cb.log {
        AxisScale::Log10
    } else {
        AxisScale::Linear
    };
    let (ticks, label) = crate::overlay::labelled_axis_ticks(cb.range, scale, target, &cb.label);
    let span = cb.range[1] - cb.range[0];
    let font = FontId::proportional(st.font_size_pt);
    let mut widest: f32 = 0.0;
    for (v, text) in ticks {
        let u = ((v - cb.range[0]) / span) as f32;
        if !(-1e-4..=1.0001).contains(&u) {
            continue;
        }
        let y = r.bottom() - u * r.height();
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

/// What is wrong with the text of `scene` laid out at `size`: text smaller than
/// `min_size_pt`, text outside the canvas, and texts whose ink overlaps (by more than 0.3 pt
/// each way). Empty when the layout is clean.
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
    const SLACK_PT: f32 = 0.3;
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            let x = a.rect_pt[2].min(b.rect_pt[2]) - a.rect_pt[0].max(b.rect_pt[0]);
            let y = a.rect_pt[3].min(b.rect_pt[3]) - a.rect_pt[1].max(b.rect_pt[1]);
            if x > SLACK_PT && y > SLACK_PT {
                problems.push(format!("\"{}\" overlaps \"{}\"", a.text, b.text));
            }
        }
    }
    problems
}
