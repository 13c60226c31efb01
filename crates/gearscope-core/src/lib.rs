//! gearscope-core: the numerical core of gearscope, a 4-DOF lateral-torsional spur-gear pair.
//!
//! Problem → solver → solution, in layers. A module uses only the layers above it in this
//! list, never one below it (`tests/module_order.rs` reads this list and the sources, and fails
//! on a use that points the wrong way):
//!
//! layers: mesh, geometry, params, files, model, kernel, solver, linear, analysis, landmarks, sim, lyapunov, sweep, map, live, output, periodic
//!
//! - [`mesh`]: the mesh stiffness k_m(ψ) over a mesh cycle and the transmission error's harmonics;
//! - [`geometry`]: spur-gear geometry: base radii, contact ratio, ISO 6336-1 mesh stiffness;
//! - [`params`]: the parameter file (TOML), the registry of every quantity a user can set, validation;
//! - [`files`]: how every output is written (atomic files, sets of files, the --force policy);
//! - [`model`]: the equations of motion (4-DOF and the paper's 2-DOF reference) and the scales
//!   a case takes from its parameters;
//! - [`kernel`]: the lockstep Newmark-β kernel (plain and tangent lanes) and the models in its layout;
//! - [`solver`]: Newmark-β runs, RK4 and event-locating Dormand–Prince integrators;
//! - [`linear`]: the linear limit (modes, exact harmonic steady state);
//! - [`analysis`], [`landmarks`]: steady windows, spectra, impact classes; peaks and jumps of a series;
//! - [`sim`]: one case, or many in lockstep, from rest to its steady window;
//! - [`lyapunov`]: Lyapunov exponents and the motion classifier;
//! - [`sweep`]: parameter sweeps;
//! - [`map`]: regime maps over two quantities, cell by cell (typed [`map::MapCell`]s);
//! - [`live`]: one case stepped without end, whose parameters change while it runs;
//! - [`output`]: every table's text: trajectories, sweep files, `map.csv` and its journals;
//! - [`periodic`]: periodic orbits by shooting, their Floquet multipliers, continuation of
//!   branches through folds and the bifurcations on them.
//!
//! No GPU, window or command-line crate is a dependency (`clap` only behind the `clap`
//! feature, for the binary's argument types).

pub mod analysis;
pub mod files;
pub mod geometry;
pub mod kernel;
pub mod landmarks;
pub mod linear;
pub mod live;
pub mod lyapunov;
pub mod map;
pub mod mesh;
pub mod model;
pub mod output;
pub mod params;
pub mod periodic;
pub mod sim;
pub mod solver;
pub mod sweep;
