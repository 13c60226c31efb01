//! Widgets the panels share: a typed value field that keeps its text while it is edited and
//! shows its error below (both kept in the session's fields), and a number field on one of
//! the state's validating setters.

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
