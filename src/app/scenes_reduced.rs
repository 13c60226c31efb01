//! The views of a reduced model (`[sdof]`, `[duffing]`) in its own units: the same scenes as
//! the gear pair's ([`super::scenes`]), relabelled. Its coordinate is x = δ/b (b = 1 for the
//! single-DOF pair, whose backlash band is ±1; the Duffing oscillator has no gap, b = 0), its
//! time τ = ω_n t, its frequencies cycles per unit τ, and its settings the sliders' Ω, Fₐ, ζ
//! (Ω, F, γ). It has no gear pair to draw, and its bifurcation view plots x at the section
//! (once a forcing period) and x's first-harmonic amplitude x_a1, the frequency response.

use super::live::Snapshot;
use crate::figures::{impact_color, impact_shape};
use gearscope_core::analysis::Impact;
use gearscope_core::params::{
    ReducedModel, DUFFING_FORCE, DUFFING_GAMMA, OMEGA_REDUCED, SDOF_F_ALT, SDOF_ZETA,
};
use gearscope_core::solver::{IntegratorSettings, Method};
use gearscope_core::sweep::{Section, SweepPoint};
use gearscope_render::scene::{Cloud, Plot2d};

/// The coordinate's axis label: x = δ/b (sdof), x (duffing, which has no backlash).
pub fn x_label(model: ReducedModel) -> &'static str {
    match model {
        ReducedModel::Sdof(_) => "x = δ/b",
        ReducedModel::Duffing(_) => "x",
    }
}

/// The velocity's axis label (x' in units of b ω_n).
pub const VELOCITY_LABEL: &str = "dx/dτ";
/// The time axis of the x(t) view: τ = ω_n t before the newest sample.
pub const TIME_LABEL: &str = "time τ − τ_now (τ = ω_n t)";
/// The frequency axes: cycles per unit τ (ω_n/2π in the gear pair's terms).
pub const FREQUENCY_LABEL: &str = "frequency [1/τ]";
/// The spectra's amplitude axis.
pub const AMPLITUDE_LABEL: &str = "amplitude of x";
/// The ±1 band's key entry (the gear pair's says ±b).
const BAND_LABEL: &str = "━ ±1: backlash gap (teeth apart)";

/// A number as short as it reads: four decimals at most, trailing zeros dropped.
fn short(v: f64) -> String {
    let text = format!("{v:.4}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The sliders' values: "Ω = 0.8 · Fₐ = 0.1 · ζ = 0.05" (sdof), "Ω = 1.2 · F = 0.3 · γ = 0.1"
/// (duffing), with the registry's symbols.
pub fn values_note(omega: f64, model: ReducedModel) -> String {
    let (a, b) = match model {
        ReducedModel::Sdof(s) => ((&SDOF_F_ALT, s.f_alt), (&SDOF_ZETA, s.zeta)),
        ReducedModel::Duffing(d) => ((&DUFFING_FORCE, d.force), (&DUFFING_GAMMA, d.gamma)),
    };
    format!(
        "{} = {} · {} = {} · {} = {}",
        OMEGA_REDUCED.symbol,
        short(omega),
        a.0.symbol,
        short(a.1),
        b.0.symbol,
        short(b.1)
    )
}

/// The integrator in a few words, its step in τ.
pub fn integrator_note(i: &IntegratorSettings) -> String {
    match i.method {
        Method::Adaptive => format!("adaptive rtol {:.0e}, out dτ = {}", i.rtol, short(i.dt)),
        m => format!("{m} dτ = {}", short(i.dt)),
    }
}

/// The foot of every view: the sliders' values and the integrator.
pub fn settings_note(s: &Snapshot, model: ReducedModel) -> String {
    format!(
        "{} · {}",
        values_note(s.omega, model),
        integrator_note(&s.integrator)
    )
}

/// The settling state in τ.
pub fn settling_text(s: &Snapshot) -> String {
    format!(
        "settling (τ = {:.0} of {:.0})",
        s.t_since_change_s, s.settle_s
    )
}

/// What the gears view says for a reduced model (it is hidden in the window; an export of it
/// gets this).
pub fn no_gears_message(model: ReducedModel) -> String {
    let which = match model {
        ReducedModel::Sdof(_) => "the single-DOF gear pair",
        ReducedModel::Duffing(_) => "the Duffing oscillator",
    };
    format!("{which} has no gears to draw: see x(t) and the phase plane")
}

/// The x(t) plot of [`crate::figures::delta_band_plot`] in x: its label, and the band's key
/// (±1), or neither band nor key for the Duffing oscillator (b = 0).
pub fn relabel_x_plot(plot: &mut Plot2d, model: ReducedModel) {
    plot.y_label = x_label(model).into();
    match model {
        ReducedModel::Sdof(_) => {
            // The band's entry comes first.
            if let Some(first) = plot.legend.first_mut() {
                first.0 = BAND_LABEL.into();
            }
        }
        ReducedModel::Duffing(_) => {
            plot.bands.clear();
            plot.legend.clear();
        }
    }
}

/// The spectrum plot in cycles per τ; the pinion has one tooth, so f_r = f_m and the f_m
/// marks alone name the forcing frequency and its harmonics.
pub fn relabel_spectrum_plot(plot: &mut Plot2d) {
    plot.x_label = FREQUENCY_LABEL.into();
    plot.markers.retain(|m| m.label != "fᵣ");
}

/// What a reduced model's bifurcation diagram plots of each sweep point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepY {
    /// The gear pair's: a coordinate at the Poincaré section (0: y₁, 1: θ₁).
    Coordinate(usize),
    /// x at the section, once a forcing period.
    SectionX,
    /// x's first-harmonic amplitude at Ω, x_a1 (the frequency response).
    FirstHarmonic,
}

/// The diagrams of a reduced model's sweep, with their axis labels.
pub const REDUCED_DIAGRAMS: [(SweepY, &str); 2] = [
    (SweepY::SectionX, "x at the section"),
    (SweepY::FirstHarmonic, "first harmonic x_a1"),
];

/// The values `which` plots of point `p` (a reduced model's: the finite ones; x_a1 is NaN
/// where the window is not whole periods).
pub fn sweep_values(p: &SweepPoint, which: SweepY) -> Vec<f64> {
    match which {
        SweepY::Coordinate(i) => p.poincare.iter().map(|s| s.q[i]).collect(),
        SweepY::SectionX => p
            .section(Section::Revolution)
            .into_iter()
            .map(|s| s.delta)
            .filter(|v| v.is_finite())
            .collect(),
        SweepY::FirstHarmonic => Some(p.delta_amplitude_fm)
            .filter(|v| v.is_finite())
            .into_iter()
            .collect(),
    }
}

/// The points of `which` over the swept value, one cloud an impact class (the colours and
/// marks of the gear pair's diagrams).
pub fn impact_clouds(points: &[SweepPoint], which: SweepY) -> Vec<Cloud> {
    [Impact::None, Impact::Single, Impact::Double]
        .into_iter()
        .filter_map(|class| {
            let xy: Vec<[f32; 2]> = points
                .iter()
                .filter(|p| p.diverged.is_none() && p.impact == class)
                .flat_map(|p| {
                    sweep_values(p, which)
                        .into_iter()
                        .map(move |v| [p.value as f32, v as f32])
                })
                .collect();
            (!xy.is_empty()).then(|| Cloud {
                points: xy,
                color: impact_color(class),
                diameter_px: if which == SweepY::FirstHarmonic {
                    4.0
                } else {
                    3.0
                },
                shape: impact_shape(class),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_numbers_drop_trailing_zeros_only() {
        assert_eq!(short(0.8), "0.8");
        assert_eq!(short(0.05), "0.05");
        assert_eq!(short(10.0), "10");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(-0.05), "-0.05");
        assert_eq!(short(0.123456), "0.1235");
    }
}
