//! Observed convergence orders on a smooth case, and agreement of the three integrators on a
//! nonlinear case with impacts.
mod common;

use gearscope_core::model::{GearDynamics, LateralTorsionalModel};
use gearscope_core::sim::{run_case, CaseSpec};
use gearscope_core::solver::{integrate, IntegratorSettings, Method, State};

/// b = 0 makes f(δ) smooth; ρ = 10 µm keeps the eccentric (trigonometric) nonlinearity.
fn final_delta(method: Method, dt: f64) -> f64 {
    let p = common::with(&["mesh.b=0"]);
    let omega = 3000.0;
    let model = LateralTorsionalModel::new(&p, omega);
    let mut s = State::rest();
    let settings = IntegratorSettings {
        method,
        dt,
        rtol: 1e-13,
    };
    integrate(&model, &settings, &mut s, 2e-3, u64::MAX, &mut |_| {}).expect("smooth run");
    model.delta_at(s.t, &s.q)
}

fn observed_orders(method: Method, dts: &[f64]) -> Vec<f64> {
    let reference = final_delta(Method::Adaptive, 1e-6);
    let errs: Vec<f64> = dts
        .iter()
        .map(|&dt| (final_delta(method, dt) - reference).abs())
        .collect();
    eprintln!("{method}: errors {errs:?}");
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn newmark_is_second_order() {
    let orders = observed_orders(Method::Newmark, &[4e-7, 2e-7, 1e-7]);
    eprintln!("newmark orders {orders:?}");
    assert!(orders.iter().all(|o| (1.8..=2.2).contains(o)), "{orders:?}");
}

#[test]
fn rk4_is_fourth_order() {
    let orders = observed_orders(Method::Rk4, &[8e-7, 4e-7, 2e-7]);
    eprintln!("rk4 orders {orders:?}");
    assert!(orders.iter().all(|o| (3.6..=4.4).contains(o)), "{orders:?}");
}

#[test]
fn adaptive_error_follows_tolerance() {
    let p = common::with(&["mesh.b=0"]);
    let model = LateralTorsionalModel::new(&p, 3000.0);
    let run = |rtol: f64| {
        let mut s = State::rest();
        let settings = IntegratorSettings {
            method: Method::Adaptive,
            dt: 1e-6,
            rtol,
        };
        integrate(&model, &settings, &mut s, 2e-3, u64::MAX, &mut |_| {}).expect("run");
        model.delta_at(s.t, &s.q)
    };
    let reference = run(1e-13);
    let e6 = (run(1e-6) - reference).abs();
    let e9 = (run(1e-9) - reference).abs();
    eprintln!("adaptive: err(rtol 1e-6) {e6:e}, err(rtol 1e-9) {e9:e}");
    assert!(
        e9 < e6 / 30.0,
        "tighter tolerance must be markedly more accurate"
    );
}

/// ω = 6000 rad/s: single-sided impacts (the teeth separate every mesh cycle). The three methods
/// must agree on the steady statistics.
#[test]
fn three_integrators_agree_on_impacting_case() {
    let p = common::defaults();
    let stats = |method: Method, dt: f64| {
        let mut spec = CaseSpec::new(6000.0, 0.1, method, dt);
        spec.integrator.rtol = 1e-10;
        let r = run_case(&p, &spec, &mut |_, _| {}).expect("valid");
        assert!(r.diverged.is_none());
        let a = r.steady();
        let st = a.stats;
        let fm = a.delta_spectrum.at(r.f_m());
        (st.delta_max, st.delta_min, st.delta_rms, fm, a.impact)
    };
    let a = stats(Method::Adaptive, 2.5e-7);
    let n = stats(Method::Newmark, 1.25e-7);
    let k = stats(Method::Rk4, 1.25e-7);
    eprintln!("adaptive {a:?}\nnewmark  {n:?}\nrk4      {k:?}");
    for other in [n, k] {
        assert_eq!(other.4, a.4);
        let scale = a.0 - a.1;
        assert!((other.0 - a.0).abs() / scale < 1e-3, "delta_max");
        assert!((other.1 - a.1).abs() / scale < 1e-3, "delta_min");
        assert!(common::rel(other.2, a.2) < 1e-3, "delta_rms");
        assert!(common::rel(other.3, a.3) < 1e-3, "amplitude at f_m");
    }
}
