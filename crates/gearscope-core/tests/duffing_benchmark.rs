//! The hardening Duffing oscillator x'' + 2ζx' + αx + γx³ = F cos Ωτ (`--preset duffing`:
//! ζ = 0.05, α = 1, γ = 0.1, F = 0.3) through the simulator, against what is known of it in
//! closed form: the linear limit γ = 0, the one-term harmonic balance on both stable branches
//! where the response is bistable, the exact period of the free undamped oscillation (the
//! complete elliptic integral, by the arithmetic–geometric mean) and the sum rule of the
//! Lyapunov exponents (−2ζ). Every expected value is computed here, from the equation.
//!
//! Method: the oscillator runs as the gear equations with a held gear and no backlash, so its x
//! is the pinion angle θ1 (no transmission error); a case starts on the orbit it is compared
//! with (x(0), x'(0) of that orbit) so that it stays on that branch.

use gearscope_core::lyapunov::{measure_case, LyapunovSettings};
use gearscope_core::model::ModelKind;
use gearscope_core::params::{DuffingSpec, Params, ReducedModel};
use gearscope_core::sim::{run_case, CaseResult, CaseSpec};
use gearscope_core::solver::{Method, Sample, State};
use std::f64::consts::TAU;

/// The preset's values (assets/presets/duffing.toml).
const ZETA: f64 = 0.05;
const ALPHA: f64 = 1.0;
const GAMMA: f64 = 0.1;
const FORCE: f64 = 0.3;

/// The duffing preset with `overrides` (`duffing.gamma=0`, …).
fn duffing(overrides: &[&str]) -> Params {
    let mut p = Params::preset("duffing").expect("the duffing preset is valid");
    assert_eq!(
        p.reduced,
        Some(ReducedModel::Duffing(DuffingSpec {
            zeta: ZETA,
            alpha: ALPHA,
            gamma: GAMMA,
            force: FORCE
        }))
    );
    p.apply_overrides(overrides).expect("valid test overrides");
    p
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The state x(0) = `x0`, x'(0) = `v0` (x is θ1).
fn start_at(x0: f64, v0: f64) -> State {
    State {
        t: 0.0,
        q: [0.0, x0, 0.0, 0.0],
        v: [0.0, v0, 0.0, 0.0],
    }
}

/// `periods` forcing periods at Ω = `omega` with step `dt`, the first half discarded.
fn duffing_case(omega: f64, periods: f64, dt: f64, initial: State) -> CaseSpec {
    let mut spec = CaseSpec::new(omega, periods * TAU / omega, Method::Newmark, dt);
    spec.model = ModelKind::Duffing;
    spec.initial = initial;
    spec.transient_fraction = 0.5;
    spec
}

fn run(p: &Params, spec: &CaseSpec) -> CaseResult {
    let r = run_case(p, spec, &mut |_, _| {}).expect("a valid duffing case");
    assert!(r.diverged.is_none(), "Ω = {}: {:?}", spec.omega, r.diverged);
    r
}

/// x_a1 (first harmonic amplitude at Ω) and x_mean of a finished case.
fn amplitude_and_mean(r: &CaseResult) -> (f64, f64) {
    let x = r
        .summary(1)
        .oscillator
        .expect("a duffing summary reports x");
    (x.x_a1, x.x_mean)
}

/// The one-term harmonic balance x = A cos(Ωτ − φ): (α − Ω² + ¾γA²)A = F cos φ and
/// 2ζΩA = F sin φ, so (α − Ω² + ¾γA²)²A² + (2ζΩA)² = F². With u = A² that is the cubic
/// c²u³ + 2acu² + (a² + (2ζΩ)²)u − F² = 0, a = α − Ω², c = ¾γ. Returns every A > 0, ascending.
fn harmonic_balance_amplitudes(omega: f64) -> Vec<f64> {
    let a = ALPHA - omega * omega;
    let c = 0.75 * GAMMA;
    let damping = (2.0 * ZETA * omega).powi(2);
    let cubic = [c * c, 2.0 * a * c, a * a + damping, -FORCE * FORCE];
    let value = |u: f64| ((cubic[0] * u + cubic[1]) * u + cubic[2]) * u + cubic[3];
    let slope = |u: f64| (3.0 * cubic[0] * u + 2.0 * cubic[1]) * u + cubic[2];
    real_cubic_roots(cubic)
        .into_iter()
        .map(|mut u| {
            // Newton polish of the closed form (the trigonometric form loses digits near a
            // double root).
            for _ in 0..3 {
                let d = slope(u);
                if d != 0.0 {
                    u -= value(u) / d;
                }
            }
            u
        })
        .filter(|&u| u > 0.0)
        .map(f64::sqrt)
        .collect()
}

/// Real roots of k₃u³ + k₂u² + k₁u + k₀ (k₃ ≠ 0), ascending. Method: the depressed cubic
/// t³ + pt + q (u = t − k₂/3k₃); three real roots by the trigonometric form when
/// 4p³ + 27q² < 0, else one by Cardano's formula.
fn real_cubic_roots([k3, k2, k1, k0]: [f64; 4]) -> Vec<f64> {
    let (b, c, d) = (k2 / k3, k1 / k3, k0 / k3);
    let p = c - b * b / 3.0;
    let q = 2.0 * b * b * b / 27.0 - b * c / 3.0 + d;
    let shift = -b / 3.0;
    let disc = q * q / 4.0 + p * p * p / 27.0;
    let mut roots = if disc < 0.0 {
        let r = 2.0 * (-p / 3.0).sqrt();
        let angle = (3.0 * q / (p * r)).clamp(-1.0, 1.0).acos() / 3.0;
        (0..3)
            .map(|k| r * (angle - TAU * k as f64 / 3.0).cos() + shift)
            .collect::<Vec<_>>()
    } else {
        let s = disc.sqrt();
        vec![(-q / 2.0 + s).cbrt() + (-q / 2.0 - s).cbrt() + shift]
    };
    roots.sort_by(f64::total_cmp);
    roots
}

/// The harmonic-balance orbit of amplitude A at Ω, at τ = 0.
fn balance_start(omega: f64, amplitude: f64) -> State {
    let in_phase = (ALPHA - omega * omega + 0.75 * GAMMA * amplitude * amplitude) * amplitude;
    let lag = (2.0 * ZETA * omega * amplitude).atan2(in_phase);
    start_at(amplitude * lag.cos(), omega * amplitude * lag.sin())
}

#[test]
fn cubic_roots_are_the_roots() {
    // (u − 1)(u − 2)(u − 4) = u³ − 7u² + 14u − 8, and u³ + u + 2 = (u + 1)(u² − u + 2).
    let three = real_cubic_roots([1.0, -7.0, 14.0, -8.0]);
    assert_eq!(three.len(), 3);
    for (root, expected) in three.iter().zip([1.0, 2.0, 4.0]) {
        assert!((root - expected).abs() < 1e-12, "{three:?}");
    }
    let one = real_cubic_roots([1.0, 0.0, 1.0, 2.0]);
    assert!(one.len() == 1 && (one[0] + 1.0).abs() < 1e-12, "{one:?}");
}

#[test]
fn linear_limit() {
    let p = duffing(&["duffing.gamma=0"]);
    for omega in [0.5, 0.9, 1.0, 1.1, 1.5] {
        let amplitude =
            FORCE / ((ALPHA - omega * omega).powi(2) + (2.0 * ZETA * omega).powi(2)).sqrt();
        let lag = (2.0 * ZETA * omega).atan2(ALPHA - omega * omega);
        let start = start_at(amplitude * lag.cos(), omega * amplitude * lag.sin());
        // A step of 0.02, finer than the default: Newmark's average acceleration errs by
        // (Ω dt)²/12 ≲ 5e-5 in the inertia term, which the resonance amplifies by up to
        // 1/(2ζ) = 10 near Ω = 1 (the default step's 2e-4 would make that 2e-3).
        let dt = 0.02;
        let r = run(&p, &duffing_case(omega, 40.0, dt, start));
        let (x_a1, x_mean) = amplitude_and_mean(&r);
        eprintln!("Ω = {omega}: x_a1 {x_a1} vs {amplitude}");
        assert!(
            rel(x_a1, amplitude) < 5e-4,
            "Ω = {omega}: {x_a1} vs {amplitude}"
        );
        assert!(
            x_mean.abs() < 1e-6 * amplitude,
            "Ω = {omega}: mean {x_mean}"
        );
    }
}

#[test]
fn upper_branch_matches_harmonic_balance() {
    // Bistable between the balance's folds at Ω ≈ 1.155 and 1.212 for F = 0.3 (at Ω = 1.3 the
    // cubic has one real root: the upper branch has already ended there).
    assert_eq!(harmonic_balance_amplitudes(1.3).len(), 1);
    let omega = 1.18;
    let roots = harmonic_balance_amplitudes(omega);
    assert_eq!(roots.len(), 3, "{roots:?}");
    let (small, large) = (roots[0], roots[2]);
    let p = duffing(&[]);
    for (name, amplitude, tolerance) in [("large", large, 0.03), ("small", small, 0.01)] {
        // The balance is a root of the amplitude equation itself.
        let a = ALPHA - omega * omega + 0.75 * GAMMA * amplitude * amplitude;
        let residual =
            (a * amplitude).powi(2) + (2.0 * ZETA * omega * amplitude).powi(2) - FORCE * FORCE;
        assert!(residual.abs() < 1e-12, "{name}: {residual}");
        let dt = ModelKind::Duffing.default_dt(omega);
        let r = run(
            &p,
            &duffing_case(omega, 100.0, dt, balance_start(omega, amplitude)),
        );
        let (x_a1, _) = amplitude_and_mean(&r);
        eprintln!("Ω = {omega}, {name} root {amplitude}: x_a1 {x_a1}");
        // Why one term is this close: the cubic's third harmonic is the largest one neglected,
        // A₃/A ≈ γA²/(4(9Ω² − α − 3γA²/2)) = 1.4 % on the large root (A ≈ 2.40) and 0.15 % on
        // the small one (A ≈ 0.83); it corrects the first harmonic through the cross terms of
        // x³ by an amount of that order (an RK4 check outside the repository put the balance
        // 0.5 % above the large branch and 0.03 % below the small one).
        assert!(
            rel(x_a1, amplitude) < tolerance,
            "Ω = {omega}, {name} root {amplitude}: x_a1 {x_a1}"
        );
    }
}

/// The exact period of x'' + αx + γx³ = 0 (γ ≥ 0) from x(0) = A, x'(0) = 0: x = A cn(ω₀τ, k)
/// with ω₀² = α + γA² and k² = γA²/(2ω₀²), period 4K(k)/ω₀; K(k) = π/(2 AGM(1, √(1 − k²)))
/// (Abramowitz & Stegun 17.6), so T = 2π/(ω₀ AGM(1, √(1 − k²))).
fn exact_free_period(amplitude: f64) -> f64 {
    let stiffness = ALPHA + GAMMA * amplitude * amplitude;
    let k2 = GAMMA * amplitude * amplitude / (2.0 * stiffness);
    let (mut a, mut g) = (1.0_f64, (1.0 - k2).sqrt());
    // Quadratic convergence: a handful of steps reach the rounding floor (a fixed count, as
    // a and g may end one unit in the last place apart).
    for _ in 0..30 {
        if (a - g).abs() <= 4.0 * f64::EPSILON * a {
            break;
        }
        (a, g) = (0.5 * (a + g), (a * g).sqrt());
    }
    TAU / (stiffness.sqrt() * a)
}

#[test]
fn backbone() {
    let p = duffing(&["duffing.zeta=0", "duffing.force=0"]);
    // A step of 0.005: Newmark's period error (ω dt)²/12 stays below 1e-5 at these amplitudes
    // (the largest linearised stiffness is α + 3γA² = 3.7 at A = 3).
    let dt = 0.005;
    for amplitude in [0.5, 1.0, 2.0, 3.0] {
        let expected = exact_free_period(amplitude);
        // The backbone of the one-term balance, Ω² = α + ¾γA², is off by more than the
        // tolerance at the larger amplitudes: the test tells the exact period from it.
        let one_term = TAU / (ALPHA + 0.75 * GAMMA * amplitude * amplitude).sqrt();
        if amplitude >= 2.0 {
            assert!(rel(one_term, expected) > 1e-3, "A = {amplitude}");
        }
        let mut spec = duffing_case(1.0, 30.0 * expected / TAU, dt, start_at(amplitude, 0.0));
        spec.sample_every_step = true;
        let mut trace: Vec<(f64, f64)> = Vec::new();
        let r = run_case(&p, &spec, &mut |_: u64, s: &Sample| {
            trace.push((s.t, s.delta))
        })
        .expect("a valid free oscillation");
        assert!(r.diverged.is_none(), "A = {amplitude}: {:?}", r.diverged);
        // Upward zero crossings by linear interpolation (x'' = 0 at x = 0: the interpolation
        // error is third order in the step).
        let crossings: Vec<f64> = trace
            .windows(2)
            .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
            .map(|w| w[0].0 + (0.0 - w[0].1) * (w[1].0 - w[0].0) / (w[1].1 - w[0].1))
            .collect();
        assert!(crossings.len() >= 20, "A = {amplitude}: {crossings:?}");
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        eprintln!("A = {amplitude}: period {period}, exact {expected}, one term {one_term}");
        assert!(
            rel(period, expected) < 1e-4,
            "A = {amplitude}: period {period} vs exact {expected}"
        );
        // Undamped and unforced: the amplitude stays A.
        let largest = trace.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
        assert!(
            rel(largest, amplitude) < 1e-3,
            "A = {amplitude}: max |x| {largest}"
        );
    }
    // K(0) = π/2: the small-amplitude limit is the linear period 2π/√α.
    assert!((exact_free_period(1e-9) - TAU / ALPHA.sqrt()).abs() < 1e-12);
}

#[test]
fn lyapunov_sum_is_minus_two_zeta() {
    let p = duffing(&[]);
    for omega in [1.0, 1.5] {
        // One harmonic-balance solution: a single attractor, reached from rest.
        assert_eq!(harmonic_balance_amplitudes(omega).len(), 1, "Ω = {omega}");
        let dt = ModelKind::Duffing.default_dt(omega);
        let spec = duffing_case(omega, 80.0, dt, State::rest());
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
        assert_eq!(l.exponents_per_s.len(), 2);
        // The divergence of (x, x') ↦ (x', F cos Ωτ − 2ζx' − αx − γx³) is −2ζ; the sum of all
        // exponents is the mean log-determinant of the step map, which Newmark gives to
        // O(ζ dt³) a step.
        assert!(
            (l.divergence_mean_per_s + 2.0 * ZETA).abs() < 1e-9,
            "Ω = {omega}: {}",
            l.divergence_mean_per_s
        );
        assert!(
            (l.sum_per_s + 2.0 * ZETA).abs() < 1e-3 * 2.0 * ZETA,
            "Ω = {omega}: sum {}",
            l.sum_per_s
        );
        // A stable period-1 orbit.
        let (lambda_1, u_1) = (l.exponents_per_s[0], l.uncertainty_per_s[0]);
        assert!(
            lambda_1 + 3.0 * u_1 < 0.0,
            "Ω = {omega}: λ1 = {lambda_1} ± {u_1}"
        );
    }
}
