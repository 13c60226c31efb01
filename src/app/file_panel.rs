//! The export and file panels: export size and folder, parameter files open/save.

use super::session::Core;
use super::state::{save_params, AppState, ExportRequest};
use super::widgets::{field_error, whole_field};
use gearscope_core::params::Params;
use std::path::PathBuf;

pub(super) fn export_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("folder");
        let mut dir = core.state.export.dir.display().to_string();
        if ui
            .add(egui::TextEdit::singleline(&mut dir).desired_width(150.0))
            .changed()
        {
            core.state.export.dir = PathBuf::from(dir);
        }
    });
    ui.horizontal(|ui| {
        ui.label("size");
        whole_field(
            core,
            ui,
            "export-w",
            |s| &mut s.export.width_px,
            export_valid,
        );
        ui.label("×");
        whole_field(
            core,
            ui,
            "export-h",
            |s| &mut s.export.height_px,
            export_valid,
        );
        ui.label("px");
    });
    field_error(core, ui, "export-w");
    field_error(core, ui, "export-h");
    ui.checkbox(&mut core.state.export.vector, "also SVG and PDF")
        .on_hover_text("views and the window as vector files too: lines, markers and text as text");
    if ui.button("whole window (PNG)").on_hover_text("E").clicked() {
        core.exports.requests.push(ExportRequest::Window);
    }
    if ui.button("waterfall (PNG + CSV)").clicked() {
        core.exports.requests.push(ExportRequest::WaterfallPngCsv);
    }
    if ui.button("trajectory + spectrum (CSV)").clicked() {
        core.exports.requests.push(ExportRequest::TrajectoryCsv);
    }
    ui.label(egui::RichText::new("each view: the PNG button in its corner; files get a fresh numbered name, nothing is overwritten").small());
}

fn export_valid(s: &AppState) -> Result<(), String> {
    s.export.validate().map_err(|e| e.to_string())
}

pub(super) fn file_panel(core: &mut Core, ui: &mut egui::Ui) {
    ui.add(egui::TextEdit::singleline(&mut core.param_file.path_text).desired_width(220.0));
    ui.horizontal(|ui| {
        let path = PathBuf::from(core.param_file.path_text.trim());
        if ui.button("open").clicked() {
            match Params::from_file(&path) {
                Ok(p) => {
                    core.state.last_params_file = Some(path.clone());
                    core.use_params(p);
                    core.push_message(format!("opened {}", path.display()));
                }
                Err(e) => core.push_message(format!("open failed: {e}")),
            }
        }
        if ui.button("save").clicked() {
            match save_params(&path, &core.state.params, false) {
                Ok(()) => {
                    core.state.last_params_file = Some(path.clone());
                    core.push_message(format!("saved {}", path.display()));
                }
                Err(gearscope_core::files::FileError::Exists { .. }) => {
                    core.param_file.confirm_overwrite = Some(path.clone());
                }
                Err(e) => core.push_message(format!("save failed: {e}")),
            }
        }
    });
    // The built-in sets (`--preset`): the paper's gear pair and the reduced models.
    ui.horizontal_wrapped(|ui| {
        ui.label("built-in");
        for (name, _) in gearscope_core::params::PRESETS {
            if ui.button(*name).clicked() {
                match Params::preset(name) {
                    Ok(p) => {
                        core.use_params(p);
                        core.push_message(format!("built-in set {name}"));
                    }
                    Err(e) => core.push_message(format!("{name}: {e}")),
                }
            }
        }
    });
    if let Some(path) = core.param_file.confirm_overwrite.clone() {
        ui.colored_label(
            egui::Color32::from_rgb(160, 90, 0),
            format!("{} exists: overwrite?", path.display()),
        );
        ui.horizontal(|ui| {
            if ui.button("overwrite").clicked() {
                match save_params(&path, &core.state.params, true) {
                    Ok(()) => {
                        core.state.last_params_file = Some(path.clone());
                        core.push_message(format!("saved {}", path.display()));
                    }
                    Err(e) => core.push_message(format!("save failed: {e}")),
                }
                core.param_file.confirm_overwrite = None;
            }
            if ui.button("keep the file").clicked() {
                core.param_file.confirm_overwrite = None;
            }
        });
    }
}
