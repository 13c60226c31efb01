//! `gearscope basins`: basins of attraction over a grid of two state coordinates
//! ([`gearscope_core::periodic::basins`]), written as one set: `basins.csv` (a row a cell:
//! its indices, its two coordinates, its attractor's id or -1 unresolved / -2 diverged, the
//! periods it ran), `basins.json` (the spec, every attractor with its fraction, standard error,
//! period, contact class and the orbit shot through it, the unresolved and diverged shares,
//! timings) and the figure `basins.png` (and `.svg`, `.pdf` with `--format`): the grid
//! coloured by attractor, each attractor's section points marked, a key with the fractions.

use crate::cli::{exact_f64, omega_value, OutputArgs, ParamArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use gearscope::figures::{palette, ImageFormat};
use gearscope_core::files::OutputSet;
use gearscope_core::model::ModelKind;
use gearscope_core::output::num;
use gearscope_core::periodic::basins::{
    self, Attractor, BasinAxis, BasinSpec, Basins, CellRun, DIVERGED_LABEL, UNRESOLVED_LABEL,
};
use gearscope_core::sim::CaseLimits;
use gearscope_core::solver::State;
use gearscope_render::scene::{CellGrid, Cloud, MarkerShape, Panel, PanelKind, Plot2d, Scene};
use gearscope_render::Rgba;
use serde_json::{json, Value};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Args)]
pub(crate) struct BasinsArgs {
    #[command(flatten)]
    pub(crate) params: ParamArgs,
    /// The model (default: the one the set is for: 4dof, or sdof/duffing for a reduced set).
    #[arg(long, value_enum)]
    pub(crate) model: Option<ModelKind>,
    /// Driving-gear speed ω [rad/s] (Ω for sdof and duffing); default 1000 (1).
    #[arg(value_parser = omega_value, long)]
    pub(crate) omega: Option<f64>,
    /// x axis: a state coordinate as the trajectory CSV names it (y1, theta1, y2, theta2, dy1,
    /// dtheta1, dy2, dtheta2; the 2-DOF model theta1, theta2 and their rates; x or dx for sdof
    /// and duffing, x being the mesh deflection).
    #[arg(long)]
    pub(crate) x: String,
    #[arg(value_parser = exact_f64, long, allow_negative_numbers = true)]
    pub(crate) x_from: f64,
    #[arg(value_parser = exact_f64, long, allow_negative_numbers = true)]
    pub(crate) x_to: f64,
    #[arg(long, default_value_t = 64)]
    pub(crate) nx: usize,
    /// y axis: another state coordinate.
    #[arg(long)]
    pub(crate) y: String,
    #[arg(value_parser = exact_f64, long, allow_negative_numbers = true)]
    pub(crate) y_from: f64,
    #[arg(value_parser = exact_f64, long, allow_negative_numbers = true)]
    pub(crate) y_to: f64,
    #[arg(long, default_value_t = 64)]
    pub(crate) ny: usize,
    /// The coordinates the grid does not set: `equilibrium` (the static equilibrium of the
    /// gear models, rest for the oscillators) or an orbit.json whose `state0` is taken.
    #[arg(long, default_value = "equilibrium")]
    pub(crate) base: String,
    /// The section's phase: the cells start, and are sampled once a forcing period Tc, at this
    /// fraction of Tc (rounded to whole steps).
    #[arg(value_parser = exact_f64, long, default_value_t = 0.0)]
    pub(crate) phase: f64,
    /// Forcing periods a cell may run before it counts as unresolved.
    #[arg(long, default_value_t = BasinSpec::DEFAULT_MAX_PERIODS)]
    pub(crate) max_periods: usize,
    /// The longest cycle looked for, in forcing periods (1 to 8).
    #[arg(long, default_value_t = basins::MAX_PERIOD)]
    pub(crate) max_period: usize,
    /// A cell has recurred when each of its last 2p section points lies within this of the
    /// one p periods before (scaled: lengths over the model's length scale).
    #[arg(value_parser = exact_f64, long, default_value_t = BasinSpec::DEFAULT_RECURRENCE_TOL)]
    pub(crate) tol: f64,
    /// Two cells share an attractor when their cycles match within this (scaled).
    #[arg(value_parser = exact_f64, long, default_value_t = BasinSpec::DEFAULT_CLUSTER_TOL)]
    pub(crate) cluster_tol: f64,
    /// Largest step [s] (default: the model's, as `simulate`; whole steps a period).
    #[arg(value_parser = exact_f64, long)]
    pub(crate) dt: Option<f64>,
    /// Most integration steps of one cell.
    #[arg(value_parser = exact_f64, long, default_value_t = CaseLimits::DEFAULT_MAX_STEPS)]
    pub(crate) max_steps: f64,
    /// Figure formats, comma-separated: png, svg, pdf (default png).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub(crate) format: Vec<ImageFormat>,
    /// Leave out the figure (basins.csv and basins.json only).
    #[arg(long, conflicts_with = "format")]
    pub(crate) no_figures: bool,
    /// Output directory (written as one set: complete or not at all).
    #[arg(long)]
    pub(crate) out: PathBuf,
    #[command(flatten)]
    pub(crate) output: OutputArgs,
}

/// `--base equilibrium | FILE` (an orbit.json's `state0`).
fn base_state(text: &str) -> Result<Option<State>> {
    if text == "equilibrium" {
        return Ok(None);
    }
    let raw = std::fs::read_to_string(text)
        .with_context(|| format!("--base: reading `{text}` (an orbit.json, or `equilibrium`)"))?;
    let v: Value =
        serde_json::from_str(&raw).with_context(|| format!("--base: `{text}` is not JSON"))?;
    let s: State = serde_json::from_value(v["state0"].clone()).with_context(|| {
        format!("--base: `{text}` has no `state0` with t, q and v (write one with `gearscope orbit --out`)")
    })?;
    Ok(Some(s))
}

/// The state as the trajectory CSV names it.
fn named_state(s: &State) -> Value {
    json!({
        "t": s.t,
        "y1": s.q[0], "theta1": s.q[1], "y2": s.q[2], "theta2": s.q[3],
        "dy1": s.v[0], "dtheta1": s.v[1], "dy2": s.v[2], "dtheta2": s.v[3],
    })
}

/// An attractor as basins.json writes it (δ's columns named x_… for the oscillators).
fn attractor_json(a: &Attractor, reduced: bool) -> Result<Value> {
    let mut v = serde_json::to_value(a)?;
    if let Some(obj) = v.as_object_mut() {
        obj.insert("state".into(), named_state(&a.state));
        let sections = a.section_states.iter().map(named_state).collect();
        obj.insert("section_states".into(), Value::Array(sections));
        if reduced {
            for what in ["min", "max", "mean", "amplitude", "a1"] {
                if let Some(x) = obj.remove(&format!("delta_{what}")) {
                    obj.insert(format!("x_{what}"), x);
                }
            }
        }
    }
    Ok(v)
}

fn write_cells(
    w: &mut dyn Write,
    spec: &BasinSpec,
    run: &CellRun,
    b: &Basins,
) -> std::io::Result<()> {
    let (xs, ys) = (spec.x.values(), spec.y.values());
    writeln!(
        w,
        "i,j,{},{},attractor,periods_run",
        spec.x.coordinate, spec.y.coordinate
    )?;
    for (c, label) in run.cells.iter().zip(&b.labels) {
        let (i, j) = (c.index % spec.x.n, c.index / spec.x.n);
        let periods = c.outcome.periods_run();
        writeln!(w, "{i},{j},{},{},{label},{periods}", num(xs[i]), num(ys[j]))?;
    }
    Ok(())
}

pub(crate) fn basins(a: BasinsArgs) -> Result<ExitCode> {
    let p = a.params.load()?;
    let kind = a
        .model
        .unwrap_or_else(|| gearscope_core::live::model_kind(&p));
    let spec = BasinSpec {
        model: kind,
        omega: a.omega.unwrap_or(kind.default_omega()),
        x: BasinAxis::new(&a.x, a.x_from, a.x_to, a.nx),
        y: BasinAxis::new(&a.y, a.y_from, a.y_to, a.ny),
        base: base_state(&a.base)?,
        phase: a.phase,
        max_periods: a.max_periods,
        max_period: a.max_period,
        recurrence_tol: a.tol,
        cluster_tol: a.cluster_tol,
        dt_max_s: a.dt,
        max_steps: a.max_steps,
    };
    // Every check before anything is created on disk.
    spec.validate(&p)?;
    let formats = if a.format.is_empty() {
        vec![ImageFormat::Png]
    } else {
        a.format.clone()
    };
    let mut set = OutputSet::create(&a.out, a.output.policy(), "basins.json")?;
    let bar = super::progress::bar(spec.cells() as u64, "cells");
    let started = Instant::now();
    let all: Vec<usize> = (0..spec.cells()).collect();
    let run = basins::run_cells(&p, &spec, &all, &mut |_| bar.inc(1))?;
    bar.finish_and_clear();
    let cells_s = started.elapsed().as_secs_f64();
    let classified = Instant::now();
    let b = basins::classify(&p, &spec, &run.cells)?;
    let classify_s = classified.elapsed().as_secs_f64();
    set.write("basins.csv", |w| write_cells(w, &spec, &run, &b))?;
    let figure_error = if a.no_figures {
        None
    } else {
        match render(&scene(&spec, &b, a.base == "equilibrium"), &formats) {
            Ok(images) => {
                for (ext, bytes) in images {
                    set.write(&format!("basins.{ext}"), |w| w.write_all(&bytes))?;
                }
                None
            }
            Err(e) => Some(format!("{e:#}")),
        }
    };
    let reduced = kind.is_reduced();
    let attractors = b
        .attractors
        .iter()
        .map(|x| attractor_json(x, reduced))
        .collect::<Result<Vec<_>>>()?;
    let wall_s = started.elapsed().as_secs_f64();
    let mut manifest = json!({
        "spec": spec,
        "model": kind.name(),
        "params": serde_json::to_value(&p)?,
        "cells": spec.cells(),
        "attractors": attractors,
        "unresolved": b.unresolved,
        "diverged": b.diverged,
    });
    let definitions: serde_json::Map<String, Value> = DEFINITIONS
        .iter()
        .map(|(k, text)| (k.to_string(), json!(text)))
        .collect();
    let more = [
        (
            "section",
            json!({
                "forcing_period": b.forcing_period_s,
                "steps_per_period": b.steps_per_period,
                "dt": b.dt_s,
                "t0": b.t0_s,
                "phase": b.phase,
            }),
        ),
        ("definitions", Value::Object(definitions)),
        (
            "timings",
            json!({
                "wall_s": wall_s,
                "cells_s": cells_s,
                "classify_s": classify_s,
                "steps": run.steps,
                "rounds": run.rounds,
                "threads": rayon::current_num_threads(),
                "steps_per_s": run.steps as f64 / cells_s.max(1e-9),
            }),
        ),
        ("figure_error", json!(figure_error)),
        ("version", json!(env!("CARGO_PKG_VERSION"))),
        ("commit", json!(gearscope::figures::COMMIT)),
    ];
    if let Some(obj) = manifest.as_object_mut() {
        for (key, value) in more {
            obj.insert(key.into(), value);
        }
    }
    set.commit(manifest)?;
    let main = if reduced { "x" } else { "delta" };
    println!(
        "{} cells in {cells_s:.2} s ({:.3e} steps, {} threads): {} attractor(s), {} unresolved, {} diverged -> {}",
        spec.cells(),
        run.steps as f64,
        rayon::current_num_threads(),
        b.attractors.len(),
        b.unresolved.cells,
        b.diverged.cells,
        a.out.display()
    );
    for at in &b.attractors {
        let orbit = match &at.orbit {
            Some(o) => format!(
                ", lambda1 = {:.4e} ({})",
                o.lambda1_per_s,
                if o.stable { "stable" } else { "UNSTABLE" }
            ),
            None => ", no orbit by shooting".into(),
        };
        println!(
            "  A{} period-{}: {:.2} % ± {:.2} % ({} cells), {main}_a1 = {:.4e}, contact {}{orbit}",
            at.id,
            at.period,
            100.0 * at.share.fraction,
            100.0 * at.share.fraction_se,
            at.share.cells,
            at.delta_a1,
            at.contact_class.unwrap_or("-"),
        );
    }
    if let Some(e) = figure_error {
        bail!(
            "{} is written without its figure: rendering failed ({e}); rerun where a renderer works, or with --no-figures",
            a.out.display()
        );
    }
    if b.diverged.cells > 0 {
        eprintln!(
            "{} cells diverged (attractor -2 in basins.csv, no numbers for them)",
            b.diverged.cells
        );
        return Ok(ExitCode::from(crate::EXIT_DIVERGED));
    }
    Ok(ExitCode::SUCCESS)
}

/// What basins.json's fields mean.
const DEFINITIONS: [(&str, &str); 7] = [
    ("fraction", "cells of the attractor over all nx·ny cells; fraction_se = sqrt(f(1 - f)/N), the binomial standard error of basin stability (Menck et al. 2013)"),
    ("recurrence", "a cell stops when each of its last 2p section points (once a forcing period, at t0 + k·Tc) lies within `recurrence_tol` of the one p periods before, p ≤ max_period (scaled max norm)"),
    ("attractor", "cells whose cycles (reduced to their least period) match within `cluster_tol`; ids by cell count, largest first"),
    ("unresolved", "no recurrence within max_periods (label -1): chaos, quasi-periodic motion, a longer cycle or a long transient"),
    ("diverged", "beyond the model's divergence bound (label -2)"),
    ("contact_class", "none / single / double from δmin against ±b over the cycle, as the sweeps' `impact`; null without backlash"),
    ("orbit", "the periodic orbit through the attractor by Newton shooting: multipliers, stability, λ1 = ln|μ1|/(p·Tc)"),
];

/// Attractor colours, by id (they repeat after eight; the key says which is which).
const ATTRACTOR_COLOURS: [Rgba; 8] = [
    palette::BLUE,
    palette::ORANGE,
    palette::GREEN,
    palette::PURPLE,
    palette::hex(0x99DDFF),
    palette::hex(0xDDAA33),
    palette::hex(0xFFAABB),
    palette::hex(0x117733),
];
const KEY_ENTRIES: usize = 12;

fn colour_of(label: i64) -> Rgba {
    match label {
        UNRESOLVED_LABEL => palette::UNDETERMINED,
        DIVERGED_LABEL => palette::DIVERGED,
        id => ATTRACTOR_COLOURS[id.max(0) as usize % ATTRACTOR_COLOURS.len()],
    }
}

fn axis_label(name: &str) -> String {
    match name {
        "x" => "x (mesh deflection)".into(),
        "dx" => "dx (mesh deflection rate)".into(),
        n if n.starts_with("dtheta") => format!("{n} [rad/s]"),
        n if n.starts_with("theta") => format!("{n} [rad]"),
        n if n.starts_with("dy") => format!("{n} [m/s]"),
        n => format!("{n} [m]"),
    }
}

/// Cell edges: midpoints between values, the ends half a step out.
fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    if n < 2 {
        let x = v.first().copied().unwrap_or(0.0);
        let h = if x == 0.0 { 0.5 } else { 0.05 * x.abs() };
        return vec![x - h, x + h];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// The figure: the grid coloured by attractor, their section points, a key with fractions.
fn scene(spec: &BasinSpec, b: &Basins, from_equilibrium: bool) -> Scene {
    let (xe, ye) = (edges(&spec.x.values()), edges(&spec.y.values()));
    let x_range = [xe[0], xe[xe.len() - 1]];
    let y_range = [ye[0], ye[ye.len() - 1]];
    let swatch =
        |text: String, colour: Rgba| (format!("{} {text}", MarkerShape::Square.glyph()), colour);
    let mut legend: Vec<(String, Rgba)> = b
        .attractors
        .iter()
        .take(KEY_ENTRIES)
        .map(|a| {
            let contact = a
                .contact_class
                .map_or(String::new(), |c| format!(", contact {c}"));
            let text = format!(
                "A{} period-{}: {:.1} ± {:.1} %{contact}",
                a.id,
                a.period,
                100.0 * a.share.fraction,
                100.0 * a.share.fraction_se
            );
            swatch(text, colour_of(a.id as i64))
        })
        .collect();
    if b.attractors.len() > KEY_ENTRIES {
        let more = b.attractors.len() - KEY_ENTRIES;
        legend.push((
            format!("… {more} more attractors (colours repeat)"),
            palette::GREY,
        ));
    }
    for (what, share, label) in [
        ("unresolved", b.unresolved, UNRESOLVED_LABEL),
        ("diverged", b.diverged, DIVERGED_LABEL),
    ] {
        if share.cells > 0 {
            let text = format!("{what}: {:.1} %", 100.0 * share.fraction);
            legend.push(swatch(text, colour_of(label)));
        }
    }
    let inside = |[x, y]: [f64; 2]| {
        (x_range[0]..=x_range[1]).contains(&x) && (y_range[0]..=y_range[1]).contains(&y)
    };
    let points: Vec<[f32; 2]> = b
        .attractors
        .iter()
        .flat_map(|a| a.section_points.iter().copied())
        .filter(|&pt| inside(pt))
        .map(|[x, y]| [x as f32, y as f32])
        .collect();
    let mut clouds = Vec::new();
    if !points.is_empty() {
        let glyph = MarkerShape::Diamond.glyph();
        legend.push((
            format!("{glyph} the attractors' section points"),
            palette::hex(0x000000),
        ));
        clouds.push(Cloud {
            points,
            color: palette::hex(0x000000),
            diameter_px: 10.0,
            shape: MarkerShape::Diamond,
        });
    }
    let omega = if spec.model.is_reduced() {
        format!("Ω = {}", spec.omega)
    } else {
        format!("ω = {} rad/s", spec.omega)
    };
    let plot = Plot2d {
        x_range,
        y_range,
        cells: Some(CellGrid {
            x_edges: xe,
            y_edges: ye,
            colors: b.labels.iter().map(|&l| colour_of(l)).collect(),
        }),
        clouds,
        legend,
        ..Plot2d::new(
            "",
            axis_label(&spec.x.coordinate),
            axis_label(&spec.y.coordinate),
        )
    };
    Scene {
        title: format!("Basins of attraction: {} model at {omega}", spec.model.name()),
        note: format!(
            "{} × {} cells, the other coordinates from {}; section at phase {:.3} of Tc; each cell run until its section points recur (tolerance {:e}, cycles up to {} Tc, at most {} Tc); grey: unresolved",
            spec.x.n,
            spec.y.n,
            if from_equilibrium { "the equilibrium (rest)" } else { "the given state" },
            b.phase,
            spec.recurrence_tol,
            spec.max_period,
            spec.max_periods
        ),
        panels: vec![Panel {
            area: [0.0, 0.0, 1.0, 1.0],
            kind: PanelKind::Plot(plot),
        }],
        legend: Vec::new(),
    }
}

/// The figure in each format: (extension, bytes). PNG through the GPU (lavapipe without one),
/// SVG and PDF as vector drawings of the same layout.
fn render(scene: &Scene, formats: &[ImageFormat]) -> Result<Vec<(&'static str, Vec<u8>)>> {
    use gearscope_render::scene::{render_scene, scene_drawing, SceneRenderer, Typography};
    let size = [1280, 900];
    let mut out = Vec::new();
    let mut drawing = None;
    for &format in formats {
        let bytes = match format {
            ImageFormat::Png => {
                let gpu = gearscope_render::GpuContext::new_headless()?;
                let pass = gearscope_render::PassFormat::figure(gpu.recommended_sample_count());
                let mut renderer = SceneRenderer::new(&gpu, pass, 1)?;
                let img = render_scene(&gpu, &mut renderer, scene, size)?;
                gearscope_render::encode_png(&img)?
            }
            ImageFormat::Svg | ImageFormat::Pdf => {
                let d = drawing
                    .get_or_insert_with(|| scene_drawing(scene, size, &Typography::screen(size)));
                if format == ImageFormat::Svg {
                    gearscope_render::vector::to_svg(d, true).into_bytes()
                } else {
                    gearscope_render::vector::svg_to_pdf(&gearscope_render::vector::to_svg(
                        d, false,
                    ))?
                }
            }
        };
        out.push((format.extension(), bytes));
    }
    Ok(out)
}
