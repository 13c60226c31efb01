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
        x_range,
        y_range,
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
        legend,
        ..Plot2d::new(title, x_label, "mesh deflection δ [m]")
    }
}

/// "ω = 850 rad/s", "b = 30 µm": the symbol and the value (lengths with an SI prefix).
pub(super) fn format_value(axis: &Quantity, v: f64) -> String {
    if axis.key == OMEGA.key {
        format!("{} = {v} {}", axis.symbol, axis.unit)
    } else {
        format!(
            "{} = {}",
            axis.symbol,
            gearscope_render::si_text(v, axis.unit, 3)
        )
    }
}

/// Mesh periods an impact panel shows: enough to see several impacts, few enough that each
/// is drawn apart (two revolutions are 100 mesh periods with 50 teeth).
pub const IMPACT_WINDOW_MESH_PERIODS: f64 = 4.0;

/// The samples of `tail` in a window of `periods` mesh periods (1/`f_m` [s] each) that
/// starts half a period before the first loss of contact, or at the start without one.
pub(super) fn impact_window(tail: &[Sample], b: f64, f_m: f64, periods: f64) -> &[Sample] {
    let Some(first) = tail.first() else {
        return tail;
    };
    let (loss, back) = contact_loss_marks(tail, b);
    let first_event = loss
        .iter()
        .chain(&back)
        .map(|p| p[0] as f64)
        .fold(f64::INFINITY, f64::min);
    let length = periods / f_m.max(1e-9);
    let last = tail.last().map_or(first.t, |s| s.t);
    let start = if first_event.is_finite() {
        (first_event - 0.5 / f_m.max(1e-9)).clamp(first.t, (last - length).max(first.t))
    } else {
        first.t
    };
    let i0 = tail.partition_point(|s| s.t < start);
    let i1 = tail.partition_point(|s| s.t <= start + length);
    &tail[i0..i1.max(i0 + 1).min(tail.len())]
}

pub(super) fn impact(fig: SweptFigure, d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let axis = fig.axis;
    let mut panels = Vec::new();
    let mut csv = format!("{},t,delta,b\n", axis.key);
    let mut classes = Vec::new();
    let mut key: Vec<(String, Rgba)> = Vec::new();
    for (i, v) in paper_sweep(axis).impact_cases.into_iter().enumerate() {
        let r = finished(d.case(axis, v)?, || {
            format!("the case at {}", format_value(axis, v))
        })?;
        let tail = data::tail_revolutions(r, 2);
        for s in tail {
            csv.push_str(&format!("{v:e},{:e},{:e},{:e}\n", s.t, s.delta, r.b));
        }
        let b = r.b;
        // The scale holds the whole two revolutions, shaded behind a window of a few mesh
        // periods where each impact can be seen.
        let y_range = padded_range(tail.iter().map(|s| s.delta).chain([b, -b]));
        let (lo, hi) = tail
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), s| {
                (a.min(s.delta), c.max(s.delta))
            });
        let window = impact_window(tail, b, r.f_m(), IMPACT_WINDOW_MESH_PERIODS);
        let steady = r.steady();
        classes.push(serde_json::json!({ "value": v, "impact": steady.impact, "impact_paper": steady.impact_paper }));
        let (col, row) = (i % 2, i / 2);
        let mut plot = delta_band_plot(
            format!(
                "({}) {}: {}",
                ["a", "b", "c", "d"][i],
                format_value(axis, v),
                data::impact_title(r)
            ),
            "time t [s]",
            window,
            b,
            y_range,
            &DeltaPlotStyle {
                color: impact_color(steady.impact),
                max_points: usize::MAX,
                contact_marks: true,
            },
        );
        if lo.is_finite() {
            let [r0, g0, b0, _] = impact_color(steady.impact);
            plot.bands.insert(
                0,
                Band {
                    y0: lo,
                    y1: hi,
                    color: [r0, g0, b0, 0.14],
                },
            );
        }
        // One key for the figure (under its title), of the marks that occur.
        let (loss, back) = contact_loss_marks(window, b);
        for (label, c, shown) in [
            ("±b: backlash gap (teeth apart)", GREY, true),
            ("• contact lost", ORANGE, !loss.is_empty()),
            ("• back-flank hit", RED, !back.is_empty()),
            ("shaded: range of δ over two revolutions", GREY, true),
        ] {
            if shown && !key.iter().any(|(l, _)| l == label) {
                key.push((label.to_string(), c));
            }
        }
        plot.legend.clear();
        panels.push(Panel {
            area: [
                0.5 * col as f32,
                0.5 * row as f32,
                0.5 * (col + 1) as f32,
                0.5 * (row + 1) as f32,
            ],
            kind: PanelKind::Plot(plot),
        });
    }
    let what = format!(
        "Tooth impact: δ(t) over {} mesh periods",
        IMPACT_WINDOW_MESH_PERIODS
    );
    let facts = serde_json::json!({
        "cases": classes,
        "window_mesh_periods": IMPACT_WINDOW_MESH_PERIODS,
        "csv": "the whole two revolutions",
    });
    Ok(fig.finish(&what, key, panels, csv, facts))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, delta: f64) -> Sample {
        Sample {
            t,
            q: [0.0; 4],
            v: [0.0; 4],
            delta,
            delta_dot: 0.0,
            mesh_force: 0.0,
        }
    }

    /// The window spans the asked mesh periods, starts half a period before the first loss
    /// of contact, and holds the losses in it; without one it starts at the start.
    #[test]
    fn impact_window_frames_the_first_impacts() {
        let (b, f_m) = (5e-5, 1000.0);
        // In contact until t = 0.0413 s, then δ = 2b cos(2π f_m (t − 0.0413)): through
        // both flanks every mesh period.
        let tail: Vec<Sample> = (0..20_000)
            .map(|k| {
                let t = 0.04 + k as f64 * 5e-6;
                let phase = 2.0 * std::f64::consts::PI * f_m * (t - 0.0413).max(0.0);
                sample(t, 2.0 * b * phase.cos())
            })
            .collect();
        let (loss, _) = contact_loss_marks(&tail, b);
        let first = loss[0][0] as f64;
        let w = impact_window(&tail, b, f_m, 4.0);
        let (t0, t1) = (w[0].t, w[w.len() - 1].t);
        assert!(
            (t0 - (first - 0.5 / f_m)).abs() < 1e-5,
            "starts at {t0}, first loss {first}"
        );
        assert!(((t1 - t0) - 4.0 / f_m).abs() < 1e-5, "spans {}", t1 - t0);
        assert!(
            contact_loss_marks(w, b).0.len() >= 3,
            "the losses are in it"
        );
        let calm: Vec<Sample> = (0..100).map(|k| sample(k as f64 * 1e-4, 2.0 * b)).collect();
        assert_eq!(impact_window(&calm, b, f_m, 4.0)[0].t, 0.0);
    }
}
