//! Time integrators: problem (a [`GearDynamics`] model) → solver (its own reusable state) →
//! solution (samples handed to an observer).
//!
//! - [`Newmark`]: average-acceleration Newmark-β (γ = ½, β = ¼), the paper's method, with a
//!   simplified Newton iteration (Jacobian of the ρ = 0 model, frozen per contact state).
//! - [`Rk4`]: classic fixed-step Runge–Kutta.
//! - [`Dopri5`]: adaptive Dormand–Prince 5(4) with dense output. It integrates one smooth branch
//!   of the backlash function at a time, locates the crossings δ = ±b as events, lands a step
//!   exactly on each and restarts on the new branch: the project's accuracy reference.

use crate::model::{Contact, Evaluation, GearDynamics};
use crate::newmark::{
    evaluate_exact, ModelLanes, NewmarkLanes, NewmarkModel, StateLanes, StepReport,
};
use serde::{Deserialize, Serialize};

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
    #[error("diverged at t = {t:e} s: |delta| = {delta:e} m exceeds the bound {bound:e} m")]
    DeflectionBound { t: f64, delta: f64, bound: f64 },
    #[error("adaptive step size underflow at t = {t:e} s (h = {h:e} s)")]
    StepUnderflow { t: f64, h: f64 },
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

/// Bound on |δ| beyond which a run counts as diverged: far outside any physical tooth
/// deflection (1000× the backlash plus error plus static deflection, and at least 1 cm).
pub fn divergence_bound(p: &crate::params::Params) -> f64 {
    let static_deflection = (p.load.tdm / p.gear.rb1).abs() / p.mesh.km;
    (1000.0 * (p.mesh.b + p.mesh.er + p.mesh.e0.abs() + static_deflection)).max(1e-2)
}

#[inline(always)]
fn check(t: f64, s: &Sample, bound: f64) -> Result<(), Divergence> {
    let finite = s.q.iter().chain(s.v.iter()).all(|x| x.is_finite()) && s.delta.is_finite();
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
// Newmark-β (the kernel is in crate::newmark).

/// One lane's run in a lockstep Newmark batch.
pub struct NewmarkJob<'a> {
    pub initial: State,
    /// Steps to take (the lane idles, reset to rest, once they are done).
    pub steps: u64,
    /// Hand every `sample_every`-th step (and the initial state) to `observe`.
    pub sample_every: u64,
    pub bound: f64,
    pub observe: &'a mut dyn FnMut(&Sample),
    /// Set by the run: the state after the last step (or where the lane diverged).
    pub final_state: State,
    /// Called once when the job ends (finished or diverged), e.g. to advance a progress bar.
    pub on_end: &'a (dyn Fn() + Sync),
}

/// Runs any number of Newmark cases through L lockstep lanes: each lane takes the next case as
/// soon as its current one ends, so lanes never idle while cases are left. Case c's result
/// equals a single run of it bit for bit (lane-local arithmetic and re-synchronisation clock).
pub fn run_newmark_queue<const L: usize>(
    cases: &[ModelLanes<1>],
    dt: &[f64],
    jobs: &mut [NewmarkJob<'_>],
    step: fn(&mut NewmarkLanes<L>, &ModelLanes<L>, &mut StateLanes<L>) -> StepReport<L>,
) -> Vec<Result<RunStats, Divergence>> {
    let n = jobs.len();
    assert!(
        n > 0 && cases.len() == n && dt.len() == n,
        "one model and one step per job"
    );
    let mut results: Vec<Option<Result<RunStats, Divergence>>> = (0..n).map(|_| None).collect();
    // Lane l starts with job l; spare lanes idle on a copy of job 0.
    let mut lane_job: [Option<usize>; L] = std::array::from_fn(|l| (l < n).then_some(l));
    let pick = |l: usize| lane_job[l].unwrap_or(0);
    let lane_models: Vec<ModelLanes<1>> = (0..L).map(|l| cases[pick(l)]).collect();
    let mut models = ModelLanes::<L>::gather(&lane_models);
    let lane_dt: [f64; L] = std::array::from_fn(|l| dt[pick(l)]);
    let mut state = StateLanes {
        t: std::array::from_fn(|l| jobs[pick(l)].initial.t),
        q: std::array::from_fn(|i| {
            std::array::from_fn(|l| {
                if lane_job[l].is_some() {
                    jobs[pick(l)].initial.q[i]
                } else {
                    0.0
                }
            })
        }),
        v: std::array::from_fn(|i| {
            std::array::from_fn(|l| {
                if lane_job[l].is_some() {
                    jobs[pick(l)].initial.v[i]
                } else {
                    0.0
                }
            })
        }),
    };
    let mut solver = NewmarkLanes::new(&models, lane_dt, &state);
    let mut next_job = L.min(n);
    // Per-lane bookkeeping kept in flat arrays so the per-step pass is a few vector operations;
    // lanes are visited one by one only when one of them reaches a sample or its end.
    let mut t0 = [0.0f64; L];
    let mut k_f = [0.0f64; L];
    // Step counters as f64 (exact below 2^53) so the per-step pass is plain vector arithmetic.
    let mut until_sample = [f64::INFINITY; L];
    let mut remaining = [f64::INFINITY; L];
    let mut iterations = [0.0f64; L];
    let mut unconverged = [0.0f64; L];

    // Hands a lane's initial sample to its job; true if the job is already complete (0 steps).
    let start = |l: usize,
                 job: &mut NewmarkJob<'_>,
                 models: &ModelLanes<L>,
                 state: &StateLanes<L>|
     -> bool {
        let first = evaluate_exact(models, state);
        job.final_state = job.initial;
        (job.observe)(&Sample {
            t: job.initial.t,
            q: job.initial.q,
            v: job.initial.v,
            delta: first.delta[l],
            delta_dot: first.delta_dot[l],
            mesh_force: first.mesh_force[l],
        });
        job.steps == 0
    };
    let mut pending_finish = [false; L];
    for l in 0..L {
        if let Some(j) = lane_job[l] {
            t0[l] = jobs[j].initial.t;
            until_sample[l] = jobs[j].sample_every.max(1) as f64;
            remaining[l] = jobs[j].steps as f64;
            pending_finish[l] = start(l, &mut jobs[j], &models, &state);
        }
    }
    let stats_of = |k: f64, it: f64, un: f64| RunStats {
        steps: k as u64,
        evaluations: it as u64,
        newton_iterations: it as u64,
        newton_unconverged: un as u64,
        ..RunStats::default()
    };
    loop {
        // Retire finished lanes and load the next cases.
        for l in 0..L {
            while pending_finish[l] {
                pending_finish[l] = false;
                if let Some(j) = lane_job[l] {
                    if results[j].is_none() {
                        // A job of zero steps ends at its start.
                        results[j] = Some(Ok(stats_of(k_f[l], iterations[l], unconverged[l])));
                        (jobs[j].on_end)();
                    }
                }
                (k_f[l], iterations[l], unconverged[l]) = (0.0, 0.0, 0.0);
                if next_job < n {
                    let j = next_job;
                    next_job += 1;
                    lane_job[l] = Some(j);
                    models.set_lane(l, &cases[j]);
                    state.t[l] = jobs[j].initial.t;
                    for i in 0..4 {
                        state.q[i][l] = jobs[j].initial.q[i];
                        state.v[i][l] = jobs[j].initial.v[i];
                    }
                    solver.load_lane(&models, l, dt[j], &state);
                    t0[l] = jobs[j].initial.t;
                    until_sample[l] = jobs[j].sample_every.max(1) as f64;
                    remaining[l] = jobs[j].steps as f64;
                    pending_finish[l] = start(l, &mut jobs[j], &models, &state);
                } else {
                    // Idle from rest: finite and cheap for the Newton iteration.
                    lane_job[l] = None;
                    (until_sample[l], remaining[l]) = (f64::INFINITY, f64::INFINITY);
                    for i in 0..4 {
                        state.q[i][l] = 0.0;
                        state.v[i][l] = 0.0;
                    }
                    let mut which = [false; L];
                    which[l] = true;
                    solver.restart(&models, &state, &which);
                }
            }
        }
        if lane_job.iter().all(|j| j.is_none()) {
            break;
        }
        let rep = step(&mut solver, &models, &mut state);
        let mut any_event = false;
        for l in 0..L {
            k_f[l] += 1.0;
            // Exact time grid (no accumulated round-off in t).
            state.t[l] = t0[l] + k_f[l] * solver.dt[l];
            iterations[l] += rep.iterations[l] as f64;
            unconverged[l] += rep.unconverged[l] as u8 as f64;
            until_sample[l] -= 1.0;
            remaining[l] -= 1.0;
            any_event |= (until_sample[l] == 0.0) | (remaining[l] == 0.0);
        }
        if !any_event {
            continue;
        }
        for l in 0..L {
            let Some(j) = lane_job[l] else { continue };
            let sampled = until_sample[l] == 0.0;
            let last = remaining[l] == 0.0;
            if !(sampled || last) {
                continue;
            }
            let job = &mut jobs[j];
            if sampled {
                until_sample[l] = job.sample_every.max(1) as f64;
            }
            // Divergence is checked where the run is observed: nothing non-finite or out of
            // bounds is ever handed on (a blown-up state stays blown up until the next sample).
            let smp = Sample {
                t: state.t[l],
                q: std::array::from_fn(|i| state.q[i][l]),
                v: std::array::from_fn(|i| state.v[i][l]),
                delta: rep.delta[l],
                delta_dot: rep.delta_dot[l],
                mesh_force: rep.mesh_force[l],
            };
            let diverged = check(smp.t, &smp, job.bound);
            if diverged.is_ok() && sampled {
                (job.observe)(&smp);
            }
            if diverged.is_err() || last {
                job.final_state = State {
                    t: smp.t,
                    q: smp.q,
                    v: smp.v,
                };
                let st = stats_of(k_f[l], iterations[l], unconverged[l]);
                results[j] = Some(diverged.map(|_| st));
                (job.on_end)();
                pending_finish[l] = true;
            }
        }
    }
    results
        .into_iter()
        .map(|r| r.unwrap_or(Ok(RunStats::default())))
        .collect()
}

/// Lockstep batches of [`BATCH_LANES`] cases, compiled for the widest vector unit present.
pub const BATCH_LANES: usize = 8;

pub fn run_newmark_batch(
    cases: &[ModelLanes<1>],
    dt: &[f64],
    jobs: &mut [NewmarkJob<'_>],
) -> Vec<Result<RunStats, Divergence>> {
    run_newmark_queue::<BATCH_LANES>(cases, dt, jobs, step_batch())
}

type BatchStep = fn(
    &mut NewmarkLanes<BATCH_LANES>,
    &ModelLanes<BATCH_LANES>,
    &mut StateLanes<BATCH_LANES>,
) -> StepReport<BATCH_LANES>;

/// The batch step compiled for the widest vector unit of this CPU (results are identical on
/// every path: IEEE arithmetic lane by lane, no contraction).
fn step_batch() -> BatchStep {
    #[cfg(target_arch = "x86_64")]
    {
        if std::env::var_os("GEARSCOPE_NO_AVX512").is_none()
            && std::arch::is_x86_feature_detected!("avx512f")
        {
            return |n, m, s| {
                // SAFETY: the CPU supports AVX-512F (checked when this step was chosen).
                unsafe { step_avx512(n, m, s) }
            };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return |n, m, s| {
                // SAFETY: the CPU supports AVX2 (checked when this step was chosen).
                unsafe { step_avx2(n, m, s) }
            };
        }
    }
    |n, m, s| n.step(m, s)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn step_avx512(
    n: &mut NewmarkLanes<BATCH_LANES>,
    m: &ModelLanes<BATCH_LANES>,
    s: &mut StateLanes<BATCH_LANES>,
) -> StepReport<BATCH_LANES> {
    n.step(m, s)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn step_avx2(
    n: &mut NewmarkLanes<BATCH_LANES>,
    m: &ModelLanes<BATCH_LANES>,
    s: &mut StateLanes<BATCH_LANES>,
) -> StepReport<BATCH_LANES> {
    n.step(m, s)
}

/// Newmark-β for one case, stepped by the caller (e.g. a live simulation thread).
#[derive(Debug, Clone)]
pub struct Newmark {
    pub dt: f64,
    model: ModelLanes<1>,
    lanes: NewmarkLanes<1>,
    state: StateLanes<1>,
    /// Time origin and steps taken: t = t0 + k·dt exactly, as in [`run_newmark_queue`], so
    /// that stepping one case by hand gives the batch's numbers bit for bit.
    t0: f64,
    k: f64,
}

impl Newmark {
    pub fn new<M: NewmarkModel + ?Sized>(model: &M, dt: f64, s: &State) -> Newmark {
        let m = model.kernel_constants();
        let state = StateLanes {
            t: [s.t],
            q: s.q.map(|x| [x]),
            v: s.v.map(|x| [x]),
        };
        Newmark {
            dt,
            lanes: NewmarkLanes::new(&m, [dt], &state),
            model: m,
            state,
            t0: s.t,
            k: 0.0,
        }
    }

    /// One step; returns the new state and its sample.
    pub fn step(&mut self, stats: &mut RunStats) -> Sample {
        let rep = self.lanes.step(&self.model, &mut self.state);
        self.k += 1.0;
        self.state.t[0] = self.t0 + self.k * self.lanes.dt[0];
        stats.steps += 1;
        stats.evaluations += rep.iterations[0] as u64;
        stats.newton_iterations += rep.iterations[0] as u64;
        stats.newton_unconverged += rep.unconverged[0] as u64;
        Sample {
            t: self.state.t[0],
            q: self.state.q.map(|x| x[0]),
            v: self.state.v.map(|x| x[0]),
            delta: rep.delta[0],
            delta_dot: rep.delta_dot[0],
            mesh_force: rep.mesh_force[0],
        }
    }

    pub fn state(&self) -> State {
        State {
            t: self.state.t[0],
            q: self.state.q.map(|x| x[0]),
            v: self.state.v.map(|x| x[0]),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// RK4.

/// Classic fourth-order Runge–Kutta with a fixed step.
#[derive(Debug, Clone)]
pub struct Rk4 {
    pub dt: f64,
}

impl Rk4 {
    pub fn step<M: GearDynamics + ?Sized>(
        &mut self,
        model: &M,
        s: &mut State,
        stats: &mut RunStats,
    ) -> Evaluation {
        let h = self.dt;
        let add = |x: &[f64; 4], k: &[f64; 4], f: f64| {
            [
                x[0] + f * k[0],
                x[1] + f * k[1],
                x[2] + f * k[2],
                x[3] + f * k[3],
            ]
        };
        let k1 = model.evaluate_at(s.t, &s.q, &s.v, None).accel;
        let k1q = s.v;
        let q2 = add(&s.q, &k1q, 0.5 * h);
        let v2 = add(&s.v, &k1, 0.5 * h);
        let k2 = model.evaluate_at(s.t + 0.5 * h, &q2, &v2, None).accel;
        let q3 = add(&s.q, &v2, 0.5 * h);
        let v3 = add(&s.v, &k2, 0.5 * h);
        let k3 = model.evaluate_at(s.t + 0.5 * h, &q3, &v3, None).accel;
        let q4 = add(&s.q, &v3, h);
        let v4 = add(&s.v, &k3, h);
        let k4 = model.evaluate_at(s.t + h, &q4, &v4, None).accel;
        for i in 0..4 {
            s.q[i] += h / 6.0 * (k1q[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            s.v[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        s.t += h;
        stats.steps += 1;
        stats.evaluations += 5;
        model.evaluate_at(s.t, &s.q, &s.v, None)
    }
}

// ---------------------------------------------------------------------------------------------
// Dormand–Prince 5(4) with events.

type Vec8 = [f64; 8];

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

#[inline(always)]
fn combo(y: &Vec8, h: f64, terms: &[(f64, &Vec8)]) -> Vec8 {
    let mut out = *y;
    for (c, k) in terms {
        for i in 0..8 {
            out[i] += h * c * k[i];
        }
    }
    out
}

#[inline(always)]
fn split(y: &Vec8) -> ([f64; 4], [f64; 4]) {
    ([y[0], y[1], y[2], y[3]], [y[4], y[5], y[6], y[7]])
}

/// Dense-output polynomial of one accepted step (Hairer's CONTD5).
#[derive(Debug, Clone)]
struct Dense {
    t0: f64,
    h: f64,
    r: [Vec8; 5],
}

impl Dense {
    fn eval(&self, t: f64) -> Vec8 {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let mut y = [0.0; 8];
        for i in 0..8 {
            y[i] = self.r[0][i]
                + th * (self.r[1][i]
                    + th1 * (self.r[2][i] + th * (self.r[3][i] + th1 * self.r[4][i])));
        }
        y
    }
}

/// Adaptive Dormand–Prince 5(4) on one smooth branch of the backlash function at a time.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    pub rtol: f64,
    /// Absolute tolerance per state component (q then v).
    pub atol: Vec8,
    pub h_max: f64,
    h: f64,
    branch: Option<Contact>,
}

impl Dopri5 {
    /// `length_scale` [m] sets the absolute tolerances: rtol × L for y, rtol × L/rb for θ, and
    /// the same times the mesh-mode frequency `omega_scale` [rad/s] for velocities.
    pub fn new(rtol: f64, length_scale: f64, rb: [f64; 2], omega_scale: f64, h_max: f64) -> Dopri5 {
        let l = [
            length_scale,
            length_scale / rb[0],
            length_scale,
            length_scale / rb[1],
        ];
        let mut atol = [0.0; 8];
        for i in 0..4 {
            atol[i] = rtol * l[i];
            atol[i + 4] = rtol * l[i] * omega_scale;
        }
        Dopri5 {
            rtol,
            atol,
            h_max,
            h: 0.0,
            branch: None,
        }
    }

    fn rhs<M: GearDynamics + ?Sized>(model: &M, t: f64, y: &Vec8, branch: Contact) -> Vec8 {
        let (q, v) = split(y);
        let a = model.evaluate_at(t, &q, &v, Some(branch)).accel;
        [v[0], v[1], v[2], v[3], a[0], a[1], a[2], a[3]]
    }

    /// Whether δ crossed a boundary that ends `branch` between two instants (inside at the
    /// first, outside at the second). Starting a hair outside after an event is not a crossing.
    fn crossed(branch: Contact, delta_a: f64, delta_b: f64, b: f64) -> bool {
        if b == 0.0 {
            // One smooth branch f(δ) = δ: the linear limit has no events.
            return false;
        }
        match branch {
            Contact::Drive => delta_a >= b && delta_b < b,
            Contact::Back => delta_a <= -b && delta_b > -b,
            Contact::Separated => (delta_a <= b && delta_b > b) || (delta_a >= -b && delta_b < -b),
        }
    }

    /// Integrates from `s` to `t_end`, handing the dense output at every multiple of
    /// `sample_dt` (from `t_sample0`) to `observe`.
    pub fn integrate<M: GearDynamics + ?Sized>(
        &mut self,
        model: &M,
        s: &mut State,
        t_end: f64,
        sample_times: &mut dyn Iterator<Item = f64>,
        bound: f64,
        stats: &mut RunStats,
        observe: &mut dyn FnMut(&Sample),
    ) -> Result<(), Divergence> {
        let b = model.backlash();
        let mut y: Vec8 = [
            s.q[0], s.q[1], s.q[2], s.q[3], s.v[0], s.v[1], s.v[2], s.v[3],
        ];
        let mut t = s.t;
        let mut branch = self.branch.take().unwrap_or_else(|| {
            if b == 0.0 {
                Contact::Drive
            } else {
                Contact::of(model.delta_at(t, &s.q), b)
            }
        });
        let mut next_sample = sample_times.next();
        // A sample at the very start.
        while let Some(ts) = next_sample {
            if ts > t {
                break;
            }
            if ts == t {
                let (q, v) = split(&y);
                let e = model.evaluate_at(t, &q, &v, None);
                observe(&Sample::from_eval(t, q, v, &e));
            }
            next_sample = sample_times.next();
        }
        if t >= t_end {
            // Nothing to integrate (an empty chunk): keep the branch and the step size.
            self.branch = Some(branch);
            return Ok(());
        }
        if self.h <= 0.0 {
            // Initial step from the fastest time scale.
            self.h = (1e-3 / self.atol[4] * self.atol[0])
                .min(self.h_max)
                .min((t_end - t).max(1e-12));
        }
        let mut k1 = Self::rhs(model, t, &y, branch);
        stats.evaluations += 1;
        let span = t_end - t;
        while t < t_end {
            let h_proposed = self.h.min(self.h_max);
            let mut h = h_proposed.min(t_end - t);
            // A leftover too small to be a step of its own joins this one. Relative to t as
            // well as to the span: a short chunk late in a long run (the live simulation)
            // would otherwise leave a sliver below the underflow limit.
            let sliver = (1e-12 * span).max(4e-14 * t.abs());
            if t + h > t_end - sliver {
                h = t_end - t;
            }
            // The last piece up to t_end may be short (after an event just before it).
            if h < 1e-14 * t.abs().max(1e-6) && h != t_end - t {
                return Err(Divergence::StepUnderflow { t, h });
            }
            // Shortened to end on t_end: the step-size proposal for a later call (the live
            // simulation integrates in chunks) must not shrink with it.
            let trimmed_to_end = h < h_proposed;
            let mut rejected_here = false;
            // One attempt, possibly shortened to land on an event.
            let mut landing_on_event = false;
            loop {
                let k2 = Self::rhs(model, t + C2 * h, &combo(&y, h, &[(A21, &k1)]), branch);
                let k3 = Self::rhs(
                    model,
                    t + C3 * h,
                    &combo(&y, h, &[(A31, &k1), (A32, &k2)]),
                    branch,
                );
                let k4 = Self::rhs(
                    model,
                    t + C4 * h,
                    &combo(&y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]),
                    branch,
                );
                let k5 = Self::rhs(
                    model,
                    t + C5 * h,
                    &combo(&y, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
                    branch,
                );
                let k6 = Self::rhs(
                    model,
                    t + h,
                    &combo(
                        &y,
                        h,
                        &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
                    ),
                    branch,
                );
                let y_new = combo(
                    &y,
                    h,
                    &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
                );
                let k7 = Self::rhs(model, t + h, &y_new, branch);
                stats.evaluations += 6;
                let mut err2 = 0.0;
                for i in 0..8 {
                    let e = h
                        * (E1 * k1[i]
                            + E3 * k3[i]
                            + E4 * k4[i]
                            + E5 * k5[i]
                            + E6 * k6[i]
                            + E7 * k7[i]);
                    let sc = self.atol[i] + self.rtol * y[i].abs().max(y_new[i].abs());
                    err2 += (e / sc) * (e / sc);
                }
                let err = (err2 / 8.0).sqrt();
                if !err.is_finite() {
                    return Err(Divergence::NonFinite { t });
                }
                if err > 1.0 {
                    stats.rejected += 1;
                    rejected_here = true;
                    h *= (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
                    if h < 1e-14 * t.abs().max(1e-6) {
                        return Err(Divergence::StepUnderflow { t, h });
                    }
                    landing_on_event = false;
                    continue;
                }
                let ydiff: Vec8 = std::array::from_fn(|i| y_new[i] - y[i]);
                let bspl: Vec8 = std::array::from_fn(|i| h * k1[i] - ydiff[i]);
                let dense = Dense {
                    t0: t,
                    h,
                    r: [
                        y,
                        ydiff,
                        bspl,
                        std::array::from_fn(|i| ydiff[i] - h * k7[i] - bspl[i]),
                        std::array::from_fn(|i| {
                            h * (D1 * k1[i]
                                + D3 * k3[i]
                                + D4 * k4[i]
                                + D5 * k5[i]
                                + D6 * k6[i]
                                + D7 * k7[i])
                        }),
                    ],
                };
                // Event search: the first sub-interval (of 4) where δ leaves the branch.
                let delta_of = |tt: f64, yy: &Vec8| {
                    let (q, _) = split(yy);
                    model.delta_at(tt, &q)
                };
                let mut event: Option<(f64, f64, f64)> = None;
                if !landing_on_event {
                    let mut ta = t;
                    let mut da = delta_of(t, &y);
                    for j in 1..=4 {
                        let tb = if j == 4 {
                            t + h
                        } else {
                            t + h * j as f64 / 4.0
                        };
                        let yb = if j == 4 { y_new } else { dense.eval(tb) };
                        let db = delta_of(tb, &yb);
                        if Self::crossed(branch, da, db, b) {
                            event = Some((ta, tb, da));
                            break;
                        }
                        ta = tb;
                        da = db;
                    }
                }
                if let Some((mut lo, mut hi, d_lo)) = event {
                    // Bisection on the dense output: inside at lo, crossed at hi.
                    for _ in 0..200 {
                        if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(1e-300) {
                            break;
                        }
                        let mid = 0.5 * (lo + hi);
                        if Self::crossed(branch, d_lo, delta_of(mid, &dense.eval(mid)), b) {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    // Retake the step so that it ends on the boundary (just past it).
                    let new_h = hi - t;
                    if new_h > 0.0 && new_h < h {
                        h = new_h;
                        landing_on_event = true;
                        continue;
                    }
                    landing_on_event = true;
                }
                // Accept.
                let t_new = t + h;
                while let Some(ts) = next_sample {
                    if ts > t_new {
                        break;
                    }
                    let yy = if ts == t_new { y_new } else { dense.eval(ts) };
                    let (q, v) = split(&yy);
                    let e = model.evaluate_at(ts, &q, &v, None);
                    let smp = Sample::from_eval(ts, q, v, &e);
                    check(ts, &smp, bound)?;
                    observe(&smp);
                    next_sample = sample_times.next();
                }
                t = t_new;
                y = y_new;
                stats.steps += 1;
                let (q, v) = split(&y);
                let now = model.evaluate_at(t, &q, &v, None);
                check(t, &Sample::from_eval(t, q, v, &now), bound)?;
                if landing_on_event {
                    stats.events += 1;
                    branch = Self::branch_after(branch, now.delta, now.delta_dot, b);
                    k1 = Self::rhs(model, t, &y, branch);
                    stats.evaluations += 1;
                    // Keep the step size of before the event (not the shortened landing step).
                    self.h = self.h.max(h);
                } else {
                    k1 = k7;
                    let fac = if err == 0.0 {
                        5.0
                    } else {
                        (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                    };
                    self.h = if trimmed_to_end && !rejected_here {
                        (h * fac).max(h_proposed)
                    } else {
                        h * fac
                    };
                }
                break;
            }
        }
        s.t = t;
        let (q, v) = split(&y);
        s.q = q;
        s.v = v;
        self.branch = Some(branch);
        Ok(())
    }

    /// The branch entered at a boundary crossing.
    fn branch_after(branch: Contact, delta: f64, delta_dot: f64, b: f64) -> Contact {
        match branch {
            Contact::Drive | Contact::Back => Contact::Separated,
            Contact::Separated => {
                if delta > 0.0 || (delta == 0.0 && delta_dot > 0.0) {
                    if b == 0.0 && delta_dot < 0.0 {
                        Contact::Back
                    } else {
                        Contact::Drive
                    }
                } else {
                    Contact::Back
                }
            }
        }
    }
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
                bound,
                observe,
                final_state: *state,
                on_end: &|| {},
            }];
            let mut out =
                run_newmark_queue::<1>(&[model.kernel_constants()], &[dt], &mut jobs, |n, m, s| {
                    n.step(m, s)
                });
            *state = jobs[0].final_state;
            return out.pop().unwrap_or(Ok(stats));
        }
        Method::Rk4 => {
            let first = model.evaluate_at(state.t, &state.q, &state.v, None);
            observe(&Sample::from_eval(state.t, state.q, state.v, &first));
            let mut rk4 = Rk4 { dt };
            for k in 1..=n_steps {
                let e = rk4.step(model, state, &mut stats);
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
            solver.integrate(
                model, state, t_final, &mut times, bound, &mut stats, observe,
            )?;
        }
    }
    Ok(stats)
}

/// Length scale of the mesh deflection [m]: backlash + error amplitude + static deflection.
pub fn length_scale(p: &crate::params::Params) -> f64 {
    let static_deflection = (p.load.tdm / p.gear.rb1).abs() / p.mesh.km;
    (p.mesh.b + p.mesh.er + p.mesh.e0.abs() + static_deflection).max(1e-9)
}

/// Mesh-mode frequency estimate √(k_m / m_e) [rad/s] with the torsional equivalent mass.
pub fn mesh_mode_estimate(p: &crate::params::Params) -> f64 {
    let g = &p.gear;
    let inv_me = g.rb1 * g.rb1 / g.j1 + g.rb2 * g.rb2 / g.j2 + 1.0 / g.m1 + 1.0 / g.m2;
    (p.mesh.km * inv_me).sqrt()
}

// ---------------------------------------------------------------------------------------------
// Stepping without an end time (the live simulation).

/// One case on the time grid t = t0 + k·dt, advanced in chunks by any of the three methods
/// for as long as the caller likes: the live simulation's interface (a run that lasts as long
/// as somebody watches has no t_end). The fixed-step methods step on the grid; the adaptive
/// method takes its own steps, locates the contact events, and hands its dense output at the
/// grid points asked for.
pub struct GridStepper<M: NewmarkModel> {
    model: M,
    dt: f64,
    t0: f64,
    /// Grid index of the current state.
    k: u64,
    bound: f64,
    state: State,
    kind: GridKind,
}

enum GridKind {
    Newmark(Box<Newmark>),
    Rk4(Rk4),
    Adaptive(Dopri5),
}

impl<M: NewmarkModel> GridStepper<M> {
    /// From `state` (its t is the grid origin) on the grid of `settings.dt` [s];
    /// `max_step_s` bounds the adaptive method's steps (the fixed-step methods ignore it).
    pub fn new(
        model: M,
        settings: &IntegratorSettings,
        state: &State,
        max_step_s: f64,
    ) -> GridStepper<M> {
        let dt = settings.dt;
        let scales = *model.scales();
        let kind = match settings.method {
            Method::Newmark => GridKind::Newmark(Box::new(Newmark::new(&model, dt, state))),
            Method::Rk4 => GridKind::Rk4(Rk4 { dt }),
            Method::Adaptive => GridKind::Adaptive(Dopri5::new(
                settings.rtol,
                scales.length_m,
                scales.rb_m,
                scales.mesh_mode_rad_s,
                max_step_s,
            )),
        };
        GridStepper {
            model,
            dt,
            t0: state.t,
            k: 0,
            bound: scales.divergence_bound_m,
            state: *state,
            kind,
        }
    }

    pub fn method(&self) -> Method {
        match self.kind {
            GridKind::Newmark(_) => Method::Newmark,
            GridKind::Rk4(_) => Method::Rk4,
            GridKind::Adaptive(_) => Method::Adaptive,
        }
    }

    /// Grid index of the current state (steps since the origin).
    pub fn index(&self) -> u64 {
        self.k
    }

    pub fn state(&self) -> State {
        match &self.kind {
            GridKind::Newmark(n) => n.state(),
            _ => self.state,
        }
    }

    /// Advances `n` grid steps, handing the sample at every grid index k (of those passed,
    /// k in index()+1 ..= index()+n) for which `wanted(k)` holds to `observe(k, sample)`.
    /// Stops at a divergence (non-finite state, |δ| beyond [`divergence_bound`]).
    pub fn advance(
        &mut self,
        n: u64,
        stats: &mut RunStats,
        wanted: &dyn Fn(u64) -> bool,
        observe: &mut dyn FnMut(u64, &Sample),
    ) -> Result<(), Divergence> {
        if n == 0 {
            return Ok(());
        }
        let (k_start, dt, t0, bound) = (self.k, self.dt, self.t0, self.bound);
        match &mut self.kind {
            GridKind::Newmark(nm) => {
                for k in k_start + 1..=k_start + n {
                    let s = nm.step(stats);
                    self.k = k;
                    check(s.t, &s, bound)?;
                    if wanted(k) {
                        observe(k, &s);
                    }
                }
            }
            GridKind::Rk4(rk4) => {
                for k in k_start + 1..=k_start + n {
                    let e = rk4.step(&self.model, &mut self.state, stats);
                    // Exact time grid (no accumulated round-off in t).
                    self.state.t = t0 + k as f64 * dt;
                    self.k = k;
                    let s = Sample::from_eval(self.state.t, self.state.q, self.state.v, &e);
                    check(s.t, &s, bound)?;
                    if wanted(k) {
                        observe(k, &s);
                    }
                }
            }
            GridKind::Adaptive(solver) => {
                let k_end = k_start + n;
                let mut ks = (k_start + 1..=k_end).filter(|&k| wanted(k));
                let mut next_k = ks.next();
                let mut times = std::iter::from_fn(|| {
                    let k = next_k?;
                    next_k = ks.next();
                    Some(t0 + k as f64 * dt)
                });
                let mut hand = |s: &Sample| observe(((s.t - t0) / dt).round() as u64, s);
                let t_end = t0 + k_end as f64 * dt;
                let result = solver.integrate(
                    &self.model,
                    &mut self.state,
                    t_end,
                    &mut times,
                    bound,
                    stats,
                    &mut hand,
                );
                // On a divergence `integrate` leaves the state at the chunk's start.
                result?;
                self.k = k_end;
            }
        }
        Ok(())
    }
}
