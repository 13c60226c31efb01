//! The sweep's fused path (`lyapunov::run_cases_measured`): the tangent vectors ride along the
//! last part of each run instead of re-running it. Carrying a run on must not change it, a
//! case's exponents must not depend on its neighbours, and they must measure what the separate
//! measurement (`measure_case`, from the first steady sample) measures.
use gearscope_core::lyapunov::{measure_case, run_cases_measured, LyapunovSettings, MotionClass};
use gearscope_core::params::Params;
use gearscope_core::sim::{run_cases, CaseResult, CaseSpec};
use gearscope_core::solver::Method;

fn cases(omegas: &[f64], t_end: f64) -> Vec<(Params, CaseSpec)> {
    let p = Params::default_set();
    omegas
        .iter()
        .map(|&w| (p.clone(), CaseSpec::new(w, t_end, Method::Newmark, 2.5e-7)))
        .collect()
}

/// Periodic (6000 rad/s), chaotic (3850), double-sided impacts (1500) and others: more cases
/// than lanes, so that lanes are refilled in both stages.
const MIXED: [f64; 10] = [
    6000.0, 3850.0, 1500.0, 2600.0, 4400.0, 5200.0, 3300.0, 900.0, 4900.0, 2100.0,
];

fn sweep_settings() -> LyapunovSettings {
    LyapunovSettings {
        exponents: 2,
        ..Default::default()
    }
}

/// Bit-for-bit equality of everything a run hands on.
fn assert_same_run(what: &str, a: &CaseResult, b: &CaseResult) {
    assert_eq!(a.steady.len(), b.steady.len(), "{what}: samples");
    for (k, (x, y)) in a.steady.iter().zip(&b.steady).enumerate() {
        let bits = |s: &gearscope_core::solver::Sample| {
            let mut v: Vec<u64> = s.q.iter().chain(&s.v).map(|x| x.to_bits()).collect();
            v.extend([s.t, s.delta, s.delta_dot, s.mesh_force].map(f64::to_bits));
            v
        };
        assert_eq!(bits(x), bits(y), "{what}: sample {k}");
    }
    assert_eq!(a.final_state, b.final_state, "{what}: final state");
    assert_eq!(a.stats.steps, b.stats.steps, "{what}: steps");
    assert_eq!(
        a.stats.newton_iterations, b.stats.newton_iterations,
        "{what}: Newton iterations"
    );
    assert_eq!(
        a.stats.newton_unconverged, b.stats.newton_unconverged,
        "{what}: unconverged steps"
    );
    assert_eq!(
        a.diverged.is_some(),
        b.diverged.is_some(),
        "{what}: diverged"
    );
}

/// A run whose last part is carried on by the tangent kernel is the plain run bit for bit.
#[test]
fn carrying_a_run_on_leaves_it_unchanged() {
    let omegas = MIXED;
    let cs = cases(&omegas, 0.02);
    let plain = run_cases(&cs);
    let measured = run_cases_measured(&cs, &sweep_settings(), &|| {});
    for ((w, p), (m, l)) in omegas.iter().zip(&plain).zip(&measured) {
        let (p, m) = (p.as_ref().unwrap(), m.as_ref().unwrap());
        assert_same_run(&format!("{w} rad/s"), p, m);
        assert!(
            matches!(l, Some(Ok(_))),
            "{w} rad/s: exponents measured: {l:?}"
        );
    }
}

/// A case's exponents are the same bit for bit measured alone and among nine others.
#[test]
fn a_carried_measurement_does_not_depend_on_its_neighbours() {
    let omegas = MIXED;
    let cs = cases(&omegas, 0.02);
    let together = run_cases_measured(&cs, &sweep_settings(), &|| {});
    for (i, case) in cs.iter().enumerate() {
        let alone = run_cases_measured(std::slice::from_ref(case), &sweep_settings(), &|| {});
        let (a, t) = (
            alone[0].1.as_ref().unwrap().as_ref().unwrap(),
            together[i].1.as_ref().unwrap().as_ref().unwrap(),
        );
        assert_eq!(a.exponents_per_s, t.exponents_per_s, "{} rad/s", omegas[i]);
        assert_eq!(
            a.uncertainty_per_s, t.uncertainty_per_s,
            "{} rad/s",
            omegas[i]
        );
        assert_eq!(a.motion, t.motion, "{} rad/s", omegas[i]);
    }
}

/// The carried measurement (vectors aligned over the last quarter window of the transient,
/// λ over the steady window) and the separate one (aligned over the first quarter of the
/// window, λ over a window's length from there) measure the same exponent: at a periodic
/// speed the decay rate of the least-damped perturbation, which both must find to within their
/// uncertainties, and at a chaotic speed a positive λ1 within their combined uncertainty.
#[test]
fn the_carried_and_the_separate_measurement_agree() {
    let p = Params::default_set();
    for (w, t_end, motion) in [
        (6000.0, 0.3, MotionClass::Periodic(1)),
        (3850.0, 0.2, MotionClass::Chaotic),
    ] {
        let spec = CaseSpec::new(w, t_end, Method::Newmark, 2.5e-7);
        let (r, l) = run_cases_measured(&[(p.clone(), spec.clone())], &sweep_settings(), &|| {})
            .pop()
            .unwrap();
        let carried = l.unwrap().unwrap();
        let separate = measure_case(&p, &spec, &r.unwrap(), &sweep_settings()).unwrap();
        let (a, b) = (carried.exponents_per_s[0], separate.exponents_per_s[0]);
        let sigma = carried.uncertainty_per_s[0].hypot(separate.uncertainty_per_s[0])
            + 1.0 / carried.measured_s;
        eprintln!(
            "{w} rad/s: carried λ1 = {a} ± {}, separate {b} ± {}",
            carried.uncertainty_per_s[0], separate.uncertainty_per_s[0]
        );
        assert!((a - b).abs() <= 3.0 * sigma, "{w} rad/s: {a} vs {b}");
        assert_eq!(carried.motion, motion, "{w} rad/s: {:?}", carried.evidence);
        assert_eq!(separate.motion, motion, "{w} rad/s");
    }
}
