//! The live simulation's stepping interface (`GridStepper`) against the whole-run `integrate`:
//! the fixed-step methods must give the same numbers however the run is chunked, the adaptive
//! method the same to its tolerance. (The methods' agreement with each other is in
//! tests/convergence.rs and, for the live run, tests/gui_state.rs.) ω = 6000 rad/s: a
//! periodic attractor; in the chaotic band (e.g. 3000 rad/s) differences of 1e-14 grow ×10
//! every ~30 µs and no pointwise comparison of two step sequences can hold.

use gearscope_core::model::LateralTorsionalModel;
use gearscope_core::params::Params;
use gearscope_core::solver::{integrate, GridStepper, IntegratorSettings, Method, RunStats, State};

const OMEGA: f64 = 6000.0;
const DT: f64 = 2.5e-7;
const STEPS: u64 = 8000;
const EVERY: u64 = 16;

const RTOL: f64 = 1e-10;

fn settings(method: Method, rtol: f64) -> IntegratorSettings {
    IntegratorSettings {
        method,
        dt: DT,
        rtol,
    }
}

/// δ every EVERY steps from `integrate` over STEPS steps, and the steps taken.
fn whole_run(method: Method, rtol: f64) -> (Vec<(f64, f64)>, u64) {
    let p = Params::default_set();
    let model = LateralTorsionalModel::new(&p, OMEGA);
    let mut s = State::rest();
    let mut out = Vec::new();
    let stats = integrate(
        &model,
        &settings(method, rtol),
        &mut s,
        STEPS as f64 * DT,
        EVERY,
        &mut |x| out.push((x.t, x.delta)),
    )
    .expect("runs");
    (out, stats.steps)
}

/// The same through a GridStepper advanced in uneven chunks (an empty one among them), with
/// the steps taken and the number of chunks.
fn chunked(method: Method) -> (Vec<(f64, f64)>, u64, u64) {
    let p = Params::default_set();
    let model = LateralTorsionalModel::new(&p, OMEGA);
    let mut g = GridStepper::new(
        model,
        &settings(method, RTOL),
        &State::rest(),
        DT * EVERY as f64,
    );
    let mut stats = RunStats::default();
    let mut out = vec![(0.0, 0.0)];
    let chunks = [1u64, 3, 0, 250, 17, 1024, 5];
    let mut i = 0;
    let mut last_k = 0;
    while g.index() < STEPS {
        let n = chunks[i % chunks.len()].min(STEPS - g.index());
        i += 1;
        let before = g.index();
        g.advance(n, &mut stats, &|k| k % EVERY == 0, &mut |k, x| {
            // Each wanted index once, in order, and the sample is the one at that index.
            assert_eq!(k, last_k + EVERY, "{method}");
            assert_eq!(k, (x.t / DT).round() as u64, "{method}: t = {}", x.t);
            last_k = k;
            out.push((x.t, x.delta))
        })
        .expect("runs");
        assert_eq!(g.index(), before + n);
    }
    assert_eq!(g.method(), method);
    (out, stats.steps, i as u64)
}

#[test]
fn fixed_step_methods_are_unchanged_by_chunking() {
    for method in [Method::Newmark, Method::Rk4] {
        let (a, steps_a) = whole_run(method, RTOL);
        let (b, steps_b, _) = chunked(method);
        assert_eq!(steps_a, steps_b, "{method}");
        assert_eq!(a.len(), b.len(), "{method}");
        // The first sample of `integrate` is the initial state (δ of the static error).
        for (x, y) in a.iter().zip(&b).skip(1) {
            assert_eq!(x.1.to_bits(), y.1.to_bits(), "{method} at t = {}", x.0);
        }
    }
}

#[test]
fn adaptive_method_is_unchanged_by_chunking_to_its_tolerance() {
    let (a, steps_whole) = whole_run(Method::Adaptive, RTOL);
    let (b, steps_chunked, chunks) = chunked(Method::Adaptive);
    // The accuracy the tolerance itself buys: against a run 100× tighter.
    let (reference, _) = whole_run(Method::Adaptive, RTOL / 100.0);
    // Each cut costs at most a step or two (the step-size proposal survives the cut).
    assert!(
        steps_chunked <= steps_whole + 2 * chunks,
        "{steps_chunked} steps in {chunks} chunks against {steps_whole} in one run"
    );
    assert_eq!(a.len(), b.len());
    let spread = a.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max)
        - a.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    let max_diff = |u: &[(f64, f64)], v: &[(f64, f64)]| {
        u.iter()
            .zip(v)
            .skip(1)
            .map(|(x, y)| {
                assert!((x.0 - y.0).abs() < 1e-12, "same sample times");
                (x.1 - y.1).abs()
            })
            .fold(0.0, f64::max)
            / spread
    };
    // Chunking only changes where the adaptive steps end: it may cost no more than the
    // tolerance already allows (both runs' errors against the reference, with a margin).
    let chunk = max_diff(&a, &b);
    let own = max_diff(&a, &reference);
    let chunked_error = max_diff(&b, &reference);
    eprintln!("of the spread: chunked vs whole {chunk:e}, whole vs reference {own:e}, chunked vs reference {chunked_error:e}");
    assert!(
        chunked_error <= 3.0 * own && chunk <= 3.0 * own,
        "chunked vs whole {chunk:e}, chunked vs reference {chunked_error:e}, whole vs reference {own:e}"
    );
}
