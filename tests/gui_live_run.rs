//! The live simulation of the window, stepped synchronously without a window: it continues
//! from its state across changes, reports the steady analysis, runs under each integrator,
//! and puts its Poincaré points on whole revolutions of the driving gear.

use gearscope::app::state::*;
use gearscope_core::live::LiveRun;
use gearscope_core::params::Params;

#[test]
fn live_run_continues_from_its_state_and_reports_steady_analysis() {
    let p = Params::default_set();
    let mut run = LiveRun::new(p.clone(), 2000.0, AppState::default().integrator(), 0);
    // 0.1 s: past the settling time and one analysis window.
    run.advance(400_000);
    let s = run.snapshot();
    assert!(s.diverged.is_none());
    assert!(
        s.steady,
        "t = {} s, settle {} s",
        s.t_since_change_s, s.settle_s
    );
    assert!(s.spectrum.is_some() && s.impact.is_some());
    assert!(s.poincare.len() >= 8);
    assert!(!s.waterfall.is_empty());
    let last = *s.trace.last().unwrap();

    // A change continues from (q, v) with the time origin moved: no jump, analysis restarts.
    let mut p2 = p.clone();
    p2.mesh.b = 3e-5;
    run.set_params(p2, 2500.0, 1);
    run.advance(64);
    let s2 = run.snapshot();
    assert_eq!(s2.generation, 1);
    assert!(!s2.steady);
    let first = s2.trace[0];
    assert!(first.t < 2e-5, "time origin at the change: t = {}", first.t);
    // Within a few steps of the switch the state is where the old run left it.
    let scale_y = s.trace.iter().map(|x| x.q[0].abs()).fold(0.0, f64::max);
    assert!(
        (first.q[0] - last.q[0]).abs() < 0.5 * scale_y,
        "{} vs {}",
        first.q[0],
        last.q[0]
    );
    assert!((first.q[1] - last.q[1]).abs() < 1e-3);

    // Restart from rest.
    run.restart(2);
    let s3 = run.snapshot();
    assert!(s3.trace.is_empty() && s3.generation == 2);
}

/// The live run under each integrator: the same steady motion (impact class, δ extremes) at
/// ω = 6000 rad/s, where the three integrators of `integrate` agree (tests/convergence.rs);
/// and a switch of integrator continues from the current state.
#[test]
fn live_run_under_each_integrator_and_switching_between_them() {
    use gearscope_core::solver::Method;
    let p = Params::default_set();
    let mut results = Vec::new();
    for method in [Method::Newmark, Method::Rk4, Method::Adaptive] {
        let st = AppState {
            method,
            ..AppState::default()
        };
        let mut run = LiveRun::new(p.clone(), 6000.0, st.integrator(), 0);
        assert_eq!(run.integrator().method, method);
        // 0.06 s, in uneven chunks as the thread takes them.
        for n in [1u64, 7, 255, 4096].iter().cycle().take(200) {
            run.advance(*n);
        }
        for _ in 0..50 {
            if run.snapshot().stats.is_some() {
                break;
            }
            run.advance(20_000);
        }
        let s = run.snapshot();
        assert!(s.diverged.is_none(), "{method}: {:?}", s.diverged);
        let stats = s.stats.expect("steady within 0.3 s");
        results.push((method, s.impact.unwrap(), stats.delta_min, stats.delta_max));
    }
    let (_, impact0, lo0, hi0) = results[0];
    let spread = hi0 - lo0;
    for &(m, impact, lo, hi) in &results {
        assert_eq!(impact, impact0, "{m}");
        // The three runs agree to ~2e-5 of the spread over whole runs; 1e-3 leaves room
        // for the live window starting at a different sample.
        assert!(
            (lo - lo0).abs() < 1e-3 * spread && (hi - hi0).abs() < 1e-3 * spread,
            "{m}: [{lo:e}, {hi:e}] vs [{lo0:e}, {hi0:e}]"
        );
    }

    // Switching integrator keeps (q, v): the first sample after the switch is within one
    // sample interval's motion of the last one before.
    let mut st = AppState::default();
    let mut run = LiveRun::new(p.clone(), 2000.0, st.integrator(), 0);
    run.advance(100_000);
    let before = *run.snapshot().trace.last().unwrap();
    st.method = Method::Adaptive;
    run.set_integrator(st.integrator(), 1);
    run.advance(200);
    let s = run.snapshot();
    assert_eq!(
        (s.generation, run.integrator().method),
        (1, Method::Adaptive)
    );
    let after = s.trace[0];
    // `after.t` counts from the switch; `before` was at most one sample interval before it.
    let elapsed = after.t + s.sample_interval_s;
    let max_speed = s
        .trace
        .iter()
        .map(|x| x.v[0].abs())
        .fold(before.v[0].abs(), f64::max);
    assert!(
        (after.q[0] - before.q[0]).abs() <= 2.0 * max_speed * elapsed,
        "y1 jumped from {:e} to {:e}",
        before.q[0],
        after.q[0]
    );
}

/// Poincaré points lie at φ1 = ω1 t + phase1 = 2πm: from rest (phase1 = 0) and after a speed
/// change, where the forcing phases are carried over (phase1 = ω_old · t_switch).
#[test]
fn live_poincare_points_fall_on_whole_revolutions_of_the_driving_gear() {
    use std::f64::consts::TAU;
    let p = Params::default_set();
    let (w_old, w_new) = (2000.0, 2500.0);
    let mut run = LiveRun::new(p.clone(), w_old, AppState::default().integrator(), 0);
    // An odd number of steps, so the switch falls between samples and revolutions.
    let n_old = 200_003u64;
    run.advance(n_old);
    let s = run.snapshot();
    assert!(s.poincare.len() >= 8);
    // Rounded to the nearest step: within half a step of the exact crossing.
    let per_rev = s.integrator.dt * w_old / TAU;
    for x in &s.poincare {
        let revs = x.t * w_old / TAU;
        assert!(
            (revs - revs.round()).abs() <= 0.5 * per_rev + 1e-9,
            "t = {} s is {} revolutions",
            x.t,
            revs
        );
    }
    let t_switch = n_old as f64 * s.integrator.dt;
    run.set_params(p, w_new, 1);
    run.advance(200_001);
    let s2 = run.snapshot();
    assert!(s2.poincare.len() >= 8);
    let per_rev_new = s2.integrator.dt * w_new / TAU;
    for x in &s2.poincare {
        let revs = (w_old * t_switch + w_new * x.t) / TAU;
        assert!(
            (revs - revs.round()).abs() <= 0.5 * per_rev_new + 1e-9,
            "after the change: t = {} s is {} revolutions",
            x.t,
            revs
        );
    }
}
