//! The gear model under Newmark-β: the tangent map of the Newmark step, and the
//! two-trajectory estimate.

use super::*;
use crate::linear::Lu4;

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

/// The scale of each coordinate and velocity of the scaled tangent coordinates (see the
/// module's design), and which coordinates move (the 2-DOF model's lateral ones are frozen).
pub fn tangent_coordinates<M: GearDynamics + ?Sized>(model: &M) -> ([f64; 4], [f64; 4], [bool; 4]) {
    let ModelScales {
        length_m,
        rb_m,
        mesh_mode_rad_s,
        ..
    } = *model.scales();
    let q_scale = [length_m, length_m / rb_m[0], length_m, length_m / rb_m[1]];
    let v_scale = q_scale.map(|s| s * mesh_mode_rad_s);
    let live = model.live_coordinates();
    (q_scale, v_scale, live)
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
    /// The last step's sample (δ, δ', F_m with the state).
    sample: Option<crate::solver::Sample>,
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
                super::case::DISCONTINUOUS_FIELD.into(),
            ));
        }
        let (q_scale, v_scale, live) = tangent_coordinates(&model);
        let divergence_bound_m = model.scales().divergence_bound_m;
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
            sample: None,
        })
    }

    pub fn state(&self) -> State {
        self.state
    }

    /// The last step's sample (None before the first step).
    pub fn sample(&self) -> Option<crate::solver::Sample> {
        self.sample
    }

    /// Indices into (q, q̇) of the tangent space's coordinates, in order.
    pub fn coordinates(&self) -> &[usize] {
        &self.index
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
        self.sample = Some(smp);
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
        // One elimination for every tangent.
        let lu = Lu4::new(m);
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
            let da1 = lu.solve(std::array::from_fn(|i| r1[i] + r2[i]));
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
    let (q_scale, v_scale, live) = tangent_coordinates(&model);
    let divergence_bound_m = model.scales().divergence_bound_m;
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
