//! The linear limit (b = 0, ρ = 0) against its exact harmonic steady state (MODEL.md §3).
mod common;

use gearscope_core::linear::LinearSteadyState;
use gearscope_core::sim::{run_case, CaseSpec, Signal};
use gearscope_core::solver::{Method, State};

fn linear_params() -> gearscope_core::params::Params {
    common::with(&["mesh.b=0", "gear.rho1=0", "gear.rho2=0"])
}

/// Runs one common period from the exact steady state at t = 0 and returns (simulated amplitude
/// of δ at f_m, exact amplitude, max |δ − δ_exact| over the run / exact amplitude).
fn mesh_amplitude(method: Method, dt: f64, omega: f64) -> (f64, f64, f64) {
    let p = linear_params();
    let exact = LinearSteadyState::new(&p, omega);
    let (q0, v0) = exact.state(0.0);
    let tc = 2.0 * std::f64::consts::PI / omega * 3.0;
    let mut spec = CaseSpec::new(omega, tc, method, dt);
    spec.transient_fraction = 0.0;
    spec.integrator.rtol = 1e-12;
    spec.initial = State {
        t: 0.0,
        q: q0,
        v: v0,
    };
    let r = run_case(&p, &spec, &mut |_, _| {}).expect("valid case");
    assert!(r.diverged.is_none());
    let amp_exact = exact.delta_mesh_amplitude(p.mesh.er, p.mesh.phie);
    let amp = r.spectrum(Signal::Delta).at(r.f_m());
    // Whole trajectory against the exact solution.
    let model = gearscope_core::model::LateralTorsionalModel::new(&p, omega);
    let mut worst: f64 = 0.0;
    for s in &r.steady {
        let (q, _) = exact.state(s.t);
        let d_exact = gearscope_core::model::GearDynamics::delta_at(&model, s.t, &q);
        worst = worst.max((s.delta - d_exact).abs());
    }
    (amp, amp_exact, worst / amp_exact)
}

/// At ω = 1000 and 3000 rad/s: the mesh harmonic's amplitude within `amplitude_tol` of the
/// exact one, and the whole trajectory within `trajectory_tol` of it where one is given.
fn check_mesh_harmonic(
    name: &str,
    method: Method,
    dt: f64,
    amplitude_tol: f64,
    trajectory_tol: Option<f64>,
) {
    for omega in [1000.0, 3000.0] {
        let (amp, exact, worst) = mesh_amplitude(method, dt, omega);
        let e = common::rel(amp, exact);
        eprintln!("{name} omega={omega}: amplitude {amp:e} exact {exact:e} rel {e:e}, trajectory {worst:e}");
        assert!(e <= amplitude_tol, "relative amplitude error {e:e}");
        if let Some(tol) = trajectory_tol {
            assert!(worst <= tol, "trajectory error {worst:e}");
        }
    }
}

#[test]
fn adaptive_matches_exact_mesh_harmonic() {
    check_mesh_harmonic("adaptive", Method::Adaptive, 2.5e-7, 1e-4, Some(1e-5));
}

#[test]
fn newmark_matches_exact_mesh_harmonic() {
    check_mesh_harmonic("newmark", Method::Newmark, 1.25e-7, 1e-3, None);
}

#[test]
fn rk4_matches_exact_mesh_harmonic() {
    let (amp, exact, _) = mesh_amplitude(Method::Rk4, 1.25e-7, 3000.0);
    assert!(common::rel(amp, exact) <= 1e-4);
}

/// The exact solution itself: it must satisfy the equations of motion (residual of the ODE at
/// random instants), so the reference cannot silently be wrong.
#[test]
fn exact_solution_satisfies_equations_of_motion() {
    let p = linear_params();
    let omega = 2000.0;
    let exact = LinearSteadyState::new(&p, omega);
    let model = gearscope_core::model::LateralTorsionalModel::new(&p, omega);
    for &t in &[0.0, 1.3e-4, 7.7e-3, 0.05] {
        let (q, v) = exact.state(t);
        let h = 1e-9;
        let (_, v_plus) = exact.state(t + h);
        let (_, v_minus) = exact.state(t - h);
        let a_fd: Vec<f64> = (0..4)
            .map(|i| (v_plus[i] - v_minus[i]) / (2.0 * h))
            .collect();
        let a = gearscope_core::model::GearDynamics::evaluate_at(&model, t, &q, &v, None).accel;
        for i in 0..4 {
            let scale = a.iter().map(|x| x.abs()).fold(0.0, f64::max).max(1.0);
            let _ = scale;
            let rel = (a[i] - a_fd[i]).abs() / a[i].abs().max(a_fd[i].abs()).max(1e-3);
            assert!(
                rel < 1e-4,
                "component {i}: model {} vs exact {}",
                a[i],
                a_fd[i]
            );
        }
    }
}
