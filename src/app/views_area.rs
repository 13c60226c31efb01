//! The views area: the visible views laid out in two rows with draggable separators, each a
//! widget that takes the pointer for orbit and zoom.

use super::scenes;
use super::session::Core;
use super::state::{ExportRequest, Layout, ViewKind};

/// Separator thickness between views [points].
pub(super) const SEPARATOR_PT: f32 = 6.0;

pub(super) fn views_area(core: &mut Core, ui: &mut egui::Ui) {
    let area = ui.available_rect_before_wrap();
    let ppp = ui.ctx().pixels_per_point();
    let visible = core.state.visible_views();
    if visible.is_empty() {
        ui.label("all views are hidden: switch them on under “views”");
        return;
    }
    let (top, bottom) = Layout::rows(&visible);
    let split_y = if bottom.is_empty() {
        area.bottom()
    } else {
        area.top() + area.height() * core.state.layout.row_split
    };
    let rows = [
        (
            top,
            egui::Rect::from_min_max(
                area.min,
                egui::pos2(area.right(), split_y - SEPARATOR_PT * 0.5),
            ),
        ),
        (
            bottom,
            egui::Rect::from_min_max(
                egui::pos2(area.left(), split_y + SEPARATOR_PT * 0.5),
                area.max,
            ),
        ),
    ];
    if !rows[1].0.is_empty() {
        let sep = egui::Rect::from_min_max(
            egui::pos2(area.left(), split_y - SEPARATOR_PT * 0.5),
            egui::pos2(area.right(), split_y + SEPARATOR_PT * 0.5),
        );
        let resp = ui
            .interact(sep, ui.scope_id().with("row-split"), egui::Sense::drag())
            .on_hover_cursor(egui::CursorIcon::ResizeVertical);
        if resp.dragged() {
            let split = core.state.layout.row_split + resp.drag_delta().y / area.height().max(1.0);
            core.state.layout.set_row_split(split);
        }
    }
    for (row, rect) in rows {
        if row.is_empty() || rect.height() < 10.0 {
            continue;
        }
        let total: f32 = row
            .iter()
            .map(|v| core.state.layout.weights[v.index()])
            .sum();
        let usable = rect.width() - SEPARATOR_PT * (row.len() as f32 - 1.0);
        let mut x = rect.left();
        for (j, v) in row.iter().enumerate() {
            let w = usable * core.state.layout.weights[v.index()] / total.max(1e-6);
            let r = egui::Rect::from_min_max(
                egui::pos2(x, rect.top()),
                egui::pos2(x + w, rect.bottom()),
            );
            view_widget(core, ui, *v, r, ppp);
            x += w;
            if j + 1 < row.len() {
                let sep = egui::Rect::from_min_max(
                    egui::pos2(x, rect.top()),
                    egui::pos2(x + SEPARATOR_PT, rect.bottom()),
                );
                let resp = ui
                    .interact(
                        sep,
                        ui.scope_id().with(("col-split", v.index())),
                        egui::Sense::drag(),
                    )
                    .on_hover_cursor(egui::CursorIcon::ResizeHorizontal);
                if resp.dragged() {
                    let pair = core.state.layout.weights[v.index()]
                        + core.state.layout.weights[row[j + 1].index()];
                    let share = resp.drag_delta().x / (usable * pair / total.max(1e-6)).max(1.0);
                    core.state.layout.drag_separator(*v, row[j + 1], share);
                }
                x += SEPARATOR_PT;
            }
        }
    }
}

pub(super) fn view_widget(
    core: &mut Core,
    ui: &mut egui::Ui,
    kind: ViewKind,
    rect: egui::Rect,
    ppp: f32,
) {
    let slot = &mut core.views.slots[kind.index()];
    slot.want_px = [
        (rect.width() * ppp).round().max(1.0) as u32,
        (rect.height() * ppp).round().max(1.0) as u32,
    ];
    slot.origin_px = [
        (rect.left() * ppp).round().max(0.0) as u32,
        (rect.top() * ppp).round().max(0.0) as u32,
    ];
    slot.laid_out = true;
    let resp = match slot.texture {
        // The view's pixels are copied into the swapchain under the egui pass.
        _ if core.views.direct && slot.target.is_some() => ui.interact(
            rect,
            ui.scope_id().with(("view", kind.index())),
            egui::Sense::click_and_drag(),
        ),
        Some(id) if !core.views.direct => {
            let img = egui::Image::new(egui::load::SizedTexture::new(id, rect.size()))
                .sense(egui::Sense::click_and_drag());
            ui.put(rect, img)
        }
        _ => {
            ui.painter()
                .rect_filled(rect, 0.0, egui::Color32::from_gray(245));
            ui.interact(
                rect,
                ui.scope_id().with(("view", kind.index())),
                egui::Sense::hover(),
            )
        }
    };
    if kind == ViewKind::Waterfall {
        if resp.dragged() {
            let d = resp.drag_delta();
            core.views.camera.yaw_rad -= d.x * 0.01;
            core.views.camera.pitch_rad =
                (core.views.camera.pitch_rad + d.y * 0.01).clamp(-0.2, 1.5);
            core.views.camera_generation += 1;
        }
        if resp.hovered() {
            let scroll = ui.ctx().input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                core.views.camera.distance =
                    (core.views.camera.distance * (-scroll * 0.003).exp()).clamp(1.2, 10.0);
                core.views.camera_generation += 1;
            }
        }
        if resp.double_clicked() {
            core.views.camera = scenes::default_waterfall_camera();
            core.views.camera_generation += 1;
        }
    }
    // In the corner the scene keeps free of its title.
    let corner = gearscope_render::scene::TITLE_CORNER_PT;
    let button = egui::Rect::from_min_size(
        rect.right_top() + egui::vec2(4.0 - corner, 4.0),
        egui::vec2(corner - 8.0, 18.0),
    );
    if ui
        .put(
            button,
            egui::Button::new(egui::RichText::new("PNG").small()),
        )
        .on_hover_text(format!("export the {} view", kind.title()))
        .clicked()
    {
        core.exports.requests.push(ExportRequest::View(kind));
    }
}
