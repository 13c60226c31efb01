//! Pseudo-arclength continuation of a branch of periodic orbits in one parameter, through
//! folds, with folds, period doublings, Neimark–Sacker points, branch points and grazings
//! detected between points and located by secant iteration on their test functions.
//!
//! The unknowns are y = (X, λ): the multiple-shooting states X and the parameter scaled to
//! λ = (p − from)/|to − from|, so that the range is one unit whatever the parameter. A point is
//! predicted along the tangent (the null vector of [G_X | G_λ], G_λ by a forward difference
//! over the same step grid) and corrected by Newton on (G = 0, t·(y − y_pred) = 0). The step
//! adapts to the corrector's iterations. Test functions between consecutive points: the
//! tangent's λ-component (fold), the real multiplier nearest +1 minus 1 (branch point where λ
//! does not turn), the real multiplier nearest −1 plus 1 (period doubling), the modulus of the
//! complex pair nearest the unit circle minus 1 (Neimark–Sacker), and min δ ∓ b (grazing: the
//! contact signature changes).

use super::dense::{null_vector, Dense, Lu};
use super::shooting::{
    column_norm_max, cyclic_jacobian, newton, segments_for_growth, Orbit, OrbitProblem,
    ShootingSettings,
};
use super::PeriodicError;
use crate::kernel::NewmarkModel;
use rustfft::num_complex::Complex64 as C64;
use serde::Serialize;

/// What to continue.
#[derive(Debug, Clone, Serialize)]
pub struct BranchSpec {
    /// `omega` or a parameter key.
    pub param: String,
    pub from: f64,
    pub to: f64,
    /// Periods of the orbit, in forcing periods.
    pub periods: usize,
    /// First, smallest and largest step in λ units (the range is 1).
    pub ds: f64,
    pub ds_min: f64,
    pub ds_max: f64,
    pub max_points: usize,
    pub shooting: ShootingSettings,
}

impl BranchSpec {
    pub fn new(param: &str, from: f64, to: f64) -> BranchSpec {
        BranchSpec {
            param: param.to_string(),
            from,
            to,
            periods: 1,
            ds: 2e-3,
            ds_min: 1e-5,
            ds_max: 1e-2,
            max_points: 5000,
            shooting: ShootingSettings::default(),
        }
    }

    fn lambda(&self, p: f64) -> f64 {
        (p - self.from) / (self.to - self.from).abs()
    }

    fn param(&self, lambda: f64) -> f64 {
        self.from + lambda * (self.to - self.from).abs()
    }
}

/// One point of a branch.
#[derive(Debug, Clone, Serialize)]
pub struct BranchPoint {
    /// Arclength from the first point (λ units).
    pub s: f64,
    pub param: f64,
    pub stable: bool,
    pub n_unstable: usize,
    pub mu_max: f64,
    pub amplitude_a1: f64,
    pub main_max: f64,
    pub main_min: f64,
    pub main_rms: f64,
    pub contact: String,
    pub contact_class: &'static str,
    pub residual: f64,
    pub liouville_difference: f64,
    pub newton_iterations: usize,
    pub segments: usize,
    pub multipliers: Vec<[f64; 2]>,
    /// The state at t = 0 (to start a run or a window on the orbit).
    pub state0: crate::solver::State,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpecialKind {
    Fold,
    PeriodDoubling,
    NeimarkSacker,
    Grazing,
    BranchPoint,
}

impl SpecialKind {
    pub fn name(self) -> &'static str {
        match self {
            SpecialKind::Fold => "fold",
            SpecialKind::PeriodDoubling => "period-doubling",
            SpecialKind::NeimarkSacker => "neimark-sacker",
            SpecialKind::Grazing => "grazing",
            SpecialKind::BranchPoint => "branch-point",
        }
    }

    fn prefix(self) -> &'static str {
        match self {
            SpecialKind::Fold => "LP",
            SpecialKind::PeriodDoubling => "PD",
            SpecialKind::NeimarkSacker => "NS",
            SpecialKind::Grazing => "GR",
            SpecialKind::BranchPoint => "BP",
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct SpecialPoint {
    pub kind: SpecialKind,
    pub label: String,
    pub param: f64,
    pub amplitude_a1: f64,
    /// The test function at the located point (0 at the exact point).
    pub test_function: f64,
    pub multipliers: Vec<[f64; 2]>,
    /// For a fold: the multiplier nearest +1 (the check that one is at +1).
    pub multiplier_nearest_plus_one: [f64; 2],
    pub state0: crate::solver::State,
    /// A unit eigenvector (scaled coordinates) of the critical multiplier, for switching onto
    /// the period-2k branch at a period doubling.
    #[serde(skip)]
    pub xs: Vec<Vec<f64>>,
}

/// Why the branch ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "reason")]
pub enum BranchStop {
    /// The parameter left [from, to] (the normal end).
    LeftRange {
        at: f64,
    },
    MaxPoints,
    /// The step fell below ds_min without a converged point.
    StepTooSmall {
        at: f64,
        last_error: String,
    },
    Cancelled,
}

#[derive(Debug, Clone, Serialize)]
pub struct Branch {
    pub points: Vec<BranchPoint>,
    pub special: Vec<SpecialPoint>,
    pub stop: BranchStop,
    /// Newton flows of whole segments taken (a measure of work).
    pub corrector_iterations: usize,
}

/// A converged point with what the next step needs.
struct Converged {
    xs: Vec<Vec<f64>>,
    lambda: f64,
    tangent: Vec<f64>,
    orbit: Orbit,
    steps: usize,
    /// [G_X | G_λ] at the point.
    jac: Dense,
}

/// Builds the problem at parameter value p (with a given step count, or the grid's own).
pub type ProblemAt<'a, M> =
    dyn Fn(f64, Option<usize>) -> Result<OrbitProblem<M>, PeriodicError> + 'a;

fn flatten(xs: &[Vec<f64>], lambda: f64) -> Vec<f64> {
    xs.iter().flatten().copied().chain([lambda]).collect()
}

fn unflatten(y: &[f64], n: usize) -> (Vec<Vec<f64>>, f64) {
    let m = (y.len() - 1) / n;
    (
        (0..m).map(|j| y[j * n..(j + 1) * n].to_vec()).collect(),
        y[y.len() - 1],
    )
}

/// [G_X | G_λ] at (xs, λ) with the step count `steps`, and G.
fn extended_jacobian<M: NewmarkModel + Clone>(
    spec: &BranchSpec,
    build: &ProblemAt<M>,
    xs: &[Vec<f64>],
    lambda: f64,
    steps: usize,
) -> Result<(Dense, Vec<f64>, Orbit), PeriodicError> {
    let problem = build(spec.param(lambda), Some(steps))?;
    let flows = problem.flows(xs, true)?;
    let g = problem.residual(xs, &flows);
    let n = problem.coords.dim();
    let m = xs.len();
    let h = 1e-7_f64.max(1e-7 * lambda.abs());
    let shifted = build(spec.param(lambda + h), Some(steps))?;
    let g_shift = shifted.residual(xs, &shifted.flows(xs, false)?);
    let mut jac = cyclic_jacobian(&flows, n, 1)?;
    for (i, (a, b)) in g_shift.iter().zip(&g).enumerate() {
        jac[(i, n * m)] = (a - b) / h;
    }
    let residual = g.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let orbit = Orbit::from_flows(&problem, xs.to_vec(), &flows, residual, 0)?;
    Ok((jac, g, orbit))
}

/// Newton–chord on (G = 0, t·(y − y_pred) = 0) from the prediction: the extended Jacobian
/// `jac_start` (the last point's) for every iteration, G from plain flows (no tangents), the
/// Jacobian refreshed at the iterate once if the chord stalls; at convergence the extended
/// Jacobian of the converged point (its multipliers, its tangent). One tangent flow a point
/// where the chord converges: the tangent flow costs ~10 plain ones.
fn correct<M: NewmarkModel + Clone>(
    spec: &BranchSpec,
    build: &ProblemAt<M>,
    predicted: &[f64],
    tangent: &[f64],
    n: usize,
    steps: usize,
    jac_start: &Dense,
) -> Result<(Vec<f64>, Dense, Orbit, usize), PeriodicError> {
    const MAX_ITERATIONS: usize = 14;
    const REFRESH_AT: usize = 5;
    let mut y = predicted.to_vec();
    let tol = spec.shooting.tolerance;
    let (mut last, mut norm) = (f64::NAN, f64::NAN);
    let mut jac = jac_start.clone();
    let mut lu = bordered(&jac, tangent)?;
    for iteration in 0..MAX_ITERATIONS {
        let (xs, lambda) = unflatten(&y, n);
        let problem = build(spec.param(lambda), Some(steps))?;
        let g = problem.residual(&xs, &problem.flows(&xs, false)?);
        norm = g.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        // As in shooting: at the floor of the map's rounding a residual up to 100 tolerances
        // is accepted once the steps have become negligible.
        if norm <= tol || (norm <= 100.0 * tol && last < 1e-9) {
            let (jac, _, orbit) = extended_jacobian(spec, build, &xs, lambda, steps)?;
            return Ok((y, jac, orbit, iteration));
        }
        if iteration == REFRESH_AT {
            jac = extended_jacobian(spec, build, &xs, lambda, steps)?.0;
            lu = bordered(&jac, tangent)?;
        }
        let mut rhs: Vec<f64> = g.iter().map(|x| -x).collect();
        let along: f64 = tangent
            .iter()
            .zip(y.iter().zip(predicted))
            .map(|(t, (a, b))| t * (a - b))
            .sum();
        rhs.push(-along);
        let step = lu.solve(&rhs);
        last = step.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        if !last.is_finite() {
            break;
        }
        for (yi, si) in y.iter_mut().zip(&step) {
            *yi += si;
        }
    }
    Err(PeriodicError::NoConvergence {
        residual: norm,
        tolerance: tol,
        iterations: MAX_ITERATIONS,
        last_step: last,
    })
}

/// The LU of [[G_X, G_λ]; tᵀ].
fn bordered(jac: &Dense, tangent: &[f64]) -> Result<Lu, PeriodicError> {
    let dim = jac.cols();
    let mut full = Dense::zeros(dim, dim);
    for r in 0..dim - 1 {
        for c in 0..dim {
            full[(r, c)] = jac[(r, c)];
        }
    }
    for c in 0..dim {
        full[(dim - 1, c)] = tangent[c];
    }
    Ok(Lu::new(&full)?)
}

/// The multiplier nearest `target` on the real axis (a real one), or None.
fn real_nearest(mu: &[C64], target: f64) -> Option<f64> {
    mu.iter()
        .filter(|m| m.im.abs() <= 1e-9 * m.norm().max(1e-300))
        .map(|m| m.re)
        .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
}

/// |μ| − 1 of the complex pair nearest the unit circle, or None.
fn complex_nearest(mu: &[C64]) -> Option<f64> {
    mu.iter()
        .filter(|m| m.im.abs() > 1e-9 * m.norm().max(1e-300))
        .map(|m| m.norm() - 1.0)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
}

/// Counts of real multipliers beyond +1, beyond −1, and complex ones outside the circle.
fn crossings(mu: &[C64]) -> (usize, usize, usize) {
    let real = |m: &&C64| m.im.abs() <= 1e-9 * m.norm().max(1e-300);
    (
        mu.iter().filter(real).filter(|m| m.re > 1.0).count(),
        mu.iter().filter(real).filter(|m| m.re < -1.0).count(),
        mu.iter().filter(|m| !real(m) && m.norm() > 1.0).count(),
    )
}

/// The test function of `kind` at a converged point.
fn test_function(kind: SpecialKind, c: &Converged, b_side: Option<bool>) -> f64 {
    let mu = &c.orbit.multipliers_c;
    match kind {
        SpecialKind::Fold => c.tangent[c.tangent.len() - 1],
        SpecialKind::BranchPoint => real_nearest(mu, 1.0).map_or(f64::NAN, |x| x - 1.0),
        SpecialKind::PeriodDoubling => real_nearest(mu, -1.0).map_or(f64::NAN, |x| x + 1.0),
        SpecialKind::NeimarkSacker => complex_nearest(mu).unwrap_or(f64::NAN),
        SpecialKind::Grazing => {
            if b_side == Some(true) {
                c.orbit.back_flank_margin_m
            } else {
                c.orbit.separation_margin_m
            }
        }
    }
}

/// Continues the branch through the orbit `start` (converged at parameter `spec.from`, or
/// wherever its problem was built), calling `progress` with each point. `cancel` stops it.
pub fn continue_branch<M: NewmarkModel + Clone>(
    spec: &BranchSpec,
    build: &ProblemAt<M>,
    start: Orbit,
    start_param: f64,
    progress: &mut dyn FnMut(&BranchPoint),
    cancel: &dyn Fn() -> bool,
) -> Result<Branch, PeriodicError> {
    let steps = start.steps_per_period;
    let n = start.xs[0].len();
    let lambda0 = spec.lambda(start_param);
    let (jac, _, orbit) = extended_jacobian(spec, build, &start.xs, lambda0, steps)?;
    let direction = if spec.to >= spec.from { 1.0 } else { -1.0 };
    let mut orient = vec![0.0; jac.cols()];
    orient[jac.cols() - 1] = direction;
    let tangent = null_vector(&jac, Some(&orient))?;
    let mut current = Converged {
        xs: start.xs.clone(),
        lambda: lambda0,
        tangent,
        orbit,
        steps,
        jac,
    };
    let mut branch = Branch {
        points: Vec::new(),
        special: Vec::new(),
        stop: BranchStop::MaxPoints,
        corrector_iterations: 0,
    };
    let mut s = 0.0;
    let push =
        |branch: &mut Branch, c: &Converged, s: f64, progress: &mut dyn FnMut(&BranchPoint)| {
            let p = point_of(spec, c, s);
            progress(&p);
            branch.points.push(p);
        };
    push(&mut branch, &current, s, progress);
    let mut ds = spec.ds;
    let mut counts: std::collections::HashMap<&'static str, usize> = Default::default();
    while branch.points.len() < spec.max_points {
        if cancel() {
            branch.stop = BranchStop::Cancelled;
            break;
        }
        let next = match step_from(spec, build, &current, ds, n) {
            Ok((c, iterations)) => {
                branch.corrector_iterations += iterations + 1;
                if iterations <= 3 {
                    ds = (ds * 1.5).min(spec.ds_max);
                } else if iterations >= 7 {
                    ds = (ds * 0.6).max(spec.ds_min);
                }
                c
            }
            Err(e) => {
                // Where the arclength corrector fails — near a grazing the map is not smooth
                // and its derivative jumps — a step in the parameter alone with the full
                // shooting Newton (line search, fresh Jacobians) often passes; else halve.
                if let Ok(c) = natural_step(spec, build, &current, ds) {
                    branch.corrector_iterations += c.orbit.newton_iterations + 1;
                    c
                } else {
                    ds *= 0.5;
                    if ds < spec.ds_min {
                        branch.stop = BranchStop::StepTooSmall {
                            at: spec.param(current.lambda),
                            last_error: e.to_string(),
                        };
                        break;
                    }
                    continue;
                }
            }
        };
        let step_length = ds_between(&current, &next);
        // Special points between `current` and `next`.
        for (kind, b_side) in detected(&current, &next) {
            if let Some(sp) = locate(spec, build, &current, &next, kind, b_side, n, &mut counts) {
                branch.special.push(sp);
            }
        }
        s += step_length;
        let out_of_range = !(0.0..=1.0).contains(&next.lambda);
        current = resegment(spec, build, &next).unwrap_or(next);
        push(&mut branch, &current, s, progress);
        if out_of_range {
            branch.stop = BranchStop::LeftRange {
                at: spec.param(current.lambda),
            };
            break;
        }
    }
    Ok(branch)
}

fn ds_between(a: &Converged, b: &Converged) -> f64 {
    let ya = flatten(&a.xs, a.lambda);
    let yb = flatten(&b.xs, b.lambda);
    ya.iter()
        .zip(&yb)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Predictor along the tangent by `ds`, corrector, the new tangent.
fn step_from<M: NewmarkModel + Clone>(
    spec: &BranchSpec,
    build: &ProblemAt<M>,
    from: &Converged,
    ds: f64,
    n: usize,
) -> Result<(Converged, usize), PeriodicError> {
    let y0 = flatten(&from.xs, from.lambda);
    let predicted: Vec<f64> = y0
        .iter()
        .zip(&from.tangent)
        .map(|(y, t)| y + ds * t)
        .collect();
    let lambda_pred = predicted[predicted.len() - 1];
    // The new point's own grid (the sweeps' steps at that speed).
    let steps = build(spec.param(lambda_pred), None)?.steps;
    let (y, jac, orbit, iterations) =
        correct(spec, build, &predicted, &from.tangent, n, steps, &from.jac)?;
    let tangent = null_vector(&jac, Some(&from.tangent))?;
    let (xs, lambda) = unflatten(&y, n);
    Ok((
        Converged {
            xs,
            lambda,
            tangent,
            orbit,
            steps,
            jac,
        },
        iterations,
    ))
}

/// A step of `ds` in λ alone (in the branch's direction) solved by shooting at fixed λ.
fn natural_step<M: NewmarkModel + Clone>(
    spec: &BranchSpec,
    build: &ProblemAt<M>,
    from: &Converged,
    ds: f64,
) -> Result<Converged, PeriodicError> {
    let t_lambda = from.tangent[from.tangent.len() - 1];
    let lambda = from.lambda + ds * if t_lambda >= 0.0 { 1.0 } else { -1.0 };
    let problem = build(spec.param(lambda), None)?;
    // A few iterations only: this is a fallback tried before the step is halved.
    let settings = ShootingSettings {
        max_iterations: 6,
        ..spec.shooting
    };
    let (xs, _, _, iterations) = newton(&problem, from.xs.clone(), &settings)?;
    let (jac, _, mut orbit) = extended_jacobian(spec, build, &xs, lambda, problem.steps)?;
    orbit.newton_iterations = iterations;
    let tangent = null_vector(&jac, Some(&from.tangent))?;
    Ok(Converged {
        xs,
        lambda,
        tangent,
        orbit,
        steps: problem.steps,
        jac,
    })
}

/// More segments where one has grown past 10⁶ (its states split along the orbit), so the
/// corrector stays conditioned as the branch becomes strongly unstable. None: unchanged.
fn resegment<M: NewmarkModel + Clone>(
    spec: &BranchSpec,
    build: &ProblemAt<M>,
    c: &Converged,
) -> Option<Converged> {
    let worst = c
        .orbit
        .jacobians
        .iter()
        .map(column_norm_max)
        .fold(0.0, f64::max);
    if !(worst > 1e6) {
        return None;
    }
    let total = c
        .orbit
        .jacobians
        .iter()
        .map(column_norm_max)
        .map(segments_for_growth)
        .sum::<usize>();
    let m = total.max(c.xs.len() + 1).min(256);
    let Ok(problem) = build(spec.param(c.lambda), Some(c.steps)) else {
        return None;
    };
    // Each new segment's start from the old segment that holds it.
    let old = super::flow::segment_bounds(c.steps, c.xs.len());
    let new = super::flow::segment_bounds(c.steps, m);
    let mut xs = Vec::with_capacity(m);
    for &start in &new[..m] {
        let j = old
            .partition_point(|&b| b <= start)
            .saturating_sub(1)
            .min(c.xs.len() - 1);
        let from = old[j];
        if start == from {
            xs.push(c.xs[j].clone());
            continue;
        }
        match super::flow::flow_segment(
            &problem.model,
            &problem.coords,
            &c.xs[j],
            from as f64 * problem.flow.dt_s,
            start - from,
            &problem.flow,
            false,
        ) {
            Ok(f) => xs.push(f.end),
            Err(_) => return None,
        }
    }
    let Ok((xs, _, _, _)) = newton(&problem, xs, &spec.shooting) else {
        return None;
    };
    let Ok((jac, _, orbit)) = extended_jacobian(spec, build, &xs, c.lambda, c.steps) else {
        return None;
    };
    let mut orient = vec![0.0; jac.cols()];
    orient[jac.cols() - 1] = c.tangent[c.tangent.len() - 1];
    let Ok(tangent) = null_vector(&jac, Some(&orient)) else {
        return None;
    };
    Some(Converged {
        xs,
        lambda: c.lambda,
        tangent,
        orbit,
        steps: c.steps,
        jac,
    })
}

/// The kinds whose test functions change sign between two points.
fn detected(a: &Converged, b: &Converged) -> Vec<(SpecialKind, Option<bool>)> {
    let mut out = Vec::new();
    let (ta, tb) = (
        a.tangent[a.tangent.len() - 1],
        b.tangent[b.tangent.len() - 1],
    );
    let (pa, ma, ca) = crossings(&a.orbit.multipliers_c);
    let (pb, mb, cb) = crossings(&b.orbit.multipliers_c);
    let fold = ta * tb < 0.0;
    if fold {
        out.push((SpecialKind::Fold, None));
    } else if pa != pb {
        out.push((SpecialKind::BranchPoint, None));
    }
    if ma != mb {
        out.push((SpecialKind::PeriodDoubling, None));
    }
    if ca != cb {
        out.push((SpecialKind::NeimarkSacker, None));
    }
    let sep = a.orbit.separation_margin_m * b.orbit.separation_margin_m < 0.0;
    let back = a.orbit.back_flank_margin_m * b.orbit.back_flank_margin_m < 0.0;
    if sep {
        out.push((SpecialKind::Grazing, Some(false)));
    }
    if back {
        out.push((SpecialKind::Grazing, Some(true)));
    }
    out
}

/// Secant iteration on the test function between `a` and `b` along the arclength from `a`.
#[allow(clippy::too_many_arguments)]
fn locate<M: NewmarkModel + Clone>(
    spec: &BranchSpec,
    build: &ProblemAt<M>,
    a: &Converged,
    b: &Converged,
    kind: SpecialKind,
    b_side: Option<bool>,
    n: usize,
    counts: &mut std::collections::HashMap<&'static str, usize>,
) -> Option<SpecialPoint> {
    let (fa, fb) = (
        test_function(kind, a, b_side),
        test_function(kind, b, b_side),
    );
    let h = ds_between(a, b);
    let (mut s_lo, mut f_lo, mut s_hi, mut f_hi) = (0.0, fa, h, fb);
    let mut best: Option<Converged> = None;
    let mut best_f = f64::INFINITY;
    for _ in 0..6 {
        if !(f_lo.is_finite() && f_hi.is_finite()) || f_lo == f_hi {
            break;
        }
        // Regula falsi, kept inside the bracket.
        let s = (s_lo - f_lo * (s_hi - s_lo) / (f_hi - f_lo)).clamp(0.05 * h, 0.95 * h);
        let Ok((c, _)) = step_from(spec, build, a, s, n) else {
            break;
        };
        let f = test_function(kind, &c, b_side);
        if f.abs() < best_f.abs() {
            best_f = f;
            best = Some(c);
        }
        if f.abs() < 1e-6 {
            break;
        }
        if f * f_lo < 0.0 {
            (s_hi, f_hi) = (s, f);
        } else {
            (s_lo, f_lo) = (s, f);
        }
    }
    let c = match best {
        Some(c) => c,
        // Not refined: the nearer end.
        None => {
            if fa.abs() <= fb.abs() {
                clone_converged(a)
            } else {
                clone_converged(b)
            }
        }
    };
    let count = counts.entry(kind.prefix()).or_insert(0);
    *count += 1;
    let mu = &c.orbit.multipliers_c;
    let nearest = mu
        .iter()
        .min_by(|x, y| (*x - 1.0).norm().total_cmp(&(*y - 1.0).norm()))
        .map_or([f64::NAN; 2], |m| [m.re, m.im]);
    Some(SpecialPoint {
        kind,
        label: format!("{}{}", kind.prefix(), count),
        param: spec.param(c.lambda),
        amplitude_a1: c.orbit.delta_a1_m,
        test_function: test_function(kind, &c, b_side),
        multipliers: c.orbit.multipliers.clone(),
        multiplier_nearest_plus_one: nearest,
        state0: c.orbit.state0,
        xs: c.xs.clone(),
    })
}

fn clone_converged(c: &Converged) -> Converged {
    Converged {
        xs: c.xs.clone(),
        lambda: c.lambda,
        tangent: c.tangent.clone(),
        orbit: c.orbit.clone(),
        steps: c.steps,
        jac: c.jac.clone(),
    }
}

fn point_of(spec: &BranchSpec, c: &Converged, s: f64) -> BranchPoint {
    let o = &c.orbit;
    BranchPoint {
        s,
        param: spec.param(c.lambda),
        stable: o.stable,
        n_unstable: o.n_unstable,
        mu_max: o.mu_max(),
        amplitude_a1: o.delta_a1_m,
        main_max: o.delta_max_m,
        main_min: o.delta_min_m,
        main_rms: o.delta_rms_m,
        contact: o.contact_signature(),
        contact_class: o.contact_class(),
        residual: o.residual,
        liouville_difference: o.liouville.relative_difference,
        newton_iterations: o.newton_iterations,
        segments: o.segments,
        multipliers: o.multipliers.clone(),
        state0: o.state0,
    }
}
