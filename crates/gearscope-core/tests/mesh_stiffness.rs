//! The time-varying mesh stiffness (issue #23, item 1) held against references that share no
//! code with the simulator (`common/reference.rs`) and against closed forms:
//! - the rectangular wave of a spur pair with contact ratio ε: its harmonics, mean and
//!   k_max/k_min against the closed-form Fourier series;
//! - the linear parametric oscillator x'' + 2ζx' + s(τ)x = 0 (the Duffing set with α = 1,
//!   γ = 0, F = 0 and the rectangular s of ε = 1.6) through Newmark, RK4 and DOPRI5, against
//!   its exact Floquet multipliers: growth inside the principal and secondary tongues at the
//!   rate ln|μ_max|/T, decay outside them, the tongue edges;
//! - the sum of the Lyapunov exponents with k(t): −2ζ for the single-DOF pair (Fourier and
//!   rectangular k), −tr(M⁻¹C) for the 4-DOF model with a rectangular k;
//! - the energy balance of the single-DOF pair with a moving stiffness over whole periods.
//!
//! Method of the growth rates: from a small state the oscillator is sampled once a mesh period
//! (stroboscopically, at τ = mT); once the subdominant Floquet solution has died out the norm
//! of (x, x') grows like |μ_max|^m, so the least-squares slope of ln‖(x, x')‖ against m over
//! the later samples, over T, is the growth rate. The system is linear: the size of the start
//! does not matter, only that it stays far from overflow.
mod common;
#[path = "common/reference.rs"]
mod reference;

use gearscope_core::lyapunov::{measure_case, LyapunovSettings};
use gearscope_core::mesh::{MeshStiffnessSpec, StiffnessKind, StiffnessShape};
use gearscope_core::model::{GearDynamics, ModelKind, OscillatorModel};
use gearscope_core::params::{Params, ReducedModel, SdofForcing, SdofSpec};
use gearscope_core::sim::{run_case, CaseSpec};
use gearscope_core::solver::{Dopri5, Method, Newmark, Rk4, RunStats, State};
use std::f64::consts::TAU;

// ---- 1. The rectangular wave ----

#[test]
fn rectangular_harmonics_match_the_closed_form() {
    for contact_ratio in [1.3, 1.6, 1.9] {
        for phase in [0.0, 0.3] {
            let what = format!("ε = {contact_ratio}, centre {phase}");
            let shape = StiffnessShape::of(&MeshStiffnessSpec {
                kind: StiffnessKind::Rectangular,
                contact_ratio,
                phase,
                ..Default::default()
            })
            .expect("a valid rectangular stiffness");
            let harmonics = shape.harmonics(12);
            assert_eq!(harmonics.len(), 12, "{what}");
            // Two evaluations of one closed form: rounding only (coefficients are below 1).
            for (i, &(alpha, beta)) in harmonics.iter().enumerate() {
                let (a, b) = reference::rectangular_fourier(contact_ratio, phase, i + 1);
                assert!(
                    (alpha - a).abs() <= 1e-12 && (beta - b).abs() <= 1e-12,
                    "{what}, n = {}: ({alpha}, {beta}) vs closed form ({a}, {b})",
                    i + 1
                );
            }
            // The wave itself, cell by cell, and its mean. Every zone edge of these cases is a
            // multiple of 0.05 cycles, so with 200 000 cells it falls on a cell boundary and the
            // midpoint rule is exact but for the sum's rounding (~1e-11).
            let cells = 200_000;
            let mut sum = 0.0;
            for j in 0..cells {
                let u = (j as f64 + 0.5) / cells as f64;
                let s = shape.relative(u);
                let want = reference::rectangular_stiffness(contact_ratio, phase, u);
                assert!((s - want).abs() <= 1e-15, "{what}, u = {u}: {s} vs {want}");
                assert_eq!(shape.relative(u - 3.0), s, "{what}: one period is 1 cycle");
                sum += s;
            }
            let mean = sum / cells as f64;
            assert!((mean - 1.0).abs() <= 1e-10, "{what}: mean {mean}");
            // One pair (1/ε) and two pairs (2/ε): k_max/k_min = 2, the maximum at the centre.
            let e = shape.extremes();
            assert!(
                (e.min - 1.0 / contact_ratio).abs() <= 1e-15,
                "{what}: {e:?}"
            );
            assert!(
                (e.max - 2.0 / contact_ratio).abs() <= 1e-15,
                "{what}: {e:?}"
            );
            assert!((e.max / e.min - 2.0).abs() <= 1e-14, "{what}: {e:?}");
            assert!((e.max_at_cycles - phase).abs() <= 1e-15, "{what}: {e:?}");
        }
    }
}

// ---- 2. The linear parametric oscillator against its exact Floquet multipliers ----

const CONTACT_RATIO: f64 = 1.6;
const CENTRE: f64 = 0.0;
/// x(0); x'(0) = 0. Small enough that 120 periods of the fastest growth (e^37) stay far from
/// where Newmark's absolute Newton tolerance (1e-11) could matter against rounding.
const X0: f64 = 1e-9;

/// Steps a mesh period for Newmark: 505 = 5·101 puts both jumps of s (at 0.3 and 0.7 cycles)
/// in the middle of a step, where the average-acceleration rule stays second order. At T/512
/// they fall at 0.6 and 0.4 of a step and the error is first order: 1.4e-4 per τ at Ω = 1.9
/// (measured with an independent re-implementation of the method), against 2.0e-6 here.
const NEWMARK_STEPS: u64 = 505;
/// Newmark runs: periods, and the first samples left out of the fit. After 40 periods the
/// subdominant solution is below (μ₂/μ₁)^40 < 1e-7 of the dominant one in every case below
/// (|μ₁/μ₂| ≥ 1.59) but at the tongue edges, where 120 periods are what it needs.
const PERIODS: usize = 120;
const SKIP: usize = 40;
/// Newmark against ln|μ_max|/T where the multipliers are real: the method's error at T/505,
/// measured ≤ 2.4e-6 per τ over these cases by an independent re-implementation (and 9×
/// smaller at T/1515, see `newmark_growth_rate_error_falls_as_dt_squared`); 4× that allowed.
const NEWMARK_TOLERANCE: f64 = 1e-5;
/// Where the multipliers are complex (outside the tongues with ζ > 0, both of modulus
/// e^(−ζT)) the state turns by arg μ a period and its norm oscillates about the exponential by
/// the ellipticity of the Floquet solution: that biases the 80-sample fit by 2.4e-5 per τ at
/// Ω = 1.5 (measured); 2e-4 allowed, 0.4 % of the rate ζ = 0.05.
const ROTATING_TOLERANCE: f64 = 2e-4;
/// RK4 steps a period. RK4 does not locate the jumps of s: across each it is first order, and
/// at T/2048 (jumps 0.4 and 0.6 of a step from its start, well away from its nodes) an
/// independent re-implementation measured ≤ 8.2e-5 per τ; 2e-4 allowed.
const RK4_STEPS: u64 = 2048;
const RK4_TOLERANCE: f64 = 2e-4;
/// DOPRI5: steps over the jumps by rejecting until its error estimate is met; the same
/// controller re-implemented independently measured ≤ 5e-9 per τ at rtol 1e-10.
const DOPRI5_RTOL: f64 = 1e-10;
const DOPRI5_TOLERANCE: f64 = 1e-6;
/// RK4 and DOPRI5 runs: periods and samples left out (|μ₁/μ₂| ≥ 1.59: below 1e-6 after 30).
const OTHER_PERIODS: usize = 100;
const OTHER_SKIP: usize = 30;

/// (ζ, Ω) inside a tongue: the principal one about Ω = 2 (ζ = 0 and 0.05) and the secondary
/// one about Ω = 1 (ζ = 0).
const GROWING: [(f64, f64); 7] = [
    (0.0, 1.9),
    (0.0, 2.0),
    (0.0, 2.1),
    (0.0, 0.99),
    (0.05, 1.9),
    (0.05, 2.0),
    (0.05, 2.1),
];
/// (ζ, Ω) outside every tongue: ζ = 0.05 below and between them, and at Ω = 0.99, where ζ = 0
/// is unstable but damping closes the secondary tongue.
const DECAYING: [(f64, f64); 3] = [(0.05, 1.5), (0.05, 0.8), (0.05, 0.99)];

/// x'' + 2ζx' + s(τ)x = 0 with the rectangular s (ε = 1.6, double-pair zone centred at 0).
fn parametric_oscillator(zeta: f64) -> Params {
    let text = format!(
        "[duffing]\nzeta = {zeta:?}\nalpha = 1.0\ngamma = 0.0\nforce = 0.0\n\
         [mesh_stiffness]\nkind = \"rectangular\"\ncontact_ratio = {CONTACT_RATIO:?}\n\
         phase = {CENTRE:?}\n"
    );
    Params::from_toml_str(&text).expect("a valid linear parametric oscillator")
}

/// ln|μ_max|/T of the exact monodromy matrix [1/τ].
fn exact_rate(zeta: f64, omega: f64) -> f64 {
    reference::max_floquet_growth_rate(1.0, zeta, omega, CONTACT_RATIO, CENTRE)
}

fn complex_multipliers(zeta: f64, omega: f64) -> bool {
    let m = reference::rectangular_monodromy(1.0, zeta, omega, CONTACT_RATIO, CENTRE);
    reference::floquet_multipliers(m)[0].1 != 0.0
}

/// The oscillator at x = X0 at rest: x is θ1 (no transmission error, gear 2 held).
fn start() -> State {
    State {
        t: 0.0,
        q: [0.0, X0, 0.0, 0.0],
        v: [0.0; 4],
    }
}

/// (x, x') at τ = mT, m = 0..=periods, by Newmark with `steps` steps a period.
fn newmark_strobe(p: &Params, omega: f64, steps: u64, periods: usize) -> Vec<[f64; 2]> {
    let model = OscillatorModel::new(p, omega);
    let dt = TAU / omega / steps as f64;
    let mut solver = Newmark::new(&model, dt, &start());
    let mut stats = RunStats::default();
    let mut strobe = vec![[X0, 0.0]];
    for _ in 0..periods {
        for _ in 0..steps {
            solver.step(&mut stats);
        }
        let s = solver.state();
        strobe.push([s.q[1], s.v[1]]);
    }
    strobe
}

/// As [`newmark_strobe`] by RK4 (on the exact time grid, as `solver::integrate` keeps it).
fn rk4_strobe(p: &Params, omega: f64, steps: u64, periods: usize) -> Vec<[f64; 2]> {
    let model = OscillatorModel::new(p, omega);
    let dt = TAU / omega / steps as f64;
    let mut rk4 = Rk4 { dt };
    let mut state = start();
    let mut stats = RunStats::default();
    let mut strobe = vec![[X0, 0.0]];
    for k in 1..=steps * periods as u64 {
        rk4.step(&model, &mut state, &mut stats);
        state.t = k as f64 * dt;
        if k % steps == 0 {
            strobe.push([state.q[1], state.v[1]]);
        }
    }
    strobe
}

/// As [`newmark_strobe`] by DOPRI5 (its dense output at τ = mT; no divergence bound: the
/// growth is the point).
fn dopri5_strobe(p: &Params, omega: f64, periods: usize) -> Vec<[f64; 2]> {
    let model = OscillatorModel::new(p, omega);
    let period = TAU / omega;
    let scales = *model.scales();
    // The error norm's length is the run's own (X0): the oscillator's unit scale would make
    // the absolute tolerance a tenth of this tiny state.
    let mut solver = Dopri5::new(DOPRI5_RTOL, X0, scales.rb_m, scales.mesh_mode_rad_s, period);
    let mut state = start();
    let mut stats = RunStats::default();
    let mut times = (0..=periods).map(|m| m as f64 * period);
    let mut strobe = Vec::new();
    // Half a period beyond the last sample, so that it is not lost to the rounding of t_end.
    let t_end = (periods as f64 + 0.5) * period;
    solver
        .integrate(
            &model,
            &mut state,
            t_end,
            &mut times,
            f64::INFINITY,
            &mut stats,
            &mut |s| strobe.push([s.q[1], s.v[1]]),
        )
        .expect("the adaptive run ends");
    assert_eq!(strobe.len(), periods + 1, "one sample a period");
    strobe
}

/// Least-squares slope of ln‖(x, x')‖ against the period index over the samples from `skip`
/// on, per unit τ.
fn fitted_rate(strobe: &[[f64; 2]], period: f64, skip: usize) -> f64 {
    let points: Vec<(f64, f64)> = strobe
        .iter()
        .enumerate()
        .skip(skip)
        .map(|(m, y)| (m as f64, y[0].hypot(y[1]).ln()))
        .collect();
    let n = points.len() as f64;
    let mean_m = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_ln = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points
        .iter()
        .map(|p| (p.0 - mean_m) * (p.1 - mean_ln))
        .sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_m).powi(2)).sum();
    sxy / sxx / period
}

/// The largest ‖(x, x')‖ of the run over its first.
fn growth_factor(strobe: &[[f64; 2]]) -> f64 {
    let first = strobe[0][0].hypot(strobe[0][1]);
    strobe
        .iter()
        .map(|y| y[0].hypot(y[1]) / first)
        .fold(0.0, f64::max)
}

/// The unstable interval of Ω that contains `inside` (scan of [0.5, 2.5], bisected to 1e-9).
fn tongue_around(zeta: f64, inside: f64) -> (f64, f64) {
    reference::unstable_intervals(1.0, zeta, CONTACT_RATIO, CENTRE, 0.5, 2.5, 2001)
        .into_iter()
        .find(|&(a, b)| a < inside && inside < b)
        .unwrap_or_else(|| panic!("ζ = {zeta}: no tongue around Ω = {inside}"))
}

/// Newmark: growth inside the tongues and decay outside them at ln|μ_max|/T; no secondary
/// tongue with ζ = 0.05.
#[test]
fn parametric_tongues_match_exact_floquet() {
    for (zeta, omega) in GROWING.into_iter().chain(DECAYING) {
        let exact = exact_rate(zeta, omega);
        let p = parametric_oscillator(zeta);
        let strobe = newmark_strobe(&p, omega, NEWMARK_STEPS, PERIODS);
        let rate = fitted_rate(&strobe, TAU / omega, SKIP);
        let allowed = if complex_multipliers(zeta, omega) {
            ROTATING_TOLERANCE
        } else {
            NEWMARK_TOLERANCE
        };
        eprintln!("ζ = {zeta}, Ω = {omega}: Newmark {rate:.7} vs Floquet {exact:.7} per τ");
        let growing = GROWING.contains(&(zeta, omega));
        assert_eq!(
            exact > 0.0,
            growing,
            "ζ = {zeta}, Ω = {omega}: the reference"
        );
        assert_eq!(rate > 0.0, growing, "ζ = {zeta}, Ω = {omega}: rate {rate}");
        assert!(
            (rate - exact).abs() <= allowed,
            "ζ = {zeta}, Ω = {omega}: rate {rate} vs ln|μ|/T = {exact} (allowed {allowed:e})"
        );
    }
    // The reference agrees that damping closes the secondary tongue: no unstable Ω about 1
    // with ζ = 0.05, the tongue about 0.99 with ζ = 0.
    assert!(
        reference::unstable_intervals(1.0, 0.05, CONTACT_RATIO, CENTRE, 0.8, 1.3, 2001).is_empty()
    );
    let (lower, upper) = tongue_around(0.0, 0.99);
    assert!(lower > 0.8 && upper < 1.3, "({lower}, {upper})");
}

/// Every integrator takes k(t): RK4 and DOPRI5 inside the tongues at ln|μ_max|/T.
#[test]
fn parametric_tongues_match_exact_floquet_with_rk4_and_dopri5() {
    for (zeta, omega) in GROWING {
        let exact = exact_rate(zeta, omega);
        let p = parametric_oscillator(zeta);
        let period = TAU / omega;
        let rk4 = fitted_rate(
            &rk4_strobe(&p, omega, RK4_STEPS, OTHER_PERIODS),
            period,
            OTHER_SKIP,
        );
        let dopri5 = fitted_rate(&dopri5_strobe(&p, omega, OTHER_PERIODS), period, OTHER_SKIP);
        eprintln!("ζ = {zeta}, Ω = {omega}: RK4 {rk4:.8}, DOPRI5 {dopri5:.8}, Floquet {exact:.8}");
        assert!(
            (rk4 - exact).abs() <= RK4_TOLERANCE,
            "ζ = {zeta}, Ω = {omega}: RK4 {rk4} vs {exact}"
        );
        assert!(
            (dopri5 - exact).abs() <= DOPRI5_TOLERANCE,
            "ζ = {zeta}, Ω = {omega}: DOPRI5 {dopri5} vs {exact}"
        );
    }
}

/// The simulator's tongues end where the exact ones do: 0.01 inside an edge it grows, 0.01
/// outside it decays (ζ = 0.05) or stays bounded (ζ = 0, multipliers on the unit circle).
#[test]
fn parametric_tongue_edges_match_exact_floquet() {
    for (zeta, inside) in [(0.05, 2.0), (0.0, 2.0), (0.0, 0.99)] {
        let p = parametric_oscillator(zeta);
        let (lower, upper) = tongue_around(zeta, inside);
        assert!(upper - lower > 0.05, "ζ = {zeta}: ({lower}, {upper})");
        for (edge, inward) in [(lower, 1.0), (upper, -1.0)] {
            let (omega_in, omega_out) = (edge + 0.01 * inward, edge - 0.01 * inward);
            let what = format!("ζ = {zeta}, edge {edge:.5}");
            let strobe_in = newmark_strobe(&p, omega_in, NEWMARK_STEPS, PERIODS);
            let strobe_out = newmark_strobe(&p, omega_out, NEWMARK_STEPS, PERIODS);
            let rate_in = fitted_rate(&strobe_in, TAU / omega_in, SKIP);
            let rate_out = fitted_rate(&strobe_out, TAU / omega_out, SKIP);
            let (exact_in, exact_out) = (exact_rate(zeta, omega_in), exact_rate(zeta, omega_out));
            eprintln!(
                "{what}: Ω = {omega_in:.5} {rate_in:.6} (exact {exact_in:.6}), \
                 Ω = {omega_out:.5} {rate_out:.6} (exact {exact_out:.6})"
            );
            // Inside, near the edge, the two multipliers are close and the subdominant one
            // dies slowly: the fit after 40 periods is good to ~1e-5 (measured); rates here are
            // ~0.007 (ζ = 0.05) and ~0.03 (ζ = 0).
            assert!(exact_in > 0.0 && rate_in > 0.0, "{what}: inside {rate_in}");
            assert!(
                (rate_in - exact_in).abs() <= 1e-4,
                "{what}: {rate_in} vs {exact_in}"
            );
            if zeta > 0.0 {
                assert!(
                    exact_out < 0.0 && rate_out < 0.0,
                    "{what}: outside {rate_out}"
                );
                assert!((rate_out - exact_out).abs() <= 1e-4, "{what}: {rate_out}");
            } else {
                // Neutral outside: the norm stays within the Floquet solutions' ellipticity
                // (≤ 6.7 measured), while inside it grows beyond 1e4 over the same periods.
                assert!(exact_out.abs() <= 1e-12, "{what}: exact {exact_out}");
                let (grown_in, grown_out) = (growth_factor(&strobe_in), growth_factor(&strobe_out));
                assert!(grown_out < 20.0, "{what}: outside grew {grown_out}×");
                assert!(grown_in > 1e3, "{what}: inside grew only {grown_in}×");
            }
        }
    }
}

/// Newmark's growth-rate error is second order in the step with the jumps mid-step: 9× smaller
/// at T/1515 than at T/505 (measured by an independent re-implementation; a first-order
/// treatment of k(t), e.g. taking it at the start of the step, would give 3×).
#[test]
fn newmark_growth_rate_error_falls_as_dt_squared() {
    let (zeta, omega) = (0.0, 1.9);
    let p = parametric_oscillator(zeta);
    let exact = exact_rate(zeta, omega);
    let errors: Vec<f64> = [NEWMARK_STEPS, 3 * NEWMARK_STEPS]
        .into_iter()
        .map(|steps| {
            let strobe = newmark_strobe(&p, omega, steps, PERIODS);
            (fitted_rate(&strobe, TAU / omega, SKIP) - exact).abs()
        })
        .collect();
    eprintln!("Ω = {omega}: growth-rate errors {errors:?} at T/505 and T/1515");
    assert!(errors[0] <= NEWMARK_TOLERANCE, "{errors:?}");
    let ratio = errors[0] / errors[1];
    assert!(
        ratio >= 6.0,
        "error ratio {ratio} (second order: 9): {errors:?}"
    );
}

// ---- 3. The sum of the Lyapunov exponents with k(t) ----

fn sdof_of(p: &Params) -> SdofSpec {
    match p.reduced {
        Some(ReducedModel::Sdof(s)) => s,
        other => panic!("not an sdof set: {other:?}"),
    }
}

/// The single-DOF pair with the rectangular stiffness of ε = 1.6 (ks1990 otherwise).
const RECTANGULAR_SDOF: &str = "[sdof]\nzeta = 0.05\nf_mean = 0.1\nf_alt = 0.1\nforcing = \"te\"\n\
     [mesh_stiffness]\nkind = \"rectangular\"\ncontact_ratio = 1.6\n";

/// How far the sum of all `dim` exponents may be from −tr(M⁻¹C) = −`trace`. With every
/// exponent measured the sum is ln|det| of the product of the Newmark step maps over the time
/// measured, over that time (no statistical uncertainty: it needs no alignment of the vectors).
/// For x'' + Cx' + K(t)x the step's determinant is
/// det(I − (dt/2)C + (dt²/4)K_n) / det(I + (dt/2)C + (dt²/4)K_{n+1}); regrouped by n, its log
/// is −dt·tr((I + (dt²/4)K_n)⁻¹C) + O((dt‖C‖)³) a step plus a telescoping remainder. So the sum
/// lies between −tr and −tr·(1 − b) with b = (dt²/4)·λ_max(M⁻¹K) ≥ 0 (k(t) or not), plus the
/// remainder's ends, at most dim·b over the time `measured`, plus the cubic term, below 1e-5 of
/// the trace for the steps here ((dt·λ_max(M⁻¹C)/2)²/3 ≤ 3.2e-6).
fn sum_allowed(trace: f64, dt: f64, largest_stiffness: f64, dim: usize, measured: f64) -> f64 {
    let b = 0.25 * dt * dt * largest_stiffness;
    trace.abs() * (b + 1e-5) + dim as f64 * b / measured
}

#[test]
fn lyapunov_sum_is_minus_trace_with_varying_stiffness() {
    // Single DOF: C = 2ζ, K = k(τ) f'(x) ≤ k_max.
    let fourier = Params::preset("sdof-tvms").expect("the sdof-tvms preset is valid");
    assert_eq!(fourier.mesh_stiffness.kind, StiffnessKind::Fourier);
    let fourier_max = 1.0
        + fourier
            .mesh_stiffness
            .cos
            .iter()
            .chain(&fourier.mesh_stiffness.sin)
            .map(|c| c.abs())
            .sum::<f64>();
    let rectangular = Params::from_toml_str(RECTANGULAR_SDOF).expect("a valid sdof set");
    for (name, p, omega, k_max) in [
        ("sdof-tvms", &fourier, 0.8, fourier_max),
        ("sdof-tvms", &fourier, 1.5, fourier_max),
        ("rectangular sdof", &rectangular, 1.2, 2.0 / 1.6),
        ("rectangular sdof", &rectangular, 2.0, 2.0 / 1.6),
    ] {
        let zeta = sdof_of(p).zeta;
        let kind = ModelKind::Sdof;
        let mut spec = CaseSpec::new(
            omega,
            80.0 * TAU / omega,
            Method::Newmark,
            kind.default_dt(omega),
        );
        spec.model = kind;
        let r = run_case(p, &spec, &mut |_, _| {}).expect("a valid sdof case");
        assert!(r.diverged.is_none(), "{name} Ω = {omega}: {:?}", r.diverged);
        let settings = LyapunovSettings {
            exponents: 2,
            ..LyapunovSettings::default()
        };
        let l = measure_case(p, &spec, &r, &settings).expect("the exponents are measured");
        let allowed = sum_allowed(2.0 * zeta, r.grid.dt, k_max, 2, l.measured_s);
        eprintln!(
            "{name} Ω = {omega}: λ = {:?}, sum {} vs {} (allowed {allowed:e})",
            l.exponents_per_s,
            l.sum_per_s,
            -2.0 * zeta
        );
        assert_eq!(l.exponents_per_s.len(), 2, "{name}");
        assert!(
            (l.sum_per_s + 2.0 * zeta).abs() <= allowed,
            "{name} Ω = {omega}: sum {} vs {}",
            l.sum_per_s,
            -2.0 * zeta
        );
        // The divergence −2ζ, integrated by the trapezoidal rule: exact but for rounding.
        assert!((l.divergence_mean_per_s + 2.0 * zeta).abs() <= 1e-9 * zeta);
    }

    // 4-DOF with ρ = 0 (so that C is the constant matrix of the linear model): M = diag(m1,
    // J1, m2, J2), C = diag(cs1, ct1, cs2, ct2) + c_m w wᵀ with w = (1, rb1, −1, −rb2).
    let p = common::with(&[
        "mesh_stiffness.kind=rectangular",
        "mesh_stiffness.contact_ratio=1.6",
        "gear.rho1=0",
        "gear.rho2=0",
    ]);
    let (g, s) = (&p.gear, &p.support);
    let mass = [g.m1, g.j1, g.m2, g.j2];
    let mesh_gain: f64 = [1.0, g.rb1, -1.0, -g.rb2]
        .iter()
        .zip(mass)
        .map(|(w, m)| w * w / m)
        .sum();
    let trace = [s.cs1, s.ct1, s.cs2, s.ct2]
        .iter()
        .zip(mass)
        .map(|(c, m)| c / m)
        .sum::<f64>()
        + p.mesh.cm * mesh_gain;
    // λ_max(M⁻¹K) ≤ k_max·wᵀM⁻¹w + the largest support stiffness over its mass (Weyl).
    let support_max = [s.ks1, s.kt1, s.ks2, s.kt2]
        .iter()
        .zip(mass)
        .map(|(k, m)| k / m)
        .fold(0.0, f64::max);
    let k_max = 2.0 / 1.6 * p.mesh.km * mesh_gain + support_max;
    let omega = 3850.0;
    let spec = CaseSpec::new(omega, 0.03, Method::Newmark, 2.5e-7);
    let r = run_case(&p, &spec, &mut |_, _| {}).expect("a valid 4-DOF case");
    assert!(r.diverged.is_none(), "{:?}", r.diverged);
    let l = measure_case(&p, &spec, &r, &LyapunovSettings::default()).expect("measured");
    let allowed = sum_allowed(trace, r.grid.dt, k_max, 8, l.measured_s);
    eprintln!(
        "4-DOF rectangular ω = {omega}: sum {} vs −tr(M⁻¹C) = {} (allowed {allowed:e}), \
         divergence {}",
        l.sum_per_s, -trace, l.divergence_mean_per_s
    );
    assert_eq!(l.exponents_per_s.len(), 8);
    assert!(
        (l.sum_per_s + trace).abs() <= allowed,
        "sum {} vs {}",
        l.sum_per_s,
        -trace
    );
    assert!((l.divergence_mean_per_s + trace).abs() <= 1e-9 * trace);
}

// ---- 4. Energy with a moving stiffness ----

/// E = ½x'² + ½k(τ)f(x)² − F_m x of x'' + 2ζx' + k(τ)f(x) = F_m − ë changes by
/// dE/dτ = −2ζx'² − ë x' + ½k'(τ)f(x)² (f f' = f for the dead zone): over whole periods of a
/// periodic steady state, with single-sided impacts, the change equals the work of the three
/// terms; without the moving stiffness's ½k'f² it does not by far.
#[test]
fn mesh_work_balances_energy_over_a_period() {
    let p = Params::preset("sdof-tvms").expect("the sdof-tvms preset is valid");
    let sdof = sdof_of(&p);
    assert_eq!(sdof.forcing, SdofForcing::Te);
    assert_eq!(p.mesh_stiffness.kind, StiffnessKind::Fourier);
    let (zeta, f_mean, f_alt) = (sdof.zeta, sdof.f_mean, sdof.f_alt);
    let (cos, sin) = (
        p.mesh_stiffness.cos.as_slice(),
        p.mesh_stiffness.sin.as_slice(),
    );
    let omega = 0.8;
    // k(τ) = 1 + Σ cosₙ cos nΩτ + sinₙ sin nΩτ (mesh phase Ωτ) and k'(τ), analytically.
    let harmonics = cos.len().max(sin.len());
    let coefficient = |list: &[f64], i: usize| list.get(i).copied().unwrap_or(0.0);
    let k = |tau: f64| {
        1.0 + (0..harmonics)
            .map(|i| {
                let w = (i + 1) as f64 * omega;
                coefficient(cos, i) * (w * tau).cos() + coefficient(sin, i) * (w * tau).sin()
            })
            .sum::<f64>()
    };
    let k_rate = |tau: f64| {
        (0..harmonics)
            .map(|i| {
                let w = (i + 1) as f64 * omega;
                w * (coefficient(sin, i) * (w * tau).cos() - coefficient(cos, i) * (w * tau).sin())
            })
            .sum::<f64>()
    };
    // The transmission error e = F_a cos Ωτ, so x = θ1 − e, x' = θ1' − ė, −ë = F_a Ω² cos Ωτ.
    let e = |tau: f64| f_alt * (omega * tau).cos();
    let e_rate = |tau: f64| -f_alt * omega * (omega * tau).sin();
    let e_acc = |tau: f64| -f_alt * omega * omega * (omega * tau).cos();
    let f = reference::dead_zone;
    let energy =
        |&(tau, x, xd): &(f64, f64, f64)| 0.5 * xd * xd + 0.5 * k(tau) * f(x) * f(x) - f_mean * x;
    let power = |&(tau, x, xd): &(f64, f64, f64)| {
        [
            -2.0 * zeta * xd * xd,
            -e_acc(tau) * xd,
            0.5 * k_rate(tau) * f(x) * f(x),
        ]
    };

    let steps_per_period = 1024u64;
    let dt = TAU / omega / steps_per_period as f64;
    let model = OscillatorModel::new(&p, omega);
    let mut solver = Newmark::new(&model, dt, &State::rest());
    let mut stats = RunStats::default();
    for _ in 0..60 * steps_per_period {
        solver.step(&mut stats);
    }
    let record = |s: &State| (s.t, s.q[1] - e(s.t), s.v[1] - e_rate(s.t));
    let mut samples = vec![record(&solver.state())];
    for _ in 0..10 * steps_per_period {
        let smp = solver.step(&mut stats);
        let now = record(&solver.state());
        // The simulator's own δ is this x (its last Newton evaluation's, within ~1e-8).
        assert!(
            (smp.delta - now.1).abs() <= 1e-6,
            "{} vs {}",
            smp.delta,
            now.1
        );
        samples.push(now);
    }
    assert!(
        samples.iter().any(|s| s.1 < 1.0) && samples.iter().all(|s| s.1 > -1.0),
        "single-sided impacts expected: the dead zone must act"
    );

    // Trapezoid on every step's samples; |terms| integrated too, for the tolerance.
    let mut work = [0.0; 3];
    let mut size = 0.0;
    for pair in samples.windows(2) {
        let h = pair[1].0 - pair[0].0;
        let (a, b) = (power(&pair[0]), power(&pair[1]));
        for i in 0..3 {
            work[i] += 0.5 * h * (a[i] + b[i]);
            size += 0.5 * h * (a[i].abs() + b[i].abs());
        }
    }
    let change = energy(&samples[samples.len() - 1]) - energy(&samples[0]);
    let balance: f64 = work.iter().sum();
    // Newmark's energy error and the trapezoid rule are both O((Ω dt)²) of the work done; an
    // independent re-implementation measured (change − balance) ≤ 0.2·(Ω dt)²·Σ|work| here.
    let allowed = (omega * dt).powi(2) * size;
    eprintln!("Ω = {omega}: ΔE = {change:e}, work {work:?} (sum {balance:e}); allowed {allowed:e}");
    assert!(
        (change - balance).abs() <= allowed,
        "ΔE = {change} vs work {balance} (allowed {allowed:e})"
    );
    let without_moving_stiffness = work[0] + work[1];
    assert!(
        (change - without_moving_stiffness).abs() > 100.0 * allowed,
        "the ½k'f² work ({}) must be far beyond the tolerance {allowed:e}",
        work[2]
    );
}
