//! Bifurcation diagrams (Figs. 4, 7, 10): Poincaré points of a sweep, coloured by impact.

use super::*;

pub(super) fn bifurcation(
    kind: FigureKind,
    axis: SweepAxis,
    d: &mut FigureData<'_>,
) -> Result<Figure, FigureError> {
    let suffix = axis_suffix(axis, d);
    let note = settings_note(d);
    let pts: Vec<SweepPoint> = d.sweep(axis)?.to_vec();
    let (v0, v1) = axis.range();
    let mut csv = format!("{},revolution,impact,y1,theta1\n", axis.key());
    for p in pts.iter().filter(|p| p.diverged.is_none()) {
        for (i, s) in p.poincare.iter().enumerate() {
            csv.push_str(&format!(
                "{:e},{i},{},{:e},{:e}\n",
                p.value,
                p.impact.as_str(),
                s.q[0],
                s.q[1]
            ));
        }
    }
    let mut panels = Vec::new();
    for (i, (idx, label)) in [(0usize, "lateral y1 [m]"), (1usize, "torsional θ1 [rad]")]
        .into_iter()
        .enumerate()
    {
        let clouds = poincare_clouds(&pts, idx);
        let y_range = padded_range(
            pts.iter()
                .filter(|p| p.diverged.is_none())
                .flat_map(|p| p.poincare.iter().map(move |s| s.q[idx])),
        );
        panels.push(Panel {
            area: [0.5 * i as f32, 0.0, 0.5 * (i + 1) as f32, 1.0],
            kind: PanelKind::Plot(Plot2d {
                title: format!(
                    "({}) Poincaré points, {}",
                    ["a", "b"][i],
                    label.split(" [").next().unwrap_or(label)
                ),
                x_label: axis.label().into(),
                y_label: label.into(),
                x_range: [v0, v1],
                y_range,
                y_log: false,
                bands: vec![],
                lines: vec![],
                clouds,
                markers: vec![],
                legend: impact_legend(),
            }),
        });
    }
    Ok(Figure {
        kind,
        scene: Scene {
            title: format!(
                "Bifurcation diagram against {}{suffix} (paper Fig. {})",
                axis.symbol(),
                fig_no(kind)
            ),
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({ "points": pts.len() }),
    })
}

/// Poincaré points of coordinate `idx` (0 = y1, 1 = θ1, …) against the swept value, one cloud
/// per impact class in its colour; diverged points are left out.
pub fn poincare_clouds(pts: &[SweepPoint], idx: usize) -> Vec<Cloud> {
    [Impact::None, Impact::Single, Impact::Double]
        .into_iter()
        .filter_map(|class| {
            let points: Vec<[f32; 2]> = pts
                .iter()
                .filter(|p| p.diverged.is_none() && p.impact == class)
                .flat_map(|p| {
                    p.poincare
                        .iter()
                        .map(move |s| [p.value as f32, s.q[idx] as f32])
                })
                .collect();
            (!points.is_empty()).then(|| Cloud {
                points,
                color: impact_color(class),
                diameter_px: 2.5,
            })
        })
        .collect()
}
