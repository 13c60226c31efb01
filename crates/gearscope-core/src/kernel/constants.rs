//! The models in the kernel's layout: each model's constants as one lane of [`ModelLanes`].
//! The model knows nothing of the kernel; the kernel reads the model's fields here.

use super::{ModelLanes, NewmarkModel};
use crate::model::{LateralTorsionalModel, OscillatorModel, TorsionalModel};

impl NewmarkModel for LateralTorsionalModel {
    fn kernel_constants(&self) -> ModelLanes<1> {
        let f = &self.forcing;
        ModelLanes {
            inv_m1: [self.inv_m1],
            inv_m2: [self.inv_m2],
            inv_j1: [self.inv_j1],
            inv_j2: [self.inv_j2],
            m1: [self.m1],
            m2: [self.m2],
            rb1: [self.rb1],
            rb2: [self.rb2],
            rho1: [self.rho1],
            rho2: [self.rho2],
            km: [self.km],
            cm: [self.cm],
            cm_gap: [if self.mesh_damping_in_backlash {
                self.cm
            } else {
                0.0
            }],
            b: [self.b],
            ks1: [self.ks1],
            ks2: [self.ks2],
            kt1: [self.kt1],
            kt2: [self.kt2],
            cs1: [self.cs1],
            cs2: [self.cs2],
            ct1: [self.ct1],
            ct2: [self.ct2],
            g: [self.g],
            gravity_at_g: [if self.gravity_at_mass_center {
                1.0
            } else {
                0.0
            }],
            lateral: [1.0],
            e0: [f.e0],
            er: [f.er],
            omega_mesh: [f.omega_mesh],
            phie: [f.phie],
            tdm: [f.tdm],
            tdr: [f.tdr],
            omega1: [f.omega1],
            phid: [f.phid],
            tlm: [f.tlm],
            tlr: [f.tlr],
            omega2: [f.omega2],
            phil: [f.phil],
            phase1: [f.phase1],
            phase2: [f.phase2],
            mesh_phase0: [f.mesh_phase0],
            mesh_varies: [if f.mesh_varies() { 1.0 } else { 0.0 }],
            // ψ = (ω_e t + φ_e) − (φ_e − ψ₀): the mesh phase from the mesh rotor's angle.
            mesh_rotation_sin: [(f.phie - f.mesh_phase0).sin()],
            mesh_rotation_cos: [(f.phie - f.mesh_phase0).cos()],
            k_cubic: [self.k_cubic],
            stiffness: [f.stiffness],
            error_harmonics: [f.error_harmonics],
        }
    }
}

/// The 4-DOF kernel's constants with the lateral coordinates frozen (their masses unit, their
/// inertia coupling off): the torsional kernel, and the oscillators' (whose gear 2 is held by
/// its inverse inertia 0, which the body carries).
fn lateral_frozen(k: ModelLanes<1>) -> ModelLanes<1> {
    ModelLanes {
        inv_m1: [1.0],
        inv_m2: [1.0],
        m1: [0.0],
        m2: [0.0],
        lateral: [0.0],
        ..k
    }
}

impl NewmarkModel for TorsionalModel {
    fn kernel_constants(&self) -> ModelLanes<1> {
        // Eq. 16; ρ, the shaft springs and gravity are already 0.
        lateral_frozen(self.body.kernel_constants())
    }
}

impl NewmarkModel for OscillatorModel {
    fn kernel_constants(&self) -> ModelLanes<1> {
        lateral_frozen(self.body.kernel_constants())
    }
}
