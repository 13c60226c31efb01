//! The 4-DOF model with ρ = 0, k_t = c_t = 0 and stiff lateral supports tends to the paper's
//! independent 2-DOF torsional model (Eq. 16), the difference shrinking about as 1/k_s.
mod common;

use gearscope_core::model::ModelKind;
use gearscope_core::sim::{run_case, CaseSpec, Signal};
use gearscope_core::solver::Method;

fn delta_series(model: ModelKind, ks: f64) -> Vec<f64> {
    let ks_s = format!("{ks}");
    let cs1 = format!("{}", 2.0 * 0.05 * (ks * 0.07891680745817561f64).sqrt());
    let cs2 = format!("{}", 2.0 * 0.05 * (ks * 0.17756281678089514f64).sqrt());
    let p = common::with(&[
        "gear.rho1=0",
        "gear.rho2=0",
        "support.kt1=0",
        "support.kt2=0",
        "support.ct1=0",
        "support.ct2=0",
        &format!("support.ks1={ks_s}"),
        &format!("support.ks2={ks_s}"),
        &format!("support.cs1={cs1}"),
        &format!("support.cs2={cs2}"),
    ]);
    let mut spec = CaseSpec::new(850.0, 0.03, Method::Newmark, 1.25e-7);
    spec.model = model;
    let r = run_case(&p, &spec, &mut |_, _| {}).expect("valid");
    assert!(r.diverged.is_none());
    r.series(Signal::Delta)
}

#[test]
fn four_dof_tends_to_two_dof_as_lateral_stiffness_grows() {
    let reference = delta_series(ModelKind::Torsional, 1e9);
    let mean = reference.iter().sum::<f64>() / reference.len() as f64;
    let spread = reference
        .iter()
        .map(|d| (d - mean).abs())
        .fold(0.0, f64::max);
    let diff = |ks: f64| {
        let d = delta_series(ModelKind::LateralTorsional, ks);
        assert_eq!(d.len(), reference.len());
        d.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / spread
    };
    // From 1e9 N/m up the lateral modes (>= 1.1e5 rad/s) lie above the mesh order z1*omega.
    let d9 = diff(1e9);
    let d10 = diff(1e10);
    let d11 = diff(1e11);
    eprintln!("max |delta_4dof - delta_2dof| / spread: ks=1e9 {d9:e}, 1e10 {d10:e}, 1e11 {d11:e}");
    assert!(
        d11 < 0.005,
        "4-DOF with stiff supports differs from Eq. 16 by {d11:e}"
    );
    for (a, b) in [(d9, d10), (d10, d11)] {
        let ratio = a / b;
        assert!(
            (4.0..=25.0).contains(&ratio),
            "difference should shrink ~10x per decade of k_s, got {ratio}"
        );
    }
}
