//! Energy balance of the conservative case through many flank impacts (MODEL.md §3).
mod common;

use gearscope_core::model::{mechanical_energy, Contact, LateralTorsionalModel};
use gearscope_core::params::Params;
use gearscope_core::solver::{integrate, IntegratorSettings, Method, State};

/// No dampers, no fluctuations, no gravity, k_t = 0 (ρ stays 10 µm), power balance.
fn conservative() -> Params {
    common::with(&[
        "mesh.cm=0",
        "mesh.er=0",
        "support.cs1=0",
        "support.cs2=0",
        "support.ct1=0",
        "support.ct2=0",
        "support.kt1=0",
        "support.kt2=0",
        "load.Tdr=0",
        "load.Tlr=0",
        "load.g=0",
    ])
}

/// Energy above the static equilibrium at nominal speed (ρ = 0 estimate): the vibration energy.
fn vibration_energy(p: &Params, omega: f64, e0: f64) -> f64 {
    let f = p.load.tdm / p.gear.rb1;
    let delta = p.mesh.b + f / p.mesh.km;
    let y1 = -f / p.support.ks1;
    let y2 = f / p.support.ks2;
    let theta1 = (delta - y1 + y2) / p.gear.rb1;
    let omega2 = omega * p.gear.z1 as f64 / p.gear.z2 as f64;
    let e_eq = 0.5 * (p.gear.j1 * omega * omega + p.gear.j2 * omega2 * omega2)
        + 0.5 * (p.support.ks1 * y1 * y1 + p.support.ks2 * y2 * y2)
        + 0.5 * p.mesh.km * (delta - p.mesh.b).powi(2)
        - p.load.tdm * theta1;
    e0 - e_eq
}

/// Runs the conservative case; returns (max relative energy drift, flank impacts seen).
fn drift(method: Method, dt: f64, rtol: f64, t_end: f64) -> (f64, usize) {
    let p = conservative();
    let omega = 3000.0;
    let model = LateralTorsionalModel::new(&p, omega);
    let mut s = State::rest();
    let e0 = mechanical_energy(&p, omega, 0.0, &s.q, &s.v);
    let e_vib = vibration_energy(&p, omega, e0);
    assert!(e_vib > 0.0);
    let mut worst: f64 = 0.0;
    let mut impacts = 0;
    let mut last = Contact::Separated;
    let settings = IntegratorSettings { method, dt, rtol };
    integrate(&model, &settings, &mut s, t_end, 4, &mut |smp| {
        let e = mechanical_energy(&p, omega, smp.t, &smp.q, &smp.v);
        worst = worst.max((e - e0).abs() / e_vib);
        let c = Contact::of(smp.delta, p.mesh.b);
        if c != last && c != Contact::Separated {
            impacts += 1;
        }
        last = c;
    })
    .expect("conservative run stays bounded");
    (worst, impacts)
}

#[test]
fn adaptive_conserves_energy_through_impacts() {
    let (d, impacts) = drift(Method::Adaptive, 2.5e-7, 1e-12, 0.02);
    eprintln!("adaptive: drift {d:e} over {impacts} flank impacts");
    assert!(
        impacts >= 20,
        "the case must hit the flanks many times ({impacts})"
    );
    assert!(d <= 1e-8, "relative energy drift {d:e}");
}

#[test]
fn newmark_energy_error_falls_as_dt_squared() {
    let dts = [4e-7, 2e-7, 1e-7];
    let errs: Vec<f64> = dts
        .iter()
        .map(|&dt| drift(Method::Newmark, dt, 0.0, 0.01).0)
        .collect();
    eprintln!("newmark energy drift: {errs:?}");
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (1.6..=2.6).contains(&order),
            "observed order {order} from {errs:?}"
        );
    }
}
