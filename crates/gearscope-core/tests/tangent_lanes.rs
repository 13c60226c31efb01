//! The lockstep tangent kernel (`kernel::TangentLanes`, run by `lyapunov::run_tangent_queue`)
//! against the reference tangent map (`lyapunov::GearTangent`: the model's own Jacobian and a
//! pivoted dense solve), and its independence of the lane count and of its neighbours.
mod common;
use common::tc_steps;
use gearscope_core::kernel::NewmarkModel;
use gearscope_core::lyapunov::{
    run_tangent_queue, spectrum, GearTangent, LyapunovSpectrum, SpectrumOptions, TangentJob,
};
use gearscope_core::model::{LateralTorsionalModel, TorsionalModel};
use gearscope_core::params::Params;
use gearscope_core::solver::{Newmark, RunStats, State};

/// The state after `tc` common periods from rest, on the run's time grid step.
fn settled<M: NewmarkModel>(m: &M, omega: f64, tc: f64) -> (State, f64) {
    let dt = common::grid_dt(&Params::default_set(), omega);
    let mut n = Newmark::new(m, dt, &State::rest());
    let mut stats = RunStats::default();
    for _ in 0..tc_steps(omega, dt, tc) {
        n.step(&mut stats);
    }
    (n.state(), dt)
}

fn options(omega: f64, dt: f64, count: usize) -> SpectrumOptions {
    SpectrumOptions {
        transient_steps: tc_steps(omega, dt, 3.0),
        steps: tc_steps(omega, dt, 12.0),
        reorthonormalise_every: 20,
        count,
    }
}

fn reference<M: NewmarkModel>(m: M, dt: f64, s: &State, o: &SpectrumOptions) -> LyapunovSpectrum {
    spectrum(&mut GearTangent::new(m, dt, s, true).unwrap(), o).unwrap()
}

fn assert_close(what: &str, lanes: &LyapunovSpectrum, reference: &LyapunovSpectrum) {
    eprintln!(
        "{what}: lanes {:?}\n{what}: reference {:?}",
        lanes.exponents, reference.exponents
    );
    assert_eq!(lanes.exponents.len(), reference.exponents.len(), "{what}");
    // Rounding differences only: far below each exponent's own measurement uncertainty, and
    // 1e-6 of the spectrum's scale.
    let scale = reference
        .exponents
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..lanes.exponents.len() {
        let d = (lanes.exponents[i] - reference.exponents[i]).abs();
        assert!(
            d <= 1e-6 * scale && d <= 0.01 * reference.uncertainty[i].max(1e-3),
            "{what}: exponent {i}: {} vs {} (scale {scale})",
            lanes.exponents[i],
            reference.exponents[i]
        );
    }
    let (a, b) = (lanes.divergence_mean, reference.divergence_mean);
    assert!(
        (a - b).abs() <= 1e-9 * b.abs(),
        "{what}: divergence {a} vs {b}"
    );
}

/// `count` exponents of `m` at ω after 20 common periods from rest, by a lane of eight and by
/// the reference tangent map: they agree (`assert_close`).
fn lanes_match_reference<M: NewmarkModel>(what: &str, m: M, omega: f64, count: usize) {
    let (s, dt) = settled(&m, omega, 20.0);
    let o = options(omega, dt, count);
    let lanes = run_tangent_queue::<1, 8>(&[TangentJob::new(&m, dt, &s, o)])
        .pop()
        .unwrap()
        .unwrap();
    assert_close(what, &lanes, &reference(m, dt, &s, &o));
}

/// The whole spectrum of the 4-DOF model at a chaotic and a periodic speed, and of the
/// torsional model, as the reference tangent map gives it.
#[test]
fn lane_tangent_map_matches_the_reference_tangent_map() {
    let p = Params::default_set();
    for omega in [3850.0, 6000.0] {
        lanes_match_reference(
            &format!("4-DOF at {omega} rad/s"),
            LateralTorsionalModel::new(&p, omega),
            omega,
            8,
        );
    }
    let omega = 3850.0;
    lanes_match_reference(
        "2-DOF at 3850 rad/s",
        TorsionalModel::new(&p, omega),
        omega,
        4,
    );
}

/// A case's exponents are the same bit for bit alone, in a lane of eight beside other cases
/// (and after them, in a refilled lane), and with 2 or 8 vectors (Gram–Schmidt takes the
/// vectors in order, so the first two never see the others).
#[test]
fn a_case_measures_the_same_alone_and_among_others() {
    let p = Params::default_set();
    let omegas = [
        3850.0, 6000.0, 2000.0, 4500.0, 3000.0, 5200.0, 2600.0, 3300.0, 4100.0, 5600.0,
    ];
    let jobs: Vec<TangentJob> = omegas
        .iter()
        .map(|&w| {
            let m = LateralTorsionalModel::new(&p, w);
            let (s, dt) = settled(&m, w, 5.0);
            let mut o = options(w, dt, 2);
            // Unequal lengths, so lanes are refilled at different steps.
            o.steps = o.steps / 3 + (w as u64 % 7) * 1000;
            TangentJob::new(&m, dt, &s, o)
        })
        .collect();
    let together = run_tangent_queue::<8, 2>(&jobs);
    for (i, job) in jobs.iter().enumerate() {
        let alone = run_tangent_queue::<1, 2>(std::slice::from_ref(job));
        let wide = run_tangent_queue::<1, 8>(std::slice::from_ref(job));
        let (t, a, w) = (
            together[i].as_ref().unwrap(),
            alone[0].as_ref().unwrap(),
            wide[0].as_ref().unwrap(),
        );
        assert_eq!(t.exponents, a.exponents, "case {i}: 8 lanes vs 1");
        assert_eq!(t.uncertainty, a.uncertainty, "case {i}");
        assert_eq!(t.divergence_mean, a.divergence_mean, "case {i}");
        for x in &a.exponents {
            assert!(
                w.exponents.contains(x),
                "case {i}: {x} of 2 vectors not among 8: {:?}",
                w.exponents
            );
        }
    }
}

/// k(t) in the tangent kernel (issue #23): the lane's Jacobian reads the step's own mesh
/// stiffness, the reference tangent map the model's Jacobian at the same instant. The 4-DOF
/// model with a rectangular stiffness (ε = 1.6: jumps of k twice a mesh period), and the
/// single-DOF oscillator with the Fourier k(t) of `--preset sdof-tvms` at Ω = 0.8 (single-sided
/// impacts, so both branches of the dead zone), by a lane and by the reference: they agree
/// (`assert_close`).
#[test]
fn lane_tangent_map_matches_the_reference_with_varying_stiffness() {
    let mut p = Params::default_set();
    p.apply_overrides(&[
        "mesh_stiffness.kind=rectangular",
        "mesh_stiffness.contact_ratio=1.6",
        "mesh_stiffness.phase=0.25",
    ])
    .expect("a valid rectangular stiffness");
    let omega = 6000.0;
    lanes_match_reference(
        "4-DOF, rectangular k, 6000 rad/s",
        LateralTorsionalModel::new(&p, omega),
        omega,
        8,
    );

    // The oscillator is non-dimensional (time in 1/ω_n): its own step, 400 a forcing period,
    // 50 periods from rest to settle, then 10 to align and 40 measured.
    let p = Params::preset("sdof-tvms").expect("the sdof-tvms preset is valid");
    let omega = 0.8;
    let per_period = 400u64;
    let dt = std::f64::consts::TAU / omega / per_period as f64;
    let m = gearscope_core::model::OscillatorModel::new(&p, omega);
    let mut n = Newmark::new(&m, dt, &State::rest());
    let mut stats = RunStats::default();
    for _ in 0..50 * per_period {
        n.step(&mut stats);
    }
    let s = n.state();
    let o = SpectrumOptions {
        transient_steps: 10 * per_period,
        steps: 40 * per_period,
        reorthonormalise_every: 20,
        count: 2,
    };
    let lanes = run_tangent_queue::<1, 2>(&[TangentJob::new(&m, dt, &s, o)])
        .pop()
        .unwrap()
        .unwrap();
    assert_close("sdof-tvms at Ω = 0.8", &lanes, &reference(m, dt, &s, &o));
}
