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

use super::{mesh_tables, Gear, Load, Mesh, Options, Params, Slot, Support, Value, FIELDS};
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

/// The single-DOF equivalent of a gear pair (`gearscope sdof-of`): the 2-DOF torsional model's
/// relative coordinate δ = r_b1 θ1 − r_b2 θ2 − e, whose equation is m_e δ̈ + c_m δ̇ + k(t) f(δ) =
/// m_e (r_b1 T_d/J1 + r_b2 T_l/J2) − m_e ë, made non-dimensional by b and ω_n = √(k̄/m_e). It
/// leaves out what the torsional model has no part of (shafts, bearings, lateral motion,
/// eccentricity) and the torque fluctuations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SdofEquivalent {
    /// Equivalent mass m_e = 1/(r_b1²/J1 + r_b2²/J2) [kg].
    pub mass_kg: f64,
    /// Mean mesh stiffness k̄ [N/m].
    pub mesh_stiffness_n_per_m: f64,
    /// Half backlash b [m].
    pub backlash_m: f64,
    /// ω_n = √(k̄/m_e) [rad/s].
    pub natural_frequency_rad_s: f64,
    /// ζ = c_m / (2√(k̄ m_e)).
    pub zeta: f64,
    /// F_m: the static mesh force over k̄ b.
    pub f_mean: f64,
    /// F_a: the transmission error's first harmonic over b (`forcing = "te"`).
    pub f_alt: f64,
    /// Ω = z1 ω1 / ω_n at the speed given.
    pub omega: f64,
}

impl SdofEquivalent {
    /// The equivalent of `p` at driving-gear speed `omega1` [rad/s].
    pub fn of(p: &Params, omega1: f64) -> SdofEquivalent {
        let g = &p.gear;
        let mass = 1.0 / (g.rb1 * g.rb1 / g.j1 + g.rb2 * g.rb2 / g.j2);
        let k = p.mesh.km;
        let b = p.mesh.b;
        let natural = (k / mass).sqrt();
        let static_force = mass * (g.rb1 * p.load.tdm / g.j1 + g.rb2 * p.load.tlm / g.j2);
        SdofEquivalent {
            mass_kg: mass,
            mesh_stiffness_n_per_m: k,
            backlash_m: b,
            natural_frequency_rad_s: natural,
            zeta: p.mesh.cm / (2.0 * (k * mass).sqrt()),
            f_mean: static_force / (k * b),
            f_alt: p.mesh.er / b,
            omega: g.z1 as f64 * omega1 / natural,
        }
    }

    /// The `[sdof]` set of this equivalent, with `p`'s mesh stiffness shape and transmission
    /// error harmonics (theirs in units of b).
    pub fn params(&self, p: &Params) -> Params {
        let mut base = p.clone();
        base.transmission_error.amplitude = p
            .transmission_error
            .amplitude
            .iter()
            .map(|a| a / self.backlash_m)
            .collect();
        ReducedModel::Sdof(SdofSpec {
            zeta: self.zeta,
            f_mean: self.f_mean,
            f_alt: self.f_alt,
            forcing: SdofForcing::Te,
        })
        .equivalent(&base)
    }
}

impl Params {
    /// The slot of a reduced model's key, where the set is that model.
    pub(super) fn reduced_slot(&mut self, path: &str) -> Option<Slot<'_>> {
        use Slot::*;
        Some(match (path, self.reduced.as_mut()?) {
            ("sdof.zeta", ReducedModel::Sdof(s)) => Float(&mut s.zeta),
            ("sdof.f_mean", ReducedModel::Sdof(s)) => Float(&mut s.f_mean),
            ("sdof.f_alt", ReducedModel::Sdof(s)) => Float(&mut s.f_alt),
            ("duffing.zeta", ReducedModel::Duffing(d)) => Float(&mut d.zeta),
            ("duffing.alpha", ReducedModel::Duffing(d)) => Float(&mut d.alpha),
            ("duffing.gamma", ReducedModel::Duffing(d)) => Float(&mut d.gamma),
            ("duffing.force", ReducedModel::Duffing(d)) => Float(&mut d.force),
            _ => return None,
        })
    }
}

/// A key of a reduced model's table (`sdof.zeta`, `duffing.alpha`, …).
pub(super) fn is_reduced_key(key: &str) -> bool {
    key.starts_with("sdof.") || key.starts_with("duffing.")
}

/// A reduced model whose keys the file is about to set (NaN until it does).
pub(super) fn reduced_placeholder(section: &str) -> ReducedModel {
    if section == "sdof" {
        ReducedModel::Sdof(SdofSpec {
            zeta: f64::NAN,
            f_mean: f64::NAN,
            f_alt: f64::NAN,
            forcing: SdofForcing::Te,
        })
    } else {
        ReducedModel::Duffing(DuffingSpec {
            zeta: f64::NAN,
            alpha: f64::NAN,
            gamma: f64::NAN,
            force: f64::NAN,
        })
    }
}

pub(super) fn model_of(p: &Params) -> ReducedModel {
    p.reduced.unwrap_or_else(|| reduced_placeholder("sdof"))
}

/// A reduced model's file: its table, then the mesh tables.
pub(super) fn reduced_toml(p: &Params, model: ReducedModel) -> String {
    let section = model.section();
    let mut out = format!("[{section}]\n");
    for spec in FIELDS
        .iter()
        .filter(|s| s.key.starts_with(&format!("{section}.")))
    {
        if let Some(Value::Float(x)) = p.get(spec.key) {
            let key = &spec.key[section.len() + 1..];
            out.push_str(&format!(
                "{key} = {:<24} # {}\n",
                format!("{x:?}"),
                spec.doc()
            ));
        }
    }
    if let ReducedModel::Sdof(s) = model {
        let forcing = match s.forcing {
            SdofForcing::Te => "te",
            SdofForcing::Force => "force",
        };
        out.push_str(&format!("forcing = \"{forcing}\"\n"));
    }
    out.push_str(&mesh_tables::to_toml(p));
    out
}
