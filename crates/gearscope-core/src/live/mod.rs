//! The live run: one case stepped without an end (Newmark, RK4 or the adaptive method,
//! through [`GridStepper`]), whose parameters may change at any moment, continuing from the
//! current state with the forcing re-phased. It keeps ring buffers of its recent past and
//! analyses them with the same [`SteadyAnalysis`] as a finished case, into a [`Snapshot`].
//!
//! The window's simulation thread owns one; tests step it synchronously.
//!
//! The parameter set decides the model ([`LiveModel`]): the 4-DOF gear pair, or, for a reduced
//! set (`[sdof]`, `[duffing]`), its oscillator, whose time is τ = ω_n t and whose "speed" is
//! Ω. For those the settling time and the analysis window are whole forcing periods instead of
//! seconds (see [`live_timing`]); every other rule is the same.

use crate::analysis::{DeltaStats, Impact, Motion, Spectrum, SteadyAnalysis, TimeGrid};
use crate::lyapunov::{
    classify, resolves, short_measurement_floor, GearTangent, MotionClass, MotionEvidence,
    RunningLyapunov,
};
use crate::model::mesh_mode_estimate;
use crate::model::{Forcing, ModelKind};

mod model;
use crate::params::{Params, ReducedModel};
use crate::solver::{GridStepper, IntegratorSettings, RunStats, Sample, State};
pub use model::LiveModel;
use std::collections::VecDeque;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One row of the live waterfall: the steady-window spectrum of δ at one setting.
#[derive(Debug, Clone)]
pub struct WaterfallRow {
    pub omega: f64,
    pub b: f64,
    pub er: f64,
    /// The reduced model's table at this row (None for the gear pair): its units are then
    /// non-dimensional (frequencies per unit τ, amplitudes of x = δ/b).
    pub reduced: Option<ReducedModel>,
    pub f_r: f64,
    pub f_m: f64,
    /// Bin spacing [Hz] and amplitudes [m] up to [`SPECTRUM_MAX_MESH_ORDER`] f_m.
    pub df: f64,
    pub amplitude: Vec<f64>,
    /// Simulated time since the last change when the row was taken [s].
    pub t_s: f64,
}

/// The live λ1: its estimate so far and the motion it says (rates per second, or per unit
/// τ for the reduced models).
#[derive(Debug, Clone, PartialEq)]
pub struct LiveLyapunov {
    pub lle_per_s: f64,
    /// Every exponent measured (λ1 first): two of them.
    pub exponents_per_s: Vec<f64>,
    pub uncertainty_per_s: f64,
    pub lle_per_tc: f64,
    /// Time measured since the settling time [s].
    pub measured_s: f64,
    /// λ1 as it converged: (time into the measurement [s], estimate [1/s]).
    pub running: Vec<(f64, f64)>,
    pub motion: MotionClass,
}

/// What the UI draws: the newest state of the simulation and its analysis.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Counts published snapshots (views re-render when it changes).
    pub seq: u64,
    /// Generation of the settings this snapshot was computed with.
    pub generation: u64,
    pub params: Params,
    pub omega: f64,
    /// The integrator, with the step actually used (the grid's) [s].
    pub integrator: IntegratorSettings,
    /// Analysis sample interval [s].
    pub sample_interval_s: f64,
    pub f_r: f64,
    pub f_m: f64,
    /// Common period Tc [s] and driving-gear revolutions in it.
    pub common_period_s: f64,
    pub revs_per_common_period: u64,
    /// Analysis samples per revolution.
    pub samples_per_rev: usize,
    /// Simulated time since the last change (or restart) [s].
    pub t_since_change_s: f64,
    /// Settling time after a change [s]: the analysis window starts after it.
    pub settle_s: f64,
    /// The analysis window is complete and lies after the settling time.
    pub steady: bool,
    /// The last common period (at least two revolutions) of analysis samples.
    pub trace: Vec<Sample>,
    /// The last [`DISPLAY_MESH_PERIODS`] mesh periods at the integration step (or every
    /// few steps, so at most [`DISPLAY_TRACE_MAX`] samples): what a δ(t) view draws, where
    /// the analysis rate would cut impacts into straight segments.
    pub display_trace: Vec<Sample>,
    /// Poincaré points since the change: once per driving-gear revolution at φ1 = 2πk.
    pub poincare: Vec<Sample>,
    /// Steady-window analysis (None until the window is complete).
    pub spectrum: Option<Spectrum>,
    pub window_common_periods: u64,
    pub stats: Option<DeltaStats>,
    pub impact: Option<Impact>,
    pub motion: Option<Motion>,
    pub motion_text: String,
    pub waterfall: Arc<Vec<WaterfallRow>>,
    /// Counts changes of `waterfall` (a view re-renders when it changes).
    pub waterfall_generation: u64,
    /// The live λ1 (when switched on and measurable).
    pub lyapunov: Option<LiveLyapunov>,
    /// Why λ1 is not shown when it is switched on (settling, or not measurable here).
    pub lyapunov_note: Option<String>,
    /// Why the run stopped, if it diverged.
    pub diverged: Option<String>,
    pub paused: bool,
    /// Integration speed [steps/s] and simulated seconds per wall second.
    pub steps_per_s: f64,
    pub realtime_ratio: f64,
    /// The static equilibrium positions (for the exaggerated gear drawing).
    pub q_static: [f64; 4],
}

/// The spectrum is kept up to this many mesh orders.
pub const SPECTRUM_MAX_MESH_ORDER: f64 = 4.5;
/// Rows kept in the live waterfall.
pub const WATERFALL_ROWS: usize = 40;
/// Minimum settling time after a change [s] (the slowest linear mode decays by ~1e-3 in it).
pub const SETTLE_MIN_S: f64 = 0.04;
/// Settling time in common periods (whichever is longer).
pub const SETTLE_COMMON_PERIODS: f64 = 4.0;
/// The analysis window spans at least this long [s] and at least two common periods.
pub const WINDOW_MIN_S: f64 = 0.03;
/// A reduced model settles at least this many forcing periods (the whole-period counterpart
/// of [`SETTLE_MIN_S`])...
pub const REDUCED_SETTLE_PERIODS: f64 = 40.0;
/// ... and at least this long in τ = ω_n t: the ζ = 0.05 transient decays as e^(−ζτ), by
/// 5e-4 in it, as the gear pair's slowest mode does by ~1e-3 in [`SETTLE_MIN_S`].
pub const REDUCED_SETTLE_MIN_TAU: f64 = 150.0;
/// A reduced model's analysis window in forcing periods (spectral bins at Ω/8).
pub const REDUCED_WINDOW_PERIODS: u64 = 8;
/// While the sliders rest, a new waterfall row at most this often (wall time).
pub const WATERFALL_REST_INTERVAL: Duration = Duration::from_millis(500);
/// Poincaré points kept.
const POINCARE_KEPT: usize = 64;

/// Mesh periods of the display trace (the δ(t) view's window).
pub const DISPLAY_MESH_PERIODS: usize = 8;
/// Samples of the display trace at most (a few per pixel column of any view).
pub const DISPLAY_TRACE_MAX: usize = 8192;
/// The state of the running case.
pub struct LiveRun {
    params: Params,
    omega: f64,
    /// The integrator as requested (its step is shortened to the grid's).
    integrator: IntegratorSettings,
    generation: u64,
    grid: TimeGrid,
    forcing: Forcing,
    stepper: GridStepper<LiveModel>,
    stats: RunStats,
    /// Phase (in steps, modulo a revolution) of the stepper's grid index 0: grid index k is
    /// at φ1 = 2πm when (k + phase_offset) is a multiple of the steps per revolution.
    phase_offset: u64,
    ring: VecDeque<Sample>,
    ring_capacity: usize,
    /// The display trace: samples every `display_stride` steps, the grid index of the last.
    display: VecDeque<Sample>,
    display_last_k: Option<u64>,
    poincare: VecDeque<Sample>,
    t_since_change: f64,
    diverged: Option<String>,
    paused: bool,
    waterfall: Arc<Vec<WaterfallRow>>,
    waterfall_generation: u64,
    /// Simulated time (since the change) at which the last waterfall row ended.
    last_row_end_s: Option<f64>,
    last_row_wall: Option<Instant>,
    seq: u64,
    steps_total: u64,
    wall_start: Instant,
    speed_window: (Instant, u64, f64),
    steps_per_s: f64,
    realtime_ratio: f64,
    q_static: [f64; 4],
    cached_analysis: Option<(u64, Analysis)>,
    samples_total: u64,
    /// λ1 measured along the run (Newmark only), when switched on.
    lyapunov_on: bool,
    lyapunov: Option<RunningLyapunov<GearTangent<LiveModel>>>,
    lyapunov_note: Option<String>,
}

#[derive(Clone)]
struct Analysis {
    /// δ spectrum cut at [`SPECTRUM_MAX_MESH_ORDER`] f_m.
    spectrum: Spectrum,
    stats: DeltaStats,
    impact: Impact,
    motion: Motion,
    window_common_periods: u64,
}

impl LiveRun {
    pub fn new(
        params: Params,
        omega: f64,
        integrator: IntegratorSettings,
        generation: u64,
    ) -> LiveRun {
        let grid = grid_for(&params, omega, integrator.dt);
        let forcing = Forcing::new(&params, omega);
        let stepper = new_stepper(&params, omega, forcing, &integrator, &grid, &State::rest());
        let q_static = static_positions(&params);
        let mut run = LiveRun {
            params,
            omega,
            integrator,
            generation,
            grid,
            forcing,
            stepper,
            stats: RunStats::default(),
            phase_offset: 0,
            ring: VecDeque::new(),
            ring_capacity: 0,
            display: VecDeque::new(),
            display_last_k: None,
            poincare: VecDeque::new(),
            t_since_change: 0.0,
            diverged: None,
            paused: false,
            waterfall: Arc::new(Vec::new()),
            waterfall_generation: 0,
            last_row_end_s: None,
            last_row_wall: None,
            seq: 0,
            steps_total: 0,
            wall_start: Instant::now(),
            speed_window: (Instant::now(), 0, 0.0),
            steps_per_s: 0.0,
            realtime_ratio: 0.0,
            q_static,
            cached_analysis: None,
            samples_total: 0,
            lyapunov_on: false,
            lyapunov: None,
            lyapunov_note: None,
        };
        run.reset_analysis();
        run
    }

    /// Common period [s], settling time [s] and analysis window in common periods (τ for
    /// the reduced models).
    fn timing(&self) -> (f64, f64, u64) {
        let tc = self.grid.common_period();
        let (settle, window_tc) = live_timing(self.params.reduced.is_some(), tc);
        (tc, settle, window_tc)
    }

    fn window_samples(&self) -> usize {
        let (_, _, w) = self.timing();
        (w * self.grid.revs_per_common_period * self.grid.samples_per_rev) as usize
    }

    fn reset_analysis(&mut self) {
        self.ring.clear();
        self.display.clear();
        self.display_last_k = None;
        self.poincare.clear();
        self.t_since_change = 0.0;
        self.cached_analysis = None;
        self.last_row_end_s = None;
        self.ring_capacity = self.window_samples()
            + (self.grid.revs_per_common_period * self.grid.samples_per_rev) as usize
            + 1;
        // Steps until the driving gear next passes φ1 = 2πk: φ1 = ω1 t + phase1 (+ θ1, which
        // the section ignores, as the headless figures do).
        let per_rev = self.grid.steps_per_rev();
        let phase = self.forcing.phase1.rem_euclid(std::f64::consts::TAU);
        let to_next = ((std::f64::consts::TAU - phase) / self.omega / self.grid.dt).round() as u64;
        // Relative to the stepper's current grid index (0 for a fresh stepper).
        let at_now = (per_rev - to_next % per_rev) % per_rev;
        let k = self.stepper.index() % per_rev;
        self.phase_offset = (at_now + per_rev - k) % per_rev;
        self.restart_lyapunov();
    }

    /// λ1 measured along the run from now on (or not): two tangent vectors follow the same
    /// Newmark steps, so the live speed drops by a factor of a few.
    pub fn set_lyapunov(&mut self, on: bool) {
        self.lyapunov_on = on;
        self.restart_lyapunov();
    }

    /// A fresh measurement from the stepper's current state (after every change).
    fn restart_lyapunov(&mut self) {
        self.lyapunov = None;
        self.lyapunov_note = None;
        if !self.lyapunov_on {
            return;
        }
        if self.integrator.method != crate::solver::Method::Newmark {
            self.lyapunov_note = Some("λ1 needs the Newmark integrator".into());
            return;
        }
        let (_, settle, _) = self.timing();
        let model = LiveModel::new(&self.params, self.omega, self.forcing);
        match GearTangent::new(
            model,
            self.grid.dt,
            &self.stepper.state(),
            self.params.options.mesh_damping_in_backlash,
        ) {
            Ok(sys) => self.lyapunov = Some(RunningLyapunov::new(sys, 2, 20, settle)),
            Err(e) => self.lyapunov_note = Some(e.to_string()),
        }
    }

    /// Applies new parameters, continuing from the current (q, v) with the forcing re-phased
    /// and the time origin moved to now. A set of the other kind (a reduced model after the
    /// gear pair, or back) starts from rest with that kind's default step
    /// ([`ModelKind::default_dt`]): its state and its units mean something else.
    pub fn set_params(&mut self, params: Params, omega: f64, generation: u64) {
        let state = self.stepper.state();
        let other_kind = params.reduced.is_some() != self.params.reduced.is_some();
        if other_kind {
            self.integrator.dt = model_kind(&params).default_dt(omega);
        }
        let grid = grid_for(&params, omega, self.integrator.dt);
        let next = Forcing::new(&params, omega);
        // The other kind starts afresh, its forcing too (as a restart does).
        let forcing = if other_kind {
            next
        } else {
            self.forcing.continued_at(state.t, &next)
        };
        let start = if self.diverged.is_some() || other_kind {
            State::rest()
        } else {
            State { t: 0.0, ..state }
        };
        self.stepper = new_stepper(&params, omega, forcing, &self.integrator, &grid, &start);
        self.q_static = static_positions(&params);
        self.params = params;
        self.omega = omega;
        self.grid = grid;
        self.forcing = forcing;
        self.generation = generation;
        self.diverged = None;
        self.reset_analysis();
    }

    /// Restarts from rest (and clears a divergence).
    pub fn restart(&mut self, generation: u64) {
        let forcing = Forcing::new(&self.params, self.omega);
        self.stepper = new_stepper(
            &self.params,
            self.omega,
            forcing,
            &self.integrator,
            &self.grid,
            &State::rest(),
        );
        self.forcing = forcing;
        self.generation = generation;
        self.diverged = None;
        self.reset_analysis();
    }

    /// Switches integrator, step or tolerance, continuing from the current state.
    pub fn set_integrator(&mut self, integrator: IntegratorSettings, generation: u64) {
        self.integrator = integrator;
        let p = self.params.clone();
        self.set_params(p, self.omega, generation);
    }

    /// The integrator stepping the case, with the step it uses (the grid's).
    pub fn integrator(&self) -> IntegratorSettings {
        IntegratorSettings {
            dt: self.grid.dt,
            ..self.integrator
        }
    }

    /// Takes `steps` grid steps (stops early on divergence).
    pub fn advance(&mut self, steps: u64) {
        if self.diverged.is_some() {
            return;
        }
        let stride = self.grid.stride;
        let per_rev = self.grid.steps_per_rev();
        let offset = self.phase_offset;
        let k_before = self.stepper.index();
        // The display trace needs only the last few mesh periods: those steps of this call
        // are observed at the display stride as well.
        let (display_stride, display_len) = self.display_layout();
        let display_from = (k_before + steps).saturating_sub(display_stride * display_len as u64);
        let analysed = move |k: u64| (k + offset).is_multiple_of(stride);
        let shown = move |k: u64| k >= display_from && (k + offset).is_multiple_of(display_stride);
        let sampled = move |k: u64| analysed(k) || shown(k);
        let LiveRun {
            stepper,
            stats,
            ring,
            ring_capacity,
            poincare,
            samples_total,
            t_since_change,
            display,
            display_last_k,
            ..
        } = self;
        let result = stepper.advance(steps, stats, &sampled, &mut |k, s| {
            if shown(k) {
                // Contiguous at the display stride, or started afresh.
                if display_last_k.is_some_and(|last| last + display_stride != k) {
                    display.clear();
                }
                if display.len() >= display_len {
                    display.pop_front();
                }
                display.push_back(*s);
                *display_last_k = Some(k);
            }
            if !analysed(k) {
                return;
            }
            // The clock of the analysis (window, rows) follows its own samples, as before.
            *t_since_change = s.t;
            if ring.len() == *ring_capacity {
                ring.pop_front();
            }
            ring.push_back(*s);
            *samples_total += 1;
            if (k + offset).is_multiple_of(per_rev) {
                if poincare.len() == POINCARE_KEPT {
                    poincare.pop_front();
                }
                poincare.push_back(*s);
            }
        });
        let taken = self.stepper.index() - k_before;
        self.steps_total += taken;
        if let Err(d) = result {
            self.diverged = Some(format!("{d} (time since the last change)"));
        }
        if let Some(l) = self.lyapunov.as_mut() {
            if let Err(e) = l.advance(taken) {
                self.lyapunov = None;
                self.lyapunov_note = Some(e.to_string());
            }
        }
    }

    /// The display trace's stride [steps] and length [samples]: every step of the last
    /// [`DISPLAY_MESH_PERIODS`] mesh periods, or every few steps where that would exceed
    /// [`DISPLAY_TRACE_MAX`] samples.
    fn display_layout(&self) -> (u64, usize) {
        let per_mesh = self.grid.steps_per_rev() as f64 / f64::from(self.params.gear.z1.max(1));
        let steps = (DISPLAY_MESH_PERIODS as f64 * per_mesh).ceil() as u64 + 1;
        let stride = steps.div_ceil(DISPLAY_TRACE_MAX as u64).max(1);
        (stride, (steps / stride) as usize + 1)
    }

    /// Advances one revolution (the Step button).
    pub fn advance_revolution(&mut self) {
        self.advance(self.grid.steps_per_rev());
    }

    /// The analysis of the last complete window after the settling time, recomputed at most
    /// once per common period of new samples.
    fn analysis(&mut self) -> Option<Analysis> {
        let (_, settle, window_tc) = self.timing();
        let n = self.window_samples();
        if self.ring.len() < n {
            return None;
        }
        let window_start_t = self.ring[self.ring.len() - n].t;
        if window_start_t < settle {
            return None;
        }
        let per_tc = self.grid.revs_per_common_period * self.grid.samples_per_rev;
        if let Some((at, a)) = &self.cached_analysis {
            if self.samples_total < at + per_tc {
                return Some(a.clone());
            }
        }
        let window: Vec<Sample> = self
            .ring
            .iter()
            .skip(self.ring.len() - n)
            .copied()
            .collect();
        let section: Vec<Sample> = self
            .poincare
            .iter()
            .filter(|s| s.t >= settle)
            .copied()
            .collect();
        let ring: Vec<Sample> = self.ring.iter().copied().collect();
        let interval = self.grid.dt * self.grid.stride as f64;
        let steady = SteadyAnalysis::of(&window, &section, &ring, self.params.mesh.b, interval);
        let f_m = self.grid.omega1 / std::f64::consts::TAU * self.params.gear.z1 as f64;
        let mut spectrum = steady.delta_spectrum;
        spectrum.truncate_at(SPECTRUM_MAX_MESH_ORDER * f_m);
        let analysis = Analysis {
            impact: steady.impact,
            spectrum,
            stats: steady.stats,
            motion: steady.motion,
            window_common_periods: window_tc,
        };
        self.cached_analysis = Some((self.samples_total, analysis.clone()));
        Some(analysis)
    }

    /// Builds the snapshot of now (and appends a waterfall row when a new window completed).
    pub fn snapshot(&mut self) -> Snapshot {
        self.seq += 1;
        let now = Instant::now();
        let (t0, steps0, sim0) = self.speed_window;
        let elapsed = now.duration_since(t0).as_secs_f64();
        if elapsed >= 0.25 {
            let sim_total = self.steps_total as f64 * self.grid.dt;
            self.steps_per_s = (self.steps_total - steps0) as f64 / elapsed;
            self.realtime_ratio = (sim_total - sim0) / elapsed;
            self.speed_window = (now, self.steps_total, sim_total);
        }
        let (tc, settle, _) = self.timing();
        let analysis = if self.diverged.is_none() {
            self.analysis()
        } else {
            None
        };
        if let Some(a) = &analysis {
            // One row per setting once steady, then one per new disjoint window.
            let window_len = a.window_common_periods as f64 * tc;
            let due = match self.last_row_end_s {
                None => true,
                Some(end) => {
                    self.t_since_change - end >= window_len
                        && self
                            .last_row_wall
                            .is_none_or(|t| t.elapsed() >= WATERFALL_REST_INTERVAL)
                }
            };
            if due {
                let mut rows = (*self.waterfall).clone();
                if rows.len() == WATERFALL_ROWS {
                    rows.remove(0);
                }
                rows.push(WaterfallRow {
                    omega: self.omega,
                    b: self.params.mesh.b,
                    er: self.params.mesh.er,
                    reduced: self.params.reduced,
                    f_r: self.omega / std::f64::consts::TAU,
                    f_m: self.omega / std::f64::consts::TAU * self.params.gear.z1 as f64,
                    df: a.spectrum.df,
                    amplitude: a.spectrum.amplitude.clone(),
                    t_s: self.t_since_change,
                });
                self.waterfall = Arc::new(rows);
                self.waterfall_generation += 1;
                self.last_row_end_s = Some(self.t_since_change);
                self.last_row_wall = Some(Instant::now());
            }
        }
        let motion = analysis.as_ref().map(|a| a.motion);
        let trace_len = (self.grid.samples_per_rev as usize
            * self.grid.revs_per_common_period.max(2) as usize)
            + 1;
        let trace: Vec<Sample> = self
            .ring
            .iter()
            .skip(self.ring.len().saturating_sub(trace_len))
            .copied()
            .collect();
        let f_r = self.omega / std::f64::consts::TAU;
        Snapshot {
            seq: self.seq,
            generation: self.generation,
            params: self.params.clone(),
            omega: self.omega,
            integrator: self.integrator(),
            sample_interval_s: self.grid.dt * self.grid.stride as f64,
            f_r,
            f_m: f_r * self.params.gear.z1 as f64,
            common_period_s: tc,
            revs_per_common_period: self.grid.revs_per_common_period,
            samples_per_rev: self.grid.samples_per_rev as usize,
            t_since_change_s: self.t_since_change,
            settle_s: settle,
            steady: analysis.is_some(),
            trace,
            display_trace: self.display.iter().copied().collect(),
            poincare: self.poincare.iter().copied().collect(),
            window_common_periods: analysis.as_ref().map_or(0, |a| a.window_common_periods),
            stats: analysis.as_ref().map(|a| a.stats),
            impact: analysis.as_ref().map(|a| a.impact),
            motion_text: motion
                .map(|m| m.describe_with(self.grid.revs_per_common_period))
                .unwrap_or_else(|| "settling…".into()),
            motion,
            spectrum: analysis.map(|a| a.spectrum),
            lyapunov: self.live_lyapunov(motion),
            lyapunov_note: if self.lyapunov_on
                && self
                    .lyapunov
                    .as_ref()
                    .is_some_and(|l| l.estimate().is_none())
            {
                Some("λ1: settling…".into())
            } else {
                self.lyapunov_note.clone()
            },
            waterfall: self.waterfall.clone(),
            waterfall_generation: self.waterfall_generation,
            diverged: self.diverged.clone(),
            paused: self.paused,
            steps_per_s: self.steps_per_s,
            realtime_ratio: self.realtime_ratio,
            q_static: self.q_static,
        }
    }

    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The live λ1 and the motion it says with the section's `motion` (None while settling).
    fn live_lyapunov(&self, section: Option<Motion>) -> Option<LiveLyapunov> {
        let e = self.lyapunov.as_ref()?.estimate()?;
        let tc = self.grid.common_period();
        // As a finished case's: shorter than one Tc, no verdict and a wide uncertainty.
        let resolved = resolves(e.measured_time, tc);
        let widen = |u: f64| {
            if resolved {
                u
            } else {
                u.max(short_measurement_floor(e.measured_time))
            }
        };
        let evidence = MotionEvidence {
            lle_per_s: e.exponents[0],
            lle_uncertainty_per_s: widen(e.uncertainty[0]),
            second_per_s: e.exponents.get(1).copied(),
            second_uncertainty_per_s: e.uncertainty.get(1).copied().map(widen),
            pair_uncertainty_per_s: e.pair_uncertainty.map(widen),
            resolution_per_s: 1.0 / e.measured_time,
            section_period_revs: match section {
                Some(Motion::Periodic(n)) => Some(n),
                _ => None,
            },
            poincare_clusters: 0,
            revs_per_common_period: self.grid.revs_per_common_period as u32,
            broadband_fraction: 0.0,
        };
        Some(LiveLyapunov {
            lle_per_s: e.exponents[0],
            exponents_per_s: e.exponents.clone(),
            uncertainty_per_s: evidence.lle_uncertainty_per_s,
            lle_per_tc: e.exponents[0] * tc,
            measured_s: e.measured_time,
            running: e.running_largest,
            motion: if resolved {
                classify(&evidence)
            } else {
                MotionClass::Undetermined
            },
        })
    }

    /// Paused runs only step on [`LiveRun::advance_revolution`] (the caller's choice; the
    /// snapshot says so).
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
    }

    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// Why the run stopped, if it diverged (a restart or new parameters clear it).
    pub fn diverged(&self) -> Option<&str> {
        self.diverged.as_deref()
    }

    /// Restarts the wall clock of the speed read-outs (when a thread takes the run over).
    pub fn start_clock(&mut self) {
        self.wall_start = Instant::now();
    }
}

/// The stepper of the live case from `start` (its t is the new time origin). The adaptive
/// method may step up to one analysis sample interval at a time.
fn new_stepper(
    params: &Params,
    omega: f64,
    forcing: Forcing,
    integrator: &IntegratorSettings,
    grid: &TimeGrid,
    start: &State,
) -> GridStepper<LiveModel> {
    let model = LiveModel::new(params, omega, forcing);
    let settings = IntegratorSettings {
        dt: grid.dt,
        ..*integrator
    };
    GridStepper::new(model, &settings, start, grid.dt * grid.stride as f64)
}

/// The time grid of the live run: the requested step shortened so a revolution is whole steps.
pub fn grid_for(p: &Params, omega: f64, dt_s: f64) -> TimeGrid {
    TimeGrid::new(
        omega,
        dt_s,
        p.gear.z1,
        p.gear.z2,
        mesh_mode_estimate(p),
        false,
    )
}

/// Settling time and analysis window (in common periods) of a live run whose common period
/// is `tc`: the gear pair's in seconds ([`SETTLE_MIN_S`], [`WINDOW_MIN_S`]); a reduced
/// model's in whole forcing periods ([`REDUCED_SETTLE_PERIODS`], at least
/// [`REDUCED_SETTLE_MIN_TAU`]; [`REDUCED_WINDOW_PERIODS`]). Both settle at least
/// [`SETTLE_COMMON_PERIODS`] common periods.
pub fn live_timing(reduced: bool, tc: f64) -> (f64, u64) {
    if reduced {
        let settle = (REDUCED_SETTLE_PERIODS * tc)
            .max(REDUCED_SETTLE_MIN_TAU)
            .max(SETTLE_COMMON_PERIODS * tc);
        (settle, REDUCED_WINDOW_PERIODS)
    } else {
        let settle = SETTLE_MIN_S.max(SETTLE_COMMON_PERIODS * tc);
        (settle, ((WINDOW_MIN_S / tc).ceil() as u64).max(2))
    }
}

/// The model a live run of `p` steps: the 4-DOF gear pair, or the reduced set's own model.
pub fn model_kind(p: &Params) -> ModelKind {
    match p.reduced {
        None => ModelKind::LateralTorsional,
        Some(ReducedModel::Sdof(_)) => ModelKind::Sdof,
        Some(ReducedModel::Duffing(_)) => ModelKind::Duffing,
    }
}

/// The static equilibrium positions the gear drawing is exaggerated about (none for a reduced
/// model, which has no gear drawing and whose held gear makes the 4-DOF statics singular).
fn static_positions(p: &Params) -> [f64; 4] {
    if p.reduced.is_some() {
        [0.0; 4]
    } else {
        crate::linear::static_equilibrium(p).q
    }
}
