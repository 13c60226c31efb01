//! The sweep panel: parameter, range, direction and continuation of the background sweep
//! (of one of the sliders' quantities, which the parameter set decides).

use super::session::Core;
use super::state::{parse_number, sliders};
use super::widgets::{job_status, start_cancel, value_field, whole_field};
use gearscope_core::params::BACKLASH;

pub(super) fn sweep_panel(core: &mut Core, ui: &mut egui::Ui) {
    let choices = sliders(&core.state.params);
    ui.horizontal(|ui| {
        ui.label("parameter");
        egui::ComboBox::from_id_salt("sweep-param")
            .selected_text(core.state.sweep.param.short_label())
            .show_ui(ui, |ui| {
                for p in choices {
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
        range_end(core, ui, "from", false);
        range_end(core, ui, "to", true);
    });
    ui.horizontal(|ui| {
        ui.label("points");
        whole_field(
            core,
            ui,
            "sweep-points",
            |s| &mut s.sweep.points,
            |_| Ok(()),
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
        let (start, cancel) = start_cancel(ui, core.sweep.job.is_some(), "start sweep");
        if start {
            core.sweep.start(&core.state);
        }
        if cancel {
            if let Some(j) = core.sweep.job.take() {
                j.cancel();
            }
            core.sweep.message = "cancelled".into();
        }
    });
    let progress = core.sweep.job.as_ref().map(|j| j.progress());
    job_status(ui, progress, "", &core.sweep.message);
}

/// One end of the swept range (`upper`: the `to` end), typed in scientific notation.
fn range_end(core: &mut Core, ui: &mut egui::Ui, label: &str, upper: bool) {
    ui.label(label);
    let sweep = &core.state.sweep;
    let current = format!("{:e}", if upper { sweep.to } else { sweep.from });
    let id = format!("sweep-{label}");
    value_field(core, ui, &id, current, 70.0, &mut |c, t| {
        let v = parse_number(t).map_err(|e| e.to_string())?;
        if upper {
            c.state.sweep.to = v;
        } else {
            c.state.sweep.from = v;
        }
        Ok(())
    });
}
