//! Lyapunov exponents checked against published values of general systems, the sum rule, an
//! independent two-trajectory estimate, and the gear model's physics.
mod common;
use common::tc_steps;
use gearscope_core::lyapunov::{
    largest_two_trajectories, spectrum, GearTangent, OdeTangent, SpectrumOptions,
};
use gearscope_core::model::LateralTorsionalModel;
use gearscope_core::params::Params;
use gearscope_core::solver::State;
use rustfft::num_complex::Complex64;

/// Lorenz (σ = 10, ρ = 28, β = 8/3): λ ≈ (0.9056, 0, −14.5723) (Sprott, "Chaos and
/// Time-Series Analysis", 2003, table A.1), and Σλ = −(σ + 1 + β) exactly.
#[test]
fn lorenz_exponents_match_the_published_values() {
    let (sigma, rho, beta) = (10.0, 28.0, 8.0 / 3.0);
    let mut sys = OdeTangent {
        f: move |_t: f64, y: &[f64], d: &mut [f64]| {
            d[0] = sigma * (y[1] - y[0]);
            d[1] = y[0] * (rho - y[2]) - y[1];
            d[2] = y[0] * y[1] - beta * y[2];
        },
        jacobian: move |_t: f64, y: &[f64], j: &mut [f64]| {
            j.copy_from_slice(&[
                -sigma,
                sigma,
                0.0, //
                rho - y[2],
                -1.0,
                -y[0], //
                y[1],
                y[0],
                -beta,
            ]);
        },
        y: vec![1.0, 1.0, 1.0],
        t: 0.0,
        dt: 1e-3,
    };
    let l = spectrum(
        &mut sys,
        &SpectrumOptions {
            transient_steps: 50_000,
            steps: 1_000_000,
            reorthonormalise_every: 10,
            count: 3,
        },
    )
    .unwrap();
    eprintln!(
        "Lorenz: {:?} ± {:?}, sum {}",
        l.exponents, l.uncertainty, l.sum
    );
    let expected = [0.9056, 0.0, -14.5723];
    assert!(
        (l.exponents[0] - expected[0]).abs() < 0.01 * expected[0],
        "{:?}",
        l.exponents
    );
    assert!(l.exponents[1].abs() < 0.01, "{:?}", l.exponents);
    assert!(
        (l.exponents[2] - expected[2]).abs() < 0.01 * expected[2].abs(),
        "{:?}",
        l.exponents
    );
    let trace = -(sigma + 1.0 + beta);
    assert!((l.sum - trace).abs() < 1e-6, "sum {} vs {trace}", l.sum);
    assert!((l.divergence_mean - trace).abs() < 1e-9);
}

/// Ueda's Duffing oscillator x'' + 0.05 x' + x³ = 7.5 cos t: λ1 ≈ 0.10 (Ueda 1979; Parker &
/// Chua, "Practical Numerical Algorithms for Chaotic Systems", 1989), Σλ = −0.05.
#[test]
fn ueda_duffing_exponent_matches_the_published_value() {
    let mut sys = OdeTangent {
        f: |t: f64, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -0.05 * y[1] - y[0].powi(3) + 7.5 * t.cos();
        },
        jacobian: |_t: f64, y: &[f64], j: &mut [f64]| {
            j.copy_from_slice(&[0.0, 1.0, -3.0 * y[0] * y[0], -0.05]);
        },
        y: vec![2.5, 0.0],
        t: 0.0,
        dt: std::f64::consts::TAU / 400.0,
    };
    let l = spectrum(
        &mut sys,
        &SpectrumOptions {
            transient_steps: 40_000,
            steps: 2_000_000,
            reorthonormalise_every: 10,
            count: 2,
        },
    )
    .unwrap();
    eprintln!(
        "Duffing: {:?} ± {:?}, sum {}",
        l.exponents, l.uncertainty, l.sum
    );
    assert!((l.exponents[0] - 0.10).abs() < 0.01, "{:?}", l.exponents);
    assert!((l.sum + 0.05).abs() < 1e-6, "sum {}", l.sum);
}

fn gear_case(omega: f64) -> (LateralTorsionalModel, Params, State, f64) {
    let p = Params::default_set();
    let dt = common::grid_dt(&p, omega);
    (LateralTorsionalModel::new(&p, omega), p, State::rest(), dt)
}

#[test]
fn gear_sum_rule_holds_and_the_two_estimates_agree() {
    for (omega, transient_tc, measure_tc) in [(3850.0, 20.0, 40.0), (6000.0, 60.0, 40.0)] {
        let (m, p, s, dt) = gear_case(omega);
        let opts = SpectrumOptions {
            transient_steps: tc_steps(omega, dt, transient_tc),
            steps: tc_steps(omega, dt, measure_tc),
            reorthonormalise_every: 20,
            count: 8,
        };
        let mut sys =
            GearTangent::new(m.clone(), dt, &s, p.options.mesh_damping_in_backlash).unwrap();
        let l = spectrum(&mut sys, &opts).unwrap();
        let (b1, bu) = largest_two_trajectories(m, dt, &s, &opts, 1e-6).unwrap();
        eprintln!(
            "ω = {omega}: λ = {:?} ± {:?} 1/s; sum {} vs divergence {}; two trajectories {b1} ± {bu}",
            l.exponents, l.uncertainty, l.sum, l.divergence_mean
        );
        let rel = ((l.sum - l.divergence_mean) / l.divergence_mean).abs();
        assert!(rel < 1e-3, "ω = {omega}: sum rule off by {rel:e}");
        let allowed = 3.0 * (l.uncertainty[0] + bu) + 0.02 * l.exponents[0].abs().max(b1.abs());
        assert!(
            (l.exponents[0] - b1).abs() <= allowed,
            "ω = {omega}: tangent {} vs two trajectories {b1} (allowed {allowed})",
            l.exponents[0]
        );
    }
}

#[test]
fn a_jump_in_the_vector_field_is_refused_not_measured() {
    let (m, _, s, dt) = gear_case(3000.0);
    let e = GearTangent::new(m, dt, &s, false).err().expect("refused");
    assert!(e.to_string().contains("mesh_damping_in_backlash"), "{e}");
}

/// det(s²M + sC + K) of the linear model in contact, by complex Gaussian elimination.
fn det_quadratic(p: &Params, s: Complex64) -> Complex64 {
    let (m, c, k) = gearscope_core::linear::matrices(p);
    let mut a = [[Complex64::new(0.0, 0.0); 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            a[i][j] = s * s * m[i][j] + s * c[i][j] + k[i][j];
        }
    }
    let mut det = Complex64::new(1.0, 0.0);
    for col in 0..4 {
        let piv = (col..4)
            .max_by(|&x, &y| a[x][col].norm().total_cmp(&a[y][col].norm()))
            .unwrap();
        if piv != col {
            a.swap(piv, col);
            det = -det;
        }
        det *= a[col][col];
        for r in col + 1..4 {
            let f = a[r][col] / a[col][col];
            for j in col..4 {
                let v = a[col][j];
                a[r][j] -= f * v;
            }
        }
    }
    det
}

/// The damped eigenvalues of the linear model, each found by Newton's method on
/// det(s²M + sC + K) = 0 from its undamped mode (independent of the time integration).
fn damped_eigenvalues(p: &Params) -> Vec<Complex64> {
    gearscope_core::linear::natural_modes(p)
        .iter()
        .map(|mode| {
            let mut s = Complex64::new(-0.01 * mode.omega, mode.omega);
            for _ in 0..60 {
                let h = s * 1e-7;
                let d = (det_quadratic(p, s + h) - det_quadratic(p, s - h)) / (h * 2.0);
                let step = det_quadratic(p, s) / d;
                s -= step;
                if step.norm() < 1e-13 * s.norm() {
                    break;
                }
            }
            s
        })
        .collect()
}

/// Linear limit (b = 0, ρ = 0, teeth always in contact): the Lyapunov exponents are the real
/// parts of the damped system's eigenvalues, each complex pair giving two equal exponents.
#[test]
fn linear_limit_exponents_are_the_real_parts_of_the_eigenvalues() {
    let mut p = Params::default_set();
    p.apply_overrides(&["mesh.b=0", "gear.rho1=0", "gear.rho2=0"])
        .unwrap();
    let omega = 1000.0;
    let model = LateralTorsionalModel::new(&p, omega);
    let mut sys =
        GearTangent::new(model, common::grid_dt(&p, omega), &State::rest(), true).unwrap();
    let l = spectrum(
        &mut sys,
        &SpectrumOptions {
            transient_steps: 400_000,
            steps: 2_000_000,
            reorthonormalise_every: 10,
            count: 8,
        },
    )
    .unwrap();
    let mut expected: Vec<f64> = damped_eigenvalues(&p)
        .iter()
        .flat_map(|s| [s.re, s.re])
        .collect();
    expected.sort_by(|a, b| b.total_cmp(a));
    eprintln!(
        "exponents {:?} ± {:?}\neigenvalue real parts {expected:?}",
        l.exponents, l.uncertainty
    );
    // The two exponents of a complex pair share one decay rate; over a finite time T they
    // scatter about it by ~ln(amplitude ratio)/T, while their mean converges fast. Newmark's
    // average acceleration changes a mode's decay by a relative O((ω dt)²) ≈ 2.5e-3 at most.
    // Two modes of close decay rates separate slowly: the routine's own uncertainty says how
    // far it got, and the comparison allows three of it.
    for k in 0..4 {
        let mean = 0.5 * (l.exponents[2 * k] + l.exponents[2 * k + 1]);
        let sigma = l.uncertainty[2 * k].max(l.uncertainty[2 * k + 1]);
        let want = expected[2 * k];
        assert!(
            (mean - want).abs() < 3.0 * sigma + 5e-3 * want.abs(),
            "pair {k}: {mean} ± {sigma} against {want}"
        );
    }
    // All together they are the trace of the first-order system: exactly, up to the method.
    let trace: f64 = expected.iter().sum();
    assert!(
        ((l.sum - trace) / trace).abs() < 1e-3,
        "{} against {trace}",
        l.sum
    );
}

/// A periodic case's λ1 is the decay rate of its least-damped perturbation: the same for half
/// the step; and the classifier names the motions the bifurcation diagram shows.
#[test]
fn the_step_does_not_change_lambda1_and_the_motions_are_named() {
    use gearscope_core::lyapunov::{measure_case, LyapunovSettings, MotionClass};
    use gearscope_core::sim::{run_case, CaseSpec};
    use gearscope_core::solver::Method;
    let p = Params::default_set();
    let mut l1 = Vec::new();
    for dt in [2.5e-7, 1.25e-7] {
        let spec = CaseSpec::new(6000.0, 0.3, Method::Newmark, dt);
        let r = run_case(&p, &spec, &mut |_, _| {}).unwrap();
        let l = measure_case(&p, &spec, &r, &LyapunovSettings::default()).unwrap();
        eprintln!(
            "dt = {dt}: λ1 = {} ± {}, {}",
            l.exponents_per_s[0],
            l.uncertainty_per_s[0],
            l.motion.name()
        );
        assert_eq!(l.motion, MotionClass::Periodic(1));
        l1.push((l.exponents_per_s[0], l.uncertainty_per_s[0]));
    }
    let sigma = l1[0].1.max(l1[1].1);
    assert!(
        (l1[0].0 - l1[1].0).abs() <= 3.0 * sigma + 0.01 * l1[0].0.abs(),
        "{l1:?}"
    );
    let spec = CaseSpec::new(3850.0, 0.2, Method::Newmark, 2.5e-7);
    let r = run_case(&p, &spec, &mut |_, _| {}).unwrap();
    let l = measure_case(&p, &spec, &r, &LyapunovSettings::default()).unwrap();
    assert_eq!(l.motion, MotionClass::Chaotic, "{:?}", l.evidence);
}

/// The classifier's rules, on evidence made up for each branch.
#[test]
fn the_classifier_follows_its_documented_rules() {
    use gearscope_core::lyapunov::{classify, MotionClass, MotionEvidence};
    let base = MotionEvidence {
        lle_per_s: -100.0,
        lle_uncertainty_per_s: 1.0,
        second_per_s: Some(-200.0),
        second_uncertainty_per_s: Some(2.0),
        pair_uncertainty_per_s: Some(1.0),
        resolution_per_s: 5.0,
        section_period_revs: Some(3),
        poincare_clusters: 3,
        revs_per_common_period: 3,
        broadband_fraction: 0.0,
    };
    assert_eq!(classify(&base), MotionClass::Periodic(1));
    let p2 = MotionEvidence {
        section_period_revs: Some(2),
        ..base
    };
    assert_eq!(
        classify(&p2),
        MotionClass::Periodic(2),
        "lcm(2, 3) revolutions = 2 Tc"
    );
    let p6 = MotionEvidence {
        section_period_revs: Some(6),
        ..base
    };
    assert_eq!(classify(&p6), MotionClass::Periodic(2));
    let chaos = MotionEvidence {
        lle_per_s: 100.0,
        section_period_revs: None,
        ..base
    };
    assert_eq!(classify(&chaos), MotionClass::Chaotic);
    // Within 3σ of zero (σ is the resolution 5 here): a torus if the section does not close.
    let torus = MotionEvidence {
        lle_per_s: 10.0,
        section_period_revs: None,
        ..base
    };
    assert_eq!(classify(&torus), MotionClass::QuasiPeriodic);
    let marginal = MotionEvidence {
        lle_per_s: -10.0,
        ..base
    };
    assert_eq!(classify(&marginal), MotionClass::Undetermined);
    let converging = MotionEvidence {
        section_period_revs: None,
        ..base
    };
    assert_eq!(classify(&converging), MotionClass::Undetermined);
    // A complex Floquet pair: λ1, λ2 not told apart and each wide, their mean sharp.
    let pair = MotionEvidence {
        lle_per_s: -100.0,
        lle_uncertainty_per_s: 60.0,
        second_per_s: Some(-110.0),
        second_uncertainty_per_s: Some(50.0),
        pair_uncertainty_per_s: Some(4.0),
        ..base
    };
    assert_eq!(classify(&pair), MotionClass::Periodic(1));
    let wide_pair = MotionEvidence {
        pair_uncertainty_per_s: Some(40.0),
        ..pair
    };
    assert_eq!(classify(&wide_pair), MotionClass::Undetermined);
    // Told apart, λ1's own uncertainty decides.
    let apart = MotionEvidence {
        second_per_s: Some(-900.0),
        ..pair
    };
    assert_eq!(classify(&apart), MotionClass::Undetermined);
}

/// At 6000 rad/s a 0.1 s run ends still converging onto its period-1 orbit: λ1 < 0 but the
/// section has not closed over the window. The measured decay rate says how much longer it
/// must run, and the sweep reruns it that long and finds period-1 (issue #9: the transient
/// ended by the decay rate, not a fixed 60 %).
#[test]
fn a_run_still_converging_is_lengthened_by_its_decay_rate() {
    use gearscope_core::lyapunov::{settled_run_length, LyapunovSettings, MotionClass};
    use gearscope_core::sim::run_case;
    use gearscope_core::sweep::{run_sweep, SweepSpec};
    let p = Params::default_set();
    let mut spec = SweepSpec::omega_default(5970.0, 6000.0, 2);
    spec.lyapunov = Some(LyapunovSettings {
        exponents: 2,
        settle_limit: 1.0,
        ..Default::default()
    });
    let once = run_sweep(&p, &spec, None, &|| {}).unwrap();
    let last = &once[1];
    assert_eq!(
        last.motion_class,
        MotionClass::Undetermined,
        "{:?}",
        last.lyapunov
    );
    // The same case by hand: its settled length is a little longer than 0.1 s.
    let r = {
        let mut c = gearscope_core::sim::CaseSpec::new(
            6000.0,
            0.1,
            gearscope_core::solver::Method::Newmark,
            2.5e-7,
        );
        c.transient_fraction = spec.transient_fraction;
        run_case(&p, &c, &mut |_, _| {}).unwrap()
    };
    let l = gearscope_core::lyapunov::measure_case(
        &p,
        &r.spec,
        &r,
        &LyapunovSettings {
            exponents: 2,
            ..Default::default()
        },
    )
    .unwrap();
    let needed = settled_run_length(&r, &l).expect("a length for a converging run");
    eprintln!(
        "6000 rad/s: λ1 = {} ± {}, needs t_end = {needed} s",
        l.exponents_per_s[0], l.uncertainty_per_s[0]
    );
    assert!(needed > 0.1 && needed < 0.2, "needs {needed} s");
    spec.lyapunov = Some(LyapunovSettings {
        exponents: 2,
        ..Default::default()
    });
    let settled = run_sweep(&p, &spec, None, &|| {}).unwrap();
    for pt in &settled {
        assert_eq!(
            pt.motion_class,
            MotionClass::Periodic(1),
            "{} rad/s: {:?}",
            pt.omega,
            pt.lyapunov
        );
    }
}

/// The window's live λ1 (a running measurement along the live run) agrees with the finished
/// case's, keeps its whole convergence history, and names the motion.
#[test]
fn the_live_lambda1_agrees_with_the_case_measurement() {
    use gearscope_core::live::LiveRun;
    use gearscope_core::lyapunov::{measure_case, LyapunovSettings, MotionClass};
    use gearscope_core::sim::{run_case, CaseSpec};
    use gearscope_core::solver::{IntegratorSettings, Method};
    let p = Params::default_set();
    let settings = IntegratorSettings {
        method: Method::Newmark,
        dt: 2.5e-7,
        rtol: 1e-9,
    };
    let mut live = LiveRun::new(p.clone(), 3850.0, settings, 0);
    live.set_lyapunov(true);
    for _ in 0..400 {
        live.advance(2000);
    }
    let l = live.snapshot().lyapunov.expect("measured");
    let spec = CaseSpec::new(3850.0, 0.2, Method::Newmark, 2.5e-7);
    let r = run_case(&p, &spec, &mut |_, _| {}).unwrap();
    let c = measure_case(&p, &spec, &r, &LyapunovSettings::default()).unwrap();
    eprintln!(
        "live {} ± {} over {} s; case {} ± {}",
        l.lle_per_s,
        l.uncertainty_per_s,
        l.measured_s,
        c.exponents_per_s[0],
        c.uncertainty_per_s[0]
    );
    assert_eq!(l.motion, MotionClass::Chaotic);
    let allowed = 3.0 * (l.uncertainty_per_s + c.uncertainty_per_s[0]);
    assert!((l.lle_per_s - c.exponents_per_s[0]).abs() <= allowed);
    // The running estimate starts near the start of the measurement and ends at its value.
    assert!(
        l.running.first().is_some_and(|p| p.0 < 0.01 * l.measured_s),
        "{:?}",
        &l.running[..2]
    );
    assert_eq!(l.running.last().map(|p| p.1), Some(l.lle_per_s));
}
