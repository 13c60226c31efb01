//! Bifurcation diagrams (Figs. 4, 7, 10): Poincaré points of a sweep, coloured and shaped by
//! impact class, and (with λ1 measured) a strip of λ1 under them, marked by motion type in
//! the motion colours (squares; no colour of the strip is an impact class's).

use super::*;
use gearscope_core::lyapunov::MotionClass;

pub(super) fn bifurcation(fig: SweptFigure, d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let axis = fig.axis;
    let pts: Vec<SweepPoint> = all_finished(axis, d.sweep(axis)?)?.to_vec();
    let (v0, v1) = paper_sweep(axis).range;
    let section = d.settings.section;
    // Every point of the section with the static equilibrium it is drawn about.
    let mut csv = format!(
        "{},t_s,impact,y1_m,theta1_rad,y1_static_m,theta1_static_rad\n",
        axis.key
    );
    for p in pts.iter().filter(|p| p.diverged.is_none()) {
        for s in p.section(section) {
            csv.push_str(&format!(
                "{:e},{:e},{},{:e},{:e},{:e},{:e}\n",
                p.value,
                s.t,
                p.impact.as_str(),
                s.q[0],
                s.q[1],
                p.static_q[0],
                p.static_q[1]
            ));
        }
    }
    let strip = lyapunov_strip(&pts, &axis.axis_label(), (v0, v1));
    // With the strip, the diagrams take the upper two thirds.
    let diagram_bottom = if strip.is_some() { 0.66 } else { 1.0 };
    let mut panels = Vec::new();
    for (i, (idx, name, label)) in [
        (0usize, "lateral y1", "y1 − y1,static [m]"),
        (1usize, "torsional θ1", "θ1 − θ1,static [rad]"),
    ]
    .into_iter()
    .enumerate()
    {
        let clouds = poincare_clouds(&pts, idx, section, true);
        let y_range = padded_range(pts.iter().filter(|p| p.diverged.is_none()).flat_map(|p| {
            p.section(section)
                .into_iter()
                .map(move |s| s.q[idx] - p.static_q[idx])
        }));
        panels.push(Panel {
            area: [0.5 * i as f32, 0.0, 0.5 * (i + 1) as f32, diagram_bottom],
            // No legend: both panels share the key, the figure's, under its title.
            kind: PanelKind::Plot(Plot2d {
                x_range: [v0, v1],
                y_range,
                clouds,
                ..Plot2d::new(
                    format!(
                        // "About its static equilibrium" is the y label's (y₁ − y₁,static).
                        "({}) {name}, {}",
                        ["a", "b"][i],
                        match section {
                            gearscope_core::sweep::Section::Tc => "once per Tc",
                            gearscope_core::sweep::Section::Revolution => "once per revolution",
                        }
                    ),
                    axis.axis_label(),
                    label,
                )
            }),
        });
    }
    let lyapunov_facts: Vec<serde_json::Value> = pts
        .iter()
        .filter_map(|p| match &p.lyapunov {
            Some(Ok(l)) => Some(serde_json::json!({
                "value": p.value,
                "lle_per_s": l.exponents_per_s[0],
                "lle_uncertainty_per_s": l.uncertainty_per_s[0],
                "lle_per_tc": l.exponents_per_s[0] * l.common_period_s,
                "motion": l.motion.name(),
            })),
            _ => None,
        })
        .collect();
    if let Some(strip) = strip {
        panels.push(Panel {
            area: [0.0, 0.7, 1.0, 1.0],
            kind: PanelKind::Plot(strip),
        });
    }
    let facts = serde_json::json!({
        "points": pts.len(),
        "lyapunov": lyapunov_facts,
        "section": section.describe(),
        "section_points": d.settings.section_points(),
        "drawn_about": "each point's static equilibrium (y1_static_m, theta1_static_rad in the CSV)",
    });
    Ok(fig.finish("Bifurcation diagram", impact_legend(), panels, csv, facts))
}

/// Poincaré points of coordinate `idx` (0 = y1, 1 = θ1, …) against the swept value, one cloud
/// per impact class in its colour and shape ([`impact_color`], [`impact_shape`]); diverged
/// points are left out.
pub fn poincare_clouds(
    pts: &[SweepPoint],
    idx: usize,
    section: gearscope_core::sweep::Section,
    about_static: bool,
) -> Vec<Cloud> {
    [Impact::None, Impact::Single, Impact::Double]
        .into_iter()
        .filter_map(|class| {
            let points: Vec<[f32; 2]> = pts
                .iter()
                .filter(|p| p.diverged.is_none() && p.impact == class)
                .flat_map(|p| {
                    let offset = if about_static { p.static_q[idx] } else { 0.0 };
                    p.section(section)
                        .into_iter()
                        .map(move |s| [p.value as f32, (s.q[idx] - offset) as f32])
                })
                .collect();
            (!points.is_empty()).then(|| Cloud {
                points,
                color: impact_color(class),
                // Large enough that the triangles read as triangles in print.
                diameter_px: 3.0,
                shape: impact_shape(class),
            })
        })
        .collect()
}

/// The colour of a motion type in the λ1 strip: the regime maps' (periodic as period-1), so
/// that a class keeps its colour from figure to figure, and none of them an impact class's.
fn motion_color(m: MotionClass) -> Rgba {
    super::map::strip_motion_color(m)
}

/// The strip's marks: squares, a shape no impact class has.
const STRIP_SHAPE: scene::MarkerShape = scene::MarkerShape::Square;

/// λ1·Tc on the signed log scale s(x) = sign(x)·log10(1 + |x|): the strip must show both a
/// chaotic +100 per Tc and a periodic −0.4 per Tc, and above all their sign.
fn signed_log(x: f64) -> f64 {
    x.signum() * (1.0 + x.abs()).log10()
}

/// The strip of λ1 against the swept value over `x_range`, one cloud per motion type (None
/// when no point has λ1): the figures' and the window's bifurcation views.
pub fn lyapunov_strip(pts: &[SweepPoint], x_label: &str, x_range: (f64, f64)) -> Option<Plot2d> {
    let measured: Vec<(f64, f64, MotionClass)> = pts
        .iter()
        .filter_map(|p| match &p.lyapunov {
            Some(Ok(l)) => Some((
                p.value,
                signed_log(l.exponents_per_s[0] * l.common_period_s),
                l.motion,
            )),
            _ => None,
        })
        .collect();
    if measured.is_empty() {
        return None;
    }
    let (v0, v1) = x_range;
    let classes = [
        (MotionClass::Periodic(1), "periodic (nT)"),
        (MotionClass::QuasiPeriodic, "quasi-periodic"),
        (MotionClass::Chaotic, "chaotic"),
        (MotionClass::Undetermined, "undetermined"),
    ];
    let same =
        |a: MotionClass, b: MotionClass| std::mem::discriminant(&a) == std::mem::discriminant(&b);
    let clouds = classes
        .iter()
        .filter_map(|(class, _)| {
            let points: Vec<[f32; 2]> = measured
                .iter()
                .filter(|(_, _, m)| same(*m, *class))
                .map(|(v, y, _)| [*v as f32, *y as f32])
                .collect();
            (!points.is_empty()).then(|| Cloud {
                points,
                color: motion_color(*class),
                diameter_px: 5.0,
                shape: STRIP_SHAPE,
            })
        })
        .collect();
    let y_range = padded_range(measured.iter().map(|m| m.1).chain([0.0]));
    Some(Plot2d {
        x_range: [v0, v1],
        y_range,
        lines: vec![
            Line {
                points: vec![[v0 as f32, 0.0], [v1 as f32, 0.0]],
                color: GREY,
                width_px: 1.0,
            },
            Line {
                points: measured
                    .iter()
                    .map(|(v, y, _)| [*v as f32, *y as f32])
                    .collect(),
                color: [0.7, 0.7, 0.72, 1.0],
                width_px: 1.0,
            },
        ],
        clouds,
        // The classes present, so a small view is not covered by its legend.
        legend: classes
            .iter()
            .filter(|(c, _)| measured.iter().any(|(_, _, m)| same(*m, *c)))
            .map(|(c, name)| (format!("{} {name}", STRIP_SHAPE.glyph()), motion_color(*c)))
            .collect(),
        ..Plot2d::new(
            "(c) largest Lyapunov exponent λ1 per forcing period Tc",
            x_label,
            "sign(λ1) log10(1 + |λ1 Tc|)",
        )
    })
}
