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

use crate::model::{Contact, GearDynamics, ModelScales};
use crate::newmark::NewmarkModel;
use crate::solver::{Newmark, RunStats, State};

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
    /// Time measured.
    pub measured_time: f64,
    /// λ1 as it converged: (time into the measurement, running estimate).
    pub running_largest: Vec<(f64, f64)>,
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
    let mut pairs: Vec<(f64, f64)> = (0..k)
        .map(|i| {
            let lambda = (logs[0][i] + logs[1][i]) / total;
            let (a, b) = (logs[0][i] / ta, logs[1][i] / tb);
            (lambda, 0.5 * (a - b).abs())
        })
        .collect();
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
    Ok(LyapunovSpectrum {
        sum: pairs.iter().map(|p| p.0).sum(),
        exponents: pairs.iter().map(|p| p.0).collect(),
        uncertainty: pairs.iter().map(|p| p.1).collect(),
        divergence_mean: div / total,
        measured_time: total,
        running_largest: running,
    })
}

// --- smooth flows ---------------------------------------------------------------------------

/// A smooth flow y' = f(t, y) with its Jacobian ∂f/∂y (row-major), stepped by classic RK4 on
/// the state and the variational equation together.
pub struct OdeTangent<F, J>
where
    F: Fn(f64, &[f64], &mut [f64]),
    J: Fn(f64, &[f64], &mut [f64]),
{
    pub f: F,
    pub jacobian: J,
    pub y: Vec<f64>,
    pub t: f64,
    pub dt: f64,
}

impl<F, J> OdeTangent<F, J>
where
    F: Fn(f64, &[f64], &mut [f64]),
    J: Fn(f64, &[f64], &mut [f64]),
{
    /// d/dt of (y, V): f(t, y) and J(t, y)·V for every column V; also tr J.
    fn rates(&self, t: f64, y: &[f64], v: &[Vec<f64>], dy: &mut [f64], dv: &mut [Vec<f64>]) -> f64 {
        let n = y.len();
        (self.f)(t, y, dy);
        let mut jac = vec![0.0; n * n];
        (self.jacobian)(t, y, &mut jac);
        for (col, out) in v.iter().zip(dv.iter_mut()) {
            for i in 0..n {
                out[i] = (0..n).map(|j| jac[i * n + j] * col[j]).sum();
            }
        }
        (0..n).map(|i| jac[i * n + i]).sum()
    }
}

impl<F, J> TangentSystem for OdeTangent<F, J>
where
    F: Fn(f64, &[f64], &mut [f64]),
    J: Fn(f64, &[f64], &mut [f64]),
{
    fn dim(&self) -> usize {
        self.y.len()
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn step(&mut self, tangents: &mut [Vec<f64>]) -> Result<f64, LyapunovError> {
        let (n, h, t) = (self.y.len(), self.dt, self.t);
        let m = tangents.len();
        let zeros = || (vec![0.0; n], vec![vec![0.0; n]; m]);
        let shifted = |y: &[f64], v: &[Vec<f64>], dy: &[f64], dv: &[Vec<f64>], c: f64| {
            let ys: Vec<f64> = y.iter().zip(dy).map(|(a, b)| a + c * b).collect();
            let vs: Vec<Vec<f64>> = v
                .iter()
                .zip(dv)
                .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x + c * y).collect())
                .collect();
            (ys, vs)
        };
        let (mut k1, mut l1) = zeros();
        let d1 = self.rates(t, &self.y, tangents, &mut k1, &mut l1);
        let (y2, v2) = shifted(&self.y, tangents, &k1, &l1, 0.5 * h);
        let (mut k2, mut l2) = zeros();
        let d2 = self.rates(t + 0.5 * h, &y2, &v2, &mut k2, &mut l2);
        let (y3, v3) = shifted(&self.y, tangents, &k2, &l2, 0.5 * h);
        let (mut k3, mut l3) = zeros();
        let d3 = self.rates(t + 0.5 * h, &y3, &v3, &mut k3, &mut l3);
        let (y4, v4) = shifted(&self.y, tangents, &k3, &l3, h);
        let (mut k4, mut l4) = zeros();
        let d4 = self.rates(t + h, &y4, &v4, &mut k4, &mut l4);
        for i in 0..n {
            self.y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        for (c, v) in tangents.iter_mut().enumerate() {
            for i in 0..n {
                v[i] += h / 6.0 * (l1[c][i] + 2.0 * l2[c][i] + 2.0 * l3[c][i] + l4[c][i]);
            }
        }
        self.t += h;
        if !self.y.iter().all(|x| x.is_finite()) {
            return Err(LyapunovError::Diverged { t: self.t });
        }
        // Simpson's rule for ∫ tr J dt over the step.
        Ok(h / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4))
    }
}

// --- the gear model under Newmark-β -----------------------------------------------------------

const BETA: f64 = 0.25;
const GAMMA: f64 = 0.5;

/// ∂q̈/∂q and ∂q̈/∂q̇ at one state on the branch of the backlash function of that state (the
/// model's own derivative of its equations).
fn jacobian<M: GearDynamics + ?Sized>(
    model: &M,
    t: f64,
    q: &[f64; 4],
    v: &[f64; 4],
) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let j = model.jacobian(t, q, v, None);
    (j.dq, j.dv)
}

/// Solves the 4×4 system m x = r (Gaussian elimination with partial pivoting).
fn solve4(mut m: [[f64; 4]; 4], mut r: [f64; 4]) -> [f64; 4] {
    for c in 0..4 {
        let p = (c..4)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap_or(c);
        m.swap(c, p);
        r.swap(c, p);
        let d = m[c][c];
        if d == 0.0 {
            continue;
        }
        for i in c + 1..4 {
            let f = m[i][c] / d;
            for j in c..4 {
                m[i][j] -= f * m[c][j];
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = [0.0; 4];
    for c in (0..4).rev() {
        let s: f64 = (c + 1..4).map(|j| m[c][j] * x[j]).sum();
        x[c] = if m[c][c] != 0.0 {
            (r[c] - s) / m[c][c]
        } else {
            0.0
        };
    }
    x
}

fn mat_vec(m: &[[f64; 4]; 4], x: &[f64; 4]) -> [f64; 4] {
    std::array::from_fn(|i| (0..4).map(|j| m[i][j] * x[j]).sum())
}

/// The gear model stepped by Newmark-β (the same kernel as every other run), with its tangent
/// vectors advanced by the derivative of the Newmark step:
///
/// q₁ = q₀ + dt v₀ + dt²(½ − β) a₀ + β dt² a₁,  v₁ = v₀ + dt (1 − γ) a₀ + γ dt a₁,
/// a₁ = f(q₁, v₁, t₁), a₀ = f(q₀, v₀, t₀),
///
/// so (I − β dt² A₁ − γ dt B₁) da₁ = A₁ (dq₀ + dt dv₀ + dt²(½ − β) da₀) + B₁ (dv₀ + dt(1 − γ) da₀)
/// with A = ∂f/∂q, B = ∂f/∂q̇ and da₀ = A₀ dq₀ + B₀ dv₀. The divergence of the first-order field
/// (q, q̇) ↦ (q̇, f) is tr B, integrated over the step by the trapezoidal rule.
pub struct GearTangent<M: NewmarkModel> {
    model: M,
    stepper: Newmark,
    stats: RunStats,
    state: State,
    jac: ([[f64; 4]; 4], [[f64; 4]; 4]),
    dt: f64,
    /// Scale of each coordinate and velocity (tangent vectors are kept divided by it).
    q_scale: [f64; 4],
    v_scale: [f64; 4],
    /// Coordinates that move (the 2-DOF model's lateral ones are frozen).
    live: [bool; 4],
    /// Indices into (q, v) of the tangent space.
    index: Vec<usize>,
    bound: f64,
}

impl<M: NewmarkModel> GearTangent<M> {
    /// From `state` with the step `dt` [s] (use the run's time grid step). The 4-DOF model has
    /// 8 exponents, the torsional one 4. Refuses the model option that makes the vector field
    /// jump at δ = ±b (no mesh damping in the gap): that needs saltation matrices, which this
    /// does not apply.
    pub fn new(
        model: M,
        dt: f64,
        state: &State,
        mesh_damping_in_backlash: bool,
    ) -> Result<GearTangent<M>, LyapunovError> {
        if !mesh_damping_in_backlash {
            return Err(LyapunovError::Unsupported(
                "Lyapunov exponents need a vector field that is continuous at δ = ±b: with \
                 options.mesh_damping_in_backlash = false the damping force jumps there and the \
                 tangent vectors would need saltation matrices, which gearscope does not apply; \
                 set options.mesh_damping_in_backlash = true"
                    .into(),
            ));
        }
        let ModelScales {
            length_m,
            rb_m,
            mesh_mode_rad_s,
            divergence_bound_m,
        } = *model.scales();
        let q_scale = [length_m, length_m / rb_m[0], length_m, length_m / rb_m[1]];
        let v_scale = q_scale.map(|s| s * mesh_mode_rad_s);
        let live = if model.has_lateral() {
            [true; 4]
        } else {
            [false, true, false, true]
        };
        let index = (0..8).filter(|&i| live[i % 4]).collect();
        let stepper = Newmark::new(&model, dt, state);
        let jac = jacobian(&model, state.t, &state.q, &state.v);
        Ok(GearTangent {
            model,
            stepper,
            stats: RunStats::default(),
            state: *state,
            jac,
            dt,
            q_scale,
            v_scale,
            live,
            index,
            bound: divergence_bound_m,
        })
    }

    pub fn state(&self) -> State {
        self.state
    }
}

impl<M: NewmarkModel> TangentSystem for GearTangent<M> {
    fn dim(&self) -> usize {
        self.index.len()
    }
    fn time(&self) -> f64 {
        self.state.t
    }
    fn step(&mut self, tangents: &mut [Vec<f64>]) -> Result<f64, LyapunovError> {
        let smp = self.stepper.step(&mut self.stats);
        if !(smp.delta.abs() <= self.bound) || !smp.q.iter().chain(&smp.v).all(|x| x.is_finite()) {
            return Err(LyapunovError::Diverged { t: smp.t });
        }
        let s1 = self.stepper.state();
        let (a0, b0) = self.jac;
        let (a1, b1) = jacobian(&self.model, s1.t, &s1.q, &s1.v);
        let dt = self.dt;
        let mut m = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] =
                    f64::from(u8::from(i == j)) - BETA * dt * dt * a1[i][j] - GAMMA * dt * b1[i][j];
            }
        }
        for t in tangents.iter_mut() {
            // Scaled tangent → physical (dq, dv).
            let mut x = [0.0; 8];
            for (k, &i) in self.index.iter().enumerate() {
                x[i] = t[k]
                    * if i < 4 {
                        self.q_scale[i]
                    } else {
                        self.v_scale[i - 4]
                    };
            }
            let dq0: [f64; 4] = std::array::from_fn(|i| x[i]);
            let dv0: [f64; 4] = std::array::from_fn(|i| x[4 + i]);
            let (ad, bd) = (mat_vec(&a0, &dq0), mat_vec(&b0, &dv0));
            let da0: [f64; 4] = std::array::from_fn(|i| ad[i] + bd[i]);
            let pq: [f64; 4] =
                std::array::from_fn(|i| dq0[i] + dt * dv0[i] + dt * dt * (0.5 - BETA) * da0[i]);
            let pv: [f64; 4] = std::array::from_fn(|i| dv0[i] + dt * (1.0 - GAMMA) * da0[i]);
            let (r1, r2) = (mat_vec(&a1, &pq), mat_vec(&b1, &pv));
            let da1 = solve4(m, std::array::from_fn(|i| r1[i] + r2[i]));
            for i in 0..4 {
                x[i] = pq[i] + BETA * dt * dt * da1[i];
                x[4 + i] = pv[i] + GAMMA * dt * da1[i];
            }
            for (k, &i) in self.index.iter().enumerate() {
                t[k] = x[i]
                    / if i < 4 {
                        self.q_scale[i]
                    } else {
                        self.v_scale[i - 4]
                    };
            }
        }
        let trace = |b: &[[f64; 4]; 4]| {
            (0..4)
                .filter(|&i| self.live[i])
                .map(|i| b[i][i])
                .sum::<f64>()
        };
        let div = 0.5 * dt * (trace(&b0) + trace(&b1));
        self.jac = (a1, b1);
        self.state = s1;
        Ok(div)
    }
}

/// λ1 from two trajectories (Benettin's renormalisation): a copy started `d0` away (in the
/// scaled norm of [`GearTangent`]) along every coordinate, stepped by the same Newmark kernel,
/// pulled back to `d0` every `opts.reorthonormalise_every` steps; λ1 is the average log growth
/// rate. Returns (λ1, uncertainty) as [`spectrum`] defines them.
pub fn largest_two_trajectories<M: NewmarkModel + Clone>(
    model: M,
    dt: f64,
    state: &State,
    opts: &SpectrumOptions,
    d0: f64,
) -> Result<(f64, f64), LyapunovError> {
    let ModelScales {
        length_m,
        rb_m,
        mesh_mode_rad_s,
        divergence_bound_m,
    } = *model.scales();
    let q_scale = [length_m, length_m / rb_m[0], length_m, length_m / rb_m[1]];
    let v_scale = q_scale.map(|s| s * mesh_mode_rad_s);
    let live: [bool; 4] = if model.has_lateral() {
        [true; 4]
    } else {
        [false, true, false, true]
    };
    let mut stats = RunStats::default();
    let mut a = Newmark::new(&model, dt, state);
    for _ in 0..opts.transient_steps {
        a.step(&mut stats);
    }
    let start = a.state();
    let n_live = (0..8).filter(|&i| live[i % 4]).count() as f64;
    let offset = |s: &State, dist: f64, dir: &[f64; 8]| -> State {
        let mut out = *s;
        for i in 0..4 {
            out.q[i] += dist * dir[i] * q_scale[i];
            out.v[i] += dist * dir[4 + i] * v_scale[i];
        }
        out
    };
    let mut dir = [0.0; 8];
    for i in 0..8 {
        if live[i % 4] {
            dir[i] = 1.0 / n_live.sqrt();
        }
    }
    let mut b = Newmark::new(&model, dt, &offset(&start, d0, &dir));
    let (half, every) = (opts.steps / 2, opts.reorthonormalise_every.max(1));
    let mut logs = [0.0f64; 2];
    let t0 = start.t;
    let mut t_half = t0;
    for s in 1..=opts.steps {
        let sa = a.step(&mut stats);
        b.step(&mut stats);
        if !(sa.delta.abs() <= divergence_bound_m) {
            return Err(LyapunovError::Diverged { t: sa.t });
        }
        if s % every == 0 || s == half || s == opts.steps {
            let (xa, xb) = (a.state(), b.state());
            let mut d = [0.0; 8];
            for i in 0..4 {
                d[i] = (xb.q[i] - xa.q[i]) / q_scale[i];
                d[4 + i] = (xb.v[i] - xa.v[i]) / v_scale[i];
            }
            let dist = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(dist.is_finite() && dist > 0.0) {
                return Err(LyapunovError::Diverged { t: xa.t });
            }
            logs[usize::from(s > half)] += (dist / d0).ln();
            let unit = d.map(|x| x / dist);
            // The copy restarts d0 away along the direction it has grown in (in the same
            // time grid: the restart keeps t).
            b = Newmark::new(&model, dt, &offset(&xa, d0, &unit));
        }
        if s == half {
            t_half = a.state().t;
        }
    }
    let t_end = a.state().t;
    let lambda = (logs[0] + logs[1]) / (t_end - t0);
    let unc = 0.5 * (logs[0] / (t_half - t0) - logs[1] / (t_end - t_half)).abs();
    Ok((lambda, unc))
}

/// Contact state of a gear state (for callers that report where the trajectory spent its time).
pub fn contact_of<M: GearDynamics + ?Sized>(model: &M, s: &State) -> Contact {
    model.evaluate_at(s.t, &s.q, &s.v, None).contact
}

// --- the motion type ------------------------------------------------------------------------

/// The motion the paper names: periodic with period n common periods Tc, quasi-periodic,
/// chaotic, or not decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionClass {
    Periodic(u32),
    QuasiPeriodic,
    Chaotic,
    Undetermined,
}

impl MotionClass {
    /// `period-N`, `quasi-periodic`, `chaotic` or `undetermined` (the names scripts read).
    pub fn name(&self) -> String {
        match self {
            MotionClass::Periodic(n) => format!("period-{n}"),
            MotionClass::QuasiPeriodic => "quasi-periodic".into(),
            MotionClass::Chaotic => "chaotic".into(),
            MotionClass::Undetermined => "undetermined".into(),
        }
    }
    /// The period in common periods Tc, for periodic motion.
    pub fn period(&self) -> Option<u32> {
        match self {
            MotionClass::Periodic(n) => Some(*n),
            _ => None,
        }
    }
}

/// What the classification rests on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MotionEvidence {
    /// λ1 and its uncertainty [1/s].
    pub lle_per_s: f64,
    pub lle_uncertainty_per_s: f64,
    /// The second exponent and its uncertainty [1/s] (tangent method; None for two
    /// trajectories): a torus attracts, so beside its zero λ1 its λ2 is clearly negative.
    pub second_per_s: Option<f64>,
    pub second_uncertainty_per_s: Option<f64>,
    /// The smallest rate the measurement resolves, 1/T [1/s].
    pub resolution_per_s: f64,
    /// Period of the Poincaré section in driving-gear revolutions (None: it does not close
    /// within the detector's longest period), and its distinct clusters.
    pub section_period_revs: Option<u32>,
    pub poincare_clusters: usize,
    /// Revolutions per common period.
    pub revs_per_common_period: u32,
    /// Share of the δ spectrum's power (mean excluded) away from the harmonics of 1/Tc: near 0
    /// for a period-1 line spectrum, large for a broadband one (reported, not decided on).
    pub broadband_fraction: f64,
}

/// How many uncertainties λ1 must lie from zero to count as positive or negative.
pub const SIGNIFICANCE: f64 = 3.0;

/// Classifies from λ1 first, the Poincaré section second:
/// - λ1 > 3σ: chaotic (σ: the larger of λ1's uncertainty and the resolution 1/T);
/// - λ1 < −3σ: periodic, period n = lcm(section period, revolutions per Tc) / (revolutions
///   per Tc) common periods — or undetermined when the section has not closed yet (the run
///   is still converging onto the orbit);
/// - |λ1| ≤ 3σ: quasi-periodic when the section does not close, λ2 < −3σ2 and λ1 − λ2 > 3(σ + σ2)
///   (an attracting torus: one zero exponent told apart from the negative ones), else
///   undetermined (a periodic orbit at a
///   bifurcation, where λ1 passes through zero, or a run too short to converge — then λ2 is
///   not clearly negative either).
pub fn classify(e: &MotionEvidence) -> MotionClass {
    let sigma = e.lle_uncertainty_per_s.max(e.resolution_per_s);
    let r = e.revs_per_common_period.max(1);
    if !(e.lle_per_s.is_finite() && sigma.is_finite()) {
        return MotionClass::Undetermined;
    }
    if e.lle_per_s > SIGNIFICANCE * sigma {
        return MotionClass::Chaotic;
    }
    let periodic_section = e
        .section_period_revs
        .map(|p| period_in_common_periods(p, r));
    if e.lle_per_s < -SIGNIFICANCE * sigma {
        return periodic_section.map_or(MotionClass::Undetermined, MotionClass::Periodic);
    }
    // A torus: λ1 zero, and the negative λ2 told apart from it (a run still converging onto
    // a periodic orbit has a λ1 that is zero only within an uncertainty as wide as λ2's gap).
    let torus_attracts = match (e.second_per_s, e.second_uncertainty_per_s) {
        (Some(l2), Some(u2)) => {
            let s2 = u2.max(e.resolution_per_s);
            l2 < -SIGNIFICANCE * s2 && e.lle_per_s - l2 > SIGNIFICANCE * (sigma + s2)
        }
        _ => false,
    };
    match periodic_section {
        None if torus_attracts => MotionClass::QuasiPeriodic,
        _ => MotionClass::Undetermined,
    }
}

/// A section that repeats every `period_revs` revolutions, with `revs_per_tc` revolutions in a
/// common period Tc, is periodic with lcm(period_revs, revs_per_tc) / revs_per_tc periods Tc.
pub fn period_in_common_periods(period_revs: u32, revs_per_tc: u32) -> u32 {
    let (p, r) = (u64::from(period_revs.max(1)), u64::from(revs_per_tc.max(1)));
    (p / gcd(p, r)) as u32
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Share of `amplitude`'s power (bin 0 excluded) away from every `harmonic_every`-th bin (the
/// harmonics of 1/Tc when the window holds `harmonic_every` common periods).
pub fn broadband_fraction(amplitude: &[f64], harmonic_every: usize) -> f64 {
    let every = harmonic_every.max(1);
    // Bins beside a harmonic hold its leakage when the window is long enough to tell them.
    let leak = usize::from(every >= 4);
    let (mut total, mut off) = (0.0, 0.0);
    for (k, a) in amplitude.iter().enumerate().skip(1) {
        let p = a * a;
        total += p;
        let near = k % every;
        if near > leak && near < every - leak {
            off += p;
        }
    }
    if total > 0.0 {
        off / total
    } else {
        0.0
    }
}

// --- one case -------------------------------------------------------------------------------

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
}

impl Default for LyapunovSettings {
    fn default() -> Self {
        LyapunovSettings {
            method: LyapunovMethod::Tangent,
            measure_s: None,
            reorthonormalise_every: 20,
            exponents: 8,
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
    pub running_largest: Vec<(f64, f64)>,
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
            "classification": "chaotic if λ1 > 3σ, periodic (period from the Poincaré section, in Tc) if λ1 < -3σ, quasi-periodic if |λ1| <= 3σ and the section does not close, else undetermined; σ = max(uncertainty of λ1, 1/measured time)",
        })
    }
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
    use crate::model::LateralTorsionalModel;
    use crate::model::{ModelKind, TorsionalModel};
    if spec.integrator.method != crate::solver::Method::Newmark {
        return Err(LyapunovError::Unsupported(format!(
            "Lyapunov exponents are measured on the Newmark trajectory (the paper's method); \
             this run uses {}: use --method newmark",
            spec.integrator.method
        )));
    }
    let dt = r.grid.dt;
    let measure_s = settings.measure_s.unwrap_or(r.window.steps() as f64 * dt);
    if !(measure_s.is_finite() && measure_s > 0.0) {
        return Err(LyapunovError::OutOfRange {
            name: "lyapunov-time",
            value: measure_s.to_string(),
            allowed: "a finite time > 0 s",
        });
    }
    let steps = (measure_s / dt).round().max(2.0);
    if steps > spec.limits.max_steps {
        return Err(LyapunovError::OutOfRange {
            name: "lyapunov-time",
            value: measure_s.to_string(),
            allowed: "at most --max-steps steps of the run's step",
        });
    }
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
    let opts = SpectrumOptions {
        transient_steps,
        steps: steps as u64,
        reorthonormalise_every: settings.reorthonormalise_every.max(1),
        count: settings.exponents.clamp(1, 8),
    };
    let damping_in_gap = p.options.mesh_damping_in_backlash;
    let measured = match spec.model {
        ModelKind::LateralTorsional => measure_model(
            LateralTorsionalModel::new(p, spec.omega),
            settings.method,
            dt,
            &start,
            damping_in_gap,
            &opts,
        ),
        ModelKind::Torsional => measure_model(
            TorsionalModel::new(p, spec.omega),
            settings.method,
            dt,
            &start,
            damping_in_gap,
            &opts,
        ),
    }?;
    let Measured {
        exponents,
        uncertainty,
        sum,
        divergence,
        measured_time,
        running,
    } = measured;
    let steady = r.steady();
    let evidence = MotionEvidence {
        lle_per_s: exponents[0],
        lle_uncertainty_per_s: uncertainty[0],
        second_per_s: exponents.get(1).copied(),
        second_uncertainty_per_s: uncertainty.get(1).copied(),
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
    Ok(CaseLyapunov {
        method: settings.method,
        exponents_per_s: exponents,
        uncertainty_per_s: uncertainty,
        common_period_s: r.grid.common_period(),
        sum_per_s: sum,
        divergence_mean_per_s: divergence,
        measured_s: measured_time,
        running_largest: running,
        motion: classify(&evidence),
        evidence,
    })
}

/// What one measurement gives, whichever the method.
struct Measured {
    exponents: Vec<f64>,
    uncertainty: Vec<f64>,
    sum: f64,
    divergence: f64,
    measured_time: f64,
    running: Vec<(f64, f64)>,
}

fn measure_model<M: NewmarkModel + Clone>(
    m: M,
    method: LyapunovMethod,
    dt: f64,
    start: &State,
    damping_in_gap: bool,
    opts: &SpectrumOptions,
) -> Result<Measured, LyapunovError> {
    match method {
        LyapunovMethod::Tangent => {
            let l = spectrum(&mut GearTangent::new(m, dt, start, damping_in_gap)?, opts)?;
            Ok(Measured {
                exponents: l.exponents,
                uncertainty: l.uncertainty,
                sum: l.sum,
                divergence: l.divergence_mean,
                measured_time: l.measured_time,
                running: l.running_largest,
            })
        }
        LyapunovMethod::TwoTrajectories => {
            if !damping_in_gap {
                // The same refusal as the tangent method: one rule for both.
                GearTangent::new(m.clone(), dt, start, damping_in_gap)?;
            }
            let (l, u) = largest_two_trajectories(m, dt, start, opts, 1e-6)?;
            Ok(Measured {
                exponents: vec![l],
                uncertainty: vec![u],
                sum: f64::NAN,
                divergence: f64::NAN,
                measured_time: opts.steps as f64 * dt,
                running: vec![],
            })
        }
    }
}

// --- a measurement that runs as long as somebody watches ----------------------------------

/// The exponents so far of a [`RunningLyapunov`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunningEstimate {
    /// Exponents (largest first) and their uncertainties (the two halves, as [`spectrum`]).
    pub exponents: Vec<f64>,
    pub uncertainty: Vec<f64>,
    /// Time measured so far (after the settling time).
    pub measured_time: f64,
    /// λ1 as it converged: (time into the measurement, estimate).
    pub running_largest: Vec<(f64, f64)>,
}

/// The measurement of [`spectrum`] in increments without an end (the window's live λ1): the
/// tangent vectors follow the system from the start; the logs count after `settle` (time of
/// the system) only.
pub struct RunningLyapunov<S: TangentSystem> {
    sys: S,
    tangents: Vec<Vec<f64>>,
    every: u64,
    steps: u64,
    settle: f64,
    start: Option<f64>,
    logs: Vec<f64>,
    /// (time into the measurement, cumulative logs) at every re-orthonormalisation, thinned
    /// to at most [`RunningLyapunov::HISTORY`] entries.
    history: Vec<(f64, Vec<f64>)>,
}

impl<S: TangentSystem> RunningLyapunov<S> {
    const HISTORY: usize = 512;

    pub fn new(sys: S, count: usize, reorthonormalise_every: u64, settle: f64) -> Self {
        let n = sys.dim();
        let k = count.clamp(1, n);
        RunningLyapunov {
            tangents: (0..k)
                .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
                .collect(),
            sys,
            every: reorthonormalise_every.max(1),
            steps: 0,
            settle,
            start: None,
            logs: vec![0.0; k],
            history: Vec::new(),
        }
    }

    /// Takes `steps` steps of the system and its tangent vectors.
    pub fn advance(&mut self, steps: u64) -> Result<(), LyapunovError> {
        for _ in 0..steps {
            self.sys.step(&mut self.tangents)?;
            self.steps += 1;
            if !self.steps.is_multiple_of(self.every) {
                continue;
            }
            let r = orthonormalise(&mut self.tangents);
            let t = self.sys.time();
            match self.start {
                None if t >= self.settle => {
                    self.start = Some(t);
                    self.history.push((0.0, self.logs.clone()));
                }
                None => {}
                Some(t0) => {
                    for (acc, r) in self.logs.iter_mut().zip(r) {
                        *acc += r.max(f64::MIN_POSITIVE).ln();
                    }
                    self.history.push((t - t0, self.logs.clone()));
                    if self.history.len() > 2 * Self::HISTORY {
                        // Thin evenly in time: one entry per 1/HISTORY of the span (the
                        // first and the last stay), so the early convergence stays drawn.
                        let span = t - t0;
                        let mut kept: Vec<(f64, Vec<f64>)> = Vec::with_capacity(Self::HISTORY + 2);
                        let mut next = 0.0;
                        let last = self.history.len() - 1;
                        for (i, e) in self.history.drain(..).enumerate() {
                            if e.0 >= next || i == last {
                                next = e.0 + span / Self::HISTORY as f64;
                                kept.push(e);
                            }
                        }
                        self.history = kept;
                    }
                }
            }
        }
        Ok(())
    }

    /// The estimate so far; None until the measurement has begun and run a little.
    pub fn estimate(&self) -> Option<RunningEstimate> {
        let &(total, ref logs) = self.history.last()?;
        if total <= 0.0 || self.history.len() < 4 {
            return None;
        }
        // The entry nearest half-way splits the measurement into its two halves.
        let (th, ref lh) = *self.history.iter().min_by(|a, b| {
            (a.0 - 0.5 * total)
                .abs()
                .total_cmp(&(b.0 - 0.5 * total).abs())
        })?;
        let mut pairs: Vec<(f64, f64)> = (0..logs.len())
            .map(|i| {
                let lambda = logs[i] / total;
                let (a, b) = (
                    lh[i] / th.max(f64::MIN_POSITIVE),
                    (logs[i] - lh[i]) / (total - th).max(f64::MIN_POSITIVE),
                );
                (lambda, 0.5 * (a - b).abs())
            })
            .collect();
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
        Some(RunningEstimate {
            exponents: pairs.iter().map(|p| p.0).collect(),
            uncertainty: pairs.iter().map(|p| p.1).collect(),
            measured_time: total,
            running_largest: self
                .history
                .iter()
                .skip(1)
                .map(|(t, l)| (*t, l.iter().cloned().fold(f64::NEG_INFINITY, f64::max) / t))
                .collect(),
        })
    }
}
