//! Shared helpers of the integration tests (of both packages: the binary's tests/common
//! includes this file).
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

/// The step of a run's time grid at ω for the default requested step of 2.5e-7 s.
pub fn grid_dt(p: &Params, omega: f64) -> f64 {
    gearscope_core::analysis::TimeGrid::new(
        omega,
        2.5e-7,
        p.gear.z1,
        p.gear.z2,
        gearscope_core::model::mesh_mode_estimate(p),
        false,
    )
    .dt
}

/// Steps of `periods` common periods at ω.
pub fn tc_steps(omega: f64, dt: f64, periods: f64) -> u64 {
    (periods * std::f64::consts::TAU / omega * 3.0 / dt) as u64
}
