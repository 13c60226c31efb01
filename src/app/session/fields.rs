//! The typed value fields as the window holds them (see `widgets.rs`).

use std::collections::HashMap;

#[derive(Default)]
pub(crate) struct FieldState {
    /// Typed text of the value fields (kept while a field is being edited), by field id.
    pub(crate) edits: HashMap<String, String>,
    /// The last error of each field, shown below it.
    pub(crate) errors: HashMap<String, String>,
}
