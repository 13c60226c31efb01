//! Lyapunov exponents checked against published values of general systems, the sum rule, an
//! independent two-trajectory estimate, and the gear model's physics.
use gearscope_core::lyapunov::{
    largest_two_trajectories, spectrum, GearTangent, OdeTangent, SpectrumOptions,
};
use gearscope_core::model::LateralTorsionalModel;
use gearscope_core::params::Params;
use gearscope_core::solver::State;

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
    let grid = gearscope_core::analysis::TimeGrid::new(
        omega,
        2.5e-7,
        p.gear.z1,
        p.gear.z2,
        gearscope_core::solver::mesh_mode_estimate(&p),
        false,
    );
    (
        LateralTorsionalModel::new(&p, omega),
        p,
        State::rest(),
        grid.dt,
    )
}

/// Steps of `periods` common periods at ω.
fn tc_steps(omega: f64, dt: f64, periods: f64) -> u64 {
    (periods * std::f64::consts::TAU / omega * 3.0 / dt) as u64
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
