//! Parameter sweeps: bifurcation samples, waterfall spectra and impact regimes per point.
//!
//! Independent points run in parallel (rayon) and are collected in order, so the result does not
//! depend on the thread count. With `continue_state` each point starts from the previous point's
//! final state (to show jumps and hysteresis); that chain is sequential by nature.

use crate::analysis::{DeltaStats, Impact, Motion, Spectrum};
use crate::model::ModelKind;
use crate::params::{ParamError, Params};
use crate::sim::{run_case, run_cases_with_progress, CaseError, CaseResult, CaseSpec, Signal};
use crate::solver::BATCH_LANES;
use crate::solver::{IntegratorSettings, Method, Sample, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

/// The name that sweeps the driving-gear speed ω [rad/s] (every other name is a parameter key).
pub const OMEGA: &str = "omega";

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepSpec {
    /// `omega` or a parameter key such as `mesh.b`.
    pub param: String,
    pub from: f64,
    pub to: f64,
    pub points: usize,
    /// Run the points from `to` down to `from`.
    pub down: bool,
    /// Start each point from the previous point's final state.
    pub continue_state: bool,
    /// Speed [rad/s] when the swept parameter is not ω.
    pub omega: f64,
    pub model: ModelKind,
    pub integrator: IntegratorSettings,
    /// Each point runs for max(t_min, periods · Tc) [s].
    pub t_min: f64,
    pub periods: f64,
    pub transient_fraction: f64,
    /// Signals whose spectra are kept for the waterfall.
    pub waterfall_signals: Vec<Signal>,
    /// Highest frequency kept in the waterfall, in mesh orders (f / f_m).
    pub waterfall_max_mesh_order: f64,
}

impl SweepSpec {
    pub fn omega_default(from: f64, to: f64, points: usize) -> SweepSpec {
        SweepSpec {
            param: OMEGA.into(),
            from,
            to,
            points,
            down: false,
            continue_state: false,
            omega: 1000.0,
            model: ModelKind::LateralTorsional,
            integrator: IntegratorSettings {
                method: Method::Newmark,
                dt: 2.5e-7,
                rtol: 1e-9,
            },
            t_min: 0.1,
            periods: 10.0,
            transient_fraction: 0.6,
            waterfall_signals: vec![Signal::Y1, Signal::Theta1, Signal::Delta],
            waterfall_max_mesh_order: 4.0,
        }
    }

    /// Parameter values in run order.
    pub fn values(&self) -> Vec<f64> {
        let n = self.points.max(1);
        let mut v: Vec<f64> = (0..n)
            .map(|i| {
                if n == 1 {
                    self.from
                } else {
                    self.from + (self.to - self.from) * i as f64 / (n - 1) as f64
                }
            })
            .collect();
        if self.down {
            v.reverse();
        }
        v
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: &'static str,
        value: String,
        allowed: String,
    },
    #[error("sweep cancelled")]
    Cancelled,
    /// The sweep's thread stopped on a bug (a panic), with its message.
    #[error("internal error in the sweep thread: {0}")]
    Internal(String),
}

/// Result of one sweep point.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    pub value: f64,
    pub omega: f64,
    pub f_r: f64,
    pub f_m: f64,
    pub b: f64,
    pub diverged: Option<String>,
    pub stats: DeltaStats,
    pub impact: Impact,
    pub impact_paper: Impact,
    pub motion: Motion,
    /// The motion in words, periods in common periods Tc where they are whole.
    pub motion_description: String,
    /// Distinct clusters among the Poincaré points.
    pub clusters: usize,
    /// Once-per-revolution samples of the steady window.
    pub poincare: Vec<Sample>,
    /// Spectra of `waterfall_signals`, cut at the waterfall's highest frequency.
    pub spectra: Vec<(Signal, Spectrum)>,
    pub final_state: State,
    pub dt: f64,
}

/// Runs the sweep; `progress` is called once per finished point (from any thread).
pub fn run_sweep(
    base: &Params,
    spec: &SweepSpec,
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepPoint>, SweepError> {
    run_sweep_observed(base, spec, cancel, progress, &mut |_| {})
}

/// [`run_sweep`], handing a chain of continued states (`continue_state`) the points finished
/// so far after each one (for a diagram that fills in; independent points are not handed).
pub fn run_sweep_observed(
    base: &Params,
    spec: &SweepSpec,
    cancel: Option<&AtomicBool>,
    progress: &(dyn Fn() + Sync),
    chain_so_far: &mut dyn FnMut(&[SweepPoint]),
) -> Result<Vec<SweepPoint>, SweepError> {
    if spec.points == 0 || spec.points > 100_000 {
        return Err(SweepError::OutOfRange {
            name: "points",
            value: spec.points.to_string(),
            allowed: "1 to 100000".into(),
        });
    }
    if !(spec.from.is_finite() && spec.to.is_finite()) {
        return Err(SweepError::OutOfRange {
            name: "from/to",
            value: format!("{} .. {}", spec.from, spec.to),
            allowed: "finite values".into(),
        });
    }
    if !(spec.periods.is_finite()
        && spec.periods >= 0.0
        && spec.t_min.is_finite()
        && spec.t_min >= 0.0)
    {
        return Err(SweepError::OutOfRange {
            name: "periods/t-min",
            value: format!("{} / {}", spec.periods, spec.t_min),
            allowed: "finite values >= 0 (not both zero)".into(),
        });
    }
    // Check every point's parameters before any work starts.
    let values = spec.values();
    let cases: Vec<(Params, f64)> = values
        .iter()
        .map(|&v| point_params(base, spec, v))
        .collect::<Result<_, _>>()?;
    let case_spec = |(p, omega): &(Params, f64), initial: State| -> CaseSpec {
        let tc = 2.0 * std::f64::consts::PI / omega
            * (p.gear.z2 / crate::analysis::gcd(p.gear.z1, p.gear.z2)) as f64;
        CaseSpec {
            model: spec.model,
            omega: *omega,
            t_end: spec.t_min.max(spec.periods * tc),
            integrator: spec.integrator,
            transient_fraction: spec.transient_fraction,
            initial,
            sample_every_step: false,
        }
    };
    let point_of = |p: &Params, value: f64, r: CaseResult| -> SweepPoint {
        let stats = r.delta_stats();
        let f_max = spec.waterfall_max_mesh_order * r.f_m();
        let spectra = spec
            .waterfall_signals
            .iter()
            .map(|s| {
                let mut sp = r.spectrum(*s);
                let keep = if sp.df > 0.0 {
                    ((f_max / sp.df).floor().min(sp.amplitude.len() as f64) as usize + 1)
                        .min(sp.amplitude.len())
                } else {
                    0
                };
                sp.amplitude.truncate(keep);
                (*s, sp)
            })
            .collect();
        SweepPoint {
            value,
            omega: r.spec.omega,
            f_r: r.f_r(),
            f_m: r.f_m(),
            b: p.mesh.b,
            diverged: r.diverged.as_ref().map(|d| d.to_string()),
            stats,
            impact: Impact::conventional(stats.delta_min, p.mesh.b),
            impact_paper: Impact::paper(stats.delta_max, stats.delta_min, p.mesh.b),
            motion: r.motion(),
            motion_description: r.motion().describe_with(r.grid.revs_per_common_period),
            clusters: r.poincare_clusters(),
            poincare: r.poincare(),
            spectra,
            final_state: r.final_state,
            dt: r.grid.dt,
        }
    };
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    if spec.continue_state {
        let mut out = Vec::with_capacity(values.len());
        let mut state = State::rest();
        for (case, &v) in cases.iter().zip(&values) {
            if cancelled() {
                return Err(SweepError::Cancelled);
            }
            let r = run_case(&case.0, &case_spec(case, state), &mut |_, _| {})?;
            let pt = point_of(&case.0, v, r);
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
    } else {
        // Interleaved queues, two per thread, each fed through the lockstep kernel. Every case's
        // result is bitwise independent of its queue, so the thread count changes nothing.
        let specs: Vec<(Params, CaseSpec)> = cases
            .iter()
            .map(|c| (c.0.clone(), case_spec(c, State::rest())))
            .collect();
        let n_queues =
            (2 * rayon::current_num_threads()).clamp(1, specs.len().div_ceil(BATCH_LANES).max(1));
        let queues: Vec<Vec<usize>> = (0..n_queues)
            .map(|q| (q..specs.len()).step_by(n_queues).collect())
            .collect();
        let per_queue: Vec<Vec<(usize, Result<SweepPoint, SweepError>)>> = queues
            .par_iter()
            .map(|idx| {
                if cancelled() {
                    return idx
                        .iter()
                        .map(|&i| (i, Err(SweepError::Cancelled)))
                        .collect();
                }
                let mine: Vec<(Params, CaseSpec)> = idx.iter().map(|&i| specs[i].clone()).collect();
                run_cases_with_progress(&mine, progress)
                    .into_iter()
                    .zip(idx)
                    .map(|(r, &i)| {
                        (
                            i,
                            r.map_err(SweepError::from)
                                .map(|r| point_of(&specs[i].0, values[i], r)),
                        )
                    })
                    .collect()
            })
            .collect();
        let mut chunks: Vec<Option<Result<SweepPoint, SweepError>>> =
            (0..specs.len()).map(|_| None).collect();
        for (i, r) in per_queue.into_iter().flatten() {
            chunks[i] = Some(r);
        }
        let chunks: Vec<Result<SweepPoint, SweepError>> = chunks
            .into_iter()
            .map(|r| r.unwrap_or(Err(SweepError::Cancelled)))
            .collect();
        chunks.into_iter().collect()
    }
}
/// Parameters and speed of one point.
fn point_params(base: &Params, spec: &SweepSpec, value: f64) -> Result<(Params, f64), SweepError> {
    let mut p = base.clone();
    if spec.param == OMEGA {
        if !(value.is_finite() && value > 0.0) {
            return Err(SweepError::OutOfRange {
                name: "omega",
                value: value.to_string(),
                allowed: "a speed > 0 rad/s".into(),
            });
        }
        Ok((p, value))
    } else {
        p.set_f64(&spec.param, value)?;
        Ok((p, spec.omega))
    }
}
