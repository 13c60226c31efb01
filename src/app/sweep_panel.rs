//! The sweep panel: parameter, range, direction and continuation of the background sweep.

use super::session::Core;
use super::state::{parse_number, SWEEPABLE};
use super::widgets::value_field;
use gearscope_core::params::BACKLASH;

pub(super) fn sweep_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("parameter");
        egui::ComboBox::from_id_salt("sweep-param")
            .selected_text(core.state.sweep.param.short_label())
            .show_ui(ui, |ui| {
                for p in SWEEPABLE {
                    let before = core.state.sweep.param;
                    ui.selectable_value(&mut core.state.sweep.param, p, p.short_label());
                    if core.state.sweep.param.key != before.key {
                        // The new quantity's slider range (b from 2e-5 m, as the paper's).
                        if let Some(span) = p.span {
                            core.state.sweep.from = span.min.max(if p.key == BACKLASH.key {
                                2e-5
                            } else {
                                span.min
                            });
                            core.state.sweep.to = span.max;
                        }
                    }
                }
            });
    });
    ui.horizontal(|ui| {
        ui.label("from");
        value_field(
            core,
            ui,
            "sweep-from",
            format!("{:e}", core.state.sweep.from),
            70.0,
            &mut |c, t| {
                c.state.sweep.from = parse_number(t).map_err(|e| e.to_string())?;
                Ok(())
            },
        );
        ui.label("to");
        value_field(
            core,
            ui,
            "sweep-to",
            format!("{:e}", core.state.sweep.to),
            70.0,
            &mut |c, t| {
                c.state.sweep.to = parse_number(t).map_err(|e| e.to_string())?;
                Ok(())
            },
        );
    });
    ui.horizontal(|ui| {
        ui.label("points");
        value_field(
            core,
            ui,
            "sweep-points",
            core.state.sweep.points.to_string(),
            50.0,
            &mut |c, t| {
                c.state.sweep.points = t
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{t}` is not a whole number"))?;
                Ok(())
            },
        );
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut core.state.sweep.down, "downward");
        ui.checkbox(
            &mut core.state.sweep.continue_state,
            "continue each point's state",
        )
        .on_hover_text(
            "each point starts where the previous one ended: jumps and hysteresis show \
                 (sweep up, then down); the points run one after another",
        );
    });
    ui.checkbox(&mut core.state.sweep.lyapunov, "λ1 at every point (slower)")
        .on_hover_text(
            "measure the largest Lyapunov exponent of every point (Newmark): the bifurcation \
             view gains a λ1 strip coloured by motion type",
        );
    ui.horizontal(|ui| {
        let running = core.sweep.job.is_some();
        if ui
            .add_enabled(!running, egui::Button::new("start sweep"))
            .clicked()
        {
            core.sweep.start(&core.state);
        }
        if ui
            .add_enabled(running, egui::Button::new("cancel"))
            .clicked()
        {
            if let Some(j) = core.sweep.job.take() {
                j.cancel();
            }
            core.sweep.message = "cancelled".into();
        }
    });
    if let Some(j) = &core.sweep.job {
        let (done, total) = j.progress();
        ui.add(
            egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                .text(format!("{done}/{total}")),
        );
    }
    if !core.sweep.message.is_empty() {
        ui.label(&core.sweep.message);
    }
}
