//! The classic single-DOF gear pair of Kahraman & Singh (J. Sound Vib. 142(1), 1990) with
//! ζ = 0.05, F_m = F_a = 0.1 and the transmission-error forcing F_a Ω² cos Ωτ (`--preset
//! ks1990`), run through the simulator and held against references that share no code with it
//! (`common/reference.rs`): the linear (always in contact) solution and its closed-form
//! contact-loss frequency, a one-term harmonic balance with the exact describing functions of
//! the dead zone, and the sum rule of the Lyapunov exponents (−2ζ, the trace of the damping).
//!
//! Method: every case starts on the orbit it is compared with (the linear steady state, or the
//! harmonic-balance orbit), so the run stays on that branch of the bistable response; x is the
//! mesh deflection δ = θ1 − e(τ) with e = F_a cos Ωτ, so θ1(0) = x(0) + F_a and θ1'(0) = x'(0).
#[path = "common/reference.rs"]
mod reference;

use gearscope_core::analysis::Impact;
use gearscope_core::lyapunov::{measure_case, LyapunovSettings};
use gearscope_core::model::ModelKind;
use gearscope_core::params::Params;
use gearscope_core::sim::{run_case, CaseResult, CaseSpec, Summary};
use gearscope_core::solver::{Method, State};
use gearscope_core::sweep::{run_sweep, SweepSpec};
use std::f64::consts::TAU;

/// The preset's damping ratio, mean and alternating force (assets/presets/ks1990.toml).
const ZETA: f64 = 0.05;
const F_MEAN: f64 = 0.1;
const F_ALT: f64 = 0.1;

fn ks1990() -> Params {
    let p = Params::preset("ks1990").expect("the ks1990 preset is valid");
    // The constants above are the preset's: the references are evaluated with them.
    match p.reduced {
        Some(gearscope_core::params::ReducedModel::Sdof(s)) => {
            assert_eq!((s.zeta, s.f_mean, s.f_alt), (ZETA, F_MEAN, F_ALT));
            assert_eq!(s.forcing, gearscope_core::params::SdofForcing::Te);
        }
        other => panic!("ks1990 is not an sdof set: {other:?}"),
    }
    p
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The pinion state whose oscillator coordinate is x(0) = `x0`, x'(0) = `v0` (e(0) = F_a,
/// e'(0) = 0; gear 2 is held).
fn start_at(x0: f64, v0: f64) -> State {
    State {
        t: 0.0,
        q: [0.0, x0 + F_ALT, 0.0, 0.0],
        v: [0.0, v0, 0.0, 0.0],
    }
}

/// A case of `periods` forcing periods at Ω = `omega` from `initial`, the model's default step,
/// the first half discarded; every step is analysed so that x_min is the orbit's, not that of a
/// coarser sampling.
fn sdof_case(omega: f64, periods: f64, initial: State) -> CaseSpec {
    let model = ModelKind::Sdof;
    let mut spec = CaseSpec::new(
        omega,
        periods * TAU / omega,
        Method::Newmark,
        model.default_dt(omega),
    );
    spec.model = model;
    spec.initial = initial;
    spec.transient_fraction = 0.5;
    spec.sample_every_step = true;
    spec
}

fn run(p: &Params, spec: &CaseSpec) -> CaseResult {
    let r = run_case(p, spec, &mut |_, _| {}).expect("a valid sdof case");
    assert!(r.diverged.is_none(), "Ω = {}: {:?}", spec.omega, r.diverged);
    r
}

/// (x_min, x_max, x_mean, x_a1) of a summary of the sdof model.
fn x_stats(s: &Summary) -> (f64, f64, f64, f64) {
    let x = s.oscillator.expect("an sdof summary reports x");
    (x.x_min, x.x_max, x.x_mean, x.x_a1)
}

/// The linear steady state x = 1 + F_m + X cos(Ωτ − φ), tan φ = 2ζΩ/(1 − Ω²), at τ = 0.
fn linear_start(omega: f64) -> State {
    let amplitude = reference::ks_linear_amplitude(ZETA, F_ALT, omega);
    let lag = (2.0 * ZETA * omega).atan2(1.0 - omega * omega);
    start_at(
        1.0 + F_MEAN + amplitude * lag.cos(),
        omega * amplitude * lag.sin(),
    )
}

/// The harmonic-balance orbit of the upper (impacting) branch at Ω: (x_m, X) and its start.
fn upper_branch_start(omega: f64) -> ((f64, f64), State) {
    // X ≤ 1 keeps out any double-sided solution (those need x_m − X < −1).
    let solutions =
        reference::ks_harmonic_balance_all(ZETA, F_MEAN, F_ALT * omega * omega, omega, 1.0, 2000);
    let (x_mean, amplitude) = *solutions
        .last()
        .unwrap_or_else(|| panic!("Ω = {omega}: no harmonic-balance solution"));
    let phase = reference::ks_harmonic_balance_phase(ZETA, omega, x_mean, amplitude);
    let start = start_at(
        x_mean + amplitude * phase.cos(),
        omega * amplitude * phase.sin(),
    );
    ((x_mean, amplitude), start)
}

#[test]
fn lower_branch_matches_the_linear_solution() {
    let p = ks1990();
    for omega in [0.5, 0.6, 0.68] {
        let amplitude = reference::ks_linear_amplitude(ZETA, F_ALT, omega);
        let mean = 1.0 + F_MEAN;
        // Below the contact loss the linear orbit never separates (x_min > 1).
        assert!(mean - amplitude > 1.0, "Ω = {omega}");
        let s = run(&p, &sdof_case(omega, 40.0, linear_start(omega))).summary(1);
        let (x_min, x_max, x_mean, x_a1) = x_stats(&s);
        eprintln!("Ω = {omega}: x_a1 {x_a1} vs {amplitude}, mean {x_mean}, {x_min}..{x_max}");
        // Newmark's average acceleration shifts the natural frequency by (ω dt)²/12 ≈ 3e-5:
        // the amplitude is that close, far inside 5e-4.
        assert!(
            rel(x_a1, amplitude) < 5e-4,
            "Ω = {omega}: x_a1 {x_a1} vs {amplitude}"
        );
        assert!((x_mean - mean).abs() < 1e-6, "Ω = {omega}: mean {x_mean}");
        assert!((x_min - (mean - amplitude)).abs() < 1e-4, "Ω = {omega}");
        assert!((x_max - (mean + amplitude)).abs() < 1e-4, "Ω = {omega}");
        assert_eq!(s.impact, Impact::None, "Ω = {omega}");
    }
}

#[test]
fn contact_loss_frequency_matches_the_closed_form() {
    let expected = reference::ks_linear_contact_loss(ZETA, F_MEAN, F_ALT);
    assert_eq!(expected.len(), 1, "{expected:?}");
    let expected = expected[0];
    // With F_a = F_m the quartic degenerates: F_a²Ω⁴ = F_m²((1 − Ω²)² + 4ζ²Ω²) gives
    // Ω² = 1/(2 − 4ζ²) by hand, Ω = 0.708881 for ζ = 0.05.
    assert!((expected - 1.0 / (2.0 - 4.0 * ZETA * ZETA).sqrt()).abs() < 1e-12);
    let p = ks1990();
    // x_min − 1 of the lower branch (each run from the linear steady state at its Ω, which
    // just past the contact loss is close to the slightly impacting orbit).
    let gap = |omega: f64| {
        let s = run(&p, &sdof_case(omega, 40.0, linear_start(omega))).summary(1);
        x_stats(&s).0 - 1.0
    };
    let (mut lo, mut hi) = (0.70, 0.715);
    let (gap_lo, gap_hi) = (gap(lo), gap(hi));
    assert!(gap_lo > 0.0 && gap_hi < 0.0, "{gap_lo} {gap_hi}");
    while hi - lo > 1e-5 {
        let mid = 0.5 * (lo + hi);
        if gap(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let crossing = 0.5 * (lo + hi);
    eprintln!("x_min = 1 at Ω = {crossing}; closed form {expected}");
    // The lower branch is the linear orbit up to where it touches x = 1, so the crossing is the
    // closed form's up to the integrator's amplitude error (~1e-5 in Ω): 5e-4 is generous.
    assert!(
        (crossing - expected).abs() < 5e-4,
        "{crossing} vs {expected}"
    );
}

#[test]
fn upper_branch_matches_harmonic_balance() {
    let p = ks1990();
    for omega in [0.8, 0.9, 1.0, 1.1, 1.2] {
        let ((x_mean, amplitude), start) = upper_branch_start(omega);
        // The balance itself says single-sided impacts: contact lost, back flank never hit.
        assert!(
            x_mean - amplitude < 1.0 && x_mean - amplitude > -1.0,
            "Ω = {omega}: {x_mean} ± {amplitude}"
        );
        let s = run(&p, &sdof_case(omega, 60.0, start)).summary(1);
        let (x_min, _, _, x_a1) = x_stats(&s);
        eprintln!("Ω = {omega}: x_a1 {x_a1}, harmonic balance X {amplitude}, x_min {x_min}");
        // One term neglects the harmonics the impacts excite: it comes out 1–3 % low here.
        assert!(
            rel(x_a1, amplitude) < 0.04,
            "Ω = {omega}: x_a1 {x_a1} vs harmonic balance {amplitude}"
        );
        assert_eq!(s.impact, Impact::Single, "Ω = {omega}: x_min {x_min}");
    }
}

/// (Ω, x_a1) of a continued Ω sweep over [0.5, 1.0], 101 points, ascending in Ω.
fn sweep_amplitudes(p: &Params, down: bool) -> Vec<(f64, f64)> {
    let model = ModelKind::Sdof;
    let mut spec = SweepSpec::new("omega", 0.5, 1.0, 101);
    spec.model = model;
    spec.omega = model.default_omega();
    spec.integrator.dt = model.default_dt(1.0);
    spec.t_min = model.default_t_min();
    spec.periods = model.default_periods();
    spec.continue_state = true;
    spec.down = down;
    spec.lyapunov = None;
    let points = run_sweep(p, &spec, None, &|| {}).expect("the sweep runs");
    assert_eq!(points.len(), 101);
    let mut out: Vec<(f64, f64)> = points
        .iter()
        .map(|pt| {
            assert!(pt.diverged.is_none(), "Ω = {}: {:?}", pt.omega, pt.diverged);
            (pt.omega, pt.delta_amplitude_fm)
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// The largest step |x_a1(i+1) − x_a1(i)| between neighbours: (i, the step, the median step).
fn largest_step(branch: &[(f64, f64)]) -> (usize, f64, f64) {
    let steps: Vec<f64> = branch.windows(2).map(|w| (w[1].1 - w[0].1).abs()).collect();
    let (i, largest) = steps
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("points");
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    (i, largest, sorted[sorted.len() / 2])
}

#[test]
fn sweep_up_and_down_shows_the_jump() {
    let p = ks1990();
    let up = sweep_amplitudes(&p, false);
    let down = sweep_amplitudes(&p, true);
    // Where the lower (nearly linear) and the upper (impacting) branch coexist, the sweep
    // coming down from the upper branch stays on it. The one-term harmonic balance
    // (reference::ks_harmonic_balance_all: three roots X between its folds) puts the folds at
    // Ω = 0.5515 and 0.7229; an independent RK4 continuation of the same equation (pure
    // Python, 256 steps a period, written to check this test, not part of the repository) ends
    // the lower branch between 0.7300 and 0.7325 and the upper one between 0.5850 and 0.5875:
    // the one-term balance misplaces the folds, which sit where the neglected impact harmonics
    // matter most. [0.60, 0.70] is inside both pairs.
    for (u, d) in up.iter().zip(&down) {
        assert!((u.0 - d.0).abs() < 1e-12);
        let omega = u.0;
        if (0.60..=0.70).contains(&omega) {
            assert!(
                d.1 > 3.0 * u.1,
                "Ω = {omega}: down {} not above up {}",
                d.1,
                u.1
            );
        }
        // Outside the overlap both sweeps reach the one orbit there is.
        if omega <= 0.55 || omega >= 0.75 {
            assert!(rel(d.1, u.1) < 1e-3, "Ω = {omega}: up {} down {}", u.1, d.1);
        }
    }
    for (name, branch, range) in [("up", &up, (0.705, 0.74)), ("down", &down, (0.54, 0.60))] {
        let (i, step, median) = largest_step(branch);
        let (below, above) = (branch[i].0, branch[i + 1].0);
        eprintln!("{name}: jump of {step} between Ω = {below} and {above} (median step {median})");
        assert!(
            step > 0.2 && step > 20.0 * median,
            "{name}: no jump (largest step {step}, median {median})"
        );
        // Up: the lower branch ends past the contact loss (0.7089) and at the independent
        // fold 0.730–0.7325 (HB 0.7229); down: at the fold 0.585–0.5875 (HB 0.5515).
        assert!(
            below >= range.0 && above <= range.1,
            "{name}: jump between Ω = {below} and {above}, not within {range:?}"
        );
        // On the low side of the jump the small amplitude, on the high side the large one.
        assert!(branch[i].1 < branch[i + 1].1, "{name}");
    }
}

#[test]
fn lyapunov_exponents_of_the_sdof() {
    let p = ks1990();
    let omega = 0.9;
    let (_, start) = upper_branch_start(omega);
    let mut spec = sdof_case(omega, 80.0, start);
    spec.sample_every_step = false;
    let r = run(&p, &spec);
    let settings = LyapunovSettings {
        exponents: 2,
        ..LyapunovSettings::default()
    };
    let l = measure_case(&p, &spec, &r, &settings).expect("the exponents are measured");
    eprintln!(
        "Ω = {omega}: λ = {:?} ± {:?}, sum {}, divergence {}",
        l.exponents_per_s, l.uncertainty_per_s, l.sum_per_s, l.divergence_mean_per_s
    );
    // One coordinate x: a two-dimensional phase space, two exponents.
    assert_eq!(l.exponents_per_s.len(), 2);
    assert_eq!(l.uncertainty_per_s.len(), 2);
    // The divergence of (x, x') ↦ (x', −2ζx' − f(x) + …) is −2ζ everywhere (the dead zone
    // acts on x only), so the sum of both exponents is −2ζ: with all exponents measured the
    // sum is log|det| of the step map, which needs no alignment of the vectors, and Newmark's
    // determinant differs from e^(−2ζ dt) by O(ζ³ dt³) a step.
    assert!(
        (l.divergence_mean_per_s + 2.0 * ZETA).abs() < 1e-9,
        "{}",
        l.divergence_mean_per_s
    );
    // That is far inside each exponent's own uncertainty (their errors cancel in the sum).
    let allowed = 1e-3 * 2.0 * ZETA;
    assert!(
        (l.sum_per_s + 2.0 * ZETA).abs() <= allowed,
        "sum {} vs {} (allowed {allowed})",
        l.sum_per_s,
        -2.0 * ZETA
    );
    // A stable period-1 orbit: λ1 < 0 beyond three uncertainties.
    let (lambda_1, u_1) = (l.exponents_per_s[0], l.uncertainty_per_s[0]);
    assert!(lambda_1 + 3.0 * u_1 < 0.0, "λ1 = {lambda_1} ± {u_1}");
    assert!(lambda_1 >= l.exponents_per_s[1]);
}
