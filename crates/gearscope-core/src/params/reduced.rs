//! The field's reduced models as parameter sets: Kahraman and Singh's single-DOF gear pair
//! (`[sdof]`) and the Duffing oscillator (`[duffing]`), both non-dimensional.
//!
//! Each is run through the gear-pair equations, exactly: a pinion of unit base radius and
//! unit inertia meshing with a gear held at its nominal rotation, so the mesh deflection δ is
//! the oscillator's coordinate x, with k̄ = 1, m_e = 1 (time in units of 1/ω_n) and b = 1
//! (sdof) or b = 0 with a cubic mesh spring (duffing). [`ReducedModel::equivalent`] writes that
//! pair as an ordinary [`Params`], so every command, integrator and analysis takes it as it is.
//!
//! - sdof: x'' + 2ζx' + k(τ)f(x) = F_m + F_a Ω² cos Ωτ (`forcing = "te"`: a transmission error
//!   e = F_a cos Ωτ, −ë on the right) or + F_a cos Ωτ (`forcing = "force"`: a torque);
//! - duffing: x'' + 2ζx' + αx + γx³ = F cos Ωτ.
//!
//! `omega` is Ω, the non-dimensional forcing (mesh) frequency: the pinion has one tooth.

use super::{Gear, Load, Mesh, Options, Params, Support};
use serde::{Deserialize, Serialize};

/// How the single-DOF pair is forced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SdofForcing {
    /// F_a Ω² cos Ωτ: the static transmission error e = F_a cos Ωτ (in units of b).
    Te,
    /// F_a cos Ωτ: a fluctuating torque.
    Force,
}

/// `[sdof]`: Kahraman and Singh's oscillator, non-dimensional.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SdofSpec {
    /// Damping ratio ζ.
    pub zeta: f64,
    /// Mean force F_m (static deflection over b).
    pub f_mean: f64,
    /// Alternating amplitude F_a.
    pub f_alt: f64,
    pub forcing: SdofForcing,
}

/// `[duffing]`: x'' + 2ζx' + αx + γx³ = F cos Ωτ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DuffingSpec {
    pub zeta: f64,
    /// Linear stiffness α > 0.
    pub alpha: f64,
    /// Cubic stiffness γ (> 0 hardening, < 0 softening).
    pub gamma: f64,
    /// Forcing amplitude F.
    pub force: f64,
}

/// A reduced model a parameter set may be instead of the 4-DOF gear pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReducedModel {
    Sdof(SdofSpec),
    Duffing(DuffingSpec),
}

/// The pinion's inertia stands in for m_e = 1; the held gear's for "infinite" in formulas
/// that take a parameter set (the model itself holds that gear exactly still).
pub const HELD_GEAR_INERTIA_KG_M2: f64 = 1e12;

impl ReducedModel {
    /// The table's name: `sdof` or `duffing`.
    pub fn section(&self) -> &'static str {
        match self {
            ReducedModel::Sdof(_) => "sdof",
            ReducedModel::Duffing(_) => "duffing",
        }
    }

    /// Cubic mesh stiffness γ [N/m³ in the unit system of the equivalent pair]; 0 for sdof.
    pub fn cubic_stiffness(&self) -> f64 {
        match self {
            ReducedModel::Sdof(_) => 0.0,
            ReducedModel::Duffing(d) => d.gamma,
        }
    }

    /// The gear pair whose mesh deflection is this oscillator's x (see the module's doc); the
    /// mesh stiffness's shape and the transmission error's harmonics are `base`'s.
    pub fn equivalent(&self, base: &Params) -> Params {
        let quarter = std::f64::consts::FRAC_PI_2;
        let (zeta, km, b, er, tdm, tdr) = match *self {
            ReducedModel::Sdof(s) => {
                let te = s.forcing == SdofForcing::Te;
                (
                    s.zeta,
                    1.0,
                    1.0,
                    if te { s.f_alt } else { 0.0 },
                    s.f_mean,
                    if te { 0.0 } else { s.f_alt },
                )
            }
            ReducedModel::Duffing(d) => (d.zeta, d.alpha, 0.0, 0.0, 0.0, d.force),
        };
        Params {
            gear: Gear {
                z1: 1,
                z2: 1,
                module: 1.0,
                pressure_angle: 20f64.to_radians(),
                face_width: 1.0,
                rb1: 1.0,
                rb2: 1.0,
                m1: 1.0,
                m2: 1.0,
                j1: 1.0,
                j2: HELD_GEAR_INERTIA_KG_M2,
                rho1: 0.0,
                rho2: 0.0,
                ..base.gear.clone()
            },
            mesh: Mesh {
                km,
                // 2ζ√(k̄ m_e) with k̄ = m_e = 1 (the Duffing's ζ is relative to 1 too).
                cm: 2.0 * zeta,
                b,
                e0: 0.0,
                er,
                // e = F_a sin(Ωτ + π/2) = F_a cos Ωτ; the torque likewise.
                phie: quarter,
            },
            support: Support {
                ks1: 1.0,
                ks2: 1.0,
                ..Support::ZERO
            },
            load: Load {
                tdm,
                tdr,
                phid: quarter,
                tlm: 0.0,
                tlr: 0.0,
                phil: 0.0,
                g: 0.0,
            },
            options: Options {
                gravity_at_mass_center: false,
                mesh_damping_in_backlash: true,
            },
            mesh_stiffness: base.mesh_stiffness.clone(),
            transmission_error: base.transmission_error.clone(),
            from_geometry: super::FromGeometry::default(),
            reduced: Some(*self),
        }
    }
}
