//! The interactive visualizer (winit + egui + egui-wgpu): wires the simulation core and the
//! renderer together; neither knows of it.
//!
//! - [`state`]: the app's state as plain data (sliders ↔ parameters, layout, export paths,
//!   the remembered window state), tested without a window;
//! - [`live`]: the simulation thread and its latest-value snapshot slot;
//! - [`sweep_worker`]: background sweeps with progress and cancellation;
//! - [`priority`]: background threads run below the window's priority;
//! - [`scenes`]: the views as figure scenes built from a snapshot; [`export`]: CSV text;
//! - [`script`]: `gui --script` steps as typed commands, checked before the window opens;
//! - [`window`]: the winit application and the wgpu surface; the window's rooms beside it:
//!   `session` (the state the panels edit), `views` (offscreen views and their cache),
//!   `views_area`, `side_panel`, `sweep_panel`, `map_panel` (with [`map_worker`]),
//!   `file_panel`, `export_views`, `ui_bench`.

pub mod export;
mod export_views;
mod file_panel;
pub mod live;
mod map_panel;
pub mod map_worker;
mod presets;
pub mod priority;
pub mod scenes;
pub mod script;
mod session;
mod side_panel;
pub mod state;
mod state_files;
mod sweep_panel;
pub mod sweep_worker;
mod ui_bench;
mod views;
mod views_area;
pub mod window;

pub use window::{run, GuiOptions};
