//! `gearscope modes`: derived quantities: speeds, frequencies, common period, static mesh
//! force, linear modes.

use crate::cli::ModesArgs;
use anyhow::Result;
use std::process::ExitCode;

pub(crate) fn modes(a: ModesArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let f = gearscope_core::model::Forcing::new(&p, a.omega);
    let tau = 2.0 * std::f64::consts::PI;
    let revs = gearscope_core::params::revolutions_per_common_period(p.gear.z1, p.gear.z2);
    let tc = gearscope_core::params::common_period_s(p.gear.z1, p.gear.z2, a.omega);
    let st = gearscope_core::linear::static_equilibrium(&p);
    let modes = gearscope_core::linear::natural_modes(&p);
    if a.json {
        let j = serde_json::json!({
            "omega1": a.omega, "omega2": f.omega2, "f_r": a.omega / tau, "f_m": f.omega_mesh / tau,
            "common_period": tc, "revolutions_per_common_period": revs,
            "static": st, "modes": modes,
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "omega1 = {:.6} rad/s   omega2 = {:.6} rad/s",
        a.omega, f.omega2
    );
    println!(
        "f_r = {:.6} Hz   f_m = z1 f_r = {:.6} Hz",
        a.omega / tau,
        f.omega_mesh / tau
    );
    println!("common period Tc = {tc:.6e} s ({revs} driving-gear revolutions)");
    println!(
        "static equilibrium (drive-flank contact, rho = 0): mesh force {:.3} N, delta = {:.4e} m, y1 = {:.4e} m, theta1 = {:.4e} rad, y2 = {:.4e} m, theta2 = {:.4e} rad",
        st.mesh_force, st.delta, st.q[0], st.q[1], st.q[2], st.q[3]
    );
    println!("linearised natural modes (rho = 0, teeth in contact):");
    println!(
        "  {:>12} {:>12} {:>14}   shape [y1, rb1*theta1, y2, rb2*theta2]",
        "rad/s", "Hz", "z1*omega1 at"
    );
    for m in &modes {
        println!(
            "  {:>12.2} {:>12.2} {:>11.1} rad/s   [{:+.3}, {:+.3}, {:+.3}, {:+.3}]",
            m.omega,
            m.hz,
            m.mesh_resonance_speed,
            m.shape[0],
            m.shape[1] * p.gear.rb1,
            m.shape[2],
            m.shape[3] * p.gear.rb2
        );
    }
    Ok(ExitCode::SUCCESS)
}
