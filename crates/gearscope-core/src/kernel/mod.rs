//! Newmark-β average acceleration (γ = ½, β = ¼) for L independent cases advanced in lockstep.
//!
//! One code path serves a single run (L = 1) and sweep batches (L = 8): every operation is a loop
//! over lanes with no data-dependent branch, so the compiler vectorises it, and lane l of a batch
//! computes bit for bit what a single run of that case computes (IEEE arithmetic, no contraction;
//! converged lanes are masked, not iterated further).
//!
//! The implicit equation for a_{n+1} is solved by a simplified Newton iteration: its matrix
//! I − β dt² ∂q̈/∂q − γ dt ∂q̈/∂q̇ is that of the ρ = 0 model, frozen per contact state (in contact
//! or apart): diagonal plus the rank-one mesh term, solved by Sherman–Morrison. The
//! trigonometry of φ_i = ω_i t + θ_i is advanced by small-angle rotations and re-synchronised
//! with the library every [`RESYNC`] steps.
//!
//! This file is longer than the project's ~800 lines on purpose: the lane types, the lane
//! vector helpers, the trigonometry and the step are one kernel whose parts are tuned together
//! (README "Speed"), and splitting them would hide which code the hot loop inlines.

mod constants;
mod mesh_lanes;
mod tangent;
pub use tangent::{TangentFrame, TangentLanes};

/// Steps between exact re-synchronisations of the rotated sines and cosines.
pub const RESYNC: u64 = 1024;
const BETA: f64 = 0.25;
const GAMMA: f64 = 0.5;
/// Cap on Newton iterations per step.
pub const MAX_ITERATIONS: u32 = 30;
/// Newton stops when the displacement error left after a correction is below this [m] (θ via
/// rb): the correction β dt² |Δa| itself, or the contraction bound times it (see
/// [`contraction_bound`]).
pub const TOL: f64 = 1e-11;

/// A safe bound on the factor by which one simplified-Newton correction shrinks the error of
/// a case, on one smooth branch of the backlash function.
///
/// With ρ = 0 and a fixed contact state the equations are linear and the Newton matrix is
/// exact, so one correction is exact. Every other term (eccentric mass coupling, ρ sin φ in δ,
/// centripetal and gravity-at-G terms, the first-order trigonometry) carries a factor ρ_i/r_bi.
/// Measured over the 200-point ω sweep the second correction was at most 1.8e-6 times the
/// first (ρ/rb = 5.3e-4 each); the bound 10·Σρ_i/r_bi (≥ 1e-3) keeps four orders of margin.
pub fn contraction_bound(rho1_over_rb1: f64, rho2_over_rb2: f64) -> f64 {
    (10.0 * (rho1_over_rb1.abs() + rho2_over_rb2.abs())).clamp(1e-3, 1.0)
}

macro_rules! lanes_struct {
    ($(#[$meta:meta])* $name:ident {
        $($(#[$fmeta:meta])* $f:ident),* $(,)?
        ; $($(#[$xmeta:meta])* $x:ident : $xt:ty),* $(,)?
    }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy)]
        // Aligned so that every [f64; 8] field starts a cache line (no split vector loads).
        #[repr(C, align(64))]
        pub struct $name<const L: usize> {
            $($(#[$fmeta])* pub $f: [f64; L],)*
            $($(#[$xmeta])* pub $x: [$xt; L],)*
        }
        impl<const L: usize> $name<L> {
            /// Lane l of the result is lane 0 of `src[l]`.
            pub fn gather(src: &[$name<1>]) -> Self {
                assert_eq!(src.len(), L, "one source per lane");
                $name {
                    $($f: std::array::from_fn(|l| src[l].$f[0]),)*
                    $($x: std::array::from_fn(|l| src[l].$x[0]),)*
                }
            }
            /// Overwrites lane l with lane 0 of `src`.
            pub fn set_lane(&mut self, l: usize, src: &$name<1>) {
                $(self.$f[l] = src.$f[0];)*
                $(self.$x[l] = src.$x[0];)*
            }
            /// Lane l of `self` as a one-lane value.
            pub fn lane(&self, l: usize) -> $name<1> {
                $name { $($f: [self.$f[l]],)* $($x: [self.$x[l]],)* }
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
        /// Mesh phase at t = 0, ψ₀ [rad] (ψ = ω_e t + ψ₀).
        mesh_phase0,
        /// 1 where the stiffness or the transmission error has more than the paper's terms.
        mesh_varies,
        /// sin and cos of φ_e − ψ₀: ψ is the mesh rotor's angle turned back by it.
        mesh_rotation_sin, mesh_rotation_cos,
        /// Cubic mesh spring k₃ [N/m³] (the Duffing oscillator; 0 for gears).
        k_cubic;
        /// k_m(ψ)/k̄.
        stiffness: crate::mesh::StiffnessShape,
        /// Harmonics 2, 3, … of the transmission error.
        error_harmonics: crate::mesh::ErrorHarmonics,
    }
);

impl<const L: usize> ModelLanes<L> {
    /// Whether any lane's mesh stiffness or transmission error varies beyond the paper's terms.
    #[inline(always)]
    fn any_mesh_varies(&self) -> bool {
        any_nonzero(&self.mesh_varies)
    }

    /// Whether any lane has a cubic mesh spring.
    #[inline(always)]
    fn any_cubic(&self) -> bool {
        any_nonzero(&self.k_cubic)
    }
}

/// Whether any lane is nonzero: a non-short-circuit reduction the step inlines (an iterator's
/// `any` is left as calls inside the target-feature step, several a step).
#[inline(always)]
fn any_nonzero<const L: usize>(x: &[f64; L]) -> bool {
    let mut any = false;
    for &v in x {
        any |= v != 0.0;
    }
    any
}

/// k_m(t) [N/m] and the transmission error's harmonics 2, 3, … (added to e, ė) of the lanes
/// whose mesh varies, from the mesh rotor's sine and cosine at t (no trigonometric call: ψ is
/// the rotor's angle turned back by φ_e − ψ₀, and the phase in cycles comes from t exactly).
#[inline(always)]
fn mesh_terms<const L: usize>(
    k: &ModelLanes<L>,
    t: &[f64; L],
    rotor_sin: &[f64; L],
    rotor_cos: &[f64; L],
    km: &mut [f64; L],
    e: &mut [f64; L],
    e_dot: &mut [f64; L],
) {
    for l in 0..L {
        if k.mesh_varies[l] == 0.0 {
            continue;
        }
        let (rs, rc) = (k.mesh_rotation_sin[l], k.mesh_rotation_cos[l]);
        let sin_psi = rotor_sin[l] * rc - rotor_cos[l] * rs;
        let cos_psi = rotor_cos[l] * rc + rotor_sin[l] * rs;
        let cycles =
            (k.omega_mesh[l] * t[l] + k.mesh_phase0[l]) * (0.5 * std::f64::consts::FRAC_1_PI);
        km[l] = k.km[l] * k.stiffness[l].relative_trig(cycles, sin_psi, cos_psi);
        let (de, de_dpsi) = k.error_harmonics[l].value_and_slope(sin_psi, cos_psi);
        e[l] += de;
        e_dot[l] += k.omega_mesh[l] * de_dpsi;
    }
}

/// A model that the lockstep kernel can step: its constants in the kernel's layout. The
/// kernel keeps its own form of the equations for speed; `tests/equations_agree.rs` holds the
/// two forms against each other.
pub trait NewmarkModel: crate::model::GearDynamics {
    fn kernel_constants(&self) -> ModelLanes<1>;
}

/// State of L cases.
#[derive(Debug, Clone, Copy)]
// Aligned so that every [f64; 8] field starts a cache line (no split vector loads).
#[repr(C, align(64))]
pub struct StateLanes<const L: usize> {
    pub t: [f64; L],
    pub q: [[f64; L]; 4],
    pub v: [[f64; L]; 4],
}

/// What one step reports per lane.
#[derive(Debug, Clone, Copy)]
// Aligned so that every [f64; 8] field starts a cache line (no split vector loads).
#[repr(C, align(64))]
pub struct StepReport<const L: usize> {
    pub delta: [f64; L],
    pub delta_dot: [f64; L],
    pub mesh_force: [f64; L],
    /// Newton iterations this step took in each lane, and whether it hit the cap.
    pub iterations: [u32; L],
    pub unconverged: [bool; L],
}

/// sin/cos of L angles: Taylor polynomials for |x| ≤ 0.03 (the per-step rotation ω dt + Δθ is
/// below 2e-3 at 6000 rad/s and dt = 2.5e-7 s, 0.012 at dt = 2e-6 s; truncation below 0.15 ulp),
/// longer ones for |x| ≤ 0.25 (the oscillators turn 2π/128 a step; truncation below 1e-21), the
/// library for larger (or non-finite) ones, decided lane by lane so a lane's result never
/// depends on its neighbours.
#[inline(always)]
fn sin_cos_lanes<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = -1.0 / 5040.0;
    const C2: f64 = -0.5;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    let sp = V::splat;
    let xv = V::of(x);
    let x2 = xv * xv;
    let sv = xv + xv * x2 * (sp(S3) + x2 * (sp(S5) + x2 * sp(S7)));
    let cv = sp(1.0) + x2 * (sp(C2) + x2 * (sp(C4) + x2 * sp(C6)));
    let (mut s, mut c) = (sv.0, cv.0);
    // One vector compare and a non-short-circuit reduction (NaN counts as out of range).
    let inside: [bool; L] = std::array::from_fn(|l| x[l].abs() <= 0.03);
    if !inside.iter().fold(true, |all, &i| all & i) {
        let (ls, lc) = sin_cos_longer(xv, x2);
        let mut outside = false;
        for l in 0..L {
            let a = x[l].abs();
            if !(a <= 0.03) && a <= MEDIUM_ANGLE {
                (s[l], c[l]) = (ls.0[l], lc.0[l]);
            }
            outside |= !(a <= MEDIUM_ANGLE);
        }
        if outside {
            sin_cos_fallback(x, &mut s, &mut c);
        }
    }
    (s, c)
}

/// Largest angle [rad] of the longer polynomials.
const MEDIUM_ANGLE: f64 = 0.25;

/// sin and cos by their Taylor polynomials to x¹³ and x¹⁴ (|x| ≤ [`MEDIUM_ANGLE`]: the first
/// terms left out are below 1e-21), given x and x².
#[inline(always)]
fn sin_cos_longer<const L: usize>(x: V<L>, x2: V<L>) -> (V<L>, V<L>) {
    let sp = V::splat;
    // Horner in x², written out (a loop over the coefficients may stay a call in the step).
    let s = sp(-1.0 / 6.0)
        + x2 * (sp(1.0 / 120.0)
            + x2 * (sp(-1.0 / 5040.0)
                + x2 * (sp(1.0 / 362_880.0)
                    + x2 * (sp(-1.0 / 39_916_800.0) + x2 * sp(1.0 / 6_227_020_800.0)))));
    let c = sp(-0.5)
        + x2 * (sp(1.0 / 24.0)
            + x2 * (sp(-1.0 / 720.0)
                + x2 * (sp(1.0 / 40_320.0)
                    + x2 * (sp(-1.0 / 3_628_800.0)
                        + x2 * (sp(1.0 / 479_001_600.0) + x2 * sp(-1.0 / 87_178_291_200.0))))));
    (x + x * x2 * s, sp(1.0) + x2 * c)
}

/// The library's sin/cos for the lanes of `x` outside the polynomial's range; kept out of line
/// so the hot path stays whole-vector code.
#[cold]
#[inline(never)]
fn sin_cos_fallback<const L: usize>(x: &[f64; L], s: &mut [f64; L], c: &mut [f64; L]) {
    for l in 0..L {
        if !(x[l].abs() <= MEDIUM_ANGLE) {
            (s[l], c[l]) = x[l].sin_cos();
        }
    }
}

/// A phase ω t + φ0 whose sine and cosine advance by an exact rotation each step.
#[derive(Debug, Clone, Copy)]
// Aligned so that every [f64; 8] field starts a cache line (no split vector loads).
#[repr(C, align(64))]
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
    /// Rotates every lane by one step; lanes in `resync` take the library values instead.
    #[inline(always)]
    fn advance(
        &mut self,
        omega: &[f64; L],
        phase: &[f64; L],
        t_new: &[f64; L],
        resync: Option<&[bool; L]>,
    ) {
        let (s0, c0) = (V::of(&self.sin), V::of(&self.cos));
        let (rs, rc) = (V::of(&self.rot_sin), V::of(&self.rot_cos));
        self.sin = (s0 * rc + c0 * rs).0;
        self.cos = (c0 * rc - s0 * rs).0;
        if let Some(which) = resync {
            self.resync(omega, phase, t_new, which);
        }
    }

    /// Library values for the lanes in `which` (out of line: once every RESYNC steps).
    #[cold]
    #[inline(never)]
    fn resync(&mut self, omega: &[f64; L], phase: &[f64; L], t_new: &[f64; L], which: &[bool; L]) {
        for l in 0..L {
            if which[l] {
                (self.sin[l], self.cos[l]) = (omega[l] * t_new[l] + phase[l]).sin_cos();
            }
        }
    }

    /// Re-initialises lane l for a new phase rate and step.
    fn load_lane(&mut self, l: usize, omega: f64, phase: f64, t: f64, dt: f64) {
        (self.sin[l], self.cos[l]) = (omega * t + phase).sin_cos();
        (self.rot_sin[l], self.rot_cos[l]) = (omega * dt).sin_cos();
    }
}

/// sin/cos of φ_i at θ from their values at the predictor positions θ_pred, to first order in
/// the (tiny) Newton correction ε = θ − θ_pred.
#[inline(always)]
fn rotate_first_order<const L: usize>(
    pred: &(V<L>, V<L>, V<L>, V<L>),
    theta_pred1: V<L>,
    theta_pred3: V<L>,
    theta1: V<L>,
    theta3: V<L>,
) -> (V<L>, V<L>, V<L>, V<L>) {
    let e1 = theta1 - theta_pred1;
    let e2 = theta3 - theta_pred3;
    (
        pred.0 + e1 * pred.1,
        pred.1 - e1 * pred.0,
        pred.2 + e2 * pred.3,
        pred.3 - e2 * pred.2,
    )
}

/// The Newton matrix of one case in both contact states, in the factored form the step uses.
///
/// With the ρ = 0 Jacobians, S = I − β dt² ∂q̈/∂q − γ dt ∂q̈/∂q̇ is a diagonal matrix D (shafts
/// and bearings) plus the rank-one mesh term u wᵀ, w = ∂δ/∂q = (1, r_b1, −1, −r_b2) and
/// u = κ M⁻¹ w with κ = β dt² k + γ dt c of the contact state. Sherman–Morrison then gives
/// S⁻¹ r = D⁻¹ r − h (wᵀ D⁻¹ r), h = D⁻¹ u / (1 + wᵀ D⁻¹ u): 15 operations instead of 28.
#[derive(Debug, Clone, Copy, PartialEq)]
struct NewtonFactors {
    /// 1 / D_ii.
    d_inv: [f64; 4],
    /// ∂δ/∂q.
    w: [f64; 4],
    /// h for [apart, in contact].
    h: [[f64; 4]; 2],
}

/// The pieces of the ρ = 0 Jacobian: ∂δ/∂q, the inverse masses (0 for frozen lateral
/// coordinates) and the diagonal support stiffnesses and dampings.
struct JacobianParts {
    w: [f64; 4],
    minv: [f64; 4],
    kd: [f64; 4],
    cd: [f64; 4],
}

impl JacobianParts {
    fn of(k: &ModelLanes<1>) -> JacobianParts {
        let lat = k.lateral[0];
        JacobianParts {
            w: [lat, k.rb1[0], -lat, -k.rb2[0]],
            minv: [
                lat * k.inv_m1[0],
                k.inv_j1[0],
                lat * k.inv_m2[0],
                k.inv_j2[0],
            ],
            kd: [k.ks1[0], k.kt1[0], k.ks2[0], k.kt2[0]],
            cd: [k.cs1[0], k.ct1[0], k.cs2[0], k.ct2[0]],
        }
    }
}

impl NewtonFactors {
    fn of(k: &ModelLanes<1>, dt: f64) -> NewtonFactors {
        let JacobianParts { w, minv, kd, cd } = JacobianParts::of(k);
        let (bdt2, gdt) = (BETA * dt * dt, GAMMA * dt);
        let d_inv: [f64; 4] =
            std::array::from_fn(|i| 1.0 / (1.0 + minv[i] * (bdt2 * kd[i] + gdt * cd[i])));
        let h = [(0.0, k.cm_gap[0]), (k.km[0], k.cm[0])].map(|(k_mesh, c_mesh)| {
            let kappa = bdt2 * k_mesh + gdt * c_mesh;
            let du: [f64; 4] = std::array::from_fn(|i| d_inv[i] * kappa * minv[i] * w[i]);
            let denom = 1.0 + (0..4).map(|i| w[i] * du[i]).sum::<f64>();
            du.map(|x| x / denom)
        });
        NewtonFactors { d_inv, w, h }
    }

    /// The full Newton matrix [apart, in contact], for checking the factored solve.
    #[cfg(test)]
    fn matrices(k: &ModelLanes<1>, dt: f64) -> [crate::model::Mat4; 2] {
        let JacobianParts { w, minv, kd, cd } = JacobianParts::of(k);
        [(0.0, k.cm_gap[0]), (k.km[0], k.cm[0])].map(|(k_mesh, c_mesh)| {
            let mut s = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    let d = if i == j { 1.0 } else { 0.0 };
                    let dq = -minv[i] * (kd[i] * d + k_mesh * w[i] * w[j]);
                    let dv = -minv[i] * (cd[i] * d + c_mesh * w[i] * w[j]);
                    s[i][j] = d - BETA * dt * dt * dq - GAMMA * dt * dv;
                }
            }
            s
        })
    }

    /// S⁻¹ r for one case in contact state `c` (0 apart, 1 in contact).
    #[cfg(test)]
    fn solve(&self, c: usize, r: [f64; 4]) -> [f64; 4] {
        let g: [f64; 4] = std::array::from_fn(|i| self.d_inv[i] * r[i]);
        let s: f64 = (0..4).map(|i| self.w[i] * g[i]).sum();
        std::array::from_fn(|i| g[i] - self.h[c][i] * s)
    }
}

/// L lanes of f64 with element-wise arithmetic. Each operation is a loop over the lanes that the
/// compiler turns into one vector instruction; whole-formula loops over lanes are first unrolled
/// and then often left scalar.
#[derive(Debug, Clone, Copy)]
#[repr(transparent)]
struct V<const L: usize>([f64; L]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> std::ops::$tr for V<L> {
            type Output = V<L>;
            #[inline(always)]
            fn $f(self, o: V<L>) -> V<L> {
                V(std::array::from_fn(|l| self.0[l] $op o.0[l]))
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const L: usize> std::ops::Neg for V<L> {
    type Output = V<L>;
    #[inline(always)]
    fn neg(self) -> V<L> {
        V(std::array::from_fn(|l| -self.0[l]))
    }
}

impl<const L: usize> V<L> {
    #[inline(always)]
    fn of(x: &[f64; L]) -> V<L> {
        V(*x)
    }
    #[inline(always)]
    fn splat(x: f64) -> V<L> {
        V([x; L])
    }
    /// a > b lane by lane, as 1/0 masks.
    #[inline(always)]
    fn gt(self, o: V<L>) -> V<L> {
        V(std::array::from_fn(|l| {
            if self.0[l] > o.0[l] {
                1.0
            } else {
                0.0
            }
        }))
    }
    /// Where `mask` is 1, `a`; else `b`.
    #[inline(always)]
    fn select(mask: V<L>, a: V<L>, b: V<L>) -> V<L> {
        V(std::array::from_fn(|l| {
            if mask.0[l] != 0.0 {
                a.0[l]
            } else {
                b.0[l]
            }
        }))
    }
    /// a >= b lane by lane, as 1/0 masks.
    #[inline(always)]
    fn ge(self, o: V<L>) -> V<L> {
        V(std::array::from_fn(|l| {
            if self.0[l] >= o.0[l] {
                1.0
            } else {
                0.0
            }
        }))
    }
    #[inline(always)]
    fn abs(self) -> V<L> {
        V(std::array::from_fn(|l| self.0[l].abs()))
    }
    #[inline(always)]
    fn max0(self) -> V<L> {
        V(std::array::from_fn(|l| self.0[l].max(0.0)))
    }
    #[inline(always)]
    fn min0(self) -> V<L> {
        V(std::array::from_fn(|l| self.0[l].min(0.0)))
    }
}

/// The largest correction each lane may accept (in units of TOL): `accept_far` (1 / contraction
/// bound) where δ is farther than `margin` from ±b, else 1, the textbook rule (and 1 for NaN).
#[inline(always)]
fn acceptance<const L: usize>(delta: V<L>, b: V<L>, margin: V<L>, accept_far: V<L>) -> V<L> {
    let far = (delta.abs() - b).abs().gt(margin);
    V::select(far, accept_far, V::splat(1.0))
}

/// Accelerations, δ, δ' and F_m of L cases (the equations of `docs/MODEL.md` §2, with the
/// backlash branch taken from δ: f(δ) = max(δ − b, 0) + min(δ + b, 0)).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn evaluate<const L: usize>(
    k: &ModelLanes<L>,
    km: &[f64; L],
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
    let c = V::of;
    let (q0, q1, q2, q3) = (c(&q[0]), c(&q[1]), c(&q[2]), c(&q[3]));
    let (v0, v1, v2, v3) = (c(&v[0]), c(&v[1]), c(&v[2]), c(&v[3]));
    let (s1, c1, s2, c2) = (c(sin1), c(cos1), c(sin2), c(cos2));
    let (rb1, rb2, rho1, rho2) = (c(&k.rb1), c(&k.rb2), c(&k.rho1), c(&k.rho2));
    let phi_dot1 = c(&k.omega1) + v1;
    let phi_dot2 = c(&k.omega2) + v3;
    let delta = (q0 + rb1 * q1 - rho1 * s1) - (q2 + rb2 * q3 - rho2 * s2) - c(e);
    let delta_dot =
        (v0 + rb1 * v1 - rho1 * phi_dot1 * c1) - (v2 + rb2 * v3 - rho2 * phi_dot2 * c2) - c(e_dot);
    let b = c(&k.b);
    let contact = V::select(delta.gt(b), V::splat(1.0), (-b).gt(delta));
    let f = (delta - b).max0() + (delta + b).min0();
    let cm = V::select(contact, c(&k.cm), c(&k.cm_gap));
    let mut fm = cm * delta_dot + c(km) * f;
    if k.any_cubic() {
        fm = fm + c(&k.k_cubic) * delta * delta * delta;
    }
    let (m1, m2, g) = (c(&k.m1), c(&k.m2), c(&k.g));
    let p1 = -c(&k.cs1) * v0 - c(&k.ks1) * q0 - fm - m1 * g;
    let p2 = -c(&k.cs2) * v2 - c(&k.ks2) * q2 + fm - m2 * g;
    let rc1 = rho1 * c1;
    let rc2 = rho2 * c2;
    let grav = c(&k.gravity_at_g);
    let grav_t1 = grav * m1 * g * rc1;
    let grav_t2 = grav * m2 * g * rc2;
    let th1 =
        (c(torque_drive) - c(&k.ct1) * v1 - c(&k.kt1) * q1 - (rb1 - rc1) * fm + grav_t1 + rc1 * p1)
            * c(&k.inv_j1);
    let th2 =
        (-c(torque_load) - c(&k.ct2) * v3 - c(&k.kt2) * q3 + (rb2 - rc2) * fm + grav_t2 + rc2 * p2)
            * c(&k.inv_j2);
    let y1 = p1 * c(&k.inv_m1) + rc1 * th1 - rho1 * s1 * phi_dot1 * phi_dot1;
    let y2 = p2 * c(&k.inv_m2) + rc2 * th2 - rho2 * s2 * phi_dot2 * phi_dot2;
    let lat = c(&k.lateral);
    accel[0] = (lat * y1).0;
    accel[1] = th1.0;
    accel[2] = (lat * y2).0;
    accel[3] = th2.0;
    *out_delta = delta.0;
    *out_delta_dot = delta_dot.0;
    *out_fm = fm.0;
    *in_contact = contact.0;
}

/// Accelerations and mesh quantities at `state`, with library trigonometry.
#[derive(Debug, Clone, Copy)]
pub struct ExactEvaluation<const L: usize> {
    pub accel: [[f64; L]; 4],
    pub delta: [f64; L],
    pub delta_dot: [f64; L],
    pub mesh_force: [f64; L],
    /// k_m(t) [N/m].
    pub mesh_stiffness: [f64; L],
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
    let (mut rotor_sin, mut rotor_cos) = ([0.0; L], [0.0; L]);
    for l in 0..L {
        let t = state.t[l];
        let (se, ce) = (k.omega_mesh[l] * t + k.phie[l]).sin_cos();
        (rotor_sin[l], rotor_cos[l]) = (se, ce);
        e[l] = k.e0[l] + k.er[l] * se;
        e_dot[l] = k.er[l] * k.omega_mesh[l] * ce;
        td[l] = k.tdm[l] + k.tdr[l] * (k.omega1[l] * t + k.phid[l]).sin();
        tl[l] = k.tlm[l] + k.tlr[l] * (k.omega2[l] * t + k.phil[l]).sin();
        (s1[l], c1[l]) = (k.omega1[l] * t + k.phase1[l] + state.q[1][l]).sin_cos();
        (s2[l], c2[l]) = (k.omega2[l] * t + k.phase2[l] + state.q[3][l]).sin_cos();
    }
    let mut km = k.km;
    if k.any_mesh_varies() {
        mesh_terms(
            k, &state.t, &rotor_sin, &rotor_cos, &mut km, &mut e, &mut e_dot,
        );
    }
    let mut accel = [[0.0; L]; 4];
    let (mut d, mut dd, mut fm, mut ic) = ([0.0; L], [0.0; L], [0.0; L], [0.0f64; L]);
    evaluate(
        k, &km, &e, &e_dot, &td, &tl, &s1, &c1, &s2, &c2, &state.q, &state.v, &mut accel, &mut d,
        &mut dd, &mut fm, &mut ic,
    );
    ExactEvaluation {
        accel,
        delta: d,
        delta_dot: dd,
        mesh_force: fm,
        mesh_stiffness: km,
        angles: (s1, c1, s2, c2),
    }
}

/// Solver state of L lockstep Newmark runs: reusable, separate from the model.
#[derive(Debug, Clone)]
// Aligned so that every [f64; 8] field starts a cache line (no split vector loads).
#[repr(C, align(64))]
pub struct NewmarkLanes<const L: usize> {
    pub dt: [f64; L],
    /// Newton matrix factors (see [`NewtonFactors`]), [coordinate][lane].
    d_inv: [[f64; L]; 4],
    w: [[f64; L]; 4],
    h: [[[f64; L]; 4]; 2],
    /// D⁻¹ M⁻¹ w and wᵀ D⁻¹ M⁻¹ w: with them the in-contact h of a varying stiffness is
    /// κ·mesh_dir / (1 + κ·mesh_gain), κ = β dt² k_m(t) + γ dt c_m, one division a step.
    mesh_dir: [[f64; L]; 4],
    mesh_gain: [f64; L],
    /// The in-contact h of a rectangular wave's low and high stiffness.
    h_rect: [[[f64; L]; 4]; 2],
    /// k_m at the last step [N/m] (the tangent kernel's Jacobian reads it).
    pub(crate) mesh_stiffness: [f64; L],
    /// δ at the last step [m] (a cubic spring's Newton slope).
    last_delta: [f64; L],
    /// The lanes' time-varying mesh terms in vector form.
    mesh_lanes: mesh_lanes::MeshLanes<L>,
    /// β dt² / tolerance per coordinate: |Δa_i| times this is the correction in units of TOL.
    inv_tol: [[f64; L]; 4],
    /// 1 / contraction bound: the largest correction (in units of TOL) whose remaining error is
    /// still below TOL, valid while the correction cannot cross a contact boundary.
    accept_far: [f64; L],
    /// Distance of δ from ±b [m] beyond which a correction of `accept_far` cannot cross it.
    boundary_margin: [f64; L],
    accel: [[f64; L]; 4],
    accel_prev: [[f64; L]; 4],
    accel_prev2: [[f64; L]; 4],
    mesh: RotorLanes<L>,
    drive: RotorLanes<L>,
    load: RotorLanes<L>,
    /// sin/cos of φ1, φ2 at the current step.
    phi1: ([f64; L], [f64; L]),
    phi2: ([f64; L], [f64; L]),
    /// Steps since each lane was (re)loaded: the re-synchronisation clock of that lane.
    steps: [u64; L],
    /// Forces the contraction bound (1 = accept only corrections below TOL); for checks.
    contraction_override: Option<f64>,
}

/// A lane's run between two steps, apart from its state: what [`NewmarkLanes::continue_lane`]
/// needs to go on with it in another batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneContinuation {
    /// a_n, a_{n-1}, a_{n-2} (the quadratic predictor's history).
    accel: [[f64; 4]; 3],
    /// sin/cos of the mesh, drive and load phases.
    rotors: [(f64, f64); 3],
    /// sin/cos of φ1, φ2.
    phi: [(f64, f64); 2],
    /// Steps since the lane was loaded (its re-synchronisation clock).
    steps: u64,
    /// δ of the last step.
    last_delta: f64,
}

impl<const L: usize> NewmarkLanes<L> {
    /// Sets up the runs of `models` from `state` with steps `dt`.
    pub fn new(models: &ModelLanes<L>, dt: [f64; L], state: &StateLanes<L>) -> Self {
        let mut s = NewmarkLanes {
            dt,
            d_inv: [[0.0; L]; 4],
            w: [[0.0; L]; 4],
            h: [[[0.0; L]; 4]; 2],
            mesh_dir: [[0.0; L]; 4],
            h_rect: [[[0.0; L]; 4]; 2],
            mesh_gain: [0.0; L],
            mesh_stiffness: models.km,
            last_delta: [0.0; L],
            mesh_lanes: mesh_lanes::MeshLanes::new(),
            inv_tol: [[0.0; L]; 4],
            accept_far: [1.0; L],
            boundary_margin: [0.0; L],
            contraction_override: None,
            accel: [[0.0; L]; 4],
            accel_prev: [[0.0; L]; 4],
            accel_prev2: [[0.0; L]; 4],
            mesh: RotorLanes::new(&models.omega_mesh, &models.phie, &state.t, &dt),
            drive: RotorLanes::new(&models.omega1, &models.phid, &state.t, &dt),
            load: RotorLanes::new(&models.omega2, &models.phil, &state.t, &dt),
            phi1: ([0.0; L], [0.0; L]),
            phi2: ([0.0; L], [0.0; L]),
            steps: [0; L],
        };
        for l in 0..L {
            s.set_newton_lane(models, l);
        }
        s.restart(models, state, &[true; L]);
        s
    }

    /// Newton factors and tolerances of lane l from its constants and step.
    fn set_newton_lane(&mut self, models: &ModelLanes<L>, l: usize) {
        let dt = self.dt[l];
        let f = NewtonFactors::of(&models.lane(l), dt);
        let JacobianParts { minv, .. } = JacobianParts::of(&models.lane(l));
        let mut gain = 0.0;
        for i in 0..4 {
            self.d_inv[i][l] = f.d_inv[i];
            self.w[i][l] = f.w[i];
            self.h[0][i][l] = f.h[0][i];
            self.h[1][i][l] = f.h[1][i];
            self.mesh_dir[i][l] = f.d_inv[i] * minv[i] * f.w[i];
            gain += f.w[i] * self.mesh_dir[i][l];
        }
        self.mesh_gain[l] = gain;
        self.mesh_lanes.load_lane(l, models);
        let (low, high) = self.mesh_lanes.rect_levels(l);
        let (bdt2, gdt) = (BETA * dt * dt, GAMMA * dt);
        for (level, rel) in [low, high].into_iter().enumerate() {
            // The same arithmetic as the step's factor of a varying stiffness.
            let kappa = bdt2 * (models.km[l] * rel) + gdt * models.cm[l];
            let scale = kappa / (1.0 + kappa * gain);
            for i in 0..4 {
                self.h_rect[level][i][l] = scale * self.mesh_dir[i][l];
            }
        }
        // TOL on displacements, θ via the base radius: far below any physical scale.
        let bdt2 = BETA * dt * dt;
        self.inv_tol[0][l] = bdt2 / TOL;
        self.inv_tol[1][l] = bdt2 * models.rb1[l] / TOL;
        self.inv_tol[2][l] = bdt2 / TOL;
        self.inv_tol[3][l] = bdt2 * models.rb2[l] / TOL;
        let (r1, r2) = (
            models.rho1[l] / models.rb1[l],
            models.rho2[l] / models.rb2[l],
        );
        // A cubic spring makes the Newton matrix approximate: only the textbook rule is safe.
        let bound = self.contraction_override.unwrap_or_else(|| {
            if models.k_cubic[l] != 0.0 {
                1.0
            } else {
                contraction_bound(r1, r2)
            }
        });
        self.accept_far[l] = 1.0 / bound;
        // |Δδ| ≤ Σ |∂δ/∂q_i| β dt² |Δa_i| ≤ (4 + ρ1/rb1 + ρ2/rb2) · TOL / bound.
        self.boundary_margin[l] = (4.0 + r1.abs() + r2.abs()) * TOL / bound;
    }

    /// Back to the contraction bound of each lane's own constants.
    pub fn reset_contraction_bound(&mut self, models: &ModelLanes<L>) {
        self.contraction_override = None;
        for l in 0..L {
            self.set_newton_lane(models, l);
        }
    }

    /// Replaces the contraction bound of every lane (1.0: stop only when the correction itself
    /// is below TOL, the textbook criterion). For checks of the default bound.
    pub fn set_contraction_bound(&mut self, models: &ModelLanes<L>, bound: f64) {
        self.contraction_override = Some(bound.clamp(f64::MIN_POSITIVE, 1.0));
        for l in 0..L {
            self.set_newton_lane(models, l);
        }
    }

    /// Puts a new case into lane l: its constants (already written into lane l of `models`), its
    /// step and its initial state (already in lane l of `state`).
    pub fn load_lane(&mut self, models: &ModelLanes<L>, l: usize, dt: f64, state: &StateLanes<L>) {
        self.dt[l] = dt;
        self.set_newton_lane(models, l);
        let t = state.t[l];
        self.mesh
            .load_lane(l, models.omega_mesh[l], models.phie[l], t, dt);
        self.drive
            .load_lane(l, models.omega1[l], models.phid[l], t, dt);
        self.load
            .load_lane(l, models.omega2[l], models.phil[l], t, dt);
        self.steps[l] = 0;
        let mut which = [false; L];
        which[l] = true;
        self.restart(models, state, &which);
    }

    /// What lane l's next step needs besides its state: predictor history, rotated
    /// trigonometry and re-synchronisation clock.
    pub fn continuation(&self, l: usize) -> LaneContinuation {
        let hist = |a: &[[f64; L]; 4]| std::array::from_fn(|i| a[i][l]);
        LaneContinuation {
            accel: [
                hist(&self.accel),
                hist(&self.accel_prev),
                hist(&self.accel_prev2),
            ],
            rotors: [&self.mesh, &self.drive, &self.load].map(|r| (r.sin[l], r.cos[l])),
            phi: [
                (self.phi1.0[l], self.phi1.1[l]),
                (self.phi2.0[l], self.phi2.1[l]),
            ],
            steps: self.steps[l],
            last_delta: self.last_delta[l],
        }
    }

    /// Puts a run taken from another batch into lane l: its constants (already in lane l of
    /// `models`), its step, its state (already in lane l of `state`) and its
    /// [`Self::continuation`]. The run goes on bit for bit as if it had not moved.
    pub fn continue_lane(
        &mut self,
        models: &ModelLanes<L>,
        l: usize,
        dt: f64,
        state: &StateLanes<L>,
        c: &LaneContinuation,
    ) {
        self.load_lane(models, l, dt, state);
        for i in 0..4 {
            self.accel[i][l] = c.accel[0][i];
            self.accel_prev[i][l] = c.accel[1][i];
            self.accel_prev2[i][l] = c.accel[2][i];
        }
        for (r, (s, co)) in [&mut self.mesh, &mut self.drive, &mut self.load]
            .into_iter()
            .zip(c.rotors)
        {
            (r.sin[l], r.cos[l]) = (s, co);
        }
        (self.phi1.0[l], self.phi1.1[l]) = c.phi[0];
        (self.phi2.0[l], self.phi2.1[l]) = c.phi[1];
        self.steps[l] = c.steps;
        self.last_delta[l] = c.last_delta;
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
                    // History = accel makes the extrapolating predictor plain (3a − 3a + a = a
                    // exactly).
                    self.accel[i][l] = a[i][l];
                    self.accel_prev[i][l] = a[i][l];
                    self.accel_prev2[i][l] = a[i][l];
                }
                self.last_delta[l] = exact.delta[l];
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

    /// Library sin/cos of φ1, φ2 for the lanes in `which` (out of line: once every RESYNC steps).
    #[cold]
    #[inline(never)]
    fn resync_phases(&mut self, k: &ModelLanes<L>, s: &StateLanes<L>, which: &[bool; L]) {
        for l in 0..L {
            if which[l] {
                (self.phi1.0[l], self.phi1.1[l]) =
                    (k.omega1[l] * s.t[l] + k.phase1[l] + s.q[1][l]).sin_cos();
                (self.phi2.0[l], self.phi2.1[l]) =
                    (k.omega2[l] * s.t[l] + k.phase2[l] + s.q[3][l]).sin_cos();
            }
        }
    }

    /// Advances every lane by its dt.
    #[inline(always)]
    pub fn step(&mut self, k: &ModelLanes<L>, s: &mut StateLanes<L>) -> StepReport<L> {
        let c = V::of;
        let mut resync = [false; L];
        let mut any_resync = false;
        for l in 0..L {
            self.steps[l] += 1;
            resync[l] = self.steps[l].is_multiple_of(RESYNC);
            any_resync |= resync[l];
        }
        let resync_lanes = if any_resync { Some(&resync) } else { None };
        let dt = c(&self.dt);
        let t_new = c(&s.t) + dt;
        self.mesh
            .advance(&k.omega_mesh, &k.phie, &t_new.0, resync_lanes);
        self.drive
            .advance(&k.omega1, &k.phid, &t_new.0, resync_lanes);
        self.load
            .advance(&k.omega2, &k.phil, &t_new.0, resync_lanes);
        let mut e = (c(&k.e0) + c(&k.er) * c(&self.mesh.sin)).0;
        let mut e_dot = (c(&k.er) * c(&k.omega_mesh) * c(&self.mesh.cos)).0;
        let mut km = k.km;
        let mut zone = V::splat(0.0);
        let mesh_varies = self.mesh_lanes.any();
        if mesh_varies {
            // ψ from the mesh rotor turned back by φ_e − ψ₀; its cycles from t exactly.
            let (rs, rc) = (c(&k.mesh_rotation_sin), c(&k.mesh_rotation_cos));
            let (ms, mc) = (c(&self.mesh.sin), c(&self.mesh.cos));
            let cycles = (c(&k.omega_mesh) * t_new + c(&k.mesh_phase0))
                * V::splat(0.5 * std::f64::consts::FRAC_1_PI);
            zone = self.mesh_lanes.evaluate(
                &k.km,
                &k.omega_mesh,
                cycles,
                || (ms * rc - mc * rs, mc * rc + ms * rs),
                &mut km,
                &mut e,
                &mut e_dot,
            );
        }
        self.mesh_stiffness = km;
        let cubic = k.any_cubic();
        // The in-contact Newton factor of this step's stiffness (the stored one where it is
        // constant, so those lanes compute what they always did); a cubic spring's slope
        // 3 k₃ δ² is taken at the last step's δ.
        // (Arrays written out, not `array::from_fn`: its closures stay calls in this step.)
        let h_contact: [V<L>; 4] = if mesh_varies && !cubic && self.mesh_lanes.rectangular_only() {
            // Two stiffness levels a lane: their two factors, chosen by the zone.
            let varies = c(&k.mesh_varies);
            let h = |i: usize| {
                V::select(
                    zone,
                    c(&self.h_rect[1][i]),
                    V::select(varies, c(&self.h_rect[0][i]), c(&self.h[1][i])),
                )
            };
            [h(0), h(1), h(2), h(3)]
        } else if mesh_varies || cubic {
            let d_last = c(&self.last_delta);
            let slope = c(&km) + V::splat(3.0) * c(&k.k_cubic) * d_last * d_last;
            let kappa = V::splat(BETA) * c(&self.dt) * c(&self.dt) * slope
                + V::splat(GAMMA) * c(&self.dt) * c(&k.cm);
            let scale = kappa / (V::splat(1.0) + kappa * c(&self.mesh_gain));
            let varies = c(&k.mesh_varies) + c(&k.k_cubic).abs();
            let h = |i: usize| V::select(varies, scale * c(&self.mesh_dir[i]), c(&self.h[1][i]));
            [h(0), h(1), h(2), h(3)]
        } else {
            let h = |i: usize| c(&self.h[1][i]);
            [h(0), h(1), h(2), h(3)]
        };
        let (e, e_dot) = (V(e), V(e_dot));
        let td = c(&k.tdm) + c(&k.tdr) * c(&self.drive.sin);
        let tl = c(&k.tlm) + c(&k.tlr) * c(&self.load.sin);
        let bdt2 = V::splat(BETA) * dt * dt;
        let gdt = V::splat(GAMMA) * dt;
        let dt2_half = dt * dt * V::splat(0.5 - BETA);
        let dt_1g = dt * V::splat(1.0 - GAMMA);
        let mut q_base = [V::splat(0.0); 4];
        let mut v_base = [V::splat(0.0); 4];
        let mut a = [V::splat(0.0); 4];
        for i in 0..4 {
            let acc = c(&self.accel[i]);
            q_base[i] = c(&s.q[i]) + dt * c(&s.v[i]) + dt2_half * acc;
            v_base[i] = c(&s.v[i]) + dt_1g * acc;
            // Predictor: quadratic extrapolation of the acceleration from the last three steps.
            a[i] = V::splat(3.0) * (acc - c(&self.accel_prev[i])) + c(&self.accel_prev2[i]);
        }
        let q_old1 = c(&s.q[1]);
        let q_old3 = c(&s.q[3]);
        let mut q = [V::splat(0.0); 4];
        let mut v = [V::splat(0.0); 4];
        let mut ev = [[0.0; L]; 4];
        let (mut d, mut dd, mut fm, mut ic) = ([0.0; L], [0.0; L], [0.0; L], [0.0f64; L]);
        let mut rep_delta = V::splat(0.0);
        let mut rep_delta_dot = V::splat(0.0);
        let mut rep_fm = V::splat(0.0);
        // Masks are 1/0 lanes so that every operation below is one vector instruction.
        let mut active = V::splat(1.0);
        let mut iters = V::splat(0.0);
        let mut iterations = 0u32;
        // Trigonometry: the full small-angle rotation at the predictor, then a first-order
        // update for the Newton corrections (|ε| < 1e-9 rad, so the ε²/2 term is < 1e-18).
        let th_p1 = q_base[1] + bdt2 * a[1];
        let th_p3 = q_base[3] + bdt2 * a[3];
        let pred = {
            let x1 = c(&k.omega1) * dt + (th_p1 - q_old1);
            let x2 = c(&k.omega2) * dt + (th_p3 - q_old3);
            let (ds1, dc1) = sin_cos_lanes(&x1.0);
            let (ds2, dc2) = sin_cos_lanes(&x2.0);
            let (ps1, pc1, ps2, pc2) = (
                c(&self.phi1.0),
                c(&self.phi1.1),
                c(&self.phi2.0),
                c(&self.phi2.1),
            );
            let (ds1, dc1, ds2, dc2) = (c(&ds1), c(&dc1), c(&ds2), c(&dc2));
            (
                ps1 * dc1 + pc1 * ds1,
                pc1 * dc1 - ps1 * ds1,
                ps2 * dc2 + pc2 * ds2,
                pc2 * dc2 - ps2 * ds2,
            )
        };
        loop {
            for i in 0..4 {
                q[i] = q_base[i] + bdt2 * a[i];
                v[i] = v_base[i] + gdt * a[i];
            }
            let (s1, c1, s2, c2) = rotate_first_order(&pred, th_p1, th_p3, q[1], q[3]);
            let qa = [q[0].0, q[1].0, q[2].0, q[3].0];
            let va = [v[0].0, v[1].0, v[2].0, v[3].0];
            evaluate(
                k, &km, &e.0, &e_dot.0, &td.0, &tl.0, &s1.0, &c1.0, &s2.0, &c2.0, &qa, &va,
                &mut ev, &mut d, &mut dd, &mut fm, &mut ic,
            );
            iterations += 1;
            let r = [
                a[0] - c(&ev[0]),
                a[1] - c(&ev[1]),
                a[2] - c(&ev[2]),
                a[3] - c(&ev[3]),
            ];
            let contact = c(&ic);
            // Δa = S⁻¹ r with S = D + u wᵀ of the lane's contact state (Sherman–Morrison).
            let g: [V<L>; 4] = std::array::from_fn(|i| c(&self.d_inv[i]) * r[i]);
            let wg = c(&self.w[0]) * g[0]
                + c(&self.w[1]) * g[1]
                + c(&self.w[2]) * g[2]
                + c(&self.w[3]) * g[3];
            // The error left after this correction is at most the contraction bound times it,
            // unless the correction can cross a contact boundary: there only a correction below
            // TOL ends the iteration.
            let accept = acceptance(
                c(&d),
                c(&k.b),
                c(&self.boundary_margin),
                c(&self.accept_far),
            );
            let mut converged = V::splat(1.0);
            let mut da = [V::splat(0.0); 4];
            for i in 0..4 {
                let h = V::select(contact, h_contact[i], c(&self.h[0][i]));
                da[i] = g[i] - h * wg;
                converged = converged * accept.ge((c(&self.inv_tol[i]) * da[i]).abs());
            }
            for i in 0..4 {
                a[i] = V::select(active, a[i] - da[i], a[i]);
            }
            rep_delta = V::select(active, c(&d), rep_delta);
            rep_delta_dot = V::select(active, c(&dd), rep_delta_dot);
            rep_fm = V::select(active, c(&fm), rep_fm);
            iters = iters + active;
            active = active * (V::splat(1.0) - converged);
            let done = active.0.iter().fold(true, |all, &x| all & (x == 0.0));
            if done || iterations >= MAX_ITERATIONS {
                break;
            }
        }
        // Final positions from the corrected acceleration. δ, δ' and F_m are those of the last
        // evaluation: within (4 + Σρ/rb)·TOL/bound (≈ 4e-9 m) of the new state's far from ±b,
        // within ~4·TOL near ±b, where only the textbook rule applies. (Re-evaluating them at the
        // new state is exact but costs the AVX-512 step 40–70 % with LLVM's vectoriser.)
        for i in 0..4 {
            q[i] = q_base[i] + bdt2 * a[i];
            v[i] = v_base[i] + gdt * a[i];
        }
        let (s1, c1, s2, c2) = rotate_first_order(&pred, th_p1, th_p3, q[1], q[3]);
        s.t = t_new.0;
        s.q = [q[0].0, q[1].0, q[2].0, q[3].0];
        s.v = [v[0].0, v[1].0, v[2].0, v[3].0];
        self.phi1 = (s1.0, c1.0);
        self.phi2 = (s2.0, c2.0);
        if any_resync {
            self.resync_phases(k, s, &resync);
        }
        self.accel_prev2 = self.accel_prev;
        self.accel_prev = self.accel;
        self.accel = [a[0].0, a[1].0, a[2].0, a[3].0];
        self.last_delta = rep_delta.0;
        StepReport {
            delta: rep_delta.0,
            delta_dot: rep_delta_dot.0,
            mesh_force: rep_fm.0,
            iterations: iters.0.map(|x| x as u32),
            unconverged: active.0.map(|x| x != 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{LateralTorsionalModel, TorsionalModel};
    use crate::params::Params;

    /// The longer polynomials of the oscillators' larger steps against the library, to 2 ulp,
    /// and the short ones unchanged below 0.03 (their lanes do not depend on their neighbours).
    #[test]
    fn sin_cos_lanes_match_the_library_up_to_the_medium_angle() {
        let ulp = |a: f64, b: f64| (a - b).abs() / f64::EPSILON / b.abs().max(1e-300);
        for i in 0..=1000 {
            let x = -0.25 + 0.5 * i as f64 / 1000.0;
            let (s, c) = sin_cos_lanes(&[x, 0.001, 0.3, x]);
            let (ls, lc) = x.sin_cos();
            assert!(
                ulp(s[0], ls) <= 2.0 && ulp(c[0], lc) <= 2.0,
                "{x}: {s:?} {c:?}"
            );
            assert_eq!((s[0], c[0]), (s[3], c[3]));
            let (small_s, small_c) = sin_cos_lanes(&[0.001; 4]);
            assert_eq!((s[1], c[1]), (small_s[0], small_c[0]));
            assert_eq!((s[2], c[2]), 0.3f64.sin_cos());
        }
    }

    /// Solves S x = r by Gaussian elimination with partial pivoting (the reference).
    fn gauss_solve(mut s: crate::model::Mat4, mut r: [f64; 4]) -> [f64; 4] {
        for col in 0..4 {
            let p = (col..4)
                .max_by(|&i, &j| s[i][col].abs().total_cmp(&s[j][col].abs()))
                .unwrap();
            s.swap(col, p);
            r.swap(col, p);
            for i in col + 1..4 {
                let f = s[i][col] / s[col][col];
                for j in col..4 {
                    s[i][j] -= f * s[col][j];
                }
                r[i] -= f * r[col];
            }
        }
        let mut x = [0.0; 4];
        for i in (0..4).rev() {
            let tail: f64 = (i + 1..4).map(|j| s[i][j] * x[j]).sum();
            x[i] = (r[i] - tail) / s[i][i];
        }
        x
    }

    /// Near a contact boundary only the textbook rule (1) applies; NaN never gets the bound.
    #[test]
    fn acceptance_falls_back_near_the_boundary() {
        let b = 5e-5;
        let margin = 4e-9;
        let deltas = [
            b + 1e-9,
            -b - 3e-9,
            b - 2e-9,
            b + 1e-8,
            0.0,
            -2.0 * b,
            f64::NAN,
            b,
        ];
        let got = acceptance(V(deltas), V::splat(b), V::splat(margin), V::splat(94.0));
        assert_eq!(got.0, [1.0, 1.0, 1.0, 94.0, 94.0, 94.0, 1.0, 1.0]);
    }

    /// The factored Newton solve equals a dense solve of the full matrix, in both contact states,
    /// for the 4-DOF and the torsional model, at the sweep step and at a step where the mesh term
    /// dominates the matrix.
    #[test]
    fn sherman_morrison_solve_matches_dense_solve() {
        let p = Params::default_set();
        let lanes = [
            LateralTorsionalModel::new(&p, 3000.0).kernel_constants(),
            TorsionalModel::new(&p, 3000.0).kernel_constants(),
        ];
        let r = [3.0e3, -7.0e5, 1.0e3, 2.0e5];
        for k in &lanes {
            for dt in [2.5e-7, 1e-5] {
                let f = NewtonFactors::of(k, dt);
                let full = NewtonFactors::matrices(k, dt);
                for c in 0..2 {
                    let want = gauss_solve(full[c], r);
                    let got = f.solve(c, r);
                    for i in 0..4 {
                        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                        assert!(
                            (got[i] - want[i]).abs() <= 1e-12 * scale,
                            "dt {dt}, state {c}, row {i}: {} vs {}",
                            got[i],
                            want[i]
                        );
                    }
                }
            }
        }
    }
}
