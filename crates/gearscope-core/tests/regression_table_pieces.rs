//! The lockstep kernel keeps each lane's piece of a stiffness table and looks it up again only
//! when the phase leaves it (a step checks the piece's key bounds in lane arithmetic). A bug
//! there — a stale piece, a piece of the neighbouring lane, a bound one ulp off — changes k(t).
//! Checked two ways:
//! - eight cases in one batch (uniform and non-uniform tables, at eight speeds, beside a
//!   constant and a Fourier lane) give each sample's bits of the same case run alone;
//! - a 256-point table of 1 + 0.3 cos ψ runs as the Fourier stiffness 1 + 0.3 cos ψ does, to the
//!   interpolant's error (cubic Hermite with estimated slopes: about (h/2π)³ relative), not to
//!   a piece's worth of error (0.3·2π/256 ≈ 7e-3).

use gearscope_core::mesh::StiffnessKind;
use gearscope_core::params::Params;
use gearscope_core::sim::{run_cases, CaseSpec};
use gearscope_core::solver::{Method, Sample};
use std::f64::consts::TAU;

const DT: f64 = 2.5e-7;
const T_END: f64 = 4e-3;

fn table(points: usize, uniform: bool) -> Params {
    let mut p = Params::default_set();
    p.mesh_stiffness.kind = StiffnessKind::Table;
    // A non-uniform grid: knots bunched towards the middle of the cycle.
    let phase = |i: usize| {
        let s = i as f64 / points as f64;
        if uniform {
            s
        } else {
            s - 0.05 * (TAU * s).sin() / TAU
        }
    };
    p.mesh_stiffness.table_phase = (0..points).map(phase).collect();
    p.mesh_stiffness.table_k = (0..points)
        .map(|i| 6e8 * (1.0 + 0.3 * (TAU * phase(i)).cos() + 0.1 * (2.0 * TAU * phase(i)).sin()))
        .collect();
    p.validate().expect("a valid table");
    p
}

fn fourier() -> Params {
    let mut p = Params::default_set();
    p.mesh_stiffness.kind = StiffnessKind::Fourier;
    p.mesh_stiffness.cos = vec![0.3];
    p.mesh_stiffness.sin = vec![0.0];
    p
}

fn spec(omega: f64) -> CaseSpec {
    let mut s = CaseSpec::new(omega, T_END, Method::Newmark, DT);
    s.transient_fraction = 0.0;
    s.sample_every_step = true;
    s
}

fn samples(cases: &[(Params, CaseSpec)]) -> Vec<Vec<Sample>> {
    run_cases(cases)
        .into_iter()
        .map(|r| r.expect("the case runs").steady)
        .collect()
}

fn bits(s: &Sample) -> Vec<u64> {
    [s.t, s.delta, s.delta_dot, s.mesh_force]
        .into_iter()
        .chain(s.q)
        .chain(s.v)
        .map(f64::to_bits)
        .collect()
}

#[test]
fn a_table_lane_in_a_batch_runs_bit_for_bit_as_alone() {
    let sets = [
        table(64, true),
        table(37, false),
        Params::default_set(),
        table(64, true),
        fourier(),
        table(37, false),
        table(12, true),
        table(64, true),
    ];
    let cases: Vec<(Params, CaseSpec)> = sets
        .iter()
        .enumerate()
        .map(|(i, p)| (p.clone(), spec(1500.0 + 431.0 * i as f64)))
        .collect();
    let together = samples(&cases);
    for (i, case) in cases.iter().enumerate() {
        let alone = samples(std::slice::from_ref(case));
        assert_eq!(together[i].len(), alone[0].len(), "case {i}: sample count");
        for (k, (a, b)) in together[i].iter().zip(&alone[0]).enumerate() {
            assert_eq!(
                bits(a),
                bits(b),
                "case {i}, sample {k} (t = {:e} s): batch and alone differ",
                a.t
            );
        }
    }
}

#[test]
fn a_fine_table_of_a_cosine_runs_as_the_fourier_stiffness() {
    let fine = {
        let mut p = Params::default_set();
        p.mesh_stiffness.kind = StiffnessKind::Table;
        p.mesh_stiffness.table_phase = (0..256).map(|i| i as f64 / 256.0).collect();
        p.mesh_stiffness.table_k = (0..256)
            .map(|i| 6e8 * (1.0 + 0.3 * (TAU * i as f64 / 256.0).cos()))
            .collect();
        p
    };
    // Speeds where the pair stays in contact from rest: where it impacts (2600, 5000 rad/s), a
    // change of 3e-6 in one Fourier coefficient alone moves δ by its own size.
    let omegas = [600.0, 900.0, 1200.0];
    let cases = |p: &Params| -> Vec<(Params, CaseSpec)> {
        omegas.iter().map(|&w| (p.clone(), spec(w))).collect()
    };
    let (from_table, from_series) = (samples(&cases(&fine)), samples(&cases(&fourier())));
    for (i, (a, b)) in from_table.iter().zip(&from_series).enumerate() {
        let scale = b.iter().map(|s| s.delta.abs()).fold(0.0, f64::max);
        let worst = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x.delta - y.delta).abs())
            .fold(0.0, f64::max);
        // Interpolation error ~ 0.3·(2π/256)³ ≈ 4e-6 of k̄; a wrong piece would be ~1e-2.
        assert!(
            worst <= 2e-4 * scale,
            "ω = {}: δ from the table differs from the series by {worst:e} m (scale {scale:e} m)",
            omegas[i]
        );
    }
}
