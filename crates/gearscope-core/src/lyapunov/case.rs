//! The exponents of one finished case (simulate, sweeps, figures).

use super::*;

/// How the exponents of a case are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum LyapunovMethod {
    /// The whole spectrum from the tangent map of the Newmark step.
    Tangent,
    /// λ1 alone from two nearby trajectories (Benettin), the independent cross-check.
    TwoTrajectories,
}

/// Settings of a case's measurement.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LyapunovSettings {
    pub method: LyapunovMethod,
    /// Time measured after the case's transient [s]; None: the length of its steady window.
    pub measure_s: Option<f64>,
    /// Steps between re-orthonormalisations.
    pub reorthonormalise_every: u64,
    /// How many exponents (largest first): all (8 for the 4-DOF model) for one case; a sweep
    /// takes 2, what the classifier needs (λ1, and λ2 to tell a torus).
    pub exponents: usize,
    /// A sweep point that ended still converging onto its orbit (λ1 < 0, section open) is run
    /// again, as long as [`settled_run_length`] says, when that is at most this many times its
    /// run length (1: never).
    #[serde(default = "LyapunovSettings::default_settle_limit")]
    pub settle_limit: f64,
}

impl LyapunovSettings {
    pub const DEFAULT_SETTLE_LIMIT: f64 = 8.0;

    /// The fewest steps a measurement may take: each of its halves (whose estimates give the
    /// uncertainty) holds a re-orthonormalisation.
    pub fn min_measured_steps(&self) -> u64 {
        2 * self.reorthonormalise_every.max(1)
    }
    fn default_settle_limit() -> f64 {
        Self::DEFAULT_SETTLE_LIMIT
    }
}

impl Default for LyapunovSettings {
    fn default() -> Self {
        LyapunovSettings {
            method: LyapunovMethod::Tangent,
            measure_s: None,
            reorthonormalise_every: 50,
            exponents: 8,
            settle_limit: Self::DEFAULT_SETTLE_LIMIT,
        }
    }
}

/// The exponents of one case and the motion they, the Poincaré section and the spectrum say.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseLyapunov {
    pub method: LyapunovMethod,
    /// Exponents [1/s], largest first (λ1 alone for the two-trajectory method), and their
    /// uncertainties.
    pub exponents_per_s: Vec<f64>,
    pub uncertainty_per_s: Vec<f64>,
    /// The common period Tc [s] (exponents per Tc are λ·Tc).
    pub common_period_s: f64,
    /// Σλ and the time-averaged divergence (tangent method; NaN for two trajectories).
    pub sum_per_s: f64,
    pub divergence_mean_per_s: f64,
    pub measured_s: f64,
    pub evidence: MotionEvidence,
    pub motion: MotionClass,
}

impl CaseLyapunov {
    /// The `lyapunov` object of a summary (names that scripts read).
    pub fn to_json(&self) -> serde_json::Value {
        let per_tc: Vec<f64> = self
            .exponents_per_s
            .iter()
            .map(|l| l * self.common_period_s)
            .collect();
        let finite = |x: f64| if x.is_finite() { Some(x) } else { None };
        serde_json::json!({
            "method": self.method,
            "exponents_per_s": self.exponents_per_s,
            "exponents_per_tc": per_tc,
            "uncertainty_per_s": self.uncertainty_per_s,
            "sum_per_s": finite(self.sum_per_s),
            "divergence_mean_per_s": finite(self.divergence_mean_per_s),
            "measured_s": self.measured_s,
            "motion": self.motion.name(),
            "period": self.motion.period(),
            "evidence": self.evidence,
            "classification": "chaotic if λ1 > 3σ, periodic (period from the Poincaré section, in Tc) if λ1 < -3σ, quasi-periodic if |λ1| <= 3σ and the section does not close, else undetermined; σ = max(uncertainty of λ1, 1/measured time); a measurement shorter than one Tc is undetermined, its uncertainties at least 2/measured time",
        })
    }
}

/// The run length [s] that would let a case which ended still converging onto a periodic
/// orbit classify: None unless it is undetermined with λ1 < 0 and an open section. The distance
/// to the orbit shrinks like e^(λ1 t), and the section shows it at the start of the steady
/// window as a mismatch m (in units of the section's tolerance,
/// [`crate::analysis::section_mismatch`]), so ln(2m)/|λ1| later it is half the tolerance: the
/// window starts that much later, and the run is that much longer.
pub fn settled_run_length(r: &crate::sim::CaseResult, l: &CaseLyapunov) -> Option<f64> {
    if l.motion != MotionClass::Undetermined || l.evidence.section_period_revs.is_some() {
        return None;
    }
    // Too short a measurement is no decay rate: a longer run would not settle it.
    if !resolves(l.measured_s, l.common_period_s) {
        return None;
    }
    let rate = -l.evidence.lle_per_s;
    let (m, _) = r.section_mismatch()?;
    if !(rate > 0.0 && m.is_finite() && m > 1.0) {
        return None;
    }
    Some(r.spec.t_end + (2.0 * m).ln() / rate)
}

/// Measures the exponents along the trajectory of a finished case `r` of `spec`: from the
/// state it reached after its transient (the first sample of its steady window), with the same
/// Newmark steps on the same time grid, so the exponents belong to it. The tangent vectors
/// align over a quarter of the window first.
pub fn measure_case(
    p: &crate::params::Params,
    spec: &crate::sim::CaseSpec,
    r: &crate::sim::CaseResult,
    settings: &LyapunovSettings,
) -> Result<CaseLyapunov, LyapunovError> {
    measure_cases(&[(p, spec, r)], settings)
        .pop()
        .unwrap_or(Err(LyapunovError::Diverged { t: f64::NAN }))
}

/// [`measure_case`] for many cases at once: the tangent method runs them through the lockstep
/// kernel, eight at a time. Each case's numbers are those of [`measure_case`] alone, bit for
/// bit (lane-local arithmetic).
pub fn measure_cases(
    items: &[(
        &crate::params::Params,
        &crate::sim::CaseSpec,
        &crate::sim::CaseResult,
    )],
    settings: &LyapunovSettings,
) -> Vec<Result<CaseLyapunov, LyapunovError>> {
    let plans: Vec<Result<Plan, LyapunovError>> = items
        .iter()
        .map(|(p, spec, r)| plan(p, spec, r, settings))
        .collect();
    let mut measured: Vec<Option<Result<Measured, LyapunovError>>> =
        (0..items.len()).map(|_| None).collect();
    match settings.method {
        LyapunovMethod::Tangent => {
            let mut jobs = Vec::new();
            let mut which = Vec::new();
            for (i, pl) in plans.iter().enumerate() {
                match pl {
                    Ok(pl) => {
                        jobs.push(pl.tangent_job());
                        which.push(i);
                    }
                    Err(e) => measured[i] = Some(Err(e.clone())),
                }
            }
            let few = settings.exponents <= 2;
            let spectra = match (jobs.len() > 1, few) {
                (true, true) => run_tangent_queue::<8, 2>(&jobs),
                (true, false) => run_tangent_queue::<8, 8>(&jobs),
                (false, true) => run_tangent_queue::<1, 2>(&jobs),
                (false, false) => run_tangent_queue::<1, 8>(&jobs),
            };
            for (i, l) in which.into_iter().zip(spectra) {
                measured[i] = Some(l.map(Measured::from));
            }
        }
        LyapunovMethod::TwoTrajectories => {
            for (i, pl) in plans.iter().enumerate() {
                measured[i] = Some(pl.clone().and_then(|pl| pl.two_trajectories()));
            }
        }
    }
    items
        .iter()
        .zip(measured)
        .map(|((_, _, r), m)| {
            let m = m.unwrap_or(Err(LyapunovError::Diverged { t: f64::NAN }))?;
            Ok(conclude(r, settings.method, m))
        })
        .collect()
}

/// One case's measurement, planned: its model, start and steps.
#[derive(Clone)]
struct Plan {
    model: PlanModel,
    dt: f64,
    start: State,
    opts: SpectrumOptions,
}

#[derive(Clone)]
enum PlanModel {
    LateralTorsional(crate::model::LateralTorsionalModel),
    Torsional(crate::model::TorsionalModel),
    Oscillator(crate::model::OscillatorModel),
}

impl Plan {
    fn tangent_job(&self) -> TangentJob {
        match &self.model {
            PlanModel::LateralTorsional(m) => TangentJob::new(m, self.dt, &self.start, self.opts),
            PlanModel::Torsional(m) => TangentJob::new(m, self.dt, &self.start, self.opts),
            PlanModel::Oscillator(m) => TangentJob::new(m, self.dt, &self.start, self.opts),
        }
    }

    fn two_trajectories(self) -> Result<Measured, LyapunovError> {
        let (l, u) = match self.model {
            PlanModel::LateralTorsional(m) => {
                largest_two_trajectories(m, self.dt, &self.start, &self.opts, 1e-6)
            }
            PlanModel::Torsional(m) => {
                largest_two_trajectories(m, self.dt, &self.start, &self.opts, 1e-6)
            }
            PlanModel::Oscillator(m) => {
                largest_two_trajectories(m, self.dt, &self.start, &self.opts, 1e-6)
            }
        }?;
        Ok(Measured {
            exponents: vec![l],
            uncertainty: vec![u],
            sum: f64::NAN,
            divergence: f64::NAN,
            measured_time: self.opts.steps as f64 * self.dt,
            pair_uncertainty: None,
        })
    }
}

/// Checks that a case's exponents can be measured; returns the steps measured.
fn measured_steps(
    p: &crate::params::Params,
    spec: &crate::sim::CaseSpec,
    dt: f64,
    window: &crate::analysis::SteadyWindow,
    settings: &LyapunovSettings,
) -> Result<u64, LyapunovError> {
    if spec.integrator.method != crate::solver::Method::Newmark {
        return Err(LyapunovError::Unsupported(format!(
            "Lyapunov exponents are measured on the Newmark trajectory (the paper's method); \
             this run uses {}: use --method newmark",
            spec.integrator.method
        )));
    }
    if !p.options.mesh_damping_in_backlash {
        return Err(LyapunovError::Unsupported(DISCONTINUOUS_FIELD.into()));
    }
    let measure_s = settings.measure_s.unwrap_or(window.steps() as f64 * dt);
    if !(measure_s.is_finite() && measure_s > 0.0) {
        return Err(LyapunovError::OutOfRange {
            name: "lyapunov-time",
            value: crate::params::echo_f64(measure_s),
            allowed: "a finite time > 0 s",
        });
    }
    let steps = (measure_s / dt).round().max(2.0);
    if steps > spec.limits.max_steps {
        return Err(LyapunovError::OutOfRange {
            name: "lyapunov-time",
            value: crate::params::echo_f64(measure_s),
            allowed: "at most --max-steps steps of the run's step",
        });
    }
    Ok(steps as u64)
}

fn spectrum_options(
    settings: &LyapunovSettings,
    transient_steps: u64,
    steps: u64,
) -> SpectrumOptions {
    SpectrumOptions {
        transient_steps,
        steps,
        reorthonormalise_every: settings.reorthonormalise_every.max(1),
        count: settings.exponents.clamp(1, 8),
    }
}

fn plan_model(p: &crate::params::Params, spec: &crate::sim::CaseSpec) -> PlanModel {
    use crate::model::{LateralTorsionalModel, ModelKind, OscillatorModel, TorsionalModel};
    match spec.model {
        ModelKind::LateralTorsional => {
            PlanModel::LateralTorsional(LateralTorsionalModel::new(p, spec.omega))
        }
        ModelKind::Torsional => PlanModel::Torsional(TorsionalModel::new(p, spec.omega)),
        ModelKind::Sdof | ModelKind::Duffing => {
            PlanModel::Oscillator(OscillatorModel::new(p, spec.omega))
        }
    }
}

/// Checks a finished case's measurement and plans it.
fn plan(
    p: &crate::params::Params,
    spec: &crate::sim::CaseSpec,
    r: &crate::sim::CaseResult,
    settings: &LyapunovSettings,
) -> Result<Plan, LyapunovError> {
    let dt = r.grid.dt;
    let steps = measured_steps(p, spec, dt, &r.window, settings)?;
    // The tangent vectors start where the run's steady window starts (its first kept sample:
    // the state the run reached after its transient, on its time grid), align for a quarter of
    // the window, then measure. Running the transient again would double the work.
    let (start, transient_steps) = match r.steady.first() {
        Some(s0) => (
            State {
                t: s0.t,
                q: s0.q,
                v: s0.v,
            },
            r.window.steps() / 4,
        ),
        None => (
            State {
                t: 0.0,
                ..spec.initial
            },
            r.window.start_step,
        ),
    };
    Ok(Plan {
        model: plan_model(p, spec),
        dt,
        start,
        opts: spectrum_options(settings, transient_steps, steps),
    })
}

/// A case run with its exponents, or why it has none (None: it diverged before they could be
/// measured, or they were not asked for).
pub type MeasuredRun = (
    Result<crate::sim::CaseResult, crate::sim::CaseError>,
    Option<Result<CaseLyapunov, LyapunovError>>,
);

/// Runs the cases and measures each one's exponents along the run itself (the sweep path).
///
/// With the tangent method the tangent vectors ride along the last part of each run in the
/// lockstep kernel: a run is handed over to [`run_tangent_queue_carrying`] a quarter window
/// before its steady window (the vectors align there) and carried to its end while they
/// measure over the steady window itself, so the trajectory is integrated once. The runs'
/// results are those of [`crate::sim::run_cases`] bit for bit. The two-trajectory method runs
/// the cases, then [`measure_cases`].
pub fn run_cases_measured(
    cases: &[(crate::params::Params, crate::sim::CaseSpec)],
    settings: &LyapunovSettings,
    progress: &(dyn Fn() + Sync),
) -> Vec<MeasuredRun> {
    if settings.method != LyapunovMethod::Tangent {
        let runs = crate::sim::run_cases_with_progress(cases, progress);
        let live: Vec<_> = runs
            .iter()
            .zip(cases)
            .filter_map(|(r, (p, _))| {
                r.as_ref()
                    .ok()
                    .filter(|r| r.diverged.is_none())
                    .map(|r| (p, &r.spec, r))
            })
            .collect();
        let mut measured = measure_cases(&live, settings).into_iter();
        return runs
            .into_iter()
            .map(|r| {
                let l = match &r {
                    Ok(r) if r.diverged.is_none() => measured.next(),
                    _ => None,
                };
                (r, l)
            })
            .collect();
    }
    let mut carrier = Carrier {
        cases,
        settings,
        plans: (0..cases.len()).map(|_| None).collect(),
        spectra: (0..cases.len()).map(|_| None).collect(),
    };
    let runs = crate::sim::run_cases_handing_over(cases, progress, Some(&mut carrier));
    runs.into_iter()
        .enumerate()
        .map(|(i, r)| {
            let l = match (&r, carrier.plans[i].take()) {
                (Ok(r), _) if r.diverged.is_some() => None,
                (Ok(_), Some(Err(e))) => Some(Err(e)),
                (Ok(r), Some(Ok(_))) => carrier.spectra[i]
                    .take()
                    .map(|m| m.map(|l| conclude(r, LyapunovMethod::Tangent, Measured::from(l)))),
                _ => None,
            };
            (r, l)
        })
        .collect()
}

/// The second stage of [`run_cases_measured`]: plans each case's hand-over and carries the
/// runs on with their tangent vectors.
struct Carrier<'c> {
    cases: &'c [(crate::params::Params, crate::sim::CaseSpec)],
    settings: &'c LyapunovSettings,
    /// Per case: (steps the vectors align, steps measured, step [s]), or why there is no
    /// measurement.
    plans: Vec<Option<Result<(u64, u64, f64), LyapunovError>>>,
    spectra: Vec<Option<Result<LyapunovSpectrum, LyapunovError>>>,
}

impl crate::sim::HandOver for Carrier<'_> {
    fn at_step(
        &mut self,
        case: usize,
        grid: &crate::analysis::TimeGrid,
        window: &crate::analysis::SteadyWindow,
    ) -> Option<u64> {
        let (p, spec) = &self.cases[case];
        // The vectors align over the last quarter window of the transient (less if the
        // transient is shorter), then measure over the steady window.
        let plan = measured_steps(p, spec, grid.dt, window, self.settings)
            .map(|steps| ((window.steps() / 4).min(window.start_step), steps, grid.dt));
        let at = plan
            .as_ref()
            .ok()
            .map(|(align, _, _)| window.start_step - align);
        self.plans[case] = Some(plan);
        at
    }

    fn carry(&mut self, cases: &[usize], runs: &mut [Option<crate::solver::RunOn<'_>>]) {
        let jobs: Vec<TangentJob> = cases
            .iter()
            .zip(runs.iter())
            .map(|(&i, run)| {
                let (p, spec) = &self.cases[i];
                // at_step handed over planned cases only.
                let (align, steps, dt) = match &self.plans[i] {
                    Some(Ok(a)) => *a,
                    _ => (0, 0, spec.integrator.dt),
                };
                Plan {
                    model: plan_model(p, spec),
                    dt,
                    start: run.as_ref().map_or(State::rest(), |r| r.final_state),
                    opts: spectrum_options(self.settings, align, steps),
                }
                .tangent_job()
            })
            .collect();
        let spectra = match (jobs.len() > 1, self.settings.exponents <= 2) {
            (true, true) => run_tangent_queue_carrying::<8, 2>(&jobs, runs),
            (true, false) => run_tangent_queue_carrying::<8, 8>(&jobs, runs),
            (false, true) => run_tangent_queue_carrying::<1, 2>(&jobs, runs),
            (false, false) => run_tangent_queue_carrying::<1, 8>(&jobs, runs),
        };
        for (&i, l) in cases.iter().zip(spectra) {
            self.spectra[i] = Some(l);
        }
    }
}

/// The refusal of the model option that makes the vector field jump at δ = ±b.
pub(super) const DISCONTINUOUS_FIELD: &str =
    "Lyapunov exponents need a vector field that is continuous at δ = ±b: with \
     options.mesh_damping_in_backlash = false the damping force jumps there and the \
     tangent vectors would need saltation matrices, which gearscope does not apply; \
     set options.mesh_damping_in_backlash = true";

/// The evidence and the motion class of a measured case.
fn conclude(r: &crate::sim::CaseResult, method: LyapunovMethod, m: Measured) -> CaseLyapunov {
    let Measured {
        exponents,
        mut uncertainty,
        sum,
        divergence,
        measured_time,
        mut pair_uncertainty,
    } = m;
    // Too short to resolve an exponent: no verdict, and uncertainties that cover the truth
    // (a long measurement keeps its own).
    let resolved = resolves(measured_time, r.grid.common_period());
    if !resolved {
        let floor = short_measurement_floor(measured_time);
        for u in uncertainty.iter_mut().chain(pair_uncertainty.as_mut()) {
            *u = u.max(floor);
        }
    }
    let steady = r.steady();
    let evidence = MotionEvidence {
        lle_per_s: exponents[0],
        lle_uncertainty_per_s: uncertainty[0],
        second_per_s: exponents.get(1).copied(),
        second_uncertainty_per_s: uncertainty.get(1).copied(),
        pair_uncertainty_per_s: pair_uncertainty,
        resolution_per_s: 1.0 / measured_time,
        section_period_revs: match steady.motion {
            crate::analysis::Motion::Periodic(n) => Some(n),
            _ => None,
        },
        poincare_clusters: steady.poincare_clusters,
        revs_per_common_period: r.grid.revs_per_common_period as u32,
        broadband_fraction: broadband_fraction(
            &steady.delta_spectrum.amplitude,
            r.window.common_periods.max(1) as usize,
        ),
    };
    CaseLyapunov {
        method,
        exponents_per_s: exponents,
        uncertainty_per_s: uncertainty,
        common_period_s: r.grid.common_period(),
        sum_per_s: sum,
        divergence_mean_per_s: divergence,
        measured_s: measured_time,
        motion: if resolved {
            classify(&evidence)
        } else {
            MotionClass::Undetermined
        },
        evidence,
    }
}

/// What one measurement gives, whichever the method.
struct Measured {
    exponents: Vec<f64>,
    uncertainty: Vec<f64>,
    sum: f64,
    divergence: f64,
    measured_time: f64,
    pair_uncertainty: Option<f64>,
}

impl From<LyapunovSpectrum> for Measured {
    /// The tangent method's spectrum.
    fn from(l: LyapunovSpectrum) -> Measured {
        Measured {
            exponents: l.exponents,
            uncertainty: l.uncertainty,
            sum: l.sum,
            divergence: l.divergence_mean,
            measured_time: l.measured_time,
            pair_uncertainty: l.pair_uncertainty,
        }
    }
}
