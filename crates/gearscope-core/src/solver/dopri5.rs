//! Dormand–Prince 5(4) with dense output and event location at δ = ±b: one smooth branch of
//! the backlash function at a time, a step landed exactly on each crossing, a restart on the
//! new branch.

use super::*;

type Vec8 = [f64; 8];

// The Dormand–Prince tableau. Stages 2–6: node c and row a (stage 6 sits at t + h).
const STAGES: [(f64, &[f64]); 5] = [
    (1.0 / 5.0, &[1.0 / 5.0]),
    (3.0 / 10.0, &[3.0 / 40.0, 9.0 / 40.0]),
    (4.0 / 5.0, &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0]),
    (
        8.0 / 9.0,
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
    ),
    (
        1.0,
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
    ),
];
// Weights of k1, k3, k4, k5, k6 (and k7 in the last two; k2's are all zero): the 5th-order
// solution (also stage 7, FSAL), the error estimate (5th − 4th order) and the dense output.
const SOLUTION: [f64; 5] = [
    35.0 / 384.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
const ERROR: [f64; 6] = [
    71.0 / 57600.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
const DENSE: [f64; 6] = [
    -12715105075.0 / 11282082432.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Σ w_j k_j[i] over k1, k3, …, k7, left to right.
#[inline(always)]
fn weighted(w: &[f64; 6], k: &[Vec8; 7], i: usize) -> f64 {
    w[0] * k[0][i]
        + w[1] * k[2][i]
        + w[2] * k[3][i]
        + w[3] * k[4][i]
        + w[4] * k[5][i]
        + w[5] * k[6][i]
}

/// y + h Σ c_j k_j, term by term in order.
#[inline(always)]
fn combo<'a>(y: &Vec8, h: f64, terms: impl IntoIterator<Item = (f64, &'a Vec8)>) -> Vec8 {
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
        if t >= t_end {
            // Nothing to integrate (an empty chunk): keep the branch and the step size.
            self.branch = Some(branch);
            return Ok(());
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
            let h_proposed = self.h.min(self.h_max);
            let mut h = h_proposed.min(t_end - t);
            // A leftover too small to be a step of its own joins this one. Relative to t as
            // well as to the span: a short chunk late in a long run (the live simulation)
            // would otherwise leave a sliver below the underflow limit.
            let sliver = (1e-12 * span).max(4e-14 * t.abs());
            if t + h > t_end - sliver {
                h = t_end - t;
            }
            // The last piece up to t_end may be short (after an event just before it).
            if h < 1e-14 * t.abs().max(1e-6) && h != t_end - t {
                return Err(Divergence::StepUnderflow { t, h });
            }
            // Shortened to end on t_end: the step-size proposal for a later call (the live
            // simulation integrates in chunks) must not shrink with it.
            let trimmed_to_end = h < h_proposed;
            let mut rejected_here = false;
            // One attempt, possibly shortened to land on an event.
            let mut landing_on_event = false;
            loop {
                let mut k = [k1; 7];
                for (j, (c, a)) in STAGES.iter().enumerate() {
                    let y_j = combo(&y, h, a.iter().copied().zip(&k));
                    k[j + 1] = Self::rhs(model, t + c * h, &y_j, branch);
                }
                let y_new = combo(
                    &y,
                    h,
                    SOLUTION
                        .into_iter()
                        .zip([&k[0], &k[2], &k[3], &k[4], &k[5]]),
                );
                k[6] = Self::rhs(model, t + h, &y_new, branch);
                stats.evaluations += 6;
                let mut err2 = 0.0;
                for i in 0..8 {
                    let e = h * weighted(&ERROR, &k, i);
                    let sc = self.atol[i] + self.rtol * y[i].abs().max(y_new[i].abs());
                    err2 += (e / sc) * (e / sc);
                }
                let err = (err2 / 8.0).sqrt();
                if !err.is_finite() {
                    return Err(Divergence::NonFinite { t });
                }
                if err > 1.0 {
                    stats.rejected += 1;
                    rejected_here = true;
                    h *= (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
                    if h < 1e-14 * t.abs().max(1e-6) {
                        return Err(Divergence::StepUnderflow { t, h });
                    }
                    landing_on_event = false;
                    continue;
                }
                let ydiff: Vec8 = std::array::from_fn(|i| y_new[i] - y[i]);
                let bspl: Vec8 = std::array::from_fn(|i| h * k[0][i] - ydiff[i]);
                let dense = Dense {
                    t0: t,
                    h,
                    r: [
                        y,
                        ydiff,
                        bspl,
                        std::array::from_fn(|i| ydiff[i] - h * k[6][i] - bspl[i]),
                        std::array::from_fn(|i| h * weighted(&DENSE, &k, i)),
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
                    k1 = k[6];
                    let fac = if err == 0.0 {
                        5.0
                    } else {
                        (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                    };
                    self.h = if trimmed_to_end && !rejected_here {
                        (h * fac).max(h_proposed)
                    } else {
                        h * fac
                    };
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
