//! Self-checks of the independent reference solutions in `common/reference.rs` (issue #23):
//! each closed form against a second, independent method (numerical quadrature, a plain RK4
//! integration, a textbook limit or a hand-derived root), before the simulator is held to them.
#[path = "common/reference.rs"]
mod reference;

use reference::*;
use std::f64::consts::TAU;

/// Contact ratios and double-zone centres used throughout, including a zone that wraps
/// through phase 0 (ε = 1.85 centred at 0.9).
const CASES: [(f64, f64); 3] = [(1.6, 0.0), (1.35, 0.3), (1.85, 0.9)];

/// Midpoint rule over one cycle of g(phase in cycles).
fn cycle_average(samples: usize, g: impl Fn(f64) -> f64) -> f64 {
    (0..samples)
        .map(|i| g((i as f64 + 0.5) / samples as f64))
        .sum::<f64>()
        / samples as f64
}

#[test]
fn rectangular_fourier_matches_numerical_integral() {
    // Midpoint rule on a wave with two jumps of 1/ε: error ≤ 2·(2/ε)/N per coefficient.
    let samples = 400_000;
    for (eps, centre) in CASES {
        let wave = |u: f64| rectangular_stiffness(eps, centre, u);
        let mean = cycle_average(samples, wave);
        assert!((mean - 1.0).abs() < 1e-5, "mean {mean} at ε = {eps}");
        for n in 1..=6 {
            let arg = |u: f64| TAU * n as f64 * u;
            let a = 2.0 * cycle_average(samples, |u| wave(u) * arg(u).cos());
            let b = 2.0 * cycle_average(samples, |u| wave(u) * arg(u).sin());
            let (a_closed, b_closed) = rectangular_fourier(eps, centre, n);
            assert!(
                (a - a_closed).abs() < 2e-5 && (b - b_closed).abs() < 2e-5,
                "ε {eps}, c {centre}, n {n}: quadrature ({a}, {b}), closed ({a_closed}, {b_closed})"
            );
        }
    }
}

#[test]
fn rectangular_pieces_cover_one_cycle_with_mean_one() {
    for (eps, centre) in CASES {
        let pieces = rectangular_pieces(eps, centre);
        let length: f64 = pieces.iter().map(|p| p.0).sum();
        let mean: f64 = pieces.iter().map(|p| p.0 * p.1).sum();
        assert!((length - 1.0).abs() < 1e-15 && (mean - 1.0).abs() < 1e-15);
        let double: f64 = pieces.iter().filter(|p| p.1 > 1.5 / eps).map(|p| p.0).sum();
        assert!(
            (double - (eps - 1.0)).abs() < 1e-15,
            "double zone {double} at ε = {eps}"
        );
    }
}

fn det(m: [[f64; 2]; 2]) -> f64 {
    m[0][0] * m[1][1] - m[0][1] * m[1][0]
}

#[test]
fn monodromy_determinant_obeys_liouville() {
    // (k̄, ζ, Ω): underdamped, near-critical in the single zone (k = 0.4/1.6 = ζ²), overdamped.
    let cases = [
        (1.0, 0.05, 1.3),
        (1.0, 0.0, 2.0),
        (0.4, 0.5, 0.9),
        (1.0, 1.2, 3.0),
        (3.0, 0.3, 0.31),
    ];
    for (k_mean, zeta, omega) in cases {
        for (eps, centre) in CASES {
            let m = rectangular_monodromy(k_mean, zeta, omega, eps, centre);
            let expected = (-2.0 * zeta * TAU / omega).exp();
            let relative = (det(m) - expected).abs() / expected;
            assert!(
                relative < 1e-12,
                "k̄ {k_mean} ζ {zeta} Ω {omega} ε {eps}: {relative:e}"
            );
        }
    }
}

/// Multipliers sorted by (modulus, imaginary part), for comparing sets.
fn sorted(mut mu: [(f64, f64); 2]) -> [(f64, f64); 2] {
    mu.sort_by(|p, q| {
        (p.0.hypot(p.1), p.1)
            .partial_cmp(&(q.0.hypot(q.1), q.1))
            .unwrap()
    });
    mu
}

#[test]
fn constant_stiffness_multipliers_are_exp_lambda_t() {
    let omega = 1.7;
    let period = TAU / omega;
    // Underdamped: λ = −ζ ± i√(k − ζ²).
    let (k, zeta): (f64, f64) = (1.0, 0.05);
    let wd = (k - zeta * zeta).sqrt();
    let decay = (-zeta * period).exp();
    let expected = sorted([
        (decay * (wd * period).cos(), decay * (wd * period).sin()),
        (decay * (wd * period).cos(), -decay * (wd * period).sin()),
    ]);
    for eps in [1.0, 1.0 + 1e-10] {
        let mu = sorted(floquet_multipliers(rectangular_monodromy(
            k, zeta, omega, eps, 0.2,
        )));
        for (got, want) in mu.iter().zip(expected.iter()) {
            assert!(
                (got.0 - want.0).abs() < 1e-8 && (got.1 - want.1).abs() < 1e-8,
                "ε {eps}: {got:?} vs {want:?}"
            );
        }
    }
    // Overdamped: λ = −ζ ± √(ζ² − k), real.
    let (k, zeta): (f64, f64) = (1.0, 2.0);
    let r = (zeta * zeta - k).sqrt();
    let mu = sorted(floquet_multipliers(rectangular_monodromy(
        k, zeta, omega, 1.0, 0.0,
    )));
    let want = [((-zeta - r) * period).exp(), ((-zeta + r) * period).exp()];
    for (got, want) in mu.iter().zip(want) {
        // Accurate relative to the largest eigenvalue: the small one comes from det Φ, itself a
        // difference of products of order μ_max².
        assert!(
            (got.0 - want).abs() <= 1e-12 * mu[1].0 && got.1 == 0.0,
            "{got:?} vs {want}"
        );
    }
    // Critical (defective Φ: its eigenvalues are only √ε_machine accurate): trace and determinant.
    let (k, zeta) = (1.0, 1.0);
    let m = rectangular_monodromy(k, zeta, omega, 1.0, 0.0);
    let e = (-period).exp();
    assert!((m[0][0] + m[1][1] - 2.0 * e).abs() < 1e-14 && (det(m) - e * e).abs() < 1e-15);
    assert!(floquet_multipliers(m)
        .iter()
        .all(|mu| (mu.0 - e).abs() < 1e-7 && mu.1.abs() < 1e-7));
}

/// Monodromy by RK4 with `steps` equal steps per constant piece (steps land on the jumps).
fn rk4_monodromy(
    k_mean: f64,
    zeta: f64,
    omega: f64,
    eps: f64,
    centre: f64,
    steps: usize,
) -> [[f64; 2]; 2] {
    let period = TAU / omega;
    let mut columns = [[1.0, 0.0], [0.0, 1.0]];
    for column in columns.iter_mut() {
        let (mut x, mut v) = (column[0], column[1]);
        for (length, relative) in rectangular_pieces(eps, centre) {
            let k = k_mean * relative;
            let h = length * period / steps as f64;
            let f = |x: f64, v: f64| (v, -2.0 * zeta * v - k * x);
            for _ in 0..steps {
                let k1 = f(x, v);
                let k2 = f(x + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
                let k3 = f(x + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
                let k4 = f(x + h * k3.0, v + h * k3.1);
                x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            }
        }
        *column = [x, v];
    }
    [
        [columns[0][0], columns[1][0]],
        [columns[0][1], columns[1][1]],
    ]
}

#[test]
fn closed_form_monodromy_matches_rk4_integration() {
    let cases = [
        (1.0, 0.05, 1.3, 1.6, 0.1),
        (2.5, 0.3, 0.7, 1.35, 0.8),
        (1.0, 1.2, 2.0, 1.9, 0.5),
        (1.0, 0.0, 1.9, 1.6, 0.0),
    ];
    for (k_mean, zeta, omega, eps, centre) in cases {
        let exact = rectangular_monodromy(k_mean, zeta, omega, eps, centre);
        let rk4 = rk4_monodromy(k_mean, zeta, omega, eps, centre, 4000);
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (exact[i][j] - rk4[i][j]).abs() < 1e-9,
                    "{:?}: {exact:?} vs {rk4:?}",
                    (k_mean, zeta, omega)
                );
            }
        }
    }
}

#[test]
fn multipliers_do_not_depend_on_where_the_double_zone_sits() {
    // Moving the double zone is a time shift: Φ changes by similarity, the multipliers do not.
    for omega in [0.95, 1.9, 2.05] {
        let a = sorted(floquet_multipliers(rectangular_monodromy(
            1.0, 0.02, omega, 1.6, 0.0,
        )));
        let b = sorted(floquet_multipliers(rectangular_monodromy(
            1.0, 0.02, omega, 1.6, 0.37,
        )));
        for (p, q) in a.iter().zip(b.iter()) {
            assert!(
                (p.0 - q.0).abs() < 1e-10 && (p.1.abs() - q.1.abs()).abs() < 1e-10,
                "Ω {omega}: {a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn principal_tongue_agrees_with_first_order_averaging() {
    let (eps, centre) = (1.6, 0.0);
    let (a1, b1) = rectangular_fourier(eps, centre, 1);
    let c1 = a1.hypot(b1);
    for zeta in [0.0, 0.05] {
        let tongues = unstable_intervals(1.0, zeta, eps, centre, 1.5, 2.5, 201);
        assert_eq!(tongues.len(), 1, "ζ {zeta}: {tongues:?}");
        let (lo, hi) = tongues[0];
        let (est_lo, est_hi) =
            principal_tongue_estimate(1.0, zeta, eps, centre).expect("open tongue");
        // Second-order terms (c₁² ≈ 0.14 and the second harmonic) shift it by a few percent.
        let (half, est_half) = (0.5 * (hi - lo), 0.5 * (est_hi - est_lo));
        assert!(
            (half / est_half - 1.0).abs() < 0.1,
            "ζ {zeta}: half-width {half} vs {est_half}"
        );
        assert!(
            (0.5 * (lo + hi) - 2.0).abs() < 0.02,
            "ζ {zeta}: centre {}",
            0.5 * (lo + hi)
        );
        let centre_rate = max_floquet_growth_rate(1.0, zeta, 2.0, eps, centre);
        let est_rate = 0.25 * c1 - zeta;
        assert!(
            (centre_rate / est_rate - 1.0).abs() < 0.1,
            "ζ {zeta}: rate {centre_rate} vs {est_rate}"
        );
    }
}

#[test]
fn tongue_edges_are_sign_changes_of_the_growth() {
    for zeta in [0.0, 0.05] {
        let tongues = unstable_intervals(1.0, zeta, 1.6, 0.0, 0.3, 3.0, 2701);
        assert!(!tongues.is_empty());
        for (lo, hi) in tongues {
            let margin = |omega: f64| instability_margin(1.0, zeta, 1.6, 0.0, omega);
            assert!(
                margin(lo - 1e-8) < 0.0 && margin(lo + 1e-8) > 0.0,
                "ζ {zeta} lower edge {lo}"
            );
            assert!(
                margin(hi - 1e-8) > 0.0 && margin(hi + 1e-8) < 0.0,
                "ζ {zeta} upper edge {hi}"
            );
            let mid = 0.5 * (lo + hi);
            let rate = max_floquet_growth_rate(1.0, zeta, mid, 1.6, 0.0);
            assert!(rate > 0.0, "ζ {zeta}: rate {rate} inside ({lo}, {hi})");
        }
    }
}

#[test]
fn damping_only_shrinks_the_tongues() {
    let undamped = unstable_intervals(1.0, 0.0, 1.6, 0.0, 0.3, 3.0, 2701);
    let damped = unstable_intervals(1.0, 0.05, 1.6, 0.0, 0.3, 3.0, 2701);
    assert!(damped.len() < undamped.len());
    for (lo, hi) in damped {
        assert!(
            undamped.iter().any(|&(a, b)| a < lo && hi < b),
            "({lo}, {hi}) in {undamped:?}"
        );
    }
}

#[test]
fn linear_contact_loss_is_hand_derived_for_equal_mean_and_alternating() {
    // F_m = F_a makes the w² terms cancel: w = 1/(2 − 4ζ²) for the Ω² form; the force form's
    // constant term cancels instead: w = 2 − 4ζ² (and the static end w = 0, left out).
    let zeta = 0.05;
    let te = ks_linear_contact_loss(zeta, 0.1, 0.1);
    let force = ks_linear_contact_loss_force(zeta, 0.1, 0.1);
    assert_eq!(te.len(), 1);
    assert!(
        (te[0] - (1.0 / (2.0 - 4.0 * zeta * zeta)).sqrt()).abs() < 1e-15,
        "{te:?}"
    );
    assert_eq!(force.len(), 1);
    assert!(
        (force[0] - (2.0 - 4.0 * zeta * zeta).sqrt()).abs() < 1e-15,
        "{force:?}"
    );
}

#[test]
fn linear_contact_loss_roots_make_the_amplitude_equal_the_mean_load() {
    for (zeta, f_mean, f_alt) in [
        (0.05, 0.1, 0.05),
        (0.05, 0.1, 0.2),
        (0.2, 0.3, 0.2),
        (0.01, 0.5, 0.499),
    ] {
        for omega in ks_linear_contact_loss(zeta, f_mean, f_alt) {
            let x = ks_linear_amplitude(zeta, f_alt, omega);
            assert!((x / f_mean - 1.0).abs() < 1e-12, "Ω² form Ω {omega}: X {x}");
        }
        for omega in ks_linear_contact_loss_force(zeta, f_mean, f_alt) {
            let x = ks_linear_amplitude_force(zeta, f_alt, omega);
            assert!(
                (x / f_mean - 1.0).abs() < 1e-12,
                "force form Ω {omega}: X {x}"
            );
        }
    }
    // F_m > F_a (Ω² form): X rises through F_m and falls back to F_a < F_m: two crossings.
    assert_eq!(ks_linear_contact_loss(0.05, 0.1, 0.05).len(), 2);
}

#[test]
fn describing_functions_reduce_to_linear_without_impacts() {
    for (x_mean, amp) in [(1.5, 0.3), (1.1, 0.0999), (4.0, 2.9)] {
        let df = dead_zone_describing(x_mean, amp);
        assert!((df.mean - (x_mean - 1.0)).abs() < 1e-15 && (df.first - amp).abs() < 1e-15);
        let mirrored = dead_zone_describing(-x_mean, amp);
        assert!(
            (mirrored.mean - (1.0 - x_mean)).abs() < 1e-15 && (mirrored.first - amp).abs() < 1e-15
        );
    }
    let inside = dead_zone_describing(0.2, 0.7);
    assert!(inside.mean == 0.0 && inside.first == 0.0);
}

#[test]
fn describing_functions_match_quadrature_with_impacts() {
    // Single-sided (x_m − X < 1 < x_m + X) and double-sided (x_m − X < −1) impacts; the
    // integrand is continuous and piecewise linear in x, so the midpoint rule is O(N⁻²).
    let samples = 100_000;
    for (x_mean, amp) in [
        (0.95, 0.37),
        (1.05, 0.2),
        (0.3, 1.9),
        (-0.4, 0.8),
        (0.0, 3.0),
    ] {
        let f = |u: f64| dead_zone(x_mean + amp * (TAU * u).cos());
        let mean = cycle_average(samples, f);
        let first = 2.0 * cycle_average(samples, |u| f(u) * (TAU * u).cos());
        let df = dead_zone_describing(x_mean, amp);
        assert!(
            (df.mean - mean).abs() < 1e-8 && (df.first - first).abs() < 1e-8,
            "({x_mean}, {amp}): {df:?} vs ({mean}, {first})"
        );
        // Analytic partial derivatives against central differences.
        let h = 1e-6;
        let dx = |g: fn(&DeadZoneHarmonics) -> f64| {
            (g(&dead_zone_describing(x_mean + h, amp)) - g(&dead_zone_describing(x_mean - h, amp)))
                / (2.0 * h)
        };
        let da = |g: fn(&DeadZoneHarmonics) -> f64| {
            (g(&dead_zone_describing(x_mean, amp + h)) - g(&dead_zone_describing(x_mean, amp - h)))
                / (2.0 * h)
        };
        assert!((dx(|d| d.mean) - df.d_mean_d_x_mean).abs() < 1e-6);
        assert!((da(|d| d.mean) - df.d_mean_d_amplitude).abs() < 1e-6);
        assert!((dx(|d| d.first) - df.d_first_d_x_mean).abs() < 1e-6);
        assert!((da(|d| d.first) - df.d_first_d_amplitude).abs() < 1e-6);
    }
}

#[test]
fn harmonic_balance_far_below_resonance_is_the_linear_solution() {
    // Kahraman & Singh (1990) parameters ζ = 0.05, F_m = F_a = 0.1; at Ω = 0.5 the linear
    // amplitude 0.033 < F_m: no separation, so the describing functions are exactly linear.
    let (zeta, f_mean, f_alt, omega) = (0.05, 0.1, 0.1, 0.5);
    let branch = ks_harmonic_balance_branch(zeta, f_mean, f_alt, &[omega], (1.1, 0.05));
    let (x_mean, amp) = branch[0].expect("converges");
    assert!((x_mean - (1.0 + f_mean)).abs() < 1e-12);
    assert!((amp - ks_linear_amplitude(zeta, f_alt, omega)).abs() < 1e-12);
    let all = ks_harmonic_balance_all(zeta, f_mean, f_alt * omega * omega, omega, 3.0, 3000);
    assert_eq!(all.len(), 1, "{all:?}");
}

#[test]
fn continuation_follows_the_upper_branch_found_by_bracketing() {
    let (zeta, f_mean, f_alt) = (0.05, 0.1, 0.1);
    let omegas: Vec<f64> = (0..=60).map(|i| 1.2 - 0.01 * i as f64).collect();
    let upper = |omega: f64| {
        let all = ks_harmonic_balance_all(zeta, f_mean, f_alt * omega * omega, omega, 3.0, 1500);
        all.last().copied().expect("a solution")
    };
    let branch = ks_harmonic_balance_branch(zeta, f_mean, f_alt, &omegas, upper(omegas[0]));
    for (omega, point) in omegas.iter().zip(branch) {
        let (x_mean, amp) = point.unwrap_or_else(|| panic!("no solution at Ω {omega}"));
        let (x_ref, amp_ref) = upper(*omega);
        assert!(
            (x_mean - x_ref).abs() < 1e-9 && (amp - amp_ref).abs() < 1e-9,
            "Ω {omega}"
        );
        // Single-sided impacts: contact lost once a cycle, back flank never reached.
        assert!(
            x_mean - amp < 1.0 && x_mean - amp > -1.0,
            "Ω {omega}: ({x_mean}, {amp})"
        );
    }
    // Three solutions where the linear branch still holds contact (below 1/√1.99 ≈ 0.709).
    let omega = 0.65;
    assert_eq!(
        ks_harmonic_balance_all(zeta, f_mean, f_alt * omega * omega, omega, 3.0, 3000).len(),
        3
    );
}

/// Mean and first-harmonic amplitude at Ω of x from an RK4 integration of the Ω²-form
/// oscillator started at (x0, v0), over the last `keep` of `periods` forcing periods.
fn rk4_steady_harmonics(
    zeta: f64,
    f_mean: f64,
    f_alt: f64,
    omega: f64,
    start: (f64, f64),
    periods: usize,
    keep: usize,
) -> (f64, f64) {
    let steps = 600;
    let h = TAU / omega / steps as f64;
    let acc = |t: f64, x: f64, v: f64| {
        f_mean + f_alt * omega * omega * (omega * t).cos() - 2.0 * zeta * v - dead_zone(x)
    };
    let (mut x, mut v) = start;
    let (mut sum, mut sum_cos, mut sum_sin) = (0.0, 0.0, 0.0);
    for period in 0..periods {
        for i in 0..steps {
            let t = (period * steps + i) as f64 * h;
            let k1 = (v, acc(t, x, v));
            let k2 = (
                v + 0.5 * h * k1.1,
                acc(t + 0.5 * h, x + 0.5 * h * k1.0, v + 0.5 * h * k1.1),
            );
            let k3 = (
                v + 0.5 * h * k2.1,
                acc(t + 0.5 * h, x + 0.5 * h * k2.0, v + 0.5 * h * k2.1),
            );
            let k4 = (v + h * k3.1, acc(t + h, x + h * k3.0, v + h * k3.1));
            x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            if period >= periods - keep {
                let phase = omega * (t + h);
                sum += x;
                sum_cos += x * phase.cos();
                sum_sin += x * phase.sin();
            }
        }
    }
    let n = (keep * steps) as f64;
    (sum / n, 2.0 * sum_cos.hypot(sum_sin) / n)
}

#[test]
fn harmonic_balance_upper_branch_is_close_to_time_integration() {
    // One-term HB neglects the higher harmonics of the impacting orbit: a few percent near the
    // primary resonance, on the period-1 part of the branch (up to Ω ≈ 1.2 here).
    let (zeta, f_mean, f_alt) = (0.05, 0.1, 0.1);
    for omega in [0.8, 1.0] {
        let all = ks_harmonic_balance_all(zeta, f_mean, f_alt * omega * omega, omega, 3.0, 1500);
        let &(x_mean, amp) = all.last().expect("upper branch");
        let phi = ks_harmonic_balance_phase(zeta, omega, x_mean, amp);
        let start = (x_mean + amp * phi.cos(), omega * amp * phi.sin());
        let (sim_mean, sim_amp) = rk4_steady_harmonics(zeta, f_mean, f_alt, omega, start, 300, 40);
        assert!(
            (sim_amp / amp - 1.0).abs() < 0.05,
            "Ω {omega}: X HB {amp}, RK4 {sim_amp}"
        );
        assert!(
            (sim_mean - x_mean).abs() < 0.02,
            "Ω {omega}: x_m HB {x_mean}, RK4 {sim_mean}"
        );
        assert!(x_mean - amp < 1.0, "Ω {omega}: the orbit separates");
    }
}
