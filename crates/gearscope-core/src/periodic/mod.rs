//! Periodic solutions and their stability: Newton shooting on the Newmark map of k forcing
//! periods, Floquet multipliers from its derivative (the monodromy matrix), and
//! pseudo-arclength continuation of frequency-response curves through folds, with the
//! bifurcations on the way located.
//!
//! Design:
//! - The forcing period is known (k common periods Tc, after which mesh and both shafts are in
//!   phase again), so a periodic orbit is a fixed point of the map P: x(0) ↦ x(kTc) and needs no
//!   phase condition. The map is the very Newmark kernel every run uses, with the step count
//!   of a sweep at that speed; its derivative is the tangent Newmark map of
//!   [`crate::lyapunov::GearTangent`] (the derivative of the discrete step, so Newton
//!   converges quadratically on the map the simulator actually iterates).
//! - Unknowns are the scaled coordinates of the Lyapunov code (lengths over the model's length
//!   scale, angles as arcs on the base circles, velocities also over the mesh-mode frequency):
//!   one norm for residuals and steps of every model.
//! - Multiple shooting ([`flow::segment_bounds`]) splits the period into m segments chosen
//!   from the growth of one period (≤ 10³ a segment), so strongly unstable orbits — the
//!   period-1 orbit inside a chaotic band grows e^100 a period — stay well conditioned.
//!   Multipliers are the eigenvalues of the product of the segments' Jacobians.
//! - With mesh damping in the gap (the default) the mesh force is continuous at δ = ±b, only
//!   its slope jumps: the saltation matrix at a contact change is the identity and the
//!   step-by-step derivative is the monodromy (to the step's O(dt) in where the switch falls).
//!   Without it the force jumps at ±b; that case is refused (it needs event-located steps and
//!   saltation matrices, not built yet).
//! - Self-checks on every orbit: the Newton residual, and Liouville's formula
//!   ln det M = ∫ tr(∂f/∂q̇) dt (the same steps' trapezoidal sum), in [`Orbit::liouville`].

pub mod basins;
pub mod continuation;
pub mod dense;
pub mod flow;
pub mod run;
pub mod shooting;

pub use continuation::{
    continue_branch, Branch, BranchPoint, BranchSpec, BranchStop, SpecialKind, SpecialPoint,
};
pub use flow::{ContactEvent, ContactEventKind, Coordinates};
pub use run::{branch, forcing_period_s, orbit, Guess, OrbitSettings};
pub use shooting::{find_orbit, Liouville, Orbit, OrbitProblem, ShootingSettings};

/// Why no orbit (or branch) came out.
#[derive(Debug, thiserror::Error)]
pub enum PeriodicError {
    #[error(
        "Newton shooting did not converge: residual {residual:.3e} (scaled units, tolerance \
         {tolerance:.1e}) after {iterations} iterations, last step {last_step:.3e}; try a \
         better guess (`--guess simulate` with more transient periods), `--periods 2` (the \
         motion may not repeat after one period), or more segments (`--segments`)"
    )]
    NoConvergence {
        residual: f64,
        tolerance: f64,
        iterations: usize,
        last_step: f64,
    },
    #[error("the trajectory diverged at t = {t_s:e} s while shooting")]
    Diverged { t_s: f64 },
    #[error("{0}")]
    Unsupported(String),
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: String,
        value: String,
        allowed: String,
    },
    #[error(transparent)]
    Linear(#[from] dense::DenseError),
    #[error(transparent)]
    Params(#[from] crate::params::ParamError),
}

/// The message of the refused discontinuous field.
pub const DISCONTINUOUS_FIELD: &str = "`options.mesh_damping_in_backlash = false` makes the \
     mesh force jump at δ = ±b: its periodic orbits need saltation matrices at each contact \
     change, which gearscope does not apply yet (keep the default `true`, where the force is \
     continuous and the saltation matrix is the identity)";
