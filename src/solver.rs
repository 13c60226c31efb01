//! Time integrators: problem (a [`GearDynamics`] model) → solver (its own reusable state) →
//! solution (samples handed to an observer).
//!
//! - [`Newmark`]: average-acceleration Newmark-β (γ = ½, β = ¼), the paper's method, with a
//!   simplified Newton iteration (Jacobian of the ρ = 0 model, frozen per contact state).
//! - [`Rk4`]: classic fixed-step Runge–Kutta.
//! - [`Dopri5`]: adaptive Dormand–Prince 5(4) with dense output. It integrates one smooth branch
//!   of the backlash function at a time, locates the crossings δ = ±b as events, lands a step
//!   exactly on each and restarts on the new branch: the project's accuracy reference.

use crate::model::{Angles, Contact, Evaluation, GearDynamics, Mat4};
use serde::{Deserialize, Serialize};

/// Physical state at time t: positions q and velocities v (layout of [`crate::model`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct State {
    pub t: f64,
    pub q: [f64; 4],
    pub v: [f64; 4],
}

impl State {
    pub fn rest() -> State {
        State::default()
    }
}

/// One output sample.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub t: f64,
    pub q: [f64; 4],
    pub v: [f64; 4],
    pub delta: f64,
    pub delta_dot: f64,
    pub mesh_force: f64,
}

impl Sample {
    pub fn from_eval(t: f64, q: [f64; 4], v: [f64; 4], e: &Evaluation) -> Sample {
        Sample {
            t,
            q,
            v,
            delta: e.delta,
            delta_dot: e.delta_dot,
            mesh_force: e.mesh_force,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Newmark-β average acceleration with Newton iterations (the paper's method).
    Newmark,
    /// Classic 4th-order Runge–Kutta, fixed step.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with event location at δ = ±b.
    Adaptive,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Method::Newmark => "newmark",
            Method::Rk4 => "rk4",
            Method::Adaptive => "adaptive",
        })
    }
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
pub enum Divergence {
    #[error("diverged at t = {t:e} s: the state is no longer finite")]
    NonFinite { t: f64 },
    #[error("diverged at t = {t:e} s: |delta| = {delta:e} m exceeds the bound {bound:e} m")]
    DeflectionBound { t: f64, delta: f64, bound: f64 },
    #[error("adaptive step size underflow at t = {t:e} s (h = {h:e} s)")]
    StepUnderflow { t: f64, h: f64 },
}

/// Counters of one run.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct RunStats {
    /// Accepted steps.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Rejected adaptive steps.
    pub rejected: u64,
    /// Contact-boundary events located (adaptive only).
    pub events: u64,
    /// Newton iterations (Newmark only) and steps whose iteration hit the cap.
    pub newton_iterations: u64,
    pub newton_unconverged: u64,
}

/// Bound on |δ| beyond which a run counts as diverged: far outside any physical tooth
/// deflection (1000× the backlash plus error plus static deflection, and at least 1 cm).
pub fn divergence_bound(p: &crate::params::Params) -> f64 {
    let static_deflection = (p.load.tdm / p.gear.rb1).abs() / p.mesh.km;
    (1000.0 * (p.mesh.b + p.mesh.er + p.mesh.e0.abs() + static_deflection)).max(1e-2)
}

#[inline(always)]
fn check(t: f64, s: &Sample, bound: f64) -> Result<(), Divergence> {
    let finite = s.q.iter().chain(s.v.iter()).all(|x| x.is_finite()) && s.delta.is_finite();
    if !finite {
        return Err(Divergence::NonFinite { t });
    }
    if s.delta.abs() > bound {
        return Err(Divergence::DeflectionBound {
            t,
            delta: s.delta,
            bound,
        });
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Fast trigonometry for fixed-step methods.

/// sin and cos of a phase ω t + φ0 advanced by a fixed increment per step with an exact
/// rotation, re-synchronised with the library sin_cos every `RESYNC` steps to bound round-off.
#[derive(Debug, Clone, Copy)]
struct Rotor {
    omega: f64,
    phase0: f64,
    sin: f64,
    cos: f64,
    rot_sin: f64,
    rot_cos: f64,
}

const RESYNC: u64 = 256;

impl Rotor {
    fn new(omega: f64, phase0: f64, t: f64, dt: f64) -> Rotor {
        let (sin, cos) = (omega * t + phase0).sin_cos();
        let (rot_sin, rot_cos) = (omega * dt).sin_cos();
        Rotor {
            omega,
            phase0,
            sin,
            cos,
            rot_sin,
            rot_cos,
        }
    }
    #[inline(always)]
    fn advance(&mut self, t_new: f64, resync: bool) {
        if resync {
            let (s, c) = (self.omega * t_new + self.phase0).sin_cos();
            self.sin = s;
            self.cos = c;
        } else {
            let s = self.sin * self.rot_cos + self.cos * self.rot_sin;
            let c = self.cos * self.rot_cos - self.sin * self.rot_sin;
            self.sin = s;
            self.cos = c;
        }
    }
}

/// sin and cos of a small angle |x| ≤ 0.1 by Taylor series (truncation < 3e-19), else the
/// library. Multiplications by reciprocal constants only: a chain of divisions costs ~10× more.
#[inline(always)]
fn small_sin_cos(x: f64) -> (f64, f64) {
    if x.abs() > 0.1 {
        return x.sin_cos();
    }
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = -1.0 / 5040.0;
    const S9: f64 = 1.0 / 362880.0;
    const C2: f64 = -0.5;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    const C8: f64 = 1.0 / 40320.0;
    const C10: f64 = -1.0 / 3628800.0;
    let x2 = x * x;
    let s = x + x * x2 * (S3 + x2 * (S5 + x2 * (S7 + x2 * S9)));
    let c = 1.0 + x2 * (C2 + x2 * (C4 + x2 * (C6 + x2 * (C8 + x2 * C10))));
    (s, c)
}

/// Trigonometry of one fixed step: forcing phases at t_{n+1} and the rotation angles φ_i
/// obtained from φ_i(t_n) by the small increment ω_i dt + Δθ_i.
#[derive(Debug, Clone, Copy)]
struct StepTrig {
    mesh: Rotor,
    drive: Rotor,
    load: Rotor,
    /// sin/cos of φ1, φ2 at t_n.
    phi1: (f64, f64),
    phi2: (f64, f64),
    omega1_dt: f64,
    omega2_dt: f64,
    steps: u64,
}

impl StepTrig {
    fn new<M: GearDynamics + ?Sized>(model: &M, s: &State, dt: f64) -> StepTrig {
        let f = model.forcing();
        StepTrig {
            mesh: Rotor::new(f.omega_mesh, f.phie, s.t, dt),
            drive: Rotor::new(f.omega1, f.phid, s.t, dt),
            load: Rotor::new(f.omega2, f.phil, s.t, dt),
            phi1: (f.omega1 * s.t + f.phase1 + s.q[1]).sin_cos(),
            phi2: (f.omega2 * s.t + f.phase2 + s.q[3]).sin_cos(),
            omega1_dt: f.omega1 * dt,
            omega2_dt: f.omega2 * dt,
            steps: 0,
        }
    }
    /// Moves the forcing phases to t_new = t_n + dt.
    #[inline(always)]
    fn advance_forcing(&mut self, t_new: f64) {
        self.steps += 1;
        let resync = self.steps % RESYNC == 0;
        self.mesh.advance(t_new, resync);
        self.drive.advance(t_new, resync);
        self.load.advance(t_new, resync);
    }
    #[inline(always)]
    fn excitation<M: GearDynamics + ?Sized>(&self, model: &M) -> crate::model::Excitation {
        model
            .forcing()
            .from_trig(self.mesh.sin, self.mesh.cos, self.drive.sin, self.load.sin)
    }
    /// Angles at t_{n+1} for the trial positions q_new, given θ at t_n.
    #[inline(always)]
    fn angles(&self, theta1_old: f64, theta2_old: f64, q_new: &[f64; 4]) -> Angles {
        let (s1, c1) = small_sin_cos(self.omega1_dt + q_new[1] - theta1_old);
        let (s2, c2) = small_sin_cos(self.omega2_dt + q_new[3] - theta2_old);
        Angles {
            sin1: self.phi1.0 * c1 + self.phi1.1 * s1,
            cos1: self.phi1.1 * c1 - self.phi1.0 * s1,
            sin2: self.phi2.0 * c2 + self.phi2.1 * s2,
            cos2: self.phi2.1 * c2 - self.phi2.0 * s2,
        }
    }
    /// Accepts the angles of the new step (re-synchronised periodically).
    #[inline(always)]
    fn accept_angles<M: GearDynamics + ?Sized>(&mut self, model: &M, ang: &Angles, s: &State) {
        if self.steps % RESYNC == 0 {
            let a = Angles::at(s.t, &s.q, model.forcing());
            self.phi1 = (a.sin1, a.cos1);
            self.phi2 = (a.sin2, a.cos2);
        } else {
            self.phi1 = (ang.sin1, ang.cos1);
            self.phi2 = (ang.sin2, ang.cos2);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Newmark-β.

fn mat_inverse(a: &Mat4) -> Mat4 {
    // Gauss–Jordan with partial pivoting; the matrices here are I + small, always regular.
    let mut m = *a;
    let mut inv = [[0.0; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..4 {
        let pivot = (col..4)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap_or(col);
        m.swap(col, pivot);
        inv.swap(col, pivot);
        let d = m[col][col];
        for j in 0..4 {
            m[col][j] /= d;
            inv[col][j] /= d;
        }
        for i in 0..4 {
            if i != col {
                let f = m[i][col];
                for j in 0..4 {
                    m[i][j] -= f * m[col][j];
                    inv[i][j] -= f * inv[col][j];
                }
            }
        }
    }
    inv
}

#[inline(always)]
fn mat_vec(m: &Mat4, x: &[f64; 4]) -> [f64; 4] {
    let mut y = [0.0; 4];
    for i in 0..4 {
        y[i] = m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2] + m[i][3] * x[3];
    }
    y
}

/// Newmark-β average acceleration (γ = ½, β = ¼): unconditionally stable, second order.
#[derive(Debug, Clone)]
pub struct Newmark {
    pub dt: f64,
    /// Cap on Newton iterations per step.
    pub max_iterations: u32,
    /// Inverse Newton matrices [separated, in contact].
    newton_inverse: [Mat4; 2],
    /// Convergence threshold on the displacement correction β dt² |Δa| [m, or m/rb for θ].
    tol: [f64; 4],
    accel: [f64; 4],
    /// Acceleration of the step before (for the extrapolating predictor), if known.
    accel_prev: Option<[f64; 4]>,
    trig: Option<StepTrig>,
    initialised_at: Option<State>,
}

const BETA: f64 = 0.25;
const GAMMA: f64 = 0.5;

impl Newmark {
    pub fn new<M: GearDynamics + ?Sized>(model: &M, dt: f64, rb: [f64; 2]) -> Newmark {
        let mut newton_inverse = [[[0.0; 4]; 4]; 2];
        for (k, inv) in newton_inverse.iter_mut().enumerate() {
            let (dq, dv) = model.linear_jacobians(k == 1);
            let mut s = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    s[i][j] = if i == j { 1.0 } else { 0.0 }
                        - BETA * dt * dt * dq[i][j]
                        - GAMMA * dt * dv[i][j];
                }
            }
            *inv = mat_inverse(&s);
        }
        // 1e-17 m on displacements (θ via the base radius): far below any physical scale.
        let tol = [1e-17, 1e-17 / rb[0], 1e-17, 1e-17 / rb[1]];
        Newmark {
            dt,
            max_iterations: 30,
            newton_inverse,
            tol,
            accel: [0.0; 4],
            accel_prev: None,
            trig: None,
            initialised_at: None,
        }
    }

    /// Sets up the step from `s` (acceleration from the equations of motion).
    pub fn init<M: GearDynamics + ?Sized>(&mut self, model: &M, s: &State) -> Evaluation {
        let e = model.evaluate_at(s.t, &s.q, &s.v, None);
        self.accel = e.accel;
        self.accel_prev = None;
        self.trig = Some(StepTrig::new(model, s, self.dt));
        self.initialised_at = Some(*s);
        e
    }

    /// One step from `s` to t + dt. Re-initialises itself if `s` was changed from outside.
    #[inline]
    pub fn step<M: GearDynamics + ?Sized>(
        &mut self,
        model: &M,
        s: &mut State,
        stats: &mut RunStats,
    ) -> Evaluation {
        if self.initialised_at.as_ref() != Some(s) {
            self.init(model, s);
        }
        let mut trig = match self.trig {
            Some(t) => t,
            None => StepTrig::new(model, s, self.dt),
        };
        let dt = self.dt;
        let t_new = s.t + dt;
        trig.advance_forcing(t_new);
        let ex = trig.excitation(model);
        let a_old = self.accel;
        // Known parts of q_{n+1}, v_{n+1}.
        let mut q_base = [0.0; 4];
        let mut v_base = [0.0; 4];
        for i in 0..4 {
            q_base[i] = s.q[i] + dt * s.v[i] + dt * dt * (0.5 - BETA) * a_old[i];
            v_base[i] = s.v[i] + dt * (1.0 - GAMMA) * a_old[i];
        }
        // Predictor: linear extrapolation of the acceleration (error O(dt²·ä)), which leaves
        // one or two Newton corrections per step.
        let mut a = match self.accel_prev {
            Some(prev) => std::array::from_fn(|i| 2.0 * a_old[i] - prev[i]),
            None => a_old,
        };
        let mut q = [0.0; 4];
        let mut v = [0.0; 4];
        let mut eval;
        let mut iterations = 0u32;
        loop {
            for i in 0..4 {
                q[i] = q_base[i] + BETA * dt * dt * a[i];
                v[i] = v_base[i] + GAMMA * dt * a[i];
            }
            let ang = trig.angles(s.q[1], s.q[3], &q);
            eval = model.evaluate(&ex, &ang, &q, &v, None);
            iterations += 1;
            let r = [
                a[0] - eval.accel[0],
                a[1] - eval.accel[1],
                a[2] - eval.accel[2],
                a[3] - eval.accel[3],
            ];
            let inv = &self.newton_inverse[eval.contact.in_contact() as usize];
            let da = mat_vec(inv, &r);
            let mut converged = true;
            for i in 0..4 {
                a[i] -= da[i];
                converged &= (BETA * dt * dt * da[i]).abs() <= self.tol[i] + 1e-15 * q[i].abs();
            }
            if converged || iterations >= self.max_iterations {
                if !converged {
                    stats.newton_unconverged += 1;
                }
                // The last correction moved q by at most the tolerance (1e-17 m): keep the last
                // evaluation for δ and F_m instead of evaluating once more.
                for i in 0..4 {
                    q[i] = q_base[i] + BETA * dt * dt * a[i];
                    v[i] = v_base[i] + GAMMA * dt * a[i];
                }
                let ang = trig.angles(s.q[1], s.q[3], &q);
                s.t = t_new;
                s.q = q;
                s.v = v;
                trig.accept_angles(model, &ang, s);
                break;
            }
        }
        stats.evaluations += iterations as u64;
        stats.newton_iterations += iterations as u64;
        stats.steps += 1;
        // The accepted acceleration is the converged Newton iterate (consistent with Newmark's
        // update of q and v), not a fresh evaluation.
        self.accel_prev = Some(a_old);
        self.accel = a;
        self.trig = Some(trig);
        self.initialised_at = Some(*s);
        eval
    }
}

// ---------------------------------------------------------------------------------------------
// RK4.

/// Classic fourth-order Runge–Kutta with a fixed step.
#[derive(Debug, Clone)]
pub struct Rk4 {
    pub dt: f64,
}

impl Rk4 {
    pub fn step<M: GearDynamics + ?Sized>(
        &mut self,
        model: &M,
        s: &mut State,
        stats: &mut RunStats,
    ) -> Evaluation {
        let h = self.dt;
        let add = |x: &[f64; 4], k: &[f64; 4], f: f64| {
            [
                x[0] + f * k[0],
                x[1] + f * k[1],
                x[2] + f * k[2],
                x[3] + f * k[3],
            ]
        };
        let k1 = model.evaluate_at(s.t, &s.q, &s.v, None).accel;
        let k1q = s.v;
        let q2 = add(&s.q, &k1q, 0.5 * h);
        let v2 = add(&s.v, &k1, 0.5 * h);
        let k2 = model.evaluate_at(s.t + 0.5 * h, &q2, &v2, None).accel;
        let q3 = add(&s.q, &v2, 0.5 * h);
        let v3 = add(&s.v, &k2, 0.5 * h);
        let k3 = model.evaluate_at(s.t + 0.5 * h, &q3, &v3, None).accel;
        let q4 = add(&s.q, &v3, h);
        let v4 = add(&s.v, &k3, h);
        let k4 = model.evaluate_at(s.t + h, &q4, &v4, None).accel;
        for i in 0..4 {
            s.q[i] += h / 6.0 * (k1q[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
            s.v[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        s.t += h;
        stats.steps += 1;
        stats.evaluations += 5;
        model.evaluate_at(s.t, &s.q, &s.v, None)
    }
}

// ---------------------------------------------------------------------------------------------
// Dormand–Prince 5(4) with events.

type Vec8 = [f64; 8];

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

#[inline(always)]
fn combo(y: &Vec8, h: f64, terms: &[(f64, &Vec8)]) -> Vec8 {
    let mut out = *y;
    for (c, k) in terms {
        for i in 0..8 {
            out[i] += h * c * k[i];
        }
    }
    out
}

#[inline(always)]
fn split(y: &Vec8) -> ([f64; 4], [f64; 4]) {
    ([y[0], y[1], y[2], y[3]], [y[4], y[5], y[6], y[7]])
}

/// Dense-output polynomial of one accepted step (Hairer's CONTD5).
#[derive(Debug, Clone)]
struct Dense {
    t0: f64,
    h: f64,
    r: [Vec8; 5],
}

impl Dense {
    fn eval(&self, t: f64) -> Vec8 {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let mut y = [0.0; 8];
        for i in 0..8 {
            y[i] = self.r[0][i]
                + th * (self.r[1][i]
                    + th1 * (self.r[2][i] + th * (self.r[3][i] + th1 * self.r[4][i])));
        }
        y
    }
}

/// Adaptive Dormand–Prince 5(4) on one smooth branch of the backlash function at a time.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    pub rtol: f64,
    /// Absolute tolerance per state component (q then v).
    pub atol: Vec8,
    pub h_max: f64,
    h: f64,
    branch: Option<Contact>,
}

impl Dopri5 {
    /// `length_scale` [m] sets the absolute tolerances: rtol × L for y, rtol × L/rb for θ, and
    /// the same times the mesh-mode frequency `omega_scale` [rad/s] for velocities.
    pub fn new(rtol: f64, length_scale: f64, rb: [f64; 2], omega_scale: f64, h_max: f64) -> Dopri5 {
        let l = [
            length_scale,
            length_scale / rb[0],
            length_scale,
            length_scale / rb[1],
        ];
        let mut atol = [0.0; 8];
        for i in 0..4 {
            atol[i] = rtol * l[i];
            atol[i + 4] = rtol * l[i] * omega_scale;
        }
        Dopri5 {
            rtol,
            atol,
            h_max,
            h: 0.0,
            branch: None,
        }
    }

    fn rhs<M: GearDynamics + ?Sized>(model: &M, t: f64, y: &Vec8, branch: Contact) -> Vec8 {
        let (q, v) = split(y);
        let a = model.evaluate_at(t, &q, &v, Some(branch)).accel;
        [v[0], v[1], v[2], v[3], a[0], a[1], a[2], a[3]]
    }

    /// Whether δ crossed a boundary that ends `branch` between two instants (inside at the
    /// first, outside at the second). Starting a hair outside after an event is not a crossing.
    fn crossed(branch: Contact, delta_a: f64, delta_b: f64, b: f64) -> bool {
        if b == 0.0 {
            // One smooth branch f(δ) = δ: the linear limit has no events.
            return false;
        }
        match branch {
            Contact::Drive => delta_a >= b && delta_b < b,
            Contact::Back => delta_a <= -b && delta_b > -b,
            Contact::Separated => (delta_a <= b && delta_b > b) || (delta_a >= -b && delta_b < -b),
        }
    }

    /// Integrates from `s` to `t_end`, handing the dense output at every multiple of
    /// `sample_dt` (from `t_sample0`) to `observe`.
    pub fn integrate<M: GearDynamics + ?Sized>(
        &mut self,
        model: &M,
        s: &mut State,
        t_end: f64,
        sample_times: &mut dyn Iterator<Item = f64>,
        bound: f64,
        stats: &mut RunStats,
        observe: &mut dyn FnMut(&Sample),
    ) -> Result<(), Divergence> {
        let b = model.backlash();
        let mut y: Vec8 = [
            s.q[0], s.q[1], s.q[2], s.q[3], s.v[0], s.v[1], s.v[2], s.v[3],
        ];
        let mut t = s.t;
        let mut branch = self.branch.take().unwrap_or_else(|| {
            if b == 0.0 {
                Contact::Drive
            } else {
                Contact::of(model.delta_at(t, &s.q), b)
            }
        });
        let mut next_sample = sample_times.next();
        // A sample at the very start.
        while let Some(ts) = next_sample {
            if ts > t {
                break;
            }
            if ts == t {
                let (q, v) = split(&y);
                let e = model.evaluate_at(t, &q, &v, None);
                observe(&Sample::from_eval(t, q, v, &e));
            }
            next_sample = sample_times.next();
        }
        if self.h <= 0.0 {
            // Initial step from the fastest time scale.
            self.h = (1e-3 / self.atol[4] * self.atol[0])
                .min(self.h_max)
                .min((t_end - t).max(1e-12));
        }
        let mut k1 = Self::rhs(model, t, &y, branch);
        stats.evaluations += 1;
        let span = t_end - t;
        while t < t_end {
            let mut h = self.h.min(self.h_max).min(t_end - t);
            if t + h > t_end - 1e-12 * span {
                h = t_end - t;
            }
            if h < 1e-14 * t.abs().max(1e-6) {
                return Err(Divergence::StepUnderflow { t, h });
            }
            // One attempt, possibly shortened to land on an event.
            let mut landing_on_event = false;
            loop {
                let k2 = Self::rhs(model, t + C2 * h, &combo(&y, h, &[(A21, &k1)]), branch);
                let k3 = Self::rhs(
                    model,
                    t + C3 * h,
                    &combo(&y, h, &[(A31, &k1), (A32, &k2)]),
                    branch,
                );
                let k4 = Self::rhs(
                    model,
                    t + C4 * h,
                    &combo(&y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]),
                    branch,
                );
                let k5 = Self::rhs(
                    model,
                    t + C5 * h,
                    &combo(&y, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
                    branch,
                );
                let k6 = Self::rhs(
                    model,
                    t + h,
                    &combo(
                        &y,
                        h,
                        &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
                    ),
                    branch,
                );
                let y_new = combo(
                    &y,
                    h,
                    &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
                );
                let k7 = Self::rhs(model, t + h, &y_new, branch);
                stats.evaluations += 6;
                let mut err2 = 0.0;
                for i in 0..8 {
                    let e = h
                        * (E1 * k1[i]
                            + E3 * k3[i]
                            + E4 * k4[i]
                            + E5 * k5[i]
                            + E6 * k6[i]
                            + E7 * k7[i]);
                    let sc = self.atol[i] + self.rtol * y[i].abs().max(y_new[i].abs());
                    err2 += (e / sc) * (e / sc);
                }
                let err = (err2 / 8.0).sqrt();
                if !err.is_finite() {
                    return Err(Divergence::NonFinite { t });
                }
                if err > 1.0 {
                    stats.rejected += 1;
                    h *= (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
                    if h < 1e-14 * t.abs().max(1e-6) {
                        return Err(Divergence::StepUnderflow { t, h });
                    }
                    landing_on_event = false;
                    continue;
                }
                let ydiff: Vec8 = std::array::from_fn(|i| y_new[i] - y[i]);
                let bspl: Vec8 = std::array::from_fn(|i| h * k1[i] - ydiff[i]);
                let dense = Dense {
                    t0: t,
                    h,
                    r: [
                        y,
                        ydiff,
                        bspl,
                        std::array::from_fn(|i| ydiff[i] - h * k7[i] - bspl[i]),
                        std::array::from_fn(|i| {
                            h * (D1 * k1[i]
                                + D3 * k3[i]
                                + D4 * k4[i]
                                + D5 * k5[i]
                                + D6 * k6[i]
                                + D7 * k7[i])
                        }),
                    ],
                };
                // Event search: the first sub-interval (of 4) where δ leaves the branch.
                let delta_of = |tt: f64, yy: &Vec8| {
                    let (q, _) = split(yy);
                    model.delta_at(tt, &q)
                };
                let mut event: Option<(f64, f64, f64)> = None;
                if !landing_on_event {
                    let mut ta = t;
                    let mut da = delta_of(t, &y);
                    for j in 1..=4 {
                        let tb = if j == 4 {
                            t + h
                        } else {
                            t + h * j as f64 / 4.0
                        };
                        let yb = if j == 4 { y_new } else { dense.eval(tb) };
                        let db = delta_of(tb, &yb);
                        if Self::crossed(branch, da, db, b) {
                            event = Some((ta, tb, da));
                            break;
                        }
                        ta = tb;
                        da = db;
                    }
                }
                if let Some((mut lo, mut hi, d_lo)) = event {
                    // Bisection on the dense output: inside at lo, crossed at hi.
                    for _ in 0..200 {
                        if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(1e-300) {
                            break;
                        }
                        let mid = 0.5 * (lo + hi);
                        if Self::crossed(branch, d_lo, delta_of(mid, &dense.eval(mid)), b) {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    // Retake the step so that it ends on the boundary (just past it).
                    let new_h = hi - t;
                    if new_h > 0.0 && new_h < h {
                        h = new_h;
                        landing_on_event = true;
                        continue;
                    }
                    landing_on_event = true;
                }
                // Accept.
                let t_new = t + h;
                while let Some(ts) = next_sample {
                    if ts > t_new {
                        break;
                    }
                    let yy = if ts == t_new { y_new } else { dense.eval(ts) };
                    let (q, v) = split(&yy);
                    let e = model.evaluate_at(ts, &q, &v, None);
                    let smp = Sample::from_eval(ts, q, v, &e);
                    check(ts, &smp, bound)?;
                    observe(&smp);
                    next_sample = sample_times.next();
                }
                t = t_new;
                y = y_new;
                stats.steps += 1;
                let (q, v) = split(&y);
                let now = model.evaluate_at(t, &q, &v, None);
                check(t, &Sample::from_eval(t, q, v, &now), bound)?;
                if landing_on_event {
                    stats.events += 1;
                    branch = Self::branch_after(branch, now.delta, now.delta_dot, b);
                    k1 = Self::rhs(model, t, &y, branch);
                    stats.evaluations += 1;
                    // Keep the step size of before the event (not the shortened landing step).
                    self.h = self.h.max(h);
                } else {
                    k1 = k7;
                    let fac = if err == 0.0 {
                        5.0
                    } else {
                        (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                    };
                    self.h = h * fac;
                }
                break;
            }
        }
        s.t = t;
        let (q, v) = split(&y);
        s.q = q;
        s.v = v;
        self.branch = Some(branch);
        Ok(())
    }

    /// The branch entered at a boundary crossing.
    fn branch_after(branch: Contact, delta: f64, delta_dot: f64, b: f64) -> Contact {
        match branch {
            Contact::Drive | Contact::Back => Contact::Separated,
            Contact::Separated => {
                if delta > 0.0 || (delta == 0.0 && delta_dot > 0.0) {
                    if b == 0.0 && delta_dot < 0.0 {
                        Contact::Back
                    } else {
                        Contact::Drive
                    }
                } else {
                    Contact::Back
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// One interface for all three methods.

/// Settings of one integration.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct IntegratorSettings {
    pub method: Method,
    /// Fixed step [s] (Newmark, RK4).
    pub dt: f64,
    /// Relative tolerance (adaptive).
    pub rtol: f64,
}

/// Integrates `model` from `state` to `t_end`. Fixed-step methods hand every
/// `sample_every`-th step to `observe`; the adaptive method samples its dense output on the grid
/// t = state.t + k · dt · sample_every. Returns the counters, or how the run diverged.
pub fn integrate<M: GearDynamics + ?Sized>(
    model: &M,
    settings: &IntegratorSettings,
    params: &crate::params::Params,
    state: &mut State,
    t_end: f64,
    sample_every: u64,
    observe: &mut dyn FnMut(&Sample),
) -> Result<RunStats, Divergence> {
    let mut stats = RunStats::default();
    let bound = divergence_bound(params);
    let sample_every = sample_every.max(1);
    let dt = settings.dt;
    let n_steps = ((t_end - state.t) / dt).round().max(0.0) as u64;
    let t0 = state.t;
    match settings.method {
        Method::Newmark | Method::Rk4 => {
            let first = model.evaluate_at(state.t, &state.q, &state.v, None);
            observe(&Sample::from_eval(state.t, state.q, state.v, &first));
            let mut newmark = Newmark::new(model, dt, [params.gear.rb1, params.gear.rb2]);
            let mut rk4 = Rk4 { dt };
            for k in 1..=n_steps {
                let e = match settings.method {
                    Method::Newmark => newmark.step(model, state, &mut stats),
                    _ => rk4.step(model, state, &mut stats),
                };
                // Exact time grid (no accumulated round-off in t).
                state.t = t0 + k as f64 * dt;
                if settings.method == Method::Newmark {
                    newmark.initialised_at = Some(*state);
                }
                let smp = Sample::from_eval(state.t, state.q, state.v, &e);
                check(state.t, &smp, bound)?;
                if k % sample_every == 0 {
                    observe(&smp);
                }
            }
        }
        Method::Adaptive => {
            let rb = [params.gear.rb1, params.gear.rb2];
            let length = length_scale(params);
            let omega_scale = mesh_mode_estimate(params);
            let mut solver = Dopri5::new(
                settings.rtol,
                length,
                rb,
                omega_scale,
                dt * sample_every as f64,
            );
            let ds = dt * sample_every as f64;
            let mut times = (0..=n_steps / sample_every).map(move |k| t0 + k as f64 * ds);
            let t_final = t0 + n_steps as f64 * dt;
            solver.integrate(
                model, state, t_final, &mut times, bound, &mut stats, observe,
            )?;
        }
    }
    Ok(stats)
}

/// Length scale of the mesh deflection [m]: backlash + error amplitude + static deflection.
pub fn length_scale(p: &crate::params::Params) -> f64 {
    let static_deflection = (p.load.tdm / p.gear.rb1).abs() / p.mesh.km;
    (p.mesh.b + p.mesh.er + p.mesh.e0.abs() + static_deflection).max(1e-9)
}

/// Mesh-mode frequency estimate √(k_m / m_e) [rad/s] with the torsional equivalent mass.
pub fn mesh_mode_estimate(p: &crate::params::Params) -> f64 {
    let g = &p.gear;
    let inv_me = g.rb1 * g.rb1 / g.j1 + g.rb2 * g.rb2 / g.j2 + 1.0 / g.m1 + 1.0 / g.m2;
    (p.mesh.km * inv_me).sqrt()
}
