//! Basins of attraction over a grid of initial states (`gearscope basins`).
//!
//! Design:
//! - The grid varies two state coordinates, named as in the trajectory CSV (`y1`, `theta1`,
//!   `y2`, `theta2`, `dy1`, `dtheta1`, `dy2`, `dtheta2`), or `x` and `dx` for the oscillators,
//!   whose x is the mesh deflection δ = θ1 − e(t) of their equivalent pair (x sets θ1 so that
//!   δ = x at the start, dx sets θ̇1 so that δ̇ = dx). The other coordinates come from a base
//!   state: the static equilibrium (gear models), rest (oscillators), or one given. A
//!   coordinate the model does not move is an error naming it and the allowed ones.
//! - Every cell starts at t0 = phase·Tc (rounded to whole steps) and is sampled once per
//!   forcing period Tc (the common period; 2π/Ω for the oscillators) on a sweep's step grid
//!   (whole steps a period, none longer than dt_max). It stops when its section points recur:
//!   for the least p ≤ P, each of the last 2p points lies within `recurrence_tol` of the point
//!   p periods before it, so a whole cycle has repeated twice. Distances are the max norm of
//!   scaled coordinates: lengths over the model's length scale, angles as arcs on the base
//!   circles, velocities also over the larger of the mesh-mode and mesh frequencies. The 2-DOF
//!   model's rigid rotation (no shaft spring holds it) is neutral: its cells recur in (δ, δ̇).
//!   A cell that has not recurred after `max_periods` is `unresolved` (chaos, quasi-periodic
//!   motion, a period above P or a long transient), one beyond the model's divergence bound
//!   `diverged`; neither is ever merged into an attractor.
//! - Cells run in rounds of [`CHUNK_PERIODS`] periods through the lockstep Newmark batch (8
//!   lanes, each lane its own cell and bit for bit as alone), split over the threads; the
//!   unfinished ones restart from their final states (acceleration from the equations). The
//!   rounds are the same whatever the thread count, and so is every number.
//! - Attractors: a recurred cell's cycle is first reduced to its least period (points within
//!   `cluster_tol` of the point d later); cells are then taken in index order, each joining
//!   the first attractor of its period whose point set matches its own within `cluster_tol`
//!   (every point of either near a point of the other), or founding a new one. Ids go by
//!   cell count, largest first (ties: the first cell).
//! - Each attractor is described from its first cell's state: its cycle run once more (δ's
//!   extremes, mean, half range and first harmonic at the mesh frequency; contact class as
//!   the sweeps define it, from δmin against ±b) and the orbit through it found by Newton
//!   shooting ([`super::orbit`]): multipliers, stability, λ1 = ln|μ1|/(pTc). A stable orbit
//!   near the state is the check that the attractor is one.
//! - Fractions over all N cells, with the binomial standard error √(f(1−f)/N) of basin
//!   stability (Menck, Heitzig, Marwan and Kurths, Nature Physics 9, 89–92, 2013), which reads
//!   the grid as a sample of its region.
//! - Shards: cells are computed by index ([`run_cells`]; a shard is a contiguous range of rows,
//!   [`shard_cells`]) and classified once all of them are there ([`classify`]): the same
//!   attractors and ids however the cells were computed.

use super::flow::Coordinates;
use super::run::{forcing_period_s, orbit, Guess, OrbitSettings};
use super::shooting::ShootingSettings;
use crate::analysis::Impact;
use crate::kernel::{ModelLanes, NewmarkModel};
use crate::model::ModelKind;
use crate::params::{echo_f64, ParamError, Params};
use crate::solver::{run_newmark_batch, Divergence, Newmark, NewmarkJob, RunStats, Sample, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Forcing periods a round runs before its cells are checked and the unfinished ones go on.
pub const CHUNK_PERIODS: usize = 4;
/// The longest cycle an attractor may have, in forcing periods.
pub const MAX_PERIOD: usize = 8;
/// The label of a cell that never recurred, and of one that diverged (`basins.csv`).
pub const UNRESOLVED_LABEL: i64 = -1;
pub const DIVERGED_LABEL: i64 = -2;
const MAX_AXIS_CELLS: usize = 4096;
const GEAR_NAMES: [&str; 8] = [
    "y1", "theta1", "y2", "theta2", "dy1", "dtheta1", "dy2", "dtheta2",
];

/// Why no basins came out.
#[derive(Debug, thiserror::Error)]
pub enum BasinError {
    #[error("`{name}` is not a state coordinate of the {model} model: allowed {allowed}{note}")]
    Coordinate {
        name: String,
        model: &'static str,
        allowed: String,
        note: &'static str,
    },
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: String,
        value: String,
        allowed: String,
    },
    #[error(transparent)]
    Params(#[from] ParamError),
}

/// The coordinates a grid of model `kind` may vary, as the trajectory CSV names them.
pub fn grid_coordinates(kind: ModelKind) -> Vec<&'static str> {
    match kind {
        ModelKind::LateralTorsional => GEAR_NAMES.to_vec(),
        ModelKind::Torsional => vec!["theta1", "theta2", "dtheta1", "dtheta2"],
        ModelKind::Sdof | ModelKind::Duffing => vec!["x", "dx"],
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Coordinate {
    /// Entry i of (q, q̇).
    Entry(usize),
    X,
    Dx,
}

fn coordinate(kind: ModelKind, name: &str) -> Result<Coordinate, BasinError> {
    let allowed = grid_coordinates(kind);
    let refused = || BasinError::Coordinate {
        name: name.into(),
        model: kind.name(),
        allowed: allowed.join(", "),
        note: match kind {
            ModelKind::Torsional => " (the 2-DOF model holds y1 = y2 = 0)",
            ModelKind::Sdof | ModelKind::Duffing => {
                " (x is the mesh deflection, dx its rate; the held gear and the lateral \
                 coordinates do not move)"
            }
            ModelKind::LateralTorsional => "",
        },
    };
    if !allowed.contains(&name) {
        return Err(refused());
    }
    match name {
        "x" => Ok(Coordinate::X),
        "dx" => Ok(Coordinate::Dx),
        _ => GEAR_NAMES
            .iter()
            .position(|n| *n == name)
            .map(Coordinate::Entry)
            .ok_or_else(refused),
    }
}

/// One axis of the grid: `n` values of `coordinate` from `from` to `to`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinAxis {
    pub coordinate: String,
    pub from: f64,
    pub to: f64,
    pub n: usize,
}

impl BasinAxis {
    pub fn new(coordinate: &str, from: f64, to: f64, n: usize) -> BasinAxis {
        BasinAxis {
            coordinate: coordinate.into(),
            from,
            to,
            n,
        }
    }

    /// The values (from·(n−1−i) + to·i)/(n−1), the ends exact: a range symmetric about 0 gives
    /// values that are exact negatives of each other (v[n−1−i] = −v[i]), so a symmetric grid
    /// is symmetric in floating point too.
    pub fn values(&self) -> Vec<f64> {
        let n = self.n.max(1);
        if n == 1 {
            return vec![self.from];
        }
        let m = (n - 1) as f64;
        (0..n)
            .map(|i| match i {
                0 => self.from,
                _ if i == n - 1 => self.to,
                _ => (self.from * (m - i as f64) + self.to * i as f64) / m,
            })
            .collect()
    }
}

/// What a basin computation is: the model, the grid and the rules of recurrence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinSpec {
    pub model: ModelKind,
    /// ω [rad/s] (Ω for the oscillators).
    pub omega: f64,
    /// The grid: x across (index ix), y up (index iy); cell index iy·nx + ix.
    pub x: BasinAxis,
    pub y: BasinAxis,
    /// The coordinates the grid does not set; None: the static equilibrium (gear models) or
    /// rest (oscillators). Its time is replaced by t0.
    pub base: Option<State>,
    /// Start and section phase as a fraction of Tc in [0, 1), rounded to whole steps.
    pub phase: f64,
    /// Forcing periods a cell may run before it is unresolved.
    pub max_periods: usize,
    /// The longest cycle looked for (at most [`MAX_PERIOD`]).
    pub max_period: usize,
    /// Recurrence: each of the last 2p section points within this of the one p before (scaled).
    pub recurrence_tol: f64,
    /// Two cells share an attractor when their cycles match within this (scaled).
    pub cluster_tol: f64,
    /// The largest step [s]; None: the model's default at this speed.
    pub dt_max_s: Option<f64>,
    /// Most integration steps of one cell (max_periods × steps a period is refused beyond).
    pub max_steps: f64,
}

impl BasinSpec {
    pub const DEFAULT_MAX_PERIODS: usize = 400;
    pub const DEFAULT_RECURRENCE_TOL: f64 = 1e-6;
    pub const DEFAULT_CLUSTER_TOL: f64 = 1e-3;

    /// The spec of a grid with the defaults: from the equilibrium or rest, phase 0, at most 400
    /// periods, cycles up to 8 periods, tolerances 1e-6 and 1e-3, the model's step.
    pub fn new(model: ModelKind, omega: f64, x: BasinAxis, y: BasinAxis) -> BasinSpec {
        BasinSpec {
            model,
            omega,
            x,
            y,
            base: None,
            phase: 0.0,
            max_periods: Self::DEFAULT_MAX_PERIODS,
            max_period: MAX_PERIOD,
            recurrence_tol: Self::DEFAULT_RECURRENCE_TOL,
            cluster_tol: Self::DEFAULT_CLUSTER_TOL,
            dt_max_s: None,
            max_steps: crate::sim::CaseLimits::DEFAULT_MAX_STEPS,
        }
    }

    pub fn cells(&self) -> usize {
        self.x.n * self.y.n
    }

    fn dt_max(&self) -> f64 {
        self.dt_max_s
            .unwrap_or_else(|| self.model.default_dt(self.omega))
    }

    /// Steps a forcing period, as [`super::OrbitProblem::new`] counts them: ⌈Tc/dt_max⌉.
    pub fn steps_per_period(&self, p: &Params) -> f64 {
        (forcing_period_s(p, self.omega) / self.dt_max())
            .ceil()
            .max(1.0)
    }

    /// Every check, before any work.
    pub fn validate(&self, p: &Params) -> Result<(), BasinError> {
        self.model.check_params(p)?;
        let bad = |name: &str, value: String, allowed: &str| -> Result<(), BasinError> {
            Err(BasinError::OutOfRange {
                name: name.into(),
                value,
                allowed: allowed.into(),
            })
        };
        let omega = if self.model.is_reduced() {
            &crate::params::OMEGA_REDUCED
        } else {
            &crate::params::OMEGA
        };
        if !omega.admits(self.omega) {
            return bad("--omega", echo_f64(self.omega), &omega.allowed());
        }
        let cx = coordinate(self.model, &self.x.coordinate)?;
        if coordinate(self.model, &self.y.coordinate)? == cx {
            return bad(
                "--y",
                self.y.coordinate.clone(),
                "a coordinate other than --x's",
            );
        }
        for (axis, a) in [("x", &self.x), ("y", &self.y)] {
            let finite = a.from.is_finite() && a.to.is_finite();
            if !(finite && (a.from < a.to || (a.n == 1 && a.from == a.to))) {
                let value = format!("{}..{}", echo_f64(a.from), echo_f64(a.to));
                let allowed = "finite values, from < to (equal with one cell)";
                return bad(&format!("--{axis}-from/--{axis}-to"), value, allowed);
            }
            if !(1..=MAX_AXIS_CELLS).contains(&a.n) {
                return bad(&format!("--n{axis}"), a.n.to_string(), "1 to 4096 cells");
            }
        }
        if !(0.0..1.0).contains(&self.phase) {
            return bad(
                "--phase",
                echo_f64(self.phase),
                "a fraction of Tc in [0, 1)",
            );
        }
        if !(1..=1_000_000).contains(&self.max_periods) {
            let value = self.max_periods.to_string();
            return bad("--max-periods", value, "1 to 1000000 forcing periods");
        }
        if !(1..=MAX_PERIOD).contains(&self.max_period) {
            return bad("--max-period", self.max_period.to_string(), "1 to 8");
        }
        if !(self.recurrence_tol.is_finite() && self.recurrence_tol > 0.0) {
            return bad(
                "--tol",
                echo_f64(self.recurrence_tol),
                "a finite number > 0",
            );
        }
        if !(self.cluster_tol.is_finite() && self.cluster_tol >= self.recurrence_tol) {
            return bad(
                "--cluster-tol",
                echo_f64(self.cluster_tol),
                "finite, at least --tol",
            );
        }
        if let Some(s) = &self.base {
            if !s.q.iter().chain(&s.v).all(|x| x.is_finite()) {
                return bad(
                    "--base",
                    "a state".into(),
                    "finite positions and velocities",
                );
            }
        }
        let mesh_period = std::f64::consts::TAU / (f64::from(p.gear.z1) * self.omega);
        let dt = self.dt_max();
        if !(dt.is_finite() && dt > 0.0 && dt <= mesh_period) {
            let allowed = format!("a step > 0 of at most the mesh period {mesh_period:e}");
            return bad("--dt", echo_f64(dt), &allowed);
        }
        let per_cell = self.steps_per_period(p) * self.max_periods as f64;
        if !(per_cell <= self.max_steps && per_cell < 1e15) {
            let value = format!("{per_cell:e} steps a cell (--max-periods × steps a period)");
            let allowed = format!("at most --max-steps = {:e}", self.max_steps);
            return bad("--max-periods", value, &allowed);
        }
        if self.cells() > 16_777_216 {
            return bad(
                "--nx × --ny",
                self.cells().to_string(),
                "at most 2^24 cells",
            );
        }
        Ok(())
    }
}

/// A cell's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "kebab-case")]
pub enum CellOutcome {
    /// Its section points recur with `period`: `points` are the last cycle (scaled section
    /// coordinates, time order), `state` the last section state.
    Recurred {
        period: usize,
        periods_run: usize,
        points: Vec<[f64; 8]>,
        state: State,
    },
    Unresolved {
        periods_run: usize,
    },
    Diverged {
        periods_run: usize,
        t_s: f64,
        reason: String,
    },
}

impl CellOutcome {
    pub fn periods_run(&self) -> usize {
        match self {
            CellOutcome::Recurred { periods_run, .. }
            | CellOutcome::Unresolved { periods_run }
            | CellOutcome::Diverged { periods_run, .. } => *periods_run,
        }
    }
}

/// One finished cell (index iy·nx + ix).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinCell {
    pub index: usize,
    pub outcome: CellOutcome,
}

/// The cells of a run, in index order, and its work.
#[derive(Debug, Clone)]
pub struct CellRun {
    pub cells: Vec<BasinCell>,
    pub steps: u64,
    pub rounds: usize,
}

/// The section coordinates that recurrence and clustering compare.
#[derive(Debug, Clone)]
enum Recurrence {
    Scaled {
        index: Vec<usize>,
        scale: [f64; 8],
    },
    /// δ and δ̇ (the 2-DOF model, whose rigid rotation is neutral).
    Mesh {
        rb: [f64; 2],
        length: f64,
        rate: f64,
    },
}

impl Recurrence {
    fn of(kind: ModelKind, model: &dyn NewmarkModel) -> Recurrence {
        let (q_scale, _, live) = crate::lyapunov::tangent_coordinates(model);
        let s = model.scales();
        let rate = s.mesh_mode_rad_s.max(model.forcing().omega_mesh);
        if kind == ModelKind::Torsional {
            let (rb, length) = (s.rb_m, s.length_m);
            return Recurrence::Mesh {
                rb,
                length,
                rate: length * rate,
            };
        }
        let mut scale = [1.0; 8];
        for i in 0..4 {
            scale[i] = q_scale[i];
            scale[i + 4] = q_scale[i] * rate;
        }
        let index = (0..8).filter(|&i| live[i % 4]).collect();
        Recurrence::Scaled { index, scale }
    }

    fn point(&self, s: &State) -> [f64; 8] {
        let mut out = [0.0; 8];
        match self {
            Recurrence::Scaled { index, scale } => {
                for (k, &i) in index.iter().enumerate() {
                    let x = if i < 4 { s.q[i] } else { s.v[i - 4] };
                    out[k] = x / scale[i];
                }
            }
            Recurrence::Mesh { rb, length, rate } => {
                out[0] = (rb[0] * s.q[1] - rb[1] * s.q[3]) / length;
                out[1] = (rb[0] * s.v[1] - rb[1] * s.v[3]) / rate;
            }
        }
        out
    }
}

/// Max norm of a − b; NaN when either is (so that no comparison with it passes).
fn distance(a: &[f64; 8], b: &[f64; 8]) -> f64 {
    a.iter().zip(b).fold(0.0, |m: f64, (x, y)| {
        let d = (x - y).abs();
        if d > m || d.is_nan() {
            d
        } else {
            m
        }
    })
}

/// The least p ≤ `max_period` whose last 2p points each lie within `tol` of the one p before.
fn recurrence_period(h: &VecDeque<[f64; 8]>, max_period: usize, tol: f64) -> Option<usize> {
    let n = h.len();
    (1..=max_period).find(|&p| {
        n >= 3 * p && (0..2 * p).all(|j| distance(&h[n - 1 - j], &h[n - 1 - j - p]) <= tol)
    })
}

/// A cell still running: its state at the end of the last round and its section history.
struct Running {
    index: usize,
    state: State,
    history: VecDeque<[f64; 8]>,
    periods: usize,
}

/// One cell's round: its section states, how it ended, its final state and steps.
struct RoundOut {
    strobes: Vec<State>,
    result: Result<(), Divergence>,
    final_state: State,
    steps: u64,
}

/// The grid of a spec, ready to run.
struct Grid {
    model: Box<dyn NewmarkModel>,
    constants: ModelLanes<1>,
    recurrence: Recurrence,
    per_period: usize,
    dt: f64,
    dt_max: f64,
    t0: f64,
    phase_steps: usize,
    bound: f64,
    base: State,
    axes: [Coordinate; 2],
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl Grid {
    fn new(p: &Params, spec: &BasinSpec) -> Result<Grid, BasinError> {
        spec.validate(p)?;
        let model = crate::sim::build_model(spec.model, p, spec.omega);
        let per_period = spec.steps_per_period(p) as usize;
        let dt = forcing_period_s(p, spec.omega) / per_period as f64;
        let phase_steps = (spec.phase * per_period as f64).round() as usize % per_period;
        let t0 = phase_steps as f64 * dt;
        let mut base = spec.base.unwrap_or_else(|| match spec.model {
            ModelKind::Sdof | ModelKind::Duffing => State::rest(),
            _ => State {
                t: 0.0,
                q: crate::linear::static_equilibrium(p).q,
                v: [0.0; 4],
            },
        });
        base.t = t0;
        if spec.model == ModelKind::Torsional {
            (base.q[0], base.q[2], base.v[0], base.v[2]) = (0.0, 0.0, 0.0, 0.0);
        }
        Ok(Grid {
            constants: model.kernel_constants(),
            recurrence: Recurrence::of(spec.model, &*model),
            bound: model.scales().divergence_bound_m,
            model,
            per_period,
            dt,
            dt_max: spec.dt_max(),
            t0,
            phase_steps,
            base,
            axes: [
                coordinate(spec.model, &spec.x.coordinate)?,
                coordinate(spec.model, &spec.y.coordinate)?,
            ],
            xs: spec.x.values(),
            ys: spec.y.values(),
        })
    }

    /// Sets coordinate `c` of `s` to `value` (x and dx through δ, which is affine in θ1, θ̇1).
    fn put(&self, s: &mut State, c: Coordinate, value: f64) {
        let rb1 = self.model.scales().rb_m[0];
        match c {
            Coordinate::Entry(i) if i < 4 => s.q[i] = value,
            Coordinate::Entry(i) => s.v[i - 4] = value,
            Coordinate::X => {
                let delta = self.model.delta_at(s.t, &s.q);
                s.q[1] += (value - delta) / rb1;
            }
            Coordinate::Dx => {
                let e = self.model.evaluate_at(s.t, &s.q, &s.v, None);
                s.v[1] += (value - e.delta_dot) / rb1;
            }
        }
    }

    fn get(&self, s: &State, c: Coordinate) -> f64 {
        match c {
            Coordinate::Entry(i) if i < 4 => s.q[i],
            Coordinate::Entry(i) => s.v[i - 4],
            Coordinate::X => self.model.delta_at(s.t, &s.q),
            Coordinate::Dx => self.model.evaluate_at(s.t, &s.q, &s.v, None).delta_dot,
        }
    }

    fn initial(&self, index: usize) -> State {
        let nx = self.xs.len();
        let mut s = self.base;
        let mut set = [
            (self.axes[0], self.xs[index % nx]),
            (self.axes[1], self.ys[index / nx]),
        ];
        // A position before a rate (dx is set from δ̇ at the position already set).
        set.sort_by_key(|(c, _)| *c == Coordinate::Dx);
        for (c, value) in set {
            self.put(&mut s, c, value);
        }
        s
    }

    /// Runs cells from `starts` for `periods` forcing periods in one lockstep batch, sampling
    /// each at the end of every period.
    fn round(&self, starts: &[State], periods: usize) -> Vec<RoundOut> {
        let every = self.per_period as u64;
        let mut bufs: Vec<Vec<State>> =
            starts.iter().map(|_| Vec::with_capacity(periods)).collect();
        let quiet = || {};
        let (results, finals, steps) = {
            let mut observers: Vec<Box<dyn FnMut(&Sample) + '_>> = bufs
                .iter_mut()
                .map(|buf| {
                    Box::new(move |s: &Sample| {
                        buf.push(State {
                            t: s.t,
                            q: s.q,
                            v: s.v,
                        })
                    }) as Box<dyn FnMut(&Sample)>
                })
                .collect();
            let mut jobs: Vec<NewmarkJob<'_>> = observers
                .iter_mut()
                .zip(starts)
                .map(|(obs, s)| NewmarkJob {
                    initial: *s,
                    steps: every * periods as u64,
                    sample_every: every,
                    // The start itself is the last round's final section point.
                    observe_from: every,
                    bound: self.bound,
                    observe: obs.as_mut(),
                    final_state: *s,
                    stats: RunStats::default(),
                    on_end: &quiet,
                    continuation: None,
                })
                .collect();
            let models = vec![self.constants; jobs.len()];
            let dts = vec![self.dt; jobs.len()];
            let results = run_newmark_batch(&models, &dts, &mut jobs);
            let finals: Vec<State> = jobs.iter().map(|j| j.final_state).collect();
            let steps: Vec<u64> = jobs.iter().map(|j| j.stats.steps).collect();
            (results, finals, steps)
        };
        bufs.into_iter()
            .zip(results)
            .zip(finals.into_iter().zip(steps))
            .map(|((strobes, result), (final_state, steps))| RoundOut {
                strobes,
                result: result.map(|_| ()),
                final_state,
                steps,
            })
            .collect()
    }

    /// Books a round's section points on `cell`: its outcome, or None while it runs on.
    fn advance(&self, cell: &mut Running, out: RoundOut, spec: &BasinSpec) -> Option<CellOutcome> {
        let keep = 3 * spec.max_period;
        for s in &out.strobes {
            cell.periods += 1;
            cell.history.push_back(self.recurrence.point(s));
            if cell.history.len() > keep {
                cell.history.pop_front();
            }
            if let Some(period) =
                recurrence_period(&cell.history, spec.max_period, spec.recurrence_tol)
            {
                let n = cell.history.len();
                return Some(CellOutcome::Recurred {
                    period,
                    periods_run: cell.periods,
                    points: cell.history.range(n - period..).copied().collect(),
                    state: *s,
                });
            }
        }
        if let Err(d) = out.result {
            return Some(CellOutcome::Diverged {
                periods_run: cell.periods,
                t_s: d.t(),
                reason: d.to_string(),
            });
        }
        if cell.periods >= spec.max_periods {
            return Some(CellOutcome::Unresolved {
                periods_run: cell.periods,
            });
        }
        cell.state = out.final_state;
        None
    }
}

/// The cells of shard `k` of `n` (K from 0): a contiguous range of rows.
pub fn shard_cells(spec: &BasinSpec, k: usize, n: usize) -> Vec<usize> {
    let (ny, nx) = (spec.y.n, spec.x.n);
    let n = n.max(1);
    let rows = (k * ny / n)..((k + 1) * ny / n).min(ny);
    (rows.start * nx..rows.end * nx).collect()
}

/// Runs the cells `cells` (indices iy·nx + ix) until each recurs, diverges or reaches
/// `max_periods`; `on_done` sees each as it ends (between rounds, on the calling thread).
pub fn run_cells(
    p: &Params,
    spec: &BasinSpec,
    cells: &[usize],
    on_done: &mut dyn FnMut(&BasinCell),
) -> Result<CellRun, BasinError> {
    let grid = Grid::new(p, spec)?;
    let total = spec.cells();
    if let Some(&bad) = cells.iter().find(|&&i| i >= total) {
        return Err(BasinError::OutOfRange {
            name: "cell".into(),
            value: bad.to_string(),
            allowed: format!("an index below nx·ny = {total}"),
        });
    }
    let mut running: Vec<Running> = cells
        .iter()
        .map(|&index| Running {
            index,
            state: grid.initial(index),
            history: VecDeque::with_capacity(3 * spec.max_period + 1),
            periods: 0,
        })
        .collect();
    let mut finished = Vec::with_capacity(cells.len());
    let (mut steps, mut rounds, mut periods_done) = (0u64, 0usize, 0usize);
    let threads = rayon::current_num_threads().max(1);
    while !running.is_empty() {
        let periods = CHUNK_PERIODS.min(spec.max_periods.saturating_sub(periods_done));
        let starts: Vec<State> = running.iter().map(|r| r.state).collect();
        // A few pieces a thread, each filling the lanes; the pieces do not change the numbers.
        let piece = starts.len().div_ceil(4 * threads).clamp(8, 256).div_ceil(8) * 8;
        let outs: Vec<Vec<RoundOut>> = if periods == 0 {
            Vec::new()
        } else {
            starts
                .par_chunks(piece)
                .map(|chunk| grid.round(chunk, periods))
                .collect()
        };
        periods_done += periods;
        rounds += 1;
        let mut outs = outs.into_iter().flatten();
        let mut still = Vec::with_capacity(running.len());
        for mut cell in running {
            let outcome = match outs.next() {
                Some(out) => {
                    steps += out.steps;
                    grid.advance(&mut cell, out, spec)
                }
                None => Some(CellOutcome::Unresolved {
                    periods_run: cell.periods,
                }),
            };
            match outcome {
                Some(outcome) => {
                    let done = BasinCell {
                        index: cell.index,
                        outcome,
                    };
                    on_done(&done);
                    finished.push(done);
                }
                None => still.push(cell),
            }
        }
        running = still;
    }
    finished.sort_by_key(|c| c.index);
    Ok(CellRun {
        cells: finished,
        steps,
        rounds,
    })
}

/// A class's share of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Share {
    pub cells: usize,
    pub fraction: f64,
    /// √(f(1−f)/N).
    pub fraction_se: f64,
}

fn share(cells: usize, total: usize) -> Share {
    let n = total.max(1) as f64;
    let f = cells as f64 / n;
    Share {
        cells,
        fraction: f,
        fraction_se: (f * (1.0 - f) / n).sqrt(),
    }
}

/// The periodic orbit through an attractor, by shooting.
#[derive(Debug, Clone, Serialize)]
pub struct OrbitCheck {
    pub residual: f64,
    pub newton_iterations: usize,
    pub segments: usize,
    /// Floquet multipliers [re, im], largest modulus first, and that modulus.
    pub multipliers: Vec<[f64; 2]>,
    pub mu_max: f64,
    pub stable: bool,
    /// ln|μ1| / (p·Tc) [1/s] (per unit time τ for the oscillators).
    pub lambda1_per_s: f64,
    pub contact_class: &'static str,
    /// Max scaled distance between the orbit's start and the attractor's state there.
    pub distance: f64,
}

/// One attractor and what it is.
#[derive(Debug, Clone, Serialize)]
pub struct Attractor {
    pub id: usize,
    /// Its cycle in forcing periods Tc.
    pub period: usize,
    #[serde(flatten)]
    pub share: Share,
    /// The first cell that found it, and its state on the section (t = t0).
    pub first_cell: usize,
    pub state: State,
    /// The p section states of its cycle from `state` on, and their two grid coordinates.
    pub section_states: Vec<State>,
    pub section_points: Vec<[f64; 2]>,
    /// δ over the cycle [m] (x for the oscillators): extremes, mean, half range, first
    /// harmonic at the mesh (forcing) frequency.
    pub delta_min: f64,
    pub delta_max: f64,
    pub delta_mean: f64,
    pub delta_amplitude: f64,
    pub delta_a1: f64,
    /// `none`, `single` or `double` (δmin against ±b, as the sweeps' `impact`); None without
    /// backlash.
    pub contact_class: Option<&'static str>,
    pub orbit: Option<OrbitCheck>,
    /// Why shooting found no orbit (e.g. the 2-DOF model's neutral rotation).
    pub orbit_error: Option<String>,
}

/// The attractors of a grid and each cell's class.
#[derive(Debug, Clone, Serialize)]
pub struct Basins {
    pub attractors: Vec<Attractor>,
    /// One per cell (index iy·nx + ix): its attractor's id, [`UNRESOLVED_LABEL`] or
    /// [`DIVERGED_LABEL`].
    #[serde(skip)]
    pub labels: Vec<i64>,
    pub unresolved: Share,
    pub diverged: Share,
    pub forcing_period_s: f64,
    pub steps_per_period: usize,
    pub dt_s: f64,
    /// The section's time (the phase rounded to whole steps) [s] and its phase.
    pub t0_s: f64,
    pub phase: f64,
}

/// The points of `points` (a cycle) reduced to its least period.
fn least_cycle(points: &[[f64; 8]], tol: f64) -> &[[f64; 8]] {
    let p = points.len();
    (1..p)
        .find(|&d| {
            p.is_multiple_of(d) && (0..p).all(|i| distance(&points[i], &points[(i + d) % p]) <= tol)
        })
        .map_or(points, |d| &points[..d])
}

fn same_attractor(a: &[[f64; 8]], b: &[[f64; 8]], tol: f64) -> bool {
    let near = |x: &[f64; 8], set: &[[f64; 8]]| set.iter().any(|y| distance(x, y) <= tol);
    a.len() == b.len() && a.iter().all(|x| near(x, b)) && b.iter().all(|y| near(y, a))
}

/// The attractors of a complete set of cells (every index once, in order), each described.
pub fn classify(p: &Params, spec: &BasinSpec, cells: &[BasinCell]) -> Result<Basins, BasinError> {
    let grid = Grid::new(p, spec)?;
    let total = spec.cells();
    if cells.len() != total || cells.iter().enumerate().any(|(i, c)| c.index != i) {
        return Err(BasinError::OutOfRange {
            name: "cells".into(),
            value: format!("{} cells", cells.len()),
            allowed: format!("all {total} cells of the grid, in index order"),
        });
    }
    // (cycle, first cell, members)
    let mut found: Vec<(Vec<[f64; 8]>, usize, usize)> = Vec::new();
    let mut member = vec![None; total];
    for c in cells {
        let CellOutcome::Recurred { points, .. } = &c.outcome else {
            continue;
        };
        let cycle = least_cycle(points, spec.cluster_tol);
        let k = match found
            .iter()
            .position(|f| same_attractor(&f.0, cycle, spec.cluster_tol))
        {
            Some(k) => k,
            None => {
                found.push((cycle.to_vec(), c.index, 0));
                found.len() - 1
            }
        };
        found[k].2 += 1;
        member[c.index] = Some(k);
    }
    let mut order: Vec<usize> = (0..found.len()).collect();
    order.sort_by_key(|&k| (std::cmp::Reverse(found[k].2), found[k].1));
    let mut id_of = vec![0usize; found.len()];
    for (id, &k) in order.iter().enumerate() {
        id_of[k] = id;
    }
    let labels = cells
        .iter()
        .map(|c| match (&c.outcome, member[c.index]) {
            (_, Some(k)) => id_of[k] as i64,
            (CellOutcome::Diverged { .. }, _) => DIVERGED_LABEL,
            _ => UNRESOLVED_LABEL,
        })
        .collect::<Vec<_>>();
    let count = |label: i64| labels.iter().filter(|&&l| l == label).count();
    let mut attractors = Vec::with_capacity(order.len());
    for (id, &k) in order.iter().enumerate() {
        let (cycle, first, members) = &found[k];
        if let CellOutcome::Recurred { state, .. } = &cells[*first].outcome {
            let a = grid.describe(p, spec, state, cycle.len(), (id, *first));
            attractors.push(Attractor {
                share: share(*members, total),
                ..a
            });
        }
    }
    Ok(Basins {
        attractors,
        unresolved: share(count(UNRESOLVED_LABEL), total),
        diverged: share(count(DIVERGED_LABEL), total),
        labels,
        forcing_period_s: forcing_period_s(p, spec.omega),
        steps_per_period: grid.per_period,
        dt_s: grid.dt,
        t0_s: grid.t0,
        phase: grid.phase_steps as f64 / grid.per_period as f64,
    })
}

impl Grid {
    /// The attractor through `start` (a section state) with its cycle of `period`: the cycle
    /// run again and the orbit through it shot.
    fn describe(
        &self,
        p: &Params,
        spec: &BasinSpec,
        start: &State,
        period: usize,
        (id, first_cell): (usize, usize),
    ) -> Attractor {
        let n = self.per_period;
        let mut s = *start;
        s.t = self.t0;
        let mut stepper = Newmark::new(&*self.model, self.dt, &s);
        let mut stats = RunStats::default();
        // The step at which the forcing's phase is 0 again (where shooting starts).
        let phase0_step = (n - self.phase_steps) % n;
        let (mut phase0, mut sections) = (s, vec![s]);
        let w = self.model.forcing().omega_mesh;
        let (mut lo, mut hi, mut sum, mut cos, mut sin) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64, 0.0f64);
        let total = period * n;
        for k in 1..=total {
            let smp = stepper.step(&mut stats);
            let d = smp.delta;
            (lo, hi, sum) = (lo.min(d), hi.max(d), sum + d);
            let (sn, cs) = (w * smp.t).sin_cos();
            (cos, sin) = (cos + d * cs, sin + d * sn);
            if k == phase0_step {
                phase0 = stepper.state();
            }
            if k % n == 0 && k < total {
                sections.push(stepper.state());
            }
        }
        let b = self.model.backlash();
        let coords = Coordinates::of(&*self.model);
        let settings = OrbitSettings {
            kind: spec.model,
            omega: spec.omega,
            periods: period,
            dt_max_s: Some(self.dt_max),
            shooting: ShootingSettings::default(),
        };
        let mut guess = phase0;
        guess.t = 0.0;
        let (orbit_check, orbit_error) = match orbit(p, &settings, &Guess::State(guess)) {
            Ok(o) => {
                let (a, c) = (coords.pack(&o.state0), coords.pack(&guess));
                let distance = a
                    .iter()
                    .zip(&c)
                    .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
                let check = OrbitCheck {
                    residual: o.residual,
                    newton_iterations: o.newton_iterations,
                    segments: o.segments,
                    mu_max: o.mu_max(),
                    stable: o.stable,
                    lambda1_per_s: o
                        .floquet_exponents_per_s
                        .first()
                        .copied()
                        .unwrap_or(f64::NAN),
                    contact_class: o.contact_class(),
                    multipliers: o.multipliers,
                    distance,
                };
                (Some(check), None)
            }
            Err(e) => (None, Some(e.to_string())),
        };
        Attractor {
            id,
            period,
            share: share(0, 1),
            first_cell,
            state: s,
            section_points: sections
                .iter()
                .map(|x| [self.get(x, self.axes[0]), self.get(x, self.axes[1])])
                .collect(),
            section_states: sections,
            delta_min: lo,
            delta_max: hi,
            delta_mean: sum / total as f64,
            delta_amplitude: 0.5 * (hi - lo),
            delta_a1: 2.0 * cos.hypot(sin) / total as f64,
            contact_class: (b > 0.0).then(|| Impact::conventional(lo, b).as_str()),
            orbit: orbit_check,
            orbit_error,
        }
    }
}

/// Every cell of `spec` run and classified: the cells and the basins.
pub fn run_basins(
    p: &Params,
    spec: &BasinSpec,
    on_done: &mut dyn FnMut(&BasinCell),
) -> Result<(CellRun, Basins), BasinError> {
    let all: Vec<usize> = (0..spec.cells()).collect();
    let run = run_cells(p, spec, &all, on_done)?;
    let basins = classify(p, spec, &run.cells)?;
    Ok((run, basins))
}
