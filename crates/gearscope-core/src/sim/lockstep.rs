//! Many cases on one thread: Newmark cases through the lockstep kernel's queue (each lane
//! takes the next case when its own ends), the other methods one by one; each result is that
//! case's own `run_case`, bit for bit.

use super::*;

/// Runs several cases on the calling thread. Newmark cases go through the lockstep kernel
/// ([`BATCH_LANES`] lanes, each lane taking the next case when its own ends); each result is
/// identical to its own `run_case`. The other methods run one by one.
pub fn run_cases(cases: &[(Params, CaseSpec)]) -> Vec<Result<CaseResult, CaseError>> {
    run_cases_with_progress(cases, &|| {})
}

/// [`run_cases`], calling `progress` once as each case ends.
pub fn run_cases_with_progress(
    cases: &[(Params, CaseSpec)],
    progress: &(dyn Fn() + Sync),
) -> Vec<Result<CaseResult, CaseError>> {
    run_cases_handing_over(cases, progress, None)
}

/// A second stage that takes Newmark runs over part-way and carries them to their ends (the
/// Lyapunov measurement: the last part of each run with its tangent vectors riding along).
pub trait HandOver {
    /// The step at which case `case` (an index into the cases) is handed over, below the
    /// window's total; None: the case runs to its end in the plain queue.
    fn at_step(&mut self, case: usize, grid: &TimeGrid, window: &SteadyWindow) -> Option<u64>;
    /// Carries every run of `runs` on to its end (`runs[k]` belongs to case `cases[k]`; its
    /// `final_state` is, on the way in, the state at its `from_step`) and fills in its outcome.
    fn carry(&mut self, cases: &[usize], runs: &mut [Option<crate::solver::RunOn<'_>>]);
}

/// [`run_cases_with_progress`] where `hand_over` may take each Newmark case over part-way.
/// The results are those of the plain runs bit for bit: a handed-over run goes on exactly as it
/// would have ([`crate::kernel::NewmarkLanes::continue_lane`]).
pub fn run_cases_handing_over(
    cases: &[(Params, CaseSpec)],
    progress: &(dyn Fn() + Sync),
    hand_over: Option<&mut dyn HandOver>,
) -> Vec<Result<CaseResult, CaseError>> {
    let mut out: Vec<Option<Result<CaseResult, CaseError>>> =
        (0..cases.len()).map(|_| None).collect();
    let mut queue = Vec::new();
    for (i, (p, spec)) in cases.iter().enumerate() {
        if spec.integrator.method != Method::Newmark {
            out[i] = Some(run_case(p, spec, &mut |_, _| {}));
            progress();
            continue;
        }
        match prepare(p, spec) {
            Ok(gw) => queue.push((i, gw)),
            Err(e) => {
                out[i] = Some(Err(e));
                progress();
            }
        }
    }
    if !queue.is_empty() {
        for ((i, _), r) in queue
            .iter()
            .zip(run_newmark_queued(cases, &queue, progress, hand_over))
        {
            out[*i] = Some(Ok(r));
        }
    }
    out.into_iter()
        .map(|r| {
            r.unwrap_or(Err(CaseError::OutOfRange {
                name: "case",
                value: "not run".into(),
                allowed: "a case that ran".into(),
            }))
        })
        .collect()
}

fn run_newmark_queued(
    cases: &[(Params, CaseSpec)],
    queue: &[(usize, (TimeGrid, SteadyWindow))],
    progress: &(dyn Fn() + Sync),
    mut hand_over: Option<&mut dyn HandOver>,
) -> Vec<CaseResult> {
    let models: Vec<crate::kernel::ModelLanes<1>> = queue
        .iter()
        .map(|(i, _)| {
            let (p, spec) = &cases[*i];
            build_model(spec.model, p, spec.omega).kernel_constants()
        })
        .collect();
    let dt: Vec<f64> = queue.iter().map(|(_, (g, _))| g.dt).collect();
    let hand_at: Vec<Option<u64>> = queue
        .iter()
        .map(|(i, (g, w))| {
            let at = hand_over.as_mut()?.at_step(*i, g, w)?;
            (at < w.total_steps).then_some(at)
        })
        .collect();
    let mut steady: Vec<Vec<Sample>> = queue
        .iter()
        .map(|(_, (g, w))| Vec::with_capacity((w.steps() / g.stride + 1) as usize))
        .collect();
    let (results, finals, ran) = {
        let mut observers: Vec<Box<dyn FnMut(&Sample) + '_>> = steady
            .iter_mut()
            .zip(queue.iter())
            .map(|(buf, (_, (g, w)))| {
                // The first part hands only the steady window's samples (`observe_from`); a
                // carried-on part hands every one from its hand-over step, on the same grid
                // t = k·dt, so the window's start is told by time (half a step of margin).
                let t_from = ((w.start_step / g.stride * g.stride) as f64 - 0.5) * g.dt;
                Box::new(move |s: &Sample| {
                    if s.t >= t_from {
                        buf.push(*s);
                    }
                }) as Box<dyn FnMut(&Sample)>
            })
            .collect();
        let quiet = || {};
        let mut jobs: Vec<NewmarkJob<'_>> = observers
            .iter_mut()
            .zip(queue.iter())
            .zip(&hand_at)
            .map(|((obs, (i, (g, w))), at)| {
                let (p, spec) = &cases[*i];
                let mut initial = spec.initial;
                initial.t = 0.0;
                NewmarkJob {
                    initial,
                    steps: at.unwrap_or(w.total_steps),
                    sample_every: g.stride,
                    observe_from: w.start_step / g.stride * g.stride,
                    bound: crate::model::divergence_bound(p),
                    observe: obs.as_mut(),
                    final_state: initial,
                    stats: RunStats::default(),
                    // A handed-over case ends in the second stage.
                    on_end: if at.is_some() { &quiet } else { progress },
                    continuation: None,
                }
            })
            .collect();
        let mut results = run_newmark_batch(&models, &dt, &mut jobs);
        let mut finals: Vec<State> = jobs.iter().map(|j| j.final_state).collect();
        let ran: Vec<RunStats> = jobs.iter().map(|j| j.stats).collect();
        let continuations: Vec<_> = jobs.iter().map(|j| j.continuation).collect();
        drop(jobs);
        if let Some(h) = hand_over {
            // The runs that reached their hand-over step go on in the second stage.
            let mut handed = Vec::new();
            let mut runs = Vec::new();
            for (((k, obs), (i, (g, w))), at) in observers
                .iter_mut()
                .enumerate()
                .zip(queue.iter())
                .zip(&hand_at)
            {
                let (Some(at), Ok(first_part), Some(continuation)) =
                    (*at, &results[k], continuations[k])
                else {
                    continue;
                };
                handed.push((k, *i));
                runs.push(Some(crate::solver::RunOn {
                    from_step: at,
                    total_steps: w.total_steps,
                    time_origin: 0.0,
                    sample_every: g.stride,
                    bound: crate::model::divergence_bound(&cases[*i].0),
                    continuation,
                    observe: obs.as_mut(),
                    first_part: *first_part,
                    outcome: None,
                    final_state: finals[k],
                }));
            }
            let which: Vec<usize> = handed.iter().map(|&(_, i)| i).collect();
            h.carry(&which, &mut runs);
            let mut carried = vec![false; queue.len()];
            for ((k, _), run) in handed.into_iter().zip(runs) {
                let Some(run) = run else { continue };
                results[k] = run.outcome.unwrap_or(Err(Divergence::NonFinite {
                    t: run.final_state.t,
                }));
                finals[k] = run.final_state;
                carried[k] = true;
            }
            // Every handed-over case has ended now, carried on or diverged before its turn.
            for (k, at) in hand_at.iter().enumerate() {
                if at.is_some() || carried[k] {
                    progress();
                }
            }
        }
        (results, finals, ran)
    };
    results
        .into_iter()
        .zip(finals)
        .zip(ran)
        .zip(steady)
        .zip(queue)
        .map(|((((r, fs), ran), buf), (i, (g, w)))| {
            let (p, spec) = &cases[*i];
            let (stats, diverged) = match r {
                Ok(s) => (s, None),
                // What ran before it diverged (of a carried-on run: its first part).
                Err(d) => (ran, Some(d)),
            };
            finish(p, spec, *g, *w, fs, stats, diverged, buf)
        })
        .collect()
}
