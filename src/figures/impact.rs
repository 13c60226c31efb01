//! Impact panels (Figs. 5, 8, 11) and the δ(t) plot with the ±b band they share with the
//! window.
//!
//! The lines are drawn from the integration steps (re-integrated where the run kept only its
//! analysis samples, see [`data::integration_steps`]), filled in with the cubic Hermite dense
//! output of δ to at least one point a pixel column; the contact events are located on that
//! same interpolant ([`contact_events`]) and marked where they happen, exactly on ±b.

use super::*;
use gearscope_core::analysis::{contact_events, delta_hermite, ContactEvent, ContactEventKind};
use scene::MarkerShape;

/// A δ(t) plot's time axis: x = (t − `origin_s`)/`unit_s` over `window_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeAxis {
    /// t₀ [s].
    pub origin_s: f64,
    /// The unit of x [s]: the mesh period Tₘ for x in mesh periods.
    pub unit_s: f64,
    /// The drawn interval [s] (absolute times; clipped to the samples').
    pub window_s: [f64; 2],
}

impl TimeAxis {
    /// x of time `t_s`.
    pub fn x(&self, t_s: f64) -> f64 {
        (t_s - self.origin_s) / self.unit_s
    }
}

/// The time axis label of a plot in mesh periods from t₀.
pub const MESH_PERIOD_TIME_LABEL: &str = "time (t − t₀)/Tₘ";

/// How the δ(t) plot with the ±b band is drawn.
pub struct DeltaPlotStyle {
    pub color: Rgba,
    /// Points the line has at least across its window (one a pixel column of the sharpest
    /// output): where the samples are fewer, the cubic Hermite dense output of δ fills in.
    /// Never fewer than the samples themselves.
    pub min_points: usize,
    /// Mark where contact is lost (δ falls through +b) and where the back flanks hit
    /// (through −b), at the located crossings.
    pub contact_marks: bool,
}

/// The δ(t) plot and the contact events it marks (empty without `contact_marks`).
pub struct DeltaBandPlot {
    pub plot: Plot2d,
    pub events: Vec<ContactEvent>,
}

/// Colour and shape of a contact event's mark: separation a circle, back-flank hit a
/// downward triangle, in the palette's event colours (the shape tells them apart in grey
/// print).
pub fn event_mark(kind: ContactEventKind) -> (Rgba, MarkerShape) {
    match kind {
        ContactEventKind::Separation => (CONTACT_LOST, MarkerShape::Circle),
        ContactEventKind::BackFlankHit => (BACK_FLANK_HIT, MarkerShape::TriangleDown),
    }
}

/// The key's entry of a contact event's mark: its glyph and what it marks.
pub fn event_label(kind: ContactEventKind) -> String {
    let what = match kind {
        ContactEventKind::Separation => "contact lost",
        ContactEventKind::BackFlankHit => "back-flank hit",
    };
    format!("{} {what}", event_mark(kind).1.glyph())
}

/// The key's entry of the ±b lines.
pub const BACKLASH_LABEL: &str = "━ ±b: backlash gap (teeth apart)";

/// The two contact-event kinds, in the order keys list them.
pub const EVENT_KINDS: [ContactEventKind; 2] =
    [ContactEventKind::Separation, ContactEventKind::BackFlankHit];

/// (t [s], δ [m]) of the line through `samples` over `window` [s]: every sample inside, the
/// interpolated δ at both ends of the window and at `events`' times, and between samples
/// more points of the cubic Hermite dense output wherever the samples would give fewer than
/// `min_points` across the window. In time order.
pub(super) fn dense_delta(
    samples: &[Sample],
    window: [f64; 2],
    min_points: usize,
    events: &[ContactEvent],
) -> Vec<[f64; 2]> {
    let [w0, w1] = window;
    let span = w1 - w0;
    if samples.len() < 2 || !(span > 0.0) {
        return samples.iter().map(|s| [s.t, s.delta]).collect();
    }
    // The steps that cover the window.
    let i0 = samples
        .partition_point(|s| s.t <= w0)
        .saturating_sub(1)
        .min(samples.len() - 2);
    let i1 = samples
        .partition_point(|s| s.t < w1)
        .min(samples.len() - 1)
        .max(i0 + 1);
    let mut points = Vec::new();
    for w in samples[i0..=i1].windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let h = b.t - a.t;
        // Pieces of this step for `min_points` across the window.
        let pieces = ((min_points as f64 * h / span).ceil().max(1.0) as usize).min(1 << 16);
        for j in 0..pieces {
            let t = a.t + h * j as f64 / pieces as f64;
            if (w0..=w1).contains(&t) {
                let delta = if j == 0 {
                    a.delta
                } else {
                    delta_hermite(a, b, t).0
                };
                points.push([t, delta]);
            }
        }
        for edge in [w0, w1] {
            if a.t < edge && edge < b.t {
                points.push([edge, delta_hermite(a, b, edge).0]);
            }
        }
    }
    if let Some(last) = samples[..=i1].last().filter(|s| (w0..=w1).contains(&s.t)) {
        points.push([last.t, last.delta]);
    }
    // The line passes through the marks exactly.
    points.extend(events.iter().map(|e| [e.t_s, e.delta_m]));
    points.sort_by(|a, b| a[0].total_cmp(&b[0]));
    points.dedup_by(|a, b| a[0] == b[0]);
    points
}

/// The δ(t) plot with the ±b backlash band: the impact figures' panels and the window's δ(t)
/// view are this one plot. `samples` are integration steps (δ and dδ/dt at each); the plot
/// shows `axis.window_s` with x = (t − t₀)/unit.
pub fn delta_band_plot(
    title: String,
    x_label: &str,
    samples: &[Sample],
    b: f64,
    y_range: [f64; 2],
    axis: &TimeAxis,
    style: &DeltaPlotStyle,
) -> DeltaBandPlot {
    let (first, last) = (
        samples.first().map_or(0.0, |s| s.t),
        samples.last().map_or(1.0, |s| s.t),
    );
    let w0 = axis.window_s[0].max(first);
    let w1 = axis.window_s[1].min(last).max(w0);
    let events: Vec<ContactEvent> = if style.contact_marks {
        contact_events(samples, b)
            .into_iter()
            .filter(|e| (w0..=w1).contains(&e.t_s))
            .collect()
    } else {
        Vec::new()
    };
    let x_range = [axis.x(w0), axis.x(w1)];
    let edge = |y: f64| Line {
        points: vec![[x_range[0] as f32, y as f32], [x_range[1] as f32, y as f32]],
        color: GREY,
        width_px: 1.0,
    };
    let line: Vec<[f32; 2]> = dense_delta(samples, [w0, w1], style.min_points, &events)
        .into_iter()
        .map(|[t, delta]| [axis.x(t) as f32, delta as f32])
        .collect();
    let mut legend = vec![(BACKLASH_LABEL.to_string(), GREY)];
    let mut clouds = Vec::new();
    if style.contact_marks {
        for kind in EVENT_KINDS {
            let (color, shape) = event_mark(kind);
            let points: Vec<[f32; 2]> = events
                .iter()
                .filter(|e| e.kind == kind)
                .map(|e| [axis.x(e.t_s) as f32, e.delta_m as f32])
                .collect();
            if !points.is_empty() {
                clouds.push(Cloud {
                    points,
                    color,
                    diameter_px: 6.0,
                    shape,
                });
            }
            legend.push((event_label(kind), color));
        }
    }
    let plot = Plot2d {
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
                points: line,
                color: style.color,
                width_px: 1.3,
            },
        ],
        clouds,
        legend,
        ..Plot2d::new(title, x_label, "mesh deflection δ [m]")
    };
    DeltaBandPlot { plot, events }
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

/// The window [s] of `periods` whole mesh periods (of `mesh_period_s` each, counted from
/// t = 0) within the steady samples that shows the impact class `class` they name: it starts
/// half to one and a half periods before the first back-flank hit (double-sided), the first
/// loss of contact (single-sided), or, without either, δ's closest approach to +b (no
/// impact). The events are located on the analysis samples' interpolant (precise enough to
/// frame them; the panel locates them again on the integration steps).
pub(super) fn impact_window(
    steady: &[Sample],
    b: f64,
    mesh_period_s: f64,
    class: Impact,
    periods: f64,
) -> [f64; 2] {
    let (Some(first), Some(last)) = (steady.first(), steady.last()) else {
        return [0.0, 0.0];
    };
    let tm = mesh_period_s.max(f64::MIN_POSITIVE);
    let length = periods * tm;
    // Whole mesh periods inside the samples (a hair of slack for round-off in t).
    let k_first = (first.t / tm - 1e-6).ceil();
    let k_last = ((last.t - length) / tm + 1e-6).floor().max(k_first);
    let start_allowed = k_first * tm;
    let events = contact_events(steady, b);
    let named = match class {
        Impact::Double => Some(ContactEventKind::BackFlankHit),
        Impact::Single => Some(ContactEventKind::Separation),
        Impact::None => None,
    };
    let first_of = |kind: Option<ContactEventKind>| {
        events
            .iter()
            .find(|e| e.t_s >= start_allowed && kind.is_none_or(|k| e.kind == k))
            .map(|e| e.t_s)
    };
    let closest_approach = || {
        steady
            .iter()
            .min_by(|a, c| a.delta.total_cmp(&c.delta))
            .map_or(first.t, |s| s.t)
    };
    let focus = match named {
        Some(kind) => first_of(Some(kind))
            .or_else(|| first_of(None))
            .unwrap_or_else(closest_approach),
        None => closest_approach(),
    };
    let k = (focus / tm - 0.5).floor().clamp(k_first, k_last);
    [k * tm, (k * tm + length).min(last.t)]
}

pub(super) fn impact(fig: SweptFigure, d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let axis = fig.axis;
    // Four panels, two a row.
    let min_points = d.settings.line_points(0.5);
    let mut panels = Vec::new();
    let mut csv = format!("{},event,t_s,delta_m,b\n", axis.key);
    let mut cases = Vec::new();
    let mut kinds_shown = [false; 2];
    for (i, v) in paper_sweep(axis).impact_cases.into_iter().enumerate() {
        let what = || format!("the case at {}", format_value(axis, v));
        let (p, r) = d.case_with_params(axis, v)?;
        let r = finished(r, what)?;
        let b = r.b;
        let tm = 1.0 / r.f_m();
        let steady = r.steady();
        let window = impact_window(&r.steady, b, tm, steady.impact, IMPACT_WINDOW_MESH_PERIODS);
        let steps = data::integration_steps(p, r, window[0], window[1]).map_err(|e| {
            FigureError::Diverged {
                what: format!("the window re-integrated from {}", what()),
                why: e.to_string(),
            }
        })?;
        // The scale holds the whole steady window, shaded behind the few mesh periods shown.
        let deltas = || r.steady.iter().chain(&steps.samples).map(|s| s.delta);
        let y_range = padded_range(deltas().chain([b, -b]));
        let (lo, hi) = deltas().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), x| {
            (a.min(x), c.max(x))
        });
        let time = TimeAxis {
            origin_s: window[0],
            unit_s: tm,
            window_s: window,
        };
        let (col, row) = (i % 2, i / 2);
        let DeltaBandPlot { mut plot, events } = delta_band_plot(
            format!(
                "({}) {}: {}",
                ["a", "b", "c", "d"][i],
                format_value(axis, v),
                data::impact_title(r)
            ),
            MESH_PERIOD_TIME_LABEL,
            &steps.samples,
            b,
            y_range,
            &time,
            &DeltaPlotStyle {
                color: impact_color(steady.impact),
                min_points,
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
        // The data drawn: the steps the line is interpolated from, then every mark.
        let covered = covering(&steps.samples, window);
        for s in covered {
            csv.push_str(&format!("{v:e},trace,{:e},{:e},{b:e}\n", s.t, s.delta));
        }
        for e in &events {
            csv.push_str(&format!(
                "{v:e},{},{:e},{:e},{b:e}\n",
                e.kind.name(),
                e.t_s,
                e.delta_m
            ));
        }
        for (k, kind) in EVENT_KINDS.into_iter().enumerate() {
            kinds_shown[k] |= events.iter().any(|e| e.kind == kind);
        }
        let count = |kind: ContactEventKind| events.iter().filter(|e| e.kind == kind).count();
        cases.push(serde_json::json!({
            "value": v,
            "impact": steady.impact,
            "impact_paper": steady.impact_paper,
            "t0_s": window[0],
            "window_s": window,
            "mesh_period_s": tm,
            "integration_step_s": r.grid.dt,
            "integration_steps_drawn": covered.len(),
            "separations": count(ContactEventKind::Separation),
            "back_flank_hits": count(ContactEventKind::BackFlankHit),
            "reintegration_max_deviation_m": steps.max_deviation_m,
        }));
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
    // One key for the figure (under its title), of the marks that occur.
    let mut key = vec![(BACKLASH_LABEL.to_string(), GREY)];
    for (k, kind) in EVENT_KINDS.into_iter().enumerate() {
        if kinds_shown[k] {
            key.push((event_label(kind), event_mark(kind).0));
        }
    }
    key.push(("▬ range of δ over the steady window".into(), GREY));
    let what = format!(
        "Tooth impact: δ(t) over {} mesh periods",
        IMPACT_WINDOW_MESH_PERIODS
    );
    let facts = serde_json::json!({
        "cases": cases,
        "window_mesh_periods": IMPACT_WINDOW_MESH_PERIODS,
        "time_axis": "x = (t − t0)/Tm: mesh periods from t0 (t0_s of each case, a whole number of mesh periods)",
        "csv": "per case: event = trace rows are the integration steps the line is drawn from (cubic Hermite dense output of δ between them); event = separation / back-flank-hit rows are the marks, at their located time t_s with delta_m = ±b",
    });
    Ok(fig.finish(&what, key, panels, csv, facts))
}

/// The samples whose steps cover `window` [s]: from the last at or before its start to the
/// first at or after its end.
pub(super) fn covering(samples: &[Sample], window: [f64; 2]) -> &[Sample] {
    if samples.is_empty() {
        return samples;
    }
    let i0 = samples
        .partition_point(|s| s.t <= window[0])
        .saturating_sub(1);
    let i1 = samples
        .partition_point(|s| s.t < window[1])
        .min(samples.len() - 1)
        .max(i0);
    &samples[i0..=i1]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In contact (δ = 1.7b) until t = 41.3 ms, then δ = b/2 + a cos(2π f_m (t − 41.3 ms)):
    /// a = 1.2b (through +b only, every mesh period), except a = 2b (through −b too) in the
    /// one mesh period from six periods later.
    fn two_regimes(b: f64, f_m: f64, dt: f64) -> Vec<Sample> {
        let w = std::f64::consts::TAU * f_m;
        let (onset, deep) = (0.0413, 0.0413 + 6.0 / f_m);
        (0..20_000)
            .map(|k| {
                let t = 0.04 + k as f64 * dt;
                let a = if (deep..deep + 1.0 / f_m).contains(&t) {
                    2.0 * b
                } else {
                    1.2 * b
                };
                if t < onset {
                    Sample::of_delta(t, 1.7 * b, 0.0)
                } else {
                    let phase = w * (t - onset);
                    Sample::of_delta(t, 0.5 * b + a * phase.cos(), -a * w * phase.sin())
                }
            })
            .collect()
    }

    /// The window is whole mesh periods long, starts on a whole mesh period half to one and
    /// a half periods before the first event of the class it shows, and holds that event:
    /// a back-flank hit for double-sided impact, a loss of contact for single-sided.
    #[test]
    fn impact_window_shows_the_named_class() {
        let (b, f_m, dt) = (5e-5, 1000.0, 5e-6);
        let tail = two_regimes(b, f_m, dt);
        let events = contact_events(&tail, b);
        for (class, kind) in [
            (Impact::Double, ContactEventKind::BackFlankHit),
            (Impact::Single, ContactEventKind::Separation),
        ] {
            let first = events
                .iter()
                .find(|e| e.kind == kind)
                .expect("the signal has both kinds")
                .t_s;
            let [t0, t1] = impact_window(&tail, b, 1.0 / f_m, class, 4.0);
            assert!(
                ((t1 - t0) * f_m - 4.0).abs() < 1e-9,
                "{class:?}: spans {}",
                t1 - t0
            );
            assert!((t0 * f_m - (t0 * f_m).round()).abs() < 1e-9, "{t0} s");
            let lead = (first - t0) * f_m;
            assert!(
                (0.5..1.5).contains(&lead),
                "{class:?}: the first {kind:?} at {first} s is {lead} periods in"
            );
        }
        // The back-flank hit is late in the signal: a window framing the first loss of
        // contact would miss it.
        let first_loss = events[0].t_s;
        let first_hit = events
            .iter()
            .find(|e| e.kind == ContactEventKind::BackFlankHit)
            .map(|e| e.t_s)
            .unwrap_or(0.0);
        assert!(first_hit - first_loss > 4.0 / f_m);
    }

    /// Without events the window frames δ's closest approach to +b.
    #[test]
    fn impact_window_without_impact_frames_the_closest_approach() {
        let (b, f_m) = (5e-5, 1000.0);
        let calm: Vec<Sample> = (0..2000)
            .map(|k| {
                let t = k as f64 * 1e-5;
                let dip = (-((t - 0.0123) / 2e-4).powi(2)).exp();
                Sample::of_delta(t, 2.0 * b - 0.5 * b * dip, 0.0)
            })
            .collect();
        let [t0, t1] = impact_window(&calm, b, 1.0 / f_m, Impact::None, 4.0);
        assert!(t0 < 0.0123 && 0.0123 < t1, "{t0}..{t1}");
    }

    /// The line holds every sample in the window, the window's ends, the marks, and at
    /// least `min_points` points, all on the cubic interpolant (exact for a cubic δ).
    #[test]
    fn dense_line_fills_steps_to_the_pixel_columns_on_the_interpolant() {
        let cubic = |t: f64| (1e-5 * (t * t * t - 2.0 * t), 1e-5 * (3.0 * t * t - 2.0));
        let samples: Vec<Sample> = (0..=10)
            .map(|k| {
                let t = k as f64 * 0.3;
                let (d, r) = cubic(t);
                Sample::of_delta(t, d, r)
            })
            .collect();
        let window = [0.45, 2.75];
        let event = ContactEvent {
            kind: ContactEventKind::Separation,
            t_s: 1.234,
            delta_m: cubic(1.234).0,
        };
        let line = dense_delta(&samples, window, 500, &[event]);
        assert!(line.len() >= 500, "{} points", line.len());
        assert_eq!(line[0][0], window[0]);
        assert_eq!(line[line.len() - 1][0], window[1]);
        assert!(line.windows(2).all(|w| w[0][0] < w[1][0]));
        assert!(line.iter().any(|p| p[0] == event.t_s));
        for s in &samples[2..=9] {
            assert!(line.iter().any(|p| p[0] == s.t && p[1] == s.delta));
        }
        for p in &line {
            assert!((p[1] - cubic(p[0]).0).abs() < 1e-18, "{p:?}");
        }
        // No fill where the steps are enough.
        assert!(dense_delta(&samples, window, 2, &[]).len() <= 10);
    }
}
