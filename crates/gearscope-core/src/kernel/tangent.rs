//! Tangent vectors of L lockstep cases, advanced by the derivative of the Newmark step that
//! [`NewmarkLanes::step`] takes: the lockstep form of `lyapunov::GearTangent`.
//!
//! With q₁ = q₀ + dt v₀ + dt²(½ − β) a₀ + β dt² a₁ and v₁ = v₀ + dt(1 − γ) a₀ + γ dt a₁, a
//! tangent (dq, dv, da) is carried with its acceleration da = A dq + B dv (A = ∂q̈/∂q,
//! B = ∂q̈/∂q̇ at the same state), so one step needs the Jacobian at the new state only:
//! (I − β dt² A₁ − γ dt B₁) da₁ = A₁ p_q + B₁ p_v with p_q, p_v the explicit parts. The
//! matrix is block-diagonal plus one outer product (see [`JacobianLanes`]), solved per step
//! and lane in that form and shared by the K vectors. The Jacobian is `model/jacobian.rs` written in lane arithmetic (one contact
//! branch per lane, from δ of the step); `tests/tangent_lanes.rs` holds the two against each
//! other. Every operation is lane-local, so a lane's numbers do not depend on its neighbours
//! or on L.

use super::*;

/// ∂q̈/∂q and ∂q̈/∂q̇ of L cases in the form the equations give them: every coordinate feels the
/// mesh force through one coefficient vector `c`, and everything else couples a gear's own
/// two coordinates only, so
///
/// A = c ⊗ ∂F_m/∂q + A_s,  B = c ⊗ ∂F_m/∂q̇ + B_s,
///
/// with A_s, B_s block-diagonal in (y1, θ1) and (y2, θ2). The Newton-type matrix
/// I − β dt² A − γ dt B is then a block-diagonal matrix minus one outer product: two 2×2
/// inverses and Sherman–Morrison instead of a dense 4×4 factorisation.
struct JacobianLanes<const L: usize> {
    c: [V<L>; 4],
    fq: [V<L>; 4],
    fv: [V<L>; 4],
    /// [block][row][column] of A_s and B_s (block 0: y1, θ1; block 1: y2, θ2).
    a_s: [[[V<L>; 2]; 2]; 2],
    b_s: [[[V<L>; 2]; 2]; 2],
}

impl<const L: usize> JacobianLanes<L> {
    /// A x + B y.
    #[inline(always)]
    fn apply(&self, x: &[V<L>; 4], y: &[V<L>; 4]) -> [V<L>; 4] {
        let mesh = self.fq[0] * x[0]
            + self.fq[1] * x[1]
            + self.fq[2] * x[2]
            + self.fq[3] * x[3]
            + (self.fv[0] * y[0] + self.fv[1] * y[1] + self.fv[2] * y[2] + self.fv[3] * y[3]);
        let mut out = [V::splat(0.0); 4];
        for i in 0..4 {
            let (blk, r) = (i / 2, i % 2);
            let (x0, x1, y0, y1) = (x[2 * blk], x[2 * blk + 1], y[2 * blk], y[2 * blk + 1]);
            out[i] = self.c[i] * mesh
                + (self.a_s[blk][r][0] * x0 + self.a_s[blk][r][1] * x1)
                + (self.b_s[blk][r][0] * y0 + self.b_s[blk][r][1] * y1);
        }
        out
    }

    /// tr B.
    #[inline(always)]
    fn trace_b(&self) -> V<L> {
        self.c[0] * self.fv[0]
            + self.c[1] * self.fv[1]
            + self.c[2] * self.fv[2]
            + self.c[3] * self.fv[3]
            + (self.b_s[0][0][0] + self.b_s[0][1][1] + self.b_s[1][0][0] + self.b_s[1][1][1])
    }
}

/// What the Jacobian of a state needs besides the state: the angles' sines and cosines, the
/// mesh force, the accelerations and the contact branch (1 in contact, 0 apart).
struct PointLanes<'a, const L: usize> {
    v: &'a [[f64; L]; 4],
    angles: (V<L>, V<L>, V<L>, V<L>),
    mesh_force: V<L>,
    q: &'a [[f64; L]; 4],
    accel: &'a [[f64; L]; 4],
    contact: V<L>,
    /// k_m at the point [N/m].
    mesh_stiffness: V<L>,
    /// δ at the point [m].
    delta: V<L>,
}

impl<'a, const L: usize> PointLanes<'a, L> {
    /// The point `state` with what an evaluation there found; the branch is δ's own.
    #[inline(always)]
    fn at(
        k: &ModelLanes<L>,
        state: &'a StateLanes<L>,
        delta: &[f64; L],
        angles: (V<L>, V<L>, V<L>, V<L>),
        mesh_force: &[f64; L],
        mesh_stiffness: &[f64; L],
        accel: &'a [[f64; L]; 4],
    ) -> Self {
        let (d, b) = (V::of(delta), V::of(&k.b));
        PointLanes {
            q: &state.q,
            v: &state.v,
            angles,
            mesh_force: V::of(mesh_force),
            accel,
            contact: V::select(d.gt(b), V::splat(1.0), (-b).gt(d)),
            mesh_stiffness: V::of(mesh_stiffness),
            delta: d,
        }
    }
}

/// `model/jacobian.rs` in lane arithmetic, collected into [`JacobianLanes`]'s form.
#[inline(always)]
fn jacobian_lanes<const L: usize>(k: &ModelLanes<L>, p: &PointLanes<'_, L>) -> JacobianLanes<L> {
    let c = V::of;
    let z = V::splat(0.0);
    let (s1, c1, s2, c2) = p.angles;
    let (rb1, rb2, rho1, rho2) = (c(&k.rb1), c(&k.rb2), c(&k.rho1), c(&k.rho2));
    let pd1 = c(&k.omega1) + c(&p.v[1]);
    let pd2 = c(&k.omega2) + c(&p.v[3]);
    let (rc1, rc2) = (rho1 * c1, rho2 * c2);
    // δ and δ' in q and q̇ (∂δ'/∂q̇ = ∂δ/∂q).
    let d_dq = [V::splat(1.0), rb1 - rc1, V::splat(-1.0), -(rb2 - rc2)];
    let ddot_dq = [z, rho1 * pd1 * s1, z, -(rho2 * pd2 * s2)];
    // F_m = c δ' + k_m f(δ), f' = 1 in contact.
    let cm = V::select(p.contact, c(&k.cm), c(&k.cm_gap));
    let delta = p.delta;
    let kc = p.mesh_stiffness * p.contact + V::splat(3.0) * c(&k.k_cubic) * delta * delta;
    let mut fq = [z; 4];
    let mut fv = [z; 4];
    for j in 0..4 {
        fq[j] = cm * ddot_dq[j] + kc * d_dq[j];
        fv[j] = cm * d_dq[j];
    }
    let fm = p.mesh_force;
    let (m1, m2, g) = (c(&k.m1), c(&k.m2), c(&k.g));
    // Bearing-side forces p1 = −c_s1 ẏ1 − k_s1 y1 − F_m − m1 g, p2 = … + F_m − m2 g.
    let p1 = -c(&k.cs1) * c(&p.v[0]) - c(&k.ks1) * c(&p.q[0]) - fm - m1 * g;
    let p2 = -c(&k.cs2) * c(&p.v[2]) - c(&k.ks2) * c(&p.q[2]) + fm - m2 * g;
    let grav = c(&k.gravity_at_g);
    let (th1, th2) = (c(&p.accel[1]), c(&p.accel[3]));
    let (ij1, ij2, im1, im2) = (c(&k.inv_j1), c(&k.inv_j2), c(&k.inv_m1), c(&k.inv_m2));
    let lat = c(&k.lateral);
    // J1 θ̈1 = T_d − c_t1 θ̇1 − k_t1 θ1 − (rb1 − rc1) F_m + G m1 g rc1 + rc1 p1: its θ1
    // derivative through rc1 = ρ1 cos φ1 (∂rc1/∂θ1 = −ρ1 sin φ1), and the mirror for gear 2.
    let x1 = -c(&k.kt1) - rho1 * s1 * (fm + grav * m1 * g + p1);
    let x2 = -c(&k.kt2) - rho2 * s2 * (grav * m2 * g + p2 - fm);
    // ÿ1 = p1/m1 + rc1 θ̈1 − ρ1 sin φ1 φ̇1²: its θ1 and θ̇1 terms outside the mesh force.
    let y1 = -(rho1 * s1) * th1 - rho1 * c1 * pd1 * pd1;
    let y2 = -(rho2 * s2) * th2 - rho2 * c2 * pd2 * pd2;
    let two = V::splat(2.0);
    let lat_m1 = im1 + rc1 * rc1 * ij1;
    let lat_m2 = im2 + rc2 * rc2 * ij2;
    JacobianLanes {
        c: [
            lat * -(im1 + rc1 * rb1 * ij1),
            -(rb1 * ij1),
            lat * (im2 + rc2 * rb2 * ij2),
            rb2 * ij2,
        ],
        fq,
        fv,
        a_s: [
            [
                [lat * -(c(&k.ks1) * lat_m1), lat * (rc1 * x1 * ij1 + y1)],
                [-(rc1 * c(&k.ks1) * ij1), x1 * ij1],
            ],
            [
                [lat * -(c(&k.ks2) * lat_m2), lat * (rc2 * x2 * ij2 + y2)],
                [-(rc2 * c(&k.ks2) * ij2), x2 * ij2],
            ],
        ],
        b_s: [
            [
                [
                    lat * -(c(&k.cs1) * lat_m1),
                    lat * -(rc1 * c(&k.ct1) * ij1 + two * rho1 * s1 * pd1),
                ],
                [-(rc1 * c(&k.cs1) * ij1), -(c(&k.ct1) * ij1)],
            ],
            [
                [
                    lat * -(c(&k.cs2) * lat_m2),
                    lat * -(rc2 * c(&k.ct2) * ij2 + two * rho2 * s2 * pd2),
                ],
                [-(rc2 * c(&k.cs2) * ij2), -(c(&k.ct2) * ij2)],
            ],
        ],
    }
}

/// (I − β dt² A_b − γ dt B_b)⁻¹ of one 2×2 block, [row][column]. Written out element by
/// element: loops over the block's indices made the compiler mix lanes and indices.
#[inline(always)]
fn block_inverse<const L: usize>(
    a_s: &[[V<L>; 2]; 2],
    b_s: &[[V<L>; 2]; 2],
    bdt2: V<L>,
    gdt: V<L>,
) -> [[V<L>; 2]; 2] {
    let (one, zero) = (V::splat(1.0), V::splat(0.0));
    let a = one - bdt2 * a_s[0][0] - gdt * b_s[0][0];
    let b = zero - bdt2 * a_s[0][1] - gdt * b_s[0][1];
    let cc = zero - bdt2 * a_s[1][0] - gdt * b_s[1][0];
    let d = one - bdt2 * a_s[1][1] - gdt * b_s[1][1];
    let inv_det = one / (a * d - b * cc);
    [[d * inv_det, -b * inv_det], [-cc * inv_det, a * inv_det]]
}

/// What every tangent vector's step shares, per lane: the Jacobian's parts, the block
/// inverses, the Sherman–Morrison vectors and the step's factors.
struct StepFactors<'a, const L: usize> {
    j: &'a JacobianLanes<L>,
    ss_inv: &'a [[[V<L>; 2]; 2]; 2],
    g: &'a [V<L>; 4],
    u: &'a [V<L>; 4],
    w: V<L>,
    dt: V<L>,
    dt2_half: V<L>,
    dt_1g: V<L>,
    bdt2: V<L>,
    gdt: V<L>,
}

/// One tangent vector's step (see [`TangentLanes::advance`]), the same arithmetic as its
/// lane form, in the same order.
#[inline(always)]
fn advance_vector<const L: usize>(
    f: &StepFactors<'_, L>,
    dq: &mut [[f64; L]; 4],
    dv: &mut [[f64; L]; 4],
    da: &mut [[f64; L]; 4],
) {
    for l in 0..L {
        let mut pq = [0.0; 4];
        let mut pv = [0.0; 4];
        for i in 0..4 {
            pq[i] = dq[i][l] + f.dt.0[l] * dv[i][l] + f.dt2_half.0[l] * da[i][l];
            pv[i] = dv[i][l] + f.dt_1g.0[l] * da[i][l];
        }
        // A pq + B pv (JacobianLanes::apply).
        let mesh = f.j.fq[0].0[l] * pq[0]
            + f.j.fq[1].0[l] * pq[1]
            + f.j.fq[2].0[l] * pq[2]
            + f.j.fq[3].0[l] * pq[3]
            + (f.j.fv[0].0[l] * pv[0]
                + f.j.fv[1].0[l] * pv[1]
                + f.j.fv[2].0[l] * pv[2]
                + f.j.fv[3].0[l] * pv[3]);
        let mut r = [0.0; 4];
        for i in 0..4 {
            let (blk, row) = (i / 2, i % 2);
            r[i] = f.j.c[i].0[l] * mesh
                + (f.j.a_s[blk][row][0].0[l] * pq[2 * blk]
                    + f.j.a_s[blk][row][1].0[l] * pq[2 * blk + 1])
                + (f.j.b_s[blk][row][0].0[l] * pv[2 * blk]
                    + f.j.b_s[blk][row][1].0[l] * pv[2 * blk + 1]);
        }
        // z = S_s⁻¹ r (block_solve).
        let inv = f.ss_inv;
        let z = [
            inv[0][0][0].0[l] * r[0] + inv[0][0][1].0[l] * r[1],
            inv[0][1][0].0[l] * r[0] + inv[0][1][1].0[l] * r[1],
            inv[1][0][0].0[l] * r[2] + inv[1][0][1].0[l] * r[3],
            inv[1][1][0].0[l] * r[2] + inv[1][1][1].0[l] * r[3],
        ];
        let gz =
            (f.g[0].0[l] * z[0] + f.g[1].0[l] * z[1] + (f.g[2].0[l] * z[2] + f.g[3].0[l] * z[3]))
                * f.w.0[l];
        for i in 0..4 {
            let x = z[i] + f.u[i].0[l] * gz;
            dq[i][l] = pq[i] + f.bdt2.0[l] * x;
            dv[i][l] = pv[i] + f.gdt.0[l] * x;
            da[i][l] = x;
        }
    }
}

/// S_s⁻¹ r for the block-diagonal S_s, [block][row][column] of its inverse.
#[inline(always)]
fn block_solve<const L: usize>(inv: &[[[V<L>; 2]; 2]; 2], r: &[V<L>; 4]) -> [V<L>; 4] {
    [
        inv[0][0][0] * r[0] + inv[0][0][1] * r[1],
        inv[0][1][0] * r[0] + inv[0][1][1] * r[1],
        inv[1][0][0] * r[2] + inv[1][0][1] * r[3],
        inv[1][1][0] * r[2] + inv[1][1][1] * r[3],
    ]
}

#[inline(always)]
fn dot4<const L: usize>(x: &[V<L>; 4], y: &[V<L>; 4]) -> V<L> {
    x[0] * y[0] + x[1] * y[1] + (x[2] * y[2] + x[3] * y[3])
}

/// K tangent vectors of L lockstep cases.
#[derive(Debug, Clone)]
// Aligned so that every [f64; 8] field starts a cache line (no split vector loads).
#[repr(C, align(64))]
pub struct TangentLanes<const L: usize, const K: usize> {
    /// Physical tangent components [vector][coordinate][lane].
    dq: [[[f64; L]; 4]; K],
    dv: [[[f64; L]; 4]; K],
    /// da = A dq + B dv at the current state.
    da: [[[f64; L]; 4]; K],
    /// 1/scale² of each coordinate and velocity: the weights of the scaled norm.
    weight_q: [[f64; L]; 4],
    weight_v: [[f64; L]; 4],
    /// tr B at the current state (the divergence of the first-order field).
    trace: [f64; L],
}

/// Per lane: the scale of each coordinate and of each velocity (the norm's units), and which
/// of the 8 tangent coordinates move, in the order the start vectors take them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentFrame {
    pub q_scale: [f64; 4],
    pub v_scale: [f64; 4],
    pub live: [bool; 4],
}

impl<const L: usize, const K: usize> TangentLanes<L, K> {
    /// Zero vectors; every lane must be loaded with [`Self::load_lane`].
    pub fn new() -> Self {
        TangentLanes {
            dq: [[[0.0; L]; 4]; K],
            dv: [[[0.0; L]; 4]; K],
            da: [[[0.0; L]; 4]; K],
            weight_q: [[1.0; L]; 4],
            weight_v: [[1.0; L]; 4],
            trace: [0.0; L],
        }
    }

    /// Starts lane l at `state` (already in lane l of `state`, with its constants in `k`):
    /// vector i is the i-th live coordinate of (q, q̇), one scale long.
    pub fn load_lane(
        &mut self,
        k: &ModelLanes<L>,
        state: &StateLanes<L>,
        l: usize,
        frame: &TangentFrame,
    ) {
        let live: Vec<usize> = (0..8).filter(|&i| frame.live[i % 4]).collect();
        for kk in 0..K {
            for i in 0..4 {
                self.dq[kk][i][l] = 0.0;
                self.dv[kk][i][l] = 0.0;
            }
            if let Some(&i) = live.get(kk) {
                if i < 4 {
                    self.dq[kk][i][l] = frame.q_scale[i];
                } else {
                    self.dv[kk][i - 4][l] = frame.v_scale[i - 4];
                }
            }
        }
        for i in 0..4 {
            self.weight_q[i][l] = 1.0 / (frame.q_scale[i] * frame.q_scale[i]);
            self.weight_v[i][l] = 1.0 / (frame.v_scale[i] * frame.v_scale[i]);
        }
        // The Jacobian at the start gives the vectors' accelerations and tr B.
        let ex = evaluate_exact(k, state);
        let (s1, c1, s2, c2) = ex.angles;
        let c = V::of;
        let angles = (c(&s1), c(&c1), c(&s2), c(&c2));
        let point = PointLanes::at(
            k,
            state,
            &ex.delta,
            angles,
            &ex.mesh_force,
            &ex.mesh_stiffness,
            &ex.accel,
        );
        let j = jacobian_lanes(k, &point);
        for kk in 0..K {
            let x = self.dq[kk].map(V);
            let y = self.dv[kk].map(V);
            let da = j.apply(&x, &y);
            for i in 0..4 {
                self.da[kk][i][l] = da[i].0[l];
            }
        }
        self.trace[l] = j.trace_b().0[l];
    }

    /// Advances every vector by the step `solver` has just taken to `state` (`rep` is that
    /// step's report). Returns, per lane, the integral of the divergence over the step
    /// (trapezoidal rule).
    #[inline(always)]
    pub fn advance(
        &mut self,
        k: &ModelLanes<L>,
        solver: &NewmarkLanes<L>,
        state: &StateLanes<L>,
        rep: &StepReport<L>,
    ) -> [f64; L] {
        let c = V::of;
        let angles = (
            c(&solver.phi1.0),
            c(&solver.phi1.1),
            c(&solver.phi2.0),
            c(&solver.phi2.1),
        );
        let point = PointLanes::at(
            k,
            state,
            &rep.delta,
            angles,
            &rep.mesh_force,
            &solver.mesh_stiffness,
            &solver.accel,
        );
        let j = jacobian_lanes(k, &point);
        let dt = c(&solver.dt);
        let bdt2 = V::splat(BETA) * dt * dt;
        let gdt = V::splat(GAMMA) * dt;
        let dt2_half = dt * dt * V::splat(0.5 - BETA);
        let dt_1g = dt * V::splat(1.0 - GAMMA);
        // S = I − β dt² A − γ dt B = S_s − c gᵀ with S_s = I − β dt² A_s − γ dt B_s
        // (block-diagonal) and g = β dt² ∂F_m/∂q + γ dt ∂F_m/∂q̇. S_s⁻¹ blockwise, then
        // S⁻¹ r = z + u (g·z)/(1 − g·u) with z = S_s⁻¹ r, u = S_s⁻¹ c (Sherman–Morrison; the
        // mesh term makes 1 − g·u > 1).
        let ss_inv = [
            block_inverse(&j.a_s[0], &j.b_s[0], bdt2, gdt),
            block_inverse(&j.a_s[1], &j.b_s[1], bdt2, gdt),
        ];
        let mut g = [V::splat(0.0); 4];
        for i in 0..4 {
            g[i] = bdt2 * j.fq[i] + gdt * j.fv[i];
        }
        let u = block_solve(&ss_inv, &j.c);
        let w = V::splat(1.0) / (V::splat(1.0) - dot4(&g, &u));
        // The vectors lane by lane in one loop: a body this size is not unrolled, so the
        // compiler vectorises it across the lanes (written with V, it vectorised each lane's
        // dot products across their terms instead, several times slower).
        let f = StepFactors {
            j: &j,
            ss_inv: &ss_inv,
            g: &g,
            u: &u,
            w,
            dt,
            dt2_half,
            dt_1g,
            bdt2,
            gdt,
        };
        for kk in 0..K {
            advance_vector(&f, &mut self.dq[kk], &mut self.dv[kk], &mut self.da[kk]);
        }
        let trace = j.trace_b();
        let div = V::splat(0.5) * dt * (c(&self.trace) + trace);
        self.trace = trace.0;
        div.0
    }

    /// Modified Gram–Schmidt of the K vectors in the scaled norm, in every lane where `which`
    /// is set (others are left as they are); returns the norms before normalisation (R_ii),
    /// [vector][lane] (0 where not set).
    pub fn orthonormalise(&mut self, which: &[bool; L]) -> [[f64; L]; K] {
        let c = V::of;
        let mask = V(which.map(|w| if w { 1.0 } else { 0.0 }));
        let wq: [V<L>; 4] = std::array::from_fn(|i| c(&self.weight_q[i]));
        let wv: [V<L>; 4] = std::array::from_fn(|i| c(&self.weight_v[i]));
        let mut r = [[0.0; L]; K];
        for kk in 0..K {
            for prev in 0..kk {
                let mut dot = V::splat(0.0);
                for i in 0..4 {
                    dot = dot
                        + wq[i] * c(&self.dq[kk][i]) * c(&self.dq[prev][i])
                        + wv[i] * c(&self.dv[kk][i]) * c(&self.dv[prev][i]);
                }
                let dot = dot * mask;
                for i in 0..4 {
                    self.dq[kk][i] = (c(&self.dq[kk][i]) - dot * c(&self.dq[prev][i])).0;
                    self.dv[kk][i] = (c(&self.dv[kk][i]) - dot * c(&self.dv[prev][i])).0;
                    self.da[kk][i] = (c(&self.da[kk][i]) - dot * c(&self.da[prev][i])).0;
                }
            }
            let mut n2 = V::splat(0.0);
            for i in 0..4 {
                n2 = n2
                    + wq[i] * c(&self.dq[kk][i]) * c(&self.dq[kk][i])
                    + wv[i] * c(&self.dv[kk][i]) * c(&self.dv[kk][i]);
            }
            let norm: [f64; L] = n2.0.map(f64::sqrt);
            let inv = V(std::array::from_fn(|l| {
                if !which[l] {
                    1.0
                } else if norm[l] > 0.0 {
                    1.0 / norm[l]
                } else {
                    0.0
                }
            }));
            for i in 0..4 {
                self.dq[kk][i] = (c(&self.dq[kk][i]) * inv).0;
                self.dv[kk][i] = (c(&self.dv[kk][i]) * inv).0;
                self.da[kk][i] = (c(&self.da[kk][i]) * inv).0;
            }
            r[kk] = (V(norm) * mask).0;
        }
        r
    }
}

impl<const L: usize, const K: usize> Default for TangentLanes<L, K> {
    fn default() -> Self {
        Self::new()
    }
}
