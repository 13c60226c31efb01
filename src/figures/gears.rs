//! The gear-pair figure: the two involute gears at one instant, their contact state, and
//! the pose both it and the window draw.

use super::*;

pub(super) fn gears(d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let omega = d.settings.omega;
    let note = settings_note(d);
    let p = d.params.clone();
    let time = d.settings.time;
    let exaggeration = d.settings.exaggeration;
    let one_column = d.settings.one_column();
    let r = finished(d.case(&OMEGA, omega)?, || {
        format!("the case at ω = {omega} rad/s")
    })?;
    // The sample nearest the requested time (0: the end of the run).
    let s = if time > 0.0 {
        r.steady
            .iter()
            .min_by(|a, b| (a.t - time).abs().total_cmp(&(b.t - time).abs()))
            .copied()
    } else {
        r.steady.last().copied()
    }
    .ok_or_else(|| FigureError::Invalid("the run produced no samples".into()))?;
    let stat = gearscope_core::linear::static_equilibrium(&p);
    let pair = GearPair {
        z1: p.gear.z1,
        z2: p.gear.z2,
        module_m: p.gear.module,
        pressure_angle_rad: p.gear.pressure_angle,
    };
    let pose = gear_pose(&p, &pair, omega, &s, &stat.q, exaggeration);
    let contact = gearscope_core::model::Contact::of(s.delta, p.mesh.b);
    let style = GearStyle {
        contact: contact_color(contact),
        ..GearStyle::default()
    };
    // Short lines (the view draws the first half at its top, the rest at its bottom, clear
    // of the gears): the state, the contact, the time and the scale.
    let notes = vec![
        format!(
            "δ = {}, Fₘ = {}",
            gearscope_render::si_text(s.delta, "m", 4),
            gearscope_render::si_text(s.mesh_force, "N", 4)
        ),
        format!("contact: {}", contact_name(contact)),
        format!(
            "t = {}, {}",
            gearscope_render::si_text(s.t, "s", 5),
            if exaggeration == 1.0 {
                "true scale".to_string()
            } else {
                format!("displacements ×{exaggeration}")
            }
        ),
    ];
    let a = pair.centre_distance_m();
    let r1 = pair.gear1().tip_radius_m();
    let r2 = pair.gear2().tip_radius_m();
    let full = GearsView {
        title: format!(
            "(a) gear pair z₁ = {}, z₂ = {}, mₙ = {} mm",
            pair.z1,
            pair.z2,
            p.gear.module * 1e3
        ),
        pair,
        pose,
        style,
        centre_m: [0.5 * (a + r2 - r1), 0.0],
        width_m: 1.08 * (a + r1 + r2),
        notes,
    };
    // At one column the pair fills the panel's width, leaving no room above or below it for
    // the notes: the state goes into (b)'s title instead (the CSV has it all).
    let zoom_title = if one_column {
        format!(
            "(b) mesh zone: {}, δ = {}",
            contact_name(contact),
            gearscope_render::si_text(s.delta, "m", 3)
        )
    } else {
        "(b) mesh zone".to_string()
    };
    let mut full = full;
    if one_column {
        full.notes.clear();
    }
    let zoom = GearsView {
        title: zoom_title,
        centre_m: pair.pitch_point_m(),
        width_m: 10.0 * p.gear.module,
        // The state is written once, in (a).
        notes: Vec::new(),
        ..full.clone()
    };
    let csv = format!(
        "t,y1,theta1,y2,theta2,delta,Fm,phi1,phi2,exaggeration\n{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}\n",
        s.t, s.q[0], s.q[1], s.q[2], s.q[3], s.delta, s.mesh_force, pose.phi1_rad, pose.phi2_rad, exaggeration
    );
    Ok(Figure {
        kind: FigureKind::Gears,
        scene: Scene {
            legend: Vec::new(),
            title: format!(
                "The gear pair at ω = {omega} rad/s ({})",
                data::impact_title(r)
            ),
            note,
            panels: vec![
                Panel {
                    area: [0.0, 0.0, 0.6, 1.0],
                    kind: PanelKind::Gears(full),
                },
                Panel {
                    area: [0.6, 0.0, 1.0, 1.0],
                    kind: PanelKind::Gears(zoom),
                },
            ],
        },
        csv,
        facts: serde_json::json!({ "t": s.t, "contact": contact_name(contact), "exaggeration": exaggeration }),
    })
}

pub fn contact_color(c: gearscope_core::model::Contact) -> Rgba {
    match c {
        gearscope_core::model::Contact::Drive => RED,
        gearscope_core::model::Contact::Separated => GREY,
        gearscope_core::model::Contact::Back => PURPLE,
    }
}

pub fn contact_name(c: gearscope_core::model::Contact) -> &'static str {
    match c {
        gearscope_core::model::Contact::Drive => "drive flank",
        gearscope_core::model::Contact::Separated => "teeth apart (in the backlash gap)",
        gearscope_core::model::Contact::Back => "back flank",
    }
}

/// Pose of the drawn gears for a state: rigid rotation ω_i t plus θ_i, with the dynamic parts
/// of θ_i and y_i (about the static equilibrium `q_static`) multiplied by `exaggeration`. The
/// lateral coordinates are drawn perpendicular to the line of centres: the lumped model has no
/// centre-distance change, which a shift along the inclined line of action would add.
pub fn gear_pose(
    p: &gearscope_core::params::Params,
    pair: &GearPair,
    omega1: f64,
    s: &Sample,
    q_static: &[f64; 4],
    exaggeration: f64,
) -> GearPose {
    let omega2 = omega1 * p.gear.z1 as f64 / p.gear.z2 as f64;
    let ex = |i: usize| q_static[i] + exaggeration * (s.q[i] - q_static[i]);
    let _ = pair;
    let wrap = |x: f64| x.rem_euclid(2.0 * std::f64::consts::PI);
    GearPose {
        phi1_rad: wrap(omega1 * s.t) + ex(1),
        phi2_rad: wrap(omega2 * s.t) + ex(3),
        offset1_m: [0.0, ex(0)],
        offset2_m: [0.0, ex(2)],
    }
}
