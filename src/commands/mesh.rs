//! `gearscope stiffness` and `gearscope geometry`: what the parameter set makes of the mesh.

use crate::cli::{GeometryArgs, StiffnessArgs};
use anyhow::Result;
use gearscope_core::mesh;
use std::process::ExitCode;

pub(crate) fn stiffness(a: StiffnessArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let source = p.stiffness_source();
    let report = mesh::report(
        &p.stiffness_shape(),
        p.mesh.km,
        a.harmonics as usize,
        source,
    );
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!("source: {}", report.source);
    println!("mean k = {:.6e} N/m", report.mean_n_per_m);
    println!(
        "min  k = {:.6e} N/m at {:.4} cycles   max k = {:.6e} N/m at {:.4} cycles   max/min = {:.4}",
        report.min_n_per_m,
        report.min_at_cycles,
        report.max_n_per_m,
        report.max_at_cycles,
        report.max_n_per_m / report.min_n_per_m
    );
    println!("harmonics relative to the mean: k(psi)/k_mean = 1 + sum alpha_n cos(n psi) + beta_n sin(n psi)");
    println!(
        "  {:>3} {:>14} {:>14} {:>14}",
        "n", "alpha_n", "beta_n", "amplitude"
    );
    for (n, (al, be)) in report.alpha.iter().zip(&report.beta).enumerate() {
        println!(
            "  {:>3} {:>14.6e} {:>14.6e} {:>14.6e}",
            n + 1,
            al,
            be,
            al.hypot(*be)
        );
    }
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn geometry(a: GeometryArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let report = p.geometry().derived()?;
    if a.json {
        let j = serde_json::json!({
            "geometry": p.geometry(),
            "derived": report,
            "geometry_given": p.from_geometry.given,
            "rb_used_m": [p.gear.rb1, p.gear.rb2],
            "km_used_n_per_m": p.mesh.km,
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
        return Ok(ExitCode::SUCCESS);
    }
    let g = p.geometry();
    println!(
        "z1 = {}, z2 = {}, module = {} m, pressure angle = {:.4} deg, face width = {} m",
        g.z1,
        g.z2,
        g.module_m,
        g.pressure_angle_rad.to_degrees(),
        g.face_width_m
    );
    println!(
        "addendum coef = {}, dedendum coef = {}, shifts x1 = {}, x2 = {}",
        g.addendum_coef, g.dedendum_coef, g.shift1, g.shift2
    );
    let r = &report;
    for (i, name) in ["driving", "driven"].iter().enumerate() {
        println!(
            "{name:>8} gear: pitch r = {:.6e} m, base r_b = {:.6e} m, tip r_a = {:.6e} m, root r_f = {:.6e} m",
            r.pitch_radius_m[i], r.base_radius_m[i], r.tip_radius_m[i], r.root_radius_m[i]
        );
    }
    println!(
        "working pressure angle = {:.4} deg, centre distance = {:.6e} m",
        r.working_pressure_angle_rad.to_degrees(),
        r.centre_distance_m
    );
    println!(
        "contact_ratio = {:.4} (length of action {:.4e} m, base pitch {:.4e} m)",
        r.contact_ratio, r.length_of_action_m, r.base_pitch_m
    );
    println!(
        "mesh stiffness ({}): single-pair c' b = {:.4e} N/m, mean c_gamma_alpha b = {:.4e} N/m",
        r.stiffness_method, r.single_stiffness_n_per_m, r.mesh_stiffness_n_per_m
    );
    for note in &r.validity {
        println!("  note: {note}");
    }
    if p.from_geometry.given {
        println!(
            "the parameter set takes rb1, rb2{} from this geometry",
            if p.from_geometry.km { ", mesh.km" } else { "" }
        );
    } else {
        println!(
            "the parameter set gives rb1 = {:.6e} m, rb2 = {:.6e} m, mesh.km = {:.4e} N/m itself (the geometry is informational: give addendum_coef, dedendum_coef, shift1 or shift2, or leave out rb1 and rb2, to derive them)",
            p.gear.rb1, p.gear.rb2, p.mesh.km
        );
    }
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn sdof_of(a: crate::cli::SdofOfArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    if p.reduced.is_some() {
        anyhow::bail!(
            "the parameter set is already a reduced model; `gearscope sdof-of` takes a gear pair's"
        );
    }
    let eq = gearscope_core::params::SdofEquivalent::of(&p, a.omega);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&eq)?);
        return Ok(ExitCode::SUCCESS);
    }
    if a.toml {
        println!(
            "# The single-DOF equivalent of a gear pair at omega1 = {} rad/s (gearscope sdof-of):\n\
             # m_e = {:e} kg, k = {:e} N/m, b = {:e} m, omega_n = {:e} rad/s; run with --omega {}",
            a.omega,
            eq.mass_kg,
            eq.mesh_stiffness_n_per_m,
            eq.backlash_m,
            eq.natural_frequency_rad_s,
            eq.omega
        );
        print!("{}", eq.params(&p).to_toml_string());
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "equivalent mass m_e = 1/(rb1^2/J1 + rb2^2/J2) = {:.6e} kg",
        eq.mass_kg
    );
    println!(
        "mean mesh stiffness k = {:.6e} N/m",
        eq.mesh_stiffness_n_per_m
    );
    println!("half backlash b = {:.6e} m", eq.backlash_m);
    println!(
        "natural frequency omega_n = sqrt(k/m_e) = {:.6e} rad/s",
        eq.natural_frequency_rad_s
    );
    println!("zeta = cm / (2 sqrt(k m_e)) = {:.6}", eq.zeta);
    println!("F_m = static mesh force / (k b) = {:.6}", eq.f_mean);
    println!("F_a = er / b = {:.6} (forcing \"te\")", eq.f_alt);
    println!(
        "Omega = z1 omega1 / omega_n = {:.6} at omega1 = {} rad/s",
        eq.omega, a.omega
    );
    println!(
        "left out: shafts and bearings, lateral motion, eccentricity, torque fluctuations (the SDOF is the torsional pair's relative coordinate)"
    );
    Ok(ExitCode::SUCCESS)
}
