//! Widgets the panels share: a typed value field that keeps its text while it is edited and
//! shows its error below (both kept in the session's fields), number fields on the state's
//! setters, and a background job's buttons and progress.

use super::session::Core;
use super::state::{parse_number, AppState, StateError};

/// A typed value field: shows the current value unless being edited; Enter or leaving the
/// field applies `set`, whose error is shown in red below.
pub(super) fn value_field(
    core: &mut Core,
    ui: &mut egui::Ui,
    id: &str,
    current: String,
    width: f32,
    set: &mut dyn FnMut(&mut Core, &str) -> Result<(), String>,
) -> bool {
    let mut text = core
        .fields
        .edits
        .get(id)
        .cloned()
        .unwrap_or_else(|| current.clone());
    let resp = ui.add(egui::TextEdit::singleline(&mut text).desired_width(width));
    let mut applied = false;
    if resp.has_focus() {
        core.fields.edits.insert(id.to_string(), text.clone());
    }
    if resp.lost_focus() {
        match set(core, &text) {
            Ok(()) => {
                core.fields.errors.remove(id);
                applied = true;
            }
            Err(e) => {
                core.fields.errors.insert(id.to_string(), e);
            }
        }
        core.fields.edits.remove(id);
    } else if !resp.has_focus() {
        core.fields.edits.remove(id);
    }
    applied
}

pub(super) fn field_error(core: &Core, ui: &mut egui::Ui, id: &str) {
    if let Some(e) = core.fields.errors.get(id) {
        ui.colored_label(egui::Color32::from_rgb(190, 20, 20), e);
    }
}

/// A typed number applied through one of the state's validating setters.
pub(super) fn number_field(
    core: &mut Core,
    ui: &mut egui::Ui,
    id: &str,
    current: String,
    set: fn(&mut AppState, f64) -> Result<(), StateError>,
) -> bool {
    value_field(core, ui, id, current, 80.0, &mut |c, t| {
        let v = parse_number(t).map_err(|e| e.to_string())?;
        set(&mut c.state, v).map_err(|e| e.to_string())
    })
}

/// A typed whole number (pixels, points) in `field` of the state; `check` judges the state
/// once the number is stored there.
pub(super) fn whole_field<T: std::str::FromStr + std::fmt::Display>(
    core: &mut Core,
    ui: &mut egui::Ui,
    id: &str,
    field: fn(&mut AppState) -> &mut T,
    check: fn(&AppState) -> Result<(), String>,
) -> bool {
    let current = field(&mut core.state).to_string();
    value_field(core, ui, id, current, 50.0, &mut |c, t| {
        let v: T = t
            .trim()
            .parse()
            .map_err(|_| format!("`{t}` is not a whole number"))?;
        *field(&mut c.state) = v;
        check(&c.state)
    })
}

/// A background job's start and cancel buttons, one enabled at a time (by `running`);
/// returns whether each was clicked.
pub(super) fn start_cancel(ui: &mut egui::Ui, running: bool, start: &str) -> (bool, bool) {
    let started = ui.add_enabled(!running, egui::Button::new(start)).clicked();
    let cancelled = ui
        .add_enabled(running, egui::Button::new("cancel"))
        .clicked();
    (started, cancelled)
}

/// A background job's progress bar while it runs (`done/total`, then `unit`) and its last
/// message.
pub(super) fn job_status(
    ui: &mut egui::Ui,
    progress: Option<(usize, usize)>,
    unit: &str,
    message: &str,
) {
    if let Some((done, total)) = progress {
        ui.add(
            egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                .text(format!("{done}/{total}{unit}")),
        );
    }
    if !message.is_empty() {
        ui.label(message);
    }
}
