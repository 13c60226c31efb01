//! Shared helpers of the integration tests.
#![allow(dead_code)]

use gearscope_core::params::Params;

pub fn defaults() -> Params {
    Params::default_set()
}

/// Parameters with overrides applied (panics on a bad override: test input, not user input).
pub fn with(overrides: &[&str]) -> Params {
    let mut p = Params::default_set();
    p.apply_overrides(overrides).expect("valid test overrides");
    p
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
