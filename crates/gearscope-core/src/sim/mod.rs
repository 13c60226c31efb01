//! One simulated case, start to summary: model + integrator + steady-window analysis.

use crate::analysis::{Impact, Peak, Spectrum, SteadyAnalysis, SteadyWindow, TimeGrid};
use crate::kernel::NewmarkModel;
use crate::model::{Forcing, LateralTorsionalModel, ModelKind, OscillatorModel, TorsionalModel};
use crate::params::{echo_f64, Params};
use crate::solver::{
    integrate_counted, run_newmark_batch, Divergence, IntegratorSettings, Method, NewmarkJob,
    RunStats, Sample, State,
};
use serde::{Deserialize, Serialize};

mod lockstep;
mod summary;

pub use lockstep::{run_cases, run_cases_handing_over, run_cases_with_progress, HandOver};
pub use summary::{Signal, SignalPeaks, Summary};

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
        allowed: String,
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
    #[error(transparent)]
    Params(#[from] crate::params::ParamError),
}

impl CaseError {
    /// The error with the advice of a run too large (which names `simulate`'s flags) replaced
    /// by `steps` where it is the step limit's (the one that names --max-steps), else `memory`.
    pub fn with_advice(self, steps: &'static str, memory: &'static str) -> CaseError {
        match self {
            CaseError::TooLarge {
                what,
                estimate,
                limit,
                hint,
            } => CaseError::TooLarge {
                what,
                estimate,
                limit,
                hint: if hint.contains("--max-steps") {
                    steps
                } else {
                    memory
                },
            },
            other => other,
        }
    }
}

impl CaseSpec {
    pub fn validate(&self) -> Result<(), CaseError> {
        let bad = |name, value: f64, allowed: &str| {
            Err(CaseError::OutOfRange {
                name,
                value: echo_f64(value),
                allowed: allowed.into(),
            })
        };
        let omega = &crate::params::OMEGA;
        if !omega.admits(self.omega) {
            return bad(omega.key, self.omega, &omega.allowed());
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
        self.model.check_params(p)?;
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
                echo_f64(self.t_end),
                echo_f64(self.omega),
                t_rev / steps_per_rev,
                t_rev
            ),
            estimate: format!("{steps:.3e} steps"),
            limit: format!("{:e} steps", limits.max_steps),
            hint: "shorten --t-end, or raise --max-steps",
        };
        // A common period must fit in the integer step counters too (z2 / gcd revolutions).
        let revs_per_tc = f64::from(crate::params::revolutions_per_common_period(
            p.gear.z1, p.gear.z2,
        ));
        if !(estimate <= limits.max_steps && estimate < 1e18 && steps_per_rev * revs_per_tc < 1e18)
        {
            return Err(too_many(estimate.max(steps_per_rev * revs_per_tc)));
        }
        let grid = TimeGrid::new(
            self.omega,
            self.integrator.dt,
            p.gear.z1,
            p.gear.z2,
            crate::model::mesh_mode_estimate(p),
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
                    echo_f64(self.t_end)
                ),
                estimate: format!("{:.2} GB of memory", memory / 1e9),
                limit: format!("{:.2} GB", limits.max_memory_bytes / 1e9),
                hint: "shorten --t-end, raise --transient, or raise --max-memory-gb",
            });
        }
        // A step (or output interval) longer than the mesh period steps over the stiffness
        // variation the model is about: refused, not run.
        let mesh_period = std::f64::consts::TAU / (f64::from(p.gear.z1) * self.omega);
        if self.integrator.dt > mesh_period {
            return Err(CaseError::OutOfRange {
                name: "dt",
                value: echo_f64(self.integrator.dt),
                allowed: format!(
                    "a step of at most the mesh period 2π/(z1·ω) = {mesh_period:e} s \
                     (z1 = {}, ω = {} rad/s)",
                    p.gear.z1,
                    echo_f64(self.omega)
                ),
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
        ModelKind::Sdof | ModelKind::Duffing => Box::new(OscillatorModel::new(p, omega)),
    }
}

/// Runs one monomorphised model (the hot loop is generic, not dynamic).
fn run_model<M: NewmarkModel>(
    model: &M,
    spec: &CaseSpec,
    grid: &TimeGrid,
    window: &SteadyWindow,
    extra: &mut dyn FnMut(u64, &Sample),
) -> (State, RunStats, Option<Divergence>, Vec<Sample>) {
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
    let mut stats = RunStats::default();
    let result = integrate_counted(
        model,
        &settings,
        &mut state,
        t_end,
        grid.stride,
        &mut stats,
        &mut |s| {
            extra(k, s);
            if k >= start_sample {
                steady.push(*s);
            }
            k += 1;
        },
    );
    (state, stats, result.err(), steady)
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
    let (final_state, stats, diverged, steady) = match spec.model {
        ModelKind::LateralTorsional => {
            let m = LateralTorsionalModel::new(p, spec.omega);
            run_model(&m, spec, &grid, &window, extra)
        }
        ModelKind::Torsional => {
            let m = TorsionalModel::new(p, spec.omega);
            run_model(&m, spec, &grid, &window, extra)
        }
        ModelKind::Sdof | ModelKind::Duffing => {
            let m = OscillatorModel::new(p, spec.omega);
            run_model(&m, spec, &grid, &window, extra)
        }
    };
    Ok(finish(
        p,
        spec,
        grid,
        window,
        final_state,
        stats,
        diverged,
        steady,
    ))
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
    // What ran: to the end, or to where the run diverged.
    stats: RunStats,
    diverged: Option<Divergence>,
    steady: Vec<Sample>,
) -> CaseResult {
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
