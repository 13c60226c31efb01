//! Regime-map figures from a finished map's cells: impact type, motion type, λ1 and RMS δ per
//! cell, drawn as filled cells over the two parameters (the same scene renderer as every
//! other figure).

use super::palette::{self, DIVERGED};
use super::{impact_color, impact_swatches};
use gearscope_core::analysis::MotionClass;
use gearscope_core::map::{MapCell, MapSpec};
use gearscope_core::params::{Quantity, OMEGA};
use gearscope_render::scene::{CellGrid, MarkerShape, Panel, PanelKind, Plot2d, Scene};
use gearscope_render::Rgba;

const EMPTY: Rgba = [0.0, 0.0, 0.0, 0.0];

/// A map key's entry: a swatch (■, in the cells' colour) and the name in ink.
fn swatch(name: &str, color: Rgba) -> (String, Rgba) {
    (format!("{} {name}", MarkerShape::Square.glyph()), color)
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

/// A parameter's axis title from the registry, by name, symbol and unit as every other
/// figure names it ("rotational speed ω [rad/s]", "half backlash b [m]"); on a log axis the
/// plotted number "log₁₀(b / m)" (no unit in brackets: its ticks are exponents, not lengths).
/// A key the registry does not know is named by itself.
pub fn axis_title(key: &str, log: bool, reduced: bool) -> String {
    let Some(q) = gearscope_core::params::quantity_of_run(key, reduced) else {
        return if log {
            format!("log₁₀ {key}")
        } else {
            key.to_string()
        };
    };
    if !log {
        return q.axis_label();
    }
    let symbol = if q.symbol.is_empty() {
        q.name
    } else {
        q.symbol
    };
    if q.unit.is_empty() {
        format!("log₁₀ {symbol}")
    } else {
        format!("log₁₀({symbol} / {})", q.unit)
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

/// The colour of a motion class (see [`palette::PERIOD`]): period-1 … period-4 each their
/// own, period-5 and longer one, then quasi-periodic, chaotic, undetermined.
pub fn motion_class_color(m: MotionClass) -> Rgba {
    match m {
        MotionClass::Periodic(n) => {
            let i = (n.max(1) as usize - 1).min(palette::PERIOD.len() - 1);
            palette::PERIOD[i]
        }
        MotionClass::QuasiPeriodic => palette::QUASI_PERIODIC,
        MotionClass::Chaotic => palette::CHAOTIC,
        MotionClass::Undetermined => palette::UNDETERMINED,
    }
}

/// The colour of a motion class in the λ1 strip under a bifurcation diagram, which lumps the
/// periods together: periodic motion of any period in period-1's colour, the rest as in the
/// maps. None of them is an impact class's colour (the diagrams above the strip are coloured
/// by impact class), and each reads on white as a mark (3:1).
pub fn strip_motion_color(m: MotionClass) -> Rgba {
    match m {
        MotionClass::Periodic(_) => motion_class_color(MotionClass::Periodic(1)),
        m => motion_class_color(m),
    }
}

/// The colour of a motion type by its name (`period-N`, `quasi-periodic`, `chaotic`,
/// `undetermined`; see [`motion_class_color`]); an empty cell for any other name.
pub fn motion_color(m: &str) -> Rgba {
    MotionClass::from_name(m).map_or(EMPTY, motion_class_color)
}

/// The name a motion class has in a map's key: its own, but "period ≥ 5" for the longer
/// periods, which share a colour (so that no colour of the key names two things).
fn motion_key_name(m: MotionClass) -> String {
    match m {
        MotionClass::Periodic(n) if n as usize >= palette::PERIOD.len() => {
            format!("period ≥ {}", palette::PERIOD.len())
        }
        m => m.name(),
    }
}

/// The four map figures of a finished map: (file stem, scene).
pub fn map_scenes(spec: &MapSpec, cells: &[MapCell]) -> Vec<(&'static str, Scene)> {
    let diverged: Vec<bool> = cells.iter().map(|c| c.diverged()).collect();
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
                x_range: [xe[0], xe[xe.len() - 1]],
                y_range: [ye[0], ye[ye.len() - 1]],
                cells: Some(CellGrid {
                    x_edges: xe.clone(),
                    y_edges: ye.clone(),
                    colors,
                }),
                legend,
                // No title: the figure's names the map.
                ..Plot2d::new(
                    "",
                    axis_title(&spec.x.key, spec.x.log, spec.run.model.is_reduced()),
                    axis_title(&spec.y.key, spec.y.log, spec.run.model.is_reduced()),
                )
            }),
        }],
    }
    };
    let with_diverged = |mut legend: Vec<(String, Rgba)>| {
        if diverged.iter().any(|d| *d) {
            legend.push(swatch("diverged", DIVERGED));
        }
        legend
    };
    let mut out = Vec::new();
    // Impact type.
    let impact: Vec<Rgba> = cells
        .iter()
        .map(|c| {
            c.result
                .as_ref()
                .map_or(DIVERGED, |r| impact_color(r.impact))
        })
        .collect();
    out.push((
        "map-impact",
        panel(
            "Impact type".into(),
            impact,
            with_diverged(impact_swatches()),
        ),
    ));
    // Motion type.
    let motions: Vec<Option<MotionClass>> = cells
        .iter()
        .zip(&diverged)
        .map(|(c, d)| c.result.as_ref().filter(|_| !*d).map(|r| r.motion))
        .collect();
    let motion: Vec<Rgba> = motions
        .iter()
        .zip(&diverged)
        .map(|(m, d)| match (*d, m) {
            (true, _) => DIVERGED,
            (_, Some(m)) => motion_class_color(*m),
            _ => EMPTY,
        })
        .collect();
    // The key: one swatch per colour shown, in the palette's order (periods first).
    let order = |m: &MotionClass| match m {
        MotionClass::Periodic(n) => (0, (*n).min(palette::PERIOD.len() as u32)),
        MotionClass::QuasiPeriodic => (1, 0),
        MotionClass::Chaotic => (2, 0),
        MotionClass::Undetermined => (3, 0),
    };
    let mut kinds: Vec<MotionClass> = motions.iter().flatten().copied().collect();
    kinds.sort_by_key(order);
    kinds.dedup_by_key(|m| order(&*m));
    let legend = kinds
        .iter()
        .map(|m| swatch(&motion_key_name(*m), motion_class_color(*m)))
        .collect();
    out.push((
        "map-motion",
        panel("Motion type".into(), motion, with_diverged(legend)),
    ));
    // Continuous quantities with a stepped colour bar in the legend.
    let lle: Vec<Option<f64>> = cells
        .iter()
        .map(|c| c.result.as_ref().and_then(|r| r.lle_per_s))
        .collect();
    if lle.iter().any(|v| v.is_some()) {
        // Signed, symmetric about 0 on a signed log scale: asinh(λ / 100 s⁻¹).
        let s: Vec<Option<f64>> = lle.iter().map(|v| v.map(|l| (l / 100.0).asinh())).collect();
        let m = s.iter().flatten().fold(1e-9f64, |a, b| a.max(b.abs()));
        let colors = lle_colors(&s, &diverged, m);
        let legend = (0..5)
            .map(|k| {
                let u = -m + 2.0 * m * k as f64 / 4.0;
                swatch(
                    &format!("λ1 = {:.3e} 1/s", 100.0 * u.sinh()),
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
    let rms: Vec<Option<f64>> = cells.iter().map(|c| c.rms_delta_m()).collect();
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
            swatch(
                &format!("RMS δ = {:.3} µm", v * 1e6),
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
/// 16 × 8 cells; paper: 30 × 18; `--map-cells`), the cells run as `gearscope map` runs them.
pub fn preset(
    kind: super::FigureKind,
    axis: &'static Quantity,
    d: &mut super::FigureData<'_>,
) -> Result<super::Figure, super::FigureError> {
    use gearscope_core::map::{Continuation, MapAxis};
    use gearscope_core::sweep::SweepSpec;
    let [nx, ny] = d.settings.map_cells();
    let (y_from, y_to) = super::data::paper_sweep(axis).range;
    let (x_from, x_to) = super::data::paper_sweep(&OMEGA).range;
    let mut run = SweepSpec::new(OMEGA.key, 1.0, 1.0, 1);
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
            key: OMEGA.key.into(),
            from: x_from,
            to: x_to,
            n: nx,
            log: false,
        },
        y: MapAxis {
            key: axis.key.into(),
            from: y_from,
            to: y_to,
            n: ny,
            log: false,
        },
        continuation: Continuation::None,
        run,
    };
    let cells =
        gearscope_core::map::run_map(d.params, &spec, None, &|| {}).map_err(|e| match e {
            // Kept whole, so the command can name its own flags in the advice.
            gearscope_core::map::MapError::Sweep(e) => super::FigureError::Sweep(e),
            e => super::FigureError::Invalid(e.to_string()),
        })?;
    // Drawn from finished runs only (`gearscope map` marks diverged cells instead).
    let diverged: Vec<&MapCell> = cells.iter().filter(|c| c.diverged()).collect();
    if let Some(c) = diverged.first() {
        return Err(super::FigureError::Diverged {
            what: format!(
                "the map cell at {} = {}, {} = {} ({} of {} cells)",
                OMEGA.symbol,
                c.x,
                axis.symbol,
                c.y,
                diverged.len(),
                cells.len()
            ),
            why: "diverged (gearscope map writes each cell's outcome)".into(),
        });
    }
    let mut scenes = map_scenes(&spec, &cells);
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
    let (counts, diverged) = gearscope_core::map::impact_counts(&cells);
    let csv = gearscope_core::output::map_table::table(&spec, &cells);
    Ok(super::Figure {
        kind,
        scene: Scene {
            legend: Vec::new(),
            title: format!("Regime map over {} and {}", OMEGA.symbol, axis.symbol),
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
