//! Equations of motion: the 4-DOF lateral-torsional gear pair and the paper's 2-DOF torsional
//! reference model (Eq. 16). See `docs/MODEL.md` for the derivation.
//!
//! Coordinates q = [y1, θ1, y2, θ2] (m, rad, m, rad), velocities v = q̇. Both models share this
//! layout; the 2-DOF model keeps y1 = y2 = 0.

mod jacobian;
mod scales;
use crate::mesh::{ErrorHarmonics, StiffnessShape};
use crate::params::{Params, Support};
pub use scales::{divergence_bound, length_scale, mesh_mode_estimate};

/// Contact state of the tooth pair, from the mesh deflection δ and the half backlash b.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Contact {
    /// δ > b: the drive flanks are in contact.
    Drive,
    /// |δ| ≤ b: the teeth are apart, inside the backlash gap.
    Separated,
    /// δ < −b: the back flanks are in contact.
    Back,
}

impl Contact {
    pub fn of(delta: f64, b: f64) -> Contact {
        if delta > b {
            Contact::Drive
        } else if delta < -b {
            Contact::Back
        } else {
            Contact::Separated
        }
    }

    /// The backlash function f(δ) continued smoothly from this branch.
    #[inline(always)]
    pub fn stiffness_deflection(self, delta: f64, b: f64) -> f64 {
        match self {
            Contact::Drive => delta - b,
            Contact::Separated => 0.0,
            Contact::Back => delta + b,
        }
    }

    pub fn in_contact(self) -> bool {
        self != Contact::Separated
    }
}

/// Time-dependent excitation, evaluated once per instant.
#[derive(Debug, Clone, Copy)]
pub struct Excitation {
    /// Static transmission error e(t) [m] and its rate ė(t) [m/s].
    pub e: f64,
    pub e_dot: f64,
    /// Driving torque T_d(t) and load torque T_l(t) [N m].
    pub torque_drive: f64,
    pub torque_load: f64,
    /// Mesh stiffness relative to its mean, k_m(t)/k̄ [-] (1 for a constant stiffness).
    pub stiffness_rel: f64,
}

/// Harmonic forcing: transmission error at ω_e = z1 ω1 and its harmonics, torque fluctuations at
/// ω1 and ω2, and the mesh stiffness over the mesh cycle.
#[derive(Debug, Clone, Copy)]
pub struct Forcing {
    pub e0: f64,
    pub er: f64,
    pub omega_mesh: f64,
    pub phie: f64,
    pub tdm: f64,
    pub tdr: f64,
    pub omega1: f64,
    pub phid: f64,
    pub tlm: f64,
    pub tlr: f64,
    pub omega2: f64,
    pub phil: f64,
    /// Phase offsets of the gear rotations [rad]: φ_i = ω_i t + phase_i + θ_i (zero unless a run
    /// continues from another speed, see [`Forcing::continued_at`]).
    pub phase1: f64,
    pub phase2: f64,
    /// Mesh phase at t = 0 [rad]: ψ = ω_e t + ψ₀ (one cycle per tooth passing). The stiffness and
    /// the transmission error's harmonics 2, 3, … are functions of ψ; harmonic 1 keeps `phie`.
    pub mesh_phase0: f64,
    pub stiffness: StiffnessShape,
    pub error_harmonics: ErrorHarmonics,
}

impl Forcing {
    pub fn new(p: &Params, omega1: f64) -> Forcing {
        let omega2 = omega1 * p.gear.z1 as f64 / p.gear.z2 as f64;
        Forcing {
            e0: p.mesh.e0,
            er: p.mesh.er,
            omega_mesh: p.gear.z1 as f64 * omega1,
            phie: p.mesh.phie,
            tdm: p.load.tdm,
            tdr: p.load.tdr,
            omega1,
            phid: p.load.phid,
            tlm: p.load.tlm,
            tlr: p.load.tlr,
            omega2,
            phil: p.load.phil,
            phase1: 0.0,
            phase2: 0.0,
            mesh_phase0: 0.0,
            stiffness: p.stiffness_shape(),
            error_harmonics: p.error_harmonics(),
        }
    }

    /// Whether the mesh stiffness or the transmission error has more than the paper's terms.
    #[inline]
    pub fn mesh_varies(&self) -> bool {
        !self.stiffness.is_constant() || !self.error_harmonics.is_empty()
    }

    /// The forcing of `next` (new speed or parameters) re-phased so that, with the time origin
    /// moved to `t_switch`, every phase (gear angles, tooth passing, torques) continues without
    /// a jump: how a speed change continues a running simulation.
    pub fn continued_at(&self, t_switch: f64, next: &Forcing) -> Forcing {
        let wrap = |x: f64| x.rem_euclid(2.0 * std::f64::consts::PI);
        Forcing {
            phie: wrap(self.omega_mesh * t_switch + self.phie) + (next.phie - self.phie),
            phid: wrap(self.omega1 * t_switch + self.phid) + (next.phid - self.phid),
            phil: wrap(self.omega2 * t_switch + self.phil) + (next.phil - self.phil),
            phase1: wrap(self.omega1 * t_switch + self.phase1),
            phase2: wrap(self.omega2 * t_switch + self.phase2),
            mesh_phase0: wrap(self.omega_mesh * t_switch + self.mesh_phase0),
            ..*next
        }
    }

    #[inline]
    pub fn at(&self, t: f64) -> Excitation {
        let (se, ce) = (self.omega_mesh * t + self.phie).sin_cos();
        let sd = (self.omega1 * t + self.phid).sin();
        let sl = (self.omega2 * t + self.phil).sin();
        let mut ex = self.from_trig(se, ce, sd, sl);
        if self.mesh_varies() {
            let psi = self.omega_mesh * t + self.mesh_phase0;
            let (sp, cp) = psi.sin_cos();
            let cycles = psi * (0.5 * std::f64::consts::FRAC_1_PI);
            ex.stiffness_rel = self.stiffness.relative_trig(cycles, sp, cp);
            let (e, de_dpsi) = self.error_harmonics.value_and_slope(sp, cp);
            ex.e += e;
            ex.e_dot += self.omega_mesh * de_dpsi;
        }
        ex
    }

    /// Excitation from the sines/cosines of the three forcing phases (for fast recurrences).
    #[inline(always)]
    pub fn from_trig(
        &self,
        sin_mesh: f64,
        cos_mesh: f64,
        sin_drive: f64,
        sin_load: f64,
    ) -> Excitation {
        Excitation {
            e: self.e0 + self.er * sin_mesh,
            e_dot: self.er * self.omega_mesh * cos_mesh,
            torque_drive: self.tdm + self.tdr * sin_drive,
            torque_load: self.tlm + self.tlr * sin_load,
            stiffness_rel: 1.0,
        }
    }
}

/// sin and cos of the absolute rotation angles φ_i = ω_i t + θ_i.
#[derive(Debug, Clone, Copy)]
pub struct Angles {
    pub sin1: f64,
    pub cos1: f64,
    pub sin2: f64,
    pub cos2: f64,
}

impl Angles {
    #[inline]
    pub fn at(t: f64, q: &[f64; 4], f: &Forcing) -> Angles {
        let (sin1, cos1) = (f.omega1 * t + f.phase1 + q[1]).sin_cos();
        let (sin2, cos2) = (f.omega2 * t + f.phase2 + q[3]).sin_cos();
        Angles {
            sin1,
            cos1,
            sin2,
            cos2,
        }
    }
}

/// Result of one evaluation of the equations of motion.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation {
    /// q̈ = [ÿ1, θ̈1, ÿ2, θ̈2].
    pub accel: [f64; 4],
    /// Mesh deflection δ [m] and its rate δ' [m/s].
    pub delta: f64,
    pub delta_dot: f64,
    /// Dynamic mesh force F_m [N].
    pub mesh_force: f64,
    /// Contact state of δ itself (not of the branch used).
    pub contact: Contact,
}

pub type Mat4 = [[f64; 4]; 4];

/// The Jacobian of the equations of motion: `dq[i][j]` = ∂q̈_i/∂q_j, `dv[i][j]` = ∂q̈_i/∂q̇_j.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Jacobian {
    pub dq: Mat4,
    pub dv: Mat4,
}

/// The scales of a case that the integrators need besides the equations: they come from the
/// parameters once, with the model, so a solver needs nothing but the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelScales {
    /// Length scale of the mesh deflection [m] (adaptive error norm).
    pub length_m: f64,
    /// Base radii [m] (angles in the error norm are lengths on the base circles).
    pub rb_m: [f64; 2],
    /// Mesh-mode frequency estimate [rad/s] (the adaptive method's first step).
    pub mesh_mode_rad_s: f64,
    /// |δ| beyond this [m] counts as diverged.
    pub divergence_bound_m: f64,
}

impl ModelScales {
    pub fn of(p: &Params) -> ModelScales {
        ModelScales {
            length_m: scales::length_scale(p),
            rb_m: [p.gear.rb1, p.gear.rb2],
            mesh_mode_rad_s: scales::mesh_mode_estimate(p),
            divergence_bound_m: scales::divergence_bound(p),
        }
    }
}

/// A gear-pair model in the shared coordinate layout.
pub trait GearDynamics: Send + Sync {
    fn forcing(&self) -> &Forcing;
    /// Half backlash b [m].
    fn backlash(&self) -> f64;
    /// Equations of motion. `branch` fixes the piece of f(δ) to use (event-driven integrators
    /// continue a smooth branch across the boundary); `None` takes the branch from δ.
    fn evaluate(
        &self,
        ex: &Excitation,
        ang: &Angles,
        q: &[f64; 4],
        v: &[f64; 4],
        branch: Option<Contact>,
    ) -> Evaluation;
    /// Mesh deflection δ alone.
    fn mesh_deflection(&self, ex: &Excitation, ang: &Angles, q: &[f64; 4]) -> f64;
    /// Scales of the case for the integrators' norms and divergence check.
    fn scales(&self) -> &ModelScales;

    /// ∂q̈/∂q and ∂q̈/∂q̇ at (t, q, q̇) on the branch `branch` of the backlash function (None:
    /// δ's own). This default takes central differences of [`GearDynamics::evaluate_at`]; the
    /// models override it with the derivative of their equations (checked against it).
    fn jacobian(&self, t: f64, q: &[f64; 4], v: &[f64; 4], branch: Option<Contact>) -> Jacobian {
        let branch = branch.or(Some(self.evaluate_at(t, q, v, None).contact));
        let s = self.scales();
        let q_scale = [
            s.length_m,
            s.length_m / s.rb_m[0],
            s.length_m,
            s.length_m / s.rb_m[1],
        ];
        let mut jac = Jacobian::default();
        for j in 0..4 {
            for which in 0..2 {
                let h = 1e-7 * q_scale[j] * if which == 0 { 1.0 } else { s.mesh_mode_rad_s };
                let (mut qp, mut vp, mut qm, mut vm) = (*q, *v, *q, *v);
                if which == 0 {
                    qp[j] += h;
                    qm[j] -= h;
                } else {
                    vp[j] += h;
                    vm[j] -= h;
                }
                let ep = self.evaluate_at(t, &qp, &vp, branch);
                let em = self.evaluate_at(t, &qm, &vm, branch);
                for i in 0..4 {
                    let d = (ep.accel[i] - em.accel[i]) / (2.0 * h);
                    if which == 0 {
                        jac.dq[i][j] = d;
                    } else {
                        jac.dv[i][j] = d;
                    }
                }
            }
        }
        jac
    }
    /// True for the 4-DOF model (lateral coordinates are live).
    fn has_lateral(&self) -> bool;
    /// The coordinates that move: all four (4-DOF), θ1 and θ2 (2-DOF), θ1 alone (the reduced
    /// oscillators, whose gear 2 is held). Tangent spaces and exponents count these.
    fn live_coordinates(&self) -> [bool; 4] {
        let lat = self.has_lateral();
        [lat, true, lat, true]
    }

    fn omega1(&self) -> f64 {
        self.forcing().omega1
    }
    fn omega2(&self) -> f64 {
        self.forcing().omega2
    }
    /// Full evaluation at time t (exact trigonometry).
    fn evaluate_at(
        &self,
        t: f64,
        q: &[f64; 4],
        v: &[f64; 4],
        branch: Option<Contact>,
    ) -> Evaluation {
        let ex = self.forcing().at(t);
        let ang = Angles::at(t, q, self.forcing());
        self.evaluate(&ex, &ang, q, v, branch)
    }
    fn delta_at(&self, t: f64, q: &[f64; 4]) -> f64 {
        let ex = self.forcing().at(t);
        let ang = Angles::at(t, q, self.forcing());
        self.mesh_deflection(&ex, &ang, q)
    }
}

/// The 4-DOF coupled lateral-torsional model (MODEL.md §2).
#[derive(Debug, Clone)]
pub struct LateralTorsionalModel {
    pub forcing: Forcing,
    pub(crate) scales: ModelScales,
    /// Reciprocal masses and inertias (the hot loop multiplies instead of dividing).
    pub(crate) inv_m1: f64,
    pub(crate) inv_m2: f64,
    pub(crate) inv_j1: f64,
    pub(crate) inv_j2: f64,
    pub(crate) m1: f64,
    pub(crate) m2: f64,
    pub(crate) rb1: f64,
    pub(crate) rb2: f64,
    pub(crate) rho1: f64,
    pub(crate) rho2: f64,
    pub(crate) km: f64,
    pub(crate) cm: f64,
    pub(crate) b: f64,
    pub(crate) ks1: f64,
    pub(crate) ks2: f64,
    pub(crate) kt1: f64,
    pub(crate) kt2: f64,
    pub(crate) cs1: f64,
    pub(crate) cs2: f64,
    pub(crate) ct1: f64,
    pub(crate) ct2: f64,
    pub(crate) g: f64,
    pub(crate) gravity_at_mass_center: bool,
    pub(crate) mesh_damping_in_backlash: bool,
    /// Cubic mesh spring [N/m³]: F_m gains k₃ δ³ (0 for gears; the Duffing oscillator's γ).
    pub(crate) k_cubic: f64,
}

impl LateralTorsionalModel {
    pub fn new(p: &Params, omega1: f64) -> Self {
        Self::supported_by(p, omega1, &p.support)
    }

    /// The model of `p` on the shafts and bearings `support` instead of `p.support` (the
    /// scales stay those of `p`).
    fn supported_by(p: &Params, omega1: f64, support: &Support) -> Self {
        LateralTorsionalModel {
            forcing: Forcing::new(p, omega1),
            scales: ModelScales::of(p),
            inv_m1: 1.0 / p.gear.m1,
            inv_m2: 1.0 / p.gear.m2,
            inv_j1: 1.0 / p.gear.j1,
            inv_j2: 1.0 / p.gear.j2,
            m1: p.gear.m1,
            m2: p.gear.m2,
            rb1: p.gear.rb1,
            rb2: p.gear.rb2,
            rho1: p.gear.rho1,
            rho2: p.gear.rho2,
            km: p.mesh.km,
            cm: p.mesh.cm,
            b: p.mesh.b,
            ks1: support.ks1,
            ks2: support.ks2,
            kt1: support.kt1,
            kt2: support.kt2,
            cs1: support.cs1,
            cs2: support.cs2,
            ct1: support.ct1,
            ct2: support.ct2,
            g: p.load.g,
            gravity_at_mass_center: p.options.gravity_at_mass_center,
            mesh_damping_in_backlash: p.options.mesh_damping_in_backlash,
            k_cubic: 0.0,
        }
    }
}

/// Positions or velocities as the equations see them: live (LATERAL) or with the lateral ones
/// frozen at 0 (the 2-DOF model).
#[inline(always)]
fn lateral_or_frozen<const LATERAL: bool>(x: &[f64; 4]) -> [f64; 4] {
    if LATERAL {
        *x
    } else {
        [0.0, x[1], 0.0, x[3]]
    }
}

/// Mesh force from δ, δ' and the branch; shared by all models.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn mesh_force(
    km: f64,
    k_cubic: f64,
    cm: f64,
    b: f64,
    damping_in_gap: bool,
    delta: f64,
    delta_dot: f64,
    branch: Option<Contact>,
) -> (f64, Contact) {
    let contact = Contact::of(delta, b);
    let piece = branch.unwrap_or(contact);
    let c = if damping_in_gap || piece.in_contact() {
        cm
    } else {
        0.0
    };
    let mut force = c * delta_dot + km * piece.stiffness_deflection(delta, b);
    if k_cubic != 0.0 {
        force += k_cubic * delta * delta * delta;
    }
    (force, contact)
}

impl LateralTorsionalModel {
    /// The same model driven by another (e.g. re-phased) forcing.
    pub fn with_forcing(mut self, forcing: Forcing) -> Self {
        self.forcing = forcing;
        self
    }
}

impl LateralTorsionalModel {
    /// δ, with the lateral coordinates live (LATERAL) or frozen at 0.
    #[inline(always)]
    pub(super) fn deflection<const LATERAL: bool>(
        &self,
        ex: &Excitation,
        ang: &Angles,
        q: &[f64; 4],
    ) -> f64 {
        let q = &lateral_or_frozen::<LATERAL>(q);
        (q[0] + self.rb1 * q[1] - self.rho1 * ang.sin1)
            - (q[2] + self.rb2 * q[3] - self.rho2 * ang.sin2)
            - ex.e
    }

    /// The equations of motion, with the lateral coordinates live (LATERAL) or frozen at 0:
    /// one body for both models, each compiled without the other's branch.
    #[inline(always)]
    pub(super) fn equations<const LATERAL: bool>(
        &self,
        ex: &Excitation,
        ang: &Angles,
        q: &[f64; 4],
        v: &[f64; 4],
        branch: Option<Contact>,
    ) -> Evaluation {
        let (q, v) = (
            &lateral_or_frozen::<LATERAL>(q),
            &lateral_or_frozen::<LATERAL>(v),
        );
        let phi_dot1 = self.forcing.omega1 + v[1];
        let phi_dot2 = self.forcing.omega2 + v[3];
        let delta = self.deflection::<LATERAL>(ex, ang, q);
        let delta_dot = (v[0] + self.rb1 * v[1] - self.rho1 * phi_dot1 * ang.cos1)
            - (v[2] + self.rb2 * v[3] - self.rho2 * phi_dot2 * ang.cos2)
            - ex.e_dot;
        let (fm, contact) = mesh_force(
            self.km * ex.stiffness_rel,
            self.k_cubic,
            self.cm,
            self.b,
            self.mesh_damping_in_backlash,
            delta,
            delta_dot,
            branch,
        );

        // Bearing-side forces on each centre O_i (everything but the inertia coupling).
        let p1 = -self.cs1 * v[0] - self.ks1 * q[0] - fm - self.m1 * self.g;
        let p2 = -self.cs2 * v[2] - self.ks2 * q[2] + fm - self.m2 * self.g;
        let rc1 = self.rho1 * ang.cos1;
        let rc2 = self.rho2 * ang.cos2;
        let (grav_t1, grav_t2) = if self.gravity_at_mass_center {
            (self.m1 * self.g * rc1, self.m2 * self.g * rc2)
        } else {
            (0.0, 0.0)
        };
        let th1 = (ex.torque_drive - self.ct1 * v[1] - self.kt1 * q[1] - (self.rb1 - rc1) * fm
            + grav_t1
            + rc1 * p1)
            * self.inv_j1;
        let th2 = (-ex.torque_load - self.ct2 * v[3] - self.kt2 * q[3]
            + (self.rb2 - rc2) * fm
            + grav_t2
            + rc2 * p2)
            * self.inv_j2;
        let y1 = p1 * self.inv_m1 + rc1 * th1 - self.rho1 * ang.sin1 * phi_dot1 * phi_dot1;
        let y2 = p2 * self.inv_m2 + rc2 * th2 - self.rho2 * ang.sin2 * phi_dot2 * phi_dot2;
        Evaluation {
            accel: if LATERAL {
                [y1, th1, y2, th2]
            } else {
                [0.0, th1, 0.0, th2]
            },
            delta,
            delta_dot,
            mesh_force: fm,
            contact,
        }
    }
}

/// The `GearDynamics` of a model that is the shared body of equations (`self`, or its field
/// `body`) with the lateral coordinates live or frozen: one delegation for both models.
macro_rules! gear_dynamics_of_body {
    ($model:ty, lateral = $lateral:tt $(, body = $body:ident)? $(, live = $live:expr)?) => {
        impl GearDynamics for $model {
            $(fn live_coordinates(&self) -> [bool; 4] {
                $live
            })?
            fn forcing(&self) -> &Forcing {
                &self$(.$body)?.forcing
            }
            fn backlash(&self) -> f64 {
                self$(.$body)?.b
            }
            fn has_lateral(&self) -> bool {
                $lateral
            }

            #[inline(always)]
            fn mesh_deflection(&self, ex: &Excitation, ang: &Angles, q: &[f64; 4]) -> f64 {
                self$(.$body)?.deflection::<$lateral>(ex, ang, q)
            }

            #[inline(always)]
            fn evaluate(
                &self,
                ex: &Excitation,
                ang: &Angles,
                q: &[f64; 4],
                v: &[f64; 4],
                branch: Option<Contact>,
            ) -> Evaluation {
                self$(.$body)?.equations::<$lateral>(ex, ang, q, v, branch)
            }

            fn jacobian(
                &self,
                t: f64,
                q: &[f64; 4],
                v: &[f64; 4],
                branch: Option<Contact>,
            ) -> Jacobian {
                self$(.$body)?.analytic_jacobian::<$lateral>(t, q, v, branch)
            }

            fn scales(&self) -> &ModelScales {
                &self$(.$body)?.scales
            }
        }
    };
}

gear_dynamics_of_body!(LateralTorsionalModel, lateral = true);

/// The paper's 2-DOF purely torsional reference model (Eq. 16): the 4-DOF model with the
/// lateral coordinates frozen at 0, no eccentricity, no shaft springs or dampers and no
/// gravity. One body of equations serves both, as one kernel does.
#[derive(Debug, Clone)]
pub struct TorsionalModel {
    pub(crate) body: LateralTorsionalModel,
}

impl TorsionalModel {
    pub fn new(p: &Params, omega1: f64) -> Self {
        let body = LateralTorsionalModel {
            rho1: 0.0,
            rho2: 0.0,
            g: 0.0,
            gravity_at_mass_center: false,
            ..LateralTorsionalModel::supported_by(p, omega1, &Support::ZERO)
        };
        TorsionalModel { body }
    }

    pub fn with_forcing(self, forcing: Forcing) -> Self {
        TorsionalModel {
            body: self.body.with_forcing(forcing),
        }
    }
}

gear_dynamics_of_body!(TorsionalModel, lateral = false, body = body);

/// A reduced model of `docs/MODEL.md` §8 (Kahraman and Singh's single-DOF gear pair, or the
/// Duffing oscillator), as the gear-pair equations with gear 2 held at its nominal rotation:
/// δ = θ1 − e is the oscillator's x (unit base radius, inertia, mean stiffness).
#[derive(Debug, Clone)]
pub struct OscillatorModel {
    pub(crate) body: LateralTorsionalModel,
}

impl OscillatorModel {
    /// The oscillator of a reduced parameter set (`p.reduced`; a gear pair's set gives the
    /// pinion-against-held-gear form of its own torsional equations).
    pub fn new(p: &Params, omega: f64) -> Self {
        let body = LateralTorsionalModel {
            rho1: 0.0,
            rho2: 0.0,
            g: 0.0,
            gravity_at_mass_center: false,
            inv_j2: 0.0,
            k_cubic: p.reduced.map_or(0.0, |r| r.cubic_stiffness()),
            ..LateralTorsionalModel::supported_by(p, omega, &Support::ZERO)
        };
        OscillatorModel { body }
    }

    pub fn with_forcing(self, forcing: Forcing) -> Self {
        OscillatorModel {
            body: self.body.with_forcing(forcing),
        }
    }
}

gear_dynamics_of_body!(
    OscillatorModel,
    lateral = false,
    body = body,
    live = [false, true, false, false]
);

/// Which model to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ModelKind {
    /// The 4-DOF coupled lateral-torsional model.
    #[cfg_attr(feature = "clap", value(name = "4dof"))]
    #[serde(rename = "4dof")]
    LateralTorsional,
    /// The paper's 2-DOF torsional reference model (Eq. 16).
    #[cfg_attr(feature = "clap", value(name = "2dof"))]
    #[serde(rename = "2dof")]
    Torsional,
    /// Kahraman and Singh's non-dimensional single-DOF gear pair (an `[sdof]` set).
    #[cfg_attr(feature = "clap", value(name = "sdof"))]
    #[serde(rename = "sdof")]
    Sdof,
    /// The Duffing oscillator (a `[duffing]` set), for checking the tool on a known system.
    #[cfg_attr(feature = "clap", value(name = "duffing"))]
    #[serde(rename = "duffing")]
    Duffing,
}

impl ModelKind {
    /// The command-line name: `4dof`, `2dof`, `sdof`, `duffing`.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::LateralTorsional => "4dof",
            ModelKind::Torsional => "2dof",
            ModelKind::Sdof => "sdof",
            ModelKind::Duffing => "duffing",
        }
    }

    /// True for the non-dimensional oscillators (time in 1/ω_n, `omega` is Ω).
    pub fn is_reduced(self) -> bool {
        matches!(self, ModelKind::Sdof | ModelKind::Duffing)
    }

    /// The step a run takes when none is given, at speed `omega`: the paper's 2.5e-7 s for the
    /// gear pairs; for the oscillators (in 1/ω_n) 128 steps a period of the faster of the
    /// forcing Ω and their own frequency 1 (Newmark's period error (2π/128)²/12 = 2e-4).
    pub fn default_dt(self, omega: f64) -> f64 {
        if self.is_reduced() {
            let fastest = if omega.is_finite() {
                omega.max(1.0)
            } else {
                1.0
            };
            std::f64::consts::TAU / (128.0 * fastest)
        } else {
            2.5e-7
        }
    }

    /// The speed a run takes when none is given: 1000 rad/s (gears), Ω = 1 (oscillators).
    pub fn default_omega(self) -> f64 {
        if self.is_reduced() {
            1.0
        } else {
            1000.0
        }
    }

    /// A sweep point's least run length when none is given: 0.1 s (gears); none for the
    /// oscillators, whose run is counted in forcing periods.
    pub fn default_t_min(self) -> f64 {
        if self.is_reduced() {
            0.0
        } else {
            0.1
        }
    }

    /// A sweep point's least run length in forcing (common) periods when none is given.
    pub fn default_periods(self) -> f64 {
        if self.is_reduced() {
            60.0
        } else {
            10.0
        }
    }

    /// The model a parameter set is: a reduced set runs only as its own model, and a gear
    /// pair's set only as the 4-DOF or the 2-DOF model.
    pub fn check_params(self, p: &Params) -> Result<(), crate::params::ParamError> {
        use crate::params::{ParamError, ReducedModel};
        let set = match p.reduced {
            None => None,
            Some(ReducedModel::Sdof(_)) => Some(ModelKind::Sdof),
            Some(ReducedModel::Duffing(_)) => Some(ModelKind::Duffing),
        };
        match (self, set) {
            (ModelKind::LateralTorsional | ModelKind::Torsional, None) => Ok(()),
            (kind, Some(set)) if kind == set => Ok(()),
            (kind, Some(set)) => Err(ParamError::Inconsistent(format!(
                "the parameter set is the {0} model ([{0}]); run it with `--model {0}`, not `--model {1}`",
                set.name(),
                kind.name()
            ))),
            (kind, None) => Err(ParamError::Inconsistent(format!(
                "`--model {0}` needs a [{0}] parameter set (`--preset {1}` or a file with [{0}]); \
                 `gearscope sdof-of` gives the single-DOF equivalent of a gear pair",
                kind.name(),
                if kind == ModelKind::Sdof { "ks1990" } else { "duffing" }
            ))),
        }
    }
}

/// Total mechanical energy of the 4-DOF model for the conservative case (MODEL.md §3):
/// T + U + ½ k_m f(δ)² − T_dm θ1 + T_lm θ2 (+ gravity potential at O). Valid as a conserved
/// quantity only with the dampers, er, T_dr, T_lr and (k_t or ρ) zero and T_dm ω1 = T_lm ω2.
pub fn mechanical_energy(p: &Params, omega1: f64, t: f64, q: &[f64; 4], v: &[f64; 4]) -> f64 {
    let f = Forcing::new(p, omega1);
    let ang = Angles::at(t, q, &f);
    let g = &p.gear;
    let phi_dot1 = f.omega1 + v[1];
    let phi_dot2 = f.omega2 + v[3];
    let yg1_dot = v[0] - g.rho1 * ang.cos1 * phi_dot1;
    let yg2_dot = v[2] - g.rho2 * ang.cos2 * phi_dot2;
    let kinetic = 0.5
        * (g.m1 * yg1_dot * yg1_dot
            + g.j1 * phi_dot1 * phi_dot1
            + g.m2 * yg2_dot * yg2_dot
            + g.j2 * phi_dot2 * phi_dot2);
    let s = &p.support;
    let springs = 0.5
        * (s.ks1 * q[0] * q[0] + s.kt1 * q[1] * q[1] + s.ks2 * q[2] * q[2] + s.kt2 * q[3] * q[3]);
    let model = LateralTorsionalModel::new(p, omega1);
    let delta = model.mesh_deflection(&f.at(t), &ang, q);
    let fd = Contact::of(delta, p.mesh.b).stiffness_deflection(delta, p.mesh.b);
    let mesh = 0.5 * p.mesh.km * f.at(t).stiffness_rel * fd * fd;
    let torques = -p.load.tdm * q[1] + p.load.tlm * q[3];
    let gravity = p.load.g * (g.m1 * q[0] + g.m2 * q[2]);
    kinetic + springs + mesh + torques + gravity
}
