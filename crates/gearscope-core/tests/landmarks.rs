//! The paper's tooth-impact landmarks with the default parameter set (conventional classes):
//! none at ω = 850, double-sided at 3850 and 4500, single-sided at 6000 rad/s (paper §3.2, Fig. 5).
mod common;

use gearscope_core::analysis::Impact;
use gearscope_core::sim::{run_case, CaseSpec};
use gearscope_core::solver::Method;

fn class_at(omega: f64) -> (Impact, Impact) {
    let p = common::defaults();
    let tc = 2.0 * std::f64::consts::PI / omega * 3.0;
    let spec = CaseSpec::new(omega, (0.1f64).max(10.0 * tc), Method::Newmark, 2.5e-7);
    let r = run_case(&p, &spec, &mut |_, _| {}).expect("valid");
    assert!(r.diverged.is_none());
    assert_eq!(
        r.stats.newton_unconverged, 0,
        "Newton must converge at every step"
    );
    let a = r.steady();
    (a.impact, a.impact_paper)
}

#[test]
fn no_impact_at_850() {
    let (c, paper) = class_at(850.0);
    assert_eq!(c, Impact::None);
    // Permanent contact under load: the paper's literal rule calls this single-sided.
    assert_eq!(paper, Impact::Single);
}

#[test]
fn double_sided_at_3850_and_4500() {
    assert_eq!(class_at(3850.0).0, Impact::Double);
    assert_eq!(class_at(4500.0).0, Impact::Double);
}

#[test]
fn single_sided_at_6000() {
    assert_eq!(class_at(6000.0).0, Impact::Single);
}
