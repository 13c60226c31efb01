//! The Newmark kernel ends its Newton iteration when the error left after a correction is below
//! TOL, using a contraction bound (one correction shrinks the error by at least that factor on a
//! smooth branch; see `kernel::contraction_bound`). Checked here against the textbook rule
//! (bound 1: stop only when the correction itself is below TOL), step by step along impacting
//! trajectories: from the same state both rules must give the same next state to far below TOL,
//! while the bound saves iterations. (Whole trajectories are not compared: these responses are
//! chaotic, and any two valid step rules part exponentially.)
use gearscope_core::kernel::{evaluate_exact, NewmarkLanes, NewmarkModel, StateLanes, TOL};
use gearscope_core::model::{LateralTorsionalModel, TorsionalModel};
use gearscope_core::params::Params;

fn compare(name: &str, model: &dyn NewmarkModel, rb: [f64; 2]) {
    let (dt, steps) = (2.5e-7, 40_000); // 10 ms from rest: many mesh cycles and impacts
    let k = model.kernel_constants();
    let mut s = StateLanes::<1> {
        t: [0.0],
        q: [[0.0]; 4],
        v: [[0.0]; 4],
    };
    let mut strict = NewmarkLanes::new(&k, [dt], &s);
    strict.set_contraction_bound(&k, 1.0);
    let (mut it_strict, mut it_loose) = (0u64, 0u64);
    let mut worst = 0.0f64;
    // The reported δ against δ evaluated at the accepted state.
    let mut worst_report = 0.0f64;
    let scale = [1.0, rb[0], 1.0, rb[1]];
    for _ in 0..steps {
        let mut loose = strict.clone();
        loose.reset_contraction_bound(&k);
        let mut s_loose = s;
        let rl = loose.step(&k, &mut s_loose);
        let rs = strict.step(&k, &mut s);
        assert!(
            !rs.unconverged[0] && !rl.unconverged[0],
            "{name}: Newton did not converge"
        );
        it_strict += rs.iterations[0] as u64;
        it_loose += rl.iterations[0] as u64;
        for i in 0..4 {
            worst = worst.max((s.q[i][0] - s_loose.q[i][0]).abs() * scale[i]);
        }
        let at_state = evaluate_exact(&k, &s_loose);
        worst_report = worst_report.max((at_state.delta[0] - rl.delta[0]).abs());
    }
    println!(
        "{name}: largest one-step difference {worst:.3e} m (TOL {TOL:e} m); \
         reported δ vs δ of the state {worst_report:.3e} m; \
         Newton iterations {it_strict} → {it_loose}"
    );
    // The reported δ is that of the last evaluation: within the largest accepted correction,
    // (4 + Σρ/rb)·TOL/bound ≈ 4e-9 m, of the state's (see newmark.rs).
    assert!(
        worst_report <= 400.0 * TOL,
        "{name}: reported δ is {worst_report:e} m off the state's"
    );
    assert!(
        worst <= 0.1 * TOL,
        "{name}: one-step difference {worst:e} m"
    );
    assert!(
        it_loose < it_strict,
        "{name}: the bound saved no iterations ({it_loose} vs {it_strict})"
    );
}

#[test]
fn contraction_bound_agrees_with_textbook_criterion() {
    let p = Params::default_set();
    let rb = [p.gear.rb1, p.gear.rb2];
    // Double-sided impacts (3850 rad/s) and single-sided impacts (6000 rad/s).
    for omega in [3850.0, 6000.0] {
        compare(
            &format!("4-DOF at {omega} rad/s"),
            &LateralTorsionalModel::new(&p, omega),
            rb,
        );
    }
    compare("Eq. 16 at 3850 rad/s", &TorsionalModel::new(&p, 3850.0), rb);
}
