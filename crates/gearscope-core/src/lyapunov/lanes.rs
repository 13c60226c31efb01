//! The exponents of many cases at once: their tangent vectors advanced inside the lockstep
//! Newmark kernel ([`crate::kernel::TangentLanes`]), L cases in lockstep, each lane taking
//! the next case as soon as its own ends. The measurement is [`spectrum`]'s, step for step
//! (align, then measure with re-orthonormalisation every few steps and the two halves kept
//! apart); a lane's numbers do not depend on L or on its neighbours.

use super::*;
use crate::kernel::{ModelLanes, NewmarkLanes, StateLanes, StepReport, TangentFrame, TangentLanes};
use crate::solver::{lane_event, put_lane, RunClocks, RunOn};

/// One case's measurement.
#[derive(Debug, Clone)]
pub struct TangentJob {
    pub model: ModelLanes<1>,
    pub frame: TangentFrame,
    /// Step [s] (the run's time grid).
    pub dt: f64,
    pub start: State,
    pub opts: SpectrumOptions,
    /// |δ| beyond this [m] counts as diverged.
    pub bound_m: f64,
}

impl TangentJob {
    /// The job for `model` from `start`.
    pub fn new<M: NewmarkModel + ?Sized>(
        model: &M,
        dt: f64,
        start: &State,
        opts: SpectrumOptions,
    ) -> TangentJob {
        let (q_scale, v_scale, live) = super::gear::tangent_coordinates(model);
        TangentJob {
            model: model.kernel_constants(),
            frame: TangentFrame {
                q_scale,
                v_scale,
                live,
            },
            dt,
            start: *start,
            opts,
            bound_m: model.scales().divergence_bound_m,
        }
    }

    /// Number of tangent coordinates (8, or 4 for the torsional model).
    fn dim(&self) -> usize {
        (0..8).filter(|&i| self.frame.live[i % 4]).count()
    }
}

/// Per-lane progress of a measurement.
#[derive(Debug, Clone, Copy, Default)]
struct LaneClock {
    job: Option<usize>,
    steps: u64,
    /// Steps of a carried-on run before this lane took it (0 otherwise): t = t0 + (offset +
    /// steps)·dt.
    offset: u64,
    t0: f64,
    t_measure0: f64,
    t_half: f64,
    tangent_done: bool,
    run_done: bool,
    /// The next step at which the lane's vectors are re-orthonormalised.
    next_gs: u64,
}

/// Per-lane counters of the measurement in flat f64 arrays (step counts are exact in f64
/// below 2^53) so that the per-step pass is a few vector operations; lanes are visited one by
/// one only at their events. The lane's time grid and its carried-on run are kept by the run
/// scheduler's [`RunClocks`], as in the plain queue.
struct Counters<const L: usize> {
    /// Tangent steps since the lane was loaded, and the step of its next re-orthonormalisation.
    steps: [f64; L],
    next_gs: [f64; L],
    /// 1 while the lane's divergence integral accumulates (its measurement), else 0.
    measuring: [f64; L],
    run: RunClocks<L>,
}

/// The first step after `steps` at which a lane re-orthonormalises: for a measurement `o`,
/// every `reorthonormalise_every` steps of its transient and at its end, then every as many
/// steps of the measurement, at its half and at its end ([`spectrum`]'s schedule); every 32
/// steps for an idle lane (None).
fn next_orthonormalisation(steps: u64, o: Option<&SpectrumOptions>) -> u64 {
    let after = |from: u64, every: u64| (from + 1).div_ceil(every) * every;
    let Some(o) = o else {
        return after(steps, 32);
    };
    let every = o.reorthonormalise_every.max(1);
    let t = o.transient_steps;
    if steps < t {
        return after(steps, every).min(t);
    }
    let m = steps - t;
    let mut next = after(m, every).min(o.steps.max(m + 1));
    if o.steps / 2 > m {
        next = next.min(o.steps / 2);
    }
    t + next
}

type LaneStep<const L: usize, const K: usize> = fn(
    &mut NewmarkLanes<L>,
    &mut TangentLanes<L, K>,
    &ModelLanes<L>,
    &mut StateLanes<L>,
) -> (StepReport<L>, [f64; L]);

#[inline(always)]
fn step_both<const L: usize, const K: usize>(
    n: &mut NewmarkLanes<L>,
    t: &mut TangentLanes<L, K>,
    m: &ModelLanes<L>,
    s: &mut StateLanes<L>,
) -> (StepReport<L>, [f64; L]) {
    let rep = n.step(m, s);
    let div = t.advance(m, n, s, &rep);
    (rep, div)
}

/// [`step_both`] compiled for the widest vector unit of this CPU (identical results on every
/// path: IEEE arithmetic lane by lane, no contraction).
fn lane_step<const L: usize, const K: usize>() -> LaneStep<L, K> {
    #[cfg(target_arch = "x86_64")]
    {
        // `step_both` as an `unsafe fn $name` compiled with the target feature `$feature`.
        macro_rules! step_both_with {
            ($name:ident, $feature:tt) => {
                #[target_feature(enable = $feature)]
                unsafe fn $name<const L: usize, const K: usize>(
                    n: &mut NewmarkLanes<L>,
                    t: &mut TangentLanes<L, K>,
                    m: &ModelLanes<L>,
                    s: &mut StateLanes<L>,
                ) -> (StepReport<L>, [f64; L]) {
                    step_both(n, t, m, s)
                }
            };
        }
        step_both_with!(avx512, "avx512f");
        step_both_with!(avx2, "avx2");
        if L > 1 {
            if std::env::var_os("GEARSCOPE_NO_AVX512").is_none()
                && std::arch::is_x86_feature_detected!("avx512f")
            {
                // SAFETY: the CPU supports AVX-512F (checked here).
                return |n, t, m, s| unsafe { avx512(n, t, m, s) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2 (checked here).
                return |n, t, m, s| unsafe { avx2(n, t, m, s) };
            }
        }
    }
    step_both
}

/// Measures every job's `opts.count` largest exponents (at most K, at most the dimension)
/// with L lanes in lockstep.
pub fn run_tangent_queue<const L: usize, const K: usize>(
    jobs: &[TangentJob],
) -> Vec<Result<LyapunovSpectrum, LyapunovError>> {
    run_tangent_queue_carrying::<L, K>(jobs, &mut [])
}

/// [`run_tangent_queue`] where job j may carry on the rest of a plain run, `runs[j]` (`runs`
/// is empty or one entry a job). A lane is free for the next job when both its measurement
/// and its run have ended; a run that diverges ends its measurement too.
pub fn run_tangent_queue_carrying<const L: usize, const K: usize>(
    jobs: &[TangentJob],
    runs: &mut [Option<RunOn<'_>>],
) -> Vec<Result<LyapunovSpectrum, LyapunovError>> {
    let n = jobs.len();
    assert!(runs.is_empty() || runs.len() == n, "one run entry a job");
    assert!(
        runs.iter().flatten().all(|r| r.from_step < r.total_steps),
        "a carried-on run has steps left"
    );
    let mut results: Vec<Option<Result<LyapunovSpectrum, LyapunovError>>> =
        (0..n).map(|_| None).collect();
    for (j, job) in jobs.iter().enumerate() {
        let o = &job.opts;
        if o.steps < 2 || o.reorthonormalise_every == 0 {
            results[j] = Some(Err(LyapunovError::OutOfRange {
                name: "lyapunov steps",
                value: format!("{} steps, every {}", o.steps, o.reorthonormalise_every),
                allowed: "at least 2 steps, re-orthonormalised every >= 1",
            }));
        }
    }
    let runnable: Vec<usize> = (0..n)
        .filter(|&j| results[j].is_none() || runs.get(j).is_some_and(|r| r.is_some()))
        .collect();
    let mut pending = runnable.into_iter();
    let first: Vec<Option<usize>> = (0..L).map(|_| pending.next()).collect();
    let Some(any) = first.iter().flatten().next().copied() else {
        return results.into_iter().flatten().collect();
    };
    let lane_models: Vec<ModelLanes<1>> =
        first.iter().map(|j| jobs[j.unwrap_or(any)].model).collect();
    let mut models = ModelLanes::<L>::gather(&lane_models);
    let mut state = StateLanes {
        t: [0.0; L],
        q: [[0.0; L]; 4],
        v: [[0.0; L]; 4],
    };
    let dt0: [f64; L] = std::array::from_fn(|l| jobs[first[l].unwrap_or(any)].dt);
    let mut solver = NewmarkLanes::new(&models, dt0, &state);
    let mut tangents = TangentLanes::<L, K>::new();
    let mut clock = [LaneClock::default(); L];
    let mut logs = [[[0.0f64; L]; K]; 2];
    let mut div = [0.0f64; L];
    let mut ctr = Counters {
        steps: [0.0; L],
        next_gs: [0.0; L],
        measuring: [0.0; L],
        run: RunClocks::idle(),
    };
    let step = lane_step::<L, K>();

    // Puts job `j` (or rest, for an idle lane) into lane l.
    let load = |l: usize,
                j: Option<usize>,
                runs: &[Option<RunOn<'_>>],
                models: &mut ModelLanes<L>,
                state: &mut StateLanes<L>,
                solver: &mut NewmarkLanes<L>,
                tangents: &mut TangentLanes<L, K>,
                clock: &mut [LaneClock; L],
                ctr: &mut Counters<L>,
                refused: bool| {
        let job = &jobs[j.unwrap_or(any)];
        let run = j.and_then(|j| runs.get(j)).and_then(|r| r.as_ref());
        models.set_lane(l, &job.model);
        let start = if j.is_some() {
            job.start
        } else {
            State::rest()
        };
        put_lane(state, l, &start);
        match run {
            Some(r) => solver.continue_lane(models, l, job.dt, state, &r.continuation),
            None => solver.load_lane(models, l, job.dt, state),
        }
        tangents.load_lane(models, state, l, &job.frame);
        let (until_sample, remaining) = match run {
            Some(r) => {
                let every = r.sample_every.max(1);
                (
                    (every - r.from_step % every) as f64,
                    r.total_steps.saturating_sub(r.from_step) as f64,
                )
            }
            None => (f64::INFINITY, f64::INFINITY),
        };
        clock[l] = LaneClock {
            job: j,
            steps: 0,
            offset: run.map_or(0, |r| r.from_step),
            t0: run.map_or(start.t, |r| r.time_origin),
            t_measure0: start.t,
            t_half: start.t,
            // A job refused before it started only carries its run.
            tangent_done: refused,
            run_done: run.is_none(),
            next_gs: 0,
        };
        let o = (j.is_some() && !refused).then_some(&job.opts);
        clock[l].next_gs = next_orthonormalisation(0, o);
        ctr.steps[l] = 0.0;
        ctr.next_gs[l] = clock[l].next_gs as f64;
        let (t0, k) = (clock[l].t0, clock[l].offset as f64);
        ctr.run.load(l, t0, k, until_sample, remaining);
        ctr.measuring[l] = if o.is_some_and(|o| o.transient_steps == 0) {
            1.0
        } else {
            0.0
        };
    };
    for l in 0..L {
        let refused = first[l].is_some_and(|j| results[j].is_some());
        load(
            l,
            first[l],
            runs,
            &mut models,
            &mut state,
            &mut solver,
            &mut tangents,
            &mut clock,
            &mut ctr,
            refused,
        );
    }
    while clock.iter().any(|c| c.job.is_some()) {
        let (rep, step_div) = step(&mut solver, &mut tangents, &models, &mut state);
        let any_run_event = ctr.run.tick(&mut state, &solver.dt, &rep);
        let mut gs = [false; L];
        for l in 0..L {
            ctr.steps[l] += 1.0;
            div[l] += if ctr.measuring[l] != 0.0 {
                step_div[l]
            } else {
                0.0
            };
            gs[l] = ctr.steps[l] == ctr.next_gs[l];
        }
        let any_gs = gs.iter().any(|&g| g);
        if !(any_run_event || any_gs) {
            continue;
        }
        for l in 0..L {
            clock[l].steps = ctr.steps[l] as u64;
        }
        for l in 0..L {
            // Re-orthonormalisation steps come from a per-lane schedule worked out at each of
            // them (no integer division in the per-step pass). Idle lanes (and measurements
            // that ended while their run goes on) are kept normalised too, so they never
            // overflow or go subnormal.
            if !gs[l] {
                continue;
            }
            let c = &mut clock[l];
            let o = c.job.filter(|_| !c.tangent_done).map(|j| &jobs[j].opts);
            if o.is_some_and(|o| c.steps == o.transient_steps) {
                ctr.measuring[l] = 1.0;
            }
            c.next_gs = next_orthonormalisation(c.steps, o);
            ctr.next_gs[l] = c.next_gs as f64;
        }
        let mut any_end = false;
        if any_run_event {
            // The carried-on runs' samples, divergence checks and ends, as the plain queue.
            for l in 0..L {
                let (sampled, last) = ctr.run.due(l);
                if !(sampled || last) {
                    continue;
                }
                let c = &mut clock[l];
                let Some(Some(run)) = c.job.and_then(|j| runs.get_mut(j)) else {
                    continue;
                };
                if c.run_done {
                    continue;
                }
                if sampled {
                    ctr.run.until_sample[l] = run.sample_every.max(1) as f64;
                }
                let due = (sampled, last);
                let event = lane_event(&state, &rep, l, run.bound, due, run.observe);
                if let Some((final_state, verdict)) = event {
                    run.final_state = final_state;
                    let stats = ctr.run.stats(l, &run.first_part);
                    if verdict.is_err() && !c.tangent_done {
                        c.tangent_done = true;
                        if let Some(j) = c.job {
                            let t = final_state.t;
                            results[j] = Some(Err(LyapunovError::Diverged { t }));
                        }
                    }
                    run.outcome = Some(verdict.map(|_| stats));
                    c.run_done = true;
                    ctr.run.stop(l);
                    any_end = true;
                }
            }
        }
        if any_gs {
            let r = tangents.orthonormalise(&gs);
            for l in 0..L {
                if !gs[l] || clock[l].tangent_done {
                    continue;
                }
                let Some(j) = clock[l].job else { continue };
                let job = &jobs[j];
                let o = &job.opts;
                let c = clock[l];
                let finite = (0..4).all(|i| state.q[i][l].is_finite() && state.v[i][l].is_finite())
                    && (0..K).all(|kk| r[kk][l].is_finite());
                let diverged = !(rep.delta[l].abs() <= job.bound_m) || !finite;
                let mut done = None;
                if diverged {
                    done = Some(Err(LyapunovError::Diverged { t: state.t[l] }));
                } else if c.steps == o.transient_steps {
                    clock[l].t_measure0 = state.t[l];
                } else if c.steps > o.transient_steps {
                    let m = c.steps - o.transient_steps;
                    let part = usize::from(m > o.steps / 2);
                    for kk in 0..K {
                        logs[part][kk][l] += r[kk][l].max(f64::MIN_POSITIVE).ln();
                    }
                    if m == o.steps / 2 {
                        clock[l].t_half = state.t[l];
                    }
                    if m == o.steps {
                        done = Some(Ok(finish(
                            &clock[l],
                            state.t[l],
                            &logs,
                            div[l],
                            l,
                            o.count.min(K).min(job.dim()),
                        )));
                    }
                }
                if let Some(res) = done {
                    results[j] = Some(res);
                    clock[l].tangent_done = true;
                    clock[l].next_gs = next_orthonormalisation(clock[l].steps, None);
                    ctr.next_gs[l] = clock[l].next_gs as f64;
                    ctr.measuring[l] = 0.0;
                    any_end = true;
                }
            }
        }
        if !any_end {
            continue;
        }
        for l in 0..L {
            let c = clock[l];
            if !(c.job.is_some() && c.tangent_done && c.run_done) {
                continue;
            }
            for part in logs.iter_mut() {
                for v in part.iter_mut() {
                    v[l] = 0.0;
                }
            }
            div[l] = 0.0;
            let next = pending.next();
            let refused = next.is_some_and(|j| results[j].is_some());
            load(
                l,
                next,
                runs,
                &mut models,
                &mut state,
                &mut solver,
                &mut tangents,
                &mut clock,
                &mut ctr,
                refused,
            );
        }
    }
    results
        .into_iter()
        .map(|r| r.unwrap_or(Err(LyapunovError::Diverged { t: f64::NAN })))
        .collect()
}

/// The spectrum of lane l from its accumulated logs (as [`spectrum`] forms it).
fn finish<const L: usize, const K: usize>(
    c: &LaneClock,
    t_end: f64,
    logs: &[[[f64; L]; K]; 2],
    div: f64,
    l: usize,
    count: usize,
) -> LyapunovSpectrum {
    let t0 = c.t_measure0;
    let (ta, tb) = (c.t_half - t0, t_end - c.t_half);
    let total = t_end - t0;
    let firsts = |part: usize| (count >= 2).then(|| [logs[part][0][l], logs[part][1][l]]);
    let (a, b) = (firsts(0), firsts(1));
    let pair_uncertainty = super::pair_uncertainty(
        a.as_ref().map(|x| &x[..]),
        b.as_ref().map(|x| &x[..]),
        ta,
        tb,
    );
    super::spectrum_of_halves(
        count.max(1),
        |i| (logs[0][i][l], logs[1][i][l]),
        (ta, tb, total),
        div,
        pair_uncertainty,
        Vec::new(),
    )
}
