//! gearscope: nonlinear dynamics of a 4-DOF lateral-torsional spur-gear pair.
//!
//! Layers, each knowing nothing of the ones after it:
//! - [`params`]: the parameter file (TOML), validation and overrides;
//! - [`model`]: the equations of motion (4-DOF and the paper's 2-DOF reference);
//! - [`solver`]: Newmark-β, RK4 and event-locating Dormand–Prince integrators;
//! - [`linear`]: the linear limit (modes, exact harmonic steady state);
//! - [`analysis`], [`sim`], [`sweep`]: steady windows, spectra, impact classes, sweeps;
//! - [`output`]: CSV/JSON writers (atomic files);
//! - [`render`]: the wgpu renderer (primitives, offscreen targets, egui text overlay), which
//!   knows nothing of the model;
//! - [`figures`]: the paper's figures: runs → scenes → PNG/CSV/JSON.

pub mod analysis;
pub mod app;
pub mod figures;
pub mod linear;
pub mod model;
pub mod newmark;
pub mod output;
pub mod params;
pub mod render;
pub mod sim;
pub mod solver;
pub mod sweep;
