//! The regime map in the window: its side-panel section (axis, start, cancel, progress) and
//! the map itself, a floating window that fills in as the background job refines it. Hovering a
//! cell shows its values; a click moves the sliders there, so the live views show that motion;
//! a cross marks where the sliders are. A reduced model's map is Ω × Fₐ or ζ (Ω × F or γ),
//! non-dimensional.

use super::map_worker::MapLevel;
use super::session::{map_y, Core};
use super::state::speed_quantity;
use super::widgets::{job_status, start_cancel};
use gearscope_core::map::MapCell;
use gearscope_core::params::quantity;

pub(super) fn map_section(core: &mut Core, ui: &mut egui::Ui) {
    // The y axis is one of this set's sliders (a set of the other kind may have been opened).
    core.map.settings.y = core.map.settings.y_for(&core.state.params);
    let speed = speed_quantity(&core.state.params);
    let choices = map_y(&core.state.params);
    ui.horizontal(|ui| {
        ui.label(format!("{} ×", speed.symbol));
        for q in choices {
            ui.selectable_value(&mut core.map.settings.y, q, q.symbol);
        }
        ui.label("levels");
        ui.add(egui::DragValue::new(&mut core.map.settings.levels).range(1..=5))
            .on_hover_text("coarse 8 × 6 cells first, each level twice as fine");
    });
    ui.checkbox(
        &mut core.map.settings.colour_by_motion,
        "colour by motion type (else impact type)",
    );
    ui.horizontal(|ui| {
        let (start, cancel) = start_cancel(ui, core.map.job.is_some(), "start map");
        if start {
            core.map.start(&core.state);
        }
        if cancel {
            core.map.job = None;
            core.map.message = "cancelled".into();
        }
        ui.checkbox(&mut core.map.settings.open, "show");
    });
    let progress = core.map.job.as_ref().map(|j| j.progress());
    job_status(ui, progress, " cells", &core.map.message);
}

fn cell_colour(c: &MapCell, by_motion: bool) -> egui::Color32 {
    let rgba = gearscope_render::color32;
    let Some(r) = &c.result else {
        return rgba(crate::figures::palette::DIVERGED);
    };
    if by_motion {
        rgba(crate::figures::map::motion_class_color(r.motion))
    } else {
        rgba(crate::figures::impact_color(r.impact))
    }
}

/// The floating map window.
pub(super) fn map_window(core: &mut Core, ctx: &egui::Context) {
    let base = core.map.complete.clone();
    let running = core.map.running.clone();
    let Some(shown) = running.clone().or_else(|| base.clone()) else {
        return;
    };
    let mut open = core.map.settings.open;
    let mut clicked: Option<(f64, f64)> = None;
    let speed = speed_quantity(&core.state.params);
    let y_key = core.map.settings.y_for(&core.state.params);
    // Ω and the other non-dimensional values need decimals where ω [rad/s] needs none.
    let reduced = core.state.params.reduced.is_some();
    let marker = (
        core.state.slider_value(speed),
        core.state.slider_value(y_key),
    );
    egui::Window::new("regime map")
        .open(&mut open)
        .default_size([420.0, 320.0])
        // Over the views, clear of the side panel.
        .default_pos([330.0, 60.0])
        .show(ctx, |ui| {
            let spec = &shown.spec;
            let (w, h) = (
                ui.available_width().max(120.0),
                ui.available_height().max(90.0),
            );
            let (outer, _) = ui.allocate_exact_size(egui::vec2(w, h - 18.0), egui::Sense::hover());
            // Room for the tick labels left of and under the cells.
            let rect = egui::Rect::from_min_max(
                outer.min + egui::vec2(58.0, 0.0),
                outer.max - egui::vec2(0.0, 16.0),
            );
            let resp = ui.interact(rect, ui.scope_id().with("map-cells"), egui::Sense::click());
            let (x0, x1) = (spec.x.from, spec.x.to);
            let (y0, y1) = (spec.y.from, spec.y.to);
            let ticks = ui.painter_at(outer);
            let font = egui::FontId::proportional(11.0);
            let ink = egui::Color32::from_gray(60);
            for k in 0..5 {
                let f = k as f64 / 4.0;
                let (x, y) = (x0 + f * (x1 - x0), y0 + f * (y1 - y0));
                // The end labels inside the window.
                let align = match k {
                    0 => egui::Align2::LEFT_TOP,
                    4 => egui::Align2::RIGHT_TOP,
                    _ => egui::Align2::CENTER_TOP,
                };
                ticks.text(
                    egui::pos2(rect.left() + f as f32 * rect.width(), rect.bottom() + 2.0),
                    align,
                    if reduced {
                        format!("{x:.2}")
                    } else {
                        format!("{x:.0}")
                    },
                    font.clone(),
                    ink,
                );
                ticks.text(
                    egui::pos2(rect.left() - 4.0, rect.bottom() - f as f32 * rect.height()),
                    egui::Align2::RIGHT_CENTER,
                    format!("{y:.1e}"),
                    font.clone(),
                    ink,
                );
            }
            let to_px = |x: f64, y: f64| {
                egui::pos2(
                    rect.left() + ((x - x0) / (x1 - x0)) as f32 * rect.width(),
                    rect.bottom() - ((y - y0) / (y1 - y0)) as f32 * rect.height(),
                )
            };
            let painter = ui.painter_at(rect);
            painter.rect_filled(rect, 0.0, egui::Color32::from_gray(235));
            // The coarser finished level under the cells of the running one.
            let draw = |level: &MapLevel| {
                let (lx, ly) = (level.spec.x.values(), level.spec.y.values());
                let (nx, ny) = (lx.len(), ly.len());
                let half = |v: &[f64], i: usize, n: usize| {
                    let lo = if i == 0 {
                        v[0]
                    } else {
                        0.5 * (v[i - 1] + v[i])
                    };
                    let hi = if i + 1 == n {
                        v[n - 1]
                    } else {
                        0.5 * (v[i] + v[i + 1])
                    };
                    (lo, hi)
                };
                for (c, cell) in level.cells.iter().enumerate() {
                    let Some(cell) = cell else { continue };
                    let (ix, iy) = (c % nx, c / nx);
                    let (xa, xb) = half(&lx, ix, nx);
                    let (ya, yb) = half(&ly, iy, ny);
                    let r = egui::Rect::from_two_pos(to_px(xa, ya), to_px(xb, yb));
                    painter.rect_filled(
                        r.expand(0.5),
                        0.0,
                        cell_colour(cell, core.map.settings.colour_by_motion),
                    );
                }
            };
            if let Some(b) = &base {
                if running.is_some() {
                    draw(b);
                }
            }
            draw(&shown);
            // Where the sliders are.
            let m = to_px(marker.0, marker.1);
            let stroke = egui::Stroke::new(2.0, egui::Color32::BLACK);
            painter.line_segment([m - egui::vec2(7.0, 0.0), m + egui::vec2(7.0, 0.0)], stroke);
            painter.line_segment([m - egui::vec2(0.0, 7.0), m + egui::vec2(0.0, 7.0)], stroke);
            // Hover: the nearest cell's values; click: the sliders go there.
            if let Some(pos) = resp.hover_pos() {
                let fx = ((pos.x - rect.left()) / rect.width()) as f64;
                let fy = ((rect.bottom() - pos.y) / rect.height()) as f64;
                let nearest = |v: &[f64], f: f64, a: f64, b: f64| {
                    let t = a + f * (b - a);
                    (0..v.len())
                        .min_by(|&i, &j| (v[i] - t).abs().total_cmp(&(v[j] - t).abs()))
                        .unwrap_or(0)
                };
                // The refining level's cell, or, until it is done, the coarser one drawn there.
                let at = |level: &MapLevel| {
                    let (lx, ly) = (level.spec.x.values(), level.spec.y.values());
                    let (ix, iy) = (nearest(&lx, fx, x0, x1), nearest(&ly, fy, y0, y1));
                    level.cells.get(iy * lx.len() + ix).cloned().flatten()
                };
                let found = at(&shown).or_else(|| base.as_deref().and_then(at));
                if let Some(cell) = &found {
                    let (speed_text, per_time, rms) = if reduced {
                        (
                            format!("Ω = {:.3}", cell.x),
                            "1/τ",
                            cell.rms_delta_m()
                                .map_or("—".into(), |r| format!("x {r:.4}")),
                        )
                    } else {
                        (
                            format!("ω = {:.0} rad/s", cell.x),
                            "1/s",
                            cell.rms_delta_m()
                                .map_or("—".into(), |r| format!("δ {:.3} µm", r * 1e6)),
                        )
                    };
                    resp.clone().on_hover_text(format!(
                        "{speed_text}, {} = {:.3e}\nimpact: {}\nmotion: {}\nλ1 = {}\nRMS {rms}",
                        spec.y.key,
                        cell.y,
                        cell.result
                            .as_ref()
                            .map_or("diverged", |r| r.impact.as_str()),
                        cell.result
                            .as_ref()
                            .map_or(String::new(), |r| r.motion.name()),
                        cell.result
                            .as_ref()
                            .and_then(|r| r.lle_per_s)
                            .map_or("—".into(), |l| format!("{l:.4e} {per_time}")),
                    ));
                    if resp.clicked() {
                        clicked = Some((cell.x, cell.y));
                    }
                }
            }
            let short = |key: &str| quantity(key).map_or(key.to_string(), |q| q.short_label());
            ui.label(format!(
                "{} × {} cells{}; x: {}, y: {}; hover: values, click: go there",
                spec.x.n,
                spec.y.n,
                if running.is_some() { " (refining)" } else { "" },
                short(&spec.x.key),
                short(&spec.y.key),
            ));
        });
    core.map.settings.open = open;
    if let Some((x, y)) = clicked {
        let set = core
            .state
            .set_slider(speed, x)
            .and_then(|_| core.state.set_slider(y_key, y));
        match set {
            Ok(()) => core.apply_params(),
            Err(e) => core.push_message(format!("map: {e}")),
        }
    }
}
