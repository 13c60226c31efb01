//! The exponents of many cases at once: their tangent vectors advanced inside the lockstep
//! Newmark kernel ([`crate::newmark::TangentLanes`]), L cases in lockstep, each lane taking
//! the next case as soon as its own ends. The measurement is [`spectrum`]'s, step for step
//! (align, then measure with re-orthonormalisation every few steps and the two halves kept
//! apart); a lane's numbers do not depend on L or on its neighbours.

use super::*;
use crate::newmark::{
    ModelLanes, NewmarkLanes, StateLanes, StepReport, TangentFrame, TangentLanes,
};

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
    t0: f64,
    t_measure0: f64,
    t_half: f64,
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
        #[target_feature(enable = "avx512f")]
        unsafe fn avx512<const L: usize, const K: usize>(
            n: &mut NewmarkLanes<L>,
            t: &mut TangentLanes<L, K>,
            m: &ModelLanes<L>,
            s: &mut StateLanes<L>,
        ) -> (StepReport<L>, [f64; L]) {
            step_both(n, t, m, s)
        }
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<const L: usize, const K: usize>(
            n: &mut NewmarkLanes<L>,
            t: &mut TangentLanes<L, K>,
            m: &ModelLanes<L>,
            s: &mut StateLanes<L>,
        ) -> (StepReport<L>, [f64; L]) {
            step_both(n, t, m, s)
        }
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
    let n = jobs.len();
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
    let runnable: Vec<usize> = (0..n).filter(|&j| results[j].is_none()).collect();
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
    let step = lane_step::<L, K>();

    // Puts job `j` (or rest, for an idle lane) into lane l.
    let load = |l: usize,
                j: Option<usize>,
                models: &mut ModelLanes<L>,
                state: &mut StateLanes<L>,
                solver: &mut NewmarkLanes<L>,
                tangents: &mut TangentLanes<L, K>,
                clock: &mut [LaneClock; L]| {
        let job = &jobs[j.unwrap_or(any)];
        models.set_lane(l, &job.model);
        let start = if j.is_some() {
            job.start
        } else {
            State::rest()
        };
        state.t[l] = start.t;
        for i in 0..4 {
            state.q[i][l] = start.q[i];
            state.v[i][l] = start.v[i];
        }
        solver.load_lane(models, l, job.dt, state);
        tangents.load_lane(models, state, l, &job.frame);
        clock[l] = LaneClock {
            job: j,
            steps: 0,
            t0: start.t,
            t_measure0: start.t,
            t_half: start.t,
        };
    };
    for l in 0..L {
        load(
            l,
            first[l],
            &mut models,
            &mut state,
            &mut solver,
            &mut tangents,
            &mut clock,
        );
    }
    while clock.iter().any(|c| c.job.is_some()) {
        let (rep, step_div) = step(&mut solver, &mut tangents, &models, &mut state);
        let mut gs = [false; L];
        let mut any_gs = false;
        for l in 0..L {
            let c = &mut clock[l];
            c.steps += 1;
            state.t[l] = c.t0 + c.steps as f64 * solver.dt[l];
            let Some(j) = c.job else {
                // Idle lanes are kept normalised too, so they never overflow or go subnormal.
                gs[l] = c.steps.is_multiple_of(32);
                any_gs |= gs[l];
                continue;
            };
            let o = &jobs[j].opts;
            let every = o.reorthonormalise_every;
            if c.steps <= o.transient_steps {
                gs[l] = c.steps.is_multiple_of(every) || c.steps == o.transient_steps;
            } else {
                let m = c.steps - o.transient_steps;
                div[l] += step_div[l];
                gs[l] = m.is_multiple_of(every) || m == o.steps / 2 || m == o.steps;
            }
            any_gs |= gs[l];
        }
        if !any_gs {
            continue;
        }
        let r = tangents.orthonormalise(&gs);
        for l in 0..L {
            if !gs[l] {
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
                for part in logs.iter_mut() {
                    for v in part.iter_mut() {
                        v[l] = 0.0;
                    }
                }
                div[l] = 0.0;
                let next = pending.next();
                load(
                    l,
                    next,
                    &mut models,
                    &mut state,
                    &mut solver,
                    &mut tangents,
                    &mut clock,
                );
            }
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
    let mut pairs: Vec<(f64, f64)> = (0..count.max(1))
        .map(|i| {
            let lambda = (logs[0][i][l] + logs[1][i][l]) / total;
            let (a, b) = (logs[0][i][l] / ta, logs[1][i][l] / tb);
            (lambda, 0.5 * (a - b).abs())
        })
        .collect();
    let firsts = |part: usize| (count >= 2).then(|| [logs[part][0][l], logs[part][1][l]]);
    let (a, b) = (firsts(0), firsts(1));
    let pair_uncertainty = super::pair_uncertainty(
        a.as_ref().map(|x| &x[..]),
        b.as_ref().map(|x| &x[..]),
        ta,
        tb,
    );
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
    LyapunovSpectrum {
        pair_uncertainty,
        sum: pairs.iter().map(|p| p.0).sum(),
        exponents: pairs.iter().map(|p| p.0).collect(),
        uncertainty: pairs.iter().map(|p| p.1).collect(),
        divergence_mean: div / total,
        measured_time: total,
        running_largest: Vec::new(),
    }
}
