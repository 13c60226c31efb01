//! Regime-map figures from a finished `map.csv`: impact type, motion type, λ1 and RMS δ per
//! cell, drawn as filled cells over the two parameters (the same scene renderer as every
//! other figure).

use super::impact_color;
use gearscope_core::analysis::Impact;
use gearscope_core::map::MapSpec;
use gearscope_render::scene::{CellGrid, Panel, PanelKind, Plot2d, Scene};
use gearscope_render::Rgba;

const EMPTY: Rgba = [0.0, 0.0, 0.0, 0.0];
const DIVERGED: Rgba = [0.15, 0.15, 0.15, 1.0];

/// The columns of `map.csv` by name, one string per cell in cell order.
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn parse(csv: &str) -> Table {
        let mut lines = csv.lines();
        let names = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        Table { names, rows }
    }
    fn col(&self, name: &str) -> Vec<&str> {
        let i = self.names.iter().position(|n| n == name);
        self.rows
            .iter()
            .map(|r| i.and_then(|i| r.get(i)).map_or("", |s| s.as_str()))
            .collect()
    }
}

/// Cell edges of an axis: midpoints between values (geometric on a log axis), the ends half a
/// step out. Returns the edges in plot coordinates (log10 of the value on a log axis).
fn edges(values: &[f64], log: bool) -> Vec<f64> {
    let v: Vec<f64> = values
        .iter()
        .map(|&x| if log { x.log10() } else { x })
        .collect();
    if v.len() == 1 {
        let h = if v[0] == 0.0 { 0.5 } else { v[0].abs() * 0.05 };
        return vec![v[0] - h, v[0] + h];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    let n = v.len();
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// A parameter's axis title with its unit.
fn axis_title(key: &str, log: bool) -> String {
    // Units are the last bracket of the key's documentation, e.g. "half backlash b [m]".
    let unit = if key == "omega" {
        "rad/s".to_string()
    } else {
        gearscope_core::params::field_spec(key)
            .and_then(|f| {
                let (a, b) = (f.doc.rfind('[')?, f.doc.rfind(']')?);
                (a < b).then(|| f.doc[a + 1..b].to_string())
            })
            .unwrap_or_default()
    };
    let name = if key == "omega" { "ω" } else { key };
    let base = if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{unit}]")
    };
    if log {
        format!("log10 {base}")
    } else {
        base
    }
}

/// A colour on a blue–white–red scale for t in 0..1.
fn diverging(t: f64) -> Rgba {
    let t = t.clamp(0.0, 1.0) as f32;
    if t < 0.5 {
        let u = t / 0.5;
        [0.13 + 0.87 * u, 0.32 + 0.68 * u, 0.75 + 0.25 * u, 1.0]
    } else {
        let u = (t - 0.5) / 0.5;
        [1.0 - 0.25 * u, 1.0 - 0.75 * u, 1.0 - 0.8 * u, 1.0]
    }
}

/// A sequential colour (viridis-like, dark to light) for t in 0..1.
fn sequential(t: f64) -> Rgba {
    const STOPS: [[f32; 3]; 5] = [
        [0.27, 0.00, 0.33],
        [0.23, 0.32, 0.55],
        [0.13, 0.57, 0.55],
        [0.37, 0.79, 0.38],
        [0.99, 0.91, 0.14],
    ];
    let x = (t.clamp(0.0, 1.0) * 4.0) as f32;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f32;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [
        a[0] + (b[0] - a[0]) * f,
        a[1] + (b[1] - a[1]) * f,
        a[2] + (b[2] - a[2]) * f,
        1.0,
    ]
}

/// The colour of a motion type (`period-N`, `quasi-periodic`, `chaotic`, `undetermined`).
pub fn motion_color(m: &str) -> Rgba {
    match m {
        "chaotic" => [0.84, 0.15, 0.16, 1.0],
        "quasi-periodic" => [0.58, 0.40, 0.74, 1.0],
        "undetermined" => [0.75, 0.75, 0.75, 1.0],
        m if m.starts_with("period-") => {
            let n: f64 = m["period-".len()..].parse().unwrap_or(1.0);
            // Period 1 light blue, longer periods darker.
            let t = ((n.log2()) / 4.0).clamp(0.0, 1.0) as f32;
            [0.55 - 0.45 * t, 0.75 - 0.45 * t, 0.95 - 0.35 * t, 1.0]
        }
        _ => EMPTY,
    }
}

/// The four map figures of a finished map: (file stem, scene).
pub fn map_scenes(spec: &MapSpec, csv: &str) -> Vec<(&'static str, Scene)> {
    let t = Table::parse(csv);
    let diverged: Vec<bool> = t.col("diverged").iter().map(|d| *d == "true").collect();
    let (xe, ye) = (
        edges(&spec.x.values(), spec.x.log),
        edges(&spec.y.values(), spec.y.log),
    );
    let panel = |title: String, colors: Vec<Rgba>, legend: Vec<(String, Rgba)>| {
        Scene {
            legend: Vec::new(),
        title: format!("Regime map: {title}"),
        note: format!(
            "{} × {} cells; each cell a full case from {} (run max({} s, {} Tc), last {:.0} % analysed)",
            spec.x.n,
            spec.y.n,
            match spec.continuation {
                gearscope_core::map::Continuation::None => "rest",
                gearscope_core::map::Continuation::Up => "its neighbour at lower x",
                gearscope_core::map::Continuation::Down => "its neighbour at higher x",
            },
            spec.run.t_min,
            spec.run.periods,
            100.0 * (1.0 - spec.run.transient_fraction)
        ),
        panels: vec![Panel {
            area: [0.0, 0.0, 1.0, 1.0],
            kind: PanelKind::Plot(Plot2d {
                title: String::new(),
                x_label: axis_title(&spec.x.key, spec.x.log),
                y_label: axis_title(&spec.y.key, spec.y.log),
                x_range: [xe[0], xe[xe.len() - 1]],
                y_range: [ye[0], ye[ye.len() - 1]],
                y_log: false,
                bands: vec![],
                lines: vec![],
                clouds: vec![],
                markers: vec![],
                cells: Some(CellGrid {
                    x_edges: xe.clone(),
                    y_edges: ye.clone(),
                    colors,
                }),
                legend,
                colour_bar: None,
                end_labels: Vec::new(),
            }),
        }],
    }
    };
    let with_diverged = |mut legend: Vec<(String, Rgba)>| {
        if diverged.iter().any(|d| *d) {
            legend.push(("diverged".into(), DIVERGED));
        }
        legend
    };
    let mut out = Vec::new();
    // Impact type.
    let impact: Vec<Rgba> = t
        .col("impact")
        .iter()
        .zip(&diverged)
        .map(|(s, d)| match (*d, *s) {
            (true, _) => DIVERGED,
            (_, "none") => impact_color(Impact::None),
            (_, "single") => impact_color(Impact::Single),
            (_, "double") => impact_color(Impact::Double),
            _ => EMPTY,
        })
        .collect();
    out.push((
        "map-impact",
        panel(
            "Impact type".into(),
            impact,
            with_diverged(super::impact_legend()),
        ),
    ));
    // Motion type.
    let motions = t.col("motion");
    let motion: Vec<Rgba> = motions
        .iter()
        .zip(&diverged)
        .map(|(m, d)| if *d { DIVERGED } else { motion_color(m) })
        .collect();
    let mut kinds: Vec<&str> = motions
        .iter()
        .zip(&diverged)
        .filter(|(m, d)| !**d && !m.is_empty())
        .map(|(m, _)| *m)
        .collect();
    kinds.sort_by_key(|m| {
        (
            !m.starts_with("period-"),
            m.trim_start_matches("period-").parse::<u32>().unwrap_or(0),
            m.to_string(),
        )
    });
    kinds.dedup();
    let legend = kinds
        .iter()
        .map(|m| (m.to_string(), motion_color(m)))
        .collect();
    out.push((
        "map-motion",
        panel("Motion type".into(), motion, with_diverged(legend)),
    ));
    // Continuous quantities with a stepped colour bar in the legend.
    let numeric = |name: &str| -> Vec<Option<f64>> {
        t.col(name)
            .iter()
            .zip(&diverged)
            .map(|(s, d)| if *d { None } else { s.parse::<f64>().ok() })
            .collect()
    };
    let lle = numeric("lle");
    if lle.iter().any(|v| v.is_some()) {
        // Signed, symmetric about 0 on a signed log scale: asinh(λ / 100 s⁻¹).
        let s: Vec<Option<f64>> = lle.iter().map(|v| v.map(|l| (l / 100.0).asinh())).collect();
        let m = s.iter().flatten().fold(1e-9f64, |a, b| a.max(b.abs()));
        let colors = lle_colors(&s, &diverged, m);
        let legend = (0..5)
            .map(|k| {
                let u = -m + 2.0 * m * k as f64 / 4.0;
                (
                    format!("λ1 = {:.3e} 1/s", 100.0 * u.sinh()),
                    diverging(0.5 + 0.5 * u / m),
                )
            })
            .collect();
        out.push((
            "map-lle",
            panel(
                "Largest Lyapunov exponent λ1 (blue: periodic, red: chaotic)".into(),
                colors,
                with_diverged(legend),
            ),
        ));
    }
    let rms = numeric("rms_delta");
    let (lo, hi) = rms
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let colors: Vec<Rgba> = rms
        .iter()
        .zip(&diverged)
        .map(|(v, d)| match (*d, v) {
            (true, _) => DIVERGED,
            (_, Some(v)) => sequential((v - lo) / span),
            _ => EMPTY,
        })
        .collect();
    let legend = (0..5)
        .filter(|_| lo.is_finite())
        .map(|k| {
            let v = lo + span * k as f64 / 4.0;
            (
                format!("RMS δ = {:.3} µm", v * 1e6),
                sequential(k as f64 / 4.0),
            )
        })
        .collect();
    out.push((
        "map-rms",
        panel(
            "RMS of the dynamic transmission error δ about its mean".into(),
            colors,
            with_diverged(legend),
        ),
    ));
    out
}

fn lle_colors(s: &[Option<f64>], diverged: &[bool], m: f64) -> Vec<Rgba> {
    s.iter()
        .zip(diverged)
        .map(|(v, d)| match (*d, v) {
            (true, _) => DIVERGED,
            (_, Some(v)) => diverging(0.5 + 0.5 * v / m),
            _ => EMPTY,
        })
        .collect()
}

/// `figure map-omega-b` / `map-omega-er`: impact type and motion type over ω × `axis` (draft:
/// 16 × 8 cells; paper: 64 × 48), the cells run as `gearscope map` runs them.
pub fn preset(
    kind: super::FigureKind,
    axis: super::data::SweepAxis,
    d: &mut super::FigureData<'_>,
) -> Result<super::Figure, super::FigureError> {
    use gearscope_core::map::{Continuation, MapAxis};
    use gearscope_core::sweep::{SweepSpec, OMEGA};
    let (nx, ny) = match d.settings.quality {
        super::data::Quality::Draft => (16, 8),
        super::data::Quality::Paper => (64, 48),
    };
    let (y_from, y_to) = axis.range();
    let mut run = SweepSpec::new(OMEGA, 1.0, 1.0, 1);
    run.integrator.method = d.settings.method;
    run.integrator.dt = d.settings.dt;
    if d.settings.method == gearscope_core::solver::Method::Newmark
        && d.params.options.mesh_damping_in_backlash
    {
        run.lyapunov = Some(gearscope_core::lyapunov::LyapunovSettings {
            exponents: 2,
            ..Default::default()
        });
    }
    let spec = MapSpec {
        x: MapAxis {
            key: OMEGA.into(),
            from: 200.0,
            to: 6000.0,
            n: nx,
            log: false,
        },
        y: MapAxis {
            key: axis.key().into(),
            from: y_from,
            to: y_to,
            n: ny,
            log: false,
        },
        continuation: Continuation::None,
        run,
    };
    let csv = gearscope_core::map::run_map(d.params, &spec, None, &|| {})
        .map_err(|e| super::FigureError::Invalid(e.to_string()))?;
    let mut scenes = map_scenes(&spec, &csv);
    let take = |scenes: &mut Vec<(&str, Scene)>, name: &str| {
        scenes
            .iter()
            .position(|(n, _)| *n == name)
            .map(|i| scenes.remove(i).1)
    };
    let note = scenes
        .first()
        .map(|(_, s)| s.note.clone())
        .unwrap_or_default();
    let (Some(impact), Some(motion)) = (
        take(&mut scenes, "map-impact"),
        take(&mut scenes, "map-motion"),
    ) else {
        return Err(super::FigureError::Invalid("map scenes missing".into()));
    };
    let mut panels = Vec::new();
    for (i, (scene, title)) in [(impact, "impact type"), (motion, "motion type")]
        .into_iter()
        .enumerate()
    {
        for mut p in scene.panels {
            p.area = [0.5 * i as f32, 0.0, 0.5 * (i + 1) as f32, 1.0];
            if let PanelKind::Plot(plot) = &mut p.kind {
                plot.title = title.into();
            }
            panels.push(p);
        }
    }
    let (counts, diverged) = gearscope_core::map::impact_counts(&spec, &csv);
    Ok(super::Figure {
        kind,
        scene: Scene {
            legend: Vec::new(),
            title: format!("Regime map over ω and {}", axis.symbol()),
            note: note.clone(),
            panels,
        },
        csv,
        facts: serde_json::json!({
            "map": spec,
            "impact_counts": { "none": counts[0], "single": counts[1], "double": counts[2] },
            "diverged": diverged,
        }),
    })
}
