//! Lyapunov exponents: how fast nearby trajectories part, the instrument that tells periodic
//! (λ1 < 0), quasi-periodic (λ1 = 0) and chaotic (λ1 > 0) motion apart.
//!
//! Design:
//! - A [`TangentSystem`] advances its state by one step and, with it, any set of tangent
//!   vectors by the linearisation *of that step*: the exponents belong to the trajectory the
//!   integrator actually computes. [`OdeTangent`] does it for a smooth flow (RK4 on the
//!   variational equation); [`GearTangent`] for the gear model stepped by Newmark-β, whose
//!   step is differentiated through its implicit equation (the Newton matrix with the exact
//!   Jacobian of the equations of motion).
//! - [`spectrum`] runs the tangent vectors through a transient (aligning them, nothing kept),
//!   then a measurement, re-orthonormalising them every few steps (modified Gram–Schmidt, the
//!   QR of Benettin et al. and Shimada–Nagashima): exponent i is the time average of log R_ii.
//!   Its uncertainty is half the difference of the estimates from the two halves of the
//!   measurement, and its self-check is the sum rule: Σλ_i equals the time average of the
//!   divergence of the vector field, accumulated by the same steps.
//! - [`largest_two_trajectories`] is the independent estimate of λ1 (a second trajectory a
//!   small distance away, renormalised back to that distance), used to cross-check.
//!
//! Gear units: tangent vectors are kept in scaled coordinates (lengths over the model's length
//! scale, angles as arc lengths on the base circles, velocities also over the mesh-mode
//! frequency), so Gram–Schmidt compares like with like. Exponents do not depend on the norm.

use crate::kernel::NewmarkModel;
use crate::model::{GearDynamics, ModelScales};
use crate::solver::{Newmark, RunStats, State};

mod case;
mod classify;
mod gear;
mod lanes;
mod ode;
mod running;

pub use case::{
    measure_case, measure_cases, run_cases_measured, settled_run_length, CaseLyapunov,
    LyapunovMethod, LyapunovSettings, MeasuredRun,
};
pub use classify::{
    broadband_fraction, classify, period_in_common_periods, resolves, short_measurement_floor,
    MotionClass, MotionEvidence, SIGNIFICANCE,
};
pub use gear::{largest_two_trajectories, tangent_coordinates, GearTangent};
pub use lanes::{run_tangent_queue, run_tangent_queue_carrying, TangentJob};
pub use ode::OdeTangent;
pub use running::{RunningEstimate, RunningLyapunov};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LyapunovError {
    #[error("the trajectory diverged at t = {t:e} s while measuring Lyapunov exponents")]
    Diverged { t: f64 },
    #[error("{0}")]
    Unsupported(String),
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: &'static str,
        value: String,
        allowed: &'static str,
    },
}

/// A state stepped with its tangent vectors.
pub trait TangentSystem {
    /// Dimension of the state (and of each tangent vector).
    fn dim(&self) -> usize;
    /// Time of the current state.
    fn time(&self) -> f64;
    /// Advances the state one step and every tangent vector by the step's linearisation.
    /// Returns the integral of the divergence of the vector field over the step (the log of
    /// the volume change the sum rule compares with).
    fn step(&mut self, tangents: &mut [Vec<f64>]) -> Result<f64, LyapunovError>;
}

/// Steps of a measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumOptions {
    /// Steps before the measurement (tangent vectors align, nothing is kept).
    pub transient_steps: u64,
    /// Steps measured.
    pub steps: u64,
    /// Steps between re-orthonormalisations.
    pub reorthonormalise_every: u64,
    /// How many exponents (the largest ones); at most the dimension.
    pub count: usize,
}

/// The measured exponents.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LyapunovSpectrum {
    /// Exponents per unit time of the system (1/s for the gear), largest first.
    pub exponents: Vec<f64>,
    /// Half the difference between the estimates of the two halves of the measurement.
    pub uncertainty: Vec<f64>,
    /// Σλ_i over all exponents measured.
    pub sum: f64,
    /// Time average of the divergence of the vector field over the same steps.
    pub divergence_mean: f64,
    /// Uncertainty of (λ1 + λ2)/2 (two vectors or more), as for each exponent: the growth
    /// rate of the area the first two vectors span, which does not oscillate when λ1, λ2 are
    /// a complex Floquet pair (their separate estimates do).
    pub pair_uncertainty: Option<f64>,
    /// Time measured.
    pub measured_time: f64,
    /// λ1 as it converged: (time into the measurement, running estimate).
    pub running_largest: Vec<(f64, f64)>,
}

/// Half the difference of the two halves' estimates of (λ1 + λ2)/2, from the first two
/// vectors' accumulated logs over each half (lasting `ta` and `tb`).
fn pair_uncertainty(a: Option<&[f64]>, b: Option<&[f64]>, ta: f64, tb: f64) -> Option<f64> {
    match (a, b) {
        (Some(&[a0, a1]), Some(&[b0, b1])) => {
            Some(0.5 * ((a0 + a1) / (2.0 * ta) - (b0 + b1) / (2.0 * tb)).abs())
        }
        _ => None,
    }
}

/// The spectrum of `count` exponents from their accumulated logs over the two halves of the
/// measurement (`logs(i)` = exponent i's (first half, second half)), lasting `ta` and `tb` of
/// `total`: exponents largest first, each with its uncertainty.
fn spectrum_of_halves(
    count: usize,
    logs: impl Fn(usize) -> (f64, f64),
    (ta, tb, total): (f64, f64, f64),
    div: f64,
    pair_uncertainty: Option<f64>,
    running_largest: Vec<(f64, f64)>,
) -> LyapunovSpectrum {
    let mut pairs: Vec<(f64, f64)> = (0..count)
        .map(|i| {
            let (first, second) = logs(i);
            let lambda = (first + second) / total;
            let (a, b) = (first / ta, second / tb);
            (lambda, 0.5 * (a - b).abs())
        })
        .collect();
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
    LyapunovSpectrum {
        pair_uncertainty,
        sum: pairs.iter().map(|p| p.0).sum(),
        exponents: pairs.iter().map(|p| p.0).collect(),
        uncertainty: pairs.iter().map(|p| p.1).collect(),
        divergence_mean: div / total,
        measured_time: total,
        running_largest,
    }
}

/// Modified Gram–Schmidt on `v` in order; returns the norms before normalisation (R_ii).
fn orthonormalise(v: &mut [Vec<f64>]) -> Vec<f64> {
    let mut r = Vec::with_capacity(v.len());
    for i in 0..v.len() {
        for j in 0..i {
            let (head, tail) = v.split_at_mut(i);
            let dot: f64 = head[j].iter().zip(&tail[0]).map(|(a, b)| a * b).sum();
            for (x, y) in tail[0].iter_mut().zip(&head[j]) {
                *x -= dot * y;
            }
        }
        let norm = v[i].iter().map(|x| x * x).sum::<f64>().sqrt();
        let inv = if norm > 0.0 { 1.0 / norm } else { 0.0 };
        for x in v[i].iter_mut() {
            *x *= inv;
        }
        r.push(norm);
    }
    r
}

/// Measures the `count` largest exponents of `sys` (see the module's design).
pub fn spectrum<S: TangentSystem>(
    sys: &mut S,
    opts: &SpectrumOptions,
) -> Result<LyapunovSpectrum, LyapunovError> {
    let n = sys.dim();
    let k = opts.count.clamp(1, n);
    if opts.steps < 2 || opts.reorthonormalise_every == 0 {
        return Err(LyapunovError::OutOfRange {
            name: "lyapunov steps",
            value: format!(
                "{} steps, every {}",
                opts.steps, opts.reorthonormalise_every
            ),
            allowed: "at least 2 steps, re-orthonormalised every >= 1",
        });
    }
    let mut tangents: Vec<Vec<f64>> = (0..k)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    let every = opts.reorthonormalise_every;
    for s in 1..=opts.transient_steps {
        sys.step(&mut tangents)?;
        if s % every == 0 {
            orthonormalise(&mut tangents);
        }
    }
    orthonormalise(&mut tangents);
    let t0 = sys.time();
    let half = opts.steps / 2;
    let mut logs = [vec![0.0; k], vec![0.0; k]];
    let mut div = 0.0;
    let mut t_half = t0;
    let mut running = Vec::new();
    for s in 1..=opts.steps {
        div += sys.step(&mut tangents)?;
        let part = usize::from(s > half);
        if s % every == 0 || s == half || s == opts.steps {
            for (acc, r) in logs[part].iter_mut().zip(orthonormalise(&mut tangents)) {
                *acc += r.max(f64::MIN_POSITIVE).ln();
            }
            let t = sys.time() - t0;
            running.push((t, (logs[0][0] + logs[1][0]) / t));
        }
        if s == half {
            t_half = sys.time();
        }
    }
    let t_end = sys.time();
    let (ta, tb) = (t_half - t0, t_end - t_half);
    let total = t_end - t0;
    let pair = pair_uncertainty(logs[0].get(..2), logs[1].get(..2), ta, tb);
    Ok(spectrum_of_halves(
        k,
        |i| (logs[0][i], logs[1][i]),
        (ta, tb, total),
        div,
        pair,
        running,
    ))
}
