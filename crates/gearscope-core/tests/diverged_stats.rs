//! A diverged run counts the steps that ran (it used to report 0), and a sample whose mesh
//! force is not finite ends the run as diverged (a huge mesh error overflows the force while
//! the state is still finite).
mod common;

use gearscope_core::sim::{run_case, CaseSpec};
use gearscope_core::solver::Method;

#[test]
fn a_diverged_run_counts_its_steps_on_every_method() {
    let p = common::defaults();
    // RK4 past its stability limit: some finite steps, then far beyond the bound.
    for method in [Method::Rk4, Method::Newmark] {
        let mut q = p.clone();
        if method == Method::Newmark {
            q.mesh.e0 = 1e300;
        }
        let dt = if method == Method::Rk4 { 2e-5 } else { 2.5e-7 };
        let spec = CaseSpec::new(3000.0, 0.05, method, dt);
        let r = run_case(&q, &spec, &mut |_, _| {}).expect("valid spec");
        let d = r.diverged.clone().expect("diverges");
        assert!(r.stats.steps > 0, "{method}: {:?}", r.stats);
        assert_eq!(
            r.stats.steps,
            (d.t() / r.grid.dt).round() as u64,
            "{method}: the steps up to the one that diverged"
        );
    }
}

#[test]
fn an_infinite_mesh_force_is_never_handed_on_after_the_start() {
    let mut p = common::defaults();
    p.mesh.e0 = 1e300;
    let spec = CaseSpec::new(3000.0, 0.01, Method::Newmark, 2.5e-7);
    let mut handed = Vec::new();
    let r = run_case(&p, &spec, &mut |k, s| handed.push((k, s.mesh_force))).expect("valid spec");
    assert!(r.diverged.is_some());
    // Only the initial sample, which no step has checked, may hold it.
    assert!(
        handed.iter().all(|&(k, f)| k == 0 || f.is_finite()),
        "{handed:?}"
    );
}
