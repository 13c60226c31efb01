//! The app's views as [`Scene`]s built from the latest [`Snapshot`] (and the last sweep): the
//! same plain-data figures the headless renderer draws, so a view's PNG export is the view.
//! A reduced model's snapshot gets its own units and labels ([`super::scenes_reduced`]).

use super::live::{Snapshot, WaterfallRow};
use super::scenes_reduced::{self as reduced, SweepY};
use super::state::ViewKind;
use super::sweep_worker::SweepOutcome;
pub use crate::figures::padded_range;
use crate::figures::palette::{BLUE, GREY, RED};
use crate::figures::{
    contact_color, contact_name, delta_band_plot, gear_pose, spectrum_plot, waterfall_columns,
    waterfall_heights, DeltaPlotStyle, TimeAxis, WATERFALL_COLUMNS, WATERFALL_DECADES,
};
use gearscope_core::model::Contact;
use gearscope_core::solver::{IntegratorSettings, Method, Sample};
use gearscope_render::scene::{
    Cloud, GearsView, Line, Marker, Panel, PanelKind, Plot2d, Scene, Waterfall3d,
};
use gearscope_render::{GearPair, GearStyle, OrbitCamera};

/// Lines are thinned to about this many points (a view is at most a few thousand pixels wide).
const MAX_LINE_POINTS: usize = 3000;

fn thin<T: Copy>(v: &[T], max: usize) -> Vec<T> {
    let step = v.len().div_ceil(max.max(1)).max(1);
    v.iter().step_by(step).copied().collect()
}

fn empty_plot(title: String, x_label: &str, y_label: &str, message: &str) -> Plot2d {
    // 0..1 on both axes: the plot's default ranges.
    Plot2d {
        legend: vec![(message.into(), GREY)],
        ..Plot2d::new(title, x_label, y_label)
    }
}

fn one_panel(title: String, note: String, kind: PanelKind) -> Scene {
    Scene {
        legend: Vec::new(),
        title,
        note,
        panels: vec![Panel {
            area: [0.0, 0.0, 1.0, 1.0],
            kind,
        }],
    }
}

/// Short settings line for the foot of every view.
fn settings_note(s: &Snapshot) -> String {
    if let Some(model) = s.params.reduced {
        return reduced::settings_note(s, model);
    }
    format!(
        "ω = {:.0} rad/s · b = {:.2e} m · eᵣ = {:.2e} m · {}",
        s.omega,
        s.params.mesh.b,
        s.params.mesh.er,
        integrator_note(&s.integrator)
    )
}

/// The integrator in a few words: method and step, or tolerance and output step.
pub fn integrator_note(i: &IntegratorSettings) -> String {
    match i.method {
        Method::Adaptive => format!("adaptive rtol {:.0e}, out {:.2e} s", i.rtol, i.dt),
        m => format!("{m} dt = {:.2e} s", i.dt),
    }
}

/// The one-line state of the motion: diverged, settling, or impact class and motion type.
pub fn status_line(s: &Snapshot) -> String {
    if let Some(d) = &s.diverged {
        return format!("DIVERGED: {d}");
    }
    match s.impact {
        Some(i) => format!(
            "{} · {}",
            i.describe(),
            s.lyapunov
                .as_ref()
                .map_or(s.motion_text.clone(), |l| l.motion.name())
        ),
        None if s.params.reduced.is_some() => reduced::settling_text(s),
        None => format!(
            "settling ({:.0} of {:.0} ms)",
            s.t_since_change_s * 1e3,
            s.settle_s * 1e3
        ),
    }
}

/// The whole-window export's title: the speed and the state of the motion.
pub fn window_title(s: &Snapshot) -> String {
    match s.params.reduced {
        Some(_) => format!("gearscope · Ω = {} · {}", s.omega, status_line(s)),
        None => format!("gearscope · ω = {:.0} rad/s · {}", s.omega, status_line(s)),
    }
}

/// The whole-window export's note: the other settings and the integrator.
pub fn window_note(s: &Snapshot) -> String {
    match s.params.reduced {
        Some(model) => reduced::settings_note(s, model),
        None => format!(
            "b = {:.3e} m · e_r = {:.3e} m · {}",
            s.params.mesh.b,
            s.params.mesh.er,
            integrator_note(&s.integrator)
        ),
    }
}

/// Impact class and motion in a few words, for view titles.
pub fn short_status(s: &Snapshot) -> String {
    if s.diverged.is_some() {
        return "DIVERGED".into();
    }
    // With the live λ1 the classifier names the motion (the section alone says "aperiodic"
    // for quasi-periodic and chaotic motion alike).
    let motion = match (&s.lyapunov, s.motion) {
        (Some(l), _) => l.motion.name(),
        (None, m) => section_words(m, s.revs_per_common_period),
    };
    let Some(impact) = s.impact.map(|i| i.short_name()) else {
        return "settling".into();
    };
    if motion.is_empty() {
        impact.into()
    } else {
        format!("{impact} · {motion}")
    }
}

/// The section's motion in a word or two (empty while undecided).
fn section_words(m: Option<gearscope_core::analysis::Motion>, revs_per_tc: u64) -> String {
    match m {
        Some(gearscope_core::analysis::Motion::Periodic(n)) => {
            let r = revs_per_tc.max(1);
            if (n as u64).is_multiple_of(r) {
                format!("period-{}", n as u64 / r)
            } else {
                format!("{n}-rev period")
            }
        }
        Some(gearscope_core::analysis::Motion::Aperiodic) => "aperiodic".into(),
        _ => String::new(),
    }
}

/// The sample shown by the animation at wall time `wall_s` slowed by `dilation`: the trace
/// (a whole number of revolutions) loops, so a periodic motion plays without a jump.
pub fn animation_sample(s: &Snapshot, wall_s: f64, dilation: f64) -> Option<Sample> {
    let n = s.trace.len();
    if n < 2 {
        return s.trace.last().copied();
    }
    let period_samples = n - 1;
    let sim_t = wall_s / dilation.max(1e-9);
    let k = (sim_t / s.sample_interval_s).floor();
    let k = if k.is_finite() && k >= 0.0 {
        k as usize
    } else {
        0
    };
    Some(s.trace[k % period_samples])
}

pub fn gears_scene(
    s: &Snapshot,
    sample: Option<Sample>,
    exaggeration: f64,
    dilation: f64,
) -> Scene {
    let p = &s.params;
    // A reduced model has no gears (the window hides the view; an export gets this).
    if let Some(model) = p.reduced {
        return one_panel(
            "gears".into(),
            settings_note(s),
            PanelKind::Plot(empty_plot(
                "no gear pair".into(),
                "",
                "",
                &reduced::no_gears_message(model),
            )),
        );
    }
    let pair = GearPair {
        z1: p.gear.z1,
        z2: p.gear.z2,
        module_m: p.gear.module,
        pressure_angle_rad: p.gear.pressure_angle,
    };
    let title = format!("gears · motion ×{exaggeration:.0} · slowed ×{dilation:.0}");
    let Some(smp) = sample else {
        return one_panel(
            title,
            settings_note(s),
            PanelKind::Plot(empty_plot(
                "gear pair".into(),
                "x [m]",
                "y [m]",
                "starting…",
            )),
        );
    };
    let pose = gear_pose(p, &pair, s.omega, &smp, &s.q_static, exaggeration);
    let contact = Contact::of(smp.delta, p.mesh.b);
    let a = pair.centre_distance_m();
    let r1 = pair.gear1().tip_radius_m();
    let r2 = pair.gear2().tip_radius_m();
    let rev_s = s.omega / std::f64::consts::TAU;
    let view = GearsView {
        title: format!(
            "{:.0} rev/s shown at {:.2} rev/s",
            rev_s,
            rev_s / dilation.max(1e-9)
        ),
        pair,
        pose,
        style: GearStyle {
            contact: contact_color(contact),
            ..GearStyle::default()
        },
        centre_m: [0.5 * (a + r2 - r1), 0.0],
        width_m: 1.08 * (a + r1 + r2),
        notes: vec![
            format!("δ = {:.3e} m, F_m = {:.0} N", smp.delta, smp.mesh_force),
            format!("contact: {}", contact_name(contact)),
            format!("exaggeration ×{exaggeration:.0} about the static equilibrium"),
        ],
    };
    one_panel(title, settings_note(s), PanelKind::Gears(view))
}

/// Mesh periods shown in the δ(t) view (a revolution holds z1 of them: too dense to read).
pub use gearscope_core::live::DISPLAY_MESH_PERIODS as DELTA_MESH_PERIODS;

/// The δ(t) view's time axis: mesh periods before the newest sample.
const DELTA_TIME_LABEL: &str = "time (t − now)/Tₘ";

pub fn delta_scene(s: &Snapshot) -> Scene {
    let b = s.params.mesh.b;
    let model = s.params.reduced;
    let (name, time_label) = match model {
        Some(_) => ("x(t)", reduced::TIME_LABEL),
        None => ("δ(t)", DELTA_TIME_LABEL),
    };
    let title = format!("{name} · {}", short_status(s));
    if s.trace.len() < 2 {
        return one_panel(
            title,
            settings_note(s),
            PanelKind::Plot(empty_plot(
                name.into(),
                time_label,
                model.map_or("δ [m]", reduced::x_label),
                "starting…",
            )),
        );
    }
    // The display trace (every step, or every few) once it spans as much as the analysis
    // samples would; until then (just after a change) the analysis samples.
    let per_mesh = s.samples_per_rev as f64 / s.params.gear.z1.max(1) as f64;
    let n = ((DELTA_MESH_PERIODS as f64 * per_mesh).ceil() as usize + 1).clamp(2, s.trace.len());
    let analysis_tail = &s.trace[s.trace.len() - n..];
    let span = |v: &[gearscope_core::solver::Sample]| match (v.first(), v.last()) {
        (Some(a), Some(z)) => z.t - a.t,
        _ => 0.0,
    };
    let fine = &s.display_trace[..];
    let tail = if fine.len() >= 2 && span(fine) >= span(analysis_tail) - s.sample_interval_s {
        fine
    } else {
        analysis_tail
    };
    // The range of the whole trace (not just the tail), so the axis holds still, and of the
    // display trace, whose impacts may reach past the analysis samples.
    let y_range = padded_range(s.trace.iter().chain(fine).map(|x| x.delta).chain([b, -b]));
    let (start, now) = (
        tail.first().map_or(0.0, |x| x.t),
        tail.last().map_or(0.0, |x| x.t),
    );
    // A reduced model's time in τ itself, its window in forcing periods (its band ±1, or
    // none for the Duffing oscillator, which has no gap).
    let (plot_title, unit_s) = match model {
        Some(gearscope_core::params::ReducedModel::Duffing(_)) => {
            (format!("last {DELTA_MESH_PERIODS} forcing periods"), 1.0)
        }
        Some(_) => (
            format!("last {DELTA_MESH_PERIODS} forcing periods, band ±1"),
            1.0,
        ),
        None => (
            format!("last {DELTA_MESH_PERIODS} mesh periods, band ±b"),
            1.0 / s.f_m.max(f64::MIN_POSITIVE),
        ),
    };
    let contact_marks = !matches!(
        model,
        Some(gearscope_core::params::ReducedModel::Duffing(_))
    );
    let mut plot = delta_band_plot(
        plot_title,
        time_label,
        tail,
        b,
        y_range,
        &TimeAxis {
            origin_s: now,
            unit_s,
            window_s: [start, now],
        },
        &DeltaPlotStyle {
            color: BLUE,
            // Every sample (at most DISPLAY_TRACE_MAX; the line renderer keeps each pixel
            // column's extremes, so no impact is thinned away), filled in with the dense
            // output where they are fewer than a wide view's pixel columns; the marks at the
            // located crossings.
            min_points: MAX_LINE_POINTS,
            contact_marks,
        },
    )
    .plot;
    if let Some(model) = model {
        reduced::relabel_x_plot(&mut plot, model);
    }
    one_panel(title, settings_note(s), PanelKind::Plot(plot))
}

/// Views narrower than this (width / height) stack their two panels, so that neither
/// becomes a thin strip.
pub const SIDE_BY_SIDE_ASPECT: f32 = 1.25;

/// Panel `i` (0 or 1) of two: side by side in a view of `aspect` (width / height) ≥
/// [`SIDE_BY_SIDE_ASPECT`], else one above the other.
fn half_area(i: usize, aspect: f32) -> [f32; 4] {
    let (lo, hi) = (0.5 * i as f32, 0.5 * (i + 1) as f32);
    if aspect >= SIDE_BY_SIDE_ASPECT {
        [lo, 0.0, hi, 1.0]
    } else {
        [0.0, lo, 1.0, hi]
    }
}

/// The two phase portraits of δ and y1, placed by [`half_area`] (`aspect` = width / height);
/// a reduced model's one phase plane (x, dx/dτ), whose y1 is held.
pub fn phase_scene(s: &Snapshot, aspect: f32) -> Scene {
    let title = format!("phase · {}", short_status(s));
    let mut panels = Vec::new();
    type Portrait = (&'static str, &'static str, fn(&Sample) -> (f64, f64));
    let gear: [Portrait; 2] = [
        ("mesh deflection δ [m]", "dδ/dt [m/s]", |x| {
            (x.delta, x.delta_dot)
        }),
        ("lateral y₁ [m]", "dy₁/dt [m/s]", |x| (x.q[0], x.v[0])),
    ];
    let x_name = s.params.reduced.map_or("x", reduced::x_label);
    let x_and_rate: fn(&Sample) -> (f64, f64) = |x| (x.delta, x.delta_dot);
    let oscillator: [Portrait; 1] = [(x_name, reduced::VELOCITY_LABEL, x_and_rate)];
    let specs: &[Portrait] = if s.params.reduced.is_some() {
        &oscillator
    } else {
        &gear
    };
    let whole = specs.len() == 1;
    let settled: Vec<Sample> = s
        .poincare
        .iter()
        .filter(|p| p.t >= s.settle_s)
        .copied()
        .collect();
    for (i, &(xl, yl, f)) in specs.iter().enumerate() {
        let area = if whole {
            [0.0, 0.0, 1.0, 1.0]
        } else {
            half_area(i, aspect)
        };
        if s.trace.len() < 2 {
            panels.push(Panel {
                area,
                kind: PanelKind::Plot(empty_plot(xl.into(), xl, yl, "starting…")),
            });
            continue;
        }
        let line: Vec<[f32; 2]> = thin(&s.trace, MAX_LINE_POINTS)
            .iter()
            .map(|x| {
                let (a, b) = f(x);
                [a as f32, b as f32]
            })
            .collect();
        let cloud: Vec<[f32; 2]> = settled
            .iter()
            .map(|x| {
                let (a, b) = f(x);
                [a as f32, b as f32]
            })
            .collect();
        let x_range = padded_range(
            s.trace
                .iter()
                .map(|x| f(x).0)
                .chain(settled.iter().map(|x| f(x).0)),
        );
        let y_range = padded_range(
            s.trace
                .iter()
                .map(|x| f(x).1)
                .chain(settled.iter().map(|x| f(x).1)),
        );
        let b = s.params.mesh.b;
        // The band's edges: ±b, ±1 for the single-DOF pair, none for the Duffing oscillator.
        let markers = if i == 0 && s.params.reduced.is_some() {
            if b > 0.0 {
                vec![
                    Marker {
                        x: b,
                        label: "+1".into(),
                        color: GREY,
                    },
                    Marker {
                        x: -b,
                        label: "−1".into(),
                        color: GREY,
                    },
                ]
            } else {
                vec![]
            }
        } else if i == 0 {
            vec![
                Marker {
                    x: b,
                    label: "+b".into(),
                    color: GREY,
                },
                Marker {
                    x: -b,
                    label: "−b".into(),
                    color: GREY,
                },
            ]
        } else {
            vec![]
        };
        panels.push(Panel {
            area,
            kind: PanelKind::Plot(Plot2d {
                x_range,
                y_range,
                lines: vec![Line {
                    points: line,
                    color: BLUE,
                    width_px: 1.0,
                }],
                clouds: vec![Cloud {
                    points: cloud,
                    color: RED,
                    diameter_px: 6.0,
                    shape: gearscope_render::scene::MarkerShape::Circle,
                }],
                markers,
                legend: vec![(format!("● {} Poincaré points", settled.len()), RED)],
                ..Plot2d::new(xl.split(" [").next().unwrap_or(xl), xl, yl)
            }),
        });
    }
    Scene {
        legend: Vec::new(),
        title,
        note: settings_note(s),
        panels,
    }
}

/// Amplitude floor of the log plots [m].
const AMPLITUDE_FLOOR_M: f64 = 1e-13;

pub fn spectrum_scene(s: &Snapshot) -> Scene {
    let is_reduced = s.params.reduced.is_some();
    let title = if is_reduced {
        format!("spectrum of x · {} period window", s.window_common_periods)
    } else {
        format!("spectrum of δ · {} Tc window", s.window_common_periods)
    };
    let f_max = 4.25 * s.f_m;
    let Some(sp) = &s.spectrum else {
        let (x_label, y_label) = if is_reduced {
            (reduced::FREQUENCY_LABEL, reduced::AMPLITUDE_LABEL)
        } else {
            ("frequency [Hz]", "amplitude [m]")
        };
        return one_panel(
            title,
            settings_note(s),
            PanelKind::Plot(empty_plot(
                "amplitude spectrum".into(),
                x_label,
                y_label,
                &status_line(s),
            )),
        );
    };
    let (points, top) = crate::figures::log_spectrum_points(sp, f_max, AMPLITUDE_FLOOR_M);
    let top = if top.is_finite() { top.ceil() } else { -4.0 };
    let line = Line {
        points,
        color: BLUE,
        width_px: 1.2,
    };
    let mut plot = spectrum_plot(
        short_status(s),
        if is_reduced {
            reduced::AMPLITUDE_LABEL
        } else {
            "amplitude of δ [m]"
        },
        line,
        f_max,
        top,
        s.f_r,
        s.f_m,
        4,
    );
    if is_reduced {
        reduced::relabel_spectrum_plot(&mut plot);
    }
    one_panel(title, settings_note(s), PanelKind::Plot(plot))
}

pub fn waterfall_scene(rows: &[WaterfallRow], camera: OrbitCamera) -> Scene {
    // A reduced model's rows: x in cycles per τ, and f_r = f_m (one tooth).
    let model = rows.last().and_then(|r| r.reduced);
    let title = if model.is_some() {
        "live waterfall of x spectra".to_string()
    } else {
        "live waterfall of δ spectra".to_string()
    };
    if rows.is_empty() {
        return one_panel(
            title,
            String::new(),
            PanelKind::Plot(empty_plot(
                "waterfall".into(),
                "frequency [Hz]",
                "spectrum no.",
                "waiting for the first steady window",
            )),
        );
    }
    // At least 1 Hz for the gear pair; a reduced model's Ω/2π is a fraction of 1/τ.
    let f_floor = if model.is_some() { 1e-6 } else { 1.0 };
    let f_max = rows
        .iter()
        .map(|r| 4.0 * r.f_m)
        .fold(0.0, f64::max)
        .max(f_floor);
    let mut grid: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| waterfall_columns(r.df, &r.amplitude, f_max))
        .collect();
    // The surface needs two rows: a single spectrum is drawn as a strip.
    if grid.len() == 1 {
        grid.push(grid[0].clone());
    }
    let top = grid
        .iter()
        .flatten()
        .fold(0.0f64, |m, &a| m.max(a))
        .max(1e-300)
        .log10();
    let floor = top - WATERFALL_DECADES;
    let heights = waterfall_heights(&grid, true);
    let n = grid.len();
    let z_of = |i: usize| {
        if n > 1 {
            i as f32 / (n - 1) as f32
        } else {
            0.5
        }
    };
    let mut order_lines = Vec::new();
    for (m, label, color) in [
        (1.0, "fₘ", [0.85, 0.1, 0.1, 0.9]),
        (0.0, "fᵣ", [0.1, 0.4, 0.85, 0.9]),
    ] {
        // f_r = f_m for a reduced model (one tooth): its line alone.
        if model.is_some() && m <= 0.0 {
            continue;
        }
        let line: Vec<[f32; 3]> = rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let f = if m > 0.0 { r.f_m } else { r.f_r };
                [(f / f_max) as f32, 0.0, z_of(i)]
            })
            .collect();
        if line.len() >= 2 {
            order_lines.push((line, label.to_string(), color));
        }
    }
    let last = rows.last().map_or(String::new(), |r| match r.reduced {
        Some(m) => format!(
            "drag: orbit · wheel: zoom · double-click: reset · newest {}",
            reduced::values_note(r.omega, m)
        ),
        None => format!("drag: orbit · wheel: zoom · double-click: reset · newest ω = {:.0}, b = {:.2e}, eᵣ = {:.2e}", r.omega, r.b, r.er),
    });
    let (x_label, y_label) = if model.is_some() {
        (reduced::FREQUENCY_LABEL, reduced::AMPLITUDE_LABEL)
    } else {
        ("frequency [Hz]", "amplitude of δ [m]")
    };
    Scene {
        legend: Vec::new(),
        title,
        note: last,
        panels: vec![Panel {
            area: [0.0, 0.0, 1.0, 1.0],
            kind: PanelKind::Waterfall(Waterfall3d {
                title: format!("{} spectra", rows.len()),
                x_label: x_label.into(),
                y_label: y_label.into(),
                z_label: "spectrum no.".into(),
                x_range: [0.0, f_max],
                y_range: [floor, top],
                y_log: true,
                z_range: [1.0, rows.len().max(2) as f64],
                heights,
                n_params: n,
                n_freqs: WATERFALL_COLUMNS,
                order_lines,
                camera,
                fit_camera: false,
                colour_bar: None,
            }),
        }],
    }
}

/// The camera the waterfall starts with (and returns to on a double-click).
pub fn default_waterfall_camera() -> OrbitCamera {
    OrbitCamera {
        distance: 3.2,
        ..OrbitCamera::default()
    }
}

/// Whether two sweeps differ only in direction, continuation, range or point count: the
/// same swept parameter with every other setting alike, so one may be drawn under the other.
fn comparable_sweeps(a: &SweepOutcome, b: &SweepOutcome) -> bool {
    let key = a.spec.param.as_str();
    let base = |o: &SweepOutcome| {
        let mut p = o.params.clone();
        // The swept value is whatever the slider held: not part of the comparison.
        let _ = p.set_f64(key, 0.0);
        p
    };
    let same_speed = key == gearscope_core::sweep::OMEGA || a.spec.omega == b.spec.omega;
    key == b.spec.param
        && same_speed
        && a.spec.integrator == b.spec.integrator
        && a.spec.t_min == b.spec.t_min
        && base(a) == base(b)
}

/// Colour of the previous sweep's points under the current one's.
const PREVIOUS_SWEEP: gearscope_render::Rgba = [0.74, 0.74, 0.78, 1.0];

/// The bifurcation diagrams of y1 and θ1, side by side or stacked as [`phase_scene`]'s, with
/// the `previous` sweep of the same parameter in grey underneath (sweep up, then down, and
/// the hysteresis shows).
pub fn bifurcation_scene(
    sweep: Option<&SweepOutcome>,
    previous: Option<&SweepOutcome>,
    progress: Option<(usize, usize)>,
    aspect: f32,
) -> Scene {
    let Some(o) = sweep else {
        let msg = match progress {
            Some((d, t)) => format!("sweep running: {d} of {t} points"),
            None => "no sweep yet: start one in the side panel".into(),
        };
        return one_panel(
            "bifurcation (last sweep)".into(),
            String::new(),
            PanelKind::Plot(empty_plot(
                "bifurcation".into(),
                "parameter",
                "y₁ [m]",
                &msg,
            )),
        );
    };
    let key = o.spec.param.as_str();
    let is_reduced = o.params.reduced.is_some();
    // Short names from the registry: the view holds two panels.
    let (x_label, symbol) = match gearscope_core::params::quantity_of_run(key, is_reduced) {
        Some(q) if !q.symbol.is_empty() => (q.short_label(), q.symbol.to_string()),
        _ => (key.to_string(), key.to_string()),
    };
    let previous = previous.filter(|p| comparable_sweeps(p, o));
    let ok: Vec<_> = o.points.iter().filter(|p| p.diverged.is_none()).collect();
    let earlier: Vec<_> = previous
        .map(|p| p.points.iter().filter(|p| p.diverged.is_none()).collect())
        .unwrap_or_default();
    let mut v0 = o.spec.from.min(o.spec.to);
    let mut v1 = o.spec.from.max(o.spec.to);
    if let Some(p) = previous {
        v0 = v0.min(p.spec.from.min(p.spec.to));
        v1 = v1.max(p.spec.from.max(p.spec.to));
    }
    let x_range = if v1 > v0 {
        [v0, v1]
    } else {
        [v0 - 1.0, v0 + 1.0]
    };
    let strip = crate::figures::lyapunov_strip(&o.points, &x_label, (x_range[0], x_range[1]));
    // With λ1 measured the diagrams take the upper two thirds, the strip the rest.
    let squeeze = if strip.is_some() { 0.64 } else { 1.0 };
    let mut panels = Vec::new();
    // The gear pair's y₁ and θ₁ at the section; a reduced model's x there and its x_a1.
    let diagrams = if is_reduced {
        reduced::REDUCED_DIAGRAMS
    } else {
        [
            (SweepY::Coordinate(0), "lateral y₁ [m]"),
            (SweepY::Coordinate(1), "torsional θ₁ [rad]"),
        ]
    };
    for (i, (which, label)) in diagrams.into_iter().enumerate() {
        // The window's sweeps are short: every revolution, as the states are.
        let mut clouds = match which {
            SweepY::Coordinate(idx) => crate::figures::poincare_clouds(
                &o.points,
                idx,
                gearscope_core::sweep::Section::Revolution,
                false,
            ),
            _ => reduced::impact_clouds(&o.points, which),
        };
        let mut legend = crate::figures::impact_legend();
        if let Some(p) = previous {
            let points: Vec<[f32; 2]> = earlier
                .iter()
                .flat_map(|pt| {
                    reduced::sweep_values(pt, which)
                        .into_iter()
                        .map(move |v| [pt.value as f32, v as f32])
                })
                .collect();
            // First, so the current sweep is drawn over it.
            clouds.insert(
                0,
                Cloud {
                    points,
                    color: PREVIOUS_SWEEP,
                    diameter_px: 3.5,
                    shape: gearscope_render::scene::MarkerShape::Circle,
                },
            );
            let dir = if p.spec.down { "down" } else { "up" };
            legend.push((format!("previous sweep ({dir})"), PREVIOUS_SWEEP));
        }
        let [x0, y0, x1, y1] = half_area(i, aspect / squeeze);
        panels.push(Panel {
            area: [x0, y0 * squeeze, x1, y1 * squeeze],
            kind: PanelKind::Plot(Plot2d {
                x_range,
                y_range: padded_range(
                    ok.iter()
                        .chain(&earlier)
                        .flat_map(|p| reduced::sweep_values(p, which)),
                ),
                clouds,
                legend,
                ..Plot2d::new(
                    label.split(" [").next().unwrap_or(label),
                    x_label.clone(),
                    label,
                )
            }),
        });
    }
    if let Some(mut strip) = strip {
        strip.title = "λ₁ per Tc".into();
        strip.y_label = "λ₁ Tc (signed log)".into();
        panels.push(Panel {
            area: [0.0, 0.68, 1.0, 1.0],
            kind: PanelKind::Plot(strip),
        });
    }
    Scene {
        legend: Vec::new(),
        title: {
            let count = match progress {
                Some((_, total)) => format!("{} of {total} points of {symbol}", o.points.len()),
                None => format!("{} points of {symbol}", o.points.len()),
            };
            let running = if progress.is_some() {
                " · running"
            } else {
                ""
            };
            match o.points.len() - ok.len() {
                0 => format!("bifurcation · {count}{running}"),
                d => format!("bifurcation · {count}, {d} diverged{running}"),
            }
        },
        // (The legend names the colours.)
        note: format!(
            "{}{}Poincaré points once per {} · {:.1} s",
            if o.spec.down { "downward · " } else { "" },
            if o.spec.continue_state {
                "state continued · "
            } else {
                ""
            },
            if is_reduced {
                "forcing period"
            } else {
                "revolution"
            },
            o.elapsed_s
        ),
        panels,
    }
}

/// Panels of one view's scene placed into `rect` ([x0, y0, x1, y1] in 0..1) of a larger
/// figure (the whole-window export): titles become panel titles.
pub fn place(scene: &Scene, rect: [f32; 4]) -> Vec<Panel> {
    let [rx0, ry0, rx1, ry1] = rect;
    scene
        .panels
        .iter()
        .map(|p| {
            let [x0, y0, x1, y1] = p.area;
            Panel {
                area: [
                    rx0 + x0 * (rx1 - rx0),
                    ry0 + y0 * (ry1 - ry0),
                    rx0 + x1 * (rx1 - rx0),
                    ry0 + y1 * (ry1 - ry0),
                ],
                kind: p.kind.clone(),
            }
        })
        .collect()
}

/// The views composed into one figure, laid out like the window (top row, bottom row).
pub fn compose(title: String, note: String, views: &[(ViewKind, Scene, [f32; 4])]) -> Scene {
    Scene {
        legend: Vec::new(),
        title,
        note,
        panels: views.iter().flat_map(|(_, s, r)| place(s, *r)).collect(),
    }
}
