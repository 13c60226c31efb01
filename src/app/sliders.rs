//! Sliders and typed values as plain data: the quantities with a slider, slider position ↔
//! value, the checks a dragged or typed value passes, the parameter file's fields by section,
//! and [`StateError`], why the window refused a value. Re-exported by [`super::state`].

use gearscope_core::params::{
    field_spec, ParamError, Params, Quantity, Rule, Span, Value, BACKLASH, ERROR_AMPLITUDE, FIELDS,
    OMEGA,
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
/// range ([`Span`]) in the registry (`gearscope_core::params`).
pub const SLIDERS: [&Quantity; 3] = [&OMEGA, &BACKLASH, &ERROR_AMPLITUDE];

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
    let keys: Vec<&str> = SWEEPABLE.iter().map(|q| q.key).collect();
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
