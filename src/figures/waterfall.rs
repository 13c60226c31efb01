//! Waterfall figures (Figs. 3, 6, 9): the spectra of a sweep as a 3-D surface.

use super::*;
use gearscope_render::scene::{CellGrid, ColourBar};

/// Columns and at most this many rows of the waterfall surface (peaks are kept: each cell
/// takes the largest value it covers). A triangle costs ~1 µs on a software rasteriser, so
/// this bounds the frame time; the CSV keeps every bin of every point.
pub const WATERFALL_COLUMNS: usize = 128;
/// A figure's surface is finer than the window's (it is drawn once).
const FIGURE_COLUMNS: usize = 400;
const FIGURE_MAX_ROWS: usize = 100;
/// Range of the dB scale below the largest peak.
pub const WATERFALL_DB_RANGE: f64 = 60.0;
/// Decades of amplitude shown below the largest peak.
pub const WATERFALL_DECADES: f64 = 4.0;

/// One spectrum (bin spacing `df` [Hz], amplitudes from bin 0) binned into
/// [`WATERFALL_COLUMNS`] columns over 0..`f_max`: each column keeps the largest amplitude it
/// covers, so peaks survive. The mean (bin 0) is left out.
pub fn waterfall_columns(df: f64, amplitude: &[f64], f_max: f64) -> Vec<f64> {
    waterfall_columns_n(df, amplitude, f_max, WATERFALL_COLUMNS)
}

/// [`waterfall_columns`] into `n` columns.
pub fn waterfall_columns_n(df: f64, amplitude: &[f64], f_max: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    let mut col = vec![0.0f64; n];
    for (k, &a) in amplitude.iter().enumerate().skip(1) {
        let f = k as f64 * df;
        if f > f_max {
            break;
        }
        let c = ((f / f_max) * (n - 1) as f64).round() as usize;
        col[c] = col[c].max(a);
    }
    col
}

/// Surface heights 0..1 of binned rows: amplitude over the largest peak, or with `log` the
/// [`WATERFALL_DECADES`] decades below it.
pub fn waterfall_heights(rows: &[Vec<f64>], log: bool) -> Vec<f32> {
    let peak = rows
        .iter()
        .flatten()
        .fold(0.0f64, |m, &a| m.max(a))
        .max(1e-300);
    let floor = peak.log10() - WATERFALL_DECADES;
    rows.iter()
        .flatten()
        .map(|&a| {
            let h = if log {
                (a.max(1e-300).log10() - floor) / WATERFALL_DECADES
            } else {
                a / peak
            };
            h.clamp(0.0, 1.0) as f32
        })
        .collect()
}

pub(super) fn waterfall(fig: SweptFigure, d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let axis = fig.axis;
    let pts: Vec<SweepPoint> = all_finished(axis, d.sweep(axis)?)?.to_vec();
    let ok: Vec<&SweepPoint> = pts.iter().filter(|p| p.diverged.is_none()).collect();
    if ok.is_empty() {
        return Err(FigureError::Invalid("every sweep point diverged".into()));
    }
    // The frequency range the sweep's waterfall.csv keeps (the core's one rule), or the
    // one asked for.
    let f_max = d.settings.f_max_hz.unwrap_or(
        ok.iter().map(|p| p.f_m).fold(0.0, f64::max)
            * if axis.key == OMEGA.key {
                gearscope_core::output::WATERFALL_PLOT_MESH_ORDERS_OMEGA
            } else {
                gearscope_core::output::WATERFALL_PLOT_MESH_ORDERS_OTHER
            },
    );
    let scale = d.settings.amplitude;
    let gear_ratio = d.params.gear.z1 as f64 / d.params.gear.z2 as f64;
    let mut csv = format!("{},frequency_hz,signal,amplitude\n", axis.key);
    let mut panels = Vec::new();
    for (i, (sig, label, unit, reference, reference_name)) in [
        (Signal::Y1, "lateral y1", "m", 1e-6, "1 µm"),
        (Signal::Theta1, "torsional θ1", "rad", 1e-3, "1 mrad"),
    ]
    .into_iter()
    .enumerate()
    {
        let mut rows: Vec<Vec<f64>> = Vec::with_capacity(ok.len());
        for p in &ok {
            match p.spectra.iter().find(|(s, _)| *s == sig) {
                Some((_, sp)) => {
                    let columns = waterfall_columns_n(sp.df, &sp.amplitude, f_max, FIGURE_COLUMNS);
                    // The plotted data: each column's largest bin at the column's frequency
                    // (0.01 Hz, 4 significant digits, as the sweep's waterfall.csv, which
                    // `gearscope sweep` writes with every bin).
                    for (c, &a) in columns.iter().enumerate() {
                        let f = c as f64 * f_max / (FIGURE_COLUMNS - 1) as f64;
                        let mut row = format!("{},", ryu_text(p.value)).into_bytes();
                        gearscope_core::output::push_hundredths(&mut row, f);
                        row.extend_from_slice(format!(",{},", sig.name()).as_bytes());
                        gearscope_core::output::push_sci4(&mut row, a);
                        row.push(b'\n');
                        csv.push_str(&String::from_utf8_lossy(&row));
                    }
                    rows.push(columns);
                }
                None => rows.push(vec![0.0; FIGURE_COLUMNS]),
            }
        }
        let rows = pool_rows(rows, FIGURE_MAX_ROWS);
        let peak = rows
            .iter()
            .flatten()
            .fold(0.0f64, |m, &a| m.max(a))
            .max(1e-300);
        // Height and colour 0..1 from the amplitude on the chosen scale, and the axis range.
        let db = |a: f64| 20.0 * (a.max(1e-300) / reference).log10();
        let (floor, top, y_label) = match scale {
            AmplitudeScale::Linear => (0.0, peak, format!("amplitude [{unit}]")),
            AmplitudeScale::Log => (
                peak.log10() - WATERFALL_DECADES,
                peak.log10(),
                format!("amplitude [{unit}]"),
            ),
            AmplitudeScale::Db => (
                db(peak) - WATERFALL_DB_RANGE,
                db(peak),
                format!("amplitude [dB re {reference_name}]"),
            ),
        };
        let value_of = |a: f64| match scale {
            AmplitudeScale::Linear => a,
            AmplitudeScale::Log => a.max(1e-300).log10(),
            AmplitudeScale::Db => db(a),
        };
        let heights: Vec<f32> = rows
            .iter()
            .flatten()
            .map(|&a| ((value_of(a) - floor) / (top - floor)).clamp(0.0, 1.0) as f32)
            .collect();
        let log = scale == AmplitudeScale::Log;
        let (v0, v1) = (
            ok[0].value.min(ok[ok.len() - 1].value),
            ok[0].value.max(ok[ok.len() - 1].value),
        );
        let z_of = |v: f64| {
            if v1 > v0 {
                ((v - v0) / (v1 - v0)) as f32
            } else {
                0.5
            }
        };
        // Order lines on the floor of the box: the gears' rotation frequencies f_r and
        // f_r2 = f_r z1/z2, the mesh frequency f_m and its harmonics, where they fall
        // inside the frequency range.
        let mut order_lines = Vec::new();
        let orders: [(&str, f64, bool, Rgba); 5] = [
            ("f_r", 1.0, false, [0.1, 0.4, 0.85, 0.95]),
            ("f_r2", gear_ratio, false, [0.0, 0.6, 0.55, 0.95]),
            ("f_m", 1.0, true, [0.85, 0.1, 0.1, 0.95]),
            ("2f_m", 2.0, true, [0.7, 0.1, 0.35, 0.95]),
            ("3f_m", 3.0, true, [0.55, 0.1, 0.5, 0.95]),
        ];
        for (name, k, mesh, colour) in orders {
            let line: Vec<[f32; 3]> = ok
                .iter()
                .map(|p| (k * if mesh { p.f_m } else { p.f_r }, p.value))
                .filter(|(f, _)| *f <= f_max)
                .map(|(f, v)| [(f / f_max) as f32, 0.0, z_of(v)])
                .collect();
            // A line within half a percent of the axis's start says nothing at this scale.
            if line.len() >= 2 && line.iter().any(|p| p[0] > 0.005) {
                order_lines.push((line, name.to_string(), colour));
            }
        }
        let title = format!("({}) {label} amplitude spectrum", ["a", "b"][i]);
        let bar = ColourBar::viridis(y_label.clone(), [floor, top], log);
        let kind = match d.settings.waterfall_view {
            // The box's edges are short: symbols name them (the title says what they are).
            WaterfallView::Paper => PanelKind::Waterfall(Waterfall3d {
                title,
                x_label: "f [Hz]".into(),
                y_label,
                z_label: axis.short_label(),
                x_range: [0.0, f_max],
                y_range: [floor, top],
                y_log: log,
                z_range: [v0, v1],
                heights,
                n_params: rows.len(),
                n_freqs: FIGURE_COLUMNS,
                order_lines,
                // The view direction; the distance and target are fitted to the panel when
                // it is drawn.
                camera: OrbitCamera::default(),
                fit_camera: true,
                colour_bar: Some(bar),
            }),
            WaterfallView::Top => {
                // Every point a row of cells (nothing pooled: nothing is hidden from above).
                let all: Vec<Vec<f64>> = ok
                    .iter()
                    .map(|p| match p.spectra.iter().find(|(s, _)| *s == sig) {
                        Some((_, sp)) => {
                            waterfall_columns_n(sp.df, &sp.amplitude, f_max, FIGURE_COLUMNS)
                        }
                        None => vec![0.0; FIGURE_COLUMNS],
                    })
                    .collect();
                top_view(
                    title,
                    &axis.axis_label(),
                    f_max,
                    &ok,
                    &all,
                    |a| ((value_of(a) - floor) / (top - floor)) as f32,
                    order_lines,
                    bar,
                )
            }
        };
        panels.push(Panel {
            area: [0.5 * i as f32, 0.0, 0.5 * (i + 1) as f32, 1.0],
            kind,
        });
    }
    let facts = serde_json::json!({
        "points": pts.len(),
        "diverged": pts.len() - ok.len(),
        "f_max_hz": f_max,
        "csv": format!("the plotted data: {FIGURE_COLUMNS} columns from 0 to f_max, each the largest bin it covers; every bin: gearscope sweep (waterfall.csv, --full-spectra)"),
    });
    Ok(fig.finish("3-D frequency spectrum", Vec::new(), panels, csv, facts))
}

/// Max-pools consecutive rows so that at most `max_rows` remain.
pub(super) fn pool_rows(rows: Vec<Vec<f64>>, max_rows: usize) -> Vec<Vec<f64>> {
    let n = rows.len();
    if n <= max_rows {
        return rows;
    }
    (0..max_rows)
        .map(|r| {
            let (i0, i1) = (
                r * n / max_rows,
                ((r + 1) * n / max_rows).max(r * n / max_rows + 1),
            );
            let mut out = rows[i0].clone();
            for row in &rows[i0 + 1..i1] {
                for (o, &x) in out.iter_mut().zip(row) {
                    *o = o.max(x);
                }
            }
            out
        })
        .collect()
}

/// A waterfall seen from above: a colour map of frequency (x) against the swept parameter
/// (y), one row of cells a point, with the order lines drawn on it and named in the legend.
#[allow(clippy::too_many_arguments)]
fn top_view(
    title: String,
    parameter_label: &str,
    f_max: f64,
    points: &[&SweepPoint],
    rows: &[Vec<f64>],
    height: impl Fn(f64) -> f32,
    order_lines: Vec<(Vec<[f32; 3]>, String, Rgba)>,
    bar: ColourBar,
) -> PanelKind {
    let n = rows.first().map_or(0, Vec::len).max(2);
    // Column c is centred on c/(n − 1) · f_max.
    let x_edges: Vec<f64> = (0..=n)
        .map(|c| ((c as f64 - 0.5) / (n - 1) as f64 * f_max).clamp(0.0, f_max))
        .collect();
    let values: Vec<f64> = points.iter().map(|p| p.value).collect();
    let mut y_edges = Vec::with_capacity(values.len() + 1);
    for (k, v) in values.iter().enumerate() {
        let prev = if k > 0 {
            values[k - 1]
        } else {
            *v - (values.get(1).unwrap_or(v) - v)
        };
        y_edges.push(0.5 * (prev + v));
    }
    if let Some(&last) = values.last() {
        let prev = if values.len() > 1 {
            values[values.len() - 2]
        } else {
            last - 1.0
        };
        y_edges.push(last + 0.5 * (last - prev));
    }
    let colors = rows
        .iter()
        .flatten()
        .map(|&a| gearscope_render::viridis(height(a)))
        .collect();
    let (v0, v1) = (
        values.iter().copied().fold(f64::INFINITY, f64::min),
        values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let z_to_value = |z: f32| v0 + z as f64 * (v1 - v0);
    let lines = order_lines
        .iter()
        .map(|(pts, _, c)| Line {
            points: pts
                .iter()
                .map(|p| [(p[0] as f64 * f_max) as f32, z_to_value(p[2]) as f32])
                .collect(),
            color: *c,
            width_px: 1.5,
        })
        .collect();
    // Each line named at its end, on the plot (no legend over the data).
    let end_labels = order_lines
        .into_iter()
        .filter_map(|(pts, name, c)| {
            let p = pts.last()?;
            Some(([p[0] as f64 * f_max, z_to_value(p[2])], name, c))
        })
        .collect();
    PanelKind::Plot(Plot2d {
        x_range: [0.0, f_max],
        y_range: [
            y_edges.first().copied().unwrap_or(v0),
            y_edges.last().copied().unwrap_or(v1),
        ],
        lines,
        cells: Some(CellGrid {
            x_edges,
            y_edges,
            colors,
        }),
        colour_bar: Some(bar),
        end_labels,
        ..Plot2d::new(title, "frequency [Hz]", parameter_label)
    })
}

/// The shortest text that reads back as `x` (the key column, as the sweep files write it).
fn ryu_text(x: f64) -> String {
    let mut b = ryu::Buffer::new();
    b.format(x).to_string()
}
