//! Newmark-β runs: lockstep batches of independent cases (the sweep path) and one case
//! stepped by the caller; the kernel itself is [`crate::kernel`].

use super::lanes::{lane_event, put_lane, RunClocks};
use super::*;

/// One lane's run in a lockstep Newmark batch.
pub struct NewmarkJob<'a> {
    pub initial: State,
    /// Steps to take (the lane idles, reset to rest, once they are done).
    pub steps: u64,
    /// Hand every `sample_every`-th step (and the initial state) to `observe`.
    pub sample_every: u64,
    /// Steps before this one (the initial state included) are not handed to `observe`, and
    /// are checked for divergence only every `sample_every · SPARSE_CHECK_FACTOR` steps: a
    /// sweep discards its transient's samples, and handing them cost a sixth of its time.
    /// From this step on the samples are every `sample_every`-th, counted from it. 0: all.
    pub observe_from: u64,
    pub bound: f64,
    pub observe: &'a mut dyn FnMut(&Sample),
    /// Set by the run: the state after the last step (or where the lane diverged).
    pub final_state: State,
    /// Set by the run: its counters, to its end or to where it diverged.
    pub stats: RunStats,
    /// Called once when the job ends (finished or diverged), e.g. to advance a progress bar.
    pub on_end: &'a (dyn Fn() + Sync),
    /// Set by the run when it finished (not diverged): what another batch needs to go on with
    /// it bit for bit ([`NewmarkLanes::continue_lane`]).
    pub continuation: Option<LaneContinuation>,
}

/// The rest of a plain Newmark run that a measurement carries on (the sweep's fused path): the
/// lane goes on with the run bit for bit from where [`run_newmark_queue`] left
/// it, hands on its samples and checks it for divergence exactly as that queue would, while
/// the tangent vectors ride along. So the trajectory is integrated once, not once for the
/// case and again for its exponents.
pub struct RunOn<'a> {
    /// Steps the run has taken (the job's start is its state after them; fewer than the
    /// total) and its total.
    pub from_step: u64,
    pub total_steps: u64,
    /// The run's time origin [s]: t = origin + k·dt exactly, as in the first part.
    pub time_origin: f64,
    pub sample_every: u64,
    /// |δ| bound of the run [m] (as its first part's).
    pub bound: f64,
    pub continuation: LaneContinuation,
    pub observe: &'a mut dyn FnMut(&Sample),
    /// In: the first part's statistics.
    pub first_part: RunStats,
    /// Out: the whole run's result. `final_state`: in, the state at `from_step`; out, the
    /// last state (as the plain queue reports them).
    pub outcome: Option<Result<RunStats, Divergence>>,
    pub final_state: State,
}

/// How much sparser than `sample_every` a job's unobserved steps are checked for divergence.
pub const SPARSE_CHECK_FACTOR: u64 = 64;

/// Steps from step `k` to a job's next sample (or divergence check).
fn steps_to_next_sample(k: f64, every: f64, observe_from: f64) -> f64 {
    if k < observe_from {
        (observe_from - k).min(every * SPARSE_CHECK_FACTOR as f64)
    } else {
        every
    }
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
    // Lane l starts with job l; spare lanes idle from rest on a copy of job 0.
    let mut lane_job: [Option<usize>; L] = std::array::from_fn(|l| (l < n).then_some(l));
    let pick = |l: usize| lane_job[l].unwrap_or(0);
    let lane_models: Vec<ModelLanes<1>> = (0..L).map(|l| cases[pick(l)]).collect();
    let mut models = ModelLanes::<L>::gather(&lane_models);
    let lane_dt: [f64; L] = std::array::from_fn(|l| dt[pick(l)]);
    let mut state = StateLanes {
        t: [0.0; L],
        q: [[0.0; L]; 4],
        v: [[0.0; L]; 4],
    };
    for l in 0..L {
        let start = match lane_job[l] {
            Some(j) => jobs[j].initial,
            None => State {
                t: jobs[0].initial.t,
                ..State::rest()
            },
        };
        put_lane(&mut state, l, &start);
    }
    let mut solver = NewmarkLanes::new(&models, lane_dt, &state);
    let mut next_job = L.min(n);
    let mut clocks = RunClocks::<L>::idle();
    // The step before which a lane's samples are not handed on.
    let mut observe_from = [0.0f64; L];

    // Starts job's clock in lane l and hands its initial sample on; true if the job is
    // already complete (0 steps).
    let start = |l: usize,
                 job: &mut NewmarkJob<'_>,
                 models: &ModelLanes<L>,
                 state: &StateLanes<L>,
                 clocks: &mut RunClocks<L>,
                 observe_from: &mut [f64; L]|
     -> bool {
        job.final_state = job.initial;
        observe_from[l] = job.observe_from as f64;
        let every = job.sample_every.max(1) as f64;
        let first_sample = steps_to_next_sample(0.0, every, observe_from[l]);
        clocks.load(l, job.initial.t, 0.0, first_sample, job.steps as f64);
        if job.observe_from == 0 {
            let first = evaluate_exact(models, state);
            (job.observe)(&Sample {
                t: job.initial.t,
                q: job.initial.q,
                v: job.initial.v,
                delta: first.delta[l],
                delta_dot: first.delta_dot[l],
                mesh_force: first.mesh_force[l],
            });
        }
        job.steps == 0
    };
    let mut pending_finish = [false; L];
    for l in 0..L {
        if let Some(j) = lane_job[l] {
            let job = &mut jobs[j];
            pending_finish[l] = start(l, job, &models, &state, &mut clocks, &mut observe_from);
        }
    }
    loop {
        // Retire finished lanes and load the next cases.
        for l in 0..L {
            while pending_finish[l] {
                pending_finish[l] = false;
                if let Some(j) = lane_job[l] {
                    if results[j].is_none() {
                        // A job of zero steps ends at its start.
                        jobs[j].stats = clocks.stats(l, &RunStats::default());
                        results[j] = Some(Ok(jobs[j].stats));
                        jobs[j].continuation = Some(solver.continuation(l));
                        (jobs[j].on_end)();
                    }
                }
                if next_job < n {
                    let j = next_job;
                    next_job += 1;
                    lane_job[l] = Some(j);
                    models.set_lane(l, &cases[j]);
                    put_lane(&mut state, l, &jobs[j].initial);
                    solver.load_lane(&models, l, dt[j], &state);
                    let job = &mut jobs[j];
                    pending_finish[l] =
                        start(l, job, &models, &state, &mut clocks, &mut observe_from);
                } else {
                    // Idle from rest: finite and cheap for the Newton iteration.
                    lane_job[l] = None;
                    clocks.load(l, clocks.t0[l], 0.0, f64::INFINITY, f64::INFINITY);
                    let rest = State {
                        t: state.t[l],
                        ..State::rest()
                    };
                    put_lane(&mut state, l, &rest);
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
        if !clocks.tick(&mut state, &solver.dt, &rep) {
            continue;
        }
        for l in 0..L {
            let Some(j) = lane_job[l] else { continue };
            let (sampled, last) = clocks.due(l);
            if !(sampled || last) {
                continue;
            }
            let job = &mut jobs[j];
            let k = clocks.k[l];
            if sampled {
                clocks.until_sample[l] =
                    steps_to_next_sample(k, job.sample_every.max(1) as f64, observe_from[l]);
            }
            let observed = sampled && k >= observe_from[l];
            let event = lane_event(&state, &rep, l, job.bound, (observed, last), job.observe);
            if let Some((final_state, verdict)) = event {
                job.final_state = final_state;
                job.continuation = verdict.is_ok().then(|| solver.continuation(l));
                job.stats = clocks.stats(l, &RunStats::default());
                let ran = job.stats;
                results[j] = Some(verdict.map(|_| ran));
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
    if jobs.len() == 1 {
        // One case (a continued sweep's chain runs them one by one): one lane, not seven idle
        // ones beside it. Lane 0 of a batch computes these very bits.
        return run_newmark_queue::<1>(cases, dt, jobs, |n, m, s| n.step(m, s));
    }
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
