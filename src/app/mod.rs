//! The interactive visualizer (winit + egui + egui-wgpu): wires the simulation core and the
//! renderer together; neither knows of it.
//!
//! - [`state`]: the app's state as plain data (sliders ↔ parameters, layout, export paths,
//!   the remembered window state), tested without a window;
//! - [`live`]: the simulation thread and its latest-value snapshot slot;
//! - [`background`]: a background job (thread, pool, cancel, progress), which
//!   [`sweep_worker`] (sweeps) and [`map_worker`] (regime maps) are;
//! - [`priority`]: background threads run below the window's priority;
//! - [`scenes`]: the views as figure scenes built from a snapshot (a reduced model's in its
//!   own units, `scenes_reduced`); [`export`]: CSV text;
//! - [`script`]: `gui --script` steps as typed commands, checked before the window opens;
//! - [`window`]: the winit application; below it, one way down: `gfx` (the surface, adapter
//!   and egui), `views` (redraws of the views within the frame's budget), `export_views`,
//!   `ui_bench`, the panels (`side_panel`, `views_area`, `sweep_panel`, `map_panel`,
//!   `file_panel`, with `widgets` they share), and under them all `session` (the state the
//!   panels edit, one struct a concern), which knows no panel.

pub mod background;
pub mod export;
mod export_views;
mod file_panel;
mod gfx;
pub mod live;
mod map_panel;
pub mod map_worker;
mod presets;
pub mod priority;
pub mod scenes;
mod scenes_reduced;
pub mod script;
mod session;
mod side_panel;
mod sliders;
pub mod state;
mod state_files;
mod state_kinds;
mod sweep_panel;
pub mod sweep_worker;
mod ui_bench;
mod views;
mod views_area;
mod widgets;
pub mod window;

pub use window::{run, GuiOptions};
