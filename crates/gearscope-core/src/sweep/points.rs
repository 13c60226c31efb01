//! Running the points: independent points in interleaved lockstep queues, two per thread, or
//! a chain in which each point starts from the previous one's final state; each point then
//! analysed into a [`SweepPoint`].

use super::*;

/// Runs `cases` with the run rules of `spec` (its run length, integrator, λ settings and
/// analysis; its swept name and range are not used), each from rest, in interleaved queues
/// through the lockstep kernel, two per thread. Every case's result is bitwise independent of
/// its queue, so the thread count and the other cases change nothing. A point that ended
/// still converging onto its orbit is run again with the run it needs.
pub fn run_independent(
    spec: &SweepSpec,
    cases: &[PointCase],
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
) -> Vec<Result<SweepPoint, SweepError>> {
    let r = PointRunner { spec };
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let mut specs: Vec<(Params, CaseSpec)> = cases
        .iter()
        .map(|c| {
            (
                c.params.clone(),
                spec.case_spec(&c.params, c.omega, State::rest()),
            )
        })
        .collect();
    // One round: the cases `todo` (indices into `specs`) in interleaved queues, two per
    // thread; each point comes with the longer run it needs when it ended still converging
    // onto its orbit.
    let round = |specs: &[(Params, CaseSpec)],
                 todo: &[usize],
                 progress: &(dyn Fn() + Sync)|
     -> Vec<(usize, Result<(SweepPoint, Option<CaseSpec>), SweepError>)> {
        // Longest runs first: each queue then ends on short runs, so its lanes idle less
        // while its last cases finish. The results do not depend on the order.
        let mut todo = todo.to_vec();
        let steps = |i: usize| specs[i].1.t_end / specs[i].1.integrator.dt;
        todo.sort_by(|&a, &b| steps(b).total_cmp(&steps(a)).then(a.cmp(&b)));
        let todo = &todo[..];
        let n_queues =
            (2 * rayon::current_num_threads()).clamp(1, todo.len().div_ceil(BATCH_LANES).max(1));
        let queues: Vec<Vec<usize>> = (0..n_queues)
            .map(|q| todo.iter().copied().skip(q).step_by(n_queues).collect())
            .collect();
        let per_queue: Vec<Vec<(usize, Result<(SweepPoint, Option<CaseSpec>), SweepError>)>> =
            queues
                .par_iter()
                .map(|idx| {
                    if cancelled() {
                        return idx
                            .iter()
                            .map(|&i| (i, Err(SweepError::Cancelled)))
                            .collect();
                    }
                    let mine: Vec<(Params, CaseSpec)> =
                        idx.iter().map(|&i| specs[i].clone()).collect();
                    r.run_all(&mine, progress)
                        .into_iter()
                        .zip(idx)
                        .map(|((res, l), &i)| {
                            let res = res.map_err(SweepError::from).map(|res| {
                                let longer = r.longer_run(&res, &l);
                                (r.point_of(&specs[i].0, cases[i].value, res, l), longer)
                            });
                            (i, res)
                        })
                        .collect()
                })
                .collect();
        per_queue.into_iter().flatten().collect()
    };
    let all: Vec<usize> = (0..specs.len()).collect();
    let mut points: Vec<Result<SweepPoint, SweepError>> = (0..specs.len())
        .map(|_| Err(SweepError::Cancelled))
        .collect();
    let mut longer: Vec<usize> = Vec::new();
    for (i, res) in round(&specs, &all, progress) {
        points[i] = res.map(|(pt, spec)| {
            if let Some(spec) = spec {
                specs[i].1 = spec;
                longer.push(i);
            }
            pt
        });
    }
    // The points that ended still converging, once more with the run they need (their first
    // result stands if the longer run fails).
    longer.sort_unstable();
    for (i, res) in round(&specs, &longer, &|| {}) {
        if let Ok((pt, _)) = res {
            points[i] = Ok(pt);
        }
    }
    points
}

/// Runs `cases` in order, each from the previous one's final state (the first from rest),
/// handing the points finished so far to `chain_so_far` after each one.
pub fn run_chain(
    spec: &SweepSpec,
    cases: &[PointCase],
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
    chain_so_far: &mut dyn FnMut(&[SweepPoint]),
) -> Result<Vec<SweepPoint>, SweepError> {
    let r = PointRunner { spec };
    let mut out = Vec::with_capacity(cases.len());
    let mut state = State::rest();
    for case in cases {
        if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(SweepError::Cancelled);
        }
        let one = |spec: CaseSpec| -> Result<(CaseResult, Option<_>), SweepError> {
            let (res, l) = r
                .run_all(&[(case.params.clone(), spec)], &|| {})
                .pop()
                .ok_or(SweepError::Cancelled)?;
            Ok((res?, l))
        };
        let (mut res, mut lyapunov) = one(spec.case_spec(&case.params, case.omega, state))?;
        if let Some(longer) = r.longer_run(&res, &lyapunov) {
            // Still converging onto its orbit: once more with the run it needs.
            if let Ok((r2, l2)) = one(longer) {
                lyapunov = l2;
                res = r2;
            }
        }
        let pt = r.point_of(&case.params, case.value, res, lyapunov);
        progress();
        // A diverged point hands on rest, not its blown-up state.
        state = if pt.diverged.is_some() {
            State::rest()
        } else {
            State {
                t: 0.0,
                ..pt.final_state
            }
        };
        out.push(pt);
        chain_so_far(&out);
    }
    Ok(out)
}

/// A case run with its exponents when the spec asks for them (None: not asked, or diverged).
type MeasuredPoint = (
    Result<CaseResult, CaseError>,
    Option<Result<CaseLyapunov, String>>,
);

/// How the points of one spec are run and summarised.
struct PointRunner<'s> {
    spec: &'s SweepSpec,
}

impl PointRunner<'_> {
    /// Runs cases, with λ measured along each run when asked for (many at once: the lockstep
    /// kernel carries the tangent vectors along the runs).
    fn run_all(
        &self,
        cases: &[(Params, CaseSpec)],
        progress: &(dyn Fn() + Sync),
    ) -> Vec<MeasuredPoint> {
        match &self.spec.lyapunov {
            Some(settings) => run_cases_measured(cases, settings, progress)
                .into_iter()
                .map(|(r, l)| (r, l.map(|l| l.map_err(|e| e.to_string()))))
                .collect(),
            None => run_cases_with_progress(cases, progress)
                .into_iter()
                .map(|r| (r, None))
                .collect(),
        }
    }

    /// The longer run a point needs when it ended still converging onto a periodic orbit
    /// (within the settings' `settle_limit`), with the same steady window at its end.
    fn longer_run(
        &self,
        r: &CaseResult,
        l: &Option<Result<CaseLyapunov, String>>,
    ) -> Option<CaseSpec> {
        let limit = self.spec.lyapunov.as_ref()?.settle_limit;
        let t_end = settled_run_length(r, l.as_ref()?.as_ref().ok()?)?;
        (t_end <= limit * r.spec.t_end).then(|| {
            let window = r.window.steps() as f64 * r.grid.dt;
            CaseSpec {
                t_end,
                transient_fraction: ((t_end - window) / t_end).clamp(0.0, 0.99),
                ..r.spec.clone()
            }
        })
    }

    fn point_of(
        &self,
        p: &Params,
        value: f64,
        r: CaseResult,
        lyapunov: Option<Result<CaseLyapunov, String>>,
    ) -> SweepPoint {
        let spec = self.spec;
        let a = r.steady();
        let motion_class = match &lyapunov {
            Some(Ok(l)) => l.motion,
            _ => a.motion.class(r.grid.revs_per_common_period),
        };
        let f_max = spec.waterfall_max_mesh_order * r.f_m();
        let spectra = spec
            .waterfall_signals
            .iter()
            .map(|s| {
                let mut sp = if *s == Signal::Delta {
                    a.delta_spectrum.clone()
                } else {
                    r.spectrum(*s)
                };
                sp.truncate_at(f_max);
                (*s, sp)
            })
            .collect();
        let rms = spec
            .rms_signals
            .iter()
            .map(|s| (*s, rms_about_mean(&r.series(*s))))
            .collect();
        SweepPoint {
            value,
            omega: r.spec.omega,
            f_r: r.f_r(),
            f_m: r.f_m(),
            b: p.mesh.b,
            diverged: r.diverged.as_ref().map(|d| d.to_string()),
            stats: a.stats,
            impact: a.impact,
            impact_paper: a.impact_paper,
            motion: a.motion,
            motion_description: a.motion.describe_with(r.grid.revs_per_common_period),
            clusters: a.poincare_clusters,
            lyapunov,
            motion_class,
            poincare: r.poincare(),
            revs_per_common_period: r.grid.revs_per_common_period,
            static_q: crate::linear::static_equilibrium(p).q,
            spectra,
            rms,
            delta_amplitude_fm: a.delta_spectrum.amplitude_at(r.f_m()),
            delta_amplitude_fr: a.delta_spectrum.amplitude_at(r.f_r()),
            final_state: r.final_state,
            dt: r.grid.dt,
        }
    }
}

/// RMS of `x` about its mean (NaN if empty).
fn rms_about_mean(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
}
