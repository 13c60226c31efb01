//! Newmark-β average acceleration (γ = ½, β = ¼) for L independent cases advanced in lockstep.
//!
//! One code path serves a single run (L = 1) and sweep batches (L = 8): every operation is a loop
//! over lanes with no data-dependent branch, so the compiler vectorises it, and lane l of a batch
//! computes bit for bit what a single run of that case computes (IEEE arithmetic, no contraction;
//! converged lanes are masked, not iterated further).
//!
//! The implicit equation for a_{n+1} is solved by a simplified Newton iteration: its matrix
//! I − β dt² ∂q̈/∂q − γ dt ∂q̈/∂q̇ is that of the ρ = 0 model, frozen per contact state (in contact
//! or apart) and inverted once. The trigonometry of φ_i = ω_i t + θ_i is advanced by small-angle
//! rotations and re-synchronised with the library every [`RESYNC`] steps.

use crate::model::Mat4;

/// Steps between exact re-synchronisations of the rotated sines and cosines.
pub const RESYNC: u64 = 256;
const BETA: f64 = 0.25;
const GAMMA: f64 = 0.5;
/// Cap on Newton iterations per step.
pub const MAX_ITERATIONS: u32 = 30;
/// Newton stops when the displacement correction β dt² |Δa| is below this [m] (θ via rb).
pub const TOL: f64 = 1e-15;

macro_rules! lanes_struct {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $f:ident),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy)]
        pub struct $name<const L: usize> {
            $($(#[$fmeta])* pub $f: [f64; L],)*
        }
        impl<const L: usize> $name<L> {
            /// Lane l of the result is lane 0 of `src[l]`.
            pub fn gather(src: &[$name<1>]) -> Self {
                assert_eq!(src.len(), L, "one source per lane");
                $name { $($f: std::array::from_fn(|l| src[l].$f[0]),)* }
            }
            /// Lane l of `self` as a one-lane value.
            pub fn lane(&self, l: usize) -> $name<1> {
                $name { $($f: [self.$f[l]],)* }
            }
        }
    };
}

lanes_struct!(
    /// Constants of the equations of motion, one case per lane (struct of arrays).
    ModelLanes {
        inv_m1, inv_m2, inv_j1, inv_j2, m1, m2, rb1, rb2, rho1, rho2,
        km, cm,
        /// Mesh damping inside the backlash gap: c_m or 0.
        cm_gap,
        b, ks1, ks2, kt1, kt2, cs1, cs2, ct1, ct2, g,
        /// 1 with gravity acting at the mass centre, else 0.
        gravity_at_g,
        /// 1 for the 4-DOF model, 0 for the torsional model (lateral coordinates frozen at 0).
        lateral,
        e0, er, omega_mesh, phie, tdm, tdr, omega1, phid, tlm, tlr, omega2, phil, phase1, phase2,
    }
);

/// State of L cases.
#[derive(Debug, Clone, Copy)]
pub struct StateLanes<const L: usize> {
    pub t: [f64; L],
    pub q: [[f64; L]; 4],
    pub v: [[f64; L]; 4],
}

/// What one step reports per lane.
#[derive(Debug, Clone, Copy)]
pub struct StepReport<const L: usize> {
    pub delta: [f64; L],
    pub delta_dot: [f64; L],
    pub mesh_force: [f64; L],
    /// Newton iterations this step took in each lane, and whether it hit the cap.
    pub iterations: [u32; L],
    pub unconverged: [bool; L],
}

/// sin and cos of a small angle |x| ≤ 0.1 by Taylor series (truncation < 3e-19).
#[inline(always)]
fn small_sin_cos_poly(x: f64) -> (f64, f64) {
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

/// sin/cos of L angles: the polynomial for |x| ≤ 0.1 (the common case), the library for larger
/// (or non-finite) ones, decided lane by lane so a lane's result never depends on its neighbours.
#[inline(always)]
fn sin_cos_lanes<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
    let mut s = [0.0; L];
    let mut c = [0.0; L];
    let mut all_small = true;
    for l in 0..L {
        (s[l], c[l]) = small_sin_cos_poly(x[l]);
        all_small &= x[l].abs() <= 0.1;
    }
    if !all_small {
        for l in 0..L {
            if !(x[l].abs() <= 0.1) {
                (s[l], c[l]) = x[l].sin_cos();
            }
        }
    }
    (s, c)
}

/// A phase ω t + φ0 whose sine and cosine advance by an exact rotation each step.
#[derive(Debug, Clone, Copy)]
struct RotorLanes<const L: usize> {
    sin: [f64; L],
    cos: [f64; L],
    rot_sin: [f64; L],
    rot_cos: [f64; L],
}

impl<const L: usize> RotorLanes<L> {
    fn new(omega: &[f64; L], phase: &[f64; L], t: &[f64; L], dt: &[f64; L]) -> Self {
        let mut r = RotorLanes {
            sin: [0.0; L],
            cos: [0.0; L],
            rot_sin: [0.0; L],
            rot_cos: [0.0; L],
        };
        for l in 0..L {
            (r.sin[l], r.cos[l]) = (omega[l] * t[l] + phase[l]).sin_cos();
            (r.rot_sin[l], r.rot_cos[l]) = (omega[l] * dt[l]).sin_cos();
        }
        r
    }
    #[inline(always)]
    fn advance(&mut self, omega: &[f64; L], phase: &[f64; L], t_new: &[f64; L], resync: bool) {
        if resync {
            for l in 0..L {
                (self.sin[l], self.cos[l]) = (omega[l] * t_new[l] + phase[l]).sin_cos();
            }
        } else {
            for l in 0..L {
                let s = self.sin[l] * self.rot_cos[l] + self.cos[l] * self.rot_sin[l];
                let c = self.cos[l] * self.rot_cos[l] - self.sin[l] * self.rot_sin[l];
                self.sin[l] = s;
                self.cos[l] = c;
            }
        }
    }
}

/// Newton matrices [apart, in contact] of one case (ρ = 0 Jacobians), inverted.
fn newton_inverses(k: &ModelLanes<1>, dt: f64) -> [Mat4; 2] {
    let lat = k.lateral[0];
    let w = [lat, k.rb1[0], -lat, -k.rb2[0]];
    let minv = [
        lat * k.inv_m1[0],
        k.inv_j1[0],
        lat * k.inv_m2[0],
        k.inv_j2[0],
    ];
    let kd = [k.ks1[0], k.kt1[0], k.ks2[0], k.kt2[0]];
    let cd = [k.cs1[0], k.ct1[0], k.cs2[0], k.ct2[0]];
    let mut out = [[[0.0; 4]; 4]; 2];
    for (c, inv) in out.iter_mut().enumerate() {
        let (k_mesh, c_mesh) = if c == 1 {
            (k.km[0], k.cm[0])
        } else {
            (0.0, k.cm_gap[0])
        };
        let mut s = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                let d = if i == j { 1.0 } else { 0.0 };
                let dq = -minv[i] * (kd[i] * d + k_mesh * w[i] * w[j]);
                let dv = -minv[i] * (cd[i] * d + c_mesh * w[i] * w[j]);
                s[i][j] = d - BETA * dt * dt * dq - GAMMA * dt * dv;
            }
        }
        *inv = mat_inverse(&s);
    }
    out
}

fn mat_inverse(a: &Mat4) -> Mat4 {
    // Gauss–Jordan with partial pivoting; these matrices are I + small, always regular.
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

/// Accelerations, δ, δ' and F_m of L cases (the equations of `docs/MODEL.md` §2, with the
/// backlash branch taken from δ: f(δ) = max(δ − b, 0) + min(δ + b, 0)).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn evaluate<const L: usize>(
    k: &ModelLanes<L>,
    e: &[f64; L],
    e_dot: &[f64; L],
    torque_drive: &[f64; L],
    torque_load: &[f64; L],
    sin1: &[f64; L],
    cos1: &[f64; L],
    sin2: &[f64; L],
    cos2: &[f64; L],
    q: &[[f64; L]; 4],
    v: &[[f64; L]; 4],
    accel: &mut [[f64; L]; 4],
    out_delta: &mut [f64; L],
    out_delta_dot: &mut [f64; L],
    out_fm: &mut [f64; L],
    in_contact: &mut [f64; L],
) {
    for l in 0..L {
        let phi_dot1 = k.omega1[l] + v[1][l];
        let phi_dot2 = k.omega2[l] + v[3][l];
        let delta = (q[0][l] + k.rb1[l] * q[1][l] - k.rho1[l] * sin1[l])
            - (q[2][l] + k.rb2[l] * q[3][l] - k.rho2[l] * sin2[l])
            - e[l];
        let delta_dot = (v[0][l] + k.rb1[l] * v[1][l] - k.rho1[l] * phi_dot1 * cos1[l])
            - (v[2][l] + k.rb2[l] * v[3][l] - k.rho2[l] * phi_dot2 * cos2[l])
            - e_dot[l];
        let b = k.b[l];
        let contact = delta > b || delta < -b;
        let f = (delta - b).max(0.0) + (delta + b).min(0.0);
        let c = if contact { k.cm[l] } else { k.cm_gap[l] };
        let fm = c * delta_dot + k.km[l] * f;
        let p1 = -k.cs1[l] * v[0][l] - k.ks1[l] * q[0][l] - fm - k.m1[l] * k.g[l];
        let p2 = -k.cs2[l] * v[2][l] - k.ks2[l] * q[2][l] + fm - k.m2[l] * k.g[l];
        let rc1 = k.rho1[l] * cos1[l];
        let rc2 = k.rho2[l] * cos2[l];
        let grav_t1 = k.gravity_at_g[l] * k.m1[l] * k.g[l] * rc1;
        let grav_t2 = k.gravity_at_g[l] * k.m2[l] * k.g[l] * rc2;
        let th1 =
            (torque_drive[l] - k.ct1[l] * v[1][l] - k.kt1[l] * q[1][l] - (k.rb1[l] - rc1) * fm
                + grav_t1
                + rc1 * p1)
                * k.inv_j1[l];
        let th2 = (-torque_load[l] - k.ct2[l] * v[3][l] - k.kt2[l] * q[3][l]
            + (k.rb2[l] - rc2) * fm
            + grav_t2
            + rc2 * p2)
            * k.inv_j2[l];
        let y1 = p1 * k.inv_m1[l] + rc1 * th1 - k.rho1[l] * sin1[l] * phi_dot1 * phi_dot1;
        let y2 = p2 * k.inv_m2[l] + rc2 * th2 - k.rho2[l] * sin2[l] * phi_dot2 * phi_dot2;
        accel[0][l] = k.lateral[l] * y1;
        accel[1][l] = th1;
        accel[2][l] = k.lateral[l] * y2;
        accel[3][l] = th2;
        out_delta[l] = delta;
        out_delta_dot[l] = delta_dot;
        out_fm[l] = fm;
        in_contact[l] = if contact { 1.0 } else { 0.0 };
    }
}

/// Accelerations and mesh quantities at `state`, with library trigonometry.
#[derive(Debug, Clone, Copy)]
pub struct ExactEvaluation<const L: usize> {
    pub accel: [[f64; L]; 4],
    pub delta: [f64; L],
    pub delta_dot: [f64; L],
    pub mesh_force: [f64; L],
    angles: ([f64; L], [f64; L], [f64; L], [f64; L]),
}

pub fn evaluate_exact<const L: usize>(
    k: &ModelLanes<L>,
    state: &StateLanes<L>,
) -> ExactEvaluation<L> {
    let mut e = [0.0; L];
    let mut e_dot = [0.0; L];
    let mut td = [0.0; L];
    let mut tl = [0.0; L];
    let mut s1 = [0.0; L];
    let mut c1 = [0.0; L];
    let mut s2 = [0.0; L];
    let mut c2 = [0.0; L];
    for l in 0..L {
        let t = state.t[l];
        let (se, ce) = (k.omega_mesh[l] * t + k.phie[l]).sin_cos();
        e[l] = k.e0[l] + k.er[l] * se;
        e_dot[l] = k.er[l] * k.omega_mesh[l] * ce;
        td[l] = k.tdm[l] + k.tdr[l] * (k.omega1[l] * t + k.phid[l]).sin();
        tl[l] = k.tlm[l] + k.tlr[l] * (k.omega2[l] * t + k.phil[l]).sin();
        (s1[l], c1[l]) = (k.omega1[l] * t + k.phase1[l] + state.q[1][l]).sin_cos();
        (s2[l], c2[l]) = (k.omega2[l] * t + k.phase2[l] + state.q[3][l]).sin_cos();
    }
    let mut accel = [[0.0; L]; 4];
    let (mut d, mut dd, mut fm, mut ic) = ([0.0; L], [0.0; L], [0.0; L], [0.0f64; L]);
    evaluate(
        k, &e, &e_dot, &td, &tl, &s1, &c1, &s2, &c2, &state.q, &state.v, &mut accel, &mut d,
        &mut dd, &mut fm, &mut ic,
    );
    ExactEvaluation {
        accel,
        delta: d,
        delta_dot: dd,
        mesh_force: fm,
        angles: (s1, c1, s2, c2),
    }
}

/// Solver state of L lockstep Newmark runs: reusable, separate from the model.
#[derive(Debug, Clone)]
pub struct NewmarkLanes<const L: usize> {
    pub dt: [f64; L],
    /// Inverse Newton matrices, [apart, in contact][row][col][lane].
    inverse: [[[[f64; L]; 4]; 4]; 2],
    tol: [[f64; L]; 4],
    accel: [[f64; L]; 4],
    accel_prev: [[f64; L]; 4],
    mesh: RotorLanes<L>,
    drive: RotorLanes<L>,
    load: RotorLanes<L>,
    /// sin/cos of φ1, φ2 at the current step.
    phi1: ([f64; L], [f64; L]),
    phi2: ([f64; L], [f64; L]),
    steps: u64,
}

impl<const L: usize> NewmarkLanes<L> {
    /// Sets up the runs of `models` from `state` with steps `dt`.
    pub fn new(models: &ModelLanes<L>, dt: [f64; L], state: &StateLanes<L>) -> Self {
        let mut inverse = [[[[0.0; L]; 4]; 4]; 2];
        let mut tol = [[0.0; L]; 4];
        for l in 0..L {
            let inv = newton_inverses(&models.lane(l), dt[l]);
            for c in 0..2 {
                for i in 0..4 {
                    for j in 0..4 {
                        inverse[c][i][j][l] = inv[c][i][j];
                    }
                }
            }
            // 1e-17 m on displacements (θ via the base radius): far below any physical scale.
            tol[0][l] = TOL;
            tol[1][l] = TOL / models.rb1[l];
            tol[2][l] = TOL;
            tol[3][l] = TOL / models.rb2[l];
        }
        let mut s = NewmarkLanes {
            dt,
            inverse,
            tol,
            accel: [[0.0; L]; 4],
            accel_prev: [[0.0; L]; 4],
            mesh: RotorLanes::new(&models.omega_mesh, &models.phie, &state.t, &dt),
            drive: RotorLanes::new(&models.omega1, &models.phid, &state.t, &dt),
            load: RotorLanes::new(&models.omega2, &models.phil, &state.t, &dt),
            phi1: ([0.0; L], [0.0; L]),
            phi2: ([0.0; L], [0.0; L]),
            steps: 0,
        };
        s.restart(models, state, &[true; L]);
        s
    }

    /// Re-initialises the lanes in `which` from `state` (acceleration from the equations of
    /// motion, exact trigonometry, no predictor history).
    pub fn restart(&mut self, k: &ModelLanes<L>, state: &StateLanes<L>, which: &[bool; L]) {
        let exact = evaluate_exact(k, state);
        let a = exact.accel;
        let (s1, c1, s2, c2) = exact.angles;
        let fresh = RotorLanes::new(&k.omega_mesh, &k.phie, &state.t, &self.dt);
        let fresh_d = RotorLanes::new(&k.omega1, &k.phid, &state.t, &self.dt);
        let fresh_l = RotorLanes::new(&k.omega2, &k.phil, &state.t, &self.dt);
        for l in 0..L {
            if which[l] {
                for i in 0..4 {
                    // accel_prev = accel makes the extrapolating predictor plain (2a − a = a exactly).
                    self.accel[i][l] = a[i][l];
                    self.accel_prev[i][l] = a[i][l];
                }
                self.phi1.0[l] = s1[l];
                self.phi1.1[l] = c1[l];
                self.phi2.0[l] = s2[l];
                self.phi2.1[l] = c2[l];
                for (dst, src) in [
                    (&mut self.mesh, &fresh),
                    (&mut self.drive, &fresh_d),
                    (&mut self.load, &fresh_l),
                ] {
                    dst.sin[l] = src.sin[l];
                    dst.cos[l] = src.cos[l];
                }
            }
        }
    }

    /// Advances every lane by its dt.
    #[inline(always)]
    pub fn step(&mut self, k: &ModelLanes<L>, s: &mut StateLanes<L>) -> StepReport<L> {
        self.steps += 1;
        let resync = self.steps % RESYNC == 0;
        let mut t_new = [0.0; L];
        for l in 0..L {
            t_new[l] = s.t[l] + self.dt[l];
        }
        self.mesh.advance(&k.omega_mesh, &k.phie, &t_new, resync);
        self.drive.advance(&k.omega1, &k.phid, &t_new, resync);
        self.load.advance(&k.omega2, &k.phil, &t_new, resync);
        let mut e = [0.0; L];
        let mut e_dot = [0.0; L];
        let mut td = [0.0; L];
        let mut tl = [0.0; L];
        for l in 0..L {
            e[l] = k.e0[l] + k.er[l] * self.mesh.sin[l];
            e_dot[l] = k.er[l] * k.omega_mesh[l] * self.mesh.cos[l];
            td[l] = k.tdm[l] + k.tdr[l] * self.drive.sin[l];
            tl[l] = k.tlm[l] + k.tlr[l] * self.load.sin[l];
        }
        let dt = self.dt;
        let mut q_base = [[0.0; L]; 4];
        let mut v_base = [[0.0; L]; 4];
        let mut a = [[0.0; L]; 4];
        for i in 0..4 {
            for l in 0..L {
                q_base[i][l] =
                    s.q[i][l] + dt[l] * s.v[i][l] + dt[l] * dt[l] * (0.5 - BETA) * self.accel[i][l];
                v_base[i][l] = s.v[i][l] + dt[l] * (1.0 - GAMMA) * self.accel[i][l];
                // Predictor: linear extrapolation of the acceleration (error O(dt²·ä)).
                a[i][l] = 2.0 * self.accel[i][l] - self.accel_prev[i][l];
            }
        }
        let mut q = [[0.0; L]; 4];
        let mut v = [[0.0; L]; 4];
        let mut ev = [[0.0; L]; 4];
        let (mut d, mut dd, mut fm, mut ic) = ([0.0; L], [0.0; L], [0.0; L], [0.0f64; L]);
        let mut report = StepReport {
            delta: [0.0; L],
            delta_dot: [0.0; L],
            mesh_force: [0.0; L],
            iterations: [0; L],
            unconverged: [false; L],
        };
        // Masks are f64 (1 or 0) rather than bool so that every loop below vectorises.
        let mut active = [1.0f64; L];
        let mut iters = [0.0f64; L];
        let mut x1 = [0.0; L];
        let mut x2 = [0.0; L];
        let mut r = [[0.0; L]; 4];
        let mut da = [[0.0; L]; 4];
        let mut iterations = 0u32;
        loop {
            for i in 0..4 {
                for l in 0..L {
                    q[i][l] = q_base[i][l] + BETA * dt[l] * dt[l] * a[i][l];
                    v[i][l] = v_base[i][l] + GAMMA * dt[l] * a[i][l];
                }
            }
            let (s1, c1, s2, c2) = self.angles(k, &s.q, &q, &mut x1, &mut x2);
            evaluate(
                k, &e, &e_dot, &td, &tl, &s1, &c1, &s2, &c2, &q, &v, &mut ev, &mut d, &mut dd,
                &mut fm, &mut ic,
            );
            iterations += 1;
            for i in 0..4 {
                for l in 0..L {
                    r[i][l] = a[i][l] - ev[i][l];
                }
            }
            for i in 0..4 {
                let (m0, m1) = (&self.inverse[0][i], &self.inverse[1][i]);
                for l in 0..L {
                    // Both products, then a select on the contact state: no branch per lane.
                    let d0 = m0[0][l] * r[0][l]
                        + m0[1][l] * r[1][l]
                        + m0[2][l] * r[2][l]
                        + m0[3][l] * r[3][l];
                    let d1 = m1[0][l] * r[0][l]
                        + m1[1][l] * r[1][l]
                        + m1[2][l] * r[2][l]
                        + m1[3][l] * r[3][l];
                    da[i][l] = if ic[l] != 0.0 { d1 } else { d0 };
                }
            }
            let mut n_active = 0.0;
            for l in 0..L {
                let mut converged = true;
                for i in 0..4 {
                    converged &= (BETA * dt[l] * dt[l] * da[i][l]).abs()
                        <= self.tol[i][l] + 1e-15 * q[i][l].abs();
                }
                let act = active[l] != 0.0;
                for i in 0..4 {
                    a[i][l] = if act { a[i][l] - da[i][l] } else { a[i][l] };
                }
                report.delta[l] = if act { d[l] } else { report.delta[l] };
                report.delta_dot[l] = if act { dd[l] } else { report.delta_dot[l] };
                report.mesh_force[l] = if act { fm[l] } else { report.mesh_force[l] };
                iters[l] += active[l];
                active[l] = if act && !converged { 1.0 } else { 0.0 };
                n_active += active[l];
            }
            if n_active == 0.0 || iterations >= MAX_ITERATIONS {
                for l in 0..L {
                    report.unconverged[l] = active[l] != 0.0;
                    report.iterations[l] = iters[l] as u32;
                }
                break;
            }
        }
        // Final positions from the corrected acceleration; the last evaluation (q off by at
        // most the tolerance, 1e-17 m) stands for δ and F_m.
        for i in 0..4 {
            for l in 0..L {
                q[i][l] = q_base[i][l] + BETA * dt[l] * dt[l] * a[i][l];
                v[i][l] = v_base[i][l] + GAMMA * dt[l] * a[i][l];
            }
        }
        let (s1, c1, s2, c2) = self.angles(k, &s.q, &q, &mut x1, &mut x2);
        s.t = t_new;
        s.q = q;
        s.v = v;
        if resync {
            for l in 0..L {
                (self.phi1.0[l], self.phi1.1[l]) =
                    (k.omega1[l] * s.t[l] + k.phase1[l] + s.q[1][l]).sin_cos();
                (self.phi2.0[l], self.phi2.1[l]) =
                    (k.omega2[l] * s.t[l] + k.phase2[l] + s.q[3][l]).sin_cos();
            }
        } else {
            self.phi1 = (s1, c1);
            self.phi2 = (s2, c2);
        }
        self.accel_prev = self.accel;
        self.accel = a;
        report
    }

    /// sin/cos of φ_i at the trial positions, rotated from the current step's φ_i by the small
    /// increment ω_i dt + Δθ_i.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn angles(
        &self,
        k: &ModelLanes<L>,
        q_old: &[[f64; L]; 4],
        q_new: &[[f64; L]; 4],
        x1: &mut [f64; L],
        x2: &mut [f64; L],
    ) -> ([f64; L], [f64; L], [f64; L], [f64; L]) {
        for l in 0..L {
            x1[l] = k.omega1[l] * self.dt[l] + (q_new[1][l] - q_old[1][l]);
            x2[l] = k.omega2[l] * self.dt[l] + (q_new[3][l] - q_old[3][l]);
        }
        let (ds1, dc1) = sin_cos_lanes(x1);
        let (ds2, dc2) = sin_cos_lanes(x2);
        let mut out = ([0.0; L], [0.0; L], [0.0; L], [0.0; L]);
        for l in 0..L {
            out.0[l] = self.phi1.0[l] * dc1[l] + self.phi1.1[l] * ds1[l];
            out.1[l] = self.phi1.1[l] * dc1[l] - self.phi1.0[l] * ds1[l];
            out.2[l] = self.phi2.0[l] * dc2[l] + self.phi2.1[l] * ds2[l];
            out.3[l] = self.phi2.1[l] * dc2[l] - self.phi2.0[l] * ds2[l];
        }
        out
    }
}
