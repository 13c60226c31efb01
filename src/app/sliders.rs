//! Sliders and typed values as plain data: the quantities with a slider, slider position ↔
//! value, the checks a dragged or typed value passes, the parameter file's fields by section,
//! and [`StateError`], why the window refused a value. Re-exported by [`super::state`].
//!
//! The parameter set decides the sliders ([`sliders`]): ω, b and eᵣ for the gear pair
//! ([`SLIDERS`]); Ω, Fₐ and ζ for Kahraman and Singh's single-DOF pair (`[sdof]`); Ω, F and γ
//! for the Duffing oscillator (`[duffing]`).

use gearscope_core::params::{
    field_spec, ParamError, Params, Quantity, ReducedModel, Rule, Span, Value, BACKLASH,
    DUFFING_FORCE, DUFFING_GAMMA, ERROR_AMPLITUDE, FIELDS, OMEGA, OMEGA_REDUCED, SDOF_F_ALT,
    SDOF_ZETA,
};
use gearscope_core::sweep::SweepError;

/// Why a value typed or dragged in the UI was refused (shown next to the field).
#[derive(Debug, thiserror::Error)]
pub enum StateError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("`{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        name: String,
        value: String,
        allowed: String,
    },
    #[error("`{text}` is not a number")]
    NotANumber { text: String },
    #[error("`{key}` has no slider")]
    NoSlider { key: String },
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

/// The three quantities with a slider of their own, in the side panel's order. Each has its
/// range ([`Span`]) in the registry (`gearscope_core::params`). The gear pair's; a reduced
/// model has its own ([`sliders`]).
pub const SLIDERS: [&Quantity; 3] = [&OMEGA, &BACKLASH, &ERROR_AMPLITUDE];

/// The sliders of the parameter set `p`, in the side panel's order: [`SLIDERS`] for the gear
/// pair; Ω, Fₐ, ζ for the single-DOF pair; Ω, F, γ for the Duffing oscillator. The first is
/// always the speed (`omega`: ω [rad/s], or Ω).
pub fn sliders(p: &Params) -> [&'static Quantity; 3] {
    match p.reduced {
        None => SLIDERS,
        Some(ReducedModel::Sdof(_)) => [&OMEGA_REDUCED, &SDOF_F_ALT, &SDOF_ZETA],
        Some(ReducedModel::Duffing(_)) => [&OMEGA_REDUCED, &DUFFING_FORCE, &DUFFING_GAMMA],
    }
}

/// The speed quantity of `p` (key `omega`): ω [rad/s] for the gear pair, Ω for a reduced set.
pub fn speed_quantity(p: &Params) -> &'static Quantity {
    sliders(p)[0]
}

/// The slider quantity of `p` that a `--script`/`--set` style name means: its key, or a short
/// name (`b`, `er`, `e_r` for the gear pair; `f_alt`, `zeta` for sdof; `force`, `gamma` for
/// duffing). None for anything else.
pub fn slider_for(p: &Params, name: &str) -> Option<&'static Quantity> {
    let key = match (p.reduced, name) {
        (None, "b") => BACKLASH.key,
        (None, "er" | "e_r") => ERROR_AMPLITUDE.key,
        (Some(ReducedModel::Sdof(_)), "f_alt") => SDOF_F_ALT.key,
        (Some(ReducedModel::Sdof(_)), "zeta") => SDOF_ZETA.key,
        (Some(ReducedModel::Duffing(_)), "force") => DUFFING_FORCE.key,
        (Some(ReducedModel::Duffing(_)), "gamma") => DUFFING_GAMMA.key,
        (_, other) => other,
    };
    sliders(p).into_iter().find(|q| q.key == key)
}

/// The keys the window can sweep for `p` (its sliders') in words: "omega, sdof.f_alt or
/// sdof.zeta".
pub fn sweepable_keys_for(p: &Params) -> String {
    keys_in_words(&sliders(p))
}

/// The quantities the window's background sweep can sweep: the sliders'.
pub const SWEEPABLE: [&Quantity; 3] = SLIDERS;

/// The slider quantity of a `--script`/`--set` style name: `omega`, `mesh.b` (or `b`),
/// `mesh.er` (or `er`, `e_r`).
pub fn slider_by_name(name: &str) -> Option<&'static Quantity> {
    let key = match name {
        "b" => BACKLASH.key,
        "er" | "e_r" => ERROR_AMPLITUDE.key,
        other => other,
    };
    SLIDERS.into_iter().find(|q| q.key == key)
}

/// The keys of [`SWEEPABLE`] in words: "omega, mesh.b or mesh.er".
pub fn sweepable_keys() -> String {
    keys_in_words(&SWEEPABLE)
}

fn keys_in_words(quantities: &[&Quantity]) -> String {
    let keys: Vec<&str> = quantities.iter().map(|q| q.key).collect();
    match keys.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The slider range of `q`, or an error for a quantity without a slider.
pub fn slider_span(q: &Quantity) -> Result<Span, StateError> {
    q.span
        .ok_or_else(|| StateError::NoSlider { key: q.key.into() })
}

/// Slider position 0..1 of `value` on `span` (clamped to the range).
pub fn to_position(span: &Span, value: f64) -> f64 {
    let v = value.clamp(span.min, span.max);
    let u = if span.log {
        (v.log10() - span.min.log10()) / (span.max.log10() - span.min.log10())
    } else {
        (v - span.min) / (span.max - span.min)
    };
    if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Value at slider position `u` (clamped to 0..1) on `span`.
pub fn from_position(span: &Span, u: f64) -> f64 {
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let v = if span.log {
        10f64.powf(span.min.log10() + u * (span.max.log10() - span.min.log10()))
    } else {
        span.min + u * (span.max - span.min)
    };
    // Exact ends despite rounding in the log/pow round trip.
    v.clamp(span.min, span.max)
}

/// `value` if it lies in the slider range of `q`; else an error naming the quantity's symbol
/// and the range.
pub fn check_slider(q: &Quantity, value: f64) -> Result<f64, StateError> {
    let span = slider_span(q)?;
    if value.is_finite() && value >= span.min && value <= span.max {
        Ok(value)
    } else {
        Err(StateError::OutOfRange {
            name: q.symbol.into(),
            value: gearscope_core::params::echo_f64(value),
            allowed: format!("{:e} to {:e} {}", span.min, span.max, q.unit),
        })
    }
}

/// Parses a number typed in a field (`3e-5`, ` 2000 `).
pub fn parse_number(text: &str) -> Result<f64, StateError> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| StateError::NotANumber { text: text.into() })
}

/// The editable keys of `p` by section: the gear pair's sections, or a reduced model's own
/// table and `[mesh_stiffness]` (a set takes no key of the other kind).
pub fn param_groups_for(p: &Params) -> Vec<(&'static str, Vec<&'static Quantity>)> {
    let own = |section: &str| match p.reduced {
        None => section != "sdof" && section != "duffing",
        Some(model) => section == model.section() || section == "mesh_stiffness",
    };
    param_groups()
        .into_iter()
        .filter(|(section, _)| own(section))
        .collect()
}

/// The editable keys of the parameter file by section, for the collapsible groups.
pub fn param_groups() -> Vec<(&'static str, Vec<&'static Quantity>)> {
    let mut groups: Vec<(&'static str, Vec<&'static Quantity>)> = Vec::new();
    for f in FIELDS {
        let section = f.key.split('.').next().unwrap_or("");
        match groups.iter_mut().find(|(s, _)| *s == section) {
            Some((_, v)) => v.push(f),
            None => groups.push((section, vec![f])),
        }
    }
    groups
}

/// A parameter's value as text for its field.
pub fn param_text(p: &Params, key: &str) -> String {
    match p.get(key) {
        Some(Value::Float(x)) => format!("{x:e}"),
        Some(v) => v.to_string(),
        None => String::new(),
    }
}

/// Whether a key is a boolean option (drawn as a checkbox).
pub fn is_bool_key(key: &str) -> bool {
    field_spec(key).is_some_and(|s| s.rule == Rule::Bool)
}
