//! The side panel: sliders with typed fields, every parameter, the integrator, play/pause
//! and the read-outs. The parameter set decides the sliders and the units: the gear pair's
//! ω, b, eᵣ in SI units, or a reduced model's Ω, Fₐ, ζ (Ω, F, γ) with time in τ = ω_n t.

use super::file_panel::{export_panel, file_panel};
use super::live::Command;
use super::session::Core;
use super::state::{
    is_bool_key, param_groups_for, param_text, parse_number, presets, sliders, to_position,
    AppState, ExportRequest, ViewKind, DILATION_RANGE, EXAGGERATION_RANGE,
};
use super::sweep_panel::sweep_panel;
use super::views_area::views_area;
use super::widgets::{field_error, number_field, value_field};
use anyhow::Result;
use gearscope_core::params::{Quantity, OMEGA, OMEGA_REDUCED};
use gearscope_core::solver::Method;

// --- the UI -----------------------------------------------------------------------------------

pub(super) fn ui_root(core: &mut Core, ui: &mut egui::Ui) {
    for slot in &mut core.views.slots {
        slot.laid_out = false;
    }
    shortcuts(core, ui);
    let width = core.state.layout.side_panel_width;
    let mut side_frame = egui::Frame::side_top_panel(&ui.ctx().global_style());
    if core.views.direct {
        // The swapchain is cleared to the panel colour: the panel itself needs no fill
        // (a third of a megapixel less to blend on a software rasteriser).
        side_frame = side_frame.fill(egui::Color32::TRANSPARENT);
    }
    let side = egui::Panel::left("controls")
        .frame(side_frame)
        .resizable(true)
        .default_size(width)
        .min_size(220.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| side_panel(core, ui));
        });
    core.state.layout.side_panel_width = side.response.rect.width();
    // No background fill: the views cover the area (every full-window fill costs a few ms
    // on a software rasteriser).
    egui::CentralPanel::no_frame().show(ui, |ui| views_area(core, ui));
    if core.map.settings.open {
        super::map_panel::map_window(core, &ui.ctx().clone());
    }
}

pub(super) fn shortcuts(core: &mut Core, ui: &mut egui::Ui) {
    let ctx = ui.ctx().clone();
    // Keys act only while no text field has the keyboard.
    if ctx.memory(|m| m.focused().is_some()) {
        return;
    }
    let (space, r, e) = ctx.input(|i| {
        (
            i.key_pressed(egui::Key::Space),
            i.key_pressed(egui::Key::R),
            i.key_pressed(egui::Key::E),
        )
    });
    if space {
        core.toggle_pause();
    }
    if r {
        core.restart();
    }
    if e {
        core.exports.requests.push(ExportRequest::Window);
    }
}

pub(super) fn slider_row(core: &mut Core, ui: &mut egui::Ui, key: &'static Quantity) {
    // Every slider quantity ([`sliders`]) has a span; anything else gets no row.
    let Some(span) = key.span else { return };
    let id = format!("slider-{}", key.key);
    ui.horizontal(|ui| {
        ui.label(egui::RichText::new(key.symbol).strong());
        let mut u = to_position(&span, core.state.slider_value(key));
        let resp = ui.add(egui::Slider::new(&mut u, 0.0..=1.0).show_value(false));
        if resp.changed() {
            match core.state.set_slider_position(key, u) {
                Ok(()) => {
                    core.fields.errors.remove(&id);
                    core.apply_params();
                }
                Err(e) => {
                    core.fields.errors.insert(id.clone(), e.to_string());
                }
            }
        }
        let current = if *key == OMEGA {
            format!("{:.1}", core.state.slider_value(key))
        } else if *key == OMEGA_REDUCED {
            format!("{:.4}", core.state.slider_value(key))
        } else {
            format!("{:.3e}", core.state.slider_value(key))
        };
        let applied = value_field(core, ui, &id, current, 70.0, &mut |c, t| {
            let v = parse_number(t).map_err(|e| e.to_string())?;
            c.state.set_slider(key, v).map_err(|e| e.to_string())
        });
        if applied {
            core.apply_params();
        }
        ui.label(key.unit);
    });
    field_error(core, ui, &id);
}

pub(super) fn log_factor_row(
    core: &mut Core,
    ui: &mut egui::Ui,
    label: &str,
    id: &str,
    value: f64,
    range: (f64, f64),
    set: fn(&mut AppState, f64) -> Result<(), super::state::StateError>,
) {
    ui.horizontal(|ui| {
        ui.label(label);
        let mut v = value;
        if ui
            .add(
                egui::Slider::new(&mut v, range.0..=range.1)
                    .logarithmic(true)
                    .show_value(false),
            )
            .changed()
        {
            let _ = set(&mut core.state, v);
        }
        value_field(core, ui, id, format!("{value:.0}"), 60.0, &mut |c, t| {
            let v = parse_number(t).map_err(|e| e.to_string())?;
            set(&mut c.state, v).map_err(|e| e.to_string())
        });
        ui.label("×");
    });
    field_error(core, ui, id);
}

pub(super) fn side_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.heading("gearscope");
    readouts(core, ui);
    ui.separator();
    let reduced = core.state.params.reduced.is_some();
    for key in sliders(&core.state.params) {
        slider_row(core, ui, key);
    }
    ui.horizontal(|ui| {
        let play = if core.sim.paused { "play" } else { "pause" };
        if ui.button(play).on_hover_text("Space").clicked() {
            core.toggle_pause();
        }
        let step_hover = if reduced {
            "one forcing period"
        } else {
            "one driving-gear revolution"
        };
        if ui.button("step").on_hover_text(step_hover).clicked() {
            core.sim.paused = true;
            core.sim.live.send(Command::Step);
        }
        if ui.button("restart from rest").on_hover_text("R").clicked() {
            core.restart();
        }
    });
    // The gear drawing's settings (a reduced model has no gears to draw).
    if !reduced {
        log_factor_row(
            core,
            ui,
            "time dilation",
            "dilation",
            core.state.time_dilation,
            DILATION_RANGE,
            AppState::set_time_dilation,
        );
        log_factor_row(
            core,
            ui,
            "exaggeration",
            "exaggeration",
            core.state.exaggeration,
            EXAGGERATION_RANGE,
            AppState::set_exaggeration,
        );
    }
    integrator_rows(core, ui);

    egui::CollapsingHeader::new("presets (paper's figures)").show(ui, |ui| {
        if reduced {
            ui.label(
                egui::RichText::new("the paper's gear pair: a preset switches back to it").small(),
            );
        }
        for p in presets() {
            if ui.button(p.name).clicked() {
                match core.state.apply_preset(&p) {
                    // Back from a reduced set: its step too.
                    Ok(()) if reduced => core.apply_set_and_step(),
                    Ok(()) => core.apply_params(),
                    Err(e) => core.push_message(format!("preset: {e}")),
                }
            }
        }
    });
    egui::CollapsingHeader::new("views").show(ui, |ui| {
        for v in ViewKind::ALL {
            // A reduced model has no gear pair to draw.
            let shown = !reduced || v != ViewKind::Gears;
            ui.add_enabled(
                shown,
                egui::Checkbox::new(&mut core.state.views[v.index()], v.title()),
            );
        }
    });
    egui::CollapsingHeader::new("sweep (background)").show(ui, |ui| sweep_panel(core, ui));
    egui::CollapsingHeader::new("regime map (background)")
        .show(ui, |ui| super::map_panel::map_section(core, ui));
    egui::CollapsingHeader::new("export").show(ui, |ui| export_panel(core, ui));
    egui::CollapsingHeader::new("parameter file").show(ui, |ui| file_panel(core, ui));
    for (section, fields) in param_groups_for(&core.state.params) {
        egui::CollapsingHeader::new(format!("[{section}]")).show(ui, |ui| {
            egui::Grid::new(format!("grid-{section}"))
                .num_columns(2)
                .show(ui, |ui| {
                    for f in fields {
                        let name = f.key.split('.').nth(1).unwrap_or(f.key);
                        ui.label(name).on_hover_text(f.doc());
                        if is_bool_key(f.key) {
                            let mut b = matches!(
                                core.state.params.get(f.key),
                                Some(gearscope_core::params::Value::Bool(true))
                            );
                            if ui.checkbox(&mut b, "").changed()
                                && core
                                    .state
                                    .set_param_text(f.key, if b { "true" } else { "false" })
                                    .is_ok()
                            {
                                core.apply_params();
                            }
                        } else {
                            let id = format!("param-{}", f.key);
                            let path = f.key;
                            let current = param_text(&core.state.params, path);
                            let applied =
                                value_field(core, ui, &id, current, 110.0, &mut |c, t| {
                                    c.state.set_param_text(path, t).map_err(|e| e.to_string())
                                });
                            if applied {
                                core.apply_params();
                            }
                        }
                        ui.end_row();
                        if let Some(e) =
                            core.fields.errors.get(&format!("param-{}", f.key)).cloned()
                        {
                            ui.label("");
                            ui.colored_label(egui::Color32::from_rgb(190, 20, 20), e);
                            ui.end_row();
                        }
                    }
                });
        });
    }
    ui.separator();
    ui.label(egui::RichText::new("Space play/pause · R restart · E export window").small());
    for m in &core.messages {
        ui.label(egui::RichText::new(m).small());
    }
}

pub(super) fn readouts(core: &mut Core, ui: &mut egui::Ui) {
    let Some(s) = core.sim.snapshot.clone() else {
        ui.label("starting the simulation…");
        return;
    };
    if let Some(d) = &s.diverged {
        ui.colored_label(egui::Color32::from_rgb(190, 20, 20), d.clone());
        if ui.button("restart from rest").clicked() {
            core.restart();
        }
    }
    let reduced = s.params.reduced.is_some();
    // Time, rates and lengths: seconds and metres, or τ = ω_n t and x = δ/b.
    let per_time = if reduced { "1/τ" } else { "1/s" };
    let (text, color) = match s.impact {
        Some(i) => {
            let c = crate::figures::impact_color(i);
            (i.describe().to_string(), gearscope_render::color32(c))
        }
        None => ("settling…".into(), egui::Color32::GRAY),
    };
    egui::Grid::new("readouts").num_columns(2).show(ui, |ui| {
        ui.label("impact");
        // A swatch in the class's colour (the figures' and the map's), the words in the
        // panel's text colour, so they read on any theme.
        ui.horizontal(|ui| {
            ui.colored_label(color, "■");
            ui.label(egui::RichText::new(text).strong());
        });
        ui.end_row();
        ui.label("motion");
        match &s.lyapunov {
            // With λ1 the classifier names the motion; the section alone cannot tell
            // quasi-periodic from chaotic.
            Some(l) => ui.label(format!("{} (λ1 and section)", l.motion.name())),
            None => ui.label(&s.motion_text),
        };
        ui.end_row();
        if let Some(l) = &s.lyapunov {
            ui.label("λ1");
            ui.label(format!(
                "{:.3e} ± {:.1e} {per_time} · {}",
                l.lle_per_s,
                l.uncertainty_per_s,
                l.motion.name()
            ))
            .on_hover_text(format!(
                "{:.3} per T_c, measured over {:.3} {}",
                l.lle_per_tc,
                l.measured_s,
                if reduced { "τ" } else { "s" }
            ));
            ui.end_row();
            ui.label("");
            lyapunov_sparkline(ui, &l.running);
            ui.end_row();
        } else if let Some(note) = &s.lyapunov_note {
            ui.label("λ1");
            ui.label(note);
            ui.end_row();
        }
        if reduced {
            ui.label("Ω/2π, T");
            ui.label(format!("{:.4} per τ, {:.3} τ", s.f_m, s.common_period_s));
            ui.end_row();
        } else {
            ui.label("f_r, f_m");
            ui.label(format!("{:.2} Hz, {:.1} Hz", s.f_r, s.f_m));
            ui.end_row();
            ui.label("T_c");
            ui.label(format!(
                "{:.3} ms ({} rev)",
                s.common_period_s * 1e3,
                s.revs_per_common_period
            ));
            ui.end_row();
        }
        if let Some(st) = &s.stats {
            if reduced {
                ui.label("x min…max");
                ui.label(format!("{:.4} … {:.4}", st.delta_min, st.delta_max));
            } else {
                ui.label("δ min…max");
                ui.label(format!("{:.2e} … {:.2e} m", st.delta_min, st.delta_max));
            }
            ui.end_row();
        }
        ui.label("simulation");
        let paused = if s.paused { " (paused)" } else { "" };
        if reduced {
            ui.label(format!("{:.0} τ per second{paused}", s.realtime_ratio));
        } else {
            ui.label(format!("{:.2}× real time{paused}", s.realtime_ratio));
        }
        ui.end_row();
        let ft = &core.diag.frame_times_ms;
        if !ft.is_empty() {
            ui.label("frame");
            ui.label(format!(
                "{:.1} ms",
                ft.iter().sum::<f64>() / ft.len() as f64
            ));
            ui.end_row();
        }
    });
}

/// λ1 as it converged: a small running plot (estimate against measured time) with the zero
/// line, so a reader sees whether the value has settled and on which side of zero.
fn lyapunov_sparkline(ui: &mut egui::Ui, running: &[(f64, f64)]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(170.0, 36.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_stroke(
        rect,
        0.0,
        egui::Stroke::new(1.0, egui::Color32::from_gray(200)),
        egui::StrokeKind::Inside,
    );
    if running.len() < 2 {
        return;
    }
    let t_max = running.last().map_or(1.0, |p| p.0).max(f64::MIN_POSITIVE);
    // The later half sets the scale: the start of a running estimate swings widely.
    let tail = &running[running.len() / 2..];
    let span = tail
        .iter()
        .fold(0.0f64, |m, p| m.max(p.1.abs()))
        .max(f64::MIN_POSITIVE)
        * 1.5;
    let to_screen = |t: f64, l: f64| {
        egui::pos2(
            rect.left() + (t / t_max) as f32 * rect.width(),
            rect.center().y - (l / span).clamp(-1.0, 1.0) as f32 * rect.height() * 0.5,
        )
    };
    painter.line_segment(
        [to_screen(0.0, 0.0), to_screen(t_max, 0.0)],
        egui::Stroke::new(1.0, egui::Color32::from_gray(150)),
    );
    let points: Vec<egui::Pos2> = running.iter().map(|&(t, l)| to_screen(t, l)).collect();
    painter.add(egui::Shape::line(
        points,
        egui::Stroke::new(
            1.5,
            gearscope_render::color32(crate::figures::palette::BLUE),
        ),
    ));
}

/// Integrator choice, step and (adaptive) tolerance; a change continues from the current state.
pub(super) fn integrator_rows(core: &mut Core, ui: &mut egui::Ui) {
    let name = |m: Method| match m {
        Method::Newmark => "Newmark-β (paper's)",
        Method::Rk4 => "RK4, fixed step",
        Method::Adaptive => "adaptive DOPRI5",
    };
    let before = core.state.method;
    ui.horizontal(|ui| {
        ui.label("integrator");
        egui::ComboBox::from_id_salt("integrator")
            .selected_text(name(before))
            .width(150.0)
            .show_ui(ui, |ui| {
                for m in [Method::Newmark, Method::Rk4, Method::Adaptive] {
                    ui.selectable_value(&mut core.state.method, m, name(m));
                }
            });
    });
    let mut changed = core.state.method != before;
    ui.horizontal(|ui| {
        let step_label = if core.state.method == Method::Adaptive {
            "output step"
        } else {
            "step"
        };
        ui.label(step_label);
        let dt_text = format!("{:.3e}", core.state.dt_s);
        changed |= number_field(core, ui, "dt", dt_text, AppState::set_dt);
        ui.label(if core.state.params.reduced.is_some() {
            "τ (whole steps per period)"
        } else {
            "s (whole steps per rev.)"
        });
    });
    field_error(core, ui, "dt");
    if core.state.method == Method::Adaptive {
        ui.horizontal(|ui| {
            ui.label("relative tolerance");
            let rtol_text = format!("{:.1e}", core.state.rtol);
            changed |= number_field(core, ui, "rtol", rtol_text, AppState::set_rtol);
        });
        field_error(core, ui, "rtol");
    }
    if changed {
        core.sim.generation += 1;
        core.sim.live.send(Command::SetIntegrator {
            settings: core.state.integrator(),
            generation: core.sim.generation,
        });
    }
    if ui
        .checkbox(&mut core.state.lyapunov, "live λ1 (Newmark; runs slower)")
        .on_hover_text(
            "Measure the largest Lyapunov exponent along the run: λ1 > 0 chaotic, < 0 periodic, \
             ≈ 0 quasi-periodic (README \"Lyapunov exponents\")",
        )
        .changed()
    {
        core.apply_lyapunov();
    }
}
