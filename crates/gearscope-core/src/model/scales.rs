//! Scales of a case that come from its parameters alone: the deflection's length scale, the
//! mesh mode's frequency, the bound beyond which a run counts as diverged.

use crate::params::Params;

/// Bound on |δ| beyond which a run counts as diverged: far outside any physical tooth
/// deflection (1000× the backlash plus error plus static deflection, and at least 1 cm).
pub fn divergence_bound(p: &Params) -> f64 {
    if p.reduced.is_some() {
        // The oscillators' x is in units of b (or of 1): far beyond any response of theirs.
        return 1e6;
    }
    let static_deflection = (p.load.tdm / p.gear.rb1).abs() / p.mesh.km;
    (1000.0 * (p.mesh.b + p.mesh.er + p.mesh.e0.abs() + static_deflection)).max(1e-2)
}

/// Length scale of the mesh deflection [m]: backlash + error amplitude + static deflection.
pub fn length_scale(p: &Params) -> f64 {
    if p.reduced.is_some() {
        // Non-dimensional: x is of order 1 whatever the forcing.
        return 1.0;
    }
    let static_deflection = (p.load.tdm / p.gear.rb1).abs() / p.mesh.km;
    (p.mesh.b + p.mesh.er + p.mesh.e0.abs() + static_deflection).max(1e-9)
}

/// Mesh-mode frequency estimate √(k_m / m_e) [rad/s] with the torsional equivalent mass.
pub fn mesh_mode_estimate(p: &Params) -> f64 {
    let g = &p.gear;
    if p.reduced.is_some() {
        // The oscillator's own frequency √(k̄/m_e): the held gear and the frozen lateral
        // coordinates take no part.
        return (p.mesh.km * g.rb1 * g.rb1 / g.j1).sqrt();
    }
    let inv_me = g.rb1 * g.rb1 / g.j1 + g.rb2 * g.rb2 / g.j2 + 1.0 / g.m1 + 1.0 / g.m2;
    (p.mesh.km * inv_me).sqrt()
}
