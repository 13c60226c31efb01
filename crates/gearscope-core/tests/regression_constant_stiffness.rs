//! A constant mesh stiffness is today's computation, bit for bit (issue #23: "constant stiffness
//! reproduces today's results"): a `[mesh_stiffness]` table that says `kind = "constant"`, a
//! Fourier stiffness whose coefficients are all zero, and a transmission error whose harmonic 2
//! has amplitude 0 each give every sample of a Newmark run (t, q, q̇, δ, δ', F_m) with the same
//! bits as the set without those tables, for the 4-DOF and 2-DOF models and the single-DOF pair.
//! The comparison can tell: a Fourier coefficient of 1e-9 changes the bits.
mod common;

use gearscope_core::kernel::NewmarkModel;
use gearscope_core::mesh::{MeshStiffnessSpec, StiffnessKind, TransmissionErrorSpec};
use gearscope_core::model::{LateralTorsionalModel, OscillatorModel, TorsionalModel};
use gearscope_core::params::{Params, DEFAULT_PARAMS_TOML};
use gearscope_core::solver::{integrate, IntegratorSettings, Method, Sample, State};

const STEPS: u64 = 2000;

/// Every field of a sample, as bits.
fn bits(s: &Sample) -> [u64; 12] {
    let mut out = [0u64; 12];
    let values =
        [s.t]
            .into_iter()
            .chain(s.q)
            .chain(s.v)
            .chain([s.delta, s.delta_dot, s.mesh_force]);
    for (slot, x) in out.iter_mut().zip(values) {
        *slot = x.to_bits();
    }
    out
}

/// Every sample of `STEPS` Newmark steps of `dt` from rest.
fn newmark_run<M: NewmarkModel>(model: &M, dt: f64) -> Vec<[u64; 12]> {
    let settings = IntegratorSettings {
        method: Method::Newmark,
        dt,
        rtol: 1e-9,
    };
    let mut samples = Vec::new();
    let mut state = State::rest();
    integrate(
        model,
        &settings,
        &mut state,
        STEPS as f64 * dt,
        1,
        &mut |s| samples.push(bits(s)),
    )
    .expect("the run stays bounded");
    assert_eq!(
        samples.len() as u64,
        STEPS + 1,
        "the initial state and every step"
    );
    samples
}

/// The parameter file `base` with `tables` appended.
fn with_tables(base: &str, tables: &str) -> Params {
    Params::from_toml_str(&format!("{base}\n{tables}")).expect("a valid parameter file")
}

/// The sets that must run exactly as `base` does: the tables written in the file, the same
/// built from the public fields, and `kind = constant` as an override.
fn constant_variants(base: &str) -> Vec<(&'static str, Params)> {
    let mut from_fields = Params::from_toml_str(base).expect("a valid parameter file");
    from_fields.mesh_stiffness = MeshStiffnessSpec {
        kind: StiffnessKind::Fourier,
        cos: vec![0.0; 3],
        sin: vec![0.0; 2],
        ..Default::default()
    };
    from_fields.transmission_error = TransmissionErrorSpec {
        amplitude: vec![0.0],
        phase: vec![1.3],
    };
    from_fields.validate().expect("zero coefficients are valid");
    let mut overridden = Params::from_toml_str(base).expect("a valid parameter file");
    overridden
        .apply_overrides(&["mesh_stiffness.kind=constant"])
        .expect("a valid override");
    vec![
        (
            "kind = constant",
            with_tables(base, "[mesh_stiffness]\nkind = \"constant\"\n"),
        ),
        (
            "Fourier, all coefficients 0",
            with_tables(
                base,
                "[mesh_stiffness]\nkind = \"fourier\"\ncos = [0.0, 0.0, 0.0]\nsin = [0.0, 0.0]\n",
            ),
        ),
        (
            "error harmonic 2 of amplitude 0",
            with_tables(
                base,
                "[transmission_error]\namplitude = [0.0]\nphase = [0.7]\n",
            ),
        ),
        (
            "kind = constant and error harmonic 2 of amplitude 0",
            with_tables(
                base,
                "[mesh_stiffness]\nkind = \"constant\"\n\n\
                 [transmission_error]\namplitude = [0.0]\nphase = [0.0]\n",
            ),
        ),
        (
            "Fourier zeros and error harmonic 0 from the fields",
            from_fields,
        ),
        ("--set mesh_stiffness.kind=constant", overridden),
    ]
}

/// A Fourier stiffness with one coefficient of 1e-9: the bits must differ from `base`'s (the
/// comparison is sharp enough to see a change in the last digits).
fn barely_varying(base: &str) -> Params {
    with_tables(
        base,
        "[mesh_stiffness]\nkind = \"fourier\"\ncos = [1e-9]\nsin = [0.0]\n",
    )
}

fn assert_same_run(what: &str, baseline: &[[u64; 12]], run: &[[u64; 12]]) {
    assert_eq!(baseline.len(), run.len(), "{what}: sample count");
    if let Some(i) = (0..run.len()).find(|&i| run[i] != baseline[i]) {
        panic!(
            "{what}: sample {i} differs: {:?} vs baseline {:?}",
            run[i], baseline[i]
        );
    }
}

/// The run moves: the last sample is not the first (the comparison is not of two rests).
fn assert_moves(what: &str, run: &[[u64; 12]]) {
    assert_ne!(run[0], run[run.len() - 1], "{what}: the run does not move");
}

#[test]
fn constant_stiffness_gear_pair_runs_bit_for_bit_as_before() {
    let base = DEFAULT_PARAMS_TOML;
    let p = Params::default_set();
    let omega = 3850.0;
    let dt = common::grid_dt(&p, omega);
    let baseline_4dof = newmark_run(&LateralTorsionalModel::new(&p, omega), dt);
    let baseline_2dof = newmark_run(&TorsionalModel::new(&p, omega), dt);
    assert_moves("4-DOF", &baseline_4dof);
    assert_moves("2-DOF", &baseline_2dof);
    for (name, variant) in constant_variants(base) {
        assert_same_run(
            &format!("4-DOF, {name}"),
            &baseline_4dof,
            &newmark_run(&LateralTorsionalModel::new(&variant, omega), dt),
        );
        assert_same_run(
            &format!("2-DOF, {name}"),
            &baseline_2dof,
            &newmark_run(&TorsionalModel::new(&variant, omega), dt),
        );
    }
    let varying = barely_varying(base);
    let run = newmark_run(&LateralTorsionalModel::new(&varying, omega), dt);
    assert_ne!(run, baseline_4dof, "4-DOF: cos₁ = 1e-9 must change the run");
}

#[test]
fn constant_stiffness_sdof_runs_bit_for_bit_as_before() {
    // The ks1990 preset's table as a file would write it.
    let base = "[sdof]\nzeta = 0.05\nf_mean = 0.1\nf_alt = 0.1\nforcing = \"te\"\n";
    let p = Params::preset("ks1990").expect("the ks1990 preset is valid");
    // Ω = 0.9 on the default step of the oscillators (time in 1/ω_n).
    let (omega, dt) = (0.9, 0.02);
    let baseline = newmark_run(&OscillatorModel::new(&p, omega), dt);
    assert_moves("sdof", &baseline);
    assert_same_run(
        "sdof, the preset's table written out",
        &baseline,
        &newmark_run(
            &OscillatorModel::new(&Params::from_toml_str(base).expect("valid"), omega),
            dt,
        ),
    );
    for (name, variant) in constant_variants(base) {
        assert_same_run(
            &format!("sdof, {name}"),
            &baseline,
            &newmark_run(&OscillatorModel::new(&variant, omega), dt),
        );
    }
    let varying = barely_varying(base);
    let run = newmark_run(&OscillatorModel::new(&varying, omega), dt);
    assert_ne!(run, baseline, "sdof: cos₁ = 1e-9 must change the run");
}
