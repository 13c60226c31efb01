//! `gearscope stiffness` and `gearscope geometry`: what the parameter set makes of the mesh.

use crate::cli::{GeometryArgs, StiffnessArgs};
use anyhow::Result;
use gearscope_core::mesh::{self, StiffnessKind};
use std::process::ExitCode;

pub(crate) fn stiffness(a: StiffnessArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let spec = &p.mesh_stiffness;
    let source = match spec.kind {
        StiffnessKind::Constant => "constant: mesh.km".to_string(),
        StiffnessKind::Fourier => format!(
            "fourier: {} harmonics relative to the mean mesh.km",
            spec.cos.len().max(spec.sin.len())
        ),
        StiffnessKind::Rectangular => format!(
            "rectangular: contact ratio {}{}, double-pair zone centred at {} cycles; mean = contact ratio x single-pair stiffness",
            spec.contact_ratio,
            if p.from_geometry.contact_ratio { " (from the geometry)" } else { "" },
            spec.phase
        ),
        StiffnessKind::Table => format!(
            "table: {} points{}, periodic monotone cubic Hermite (Fritsch-Carlson), scaled to the mean mesh.km",
            spec.table_phase.len(),
            spec.file.as_deref().map(|f| format!(" from {f}")).unwrap_or_default()
        ),
    };
    let source = if p.from_geometry.km {
        format!("{source}; mean from the geometry (ISO 6336-1 c_gamma_alpha x face width)")
    } else {
        source
    };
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
