//! gearscope-core: the numerical core of gearscope, a 4-DOF lateral-torsional spur-gear pair.
//!
//! Problem → solver → solution, in layers that each know nothing of the ones after them:
//! - [`params`]: the parameter file (TOML), validation and overrides;
//! - [`model`]: the equations of motion (4-DOF and the paper's 2-DOF reference);
//! - [`newmark`]: the lockstep Newmark-β kernel that sweeps run on;
//! - [`solver`]: Newmark-β, RK4 and event-locating Dormand–Prince integrators;
//! - [`linear`]: the linear limit (modes, exact harmonic steady state);
//! - [`analysis`], [`sim`], [`sweep`]: steady windows, spectra, impact classes, sweeps;
//! - [`live`]: one case stepped without end, whose parameters change while it runs;
//! - [`files`]: how every output is written (atomic files, sets of files, the --force policy);
//! - [`output`]: the trajectory and sweep writers.
//!
//! No GPU, window or command-line crate is a dependency (`clap` only behind the `clap`
//! feature, for the binary's argument types).

pub mod analysis;
pub mod files;
pub mod landmarks;
pub mod linear;
pub mod live;
pub mod lyapunov;
pub mod map;
pub mod model;
pub mod newmark;
pub mod output;
pub mod params;
pub mod sim;
pub mod solver;
pub mod sweep;
