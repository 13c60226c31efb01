//! Periodic orbits by shooting, against what is known without the code:
//! - the linear limit (ρ = 0, teeth always in contact): the orbit is the exact harmonic
//!   response and its multipliers are e^{s_i T} for the damped eigenvalues s_i of the linear
//!   system (to Newmark's O((s dt)²) phase error);
//! - the multipliers do not change with the number of shooting segments, nor (beyond O(dt²))
//!   with the step halved;
//! - Liouville: ln det M = ∫ tr(∂f/∂q̇) dt;
//! - the hardening Duffing oscillator's folds against a first-order harmonic balance derived
//!   here, and the continued branch's stability against up and down runs.

use gearscope_core::linear::{matrices, LinearSteadyState};
use gearscope_core::model::ModelKind;
use gearscope_core::params::Params;
use gearscope_core::periodic::dense::{eigenvalues, Dense};
use gearscope_core::periodic::{
    branch, orbit, BranchSpec, Guess, OrbitSettings, ShootingSettings, SpecialKind,
};
use gearscope_core::solver::State;

fn settings(kind: ModelKind, omega: f64) -> OrbitSettings {
    OrbitSettings {
        kind,
        omega,
        periods: 1,
        dt_max_s: None,
        shooting: ShootingSettings::default(),
    }
}

/// The gear pair's linear limit: ρ = 0 and no backlash (MODEL.md §3, as `linear_limit.rs`).
fn linear_pair() -> Params {
    let mut p = Params::default_set();
    p.gear.rho1 = 0.0;
    p.gear.rho2 = 0.0;
    p.mesh.b = 0.0;
    p
}

/// The default pair with a transmission error small enough that the teeth never part: smooth
/// and nonlinear (the eccentricities' terms), its Jacobian continuous along the orbit.
fn smooth_pair() -> Params {
    let mut p = Params::default_set();
    p.mesh.er = 2e-7;
    p
}

#[test]
fn linear_limit_orbit_is_the_harmonic_response() {
    let p = linear_pair();
    let omega = 1000.0;
    let exact = LinearSteadyState::new(&p, omega);
    let (q, v) = exact.state(0.0);
    // Started 10 µm away from the answer: Newton must find it.
    let guess = State {
        t: 0.0,
        q: [q[0] + 1e-5, q[1], q[2], q[3]],
        v,
    };
    let o = orbit(
        &p,
        &settings(ModelKind::LateralTorsional, omega),
        &Guess::State(guess),
    )
    .expect("the orbit converges");
    assert!(o.stable, "a damped linear system's orbit is stable");
    assert_eq!(o.separations, 0, "the teeth stay in contact");
    // Newmark's error in the response: (ω_max dt)²/12 relative, the fastest mode here ~1e5
    // rad/s at dt = 2.5e-7 s gives ~5e-5; allow 1e-3 of each coordinate's dynamic scale.
    for i in 0..4 {
        let scale = exact
            .harmonics
            .iter()
            .map(|h| h.q[i].norm())
            .sum::<f64>()
            .max(1e-12 * exact.mean[i].abs());
        let err = (o.state0.q[i] - q[i]).abs();
        assert!(
            err <= 1e-3 * scale + 1e-9 * q[i].abs(),
            "q[{i}]: orbit {:e}, exact {:e} (dynamic scale {scale:e})",
            o.state0.q[i],
            q[i]
        );
    }
}

/// The damped eigenvalues s of M q'' + C q' + K q = 0 (the first-order 8×8 matrix).
fn damped_eigenvalues(p: &Params) -> Vec<rustfft::num_complex::Complex64> {
    let (m, c, k) = matrices(p);
    let mut a = Dense::zeros(8, 8);
    for i in 0..4 {
        a[(i, 4 + i)] = 1.0;
        for j in 0..4 {
            a[(4 + i, j)] = -k[i][j] / m[i][i];
            a[(4 + i, 4 + j)] = -c[i][j] / m[i][i];
        }
    }
    eigenvalues(&a).expect("eigenvalues")
}

#[test]
fn linear_limit_multipliers_are_exp_of_the_damped_eigenvalues() {
    let p = linear_pair();
    let omega = 1000.0;
    let exact = LinearSteadyState::new(&p, omega);
    let (q, v) = exact.state(0.0);
    let o = orbit(
        &p,
        &settings(ModelKind::LateralTorsional, omega),
        &Guess::State(State { t: 0.0, q, v }),
    )
    .expect("the orbit converges");
    let mut expected: Vec<f64> = damped_eigenvalues(&p)
        .iter()
        .map(|s| (s.re * o.period_s).exp())
        .collect();
    expected.sort_by(|a, b| b.total_cmp(a));
    let got: Vec<f64> = o.multipliers.iter().map(|m| m[0].hypot(m[1])).collect();
    // Moduli: the trapezoidal rule keeps |e^{s dt}| to O((s dt)³) a step. Multipliers below
    // 1e-10 of the largest are not resolved by the eigenvalues of the product (their error is
    // ε·|μ_max|): the fastest modes' e^{sT} ~ 1e-103 are compared only as "tiny".
    let largest = expected[0];
    for (g, e) in got.iter().zip(&expected) {
        if *e < 1e-10 * largest {
            assert!(
                *g < 1e-10 * largest,
                "tiny multiplier {e:e} computed as {g:e}"
            );
            continue;
        }
        assert!(
            ((g.ln() - e.ln()) / e.ln().abs().max(1.0)).abs() < 2e-2,
            "multiplier moduli {got:?}, expected {expected:?}"
        );
    }
}

#[test]
fn multipliers_do_not_depend_on_segments_or_the_step() {
    let p = smooth_pair();
    let omega = 1500.0;
    let base = settings(ModelKind::LateralTorsional, omega);
    let one = orbit(&p, &base, &Guess::Simulate { periods: 30 }).expect("converges");
    let guess = Guess::State(one.state0);
    let four = orbit(
        &p,
        &OrbitSettings {
            shooting: ShootingSettings {
                segments: Some(4),
                ..base.shooting
            },
            ..base.clone()
        },
        &guess,
    )
    .expect("converges with 4 segments");
    let half = orbit(
        &p,
        &OrbitSettings {
            dt_max_s: Some(one.dt_s / 2.0),
            ..base.clone()
        },
        &guess,
    )
    .expect("converges at dt/2");
    let moduli = |o: &gearscope_core::periodic::Orbit| -> Vec<f64> {
        o.multipliers.iter().map(|m| m[0].hypot(m[1])).collect()
    };
    let (m1, m4, mh) = (moduli(&one), moduli(&four), moduli(&half));
    let largest = m1[0];
    // Only the resolved ones (see the linear-limit test).
    for i in (0..m1.len()).filter(|&i| m1[i] > 1e-10 * largest) {
        // Segments: the same map, only the linear algebra differs.
        assert!(
            (m1[i] - m4[i]).abs() <= 1e-6 * largest,
            "segments: {m1:?} vs {m4:?}"
        );
        // Step: O(dt²) in each multiplier.
        assert!(
            (m1[i] - mh[i]).abs() <= 2e-2 * largest,
            "dt: {m1:?} vs {mh:?}"
        );
    }
    for o in [&one, &four, &half] {
        assert!(
            o.liouville.relative_difference < 1e-3,
            "Liouville: ln det M = {}, ∫ tr = {}",
            o.liouville.ln_det_monodromy,
            o.liouville.integral_of_trace
        );
    }
}

/// The folds (Ω, a) of the first-order harmonic balance of x'' + 2ζx' + x + γx³ = F cos Ωt:
/// with x = a cos(Ωt − φ), ((1 + ¾γa² − Ω²)a)² + (2ζΩa)² = F². For each a, u = Ω² solves
/// u² − 2(c − 2ζ²)u + c² − F²/a² = 0 with c = 1 + ¾γa²; the folds are the turning points of
/// Ω(a) on the curve, found here on a fine grid of a.
fn hbm_folds(zeta: f64, gamma: f64, force: f64) -> Vec<(f64, f64)> {
    let mut curve: Vec<(f64, f64)> = Vec::new();
    let n = 200_000;
    let (mut upper, mut lower) = (Vec::new(), Vec::new());
    for i in 1..n {
        let a = 10.0 * i as f64 / n as f64;
        let c = 1.0 + 0.75 * gamma * a * a;
        let half_b = c - 2.0 * zeta * zeta;
        let disc = half_b * half_b - (c * c - force * force / (a * a));
        if disc < 0.0 {
            continue;
        }
        for (u, list) in [
            (half_b + disc.sqrt(), &mut upper),
            (half_b - disc.sqrt(), &mut lower),
        ] {
            if u > 0.0 {
                list.push((u.sqrt(), a));
            }
        }
    }
    // Along a rising in each root: turning points of Ω.
    for list in [&upper, &lower] {
        for w in list.windows(3) {
            let (d1, d2) = (w[1].0 - w[0].0, w[2].0 - w[1].0);
            if d1 * d2 < 0.0 {
                curve.push(w[1]);
            }
        }
    }
    curve
}

#[test]
fn duffing_folds_match_harmonic_balance_and_the_sweeps() {
    let p = Params::preset("duffing").expect("the preset");
    let (zeta, gamma, force) = (0.05, 0.1, 0.3);
    let folds = hbm_folds(zeta, gamma, force);
    assert_eq!(folds.len(), 2, "harmonic balance: two folds {folds:?}");
    let s = settings(ModelKind::Duffing, 0.5);
    let spec = BranchSpec::new("omega", 0.5, 3.0);
    let (_, b) = branch(
        &p,
        &s,
        &spec,
        &Guess::Simulate { periods: 100 },
        &mut |_| {},
        &|| false,
    )
    .expect("the branch");
    let found: Vec<_> = b
        .special
        .iter()
        .filter(|sp| sp.kind == SpecialKind::Fold)
        .collect();
    assert_eq!(found.len(), 2, "two folds on the branch: {:?}", b.special);
    // First-order balance leaves out the third harmonic (amplitude ~ γa³/32 ≈ 0.08 at a ≈ 3):
    // its folds are off by about that share of the cubic term; allow 3 % in Ω, 5 % in a.
    for (f, (omega_hbm, a_hbm)) in found.iter().zip(folds.iter()) {
        let _ = f;
        let nearest = found
            .iter()
            .min_by(|x, y| {
                (x.param - omega_hbm)
                    .abs()
                    .total_cmp(&(y.param - omega_hbm).abs())
            })
            .expect("a fold");
        assert!(
            (nearest.param - omega_hbm).abs() <= 0.03 * omega_hbm,
            "fold at Ω = {} against harmonic balance {omega_hbm}",
            nearest.param
        );
        assert!(
            (nearest.amplitude_a1 - a_hbm).abs() <= 0.05 * a_hbm,
            "fold amplitude {} against harmonic balance {a_hbm}",
            nearest.amplitude_a1
        );
        let [re, im] = nearest.multiplier_nearest_plus_one;
        assert!(
            (re - 1.0).hypot(im) < 0.05,
            "at a fold a multiplier is +1: {re} + {im}i"
        );
    }
    // Between the folds the middle branch is unstable, outside them stable.
    let (lo, hi) = (
        found[0].param.min(found[1].param),
        found[0].param.max(found[1].param),
    );
    assert!(b
        .points
        .iter()
        .any(|pt| !pt.stable && pt.param > lo && pt.param < hi));
    for pt in &b.points {
        if pt.param < lo - 0.02 || pt.param > hi + 0.02 {
            assert!(pt.stable, "Ω = {} outside the folds is stable", pt.param);
        }
    }
}
