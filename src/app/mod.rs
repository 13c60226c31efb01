//! The interactive visualizer (winit + egui + egui-wgpu): wires the simulation core and the
//! renderer together; neither knows of it.
//!
//! - [`state`]: the app's state as plain data (sliders ↔ parameters, layout, export paths,
//!   the remembered window state), tested without a window;
//! - [`live`]: the simulation thread and its latest-value snapshot slot;
//! - [`sweep_worker`]: background sweeps with progress and cancellation;
//! - [`priority`]: background threads run below the window's priority;
//! - [`scenes`]: the views as figure scenes built from a snapshot; [`export`]: CSV text;
//! - [`window`]: the winit application, the wgpu surface and the egui panels.

pub mod export;
pub mod live;
pub mod priority;
pub mod scenes;
pub mod state;
pub mod sweep_worker;
pub mod window;

pub use window::{run, GuiOptions};
