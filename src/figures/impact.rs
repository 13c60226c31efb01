//! Impact panels (Figs. 5, 8, 11) and the δ(t) plot with the ±b band they share with the
//! window.

use super::*;

/// How the δ(t) plot with the ±b band is drawn.
pub struct DeltaPlotStyle {
    pub color: Rgba,
    /// Thin the line to about this many points (the marks use every sample).
    pub max_points: usize,
    /// Mark where contact is lost (δ falls below +b) and where the back flanks hit (below −b).
    pub contact_marks: bool,
}

/// Where the teeth separate (δ falls below +b) and where the back flanks hit (δ below −b).
pub(super) fn contact_loss_marks(samples: &[Sample], b: f64) -> (Vec<[f32; 2]>, Vec<[f32; 2]>) {
    let mut loss = Vec::new();
    let mut back = Vec::new();
    for w in samples.windows(2) {
        let (c0, c1) = (Contact::of(w[0].delta, b), Contact::of(w[1].delta, b));
        if c0 == Contact::Drive && c1 != Contact::Drive {
            loss.push([w[1].t as f32, w[1].delta as f32]);
        }
        if c0 != Contact::Back && c1 == Contact::Back {
            back.push([w[1].t as f32, w[1].delta as f32]);
        }
    }
    (loss, back)
}

/// The δ(t) plot with the ±b backlash band: the impact figures' panels and the window's δ(t)
/// view are this one plot.
pub fn delta_band_plot(
    title: String,
    x_label: &str,
    samples: &[Sample],
    b: f64,
    y_range: [f64; 2],
    style: &DeltaPlotStyle,
) -> Plot2d {
    let x_range = [
        samples.first().map_or(0.0, |s| s.t),
        samples.last().map_or(1.0, |s| s.t),
    ];
    let step = samples.len().div_ceil(style.max_points.max(1)).max(1);
    let edge = |y: f64| Line {
        points: vec![[x_range[0] as f32, y as f32], [x_range[1] as f32, y as f32]],
        color: GREY,
        width_px: 1.0,
    };
    let mut legend = vec![("±b: backlash gap (teeth apart)".to_string(), GREY)];
    let mut clouds = Vec::new();
    if style.contact_marks {
        let (loss, back) = contact_loss_marks(samples, b);
        for (points, color) in [(loss, ORANGE), (back, RED)] {
            if !points.is_empty() {
                clouds.push(Cloud {
                    points,
                    color,
                    diameter_px: 6.0,
                });
            }
        }
        legend.push(("o contact lost".into(), ORANGE));
        legend.push(("o back-flank hit".into(), RED));
    }
    Plot2d {
        title,
        x_label: x_label.into(),
        y_label: "mesh deflection δ [m]".into(),
        x_range,
        y_range,
        y_log: false,
        bands: vec![Band {
            y0: -b,
            y1: b,
            color: GAP,
        }],
        lines: vec![
            edge(b),
            edge(-b),
            Line {
                points: samples
                    .iter()
                    .step_by(step)
                    .map(|s| [s.t as f32, s.delta as f32])
                    .collect(),
                color: style.color,
                width_px: 1.3,
            },
        ],
        clouds,
        markers: vec![],
        cells: None,
        colour_bar: None,
        end_labels: Vec::new(),
        legend,
    }
}

pub(super) fn format_value(axis: SweepAxis, v: f64) -> String {
    match axis {
        SweepAxis::Omega => format!("ω = {v} rad/s"),
        SweepAxis::Backlash => format!("b = {}", gearscope_render::si_text(v, "m", 3)),
        SweepAxis::ErrorAmplitude => format!("e_r = {}", gearscope_render::si_text(v, "m", 3)),
    }
}

pub(super) fn impact(
    kind: FigureKind,
    axis: SweepAxis,
    d: &mut FigureData<'_>,
) -> Result<Figure, FigureError> {
    let suffix = axis_suffix(axis, d);
    let note = settings_note(d);
    let mut panels = Vec::new();
    let mut csv = format!("{},t,delta,b\n", axis.key());
    let mut classes = Vec::new();
    for (i, v) in axis.impact_cases().into_iter().enumerate() {
        let r = d.case(axis, v)?;
        let tail = data::tail_revolutions(r, 2);
        for s in tail {
            csv.push_str(&format!("{v:e},{:e},{:e},{:e}\n", s.t, s.delta, r.b));
        }
        let b = r.b;
        let y_range = padded_range(tail.iter().map(|s| s.delta).chain([b, -b]));
        let steady = r.steady();
        classes.push(serde_json::json!({ "value": v, "impact": steady.impact, "impact_paper": steady.impact_paper }));
        let (col, row) = (i % 2, i / 2);
        panels.push(Panel {
            area: [
                0.5 * col as f32,
                0.5 * row as f32,
                0.5 * (col + 1) as f32,
                0.5 * (row + 1) as f32,
            ],
            kind: PanelKind::Plot(delta_band_plot(
                format!(
                    "({}) {}: {}",
                    ["a", "b", "c", "d"][i],
                    format_value(axis, v),
                    data::impact_title(r)
                ),
                "time t [s]",
                tail,
                b,
                y_range,
                &DeltaPlotStyle {
                    color: impact_color(steady.impact),
                    max_points: usize::MAX,
                    contact_marks: false,
                },
            )),
        });
    }
    Ok(Figure {
        kind,
        scene: Scene {
            title: format!(
                "Tooth impact: δ(t) over two revolutions against {}{suffix} (paper Fig. {})",
                axis.symbol(),
                fig_no(kind)
            ),
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({ "cases": classes }),
    })
}
