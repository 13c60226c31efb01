//! The paper's figures from the simulation core: data → [`scene::Scene`] → PNG, with a CSV of
//! the plotted data and a JSON sidecar of the settings beside every image.

mod bifurcation;
pub mod data;
mod gears;
mod impact;
pub mod map;
mod output;
mod waterfall;

use bifurcation::bifurcation;
pub use bifurcation::{lyapunov_strip, poincare_clouds};
use gears::gears;
pub use gears::{contact_color, contact_name, gear_pose};
pub use gearscope_render::scene;
use impact::impact;
pub use impact::{delta_band_plot, DeltaPlotStyle};
pub use output::{render_figure, FigureFiles, ImageFormat, PrintSize, COMMIT};
use waterfall::waterfall;
pub use waterfall::{waterfall_columns, waterfall_heights, WATERFALL_COLUMNS, WATERFALL_DECADES};

pub use data::{
    paper_sweep, AmplitudeScale, FigureData, FigureKind, FigureSettings, PaperSweep, Quality,
    WaterfallView, DRAFT_SWEEP_POINTS, PAPER_SWEEPS, SECTION_POINTS_DRAFT, SECTION_POINTS_PAPER,
};
use gearscope_core::analysis::{Impact, IMPACT_DEFINITION_NOTE};
use gearscope_core::model::Contact;
use gearscope_core::params::{Quantity, BACKLASH, ERROR_AMPLITUDE, OMEGA};
use gearscope_core::sim::{run_case, CaseResult, CaseSpec, Signal};
use gearscope_core::solver::Sample;
use gearscope_core::sweep::{SweepError, SweepPoint};
use gearscope_render::{GearPair, GearPose, GearStyle, OrbitCamera, RenderError, Rgba};
use scene::{Band, Cloud, GearsView, Line, Marker, Panel, PanelKind, Plot2d, Scene, Waterfall3d};

#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error(transparent)]
    Case(#[from] gearscope_core::sim::CaseError),
    #[error(transparent)]
    Param(#[from] gearscope_core::params::ParamError),
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error(transparent)]
    File(#[from] gearscope_core::files::FileError),
    /// A run the figure needs diverged: nothing is drawn from it (exit code 3).
    #[error("{what} {why}: no figure is drawn from a diverged run")]
    Diverged { what: String, why: String },
    #[error("{0}")]
    Invalid(String),
}

impl FigureError {
    /// The error with the core's advice on a run too large (which names `simulate`'s and
    /// `sweep`'s flags) replaced by `steps` (too many steps) or `memory` (too much memory),
    /// in the flags of the command that drew the figure.
    pub fn with_advice(self, steps: &'static str, memory: &'static str) -> FigureError {
        let advise = |e: gearscope_core::sim::CaseError| e.with_advice(steps, memory);
        match self {
            FigureError::Case(e) => FigureError::Case(advise(e)),
            FigureError::Sweep(SweepError::Case(e)) => {
                FigureError::Sweep(SweepError::Case(advise(e)))
            }
            other => other,
        }
    }
}

/// `r` if it ran to its end, else the error that stops the figure (naming `what` and when it
/// diverged).
pub fn finished(r: &CaseResult, what: impl FnOnce() -> String) -> Result<&CaseResult, FigureError> {
    match &r.diverged {
        None => Ok(r),
        Some(d) => Err(FigureError::Diverged {
            what: what(),
            why: d.to_string(),
        }),
    }
}

/// `pts` if no point of the sweep over `axis` diverged, else the error naming the first that
/// did, when, and how many did.
pub fn all_finished<'p>(
    axis: &Quantity,
    pts: &'p [SweepPoint],
) -> Result<&'p [SweepPoint], FigureError> {
    let diverged: Vec<&SweepPoint> = pts.iter().filter(|p| p.diverged.is_some()).collect();
    match diverged.first() {
        None => Ok(pts),
        Some(p) => Err(FigureError::Diverged {
            what: format!(
                "the sweep point at {} ({} of {} points diverged)",
                impact::format_value(axis, p.value),
                diverged.len(),
                pts.len()
            ),
            why: p.diverged.clone().unwrap_or_default(),
        }),
    }
}

/// The figure palette (sRGB), shared with the app's views.
pub mod palette {
    use gearscope_render::Rgba;
    pub const BLUE: Rgba = [0.12, 0.38, 0.72, 1.0];
    pub const ORANGE: Rgba = [0.90, 0.50, 0.10, 1.0];
    pub const RED: Rgba = [0.80, 0.12, 0.12, 1.0];
    pub const GREEN: Rgba = [0.15, 0.55, 0.25, 1.0];
    pub const GREY: Rgba = [0.45, 0.45, 0.50, 1.0];
    pub const PURPLE: Rgba = [0.50, 0.20, 0.65, 1.0];
    /// The backlash band ±b.
    pub const GAP: Rgba = [0.85, 0.87, 0.92, 1.0];
}
use palette::*;

/// Colour of an impact class: none blue, single-sided orange, double-sided red.
pub fn impact_color(i: Impact) -> Rgba {
    match i {
        Impact::None => BLUE,
        Impact::Single => ORANGE,
        Impact::Double => RED,
    }
}

/// Legend of the impact-class colours (see [`impact_color`]).
pub fn impact_legend() -> Vec<(String, Rgba)> {
    [Impact::None, Impact::Single, Impact::Double]
        .map(|i| (i.short_name().to_string(), impact_color(i)))
        .to_vec()
}

/// One figure ready to write: the scene and its data table.
pub struct Figure {
    pub kind: FigureKind,
    pub scene: Scene,
    /// CSV text of the plotted data.
    pub csv: String,
    /// Extra facts for the JSON sidecar.
    pub facts: serde_json::Value,
}

/// Data range with 5 % padding; [0, 1] without finite data.
pub fn padded_range(values: impl Iterator<Item = f64>) -> [f64; 2] {
    let (lo, hi) = values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return [0.0, 1.0];
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1e-12) * 0.1
    };
    [lo - pad, hi + pad]
}

fn settings_note(d: &FigureData<'_>) -> String {
    let s = &d.settings;
    format!(
        "{} quality · {} dt = {:.3e} s · first 60 % of each run discarded · Poincaré: {} · {}",
        match s.quality {
            Quality::Draft => "draft",
            Quality::Paper => "paper",
        },
        s.method,
        s.dt,
        match s.section {
            gearscope_core::sweep::Section::Tc => "once per common period Tc",
            gearscope_core::sweep::Section::Revolution => "once per driving-gear revolution",
        },
        IMPACT_DEFINITION_NOTE
    )
}

/// Builds `kind` from (possibly cached) runs.
pub fn build(kind: FigureKind, d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    match kind {
        FigureKind::WaterfallOmega | FigureKind::WaterfallB | FigureKind::WaterfallEr => {
            waterfall(SweptFigure::new(kind, d), d)
        }
        FigureKind::BifurcationOmega | FigureKind::BifurcationB | FigureKind::BifurcationEr => {
            bifurcation(SweptFigure::new(kind, d), d)
        }
        FigureKind::ImpactOmega | FigureKind::ImpactB | FigureKind::ImpactEr => {
            impact(SweptFigure::new(kind, d), d)
        }
        FigureKind::Phase => phase(d),
        FigureKind::Validation => validation(d),
        FigureKind::Gears => gears(d),
        FigureKind::MapOmegaB => map::preset(kind, &BACKLASH, d),
        FigureKind::MapOmegaEr => map::preset(kind, &ERROR_AMPLITUDE, d),
    }
}

fn axis_suffix(axis: &Quantity, d: &FigureData<'_>) -> String {
    if axis.key == OMEGA.key {
        String::new()
    } else {
        format!(" at {} = {} {}", OMEGA.symbol, d.settings.omega, OMEGA.unit)
    }
}

fn fig_no(kind: FigureKind) -> &'static str {
    match kind {
        FigureKind::Validation => "2",
        FigureKind::WaterfallOmega => "3",
        FigureKind::BifurcationOmega => "4",
        FigureKind::ImpactOmega => "5",
        FigureKind::WaterfallB => "6",
        FigureKind::BifurcationB => "7",
        FigureKind::ImpactB => "8",
        FigureKind::WaterfallEr => "9",
        FigureKind::BifurcationEr => "10",
        FigureKind::ImpactEr => "11",
        FigureKind::Phase | FigureKind::Gears | FigureKind::MapOmegaB | FigureKind::MapOmegaEr => {
            "-"
        }
    }
}

/// What the figures against a swept axis (paper Figs. 3–11) share: the settings note and
/// the title's tail " against {axis}{suffix} (paper Fig. N)", taken before the runs borrow
/// the data.
struct SweptFigure {
    kind: FigureKind,
    axis: &'static Quantity,
    title_tail: String,
    note: String,
}

impl SweptFigure {
    /// The frame of `kind`, against its axis (ω where it names none).
    fn new(kind: FigureKind, d: &FigureData<'_>) -> Self {
        let axis = kind.axis().unwrap_or(&OMEGA);
        let suffix = axis_suffix(axis, d);
        SweptFigure {
            kind,
            axis,
            title_tail: format!(
                " against {}{suffix} (paper Fig. {})",
                axis.symbol,
                fig_no(kind)
            ),
            note: settings_note(d),
        }
    }

    /// The figure, titled `what` followed by the tail.
    fn finish(
        self,
        what: &str,
        legend: Vec<(String, Rgba)>,
        panels: Vec<Panel>,
        csv: String,
        facts: serde_json::Value,
    ) -> Figure {
        Figure {
            kind: self.kind,
            scene: Scene {
                legend,
                title: format!("{what}{}", self.title_tail),
                note: self.note,
                panels,
            },
            csv,
            facts,
        }
    }
}

// --- phase ----------------------------------------------------------------------------------

fn phase(d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let omega = d.settings.omega;
    let note = settings_note(d);
    let r = finished(d.case(&OMEGA, omega)?, || {
        format!("the case at ω = {omega} rad/s")
    })?;
    let poincare = r.poincare();
    let mut csv = String::from("t,delta,delta_dot,y1,dy1,theta1,dtheta1,poincare\n");
    let per_rev = r.grid.samples_per_rev as usize;
    for (i, s) in r.steady.iter().enumerate() {
        csv.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}\n",
            s.t,
            s.delta,
            s.delta_dot,
            s.q[0],
            s.v[0],
            s.q[1],
            s.v[1],
            (i % per_rev.max(1) == 0) as u8
        ));
    }
    let mut panels = Vec::new();
    let specs: [(Signal, &str, &str); 3] = [
        (Signal::Delta, "mesh deflection δ [m]", "dδ/dt [m/s]"),
        (Signal::Y1, "lateral y1 [m]", "dy1/dt [m/s]"),
        (Signal::Theta1, "torsional θ1 [rad]", "dθ1/dt [rad/s]"),
    ];
    // The trajectory of the last two revolutions (all of it is in the CSV) and the Poincaré
    // points of the whole steady window.
    let tail = data::tail_revolutions(r, 2);
    for (i, (sig, xl, yl)) in specs.into_iter().enumerate() {
        // The states in the phase plane of `sig`.
        let portrait = |states: &[Sample]| -> Vec<[f32; 2]> {
            states
                .iter()
                .map(|s| [sig.of(s) as f32, sig.rate_of(s) as f32])
                .collect()
        };
        let line = Line {
            points: portrait(tail),
            color: BLUE,
            width_px: 1.0,
        };
        let cloud = Cloud {
            points: portrait(&poincare),
            color: RED,
            diameter_px: 6.0,
        };
        let x_range = padded_range(r.steady.iter().map(|s| sig.of(s)));
        let y_range = padded_range(r.steady.iter().map(|s| sig.rate_of(s)));
        let markers = if sig == Signal::Delta {
            vec![
                Marker {
                    x: r.b,
                    label: "+b".into(),
                    color: GREY,
                },
                Marker {
                    x: -r.b,
                    label: "−b".into(),
                    color: GREY,
                },
            ]
        } else {
            vec![]
        };
        panels.push(Panel {
            area: [i as f32 / 3.0, 0.0, (i + 1) as f32 / 3.0, 1.0],
            kind: PanelKind::Plot(Plot2d {
                x_range,
                y_range,
                lines: vec![line],
                clouds: vec![cloud],
                markers,
                ..Plot2d::new(
                    format!(
                        "({}) {}",
                        ["a", "b", "c"][i],
                        xl.split(" [").next().unwrap_or(xl)
                    ),
                    xl,
                    yl,
                )
            }),
        });
    }
    let steady = r.steady();
    let motion = steady.motion.describe_with(r.grid.revs_per_common_period);
    let title = format!(
        "Phase portraits at ω = {omega} rad/s: {} · {motion} ({} Poincaré clusters)",
        data::impact_title(r),
        steady.poincare_clusters
    );
    Ok(Figure {
        kind: FigureKind::Phase,
        scene: Scene {
            legend: vec![("• Poincaré points (once per revolution)".into(), RED)],
            title,
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({ "omega": omega, "impact": steady.impact, "motion": motion }),
    })
}

// --- validation -----------------------------------------------------------------------------

/// A spectrum as (frequency [Hz], log10 amplitude) points up to `f_max`, amplitudes floored at
/// `floor`, and the largest log10 amplitude.
pub fn log_spectrum_points(
    sp: &gearscope_core::analysis::Spectrum,
    f_max: f64,
    floor: f64,
) -> (Vec<[f32; 2]>, f64) {
    let points: Vec<[f32; 2]> = (1..sp.amplitude.len())
        .take_while(|&k| sp.frequency(k) <= f_max)
        .map(|k| {
            [
                sp.frequency(k) as f32,
                sp.amplitude[k].max(floor).log10() as f32,
            ]
        })
        .collect();
    let top = points
        .iter()
        .map(|p| p[1] as f64)
        .fold(f64::NEG_INFINITY, f64::max);
    (points, top)
}

/// The amplitude spectrum of δ as a plot (the validation figure's and the window's): `line`
/// (log10 amplitudes, see [`log_spectrum_points`]) over 0..`f_max` [Hz] and the six decades
/// below `top`, marked at `f_r` and at the first `harmonics` multiples of `f_m`.
pub fn spectrum_plot(
    title: String,
    y_label: &str,
    line: Line,
    f_max: f64,
    top: f64,
    f_r: f64,
    f_m: f64,
    harmonics: u32,
) -> Plot2d {
    let mut markers = vec![Marker {
        x: f_r,
        label: "f_r".into(),
        color: PURPLE,
    }];
    for n in 1..=harmonics {
        markers.push(Marker {
            x: n as f64 * f_m,
            label: if n == 1 {
                "f_m".into()
            } else {
                format!("{n}f_m")
            },
            color: RED,
        });
    }
    Plot2d {
        x_range: [0.0, f_max],
        y_range: [top - 6.0, top],
        y_log: true,
        lines: vec![line],
        markers,
        ..Plot2d::new(title, "frequency [Hz]", y_label)
    }
}

fn spectrum_line(r: &CaseResult, f_max: f64, color: Rgba) -> (Line, f64) {
    let (points, top) = log_spectrum_points(&r.spectrum(Signal::Delta), f_max, 1e-12);
    (
        Line {
            points,
            color,
            width_px: 1.2,
        },
        top,
    )
}

/// The validation's two runs at `--omega`: the 2-DOF torsional reference (Eq. 16), then
/// the 4-DOF model (also read by `gearscope reproduce`).
pub fn validation_runs(d: &FigureData<'_>) -> Result<Vec<CaseResult>, FigureError> {
    let omega = d.settings.omega;
    let t_end = d.settings.case_length(omega, d.params);
    let mut runs = Vec::new();
    for model in [
        gearscope_core::model::ModelKind::Torsional,
        gearscope_core::model::ModelKind::LateralTorsional,
    ] {
        let mut spec = CaseSpec::new(omega, t_end, d.settings.method, d.settings.dt);
        spec.model = model;
        runs.push(run_case(d.params, &spec, &mut |_, _| {})?);
    }
    Ok(runs)
}

fn validation(d: &mut FigureData<'_>) -> Result<Figure, FigureError> {
    let omega = d.settings.omega;
    let note = settings_note(d);
    let runs = validation_runs(d)?;
    for (r, name) in runs.iter().zip(["the 2-DOF reference", "the 4-DOF model"]) {
        finished(r, || format!("{name} at ω = {omega} rad/s"))?;
    }
    let f_m = runs[0].f_m();
    let f_max = 4.25 * f_m;
    let mut panels = Vec::new();
    // One tidy table: a row a point of a panel. `panel` says what x and y are: `time`
    // (x = t [s], y = δ [m]) or `spectrum` (x = frequency [Hz], y = amplitude of δ [m]).
    let mut csv = String::from("panel,model,x,y\n");
    let names = [
        "2-DOF torsional reference (Eq. 16)",
        "4-DOF lateral-torsional model",
    ];
    // One δ range for both models, so the panels compare at a glance.
    let common_delta_range = padded_range(runs.iter().flat_map(|r| {
        data::tail_revolutions(r, 1)
            .iter()
            .map(|s| s.delta)
            .chain([r.b, -r.b])
    }));
    for (i, r) in runs.iter().enumerate() {
        let tail = data::tail_revolutions(r, 1);
        for s in tail {
            csv.push_str(&format!(
                "time,{},{:e},{:e}\n",
                ["2dof", "4dof"][i],
                s.t,
                s.delta
            ));
        }
        let mut plot = delta_band_plot(
            format!(
                "({}) {}: δ(t), one revolution; {}",
                ["a", "c"][i],
                names[i],
                data::impact_title(r)
            ),
            "time t [s]",
            tail,
            r.b,
            common_delta_range,
            &DeltaPlotStyle {
                color: [GREEN, BLUE][i],
                max_points: usize::MAX,
                contact_marks: false,
            },
        );
        plot.legend.clear();
        panels.push(Panel {
            area: [0.5 * i as f32, 0.0, 0.5 * (i + 1) as f32, 0.5],
            kind: PanelKind::Plot(plot),
        });
    }
    let lines: Vec<(Line, f64)> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| spectrum_line(r, f_max, [GREEN, BLUE][i]))
        .collect();
    let top = lines
        .iter()
        .map(|l| l.1)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil();
    for (i, (line, _)) in lines.into_iter().enumerate() {
        let r = &runs[i];
        let sp = r.spectrum(Signal::Delta);
        for k in 1..sp.amplitude.len() {
            if sp.frequency(k) > f_max {
                break;
            }
            csv.push_str(&format!(
                "spectrum,{},{:e},{:e}\n",
                ["2dof", "4dof"][i],
                sp.frequency(k),
                sp.amplitude[k]
            ));
        }
        panels.push(Panel {
            area: [0.5 * i as f32, 0.5, 0.5 * (i + 1) as f32, 1.0],
            kind: PanelKind::Plot(spectrum_plot(
                format!("({}) {}: amplitude spectrum of δ", ["b", "d"][i], names[i]),
                "amplitude [m]",
                line,
                f_max,
                top,
                r.f_r(),
                f_m,
                3,
            )),
        });
    }
    Ok(Figure {
        kind: FigureKind::Validation,
        scene: Scene {
            legend: vec![("±b: backlash gap (teeth apart)".into(), GREY)],
            title: format!("Model validation at ω = {omega} rad/s: Eq. 16 reference vs 4-DOF model (paper Fig. 2)"),
            note,
            panels,
        },
        csv,
        facts: serde_json::json!({ "omega": omega }),
    })
}
