//! The equations of motion exist in two forms: the models' (`model.rs`, used by RK4, the
//! adaptive method and the energy check) and the lockstep kernel's (`newmark.rs`, written as
//! whole-lane vector arithmetic for speed). Both are evaluated here at many random states in
//! contact, in the gap and on the back flank, for both models and every option, and must agree
//! to 1e-13 of each quantity's typical size: a term written differently in one of them fails.
use gearscope_core::kernel::{evaluate_exact, NewmarkModel, StateLanes};
use gearscope_core::model::{Contact, GearDynamics, LateralTorsionalModel, TorsionalModel};
use gearscope_core::params::Params;

/// A small deterministic generator (xorshift64*), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        x as f64 / (1u64 << 52) as f64 - 1.0
    }
}

const TOLERANCE: f64 = 1e-13;
const STATES: usize = 4000;

/// Values of one quantity from both forms, and the worst disagreement relative to the
/// quantity's largest magnitude over all states.
#[derive(Default)]
struct Compare {
    pairs: Vec<(f64, f64)>,
}
impl Compare {
    fn push(&mut self, model: f64, kernel: f64) {
        self.pairs.push((model, kernel));
    }
    fn worst(&self) -> f64 {
        let scale = self
            .pairs
            .iter()
            .fold(0.0f64, |m, (a, _)| m.max(a.abs()))
            .max(f64::MIN_POSITIVE);
        self.pairs
            .iter()
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / scale))
    }
}

fn check(name: &str, model: &dyn NewmarkModel, p: &Params, seed: u64) {
    let k = model.kernel_constants();
    let mut rng = Rng(seed);
    let b = p.mesh.b;
    // Deflections of a few backlash widths (drive contact, gap and back contact all occur),
    // velocities of the size a resonant response reaches.
    let (len, vel) = (4.0 * b, 0.2);
    let (rb1, rb2) = (p.gear.rb1, p.gear.rb2);
    let mut quantities: Vec<Compare> = (0..7).map(|_| Compare::default()).collect();
    let mut seen = [0usize; 3];
    for _ in 0..STATES {
        let t = 0.05 * (rng.next() + 1.0);
        let lateral = if model.has_lateral() { 1.0 } else { 0.0 };
        let q = [
            lateral * len * rng.next(),
            len / rb1 * rng.next(),
            lateral * len * rng.next(),
            len / rb2 * rng.next(),
        ];
        let v = [
            lateral * vel * rng.next(),
            vel / rb1 * rng.next(),
            lateral * vel * rng.next(),
            vel / rb2 * rng.next(),
        ];
        let m = model.evaluate_at(t, &q, &v, None);
        let state = StateLanes::<1> {
            t: [t],
            q: q.map(|x| [x]),
            v: v.map(|x| [x]),
        };
        let e = evaluate_exact(&k, &state);
        seen[match m.contact {
            Contact::Drive => 0,
            Contact::Separated => 1,
            Contact::Back => 2,
        }] += 1;
        for i in 0..4 {
            quantities[i].push(m.accel[i], e.accel[i][0]);
        }
        quantities[4].push(m.delta, e.delta[0]);
        quantities[5].push(m.delta_dot, e.delta_dot[0]);
        quantities[6].push(m.mesh_force, e.mesh_force[0]);
    }
    assert!(
        seen.iter().all(|&n| n > STATES / 20),
        "{name}: the states must cover drive contact, the gap and back contact: {seen:?}"
    );
    let names = ["ÿ1", "θ̈1", "ÿ2", "θ̈2", "δ", "δ'", "F_m"];
    for (q, n) in quantities.iter().zip(names) {
        let w = q.worst();
        eprintln!("{name}: {n} worst relative difference {w:.2e}");
        if model.has_lateral() || !(n == "ÿ1" || n == "ÿ2") {
            assert!(
                w <= TOLERANCE,
                "{name}: {n} differs by {w:.2e} of its size (allowed {TOLERANCE:e})"
            );
        }
    }
}

fn params(overrides: &[&str]) -> Params {
    let mut p = Params::default_set();
    p.apply_overrides(overrides).expect("valid overrides");
    p
}

#[test]
fn lateral_torsional_model_and_kernel_agree_for_every_option() {
    for (i, overrides) in [
        &[][..],
        &["options.gravity_at_mass_center=true"][..],
        &["options.mesh_damping_in_backlash=false"][..],
        // Large eccentricities make every ρ coupling term count.
        &["gear.rho1=2e-4", "gear.rho2=1.5e-4"][..],
    ]
    .into_iter()
    .enumerate()
    {
        let p = params(overrides);
        for omega in [800.0, 3850.0, 6000.0] {
            let m = LateralTorsionalModel::new(&p, omega);
            check(
                &format!("4-DOF {overrides:?} ω={omega}"),
                &m,
                &p,
                0x9e37_79b9 + i as u64 * 17 + omega as u64,
            );
        }
    }
}

#[test]
fn torsional_model_and_kernel_agree() {
    for overrides in [&[][..], &["options.mesh_damping_in_backlash=false"][..]] {
        let p = params(overrides);
        let m = TorsionalModel::new(&p, 2000.0);
        check(&format!("2-DOF {overrides:?}"), &m, &p, 0x51ed_270b);
    }
}

/// The models' Jacobians (the derivative of their equations, written out) against central
/// differences of the equations themselves (the trait's default), at random states on every
/// branch, for every option: agreement to the differences' own accuracy. Without eccentricity
/// that is ~2e-7 of each row's size. With it, the terms in sin(ωt + θ) are differenced at
/// ωt ≈ 400 rad, where the angle is resolved to ~1e-13 rad against steps of ~5e-10 rad, so
/// the differences themselves are good to ~1e-5 there.
#[test]
fn jacobians_match_differences_of_the_equations() {
    struct Differences<'a, M: GearDynamics>(&'a M);
    impl<M: GearDynamics> GearDynamics for Differences<'_, M> {
        fn forcing(&self) -> &gearscope_core::model::Forcing {
            self.0.forcing()
        }
        fn backlash(&self) -> f64 {
            self.0.backlash()
        }
        fn evaluate(
            &self,
            ex: &gearscope_core::model::Excitation,
            ang: &gearscope_core::model::Angles,
            q: &[f64; 4],
            v: &[f64; 4],
            branch: Option<Contact>,
        ) -> gearscope_core::model::Evaluation {
            self.0.evaluate(ex, ang, q, v, branch)
        }
        fn mesh_deflection(
            &self,
            ex: &gearscope_core::model::Excitation,
            ang: &gearscope_core::model::Angles,
            q: &[f64; 4],
        ) -> f64 {
            self.0.mesh_deflection(ex, ang, q)
        }
        fn scales(&self) -> &gearscope_core::model::ModelScales {
            self.0.scales()
        }
        fn has_lateral(&self) -> bool {
            self.0.has_lateral()
        }
    }
    fn compare<M: GearDynamics>(name: &str, m: &M, p: &Params) {
        let tolerance = if p.gear.rho1 == 0.0 && p.gear.rho2 == 0.0 {
            1e-6
        } else {
            2e-5
        };
        let fd = Differences(m);
        let mut rng = Rng(0x1234_5678);
        let (len, vel) = (4.0 * p.mesh.b, 0.2);
        let (rb1, rb2) = (p.gear.rb1, p.gear.rb2);
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            let t = 0.05 * (rng.next() + 1.0);
            let q = [
                len * rng.next(),
                len / rb1 * rng.next(),
                len * rng.next(),
                len / rb2 * rng.next(),
            ];
            let v = [
                vel * rng.next(),
                vel / rb1 * rng.next(),
                vel * rng.next(),
                vel / rb2 * rng.next(),
            ];
            let branch = Some(m.evaluate_at(t, &q, &v, None).contact);
            let (a, b) = (
                m.jacobian(t, &q, &v, branch),
                fd.jacobian(t, &q, &v, branch),
            );
            for (ma, mb) in [(a.dq, b.dq), (a.dv, b.dv)] {
                for i in 0..4 {
                    let scale = (0..4)
                        .fold(0.0f64, |s, j| s.max(ma[i][j].abs()))
                        .max(f64::MIN_POSITIVE);
                    for j in 0..4 {
                        worst = worst.max((ma[i][j] - mb[i][j]).abs() / scale);
                    }
                }
            }
        }
        eprintln!("{name}: worst relative difference {worst:.2e}");
        assert!(
            worst < tolerance,
            "{name}: {worst:e} (allowed {tolerance:e})"
        );
    }
    for overrides in [
        &[][..],
        &["options.gravity_at_mass_center=true"][..],
        &["options.mesh_damping_in_backlash=false"][..],
        &["gear.rho1=2e-4", "gear.rho2=1.5e-4"][..],
        &["gear.rho1=0", "gear.rho2=0"][..],
        &["gear.rho1=0", "gear.rho2=0", "support.ct1=0"][..],
    ] {
        let p = params(overrides);
        compare(
            &format!("4-DOF {overrides:?}"),
            &LateralTorsionalModel::new(&p, 3850.0),
            &p,
        );
        compare(
            &format!("2-DOF {overrides:?}"),
            &TorsionalModel::new(&p, 3850.0),
            &p,
        );
    }
}

/// The mesh terms of issue #23 in both forms: a Fourier stiffness of three harmonics (cosine
/// and sine parts), a rectangular one (ε = 1.6, the double-pair zone off the phase origin),
/// the transmission error's harmonics 2–4, and a stiffness and error harmonics together, for
/// the 4-DOF model at three speeds and the 2-DOF model. The parameter sets are built from the
/// public fields and validated; both forms must agree to the same 1e-13 as without them (k_m(t)
/// and e(t) enter δ, F_m and every acceleration, so a term written differently shows).
#[test]
fn models_and_kernel_agree_with_a_varying_mesh() {
    use gearscope_core::mesh::{MeshStiffnessSpec, StiffnessKind, TransmissionErrorSpec};
    let fourier = MeshStiffnessSpec {
        kind: StiffnessKind::Fourier,
        cos: vec![0.12, -0.04, 0.015],
        sin: vec![0.05, 0.02, -0.01],
        ..Default::default()
    };
    let rectangular = MeshStiffnessSpec {
        kind: StiffnessKind::Rectangular,
        contact_ratio: 1.6,
        phase: 0.25,
        ..Default::default()
    };
    // Harmonics 2, 3, 4 of the transmission error [m] and their phases [rad] (harmonic 1 is
    // mesh.er = 25 µm): large enough to move δ by a visible fraction of the backlash.
    let error = TransmissionErrorSpec {
        amplitude: vec![6e-6, 2e-6, 1e-6],
        phase: vec![0.4, -1.1, 2.0],
    };
    let none = TransmissionErrorSpec::default();
    let cases = [
        ("Fourier k", fourier.clone(), none.clone()),
        ("rectangular k", rectangular.clone(), none),
        (
            "error harmonics",
            MeshStiffnessSpec::default(),
            error.clone(),
        ),
        ("Fourier k + error harmonics", fourier, error.clone()),
        ("rectangular k + error harmonics", rectangular, error),
    ];
    for (i, (name, stiffness, transmission_error)) in cases.into_iter().enumerate() {
        let mut p = Params::default_set();
        p.mesh_stiffness = stiffness;
        p.transmission_error = transmission_error;
        p.validate().expect("a valid varying mesh");
        let seed = 0x2545_f491 + 31 * i as u64;
        for omega in [800.0, 3850.0, 6000.0] {
            let m = LateralTorsionalModel::new(&p, omega);
            assert!(m.forcing.mesh_varies(), "{name}: the mesh must vary");
            check(
                &format!("4-DOF {name} ω={omega}"),
                &m,
                &p,
                seed + omega as u64,
            );
        }
        let m = TorsionalModel::new(&p, 2000.0);
        check(&format!("2-DOF {name}"), &m, &p, seed ^ 0x51ed);
    }
}
