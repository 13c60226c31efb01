//! One simulated case, start to summary: model + integrator + steady-window analysis.

use crate::analysis::{Impact, Peak, Spectrum, SteadyAnalysis, SteadyWindow, TimeGrid};
use crate::model::{Forcing, LateralTorsionalModel, ModelKind, TorsionalModel};
use crate::newmark::NewmarkModel;
use crate::params::Params;
use crate::solver::{
    integrate, run_newmark_batch, Divergence, IntegratorSettings, Method, NewmarkJob, RunStats,
    Sample, State,
};
use serde::{Deserialize, Serialize};

/// Everything that defines one run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseSpec {
    pub model: ModelKind,
    /// Driving-gear speed ω1 [rad/s].
    pub omega: f64,
    /// Run length [s] (rounded to whole steps).
    pub t_end: f64,
    pub integrator: IntegratorSettings,
    /// Share of the run discarded as transient (the paper: 0.6).
    pub transient_fraction: f64,
    pub initial: State,
    /// Analyse (and hand to the observer) every step rather than the decimated analysis rate.
    #[serde(default)]
    pub sample_every_step: bool,
    /// The work and memory the case may take (checked before it starts).
    #[serde(default)]
    pub limits: CaseLimits,
}

/// How much work and memory one case may take before it is refused, checked from the step
/// actually used (after its shortening to whole steps per revolution) before anything is
/// allocated. The command line overrides both (`--max-steps`, `--max-memory-gb`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CaseLimits {
    /// Integration steps.
    pub max_steps: f64,
    /// Memory of the kept steady-window samples [bytes].
    pub max_memory_bytes: f64,
}

impl CaseLimits {
    pub const DEFAULT_MAX_STEPS: f64 = 1e10;
    pub const DEFAULT_MAX_MEMORY_BYTES: f64 = 4.0 * (1u64 << 30) as f64;
}

impl Default for CaseLimits {
    fn default() -> Self {
        CaseLimits {
            max_steps: Self::DEFAULT_MAX_STEPS,
            max_memory_bytes: Self::DEFAULT_MAX_MEMORY_BYTES,
        }
    }
}

/// Peak memory per kept steady-window sample [bytes]: the sample itself, and the series, complex
/// buffer and scratch of the spectra computed from it.
pub const BYTES_PER_KEPT_SAMPLE: f64 = std::mem::size_of::<Sample>() as f64 + 8.0 + 16.0 + 16.0;

/// What a case will take, known before it runs.
#[derive(Debug, Clone, Copy)]
pub struct CasePlan {
    pub grid: TimeGrid,
    pub window: SteadyWindow,
    /// Integration steps of the whole run.
    pub steps: u64,
    /// Memory of the steady-window samples kept for the analysis [bytes].
    pub memory_bytes: u64,
}

impl CaseSpec {
    pub fn new(omega: f64, t_end: f64, method: Method, dt: f64) -> CaseSpec {
        CaseSpec {
            model: ModelKind::LateralTorsional,
            omega,
            t_end,
            integrator: IntegratorSettings {
                method,
                dt,
                rtol: 1e-9,
            },
            transient_fraction: 0.6,
            initial: State::rest(),
            sample_every_step: false,
            limits: CaseLimits::default(),
        }
    }
}

/// Invalid run settings, named like parameter errors.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: &'static str,
        value: String,
        allowed: &'static str,
    },
    #[error(
        "the run is too large: {what} would take {estimate}, beyond the limit of {limit} \
         ({hint})"
    )]
    TooLarge {
        what: String,
        estimate: String,
        limit: String,
        hint: &'static str,
    },
}

impl CaseSpec {
    pub fn validate(&self) -> Result<(), CaseError> {
        let bad = |name, value: f64, allowed| {
            Err(CaseError::OutOfRange {
                name,
                value: value.to_string(),
                allowed,
            })
        };
        if !(self.omega.is_finite() && self.omega > 0.0) {
            return bad("omega", self.omega, "a finite speed > 0 rad/s");
        }
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return bad("t_end", self.t_end, "a finite duration > 0 s");
        }
        if !(self.integrator.dt.is_finite()
            && self.integrator.dt > 0.0
            && self.integrator.dt < self.t_end)
        {
            return bad(
                "dt",
                self.integrator.dt,
                "a finite step > 0 s and shorter than t_end",
            );
        }
        if !(self.integrator.rtol.is_finite()
            && self.integrator.rtol >= 1e-14
            && self.integrator.rtol <= 1e-2)
        {
            return bad(
                "rtol",
                self.integrator.rtol,
                "a relative tolerance from 1e-14 to 1e-2",
            );
        }
        if !(0.0..1.0).contains(&self.transient_fraction) {
            return bad("transient", self.transient_fraction, "a fraction in [0, 1)");
        }
        let s = &self.initial;
        if !s.q.iter().chain(s.v.iter()).all(|x| x.is_finite()) {
            return bad(
                "initial",
                f64::NAN,
                "finite initial positions and velocities",
            );
        }
        Ok(())
    }
}

impl CaseSpec {
    /// Validates the spec and works out the time grid, the steady window, the steps and the
    /// memory of the run from the step actually used, refusing a run beyond `self.limits`
    /// before anything is allocated. Nothing is converted to an integer before it is known to
    /// fit.
    pub fn plan(&self, p: &Params) -> Result<CasePlan, CaseError> {
        self.validate()?;
        let limits = self.limits;
        let t_rev = std::f64::consts::TAU / self.omega;
        // At least this many steps per revolution (the grid may take a few more).
        let steps_per_rev = (t_rev / self.integrator.dt).ceil().max(1.0);
        let revolutions = (self.t_end / t_rev).ceil().max(1.0);
        let estimate = steps_per_rev * revolutions;
        let too_many = |steps: f64| CaseError::TooLarge {
            what: format!(
                "t_end = {} s at ω = {} rad/s with a step of at most {:e} s (whole steps per \
                 revolution of {:e} s)",
                self.t_end,
                self.omega,
                t_rev / steps_per_rev,
                t_rev
            ),
            estimate: format!("{steps:.3e} steps"),
            limit: format!("{:e} steps", limits.max_steps),
            hint: "shorten --t-end, or raise --max-steps",
        };
        // A common period must fit in the integer step counters too (z2 / gcd revolutions).
        let revs_per_tc = f64::from(p.gear.z2 / crate::analysis::gcd(p.gear.z1, p.gear.z2));
        if !(estimate <= limits.max_steps && estimate < 1e18 && steps_per_rev * revs_per_tc < 1e18)
        {
            return Err(too_many(estimate.max(steps_per_rev * revs_per_tc)));
        }
        let grid = TimeGrid::new(
            self.omega,
            self.integrator.dt,
            p.gear.z1,
            p.gear.z2,
            crate::solver::mesh_mode_estimate(p),
            self.sample_every_step,
        );
        let window = SteadyWindow::new(&grid, self.t_end, self.transient_fraction);
        let steps = window.total_steps;
        if steps as f64 > limits.max_steps {
            return Err(too_many(steps as f64));
        }
        let samples = window.steps() / grid.stride.max(1) + 1;
        let memory = samples as f64 * BYTES_PER_KEPT_SAMPLE;
        if !(memory <= limits.max_memory_bytes) {
            return Err(CaseError::TooLarge {
                what: format!(
                    "keeping the steady window ({} samples of the last {:.0} % of t_end = {} s)",
                    samples,
                    100.0 * (1.0 - self.transient_fraction),
                    self.t_end
                ),
                estimate: format!("{:.2} GB of memory", memory / 1e9),
                limit: format!("{:.2} GB", limits.max_memory_bytes / 1e9),
                hint: "shorten --t-end, raise --transient, or raise --max-memory-gb",
            });
        }
        Ok(CasePlan {
            grid,
            window,
            steps,
            memory_bytes: memory as u64,
        })
    }
}

/// The model of a case, boxed behind the common trait.
pub fn build_model(kind: ModelKind, p: &Params, omega: f64) -> Box<dyn NewmarkModel> {
    match kind {
        ModelKind::LateralTorsional => Box::new(LateralTorsionalModel::new(p, omega)),
        ModelKind::Torsional => Box::new(TorsionalModel::new(p, omega)),
    }
}

/// Runs one monomorphised model (the hot loop is generic, not dynamic).
fn run_model<M: NewmarkModel>(
    model: &M,
    spec: &CaseSpec,
    grid: &TimeGrid,
    window: &SteadyWindow,
    extra: &mut dyn FnMut(u64, &Sample),
) -> (State, Result<RunStats, Divergence>, Vec<Sample>) {
    let mut state = spec.initial;
    state.t = 0.0;
    let settings = IntegratorSettings {
        dt: grid.dt,
        ..spec.integrator
    };
    let t_end = window.total_steps as f64 * grid.dt;
    let mut steady = Vec::with_capacity((window.steps() / grid.stride + 1) as usize);
    let start_sample = window.start_step / grid.stride;
    let mut k: u64 = 0;
    let result = integrate(model, &settings, &mut state, t_end, grid.stride, &mut |s| {
        extra(k, s);
        if k >= start_sample {
            steady.push(*s);
        }
        k += 1;
    });
    (state, result, steady)
}

/// A finished case: the steady-window samples and everything derived from them.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub spec: CaseSpec,
    pub grid: TimeGrid,
    pub window: SteadyWindow,
    pub stats: RunStats,
    pub diverged: Option<Divergence>,
    /// State at the end of the run (or where it stopped).
    pub final_state: State,
    /// Steady-window samples, every `grid.stride` steps (the first one excluded from spectra so
    /// the window is exactly whole periods long).
    pub steady: Vec<Sample>,
    pub omega2: f64,
    pub b: f64,
    pub z1: u32,
}

/// Runs one case. `extra` sees every analysis sample (index, sample) from t = 0, e.g. to write
/// a trajectory.
pub fn run_case(
    p: &Params,
    spec: &CaseSpec,
    extra: &mut dyn FnMut(u64, &Sample),
) -> Result<CaseResult, CaseError> {
    let (grid, window) = prepare(p, spec)?;
    let (final_state, result, steady) = match spec.model {
        ModelKind::LateralTorsional => {
            let m = LateralTorsionalModel::new(p, spec.omega);
            run_model(&m, spec, &grid, &window, extra)
        }
        ModelKind::Torsional => {
            let m = TorsionalModel::new(p, spec.omega);
            run_model(&m, spec, &grid, &window, extra)
        }
    };
    Ok(finish(p, spec, grid, window, final_state, result, steady))
}

fn prepare(p: &Params, spec: &CaseSpec) -> Result<(TimeGrid, SteadyWindow), CaseError> {
    let plan = spec.plan(p)?;
    Ok((plan.grid, plan.window))
}

fn finish(
    p: &Params,
    spec: &CaseSpec,
    grid: TimeGrid,
    window: SteadyWindow,
    final_state: State,
    result: Result<RunStats, Divergence>,
    steady: Vec<Sample>,
) -> CaseResult {
    let (stats, diverged) = match result {
        Ok(s) => (s, None),
        Err(d) => (RunStats::default(), Some(d)),
    };
    CaseResult {
        spec: spec.clone(),
        grid,
        window,
        stats,
        diverged,
        final_state,
        steady,
        omega2: Forcing::new(p, spec.omega).omega2,
        b: p.mesh.b,
        z1: p.gear.z1,
    }
}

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
    fn carry(&mut self, cases: &[usize], runs: &mut [Option<crate::lyapunov::RunOn<'_>>]);
}

/// [`run_cases_with_progress`] where `hand_over` may take each Newmark case over part-way.
/// The results are those of the plain runs bit for bit: a handed-over run goes on exactly as it
/// would have ([`crate::newmark::NewmarkLanes::continue_lane`]).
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
                allowed: "a case that ran",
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
    let models: Vec<crate::newmark::ModelLanes<1>> = queue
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
    let (results, finals) = {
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
                    bound: crate::solver::divergence_bound(p),
                    observe: obs.as_mut(),
                    final_state: initial,
                    // A handed-over case ends in the second stage.
                    on_end: if at.is_some() { &quiet } else { progress },
                    continuation: None,
                }
            })
            .collect();
        let mut results = run_newmark_batch(&models, &dt, &mut jobs);
        let mut finals: Vec<State> = jobs.iter().map(|j| j.final_state).collect();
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
                runs.push(Some(crate::lyapunov::RunOn {
                    from_step: at,
                    total_steps: w.total_steps,
                    time_origin: 0.0,
                    sample_every: g.stride,
                    bound: crate::solver::divergence_bound(&cases[*i].0),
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
        (results, finals)
    };
    results
        .into_iter()
        .zip(finals)
        .zip(steady)
        .zip(queue)
        .map(|(((r, fs), buf), (i, (g, w)))| {
            let (p, spec) = &cases[*i];
            finish(p, spec, *g, *w, fs, r, buf)
        })
        .collect()
}

/// Signals that spectra and figures can be made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Signal {
    Y1,
    Theta1,
    Y2,
    Theta2,
    Delta,
    Fm,
}

impl Signal {
    pub const ALL: [Signal; 6] = [
        Signal::Y1,
        Signal::Theta1,
        Signal::Y2,
        Signal::Theta2,
        Signal::Delta,
        Signal::Fm,
    ];
    pub fn name(&self) -> &'static str {
        match self {
            Signal::Y1 => "y1",
            Signal::Theta1 => "theta1",
            Signal::Y2 => "y2",
            Signal::Theta2 => "theta2",
            Signal::Delta => "delta",
            Signal::Fm => "Fm",
        }
    }
    pub fn unit(&self) -> &'static str {
        match self {
            Signal::Y1 | Signal::Y2 | Signal::Delta => "m",
            Signal::Theta1 | Signal::Theta2 => "rad",
            Signal::Fm => "N",
        }
    }
    pub fn of(&self, s: &Sample) -> f64 {
        match self {
            Signal::Y1 => s.q[0],
            Signal::Theta1 => s.q[1],
            Signal::Y2 => s.q[2],
            Signal::Theta2 => s.q[3],
            Signal::Delta => s.delta,
            Signal::Fm => s.mesh_force,
        }
    }
    pub fn rate_of(&self, s: &Sample) -> f64 {
        match self {
            Signal::Y1 => s.v[0],
            Signal::Theta1 => s.v[1],
            Signal::Y2 => s.v[2],
            Signal::Theta2 => s.v[3],
            Signal::Delta => s.delta_dot,
            Signal::Fm => f64::NAN,
        }
    }
}

impl CaseResult {
    pub fn f_r(&self) -> f64 {
        self.spec.omega / (2.0 * std::f64::consts::PI)
    }
    pub fn f_m(&self) -> f64 {
        self.z1 as f64 * self.f_r()
    }
    /// Analysis sample interval [s].
    pub fn sample_interval(&self) -> f64 {
        self.grid.dt * self.grid.stride as f64
    }
    /// The samples of the whole-period window (one period-closing sample dropped).
    fn window_samples(&self) -> &[Sample] {
        let n = self.steady.len();
        if n > 1 {
            &self.steady[..n - 1]
        } else {
            &self.steady
        }
    }
    pub fn series(&self, sig: Signal) -> Vec<f64> {
        self.window_samples().iter().map(|s| sig.of(s)).collect()
    }
    pub fn spectrum(&self, sig: Signal) -> Spectrum {
        Spectrum::of(&self.series(sig), self.sample_interval())
    }
    /// The steady window's analysis (statistics, impact classes, δ spectrum, motion type).
    pub fn steady(&self) -> SteadyAnalysis {
        SteadyAnalysis::of(
            self.window_samples(),
            &self.poincare(),
            self.window_samples(),
            self.b,
            self.sample_interval(),
        )
    }
    /// How far the section is from closing at the end of the window
    /// ([`crate::analysis::section_mismatch`]).
    pub fn section_mismatch(&self) -> Option<(f64, f64)> {
        crate::analysis::section_mismatch(&self.poincare(), self.window_samples())
    }
    /// Poincaré points: the steady samples at whole driving-gear revolutions.
    pub fn poincare(&self) -> Vec<Sample> {
        let per_rev = self.grid.samples_per_rev as usize;
        self.steady
            .iter()
            .step_by(per_rev.max(1))
            .copied()
            .collect()
    }

    pub fn summary(&self, peaks_per_signal: usize) -> Summary {
        let a = self.steady();
        let st = a.stats;
        let (f_r, f_m) = (self.f_r(), self.f_m());
        let peaks = [
            Signal::Delta,
            Signal::Y1,
            Signal::Theta1,
            Signal::Y2,
            Signal::Theta2,
        ]
        .iter()
        .map(|s| SignalPeaks {
            signal: s.name().into(),
            unit: s.unit().into(),
            peaks: if *s == Signal::Delta {
                a.delta_spectrum.peaks(peaks_per_signal, f_r, f_m)
            } else {
                self.spectrum(*s).peaks(peaks_per_signal, f_r, f_m)
            },
        })
        .collect();
        Summary {
            model: self.spec.model,
            method: self.spec.integrator.method,
            omega: self.spec.omega,
            omega2: self.omega2,
            f_r,
            f_m,
            common_period: self.grid.common_period(),
            dt: self.grid.dt,
            t_end: self.window.total_steps as f64 * self.grid.dt,
            window_start: self.window.start_step as f64 * self.grid.dt,
            window_common_periods: self.window.common_periods,
            diverged: self.diverged.as_ref().map(|d| d.to_string()),
            diverged_at_s: self.diverged.as_ref().map(|d| d.t()),
            delta_max: st.delta_max,
            delta_min: st.delta_min,
            delta_mean: st.delta_mean,
            delta_rms: st.delta_rms,
            separated_fraction: st.separated_fraction,
            back_contact_fraction: st.back_contact_fraction,
            b: self.b,
            impact: a.impact,
            impact_paper: a.impact_paper,
            impact_definition: crate::analysis::IMPACT_DEFINITION_NOTE.into(),
            motion: a.motion.describe_with(self.grid.revs_per_common_period),
            poincare_clusters: a.poincare_clusters,
            stats: self.stats,
            peaks,
        }
    }
}

impl Summary {
    /// Keys that hold results of the steady window: null for a run that diverged.
    pub const RESULT_KEYS: [&'static str; 12] = [
        "delta_max",
        "delta_min",
        "delta_mean",
        "delta_rms",
        "separated_fraction",
        "back_contact_fraction",
        "impact",
        "impact_paper",
        "motion",
        "poincare_clusters",
        "peaks",
        "window_common_periods",
    ];

    /// The summary JSON. A run that diverged says so (`diverged` with `t_s` and `reason`) and
    /// its results are null: no statistic of a blown-up state is written as if it were one.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or_default();
        if let (Some(reason), Some(obj)) = (&self.diverged, v.as_object_mut()) {
            for k in Self::RESULT_KEYS {
                obj.insert(k.into(), serde_json::Value::Null);
            }
            obj.insert(
                "diverged".into(),
                serde_json::json!({ "t_s": self.diverged_at_s, "reason": reason }),
            );
            obj.remove("diverged_at_s");
        }
        v
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct SignalPeaks {
    pub signal: String,
    pub unit: String,
    pub peaks: Vec<Peak>,
}

/// The summary JSON of `gearscope simulate`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub model: ModelKind,
    pub method: Method,
    pub omega: f64,
    pub omega2: f64,
    pub f_r: f64,
    pub f_m: f64,
    pub common_period: f64,
    pub dt: f64,
    pub t_end: f64,
    pub window_start: f64,
    pub window_common_periods: u64,
    pub diverged: Option<String>,
    /// When the run diverged [s] (time since its start).
    pub diverged_at_s: Option<f64>,
    pub delta_max: f64,
    pub delta_min: f64,
    pub delta_mean: f64,
    pub delta_rms: f64,
    pub separated_fraction: f64,
    pub back_contact_fraction: f64,
    pub b: f64,
    pub impact: Impact,
    pub impact_paper: Impact,
    pub impact_definition: String,
    pub motion: String,
    /// Distinct clusters among the once-per-revolution Poincaré points.
    pub poincare_clusters: usize,
    pub stats: RunStats,
    pub peaks: Vec<SignalPeaks>,
}
