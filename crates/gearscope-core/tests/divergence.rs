//! A run that blows up is reported as diverged, never returned as numbers.
mod common;

use gearscope_core::sim::{run_case, CaseSpec};
use gearscope_core::solver::Method;
use gearscope_core::sweep::{run_sweep, SweepSpec};

/// Explicit RK4 beyond its stability limit (ω_mesh·dt ≈ 4, a step within the mesh period) must
/// diverge.
#[test]
fn unstable_rk4_is_reported_as_diverged() {
    let p = common::defaults();
    let spec = CaseSpec::new(3000.0, 0.05, Method::Rk4, 2e-5);
    let r = run_case(&p, &spec, &mut |_, _| {}).expect("valid spec");
    let d = r.diverged.clone().expect("must diverge");
    let msg = d.to_string();
    assert!(msg.contains("diverged"), "{msg}");
    let summary = r.summary(4);
    assert!(summary.diverged.is_some());
}

#[test]
fn diverged_sweep_point_is_flagged() {
    let mut spec = SweepSpec::omega_default(2000.0, 3000.0, 2);
    spec.integrator.method = Method::Rk4;
    spec.integrator.dt = 2e-5;
    spec.t_min = 0.05;
    let pts = run_sweep(&common::defaults(), &spec, None, &|| {}).expect("sweep runs");
    assert!(pts.iter().all(|p| p.diverged.is_some()));
}

#[test]
fn bad_run_settings_are_errors_not_panics() {
    let p = common::defaults();
    for (spec, needle) in [
        (CaseSpec::new(-1.0, 0.1, Method::Newmark, 2.5e-7), "omega"),
        (
            CaseSpec::new(1000.0, f64::NAN, Method::Newmark, 2.5e-7),
            "t_end",
        ),
        (CaseSpec::new(1000.0, 0.1, Method::Newmark, 0.0), "dt"),
        // A step longer than the mesh period (4.2e-5 s at 3000 rad/s).
        (
            CaseSpec::new(3000.0, 0.05, Method::Rk4, 1e-4),
            "mesh period",
        ),
    ] {
        let e = run_case(&p, &spec, &mut |_, _| {})
            .expect_err(needle)
            .to_string();
        assert!(e.contains(needle), "{e}");
    }
}
