//! Waterfall figures (Figs. 3, 6, 9): the spectra of a sweep as a 3-D surface.

use super::*;

/// Columns and at most this many rows of the waterfall surface (peaks are kept: each cell
/// takes the largest value it covers). A triangle costs ~1 µs on a software rasteriser, so
/// this bounds the frame time; the CSV keeps every bin of every point.
pub const WATERFALL_COLUMNS: usize = 128;
pub(super) const WATERFALL_MAX_ROWS: usize = 40;
/// Decades of amplitude shown below the largest peak.
pub const WATERFALL_DECADES: f64 = 4.0;

/// One spectrum (bin spacing `df` [Hz], amplitudes from bin 0) binned into
/// [`WATERFALL_COLUMNS`] columns over 0..`f_max`: each column keeps the largest amplitude it
/// covers, so peaks survive. The mean (bin 0) is left out.
pub fn waterfall_columns(df: f64, amplitude: &[f64], f_max: f64) -> Vec<f64> {
    let mut col = vec![0.0f64; WATERFALL_COLUMNS];
    for (k, &a) in amplitude.iter().enumerate().skip(1) {
        let f = k as f64 * df;
        if f > f_max {
            break;
        }
        let c = ((f / f_max) * (WATERFALL_COLUMNS - 1) as f64).round() as usize;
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

pub(super) fn waterfall(
    kind: FigureKind,
    axis: SweepAxis,
    d: &mut FigureData<'_>,
) -> Result<Figure, FigureError> {
    let suffix = axis_suffix(axis, d);
    let note = settings_note(d);
    let pts: Vec<SweepPoint> = d.sweep(axis)?.to_vec();
    let ok: Vec<&SweepPoint> = pts.iter().filter(|p| p.diverged.is_none()).collect();
    if ok.is_empty() {
        return Err(FigureError::Invalid("every sweep point diverged".into()));
    }
    // The frequency range the sweep's waterfall.csv keeps (the core's one rule).
    let f_max = ok.iter().map(|p| p.f_m).fold(0.0, f64::max)
        * if axis == SweepAxis::Omega {
            gearscope_core::output::WATERFALL_PLOT_MESH_ORDERS_OMEGA
        } else {
            gearscope_core::output::WATERFALL_PLOT_MESH_ORDERS_OTHER
        };
    let mut csv = format!("{},frequency_hz,signal,amplitude\n", axis.key());
    let mut panels = Vec::new();
    for (i, (sig, label, unit)) in [
        (Signal::Y1, "lateral y1", "m"),
        (Signal::Theta1, "torsional θ1", "rad"),
    ]
    .into_iter()
    .enumerate()
    {
        let mut rows: Vec<Vec<f64>> = Vec::with_capacity(ok.len());
        for p in &ok {
            match p.spectra.iter().find(|(s, _)| *s == sig) {
                Some((_, sp)) => {
                    for (k, &a) in sp.amplitude.iter().enumerate().skip(1) {
                        let f = sp.frequency(k);
                        if f > f_max {
                            break;
                        }
                        csv.push_str(&format!("{:e},{:e},{},{:e}\n", p.value, f, sig.name(), a));
                    }
                    rows.push(waterfall_columns(sp.df, &sp.amplitude, f_max));
                }
                None => rows.push(vec![0.0; WATERFALL_COLUMNS]),
            }
        }
        let rows = pool_rows(rows, WATERFALL_MAX_ROWS);
        let peak = rows
            .iter()
            .flatten()
            .fold(0.0f64, |m, &a| m.max(a))
            .max(1e-300);
        let log = d.settings.log_amplitude;
        let (top, floor) = if log {
            (peak.log10(), peak.log10() - WATERFALL_DECADES)
        } else {
            (peak, 0.0)
        };
        let heights = waterfall_heights(&rows, log);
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
        // Mesh-order lines f = n f_m(parameter) on the floor of the box.
        let mut order_lines = Vec::new();
        for n in 1..=2 {
            let line: Vec<[f32; 3]> = ok
                .iter()
                .filter(|p| n as f64 * p.f_m <= f_max)
                .map(|p| [(n as f64 * p.f_m / f_max) as f32, 0.0, z_of(p.value)])
                .collect();
            if line.len() >= 2 {
                let label = if n == 1 {
                    "f_m".to_string()
                } else {
                    format!("{n}f_m")
                };
                order_lines.push((line, label, [0.85, 0.1, 0.1, 0.9]));
            }
        }
        let fr_line: Vec<[f32; 3]> = ok
            .iter()
            .map(|p| [(p.f_r / f_max) as f32, 0.0, z_of(p.value)])
            .collect();
        order_lines.push((fr_line, "f_r".into(), [0.1, 0.4, 0.85, 0.9]));
        panels.push(Panel {
            area: [0.5 * i as f32, 0.0, 0.5 * (i + 1) as f32, 1.0],
            kind: PanelKind::Waterfall(Waterfall3d {
                title: format!("({}) {label} amplitude spectrum", ["a", "b"][i]),
                x_label: "frequency [Hz]".into(),
                y_label: format!("amplitude [{unit}]"),
                z_label: axis.label().into(),
                x_range: [0.0, f_max],
                y_range: [floor, top],
                y_log: log,
                z_range: [v0, v1],
                heights,
                n_params: rows.len(),
                n_freqs: WATERFALL_COLUMNS,
                order_lines,
                // The default view direction; the distance and target are fitted to the
                // panel when it is drawn.
                camera: OrbitCamera::default(),
                fit_camera: true,
            }),
        });
    }
    Ok(Figure {
        kind,
        scene: Scene {
            title: format!(
                "3-D frequency spectrum against {}{suffix} (paper Fig. {})",
                axis.symbol(),
                fig_no(kind)
            ),
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({ "points": pts.len(), "diverged": pts.len() - ok.len(), "f_max_hz": f_max }),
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
