//! The Poincaré section once per common period Tc is the stroboscopic map of the forcing: a
//! period-1 motion (of Tc) gives one point, where the once-per-revolution section of the same
//! run shows z2/gcd(z1, z2) branches; and `section_periods` lengthens the steady window so
//! that the section holds that many points, keeping the transient.
mod common;

use gearscope_core::sweep::{run_sweep, Section, SweepSpec};

#[test]
fn a_period_one_motion_is_one_point_once_per_tc() {
    let p = common::defaults();
    // 500 rad/s: periodic, no impact (the paper's low-speed regime).
    let mut spec = SweepSpec::omega_default(500.0, 500.0, 1);
    spec.section_periods = 12.0;
    let pts = run_sweep(&p, &spec, None, &|| {}).expect("sweep");
    let pt = &pts[0];
    assert!(pt.diverged.is_none());
    let spread = |s: &[&gearscope_core::solver::Sample]| {
        let (lo, hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x.q[0]), b.max(x.q[0]))
            });
        hi - lo
    };
    let per_tc = pt.section(Section::Tc);
    let per_rev = pt.section(Section::Revolution);
    assert!(per_tc.len() >= 12, "{} points once per Tc", per_tc.len());
    // Tc holds z2/gcd revolutions: one in that many of the revolution points (the window
    // need not start on a whole Tc).
    let revs = pt.revs_per_common_period as usize;
    assert!(revs > 1);
    assert!(
        per_rev.len().abs_diff(per_tc.len() * revs) < revs,
        "{} revolution points, {} Tc points",
        per_rev.len(),
        per_tc.len()
    );
    // The revolution section has distinct branches (the forcing is not periodic in one
    // revolution); the Tc section is one point, to far below their separation.
    let rev_spread = spread(&per_rev);
    let tc_spread = spread(&per_tc);
    assert!(
        rev_spread > 1e-7,
        "branches once per revolution: {rev_spread:e} m"
    );
    assert!(
        tc_spread < 1e-3 * rev_spread,
        "once per Tc: spread {tc_spread:e} m against {rev_spread:e} m"
    );
    // Every Tc point lies at a whole number of common periods.
    let tc = std::f64::consts::TAU / pt.omega * pt.revs_per_common_period as f64;
    for s in &per_tc {
        let k = s.t / tc;
        assert!((k - k.round()).abs() < 1e-6, "t = {} is {k} Tc", s.t);
    }
}

#[test]
fn section_periods_lengthen_the_window_not_the_transient() {
    let p = common::defaults();
    let mut spec = SweepSpec::omega_default(3000.0, 3000.0, 1);
    spec.t_min = 0.02;
    spec.periods = 0.0;
    let short = run_sweep(&p, &spec, None, &|| {}).expect("sweep");
    spec.section_periods = 40.0;
    let long = run_sweep(&p, &spec, None, &|| {}).expect("sweep");
    let (a, b) = (short[0].section(Section::Tc), long[0].section(Section::Tc));
    assert!(
        a.len() < 40 && b.len() >= 40,
        "{} then {} points",
        a.len(),
        b.len()
    );
    // The same transient: both windows start at the same time (to a revolution).
    let t_rev = std::f64::consts::TAU / 3000.0;
    let start = |s: &[&gearscope_core::solver::Sample]| s.first().map_or(f64::NAN, |x| x.t);
    assert!(
        (start(&a) - start(&b)).abs() <= 3.0 * t_rev + 1e-12,
        "windows start at {} and {}",
        start(&a),
        start(&b)
    );
}
