//! Waterfall figures (Figs. 3, 6, 9): the spectra of a sweep, as a colour map of frequency
//! against the swept quantity (the print default: nothing is hidden) or as a 3-D surface
//! (the screen default, and `--view paper`).

use super::*;
use gearscope_render::scene::{typeset, CellGrid, ColourBar};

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
/// An order line is drawn where it comes at least this far (a share of the frequency axis)
/// from either end of the axis somewhere: nearer the ends it says nothing the axis does not.
const ORDER_MARGIN: f64 = 0.02;
/// Height of the leader from the top of a 3-D box's back wall to an order line's name [box
/// heights].
const LEADER: f32 = 0.05;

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

/// How a waterfall is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum View {
    /// The 3-D surface, seen from the front right and above.
    Surface,
    /// From straight above: a colour map.
    Map,
}

/// The view `settings` ask for; without a choice, a printed waterfall is a colour map and a
/// screen one the 3-D surface. In print all three read better from above: the ω sweep
/// (Fig. 3) becomes a Campbell diagram whose orders are straight rays, and in the b and eᵣ
/// sweeps (Figs. 6, 9) the fₘ ridge and the broadband band of the impacting range keep their
/// exact frequencies, while in 3-D the tall spectra in front hide those behind them.
fn chosen_view(settings: &FigureSettings) -> View {
    match settings.waterfall_view {
        WaterfallView::Paper => View::Surface,
        WaterfallView::Top => View::Map,
        WaterfallView::Auto => {
            if settings.print_width_mm.is_some() {
                View::Map
            } else {
                View::Surface
            }
        }
    }
}

/// An order line: its name, its colour, and (frequency [Hz], swept value) at each sweep point
/// where it lies inside 0..f_max, in sweep order; `exit` is where it leaves the plotted range
/// at the largest swept value: (frequency, value) on the top edge, or on the right edge
/// (frequency f_max) where it runs out of the frequency range first.
struct Order {
    name: &'static str,
    colour: Rgba,
    points: Vec<(f64, f64)>,
    exit: (f64, f64),
}

/// The gears' rotation frequencies fᵣ and fᵣ₂ = fᵣ z1/z2, the mesh frequency fₘ and its
/// harmonics, where they come inside the frequency range (and not only at its ends).
fn orders(ok: &[&SweepPoint], f_max: f64, gear_ratio: f64) -> Vec<Order> {
    let list: [(&str, f64, bool, Rgba); 5] = [
        ("fᵣ", 1.0, false, palette::BLUE),
        ("fᵣ₂", gear_ratio, false, palette::GREY),
        ("fₘ", 1.0, true, palette::ORANGE),
        ("2fₘ", 2.0, true, palette::PURPLE),
        ("3fₘ", 3.0, true, palette::GREEN),
    ];
    let mut out = Vec::new();
    for (name, k, mesh, colour) in list {
        let all: Vec<(f64, f64)> = ok
            .iter()
            .map(|p| (k * if mesh { p.f_m } else { p.f_r }, p.value))
            .collect();
        let points: Vec<(f64, f64)> = all.iter().copied().filter(|(f, _)| *f <= f_max).collect();
        let inside = points
            .iter()
            .any(|(f, _)| (ORDER_MARGIN..=1.0 - ORDER_MARGIN).contains(&(f / f_max)));
        if points.len() < 2 || !inside {
            continue;
        }
        // Along the swept quantity, the last point inside the range and the first beyond.
        let mut by_value = all.clone();
        by_value.sort_by(|a, b| a.1.total_cmp(&b.1));
        let exit = match by_value.iter().position(|(f, _)| *f > f_max) {
            Some(j) if j > 0 => {
                let ((fa, va), (fb, vb)) = (by_value[j - 1], by_value[j]);
                let t = if fb > fa {
                    (f_max - fa) / (fb - fa)
                } else {
                    0.0
                };
                (f_max, va + t * (vb - va))
            }
            _ => by_value[by_value.len() - 1],
        };
        out.push(Order {
            name,
            colour,
            points,
            exit,
        });
    }
    out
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
    let view = chosen_view(&d.settings);
    let gear_ratio = d.params.gear.z1 as f64 / d.params.gear.z2 as f64;
    let orders = orders(&ok, f_max, gear_ratio);
    // Both signals side by side; in one column (85 mm) the lateral one alone, as two
    // panels 42 mm wide cannot be read.
    let signals = [
        (Signal::Y1, "lateral y₁", "y₁", "m", 1e-6, "1 µm"),
        (Signal::Theta1, "torsional θ₁", "θ₁", "rad", 1e-3, "1 mrad"),
    ];
    let shown = if d.settings.one_column() {
        &signals[..1]
    } else {
        &signals[..]
    };
    let mut csv = format!("{},frequency_hz,signal,amplitude\n", axis.key);
    let mut panels = Vec::new();
    for (i, &(sig, label, symbol, unit, reference, reference_name)) in shown.iter().enumerate() {
        // Every point a row of columns (the map shows them all; the surface pools them).
        let mut all: Vec<Vec<f64>> = Vec::with_capacity(ok.len());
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
                    all.push(columns);
                }
                None => all.push(vec![0.0; FIGURE_COLUMNS]),
            }
        }
        let peak = all
            .iter()
            .flatten()
            .fold(0.0f64, |m, &a| m.max(a))
            .max(1e-300);
        // Height and colour 0..1 from the amplitude on the chosen scale, and the axis range.
        let db = |a: f64| 20.0 * (a.max(1e-300) / reference).log10();
        let (floor, top, unit_label) = match scale {
            AmplitudeScale::Linear => (0.0, peak, unit.to_string()),
            AmplitudeScale::Log => (
                peak.log10() - WATERFALL_DECADES,
                peak.log10(),
                unit.to_string(),
            ),
            AmplitudeScale::Db => (
                db(peak) - WATERFALL_DB_RANGE,
                db(peak),
                format!("dB re {reference_name}"),
            ),
        };
        let value_of = |a: f64| match scale {
            AmplitudeScale::Linear => a,
            AmplitudeScale::Log => a.max(1e-300).log10(),
            AmplitudeScale::Db => db(a),
        };
        let height = |a: f64| ((value_of(a) - floor) / (top - floor)).clamp(0.0, 1.0) as f32;
        let log = scale == AmplitudeScale::Log;
        // Panel letters only where there is more than one panel.
        let title = if shown.len() > 1 {
            format!("({}) {label}", ["a", "b"][i])
        } else {
            label.to_string()
        };
        let kind = match view {
            View::Surface => {
                let rows = pool_rows(all, FIGURE_MAX_ROWS);
                let heights: Vec<f32> = rows.iter().flatten().map(|&a| height(a)).collect();
                surface_panel(Surface {
                    title,
                    axis_label: typeset(&axis.short_label()),
                    // The box's edge is short: the signal's symbol names it (the title says
                    // which it is).
                    amplitude_label: format!("{symbol} [{unit_label}]"),
                    f_max,
                    amplitude_range: [floor, top],
                    log,
                    points: &ok,
                    heights,
                    n_rows: rows.len(),
                    orders: &orders,
                })
            }
            View::Map => map_panel(
                title,
                &typeset(&axis.axis_label()),
                f_max,
                &ok,
                &all,
                height,
                &orders,
                ColourBar::viridis(format!("amplitude [{unit_label}]"), [floor, top], log),
            ),
        };
        let n = shown.len() as f32;
        panels.push(Panel {
            area: [i as f32 / n, 0.0, (i + 1) as f32 / n, 1.0],
            kind,
        });
    }
    let (what, view_name) = match view {
        View::Surface => ("3-D frequency spectrum", "3-d"),
        View::Map => ("Frequency spectra", "map"),
    };
    let facts = serde_json::json!({
        "points": pts.len(),
        "diverged": pts.len() - ok.len(),
        "f_max_hz": f_max,
        "view": view_name,
        "signals": shown.iter().map(|s| s.0.name()).collect::<Vec<_>>(),
        "orders": orders.iter().map(|o| o.name).collect::<Vec<_>>(),
        "csv": format!("the plotted data: {FIGURE_COLUMNS} columns from 0 to f_max, each the largest bin it covers, for each signal drawn; every bin: gearscope sweep (waterfall.csv, --full-spectra)"),
    });
    Ok(fig.finish(what, Vec::new(), panels, csv, facts))
}

/// What the 3-D surface of one signal is drawn from.
struct Surface<'a> {
    title: String,
    axis_label: String,
    amplitude_label: String,
    f_max: f64,
    /// Of the amplitude on its scale (log10 of it when `log`).
    amplitude_range: [f64; 2],
    log: bool,
    points: &'a [&'a SweepPoint],
    /// 0..1, row-major (`n_rows` rows of [`FIGURE_COLUMNS`]).
    heights: Vec<f32>,
    n_rows: usize,
    orders: &'a [Order],
}

/// The 3-D surface: frequency across, the swept quantity into the depth (its first value at
/// the back), the amplitude up, named on its axis with its unit (the heights' colours repeat
/// it, so no colour bar takes the panel's room). The order lines run on the floor, and each
/// is named above the top of the back wall, at a leader where the line reaches the back:
/// never over the surface.
fn surface_panel(s: Surface<'_>) -> PanelKind {
    let values: Vec<f64> = s.points.iter().map(|p| p.value).collect();
    let v0 = values.iter().copied().fold(f64::INFINITY, f64::min);
    let v1 = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let z_of = |v: f64| {
        if v1 > v0 {
            ((v - v0) / (v1 - v0)) as f32
        } else {
            0.5
        }
    };
    let order_lines = s
        .orders
        .iter()
        .filter_map(|o| {
            // From the front to the back, then (after a break) the leader at the back.
            let mut floor: Vec<[f32; 3]> = o
                .points
                .iter()
                .map(|&(f, v)| [(f / s.f_max) as f32, 0.0, z_of(v)])
                .collect();
            floor.sort_by(|a, b| b[2].total_cmp(&a[2]));
            let back = *floor.last()?;
            let mut line = floor;
            line.push([f32::NAN; 3]);
            line.push([back[0], 1.0, back[2]]);
            line.push([back[0], 1.0 + LEADER, back[2]]);
            Some((line, o.name.to_string(), o.colour))
        })
        .collect();
    PanelKind::Waterfall(Waterfall3d {
        title: s.title,
        x_label: "f [Hz]".into(),
        y_label: s.amplitude_label,
        z_label: s.axis_label,
        x_range: [0.0, s.f_max],
        y_range: s.amplitude_range,
        y_log: s.log,
        z_range: [v0, v1],
        heights: s.heights,
        n_params: s.n_rows,
        n_freqs: FIGURE_COLUMNS,
        order_lines,
        // The view direction; the distance, target and the box's stretch are fitted to the
        // panel when it is drawn.
        camera: OrbitCamera::default(),
        fit_camera: true,
        colour_bar: None,
    })
}

/// Width of the strip a colour map keeps free right of its data for the names of order lines
/// that leave through the right edge [share of f_max]: a name ("━ 2fₘ") is about 16 pt wide,
/// a plot about 145 pt.
const MAP_RIGHT_STRIP: f64 = 0.2;

/// A waterfall seen from above: a colour map of frequency (x) against the swept quantity
/// (y), one row of cells a point. Nothing is drawn over the data: an order line that leaves
/// through the top edge is named above the frame at its frequency there (a marker without a
/// line, in the row the plot keeps for marker names), one that leaves through the right edge
/// by a short tick and its name in a strip right of the data.
#[allow(clippy::too_many_arguments)]
fn map_panel(
    title: String,
    parameter_label: &str,
    f_max: f64,
    points: &[&SweepPoint],
    rows: &[Vec<f64>],
    height: impl Fn(f64) -> f32,
    orders: &[Order],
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
    let first_edge = y_edges.first().copied().unwrap_or(v0);
    let last_edge = y_edges.last().copied().unwrap_or(v1);
    let (y_lo, y_hi) = (first_edge.min(last_edge), first_edge.max(last_edge));
    let leaves_right = |o: &Order| o.exit.0 >= f_max && o.exit.1 < v1;
    let right_strip = if orders.iter().any(leaves_right) {
        MAP_RIGHT_STRIP * f_max
    } else {
        0.0
    };
    let (mut lines, mut end_labels, mut markers) = (Vec::new(), Vec::new(), Vec::new());
    for o in orders {
        let (f, v) = o.exit;
        if leaves_right(o) {
            // A tick a quarter into the strip, the name above it, centred in the strip.
            lines.push(Line {
                points: vec![
                    [f_max as f32, v as f32],
                    [(f_max + 0.25 * right_strip) as f32, v as f32],
                ],
                color: o.colour,
                width_px: 1.0,
            });
            end_labels.push(([f_max + 0.5 * right_strip, v], o.name.to_string(), o.colour));
        } else {
            markers.push(Marker {
                x: f,
                label: o.name.to_string(),
                // No line: the ridge under it stays as it is.
                color: [o.colour[0], o.colour[1], o.colour[2], 0.0],
            });
        }
    }
    PanelKind::Plot(Plot2d {
        x_range: [0.0, f_max + right_strip],
        y_range: [y_lo, y_hi],
        lines,
        markers,
        cells: Some(CellGrid {
            x_edges,
            y_edges,
            colors,
        }),
        colour_bar: Some(bar),
        end_labels,
        ..Plot2d::new(title, "frequency f [Hz]", parameter_label)
    })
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

/// The shortest text that reads back as `x` (the key column, as the sweep files write it).
fn ryu_text(x: f64) -> String {
    let mut b = ryu::Buffer::new();
    b.format(x).to_string()
}
