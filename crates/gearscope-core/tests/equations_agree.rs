//! The equations of motion exist in two forms: the models' (`model.rs`, used by RK4, the
//! adaptive method and the energy check) and the lockstep kernel's (`newmark.rs`, written as
//! whole-lane vector arithmetic for speed). Both are evaluated here at many random states in
//! contact, in the gap and on the back flank, for both models and every option, and must agree
//! to 1e-13 of each quantity's typical size: a term written differently in one of them fails.
use gearscope_core::model::{Contact, LateralTorsionalModel, TorsionalModel};
use gearscope_core::newmark::{evaluate_exact, NewmarkModel, StateLanes};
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
