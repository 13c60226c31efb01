//! gearscope: the command line and the interactive window, wiring the numerical core
//! ([`gearscope_core`]) and the renderer ([`gearscope_render`]) together.
//!
//! - [`figures`]: the paper's figures: runs → scenes → PNG/CSV/JSON;
//! - [`reproduce`]: the paper's statements beside gearscope's findings (docs/REPRODUCTION.md);
//! - [`app`]: the window (winit + egui), its simulation and sweep threads.
//!
//! The layers below are separate crates, so the compiler keeps them apart: the core knows no
//! GPU or window, the renderer knows no model.

pub mod app;
pub mod figures;
pub mod reproduce;
