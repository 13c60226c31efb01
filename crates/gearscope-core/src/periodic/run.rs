//! Orbits and branches of a parameter set, whichever model it runs: the model built at each
//! parameter value, its forcing period and step grid, the guesses, and the dispatch to the
//! generic shooting and continuation.

use super::continuation::{continue_branch, Branch, BranchPoint, BranchSpec};
use super::shooting::{find_orbit, Orbit, OrbitProblem, ShootingSettings};
use super::{PeriodicError, DISCONTINUOUS_FIELD};
use crate::kernel::NewmarkModel;
use crate::model::{LateralTorsionalModel, ModelKind, OscillatorModel, TorsionalModel};
use crate::params::{common_period_s, OperatingPoint, Params};
use crate::solver::{Newmark, RunStats, State};

/// Where Newton starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Guess {
    /// The state after `periods` orbit periods of a run from rest (the static equilibrium for
    /// the gear models).
    Simulate { periods: usize },
    /// A given state at t = 0.
    State(State),
}

/// One orbit's settings beside the parameter set.
#[derive(Debug, Clone)]
pub struct OrbitSettings {
    pub kind: ModelKind,
    /// ω [rad/s] (Ω for the reduced models).
    pub omega: f64,
    /// Forcing periods Tc in the orbit's period.
    pub periods: usize,
    /// The largest step [s]; None: the model's default at this speed.
    pub dt_max_s: Option<f64>,
    pub shooting: ShootingSettings,
}

fn check(p: &Params, s: &OrbitSettings) -> Result<(), PeriodicError> {
    if !p.options.mesh_damping_in_backlash {
        return Err(PeriodicError::Unsupported(DISCONTINUOUS_FIELD.into()));
    }
    if s.periods == 0 || s.periods > 64 {
        return Err(PeriodicError::OutOfRange {
            name: "--periods".into(),
            value: s.periods.to_string(),
            allowed: "a whole number of forcing periods in 1..=64".into(),
        });
    }
    s.kind.check_params(p)?;
    Ok(())
}

/// The forcing period Tc [s] of `p` at `omega`: the common period of mesh and shafts (2π/Ω for
/// the reduced models, whose sets have one tooth a wheel).
pub fn forcing_period_s(p: &Params, omega: f64) -> f64 {
    common_period_s(p.gear.z1, p.gear.z2, omega)
}

/// The problem of model `M` (built by `make`) at the operating point, with `steps` steps or
/// the grid's own.
fn problem_at<M: NewmarkModel + Clone>(
    make: fn(&Params, f64) -> M,
    point: &OperatingPoint,
    s: &OrbitSettings,
    steps: Option<usize>,
) -> OrbitProblem<M> {
    let model = make(&point.params, point.omega);
    let tc = forcing_period_s(&point.params, point.omega);
    let dt = s.dt_max_s.unwrap_or_else(|| s.kind.default_dt(point.omega));
    let mut problem = OrbitProblem::new(model, tc, s.periods, dt);
    if let Some(n) = steps {
        problem.steps = n;
        problem.flow.dt_s = problem.period_s / n as f64;
    }
    problem
}

/// The start of Newton: scaled unknowns at t = 0.
fn guess_state<M: NewmarkModel + Clone>(
    problem: &OrbitProblem<M>,
    p: &Params,
    kind: ModelKind,
    guess: &Guess,
) -> Result<Vec<f64>, PeriodicError> {
    match guess {
        Guess::State(s) => Ok(problem.coords.pack(s)),
        Guess::Simulate { periods } => {
            let start = if kind.is_reduced() {
                State::rest()
            } else {
                let q = crate::linear::static_equilibrium(p).q;
                State {
                    t: 0.0,
                    q,
                    v: [0.0; 4],
                }
            };
            let mut stepper = Newmark::new(&problem.model, problem.flow.dt_s, &start);
            let mut stats = RunStats::default();
            let bound = problem.flow.divergence_bound_m;
            for _ in 0..periods * problem.steps {
                let smp = stepper.step(&mut stats);
                if !(smp.delta.abs() <= bound) {
                    return Err(PeriodicError::Diverged { t_s: smp.t });
                }
            }
            let mut s = stepper.state();
            s.t = 0.0;
            Ok(problem.coords.pack(&s))
        }
    }
}

macro_rules! dispatch {
    ($kind:expr, $f:ident ( $($arg:expr),* )) => {
        match $kind {
            ModelKind::LateralTorsional => $f::<LateralTorsionalModel>(LateralTorsionalModel::new, $($arg),*),
            ModelKind::Torsional => $f::<TorsionalModel>(TorsionalModel::new, $($arg),*),
            ModelKind::Sdof | ModelKind::Duffing => $f::<OscillatorModel>(OscillatorModel::new, $($arg),*),
        }
    };
}

fn orbit_of<M: NewmarkModel + Clone>(
    make: fn(&Params, f64) -> M,
    p: &Params,
    s: &OrbitSettings,
    guess: &Guess,
) -> Result<Orbit, PeriodicError> {
    let point = OperatingPoint {
        params: p.clone(),
        omega: s.omega,
    };
    let problem = problem_at(make, &point, s, None);
    let x0 = guess_state(&problem, p, s.kind, guess)?;
    find_orbit(&problem, &x0, &s.shooting)
}

/// The periodic orbit of `p` at `s.omega` near `guess`.
pub fn orbit(p: &Params, s: &OrbitSettings, guess: &Guess) -> Result<Orbit, PeriodicError> {
    check(p, s)?;
    dispatch!(s.kind, orbit_of(p, s, guess))
}

#[allow(clippy::too_many_arguments)]
fn branch_of<M: NewmarkModel + Clone>(
    make: fn(&Params, f64) -> M,
    p: &Params,
    s: &OrbitSettings,
    spec: &BranchSpec,
    guess: &Guess,
    progress: &mut dyn FnMut(&BranchPoint),
    cancel: &dyn Fn() -> bool,
) -> Result<(Orbit, Branch), PeriodicError> {
    let base = OperatingPoint {
        params: p.clone(),
        omega: s.omega,
    };
    let key = spec.param.clone();
    let build = move |x: f64, steps: Option<usize>| -> Result<OrbitProblem<M>, PeriodicError> {
        let mut point = base.clone();
        point.set(&key, x)?;
        Ok(problem_at(make, &point, s, steps))
    };
    let start_problem = build(spec.from, None)?;
    let mut start_params = p.clone();
    if spec.param != "omega" {
        start_params.set_f64(&spec.param, spec.from)?;
    }
    let x0 = guess_state(&start_problem, &start_params, s.kind, guess)?;
    let start = find_orbit(&start_problem, &x0, &s.shooting)?;
    let branch = continue_branch(spec, &build, start.clone(), spec.from, progress, cancel)?;
    Ok((start, branch))
}

/// The branch of period-`s.periods` orbits of `p` over `spec`, from the orbit near `guess` at
/// `spec.from` (the other quantities at `p` and `s.omega`).
pub fn branch(
    p: &Params,
    s: &OrbitSettings,
    spec: &BranchSpec,
    guess: &Guess,
    progress: &mut dyn FnMut(&BranchPoint),
    cancel: &dyn Fn() -> bool,
) -> Result<(Orbit, Branch), PeriodicError> {
    check(p, s)?;
    if !(spec.from.is_finite() && spec.to.is_finite() && spec.from != spec.to) {
        return Err(PeriodicError::OutOfRange {
            name: "--from/--to".into(),
            value: format!("{}..{}", spec.from, spec.to),
            allowed: "two different finite values".into(),
        });
    }
    dispatch!(s.kind, branch_of(p, s, spec, guess, progress, cancel))
}
