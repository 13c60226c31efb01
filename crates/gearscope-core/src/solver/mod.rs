//! Time integrators: problem (a [`GearDynamics`] model) → solver (its own reusable state) →
//! solution (samples handed to an observer).
//!
//! - [`Newmark`]: average-acceleration Newmark-β (γ = ½, β = ¼), the paper's method, with a
//!   simplified Newton iteration (Jacobian of the ρ = 0 model, frozen per contact state).
//! - [`Rk4`]: classic fixed-step Runge–Kutta.
//! - [`Dopri5`]: adaptive Dormand–Prince 5(4) with dense output. It integrates one smooth branch
//!   of the backlash function at a time, locates the crossings δ = ±b as events, lands a step
//!   exactly on each and restarts on the new branch: the project's accuracy reference.

use crate::kernel::{
    evaluate_exact, LaneContinuation, ModelLanes, NewmarkLanes, NewmarkModel, StateLanes,
    StepReport,
};
use crate::model::{Contact, Evaluation, GearDynamics};
use serde::{Deserialize, Serialize};

mod dopri5;
mod grid;
mod lanes;
mod newmark;
mod rk4;

pub use dopri5::Dopri5;
pub use grid::GridStepper;
pub(crate) use lanes::{lane_event, put_lane, RunClocks};
pub use newmark::{
    run_newmark_batch, run_newmark_queue, Newmark, NewmarkJob, RunOn, BATCH_LANES,
    SPARSE_CHECK_FACTOR,
};
pub use rk4::Rk4;

/// Physical state at time t: positions q and velocities v (layout of [`crate::model`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct State {
    pub t: f64,
    pub q: [f64; 4],
    pub v: [f64; 4],
}

impl State {
    pub fn rest() -> State {
        State::default()
    }
}

/// One output sample.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub t: f64,
    pub q: [f64; 4],
    pub v: [f64; 4],
    pub delta: f64,
    pub delta_dot: f64,
    pub mesh_force: f64,
}

impl Sample {
    pub fn from_eval(t: f64, q: [f64; 4], v: [f64; 4], e: &Evaluation) -> Sample {
        Sample {
            t,
            q,
            v,
            delta: e.delta,
            delta_dot: e.delta_dot,
            mesh_force: e.mesh_force,
        }
    }

    /// A sample of the mesh gap alone: δ and its rate at `t`, the coordinates, velocities
    /// and mesh force zero (all that the contact analysis reads).
    pub fn of_delta(t: f64, delta: f64, delta_dot: f64) -> Sample {
        Sample {
            t,
            q: [0.0; 4],
            v: [0.0; 4],
            delta,
            delta_dot,
            mesh_force: 0.0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Newmark-β average acceleration with Newton iterations (the paper's method).
    Newmark,
    /// Classic 4th-order Runge–Kutta, fixed step.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with event location at δ = ±b.
    Adaptive,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Method::Newmark => "newmark",
            Method::Rk4 => "rk4",
            Method::Adaptive => "adaptive",
        })
    }
}

impl Method {
    /// Every method, in the order menus list them.
    pub const ALL: [Method; 3] = [Method::Newmark, Method::Rk4, Method::Adaptive];

    /// The method of a name as the command line writes it (`newmark`, `rk4`, `adaptive`;
    /// case-insensitive).
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.to_string().eq_ignore_ascii_case(name.trim()))
    }
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
pub enum Divergence {
    #[error("diverged at t = {t:e} s: the state is no longer finite")]
    NonFinite { t: f64 },
    #[error("diverged at t = {t:e} s: delta = {delta:e} m is beyond ±{bound:e} m")]
    DeflectionBound { t: f64, delta: f64, bound: f64 },
    #[error("adaptive step size underflow at t = {t:e} s (h = {h:e} s)")]
    StepUnderflow { t: f64, h: f64 },
}

impl Divergence {
    /// When the run stopped [s].
    pub fn t(&self) -> f64 {
        match *self {
            Divergence::NonFinite { t }
            | Divergence::DeflectionBound { t, .. }
            | Divergence::StepUnderflow { t, .. } => t,
        }
    }
}

/// Counters of one run.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct RunStats {
    /// Accepted steps.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Rejected adaptive steps.
    pub rejected: u64,
    /// Contact-boundary events located (adaptive only).
    pub events: u64,
    /// Newton iterations (Newmark only) and steps whose iteration hit the cap.
    pub newton_iterations: u64,
    pub newton_unconverged: u64,
}

#[inline(always)]
pub(crate) fn check(t: f64, s: &Sample, bound: f64) -> Result<(), Divergence> {
    // The mesh force too: a state can be finite while its force overflows (a huge mesh
    // error or angle), and a sample with an infinite force is no result.
    let finite = s.q.iter().chain(s.v.iter()).all(|x| x.is_finite())
        && s.delta.is_finite()
        && s.mesh_force.is_finite();
    if !finite {
        return Err(Divergence::NonFinite { t });
    }
    if s.delta.abs() > bound {
        return Err(Divergence::DeflectionBound {
            t,
            delta: s.delta,
            bound,
        });
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// One interface for all three methods.

/// Settings of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IntegratorSettings {
    pub method: Method,
    /// Fixed step [s] (Newmark, RK4).
    pub dt: f64,
    /// Relative tolerance (adaptive).
    pub rtol: f64,
}

/// Integrates `model` from `state` to `t_end`. Fixed-step methods hand every
/// `sample_every`-th step to `observe`; the adaptive method samples its dense output on the grid
/// t = state.t + k · dt · sample_every. Returns the counters, or how the run diverged.
pub fn integrate<M: NewmarkModel + ?Sized>(
    model: &M,
    settings: &IntegratorSettings,
    state: &mut State,
    t_end: f64,
    sample_every: u64,
    observe: &mut dyn FnMut(&Sample),
) -> Result<RunStats, Divergence> {
    let mut stats = RunStats::default();
    integrate_counted(
        model,
        settings,
        state,
        t_end,
        sample_every,
        &mut stats,
        observe,
    )?;
    Ok(stats)
}

/// [`integrate`], with the counters in `stats` whether the run ends or diverges (a diverged
/// run's summary counts the steps that ran).
pub fn integrate_counted<M: NewmarkModel + ?Sized>(
    model: &M,
    settings: &IntegratorSettings,
    state: &mut State,
    t_end: f64,
    sample_every: u64,
    stats: &mut RunStats,
    observe: &mut dyn FnMut(&Sample),
) -> Result<(), Divergence> {
    let scales = *model.scales();
    let bound = scales.divergence_bound_m;
    let sample_every = sample_every.max(1);
    let dt = settings.dt;
    let n_steps = ((t_end - state.t) / dt).round().max(0.0) as u64;
    let t0 = state.t;
    match settings.method {
        Method::Newmark => {
            let mut jobs = [NewmarkJob {
                initial: *state,
                steps: n_steps,
                sample_every,
                observe_from: 0,
                bound,
                observe,
                final_state: *state,
                stats: RunStats::default(),
                on_end: &|| {},
                continuation: None,
            }];
            let mut out =
                run_newmark_queue::<1>(&[model.kernel_constants()], &[dt], &mut jobs, |n, m, s| {
                    n.step(m, s)
                });
            *state = jobs[0].final_state;
            *stats = jobs[0].stats;
            return out.pop().unwrap_or(Ok(*stats)).map(|_| ());
        }
        Method::Rk4 => {
            let first = model.evaluate_at(state.t, &state.q, &state.v, None);
            observe(&Sample::from_eval(state.t, state.q, state.v, &first));
            let mut rk4 = Rk4 { dt };
            for k in 1..=n_steps {
                let e = rk4.step(model, state, stats);
                // Exact time grid (no accumulated round-off in t).
                state.t = t0 + k as f64 * dt;
                let smp = Sample::from_eval(state.t, state.q, state.v, &e);
                check(state.t, &smp, bound)?;
                if k % sample_every == 0 {
                    observe(&smp);
                }
            }
        }
        Method::Adaptive => {
            let mut solver = Dopri5::new(
                settings.rtol,
                scales.length_m,
                scales.rb_m,
                scales.mesh_mode_rad_s,
                dt * sample_every as f64,
            );
            let ds = dt * sample_every as f64;
            let mut times = (0..=n_steps / sample_every).map(move |k| t0 + k as f64 * ds);
            let t_final = t0 + n_steps as f64 * dt;
            solver.integrate(model, state, t_final, &mut times, bound, stats, observe)?;
        }
    }
    Ok(())
}
