//! Newton shooting for a periodic orbit of known period, single or multiple, and what the
//! orbit is: multipliers, stability, contact events, δ's harmonics, self-checks.

use super::dense::{eigenvalues, Dense, Lu};
use super::flow::{
    flow_segment, segment_bounds, ContactEvent, Coordinates, FlowSettings, MeshTrack, SegmentFlow,
};
use super::PeriodicError;
use crate::kernel::NewmarkModel;
use crate::solver::State;
use rustfft::num_complex::Complex64 as C64;
use serde::Serialize;

/// One periodic-orbit problem: a model at one parameter point and its period on a step grid.
#[derive(Debug, Clone)]
pub struct OrbitProblem<M> {
    pub model: M,
    pub coords: Coordinates,
    /// The orbit's period k·Tc [s] and its steps (dt = period / steps).
    pub period_s: f64,
    pub steps: usize,
    pub flow: FlowSettings,
}

impl<M: NewmarkModel + Clone> OrbitProblem<M> {
    /// The problem of `model` over `periods` forcing periods of `forcing_period_s`, stepped at
    /// most `dt_max_s` (whole steps a forcing period, as a sweep's grid).
    pub fn new(model: M, forcing_period_s: f64, periods: usize, dt_max_s: f64) -> Self {
        let per_period = (forcing_period_s / dt_max_s).ceil().max(1.0) as usize;
        let steps = per_period * periods.max(1);
        let period_s = forcing_period_s * periods.max(1) as f64;
        let scales = *model.scales();
        let flow = FlowSettings {
            dt_s: period_s / steps as f64,
            backlash_m: model.backlash(),
            omega_main: model.forcing().omega_mesh,
            divergence_bound_m: scales.divergence_bound_m,
        };
        OrbitProblem {
            coords: Coordinates::of(&model),
            model,
            period_s,
            steps,
            flow,
        }
    }

    /// The segments' flows from scaled states `xs` (one per segment).
    pub fn flows(
        &self,
        xs: &[Vec<f64>],
        with_jacobian: bool,
    ) -> Result<Vec<SegmentFlow>, PeriodicError> {
        let bounds = segment_bounds(self.steps, xs.len());
        xs.iter()
            .enumerate()
            .map(|(j, x)| {
                flow_segment(
                    &self.model,
                    &self.coords,
                    x,
                    bounds[j] as f64 * self.flow.dt_s,
                    bounds[j + 1] - bounds[j],
                    &self.flow,
                    with_jacobian,
                )
            })
            .collect()
    }

    /// Multiple-shooting residual F_j = φ_j(x_j) − x_{j+1} (x_m = x_0), stacked.
    pub fn residual(&self, xs: &[Vec<f64>], flows: &[SegmentFlow]) -> Vec<f64> {
        let m = xs.len();
        (0..m)
            .flat_map(|j| {
                let next = &xs[(j + 1) % m];
                flows[j]
                    .end
                    .iter()
                    .zip(next)
                    .map(|(a, b)| a - b)
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// The states along a run from `x0` at the starts of `segments` stretches (a guess for
    /// multiple shooting).
    pub fn spread(&self, x0: &[f64], segments: usize) -> Result<Vec<Vec<f64>>, PeriodicError> {
        let bounds = segment_bounds(self.steps, segments);
        let mut xs = vec![x0.to_vec()];
        for j in 0..segments.saturating_sub(1) {
            let f = flow_segment(
                &self.model,
                &self.coords,
                &xs[j],
                bounds[j] as f64 * self.flow.dt_s,
                bounds[j + 1] - bounds[j],
                &self.flow,
                false,
            )?;
            xs.push(f.end);
        }
        Ok(xs)
    }
}

/// Newton's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShootingSettings {
    /// Converged when max |F| ≤ this (scaled units: lengths over the model's length scale).
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Segments of multiple shooting; None: from the growth of one period (≤ 10³ a segment).
    pub segments: Option<usize>,
}

impl Default for ShootingSettings {
    fn default() -> Self {
        ShootingSettings {
            tolerance: 1e-8,
            max_iterations: 40,
            segments: None,
        }
    }
}

/// A residual up to this many tolerances is accepted where Newton's full step is below 1e-9
/// and no step lowers it (the floor of the map's rounding on strongly unstable orbits).
const NOISE_FLOOR_FACTOR: f64 = 100.0;

/// The largest growth one segment may have before it is split.
const SEGMENT_GROWTH: f64 = 1e3;

/// Segments for a period whose Jacobian has largest column norm `growth`.
pub fn segments_for_growth(growth: f64) -> usize {
    if growth.is_finite() && growth > SEGMENT_GROWTH {
        (growth.log10() / SEGMENT_GROWTH.log10()).ceil() as usize
    } else if growth.is_finite() {
        1
    } else {
        64
    }
    .min(256)
}

/// Liouville's check: ln |det M| against ∫ tr(∂f/∂q̇) dt over the period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Liouville {
    pub ln_det_monodromy: f64,
    pub integral_of_trace: f64,
    /// |difference| over max(1, |∫ tr|).
    pub relative_difference: f64,
}

/// A periodic orbit and what it is.
#[derive(Debug, Clone, Serialize)]
pub struct Orbit {
    /// The state at t = 0 (a whole number of forcing periods from the forcing's origin).
    pub state0: State,
    pub period_s: f64,
    pub steps_per_period: usize,
    pub dt_s: f64,
    pub segments: usize,
    /// max |F| of the last Newton iteration (scaled units), and the iterations taken.
    pub residual: f64,
    pub newton_iterations: usize,
    /// Floquet multipliers, largest modulus first, as [re, im].
    pub multipliers: Vec<[f64; 2]>,
    /// ln|μ| / period [1/s] of each multiplier: the Lyapunov exponents of the orbit.
    pub floquet_exponents_per_s: Vec<f64>,
    pub stable: bool,
    pub n_unstable: usize,
    pub events: Vec<ContactEvent>,
    /// Separations and back-flank hits in a period.
    pub separations: usize,
    pub back_flank_hits: usize,
    pub delta_min_m: f64,
    pub delta_max_m: f64,
    pub delta_mean_m: f64,
    pub delta_rms_m: f64,
    /// Amplitude of δ at the mesh (forcing) frequency [m]: the sweeps' `delta_a1`.
    pub delta_a1_m: f64,
    /// min δ − b (> 0: never separates) and min δ + b (> 0: never hits the back flank) [m];
    /// NaN without backlash.
    pub separation_margin_m: f64,
    pub back_flank_margin_m: f64,
    pub liouville: Liouville,
    /// The scaled unknowns at each segment's start (for continuation).
    #[serde(skip)]
    pub xs: Vec<Vec<f64>>,
    /// The segments' Jacobians at the orbit (scaled).
    #[serde(skip)]
    pub jacobians: Vec<Dense>,
    #[serde(skip)]
    pub multipliers_c: Vec<C64>,
}

impl Orbit {
    /// Builds the orbit's report from converged segment states and their flows.
    pub fn from_flows<M: NewmarkModel + Clone>(
        problem: &OrbitProblem<M>,
        xs: Vec<Vec<f64>>,
        flows: &[SegmentFlow],
        residual: f64,
        newton_iterations: usize,
    ) -> Result<Orbit, PeriodicError> {
        let jacobians: Vec<Dense> = flows.iter().filter_map(|f| f.jacobian.clone()).collect();
        let monodromy = jacobians
            .iter()
            .skip(1)
            .fold(jacobians[0].clone(), |acc, j| j.mul(&acc));
        let mu = eigenvalues(&monodromy)?;
        let ln_det: f64 = flows.iter().map(|f| f.ln_abs_det).sum();
        let trace: f64 = flows.iter().map(|f| f.integral_of_trace).sum();
        let parts: Vec<MeshTrack> = flows.iter().map(|f| f.track.clone()).collect();
        let b = problem.flow.backlash_m;
        let track = MeshTrack::join(&parts, b, 0.0, problem.period_s);
        let (separations, back_flank_hits) = track.signature();
        let n_unstable = mu.iter().filter(|m| m.norm() > 1.0).count();
        Ok(Orbit {
            state0: problem.coords.unpack(&xs[0], 0.0),
            period_s: problem.period_s,
            steps_per_period: problem.steps,
            dt_s: problem.flow.dt_s,
            segments: xs.len(),
            residual,
            newton_iterations,
            multipliers: mu.iter().map(|m| [m.re, m.im]).collect(),
            floquet_exponents_per_s: mu
                .iter()
                .map(|m| m.norm().ln() / problem.period_s)
                .collect(),
            stable: n_unstable == 0,
            n_unstable,
            events: track.events.clone(),
            separations,
            back_flank_hits,
            delta_min_m: track.delta_min,
            delta_max_m: track.delta_max,
            delta_mean_m: track.mean(),
            delta_rms_m: track.rms_about_mean(),
            delta_a1_m: track.first_harmonic(),
            // No flanks without backlash (NaN: null in JSON, never a grazing).
            separation_margin_m: if b > 0.0 {
                track.delta_min - b
            } else {
                f64::NAN
            },
            back_flank_margin_m: if b > 0.0 {
                track.delta_min + b
            } else {
                f64::NAN
            },
            liouville: Liouville {
                ln_det_monodromy: ln_det,
                integral_of_trace: trace,
                relative_difference: (ln_det - trace).abs() / trace.abs().max(1.0),
            },
            xs,
            jacobians,
            multipliers_c: mu,
        })
    }

    /// The largest multiplier modulus.
    pub fn mu_max(&self) -> f64 {
        self.multipliers_c.first().map_or(f64::NAN, |m| m.norm())
    }

    /// The contact class of the orbit, as the sweeps name it: none (never separates),
    /// single-sided (separates, never hits the back flank), double-sided.
    pub fn contact_class(&self) -> &'static str {
        if self.back_flank_hits > 0 || self.back_flank_margin_m < 0.0 {
            "double-sided"
        } else if self.separations > 0 || self.separation_margin_m < 0.0 {
            "single-sided"
        } else {
            "none"
        }
    }

    /// "s{separations}b{back-flank hits}": what changes at a grazing.
    pub fn contact_signature(&self) -> String {
        format!("s{}b{}", self.separations, self.back_flank_hits)
    }
}

/// Newton's method on the multiple-shooting equations from segment states `xs`: each
/// iteration flows every segment with its Jacobian and solves the cyclic block system
/// (Φ_j δx_j − δx_{j+1} = −F_j) densely; a step that raises the residual is halved (up to 8
/// times). Returns the converged segment states, their flows, the residual and iterations.
pub fn newton<M: NewmarkModel + Clone>(
    problem: &OrbitProblem<M>,
    mut xs: Vec<Vec<f64>>,
    settings: &ShootingSettings,
) -> Result<(Vec<Vec<f64>>, Vec<SegmentFlow>, f64, usize), PeriodicError> {
    let n = problem.coords.dim();
    let mut flows = problem.flows(&xs, true)?;
    let mut f = problem.residual(&xs, &flows);
    let mut norm = max_abs(&f);
    let mut last_step = f64::NAN;
    for iteration in 0..settings.max_iterations {
        if norm <= settings.tolerance {
            return Ok((xs, flows, norm, iteration));
        }
        let lu = Lu::new(&cyclic_jacobian(&flows, n, 0)?)?;
        let step = lu.solve(&f.iter().map(|x| -x).collect::<Vec<_>>());
        last_step = max_abs(&step);
        let mut scale = 1.0;
        let mut accepted = false;
        for _ in 0..9 {
            let trial: Vec<Vec<f64>> = xs
                .iter()
                .enumerate()
                .map(|(j, x)| {
                    x.iter()
                        .enumerate()
                        .map(|(i, xi)| xi + scale * step[j * n + i])
                        .collect()
                })
                .collect();
            match problem.flows(&trial, true) {
                Ok(trial_flows) => {
                    let trial_f = problem.residual(&trial, &trial_flows);
                    let trial_norm = max_abs(&trial_f);
                    if trial_norm < norm || trial_norm <= settings.tolerance {
                        (xs, flows, f, norm) = (trial, trial_flows, trial_f, trial_norm);
                        accepted = true;
                        break;
                    }
                }
                Err(PeriodicError::Diverged { .. }) => {}
                Err(e) => return Err(e),
            }
            scale *= 0.5;
        }
        if !accepted && norm <= NOISE_FLOOR_FACTOR * settings.tolerance && last_step < 1e-9 {
            // The map's own rounding (each step's Newton, times the growth of a segment)
            // keeps the residual from falling further: converged as far as it can be.
            return Ok((xs, flows, norm, iteration + 1));
        }
        if !accepted {
            return Err(PeriodicError::NoConvergence {
                residual: norm,
                tolerance: settings.tolerance,
                iterations: iteration + 1,
                last_step,
            });
        }
    }
    if norm <= settings.tolerance {
        return Ok((xs, flows, norm, settings.max_iterations));
    }
    Err(PeriodicError::NoConvergence {
        residual: norm,
        tolerance: settings.tolerance,
        iterations: settings.max_iterations,
        last_step,
    })
}

/// The multiple-shooting Jacobian ∂F/∂X of the segments' `flows` (n unknowns each): Φ_j on
/// the diagonal blocks, −I on the cyclic super-diagonal, and `extra` zero columns after them.
pub(super) fn cyclic_jacobian(
    flows: &[SegmentFlow],
    n: usize,
    extra: usize,
) -> Result<Dense, PeriodicError> {
    let m = flows.len();
    let mut jac = Dense::zeros(n * m, n * m + extra);
    for (j, flow) in flows.iter().enumerate() {
        let phi = flow
            .jacobian
            .as_ref()
            .ok_or_else(|| PeriodicError::Unsupported("a segment's Jacobian is missing".into()))?;
        let next = (j + 1) % m;
        for r in 0..n {
            for c in 0..n {
                jac[(j * n + r, j * n + c)] += phi[(r, c)];
            }
            jac[(j * n + r, next * n + r)] -= 1.0;
        }
    }
    Ok(jac)
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |a, b| a.max(b.abs()))
}

/// The periodic orbit near the scaled state `guess` (at t = 0): segments from the settings or
/// from the growth of one period, Newton, and the orbit's report.
pub fn find_orbit<M: NewmarkModel + Clone>(
    problem: &OrbitProblem<M>,
    guess: &[f64],
    settings: &ShootingSettings,
) -> Result<Orbit, PeriodicError> {
    let segments = match settings.segments {
        Some(m) => m.max(1),
        None => {
            let one = problem.flows(&[guess.to_vec()], true)?;
            let growth = one[0].jacobian.as_ref().map_or(f64::NAN, column_norm_max);
            segments_for_growth(growth)
        }
    };
    let xs = problem.spread(guess, segments)?;
    let (xs, flows, residual, iterations) = newton(problem, xs, settings)?;
    Orbit::from_flows(problem, xs, &flows, residual, iterations)
}

/// The largest column 1-norm.
pub fn column_norm_max(a: &Dense) -> f64 {
    (0..a.cols())
        .map(|j| (0..a.rows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}
